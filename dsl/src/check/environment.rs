//! Checks of an environment file: AST → [`Environment`]. Like the rest of
//! the checker, one `check_*` per rule with its own code (E060–E072, table
//! in `dsl/README.md`), every error reported at once, and the model built
//! only from values that passed: finite, in range, in SI, and flyable by
//! the simulator's flight loop (E065, E071, E072), so that converting a
//! checked environment for a flight cannot fail.

use std::collections::HashMap;
use std::f64::consts::PI;

use fsmc_world::environment::bounds;

use super::{help_known, list, plain, suggest, Checker, Seen, PLANT_COEFFICIENTS};
use crate::ast::*;
use crate::diagnostics::Diag;
use crate::environment::*;
use crate::format::{quantity, value};
use crate::model::{Interval, SourceInfo};
use crate::units::Kind;

const BLOCKS: &[&str] = &[
    "tracking",
    "plant",
    "wind",
    "sensors",
    "actuators",
    "controller",
    "ground",
];

/// A numeric field: its name, kind, and the largest magnitude accepted
/// (SI) with that bound as the README and the message say it.
#[derive(Clone, Copy)]
struct Field {
    name: &'static str,
    kind: Kind,
    max: f64,
    shown: &'static str,
}

const fn field(name: &'static str, kind: Kind, max: f64, shown: &'static str) -> Field {
    Field {
        name,
        kind,
        max,
        shown,
    }
}

/// The sensor groups with their noise/bias/drift bounds (the shared
/// [`bounds`], as the README and the message say them).
const SENSORS: &[Field] = &[
    field("position", Kind::Length, bounds::SENSORS[0], "1000 m"),
    field("velocity", Kind::Speed, bounds::SENSORS[1], "100 m/s"),
    field("attitude", Kind::Angle, bounds::SENSORS[2], "90 deg"),
    field("rates", Kind::AngularRate, bounds::SENSORS[3], "10 rad/s"),
    field("airspeed", Kind::Speed, bounds::SENSORS[4], "100 m/s"),
    field("alpha_beta", Kind::Angle, bounds::SENSORS[5], "90 deg"),
];

const TRACKING_MAX_RMS: Field = field("max_rms", Kind::Length, bounds::TRACKING_MAX_RMS, "1000 m");
const STEADY: Field = field("steady", Kind::Speed, bounds::STEADY_WIND, "50 m/s");
const DRYDEN_SIGMA: f64 = bounds::DRYDEN_SIGMA;
const DRYDEN_L: f64 = bounds::DRYDEN_LENGTH;
const GUST_START: Field = field("start", Kind::Time, bounds::GUST_START, "3600 s");
const GUST_LENGTH: Field = field("length", Kind::Time, bounds::GUST_LENGTH, "600 s");
const GUST_AMPLITUDE: f64 = bounds::GUST_AMPLITUDE;
const LAG: Field = field("lag", Kind::Time, bounds::LAG, "10 s");
const SURFACE_RATE: Field = field(
    "rate",
    Kind::AngularRate,
    bounds::SURFACE_RATE,
    "1000 rad/s",
);
const SURFACE_LIMIT: Field = field("limit", Kind::Angle, bounds::SURFACE_LIMIT, "90 deg");
const THRUST_RATE: Field = field("rate", Kind::ForceRate, bounds::THRUST_RATE, "1e6 N/s");
const GM_TAU: f64 = bounds::DRIFT_TAU;
const ADDITIVE: Field = field("additive", Kind::Dimensionless, bounds::ADDITIVE, "100");
const GROUND: Field = field("altitude", Kind::Length, bounds::GROUND_ALTITUDE, "10000 m");
/// Controller rate bounds [Hz].
const MIN_RATE_HZ: f64 = fsmc_world::environment::MIN_CONTROLLER_RATE_HZ;
/// Longest controller delay [samples]: the flight loop delays by at most one.
pub const MAX_DELAY: u32 = fsmc_world::environment::MAX_DELAY_SAMPLES;

const SURFACES: &[&str] = &["aileron", "elevator", "rudder"];
const DIRECTIONS: &[&str] = &["any", "headwind", "from"];
const TURBULENCE: &[&str] = &["none", "dryden"];
const DRYDEN_PRESETS: &[&str] = &["light", "moderate"];
const DRYDEN_PARAMS: &[&str] = &["sigma_u", "sigma_v", "sigma_w", "L_u", "L_v", "L_w"];

/// Settings and groups of one block, after the name and duplicate checks.
struct Fields<'a> {
    settings: Seen<'a>,
    groups: Vec<&'a Group>,
}

impl Checker<'_> {
    /// Checks an environment and builds it; `None` after any error.
    pub(crate) fn environment(
        &mut self,
        e: &EnvironmentAst,
        source: SourceInfo,
    ) -> Option<Environment> {
        let blocks = self.env_blocks(e);
        let mut env = Environment::ideal();
        env.name = e.name.name.clone();
        env.source = source;
        let mut ok = true;
        // File order, so diagnostics come out in the order of the file.
        for b in blocks {
            ok &= match b.name.name.as_str() {
                "tracking" => self.tracking(b).map(|t| env.tracking = t),
                "plant" => self.perturbation(b).map(|p| env.plant = p),
                "wind" => self.wind(b).map(|w| env.wind = w),
                "sensors" => self.sensors(b).map(|s| env.sensors = s),
                "actuators" => self.actuators(b).map(|a| env.actuators = a),
                "controller" => self.controller_timing(b).map(|c| env.controller = c),
                _ => self.ground(b).map(|g| env.ground = Some(g)),
            }
            .is_some();
        }
        if !ok {
            return None;
        }
        (!self.r.has_errors()).then_some(env)
    }

    /// E010 (unknown block), E011 (a block twice); the known blocks, first of each, in file order.
    fn env_blocks<'a>(&mut self, e: &'a EnvironmentAst) -> Vec<&'a EnvBlock> {
        let mut seen: HashMap<&str, &EnvBlock> = HashMap::new();
        let mut order = Vec::new();
        for b in &e.blocks {
            if !self.check_known(&b.name, BLOCKS, "environment block", "environment blocks") {
                continue;
            }
            if let Some(first) = seen.get(b.name.name.as_str()) {
                self.emit(
                    Diag::error("E011", format!("duplicate `{}` block", b.name.name))
                        .at(b.name.span, "defined again here")
                        .also(first.name.span, "first defined here")
                        .help("merge the two blocks"),
                );
            } else {
                seen.insert(b.name.name.as_str(), b);
                order.push(b);
            }
        }
        order
    }

    /// Splits a block's items: E010 for unknown names, E019 for a group
    /// written as a setting or the reverse, E011 for duplicates (groups in
    /// `repeatable` may appear more than once).
    fn env_fields<'a>(
        &mut self,
        block: &str,
        items: &'a [PlantItem],
        settings: &[&str],
        groups: &[&str],
        repeatable: &[&str],
    ) -> Fields<'a> {
        let mut known_settings: Vec<&Setting> = Vec::new();
        let mut known_groups: Vec<&Group> = Vec::new();
        let all: Vec<&str> = settings.iter().chain(groups).copied().collect();
        for item in items {
            match item {
                PlantItem::Setting(s) => {
                    if groups.contains(&s.key.name.as_str()) {
                        self.emit(
                            Diag::error("E019", format!("`{}` is a group", s.key.name))
                                .at(s.key.span, "expected `{ … }` after this name")
                                .help(format!("write `{} {{ … }}`", s.key.name)),
                        );
                    } else if self.check_env_name(&s.key, &all, block) {
                        known_settings.push(s);
                    }
                }
                PlantItem::Group(g) => {
                    if settings.contains(&g.name.name.as_str()) {
                        self.emit(
                            Diag::error(
                                "E019",
                                format!("`{}` is a setting, not a group", g.name.name),
                            )
                            .at(g.name.span, "expected a value, not `{ … }`")
                            .help(format!("write `{} value`", g.name.name)),
                        );
                    } else if self.check_env_name(&g.name, &all, block) {
                        if let Some(first) = known_groups.iter().find(|f| {
                            f.name.name == g.name.name
                                && !repeatable.contains(&f.name.name.as_str())
                        }) {
                            self.emit(
                                Diag::error("E011", format!("duplicate group `{}`", g.name.name))
                                    .at(g.name.span, "defined again here")
                                    .also(first.name.span, "first defined here")
                                    .help("merge the two groups"),
                            );
                        } else {
                            known_groups.push(g);
                        }
                    }
                }
            }
        }
        let settings = self.check_duplicate_settings(&known_settings, "setting");
        Fields {
            settings,
            groups: known_groups,
        }
    }

    /// E010: a setting or group name the block knows, with "did you mean".
    fn check_env_name(&mut self, key: &Ident, known: &[&str], block: &str) -> bool {
        if known.contains(&key.name.as_str()) {
            return true;
        }
        self.emit(
            Diag::error(
                "E010",
                format!("unknown setting `{}` in `{block}`", key.name),
            )
            .at(key.span, format!("not a setting of `{block}`"))
            .help(help_known(
                &key.name,
                known,
                &format!("the settings of `{block}`"),
            )),
        );
        false
    }

    /// The settings of a group: E010 unknown, E011 duplicate.
    fn group_settings<'a>(&mut self, g: &'a Group, known: &[&str]) -> Seen<'a> {
        let ok: Vec<&Setting> = g
            .settings
            .iter()
            .filter(|s| self.check_env_name(&s.key, known, &g.name.name))
            .collect();
        self.check_duplicate_settings(&ok, "setting")
    }

    /// A number of `f`'s kind within its bound (E066).
    fn bounded(&mut self, s: &Setting, f: Field) -> Option<f64> {
        let v = self.expect_number(s, f.kind)?;
        self.check_magnitude(
            v,
            f.max,
            f.shown,
            s.value.span(),
            &s.key.name,
            &value(&s.value),
        )
        .then_some(v)
    }

    /// A number or a range of `f`'s kind (a number `a` means `a .. a`),
    /// min ≤ max (E040), both ends within the bound (E066).
    fn bounded_interval(&mut self, s: &Setting, f: Field) -> Option<Interval> {
        let iv = match &s.value {
            Value::Quantity(q) => {
                let v = self.quantity(q, f.kind, &format!("`{}`", s.key.name))?;
                Interval::new(v, v)
            }
            Value::Range(r) => self.range(r, f.kind, &format!("`{}`", s.key.name))?,
            Value::Call(_) => {
                self.check_value_shape(s, "a number or a range `a .. b` / `±a`");
                return None;
            }
        };
        let span = s.value.span();
        if !self.check_interval_order(iv, span, &s.key.name) {
            return None;
        }
        let a = self.check_magnitude(iv.min, f.max, f.shown, span, &s.key.name, &value(&s.value));
        let b =
            a && self.check_magnitude(iv.max, f.max, f.shown, span, &s.key.name, &value(&s.value));
        b.then_some(iv)
    }

    /// E040: `min .. max` with min ≤ max (here a point range `a .. a` is a fixed value).
    fn check_interval_order(&mut self, iv: Interval, span: Span, what: &str) -> bool {
        if iv.min <= iv.max {
            return true;
        }
        self.emit(
            Diag::error(
                "E040",
                format!(
                    "empty range for `{what}`: min {} > max {}",
                    plain(iv.min),
                    plain(iv.max)
                ),
            )
            .at(span, "min must not exceed max")
            .help("write `min .. max` with min ≤ max, or `±a` with a ≥ 0"),
        );
        false
    }

    /// E066: absurd magnitudes (1e300 m of noise) are refused, with the bound.
    /// `written` is the value as in the file (`100 deg`).
    fn check_magnitude(
        &mut self,
        v: f64,
        max: f64,
        shown: &str,
        span: Span,
        what: &str,
        written: &str,
    ) -> bool {
        if v.abs() <= max {
            return true;
        }
        self.emit(
            Diag::error(
                "E066",
                format!("`{what} {written}` is out of range: the limit is {shown}"),
            )
            .at(span, format!("beyond {shown}"))
            .help(format!(
                "`{what}` must be within {shown}; the bounds of every field are in dsl/README.md § Environment files"
            )),
        );
        false
    }

    // -------------------------------------------------------------- tracking

    fn tracking(&mut self, b: &EnvBlock) -> Option<Tracking> {
        let f = self.env_fields("tracking", &b.items, &["max_rms"], &[], &[]);
        let Some(s) = f.settings.get("max_rms") else {
            self.emit(
                Diag::error("E018", "`tracking` needs `max_rms`")
                    .at(b.name.span, "missing `max_rms`")
                    .help("write `tracking { max_rms 2 m }`"),
            );
            return None;
        };
        let v = self.expect_number(s, TRACKING_MAX_RMS.kind)?;
        if !self.check_tracking_threshold(v, s.value.span()) {
            return None;
        }
        let ok = self.check_magnitude(
            v,
            TRACKING_MAX_RMS.max,
            TRACKING_MAX_RMS.shown,
            s.value.span(),
            "max_rms",
            &value(&s.value),
        );
        ok.then_some(Tracking { max_rms: v })
    }

    /// E067: the tracking threshold is positive (RMS ≤ 0 m tracks nothing).
    fn check_tracking_threshold(&mut self, v: f64, span: Span) -> bool {
        if v > 0.0 {
            return true;
        }
        self.emit(
            Diag::error(
                "E067",
                format!("tracking threshold must be positive, found {} m", plain(v)),
            )
            .at(span, "not positive")
            .help("a flight tracks when its RMS e_tr ≤ max_rms; e.g. `max_rms 2 m`"),
        );
        false
    }

    // ----------------------------------------------------------------- plant

    fn perturbation(&mut self, b: &EnvBlock) -> Option<PlantPerturbation> {
        let f = self.env_fields(
            "plant",
            &b.items,
            &["aero", "mass", "inertia"],
            &["additive"],
            &[],
        );
        let mut ok = true;
        let mut get = |me: &mut Self, name: &str| -> Interval {
            match f.settings.get(name) {
                None => Interval::new(0.0, 0.0),
                Some(s) => me
                    .percentage(s)
                    .filter(|iv| me.check_symmetric(*iv, s))
                    .unwrap_or_else(|| {
                        ok = false;
                        Interval::new(0.0, 0.0)
                    }),
            }
        };
        let aero = get(self, "aero");
        let mass = get(self, "mass");
        let inertia = get(self, "inertia");
        let mut additive = Vec::new();
        for g in &f.groups {
            let named: Vec<&Setting> = g
                .settings
                .iter()
                .filter(|s| self.check_additive_name(&s.key))
                .collect();
            let all_named = named.len() == g.settings.len();
            ok &= all_named;
            let seen = self.check_duplicate_settings(&named, "coefficient");
            ok &= seen.len() == named.len();
            if all_named && !named.is_empty() {
                self.not_flown(
                    g.name.span,
                    "additive coefficient ranges",
                    "the simulator perturbs coefficients by factors only (`aero ±x %`)",
                );
                ok = false;
            }
            // File order, first occurrence of each.
            for s in named {
                if !std::ptr::eq(seen[s.key.name.as_str()], s) {
                    continue;
                }
                match self.bounded_interval(s, ADDITIVE) {
                    Some(range) => additive.push(AdditiveRange {
                        coefficient: s.key.name.clone(),
                        range,
                    }),
                    None => ok = false,
                }
            }
        }
        ok.then_some(PlantPerturbation {
            aero,
            mass,
            inertia,
            additive,
        })
    }

    /// A relative range (`±20 %`, `-10 .. 5 %`), checked by E063.
    fn percentage(&mut self, s: &Setting) -> Option<Interval> {
        let iv = match &s.value {
            Value::Range(r) => self.range(r, Kind::Fraction, &format!("`{}`", s.key.name))?,
            _ => {
                self.check_value_shape(s, "a range such as `±20 %`");
                return None;
            }
        };
        self.check_percentage(iv, s).then_some(iv)
    }

    /// E063: a perturbation is within (−100 %, 100 %) and ordered: ±p with
    /// 0 ≤ p < 100 %; a factor 1 + x ≤ 0 is not an aircraft (−100 % mass).
    fn check_percentage(&mut self, iv: Interval, s: &Setting) -> bool {
        if -1.0 < iv.min && iv.min <= iv.max && iv.max < 1.0 {
            return true;
        }
        let pct = |x: f64| plain((x * 1e8).round() / 1e6);
        let why = if iv.min > iv.max {
            "the range is empty (write ±p with p ≥ 0, or a .. b with a ≤ b)"
        } else {
            "the factor 1 + x must stay positive and below 2"
        };
        self.emit(
            Diag::error(
                "E063",
                format!(
                    "`{}` perturbation {} .. {} % is outside [0, 100) %",
                    s.key.name,
                    pct(iv.min),
                    pct(iv.max)
                ),
            )
            .at(s.value.span(), why)
            .help("write e.g. `±20 %` (a bare number is a fraction: `±0.2` is ±20 %)"),
        );
        false
    }

    /// E071: the flight loop draws each perturbation factor from a range
    /// symmetric about 0 (`±x %`).
    fn check_symmetric(&mut self, iv: Interval, s: &Setting) -> bool {
        if iv.min == -iv.max {
            return true;
        }
        let pct = |x: f64| plain((x * 1e8).round() / 1e6);
        self.emit(
            Diag::error(
                "E071",
                format!(
                    "`{}` perturbation {} .. {} % is not symmetric about 0",
                    s.key.name,
                    pct(iv.min),
                    pct(iv.max)
                ),
            )
            .at(s.value.span(), "the flight loop draws factors from ±x only")
            .help(format!("write `{} ±x %`", s.key.name)),
        );
        false
    }

    /// E072: a model the language describes but the simulator's flight loop
    /// does not fly (yet); refused here so that no flight silently ignores it.
    fn not_flown(&mut self, span: Span, what: &str, why: &str) {
        self.emit(
            Diag::error("E072", format!("{what}: not flown by the simulator"))
                .at(span, "the flight loop has no model for this")
                .note(why.to_string())
                .help("remove it; docs/environment.md lists what the flight loop models"),
        );
    }

    /// E068: additive ranges name an aerodynamic coefficient of the plant file.
    fn check_additive_name(&mut self, key: &Ident) -> bool {
        let aero: Vec<&str> = fsmc_world::coefficients::aero_coefficients()
            .map(|(name, _, _)| name)
            .collect();
        if aero.contains(&key.name.as_str()) {
            return true;
        }
        let help = if PLANT_COEFFICIENTS.iter().any(|c| c.name == key.name) {
            format!(
                "`{}` is not an aerodynamic coefficient; perturb mass and inertia with `mass ±x %` and `inertia ±x %`",
                key.name
            )
        } else {
            match suggest(&key.name, &aero) {
                Some(s) => format!("did you mean `{s}`?"),
                None => format!("the coefficients are the plant file's: {}", list(&aero)),
            }
        };
        self.emit(
            Diag::error(
                "E068",
                format!("unknown coefficient `{}` in `additive`", key.name),
            )
            .at(key.span, "not an aerodynamic coefficient of the plant")
            .help(help),
        );
        false
    }

    // ------------------------------------------------------------------ wind

    fn wind(&mut self, b: &EnvBlock) -> Option<Wind> {
        let f = self.env_fields(
            "wind",
            &b.items,
            &["steady", "direction", "turbulence"],
            &["gust"],
            &["gust"],
        );
        let mut ok = true;
        let steady = match f.settings.get("steady") {
            None => Some(Interval::new(0.0, 0.0)),
            Some(s) => self.bounded_interval(s, STEADY).and_then(|iv| {
                self.check_wind_geometry(iv.min, false, s.value.span(), "steady")
                    .then_some(iv)
            }),
        };
        let direction = match f.settings.get("direction") {
            None => Some(WindDirection::Any),
            Some(s) => self.wind_direction(s),
        };
        let turbulence = match f.settings.get("turbulence") {
            None => Some(Turbulence::None),
            Some(s) => self.turbulence(s),
        };
        let mut gusts = Vec::new();
        for g in &f.groups {
            match self.gust(g) {
                Some(x) => gusts.push(x),
                None => ok = false,
            }
        }
        let w = Wind {
            steady: steady?,
            direction: direction?,
            turbulence: turbulence?,
            gusts,
        };
        ok.then_some(w)
    }

    /// `any`, `headwind(45 deg)`, `from(270 deg)`.
    fn wind_direction(&mut self, s: &Setting) -> Option<WindDirection> {
        let Value::Call(c) = &s.value else {
            self.check_value_shape(s, "`any`, `headwind(half-width)` or `from(azimuth)`");
            return None;
        };
        let Some(&kind) = DIRECTIONS.iter().find(|k| **k == c.name.name) else {
            self.emit(
                Diag::error(
                    "E014",
                    format!("unknown value `{}` for `direction`", c.name.name),
                )
                .at(c.name.span, "not a known value")
                .help(help_known(&c.name.name, DIRECTIONS, "the values")),
            );
            return None;
        };
        if kind == "any" {
            if c.args.is_some() {
                self.bad_args(c, "`any` takes no arguments");
                return None;
            }
            return Some(WindDirection::Any);
        }
        let key = if kind == "headwind" {
            "half_width"
        } else {
            "azimuth"
        };
        let [arg] = c.args.as_deref().unwrap_or(&[]) else {
            self.bad_args(
                c,
                &format!(
                    "`{kind}` takes one angle: `{kind}({})`",
                    if kind == "headwind" {
                        "45 deg"
                    } else {
                        "270 deg"
                    }
                ),
            );
            return None;
        };
        let q = self.law_arg(c, arg, key)?;
        let v = self.quantity(q, Kind::Angle, &format!("`{kind}`"))?;
        if !self.check_wind_direction(kind, v, q.span) {
            return None;
        }
        Some(if kind == "headwind" {
            WindDirection::Headwind { half_width: v }
        } else {
            WindDirection::From { azimuth: v }
        })
    }

    /// E070: a headwind half-width is in (0°, 180°]; an azimuth in [0°, 360°).
    fn check_wind_direction(&mut self, kind: &str, v: f64, span: Span) -> bool {
        let (ok, want) = if kind == "headwind" {
            (v > 0.0 && v <= PI, "0 deg < half-width ≤ 180 deg")
        } else {
            ((0.0..2.0 * PI).contains(&v), "0 deg ≤ azimuth < 360 deg")
        };
        if ok {
            return true;
        }
        self.emit(
            Diag::error(
                "E070",
                format!(
                    "wind direction out of range: `{kind}` {} deg",
                    plain(v.to_degrees())
                ),
            )
            .at(span, format!("expected {want}"))
            .help(if kind == "headwind" {
                "`headwind(45 deg)`: the mean wind blows from within ±45° of the runway heading"
            } else {
                "`from(270 deg)`: the azimuth the wind blows from, clockwise from north"
            }),
        );
        false
    }

    /// `none`, `dryden(light)`, `dryden(moderate)`, `dryden(sigma_u … L_w …)`.
    fn turbulence(&mut self, s: &Setting) -> Option<Turbulence> {
        let Value::Call(c) = &s.value else {
            self.check_value_shape(s, "`none` or `dryden(light | moderate | sigma_u … L_w …)`");
            return None;
        };
        if !TURBULENCE.contains(&c.name.name.as_str()) {
            self.emit(
                Diag::error(
                    "E014",
                    format!("unknown value `{}` for `turbulence`", c.name.name),
                )
                .at(c.name.span, "not a known value")
                .help(help_known(&c.name.name, TURBULENCE, "the values")),
            );
            return None;
        }
        let args = c.args.as_deref().unwrap_or(&[]);
        if c.name.name == "none" {
            if c.args.is_some() {
                self.bad_args(c, "`none` takes no arguments");
                return None;
            }
            return Some(Turbulence::None);
        }
        match args {
            [Arg {
                key: Some(k),
                value: None,
                ..
            }] => match k.name.as_str() {
                "light" => Some(Turbulence::Dryden(Dryden::LIGHT)),
                "moderate" => Some(Turbulence::Dryden(Dryden::MODERATE)),
                _ => {
                    self.emit(
                        Diag::error("E014", format!("unknown Dryden intensity `{}`", k.name))
                            .at(k.span, "not a known intensity")
                            .help(help_known(&k.name, DRYDEN_PRESETS, "the intensities")),
                    );
                    None
                }
            },
            [] => {
                self.bad_args(
                    c,
                    "write `dryden(light)`, `dryden(moderate)` or all six of sigma_u sigma_v sigma_w L_u L_v L_w",
                );
                None
            }
            _ => self.dryden_params(c, args).map(Turbulence::Dryden),
        }
    }

    /// Explicit Dryden parameters: all six, named, each once.
    fn dryden_params(&mut self, c: &Call, args: &[Arg]) -> Option<Dryden> {
        let values = self.named_args(c, args, DRYDEN_PARAMS)?;
        let missing: Vec<&str> = DRYDEN_PARAMS
            .iter()
            .filter(|k| !values.contains_key(*k))
            .copied()
            .collect();
        if !missing.is_empty() {
            self.emit(
                Diag::error("E018", format!("`dryden` is missing {}", list(&missing)))
                    .at(c.span, "incomplete parameters")
                    .help("give all six (σ in m/s, L in m), or write `dryden(light)` / `dryden(moderate)`"),
            );
            return None;
        }
        let mut ok = true;
        let mut get = |me: &mut Self, k: &str| -> f64 {
            let q = values[k];
            let sigma = k.starts_with("sigma");
            let kind = if sigma { Kind::Speed } else { Kind::Length };
            let Some(v) = me.quantity(q, kind, &format!("`{k}`")) else {
                ok = false;
                return 0.0;
            };
            let good = if sigma {
                me.check_sigma(v, q.span, k)
                    && me.check_magnitude(v, DRYDEN_SIGMA, "20 m/s", q.span, k, &quantity(q))
            } else {
                me.check_wind_geometry(v, true, q.span, k)
                    && me.check_magnitude(v, DRYDEN_L, "10000 m", q.span, k, &quantity(q))
            };
            ok &= good;
            v
        };
        let d = Dryden {
            preset: None,
            sigma_u: get(self, "sigma_u"),
            sigma_v: get(self, "sigma_v"),
            sigma_w: get(self, "sigma_w"),
            l_u: get(self, "L_u"),
            l_v: get(self, "L_v"),
            l_w: get(self, "L_w"),
        };
        ok.then_some(d)
    }

    /// `f(key value, …)`: every argument named with a known key, each once
    /// (E019 for unnamed or unknown arguments, E011 for repeats).
    fn named_args<'a>(
        &mut self,
        c: &Call,
        args: &'a [Arg],
        keys: &[&'static str],
    ) -> Option<HashMap<&'static str, &'a Quantity>> {
        let mut out: HashMap<&'static str, &Quantity> = HashMap::new();
        let mut firsts: HashMap<&str, Span> = HashMap::new();
        let mut ok = true;
        for a in args {
            let (Some(k), Some(q)) = (&a.key, &a.value) else {
                self.emit(
                    Diag::error("E019", format!("unnamed argument of `{}`", c.name.name))
                        .at(a.span, "expected `name value`")
                        .help(format!("the arguments are {}", list(keys))),
                );
                ok = false;
                continue;
            };
            let Some(&key) = keys.iter().find(|x| **x == k.name) else {
                self.emit(
                    Diag::error(
                        "E019",
                        format!("unknown argument `{}` of `{}`", k.name, c.name.name),
                    )
                    .at(k.span, "not an argument")
                    .help(help_known(&k.name, keys, "the arguments")),
                );
                ok = false;
                continue;
            };
            if let Some(first) = firsts.get(key) {
                self.emit(
                    Diag::error("E011", format!("duplicate argument `{key}`"))
                        .at(k.span, "given again here")
                        .also(*first, "first given here")
                        .help("remove one of them"),
                );
                ok = false;
                continue;
            }
            firsts.insert(key, k.span);
            out.insert(key, q);
        }
        ok.then_some(out)
    }

    /// `gust { start 30 s  length 2 s  u 0 m/s  v 3 m/s  w 0 m/s }`.
    fn gust(&mut self, g: &Group) -> Option<Gust> {
        let seen = self.group_settings(g, &["start", "length", "u", "v", "w"]);
        let missing: Vec<&str> = ["start", "length"]
            .into_iter()
            .filter(|k| !seen.contains_key(k))
            .collect();
        if !missing.is_empty() {
            self.emit(
                Diag::error("E018", format!("`gust` is missing {}", list(&missing)))
                    .at(g.name.span, "incomplete gust")
                    .help(
                        "write `gust { start 30 s  length 2 s  v 3 m/s }` (u, v, w default to 0)",
                    ),
            );
        }
        let mut ok = missing.is_empty();
        let start = seen.get("start").and_then(|s| {
            let v = self.bounded(s, GUST_START)?;
            self.check_wind_geometry(v, false, s.value.span(), "start")
                .then_some(v)
        });
        let length = seen.get("length").and_then(|s| {
            let v = self.bounded(s, GUST_LENGTH)?;
            self.check_wind_geometry(v, true, s.value.span(), "length")
                .then_some(v)
        });
        let mut amplitude = [0.0; 3];
        for (i, k) in ["u", "v", "w"].into_iter().enumerate() {
            if let Some(s) = seen.get(k) {
                match self.bounded(s, field("", Kind::Speed, GUST_AMPLITUDE, "50 m/s")) {
                    Some(v) => amplitude[i] = v,
                    None => ok = false,
                }
            }
        }
        let gust = Gust {
            start: start?,
            length: length?,
            amplitude,
        };
        ok.then_some(gust)
    }

    /// E069: wind geometry: a speed or onset ≥ 0, a length scale or gust
    /// duration > 0 (`positive`).
    fn check_wind_geometry(&mut self, v: f64, positive: bool, span: Span, what: &str) -> bool {
        if v > 0.0 || (!positive && v == 0.0) {
            return true;
        }
        let need = if positive { "positive" } else { "non-negative" };
        self.emit(
            Diag::error(
                "E069",
                format!("`{what}` must be {need}, found {}", plain(v)),
            )
            .at(span, format!("not {need}"))
            .help(if positive {
                "a length scale or a gust duration is > 0"
            } else {
                "a wind speed or a gust onset is ≥ 0 (the direction says where the wind comes from)"
            }),
        );
        false
    }

    /// E060: a standard deviation is ≥ 0.
    fn check_sigma(&mut self, v: f64, span: Span, what: &str) -> bool {
        if v >= 0.0 {
            return true;
        }
        self.emit(
            Diag::error(
                "E060",
                format!("standard deviation `{what}` is negative: {}", plain(v)),
            )
            .at(span, "σ < 0")
            .help("a σ is ≥ 0; write 0 (or leave it out) for an exact sensor or still air"),
        );
        false
    }

    // --------------------------------------------------------------- sensors

    fn sensors(&mut self, b: &EnvBlock) -> Option<Sensors> {
        let names: Vec<&str> = SENSORS.iter().map(|f| f.name).collect();
        let f = self.env_fields("sensors", &b.items, &names, &["bias", "drift"], &[]);
        let mut out = Sensors::default();
        let mut ok = true;
        for &fd in SENSORS {
            if let Some(s) = f.settings.get(fd.name) {
                match self.noise(s, fd) {
                    Some(v) => *slot(&mut out.noise, fd.name) = v,
                    None => ok = false,
                }
            }
        }
        for g in &f.groups {
            let seen = self.group_settings(g, &names);
            for &fd in SENSORS {
                let Some(s) = seen.get(fd.name) else { continue };
                if g.name.name == "bias" {
                    match self.bounded_interval(s, fd) {
                        Some(iv) => *slot(&mut out.bias, fd.name) = iv,
                        None => ok = false,
                    }
                } else {
                    match self.gauss_markov(s, fd) {
                        Some(_) if fd.name != "position" => {
                            self.not_flown(
                                s.key.span,
                                &format!("`{}` drift", fd.name),
                                "the flight loop models Gauss–Markov drift of the position only",
                            );
                            ok = false;
                        }
                        Some(gm) => *slot(&mut out.drift, fd.name) = Some(gm),
                        None => ok = false,
                    }
                }
            }
        }
        ok.then_some(out)
    }

    /// White-noise σ: E060 (< 0), E066 (bound).
    fn noise(&mut self, s: &Setting, f: Field) -> Option<f64> {
        let v = self.expect_number(s, f.kind)?;
        let ok = self.check_sigma(v, s.value.span(), f.name)
            && self.check_magnitude(v, f.max, f.shown, s.value.span(), f.name, &value(&s.value));
        ok.then_some(v)
    }

    /// `gauss_markov(sigma 1 m, tau 60 s)`.
    fn gauss_markov(&mut self, s: &Setting, f: Field) -> Option<GaussMarkov> {
        let Value::Call(c) = &s.value else {
            self.check_value_shape(s, "`gauss_markov(sigma …, tau …)`");
            return None;
        };
        if c.name.name != "gauss_markov" {
            self.emit(
                Diag::error("E014", format!("unknown drift model `{}`", c.name.name))
                    .at(c.name.span, "not a drift model")
                    .help(help_known(
                        &c.name.name,
                        &["gauss_markov"],
                        "the drift models",
                    )),
            );
            return None;
        }
        let args = c.args.as_deref().unwrap_or(&[]);
        let values = self.named_args(c, args, &["sigma", "tau"])?;
        let (Some(sq), Some(tq)) = (values.get("sigma"), values.get("tau")) else {
            self.bad_args(c, "write `gauss_markov(sigma 1 m, tau 60 s)`");
            return None;
        };
        let sigma = self.quantity(sq, f.kind, "`sigma`");
        let tau = self.quantity(tq, Kind::Time, "`tau`");
        let (sigma, tau) = (sigma?, tau?);
        let a = self.check_sigma(sigma, sq.span, "sigma")
            & self.check_magnitude(sigma, f.max, f.shown, sq.span, "sigma", &quantity(sq));
        let b = self.check_time_constant(tau, true, tq.span, "tau")
            && self.check_magnitude(tau, GM_TAU, "86400 s", tq.span, "tau", &quantity(tq));
        (a && b).then_some(GaussMarkov { sigma, tau })
    }

    /// E062: a lag τ is ≥ 0 (0: no lag); a correlation time τ is > 0.
    fn check_time_constant(&mut self, v: f64, positive: bool, span: Span, what: &str) -> bool {
        if v > 0.0 || (!positive && v == 0.0) {
            return true;
        }
        let need = if positive { "positive" } else { "non-negative" };
        self.emit(
            Diag::error(
                "E062",
                format!(
                    "time constant `{what}` must be {need}, found {} s",
                    plain(v)
                ),
            )
            .at(span, format!("τ must be {need}"))
            .help(if positive {
                "a Gauss–Markov correlation time is > 0 (e.g. `tau 60 s`)"
            } else {
                "a first-order lag τ is ≥ 0; `lag 0 s` (or no `lag`) is an ideal actuator"
            }),
        );
        false
    }

    // ------------------------------------------------------------- actuators

    fn actuators(&mut self, b: &EnvBlock) -> Option<Actuators> {
        let f = self.env_fields(
            "actuators",
            &b.items,
            &[],
            &["surfaces", "aileron", "elevator", "rudder", "thrust"],
            &[],
        );
        let mut ok = true;
        let group = |n: &str| f.groups.iter().find(|g| g.name.name == n).copied();
        let all = match group("surfaces") {
            Some(g) => self.surface_actuator(g, SurfaceActuator::IDEAL),
            None => Some(SurfaceActuator::IDEAL),
        };
        let all = all.unwrap_or_else(|| {
            ok = false;
            SurfaceActuator::IDEAL
        });
        let mut per = [all; 3];
        for (i, name) in SURFACES.iter().enumerate() {
            if let Some(g) = group(name) {
                match self.surface_actuator(g, all) {
                    Some(a) => per[i] = a,
                    None => ok = false,
                }
            }
        }
        let thrust = match group("thrust") {
            None => Some(ThrustActuator {
                lag: 0.0,
                rate: None,
            }),
            Some(g) => self.thrust_actuator(g),
        };
        let a = Actuators {
            aileron: per[0],
            elevator: per[1],
            rudder: per[2],
            thrust: thrust?,
        };
        ok.then_some(a)
    }

    /// `{ lag 0.02 s  rate 5 rad/s  limit ±0.5 rad }`; unset fields keep `base`'s.
    fn surface_actuator(&mut self, g: &Group, base: SurfaceActuator) -> Option<SurfaceActuator> {
        let seen = self.group_settings(g, &["lag", "rate", "limit"]);
        let mut a = base;
        let mut ok = true;
        if let Some(s) = seen.get("lag") {
            match self.lag(s) {
                Some(v) => a.lag = v,
                None => ok = false,
            }
        }
        if let Some(s) = seen.get("rate") {
            match self.rate_limit(s, SURFACE_RATE) {
                Some(v) => a.rate = Some(v),
                None => ok = false,
            }
        }
        if let Some(s) = seen.get("limit") {
            match self.position_limit(s) {
                Some(v) => a.limit = Some(v),
                None => ok = false,
            }
        }
        ok.then_some(a)
    }

    fn thrust_actuator(&mut self, g: &Group) -> Option<ThrustActuator> {
        let seen = self.group_settings(g, &["lag", "rate"]);
        let lag = seen.get("lag").map(|s| self.lag(s));
        // A valid thrust rate is still refused (E072): `Some(None)` fails the block.
        let rate = seen.get("rate").map(|s| {
            if self.rate_limit(s, THRUST_RATE).is_some() {
                self.not_flown(
                    s.key.span,
                    "a thrust rate limit",
                    "the flight loop models the motor's lag only",
                );
            }
            None::<f64>
        });
        Some(ThrustActuator {
            lag: lag.unwrap_or(Some(0.0))?,
            rate: match rate {
                None => None,
                Some(r) => Some(r?),
            },
        })
    }

    fn lag(&mut self, s: &Setting) -> Option<f64> {
        let v = self.expect_number(s, LAG.kind)?;
        let ok = self.check_time_constant(v, false, s.value.span(), "lag")
            && self.check_magnitude(
                v,
                LAG.max,
                LAG.shown,
                s.value.span(),
                "lag",
                &value(&s.value),
            );
        ok.then_some(v)
    }

    fn rate_limit(&mut self, s: &Setting, f: Field) -> Option<f64> {
        let v = self.expect_number(s, f.kind)?;
        let ok = self.check_rate_limit(v, s.value.span())
            && self.check_magnitude(v, f.max, f.shown, s.value.span(), "rate", &value(&s.value));
        ok.then_some(v)
    }

    /// E061: a rate limit is positive (leave it out for no limit).
    fn check_rate_limit(&mut self, v: f64, span: Span) -> bool {
        if v > 0.0 {
            return true;
        }
        self.emit(
            Diag::error("E061", format!("rate limit must be positive, found {}", plain(v)))
                .at(span, "not positive")
                .help("a rate limit > 0 (e.g. `rate 5 rad/s`); leave `rate` out for an unlimited actuator"),
        );
        false
    }

    /// `limit ±0.5 rad`: symmetric, positive, at most 90°.
    fn position_limit(&mut self, s: &Setting) -> Option<f64> {
        let Value::Range(r @ RangeAst::PlusMinus { .. }) = &s.value else {
            self.check_value_shape(s, "a symmetric range `±a`");
            return None;
        };
        let iv = self.range(r, SURFACE_LIMIT.kind, "`limit`")?;
        let ok = self.check_range_order(iv, s.value.span(), "`limit`")
            && self.check_magnitude(
                iv.max,
                SURFACE_LIMIT.max,
                SURFACE_LIMIT.shown,
                s.value.span(),
                "limit",
                &value(&s.value),
            );
        ok.then_some(iv.max)
    }

    // ------------------------------------------------------------ controller

    fn controller_timing(&mut self, b: &EnvBlock) -> Option<ControllerTiming> {
        let f = self.env_fields("controller", &b.items, &["rate", "delay"], &[], &[]);
        let rate = match f.settings.get("rate") {
            None => Some((PLANT_RATE_HZ, 1)),
            // 1000 / k exactly, so rate × period is 1 whatever was written (`1000/3 Hz`).
            Some(s) => self
                .expect_number(s, Kind::SampleRate)
                .and_then(|v| self.check_controller_rate(v, s.value.span()))
                .map(|k| (PLANT_RATE_HZ / k as f64, k)),
        };
        let delay = match f.settings.get("delay") {
            None => Some(0),
            Some(s) => self
                .expect_number(s, Kind::Samples)
                .and_then(|v| self.check_delay(v, s.value.span())),
        };
        let (rate_hz, steps_per_sample) = rate?;
        Some(ControllerTiming {
            rate_hz,
            steps_per_sample,
            delay_samples: delay?,
        })
    }

    /// E064: the controller rate divides the 1 kHz plant rate (zero-order
    /// hold over a whole number of plant steps) and lies in 1 … 1000 Hz.
    /// Returns the plant steps per sample.
    fn check_controller_rate(&mut self, v: f64, span: Span) -> Option<u32> {
        let steps = PLANT_RATE_HZ / v;
        let k = steps.round();
        let whole = (steps - k).abs() <= 1e-9 * k.max(1.0);
        if (MIN_RATE_HZ..=PLANT_RATE_HZ).contains(&v) && whole {
            return Some(k as u32);
        }
        let why = if v > PLANT_RATE_HZ {
            "exceeds the 1000 Hz plant rate".to_string()
        } else if v < MIN_RATE_HZ {
            "is below 1 Hz".to_string()
        } else {
            format!(
                "does not divide 1000 Hz (1000 / {} = {:.4} plant steps)",
                plain(v),
                steps
            )
        };
        self.emit(
            Diag::error("E064", format!("controller rate {} Hz {why}", plain(v)))
                .at(span, "not a divisor of 1000 Hz")
                .help("the controller holds its command over a whole number of 1 ms plant steps: 1000, 500, 250, 200, 125, 100, 50, 40, 25, 20, 10 Hz, …"),
        );
        None
    }

    /// E065: the delay is a whole number of samples in 0 … [`MAX_DELAY`].
    fn check_delay(&mut self, v: f64, span: Span) -> Option<u32> {
        if v.fract() == 0.0 && (0.0..=MAX_DELAY as f64).contains(&v) {
            return Some(v as u32);
        }
        self.emit(
            Diag::error(
                "E065",
                format!("controller delay must be a whole number of samples in 0 … {MAX_DELAY}, found {}", plain(v)),
            )
            .at(span, "not 0 or 1 samples: the flight loop delays by at most one")
            .help("`delay 1 sample`: the command computed at one sample is applied at the next"),
        );
        None
    }

    // ---------------------------------------------------------------- ground

    fn ground(&mut self, b: &EnvBlock) -> Option<Ground> {
        let f = self.env_fields("ground", &b.items, &["altitude"], &[], &[]);
        let Some(s) = f.settings.get("altitude") else {
            self.emit(
                Diag::error("E018", "`ground` needs `altitude`")
                    .at(b.name.span, "missing `altitude`")
                    .help("write `ground { altitude 0 m }` (the runway's altitude)"),
            );
            return None;
        };
        let altitude = self.bounded(s, GROUND)?;
        Some(Ground { altitude })
    }
}

/// The field of a [`PerSensor`] named `name` (one of [`SENSORS`]).
fn slot<'a, T>(p: &'a mut PerSensor<T>, name: &str) -> &'a mut T {
    match name {
        "position" => &mut p.position,
        "velocity" => &mut p.velocity,
        "attitude" => &mut p.attitude,
        "rates" => &mut p.rates,
        "airspeed" => &mut p.airspeed,
        _ => &mut p.alpha_beta,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each bound as the messages and the README say it is the shared
    /// bound: the text is written beside the number, so check they agree.
    #[test]
    fn shown_bounds_are_the_shared_bounds() {
        let named = [
            TRACKING_MAX_RMS,
            STEADY,
            GUST_START,
            GUST_LENGTH,
            LAG,
            SURFACE_RATE,
            SURFACE_LIMIT,
            THRUST_RATE,
            ADDITIVE,
            GROUND,
        ];
        for f in SENSORS.iter().chain(&named) {
            let (number, unit) = f.shown.split_once(' ').unwrap_or((f.shown, "1"));
            let number: f64 = number.parse().unwrap();
            let (factor, _) = crate::units::parse_unit(unit)
                .unwrap_or_else(|| panic!("{}: unit `{unit}`", f.name));
            let shown = number * factor;
            assert!(
                (shown - f.max).abs() <= 1e-12 * f.max,
                "{}: shown {} = {shown}, bound {}",
                f.name,
                f.shown,
                f.max
            );
        }
    }
}
