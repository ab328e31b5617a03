//! Semantic checks: AST → [`Model`]. One `check_*` function per rule, each
//! with its own stable code (table in `dsl/README.md`). Every check writes
//! into the [`Report`] and returns what it could salvage, so one run reports
//! every error, not only the first.

use std::collections::HashMap;

use fsmc_runtime::Channel;

use crate::ast::*;
use crate::diagnostics::{Diag, Report};
use crate::fuzzy;
use crate::model::{self, Interval};
use crate::units::{describe_dim, parse_unit, Kind};

pub(crate) mod environment;
mod names;
mod rule_base;

pub use names::C_KEYWORDS;

/// The parameters of a plant block are the airframe's one table
/// (`fsmc_world::COEFFICIENTS`: name, group, unit, whether required); group
/// "" is the plant block itself.
use fsmc_world::{Coefficient, Unit, COEFFICIENTS as PLANT_COEFFICIENTS};

/// The unit kind the checker expects for a parameter of the table.
fn kind_of(c: &Coefficient) -> Kind {
    match c.unit {
        Unit::Dimensionless => Kind::Dimensionless,
        Unit::Mass => Kind::Mass,
        Unit::Acceleration => Kind::Acceleration,
        Unit::Inertia => Kind::Inertia,
        Unit::Area => Kind::Area,
        Unit::Length => Kind::Length,
        Unit::Density => Kind::Density,
        Unit::Speed => Kind::Speed,
        Unit::Angle => Kind::Angle,
    }
}

/// The plant block's groups, in table order.
fn plant_groups() -> Vec<&'static str> {
    let mut groups: Vec<&str> = Vec::new();
    for c in PLANT_COEFFICIENTS {
        if !c.group.is_empty() && !groups.contains(&c.group) {
            groups.push(c.group);
        }
    }
    groups
}

const LIMITS: &[(&str, Kind)] = &[
    ("thrust", Kind::Force),
    ("aileron", Kind::Angle),
    ("elevator", Kind::Angle),
    ("rudder", Kind::Angle),
];

/// Most rule bases a spec may declare (E036).
pub const MAX_RULE_BASES: usize = 16;

/// Most terms a universe may have (E035).
pub const MAX_TERMS: usize = 21;

const SECTIONS: &[&str] = &[
    "plant",
    "rulebase",
    "limits",
    "rate_limits",
    "surface",
    "options",
];
const SURFACE_SETTINGS: &[&str] = &[
    "slope",
    "gain",
    "switch",
    "integral",
    "integral_limit",
    "input_filter",
];
/// The settings every surface must have.
const SURFACE_REQUIRED: &[&str] = &["slope", "gain", "switch"];
const SWITCH_LAWS: &[&str] = &["sign", "sat", "tanh", "fuzzy"];
const RULEBASE_SETTINGS: &[&str] = &["defuzzify", "and", "allow"];
/// `and min|product`: the AND of a two-input rule's conditions.
const CONJUNCTIONS: &[&str] = &["min", "product"];
/// Lints a rule base may acknowledge with `allow W…` (like Rust's `#[allow]`).
const RULEBASE_LINTS: &[&str] = &["W002", "W010", "W011"];
/// Lints a plant block may acknowledge with `allow W…`.
const PLANT_LINTS: &[&str] = &["W005"];
const DEFUZZIFIERS: &[&str] = &["center_of_average", "centroid"];
const OPTIONS: &[&str] = &[
    "allocation",
    "compensate",
    "reference_derivatives",
    "roll_reference",
    "flight_path",
    "allocation_filter",
    "airspeed_filter",
    "alpha_protection",
    "alpha_protection_lead",
];

/// The closest candidate to a misspelt name, if any is close.
pub(crate) fn suggest<'a>(name: &str, candidates: &[&'a str]) -> Option<&'a str> {
    fn distance(a: &str, b: &str) -> usize {
        let a: Vec<char> = a.to_lowercase().chars().collect();
        let b: Vec<char> = b.to_lowercase().chars().collect();
        let mut prev: Vec<usize> = (0..=b.len()).collect();
        for (i, ca) in a.iter().enumerate() {
            let mut cur = vec![i + 1];
            for (j, cb) in b.iter().enumerate() {
                let sub = prev[j] + usize::from(ca != cb);
                cur.push(sub.min(prev[j + 1] + 1).min(cur[j] + 1));
            }
            prev = cur;
        }
        prev[b.len()]
    }
    if name.len() > 64 {
        return None;
    }
    candidates
        .iter()
        .map(|c| (distance(name, c), *c))
        .filter(|(d, c)| c.len() > 2 && *d <= (c.len() / 3).max(1))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

fn list(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn help_known(name: &str, known: &[&str], what: &str) -> String {
    match suggest(name, known) {
        Some(s) => format!("did you mean `{s}`?"),
        None => format!("{what} are: {}", list(known)),
    }
}

/// Inputs of the checker: the spec's controller and the plant block it uses.
pub(crate) struct Input<'a> {
    pub controller: &'a Controller,
    pub plant: Option<&'a PlantDef>,
    pub source: model::SourceInfo,
}

pub(crate) struct Checker<'r> {
    r: &'r mut Report,
    /// `(rule base, lint)` pairs a rule base acknowledges (`allow W002`).
    allowed_lints: Vec<(String, &'static str)>,
}

/// W001: a maximum thrust below the weight m·g cannot hold the
/// thrust-vectoring allocation's hover or a vertical climb.
fn thrust_below_weight(p: &model::Plant, thrust: Interval, span: Span) -> Option<Diag> {
    let weight = p.mass * p.gravity;
    (thrust.max < weight).then(|| {
        Diag::warning("W001", format!("maximum thrust {} N is below the weight m·g = {} N", plain(thrust.max), fixed2(weight)))
            .at(span, "below the weight")
            .help("allocation `thesis` carries the weight with thrust; raise the limit or use `allocation lift`")
    })
}

/// Values of one settings block, first occurrence of each key.
type Seen<'a> = HashMap<&'a str, &'a Setting>;

impl<'r> Checker<'r> {
    pub(crate) fn new(r: &'r mut Report) -> Self {
        Checker {
            r,
            allowed_lints: Vec::new(),
        }
    }

    pub(crate) fn report(&mut self) -> &mut Report {
        self.r
    }

    fn emit(&mut self, d: Diag) {
        self.r.push(d);
    }

    // ---------------------------------------------------------------- files

    /// E003: a spec file holds exactly one `controller { }` and nothing else.
    pub(crate) fn check_single_controller<'f>(
        &mut self,
        file: &'f File,
        fid: usize,
    ) -> Option<&'f Controller> {
        let mut found = None;
        for item in &file.items {
            match item {
                Item::Controller(c) if found.is_none() => found = Some(c),
                Item::Controller(c) => self.emit(
                    Diag::error("E003", "a spec holds exactly one controller")
                        .at(c.name.span, "second controller")
                        .help("put each controller in its own file"),
                ),
                Item::Plant(p) => self.emit(
                    Diag::error("E003", "a plant block outside a controller")
                        .at(p.name.span, "top-level plant in a controller spec")
                        .help("move it into the controller, or into its own file and write `plant \"file.fsmc\"`"),
                ),
                Item::Environment(e) => self.emit(
                    Diag::error("E003", "an environment in a controller spec")
                        .at(e.name.span, "environments live in their own file")
                        .help("move it into its own file and pass it with `--env FILE`"),
                ),
                Item::RuleBase(rb) => self.emit(
                    Diag::error("E003", "a rule base outside a controller")
                        .at(rb.name.span, "top-level rule base in a controller spec")
                        .help("move it into the controller; a file of rule bases alone is a rule-base file (docs/fuzzy.md)"),
                ),
            }
        }
        if found.is_none() {
            let end = Span {
                file: fid,
                start: 0,
                end: 0,
            };
            self.emit(
                Diag::error("E003", "no `controller` in this spec")
                    .at(end, "expected `controller Name { … }`")
                    .help("a spec is `controller Name { plant … limits … rulebase … surface … options … }`"),
            );
        }
        found
    }

    /// E003: an included plant file holds exactly one `plant name { }`.
    pub(crate) fn check_plant_file<'f>(
        &mut self,
        file: &'f File,
        include: &PlantInclude,
        fid: usize,
    ) -> Option<&'f PlantDef> {
        let mut found = None;
        for item in &file.items {
            match item {
                Item::Plant(p) if found.is_none() => found = Some(p),
                Item::Plant(p) => self.emit(
                    Diag::error("E003", "a plant file holds exactly one plant block")
                        .at(p.name.span, "second plant block"),
                ),
                Item::Controller(c) => self.emit(
                    Diag::error("E003", "a plant file cannot hold a controller")
                        .at(c.name.span, "controller in an included plant file")
                        .also(include.span, "included here"),
                ),
                Item::Environment(e) => self.emit(
                    Diag::error("E003", "a plant file cannot hold an environment")
                        .at(e.name.span, "environment in an included plant file")
                        .also(include.span, "included here"),
                ),
                Item::RuleBase(rb) => self.emit(
                    Diag::error("E003", "a plant file cannot hold a rule base")
                        .at(rb.name.span, "rule base in an included plant file")
                        .also(include.span, "included here"),
                ),
            }
        }
        if found.is_none() {
            self.emit(
                Diag::error("E003", "the included file holds no plant block")
                    .at(
                        Span {
                            file: fid,
                            start: 0,
                            end: 0,
                        },
                        "expected `plant name { … }`",
                    )
                    .also(include.span, "included here"),
            );
        }
        found
    }

    // -------------------------------------------------------------- numbers

    /// E021: numbers must be finite (`1e400` overflows, `1/0` divides by zero).
    fn check_finite(&mut self, n: &Number) -> Option<f64> {
        if n.value.is_finite() {
            Some(n.value)
        } else {
            self.emit(
                Diag::error("E021", format!("`{}` is not a finite number", n.text))
                    .at(n.span, "overflows or divides by zero")
                    .help("numbers must be finite reals within ±1.8e308"),
            );
            None
        }
    }

    /// E020: a written unit must have the quantity's dimension; returns the
    /// factor to SI (1 for a bare number).
    fn check_unit(&mut self, unit: Option<&UnitText>, kind: Kind, what: &str) -> Option<f64> {
        let Some(u) = unit else { return Some(1.0) };
        match parse_unit(&u.text) {
            Some((factor, dim)) if kind.accepts(dim) => Some(factor),
            Some((_, dim)) => {
                self.emit(
                    Diag::error(
                        "E020",
                        format!(
                            "wrong unit for {what}: `{}` is {}",
                            u.text,
                            describe_dim(dim)
                        ),
                    )
                    .at(u.span, format!("expected {}", kind.describe()))
                    .help(format!(
                        "{what} is {}; a bare number is read in SI units",
                        kind.describe()
                    )),
                );
                None
            }
            None => {
                self.emit(
                    Diag::error("E020", format!("unknown unit `{}`", u.text))
                        .at(u.span, "not a unit")
                        .help("units: kg m km s min h N rad deg Hz % sample, with powers (m2), products (kg m2) and one `/` (m/s2)"),
                );
                None
            }
        }
    }

    /// A quantity in SI.
    fn quantity(&mut self, q: &Quantity, kind: Kind, what: &str) -> Option<f64> {
        let v = self.check_finite(&q.number);
        let f = self.check_unit(q.unit.as_ref(), kind, what);
        let v = v? * f?;
        if q.unit.is_none() {
            self.check_bare_angle(&q.number, v, kind, what);
        }
        Some(v)
    }

    /// W003: a bare angle is in radians; one beyond ±90° was probably meant
    /// in degrees (`alpha -10 .. 16` is ±16 rad, not degrees).
    fn check_bare_angle(&mut self, n: &Number, v: f64, kind: Kind, what: &str) {
        if kind != Kind::Angle || v.abs() <= std::f64::consts::FRAC_PI_2 {
            return;
        }
        self.emit(
            Diag::warning(
                "W003",
                format!(
                    "{what}: a bare angle is in radians, and {v} rad is {:.0}°",
                    v.to_degrees()
                ),
            )
            .at(n.span, "read as radians")
            .help(format!("if you meant degrees, write `{} deg`", n.text)),
        );
    }

    /// E019: the value has the wrong shape (a range where a number is expected …).
    fn check_value_shape(&mut self, s: &Setting, expected: &str) {
        let found = match &s.value {
            Value::Quantity(_) => "a number".to_string(),
            Value::Range(_) => "a range".to_string(),
            Value::Call(c) => format!("`{}`", c.name.name),
        };
        let mut d = Diag::error(
            "E019",
            format!("`{}` expects {expected}, found {found}", s.key.name),
        )
        .at(s.value.span(), format!("expected {expected}"));
        if let Value::Call(c) = &s.value {
            let l = c.name.name.to_ascii_lowercase();
            if l == "nan" || l.starts_with("inf") {
                d = d.help("NaN and infinity are not numbers in .fsmc; write a finite value");
            }
        }
        self.emit(d);
    }

    fn expect_number(&mut self, s: &Setting, kind: Kind) -> Option<f64> {
        match &s.value {
            Value::Quantity(q) => self.quantity(q, kind, &format!("`{}`", s.key.name)),
            _ => {
                self.check_value_shape(s, "a number");
                None
            }
        }
    }

    fn range(&mut self, r: &RangeAst, kind: Kind, what: &str) -> Option<Interval> {
        match r {
            RangeAst::Dots { lo, hi, .. } => {
                // A unit written on one side applies to both.
                let lo_unit = lo.unit.as_ref().or(hi.unit.as_ref());
                let hi_unit = hi.unit.as_ref().or(lo.unit.as_ref());
                let a = self.check_finite(&lo.number);
                let b = self.check_finite(&hi.number);
                let fa = self.check_unit(lo_unit, kind, what);
                let fb = if hi.unit.is_some() && lo.unit.is_some() {
                    self.check_unit(hi_unit, kind, what)
                } else {
                    fa
                };
                let iv = Interval::new(a? * fa?, b? * fb?);
                if lo.unit.is_none() && hi.unit.is_none() {
                    self.check_bare_angle(&lo.number, iv.min, kind, what);
                    self.check_bare_angle(&hi.number, iv.max, kind, what);
                }
                Some(iv)
            }
            RangeAst::PlusMinus { half, .. } => {
                let h = self.quantity(half, kind, what)?;
                Some(Interval::new(-h, h))
            }
        }
    }

    fn expect_range(&mut self, s: &Setting, kind: Kind) -> Option<Interval> {
        match &s.value {
            Value::Range(r) => self.range(r, kind, &format!("`{}`", s.key.name)),
            _ => {
                self.check_value_shape(s, "a range `a .. b` or `±a`");
                None
            }
        }
    }

    /// E040: a range needs `min < max`.
    fn check_range_order(&mut self, iv: Interval, span: Span, what: &str) -> bool {
        if iv.min < iv.max {
            return true;
        }
        self.emit(
            Diag::error(
                "E040",
                format!("empty range for {what}: min {} ≥ max {}", iv.min, iv.max),
            )
            .at(span, "min must be below max")
            .help("write `min .. max` with min < max, or `±a` with a > 0"),
        );
        false
    }

    // ---------------------------------------------------------------- names

    /// E011: each key appears once in a block; returns the first of each.
    fn check_duplicate_settings<'a>(&mut self, settings: &[&'a Setting], what: &str) -> Seen<'a> {
        let mut seen: Seen<'a> = HashMap::new();
        for s in settings {
            if let Some(first) = seen.get(s.key.name.as_str()) {
                self.emit(
                    Diag::error("E011", format!("duplicate {what} `{}`", s.key.name))
                        .at(s.key.span, "defined again here")
                        .also(first.key.span, "first defined here")
                        .help("remove one of them"),
                );
            } else {
                seen.insert(s.key.name.as_str(), s);
            }
        }
        seen
    }

    /// E010: a key must be one the block knows.
    fn check_known(&mut self, key: &Ident, known: &[&str], what: &str, plural: &str) -> bool {
        if known.contains(&key.name.as_str()) {
            return true;
        }
        self.emit(
            Diag::error("E010", format!("unknown {what} `{}`", key.name))
                .at(key.span, format!("not a known {what}"))
                .help(help_known(&key.name, known, plural)),
        );
        false
    }

    /// E014: a keyword value (`allocation lift`, `defuzzify centroid`) must be one of the known ones.
    fn check_keyword<'k>(&mut self, s: &Setting, known: &[&'k str]) -> Option<&'k str> {
        match &s.value {
            Value::Call(c) if c.args.is_none() => {
                if let Some(k) = known.iter().find(|k| **k == c.name.name) {
                    return Some(k);
                }
                self.emit(
                    Diag::error(
                        "E014",
                        format!("unknown value `{}` for `{}`", c.name.name, s.key.name),
                    )
                    .at(c.name.span, "not a known value")
                    .help(help_known(&c.name.name, known, "the values")),
                );
                None
            }
            _ => {
                self.check_value_shape(s, &format!("one of {}", list(known)));
                None
            }
        }
    }

    // ---------------------------------------------------------------- plant

    /// E018 (missing plant), E011 (two plants): the controller names one plant.
    pub(crate) fn check_plant_source<'a>(&mut self, c: &'a Controller) -> Option<&'a Section> {
        let mut found: Option<&Section> = None;
        for s in &c.sections {
            let span = match s {
                Section::PlantInclude(i) => i.span,
                Section::Plant(p) => p.name.span,
                _ => continue,
            };
            match found {
                None => found = Some(s),
                Some(first) => {
                    let first_span = match first {
                        Section::PlantInclude(i) => i.span,
                        Section::Plant(p) => p.name.span,
                        _ => span,
                    };
                    self.emit(
                        Diag::error("E011", "duplicate plant")
                            .at(span, "second plant")
                            .also(first_span, "first plant")
                            .help("a controller uses exactly one plant"),
                    );
                }
            }
        }
        if found.is_none() {
            self.emit(
                Diag::error("E018", format!("controller `{}` has no plant", c.name.name))
                    .at(c.name.span, "missing `plant`")
                    .help("add `plant \"aerosonde_plant.fsmc\"` or an inline `plant name { … }` block"),
            );
        }
        found
    }

    /// Lowers a plant block; `None` if anything is missing or invalid.
    pub(crate) fn plant(&mut self, p: &PlantDef) -> Option<model::Plant> {
        let mut entries: Vec<(&str, &Setting)> = Vec::new();
        let mut groups: HashMap<&str, &Group> = HashMap::new();
        for item in &p.items {
            match item {
                PlantItem::Setting(s) => entries.push(("", s)),
                PlantItem::Group(g) => {
                    if !self.check_known(&g.name, &plant_groups(), "plant group", "plant groups") {
                        continue;
                    }
                    if let Some(first) = groups.get(g.name.name.as_str()) {
                        self.emit(
                            Diag::error("E011", format!("duplicate plant group `{}`", g.name.name))
                                .at(g.name.span, "defined again here")
                                .also(first.name.span, "first defined here")
                                .help("merge the two groups"),
                        );
                    } else {
                        groups.insert(g.name.name.as_str(), g);
                    }
                    entries.extend(g.settings.iter().map(|s| (g.name.name.as_str(), s)));
                }
            }
        }
        // `allow W005` directly in the plant block acknowledges the envelope lint.
        let mut allow_w005 = false;
        entries.retain(|(g, s)| {
            if g.is_empty() && s.key.name == "allow" {
                if self.check_keyword(s, PLANT_LINTS) == Some("W005") {
                    allow_w005 = true;
                }
                return false;
            }
            true
        });
        let known: Vec<(&str, &Setting)> = entries
            .into_iter()
            .filter(|(g, s)| self.check_coefficient_name(g, s))
            .collect();
        let settings: Vec<&Setting> = known.iter().map(|(_, s)| *s).collect();
        let seen = self.check_duplicate_settings(&settings, "coefficient");
        let mut values: HashMap<&str, (f64, Span)> = HashMap::new();
        let mut ranges: HashMap<&str, (Interval, Span)> = HashMap::new();
        for c in PLANT_COEFFICIENTS {
            let (name, kind) = (c.name, kind_of(c));
            let Some(s) = seen.get(name) else { continue };
            if c.is_range() {
                if let Some(iv) = self.expect_range(s, kind) {
                    ranges.insert(name, (iv, s.value.span()));
                }
            } else if let Some(v) = self.expect_number(s, kind) {
                values.insert(name, (v, s.value.span()));
            }
        }
        let complete = self.check_missing_coefficients(p, &groups, &seen);
        let positive = self.check_positive_parameters(&values);
        let inertia = self.check_inertia(&values);
        let envelope = self.check_envelope(&ranges);
        if !(complete && positive && inertia && envelope)
            || values.len() + ranges.len() < seen.len()
        {
            return None;
        }
        let mut airframe = model::Airframe::default();
        for (name, (value, _)) in &values {
            airframe
                .set(name, *value)
                .expect("the table names every number the checker accepted");
        }
        let envelope = model::Envelope {
            airspeed: ranges["airspeed"].0,
            alpha: ranges["alpha"].0,
        };
        let stall_ok = self.stall(&mut airframe, &envelope, &values, groups.get("stall"));
        let plant = model::Plant {
            name: p.name.name.clone(),
            airframe,
            envelope,
        };
        (self.check_envelope_feasible(&plant, ranges["airspeed"].1, allow_w005) && stall_ok)
            .then_some(plant)
    }

    /// The `stall { … }` group (docs/model.md §1.1): what it leaves out
    /// defaults to [`fsmc_world::Stall::beyond`] the α envelope. E058: the
    /// onsets straddle α = 0 and the width and C_N_90 are positive; W006: an
    /// onset inside the α envelope (the controller would fly into the stall).
    fn stall(
        &mut self,
        airframe: &mut model::Airframe,
        envelope: &model::Envelope,
        values: &HashMap<&str, (f64, Span)>,
        group: Option<&&Group>,
    ) -> bool {
        let default = fsmc_world::Stall::beyond(envelope.alpha);
        let given = |name: &str| values.get(name).map(|&(v, span)| (v, span));
        let s = &mut airframe.stall;
        for (name, slot, d) in [
            ("alpha_max", &mut s.alpha_max, default.alpha_max),
            ("alpha_min", &mut s.alpha_min, default.alpha_min),
            ("width", &mut s.width, default.width),
            ("C_N_90", &mut s.c_n_90, default.c_n_90),
        ] {
            *slot = given(name).map_or(d, |(v, _)| v);
        }
        let s = airframe.stall;
        let span_of = |name: &str| given(name).map(|(_, sp)| sp).or(group.map(|g| g.name.span));
        let mut ok = true;
        let deg = |a: f64| format!("{:.1}°", a.to_degrees());
        let mut bad = |this: &mut Self, name: &str, what: String, help: &str| {
            ok = false;
            let d = Diag::error("E058", format!("invalid stall: {what}"));
            let d = match span_of(name) {
                Some(sp) => d.at(sp, "here"),
                None => d,
            };
            this.emit(d.help(help.to_string()));
        };
        if s.alpha_max <= 0.0 {
            let what = format!(
                "the positive onset alpha_max = {} is not above 0",
                deg(s.alpha_max)
            );
            bad(self, "alpha_max", what, "the wing stalls at a positive α above its envelope, e.g. `alpha_max 18 deg` (docs/model.md §1.1)");
        }
        if s.alpha_min >= 0.0 {
            let what = format!(
                "the negative onset alpha_min = {} is not below 0",
                deg(s.alpha_min)
            );
            bad(self, "alpha_min", what, "the wing stalls at a negative α below its envelope, e.g. `alpha_min -12 deg` (docs/model.md §1.1)");
        }
        if s.width <= 0.0 {
            let what = format!("the blend width {} is not positive", deg(s.width));
            bad(self, "width", what, "the cubic blend from onset to full stall needs a width > 0, e.g. `width 8 deg` (docs/model.md §1.1)");
        }
        if s.c_n_90 <= 0.0 {
            let what = format!("C_N_90 = {} is not positive", s.c_n_90);
            bad(
                self,
                "C_N_90",
                what,
                "a flat plate broadside to the flow has C_N_90 ≈ 1.98 (docs/model.md §1.1)",
            );
        }
        let a = envelope.alpha;
        for (name, onset, inside) in [
            ("alpha_max", s.alpha_max, s.alpha_max < a.max),
            ("alpha_min", s.alpha_min, s.alpha_min > a.min),
        ] {
            if ok && inside {
                let d = Diag::warning(
                    "W006",
                    format!(
                        "the stall onset `{name}` {} is inside the α envelope {} .. {}",
                        deg(onset),
                        deg(a.min),
                        deg(a.max)
                    ),
                );
                let d = match span_of(name) {
                    Some(sp) => d.at(sp, "inside the envelope"),
                    None => d,
                };
                self.emit(d.help("the controller flies α up to its envelope: put the onset beyond it, or narrow the envelope's `alpha` (docs/model.md §1.1)"));
            }
        }
        ok
    }

    /// E057 / W005, envelope feasibility (docs/model.md §3.4): level flight on
    /// the wing alone at airspeed V needs `C_L,trim(α) = 2 m g / (ρ S V²)`
    /// with α inside the α envelope, so the slowest level flight is
    /// `V_min = √(2 m g / (ρ S C_L,trim(α_max)))`. An envelope no airspeed of
    /// which flies level is an error; a lower bound below V_min is a warning,
    /// because the lower bound is also where the controller clamps the
    /// measured airspeed, and brief flight below V_min is real (a catapult
    /// release, where the lift allocation tilts thrust to carry the rest).
    fn check_envelope_feasible(&mut self, p: &model::Plant, span: Span, allow_w005: bool) -> bool {
        let (v_lo, v_hi) = (p.envelope.airspeed.min, p.envelope.airspeed.max);
        let a_max = p.envelope.alpha.max;
        let cl_max = p.trimmed_lift(a_max);
        let v_min = p.min_level_airspeed();
        let deg = a_max.to_degrees();
        match v_min {
            Some(v) if v <= v_hi => {
                if v > v_lo && !allow_w005 {
                    let need = p
                        .trimmed_alpha(v_lo)
                        .map(|a| format!("α = {:.1}°", a.to_degrees()));
                    self.emit(
                        Diag::warning(
                            "W005",
                            format!(
                                "the wing cannot hold level flight at the envelope's lowest airspeed {} m/s: it needs {} m/s (α ≤ {deg:.1}°)",
                                plain(v_lo),
                                fixed2(v)
                            ),
                        )
                        .at(span, format!("level flight needs airspeed ≥ {} m/s", fixed2(v)))
                        .note(format!(
                            "trimmed C_L at α_max = {:.4}; at {} m/s level flight needs {}",
                            cl_max,
                            plain(v_lo),
                            need.unwrap_or_else(|| "more lift than any α gives".into())
                        ))
                        .help(format!(
                            "raise the envelope to `airspeed {} .. {} m/s`, or write `allow W005` in the plant block if flight below it (thrust-assisted, e.g. a catapult release) is intended",
                            v.ceil(),
                            plain(v_hi)
                        )),
                    );
                }
                true
            }
            _ => {
                let why = match v_min {
                    Some(v) => format!("level flight needs {} m/s, above the envelope's {} m/s", fixed2(v), plain(v_hi)),
                    None => format!("the trimmed lift coefficient at α_max = {deg:.1}° is {cl_max:.4}, not positive"),
                };
                self.emit(
                    Diag::error("E057", "no airspeed of the envelope flies level")
                        .at(span, "unflyable envelope")
                        .note(why)
                        .help("check the lift and pitching-moment coefficients (C_L_*, C_m_*), the mass, the wing area and the α envelope"),
                );
                false
            }
        }
    }

    /// E010: a coefficient must exist, and in the group where it is written.
    fn check_coefficient_name(&mut self, group: &str, s: &Setting) -> bool {
        let name = s.key.name.as_str();
        if PLANT_COEFFICIENTS
            .iter()
            .any(|c| c.group == group && c.name == name)
        {
            return true;
        }
        let here = if group.is_empty() {
            "the plant block".to_string()
        } else {
            format!("`{group}`")
        };
        let mut d = Diag::error("E010", format!("unknown coefficient `{name}` in {here}"))
            .at(s.key.span, "not a coefficient of this group");
        if let Some(g) = fsmc_world::coefficients::coefficient(name).map(|c| c.group) {
            d = d.help(if g.is_empty() {
                format!("`{name}` belongs directly in the plant block")
            } else {
                format!("`{name}` belongs in `{g} {{ … }}`")
            });
        } else {
            let in_group: Vec<&str> = PLANT_COEFFICIENTS
                .iter()
                .filter(|c| c.group == group)
                .map(|c| c.name)
                .collect();
            let all: Vec<&str> = PLANT_COEFFICIENTS.iter().map(|c| c.name).collect();
            d = d.help(match suggest(name, &all) {
                Some(sug) => format!("did you mean `{sug}`?"),
                None => format!("coefficients of {here}: {}", list(&in_group)),
            });
        }
        self.emit(d);
        false
    }

    /// E015: every coefficient of Table 3.2 (and the envelope) is required.
    fn check_missing_coefficients(
        &mut self,
        p: &PlantDef,
        groups: &HashMap<&str, &Group>,
        seen: &Seen<'_>,
    ) -> bool {
        let mut ok = true;
        for group in std::iter::once("").chain(plant_groups()) {
            let missing: Vec<&str> = PLANT_COEFFICIENTS
                .iter()
                .filter(|c| c.group == group && c.required && !seen.contains_key(c.name))
                .map(|c| c.name)
                .collect();
            if missing.is_empty() {
                continue;
            }
            ok = false;
            let (span, place) = match groups.get(group) {
                Some(g) => (g.name.span, format!("`{group}`")),
                None if group.is_empty() => (p.name.span, format!("plant `{}`", p.name.name)),
                None => (
                    p.name.span,
                    format!("plant `{}` (no `{group}` group)", p.name.name),
                ),
            };
            let what = if missing.len() == 1 {
                "coefficient"
            } else {
                "coefficients"
            };
            let help = if group.is_empty() {
                format!("add {} to the plant block", list(&missing))
            } else {
                format!("add {} inside `{group} {{ … }}`", list(&missing))
            };
            self.emit(
                Diag::error(
                    "E015",
                    format!("missing {what} {} in {place}", list(&missing)),
                )
                .at(span, format!("{} missing", missing.len()))
                .help(help),
            );
        }
        ok
    }

    /// E051: mass, gravity, geometry, air density and propeller constants are positive.
    fn check_positive_parameters(&mut self, values: &HashMap<&str, (f64, Span)>) -> bool {
        let mut ok = true;
        for name in [
            "mass", "gravity", "S", "b", "c", "rho", "S_prop", "C_prop", "k_motor",
        ] {
            if let Some(&(v, span)) = values.get(name) {
                if v <= 0.0 {
                    ok = false;
                    self.emit(
                        Diag::error("E051", format!("`{name}` must be positive, found {v}"))
                            .at(span, "not positive")
                            .help("the model divides by it or scales forces with it (docs/model.md §1)"),
                    );
                }
            }
        }
        ok
    }

    /// E050: the inertia tensor is positive definite: Jx, Jy, Jz > 0 and Jx·Jz > Jxz².
    fn check_inertia(&mut self, values: &HashMap<&str, (f64, Span)>) -> bool {
        let mut ok = true;
        for name in ["Jx", "Jy", "Jz"] {
            if let Some(&(v, span)) = values.get(name) {
                if v <= 0.0 {
                    ok = false;
                    self.emit(
                        Diag::error(
                            "E050",
                            format!("inertia is not positive definite: `{name}` = {v}"),
                        )
                        .at(span, "must be positive")
                        .help("moments of inertia are positive"),
                    );
                }
            }
        }
        if let (Some(&(jx, _)), Some(&(jz, _)), Some(&(jxz, span))) =
            (values.get("Jx"), values.get("Jz"), values.get("Jxz"))
        {
            if ok && jx * jz <= jxz * jxz {
                ok = false;
                self.emit(
                    Diag::error(
                        "E050",
                        format!(
                            "inertia is not positive definite: Jx·Jz = {} ≤ Jxz² = {}",
                            jx * jz,
                            jxz * jxz
                        ),
                    )
                    .at(span, "too large for Jx and Jz")
                    .help("Γ = Jx·Jz − Jxz² must be positive (docs/model.md §1)"),
                );
            }
        }
        ok
    }

    /// E040 and E052: envelope ranges are ordered; airspeed is strictly positive.
    fn check_envelope(&mut self, ranges: &HashMap<&str, (Interval, Span)>) -> bool {
        let mut ok = true;
        if let Some(&(iv, span)) = ranges.get("alpha") {
            ok &= self.check_range_order(iv, span, "`alpha`");
        }
        if let Some(&(iv, span)) = ranges.get("airspeed") {
            if !self.check_range_order(iv, span, "`airspeed`") {
                return false;
            }
            if iv.min <= 0.0 {
                ok = false;
                let msg = if iv.contains(0.0) {
                    "the airspeed envelope includes 0 m/s".to_string()
                } else {
                    format!(
                        "the airspeed envelope is not positive: {} .. {} m/s",
                        iv.min, iv.max
                    )
                };
                self.emit(
                    Diag::error("E052", msg)
                        .at(span, "minimum airspeed must be above 0")
                        .help("the attitude gains divide by Va²; a fixed wing needs airspeed, e.g. `airspeed 12 .. 30 m/s`"),
                );
            }
        }
        ok
    }

    // --------------------------------------------------------------- limits

    /// Blocks of one kind; E011 if a single-instance block appears twice.
    fn blocks<'a>(&mut self, c: &'a Controller, kind: &str) -> Vec<&'a Block> {
        c.sections
            .iter()
            .filter_map(|s| match s {
                Section::Block(b) if b.kind.name == kind => Some(b),
                _ => None,
            })
            .collect()
    }

    fn single_block<'a>(&mut self, c: &'a Controller, kind: &str) -> Option<&'a Block> {
        let blocks = self.blocks(c, kind);
        for b in blocks.iter().skip(1) {
            self.emit(
                Diag::error("E011", format!("duplicate `{kind}` block"))
                    .at(b.kind.span, "defined again here")
                    .also(blocks[0].kind.span, "first defined here")
                    .help("merge the two blocks"),
            );
        }
        for b in &blocks {
            if let Some(n) = &b.name {
                self.emit(
                    Diag::error("E019", format!("`{kind}` takes no name"))
                        .at(n.span, "unexpected name")
                        .help(format!("write `{kind} {{ … }}`")),
                );
            }
        }
        blocks.first().copied()
    }

    /// The limits block; a thrust below the weight goes to `below_weight`
    /// (W001, emitted only where thrust must carry the weight).
    fn limits(
        &mut self,
        c: &Controller,
        plant: Option<&model::Plant>,
        below_weight: &mut Option<Diag>,
    ) -> Option<model::Limits> {
        let Some(b) = self.single_block(c, "limits") else {
            self.emit(
                Diag::error("E017", "missing `limits` block")
                    .at(c.name.span, "controller without actuator limits")
                    .help("add `limits { thrust 0 .. 270 N  aileron ±0.92 rad  elevator ±0.92 rad  rudder ±0.92 rad }`"),
            );
            return None;
        };
        let names: Vec<&str> = LIMITS.iter().map(|l| l.0).collect();
        let known: Vec<&Setting> = b
            .settings
            .iter()
            .filter(|s| self.check_known(&s.key, &names, "limit", "limits"))
            .collect();
        let seen = self.check_duplicate_settings(&known, "limit");
        let mut got: HashMap<&str, Interval> = HashMap::new();
        for &(name, kind) in LIMITS {
            if let Some(s) = seen.get(name) {
                if let Some(iv) = self.expect_range(s, kind) {
                    if self.check_range_order(iv, s.value.span(), &format!("`{name}`")) {
                        got.insert(name, iv);
                    }
                }
            }
        }
        let missing: Vec<&str> = names
            .iter()
            .copied()
            .filter(|n| !seen.contains_key(n))
            .collect();
        if !missing.is_empty() {
            self.emit(
                Diag::error("E017", format!("missing limits {}", list(&missing)))
                    .at(b.kind.span, format!("{} missing", missing.len()))
                    .help("every actuator needs a range: thrust in N, surfaces in rad or deg"),
            );
        }
        if let (Some(p), Some(t), Some(s)) = (plant, got.get("thrust"), seen.get("thrust")) {
            *below_weight = thrust_below_weight(p, *t, s.value.span());
        }
        Some(model::Limits {
            thrust: *got.get("thrust")?,
            aileron: *got.get("aileron")?,
            elevator: *got.get("elevator")?,
            rudder: *got.get("rudder")?,
        })
    }

    /// `rate_limits { aileron 5 rad/s … thrust 500 N/s }`: optional, each entry
    /// optional and positive (E056). The controller never commands a change
    /// faster than the limit (docs/model.md §3.6).
    fn rate_limits(&mut self, c: &Controller) -> Option<model::RateLimits> {
        let Some(b) = self.single_block(c, "rate_limits") else {
            return Some(model::RateLimits::default());
        };
        let names = ["thrust", "aileron", "elevator", "rudder"];
        let known: Vec<&Setting> = b
            .settings
            .iter()
            .filter(|s| self.check_known(&s.key, &names, "rate limit", "rate limits"))
            .collect();
        let seen = self.check_duplicate_settings(&known, "rate limit");
        let mut ok = true;
        let mut got = [None; 4];
        for (i, name) in names.iter().enumerate() {
            let Some(s) = seen.get(name) else { continue };
            let kind = if i == 0 {
                Kind::ForceRate
            } else {
                Kind::AngularRate
            };
            match self.expect_number(s, kind) {
                Some(v) if v > 0.0 => got[i] = Some(v),
                Some(v) => {
                    ok = false;
                    self.emit(
                        Diag::error("E056", format!("rate limit of `{name}` must be positive, found {v}"))
                            .at(s.value.span(), "not positive")
                            .help("a rate limit is how fast the actuator can move; leave the entry out for no limit"),
                    );
                }
                None => ok = false,
            }
        }
        ok.then_some(model::RateLimits {
            thrust: got[0],
            aileron: got[1],
            elevator: got[2],
            rudder: got[3],
        })
    }

    // ----------------------------------------------------------- rule bases

    fn rule_bases(&mut self, c: &Controller) -> Vec<(String, Option<model::RuleBase>, Span)> {
        self.rule_bases_of(c.sections.iter().filter_map(|s| match s {
            Section::RuleBase(rb) => Some(rb),
            _ => None,
        }))
    }

    /// E003 and the rule bases of a rule-base file: rule bases only, at
    /// least one (`None` when any fails its checks).
    pub(crate) fn rule_base_file(
        &mut self,
        file: &File,
        fid: usize,
    ) -> Option<Vec<model::RuleBase>> {
        let mut ok = true;
        for item in &file.items {
            let at = match item {
                Item::Controller(c) => c.name.span,
                Item::Plant(p) => p.name.span,
                Item::Environment(e) => e.name.span,
                Item::RuleBase(_) => continue,
            };
            ok = false;
            self.emit(
                Diag::error("E003", "a rule-base file holds rule bases and nothing else")
                    .at(at, "not a rule base")
                    .help("put controllers, plants and environments in files of their own"),
            );
        }
        let rule_bases = self.rule_bases_of(file.items.iter().filter_map(|i| match i {
            Item::RuleBase(rb) => Some(rb),
            _ => None,
        }));
        if rule_bases.is_empty() {
            self.emit(
                Diag::error("E003", "no rule base in this file")
                    .at(Span { file: fid, start: 0, end: 0 }, "expected `rulebase name { … }`")
                    .help("a rule-base file is one or more `rulebase name { input … output … rules … }`"),
            );
            return None;
        }
        let checked: Option<Vec<model::RuleBase>> =
            rule_bases.into_iter().map(|(_, rb, _)| rb).collect();
        checked.filter(|_| ok)
    }

    fn rule_bases_of<'a>(
        &mut self,
        asts: impl Iterator<Item = &'a RuleBaseAst>,
    ) -> Vec<(String, Option<model::RuleBase>, Span)> {
        let mut out: Vec<(String, Option<model::RuleBase>, Span)> = Vec::new();
        for rb in asts {
            if let Some((_, _, first)) = out.iter().find(|(n, _, _)| *n == rb.name.name) {
                self.emit(
                    Diag::error("E011", format!("duplicate rule base `{}`", rb.name.name))
                        .at(rb.name.span, "defined again here")
                        .also(*first, "first defined here")
                        .help("give each rule base its own name"),
                );
                continue;
            }
            if out.len() == MAX_RULE_BASES {
                self.emit(
                    Diag::error("E036", format!("more than {MAX_RULE_BASES} rule bases"))
                        .at(rb.name.span, "one too many")
                        .help("six surfaces need at most six rule bases"),
                );
                break;
            }
            let lowered = self.rule_base(rb);
            out.push((rb.name.name.clone(), lowered, rb.name.span));
        }
        out
    }

    fn rule_base(&mut self, rb: &RuleBaseAst) -> Option<model::RuleBase> {
        let mut inputs: Vec<&UniverseAst> = Vec::new();
        let mut inputs_ok = true;
        let mut output: Option<&UniverseAst> = None;
        let mut rules: Option<&RulesAst> = None;
        let mut settings: Vec<&Setting> = Vec::new();
        for item in &rb.items {
            match item {
                RuleBaseItem::Universe(u) if u.is_input => {
                    inputs_ok &= self.rule_base_input(rb, &mut inputs, u)
                }
                RuleBaseItem::Universe(u) => match output {
                    Some(first) => self.emit(
                        Diag::error(
                            "E011",
                            format!("duplicate `output` in rule base `{}`", rb.name.name),
                        )
                        .at(u.keyword, "defined again here")
                        .also(first.keyword, "first defined here")
                        .help("a rule base has one output"),
                    ),
                    None => output = Some(u),
                },
                RuleBaseItem::Rules(r) => match rules {
                    Some(first) => self.emit(
                        Diag::error(
                            "E011",
                            format!("duplicate `rules` in rule base `{}`", rb.name.name),
                        )
                        .at(r.span, "defined again here")
                        .also(first.span, "first defined here")
                        .help("put all rules in one `rules { … }`"),
                    ),
                    None => rules = Some(r),
                },
                RuleBaseItem::Setting(s) => {
                    if self.check_known(
                        &s.key,
                        RULEBASE_SETTINGS,
                        "rule-base setting",
                        "rule-base settings",
                    ) {
                        settings.push(s);
                    }
                }
            }
        }
        let seen = self.check_duplicate_settings(&settings, "setting");
        let defuzzifier = match seen.get("defuzzify") {
            Some(s) => self.check_keyword(s, DEFUZZIFIERS).map(|d| match d {
                "centroid" => model::Defuzzifier::Centroid,
                _ => model::Defuzzifier::CenterOfAverage,
            }),
            None => Some(model::Defuzzifier::CenterOfAverage),
        };
        let and = match seen.get("and") {
            Some(s) => self.check_keyword(s, CONJUNCTIONS).map(|d| match d {
                "product" => model::Conjunction::Product,
                _ => model::Conjunction::Min,
            }),
            None => Some(model::Conjunction::Min),
        };
        if let Some(s) = seen.get("allow") {
            if let Some(code) = self.check_keyword(s, RULEBASE_LINTS) {
                self.allowed_lints.push((rb.name.name.clone(), code));
            }
        }
        for (slot, what) in [
            (inputs.is_empty(), "input"),
            (output.is_none(), "output"),
            (rules.is_none(), "rules"),
        ] {
            if slot {
                let example = match what {
                    "input" => "input s in -1 .. 1 { NB NM NS ZE PS PM PB }",
                    "output" => "output u in -1 .. 1 { NB NM NS ZE PS PM PB }",
                    _ => "rules { NB -> NB  …  PB -> PB }",
                };
                self.emit(
                    Diag::error(
                        "E018",
                        format!("rule base `{}` has no `{what}`", rb.name.name),
                    )
                    .at(rb.name.span, format!("missing `{what}`"))
                    .help(format!("add `{example}`")),
                );
            }
        }
        let checked: Vec<Option<model::Universe>> =
            inputs.iter().map(|u| self.universe(u)).collect();
        let output_u = output.and_then(|u| self.universe(u));
        let checked: Vec<model::Universe> = checked.into_iter().collect::<Option<_>>()?;
        let (output_ast, output_u, rules_ast) = (output?, output_u?, rules?);
        if !inputs_ok {
            return None;
        }
        let (and, defuzzifier) = (and?, defuzzifier?);
        let pairs: Vec<(&UniverseAst, &model::Universe)> =
            inputs.iter().copied().zip(&checked).collect();
        let cells = self.check_rules(rb, &pairs, (output_ast, &output_u), rules_ast)?;
        let mut checked = checked.into_iter();
        let model_rb = model::RuleBase {
            name: rb.name.name.clone(),
            input: checked.next()?,
            rate: checked.next(),
            output: output_u,
            rules: cells.cells.clone(),
            and,
            defuzzifier,
        };
        if !self.check_gaps(&model_rb, &inputs) {
            return None;
        }
        if model_rb.rate.is_some() {
            if !self.check_monotone(&model_rb, &cells) {
                return None;
            }
            self.lint_two_input(&model_rb, rb, &cells);
        }
        if !self.check_sector(&model_rb, rb, &cells) {
            return None;
        }
        Some(model_rb)
    }

    /// E011: a rule base has one input, or two of different names (the
    /// surface and its rate, docs/fuzzy.md).
    fn rule_base_input<'a>(
        &mut self,
        rb: &RuleBaseAst,
        inputs: &mut Vec<&'a UniverseAst>,
        u: &'a UniverseAst,
    ) -> bool {
        if let Some(first) = inputs.iter().find(|f| f.name.name == u.name.name) {
            let first = first.name.span;
            self.emit(
                Diag::error(
                    "E011",
                    format!(
                        "duplicate input `{}` in rule base `{}`",
                        u.name.name, rb.name.name
                    ),
                )
                .at(u.name.span, "defined again here")
                .also(first, "first defined here")
                .help("give the two inputs different names, e.g. `s` and `ds`"),
            );
            false
        } else if inputs.len() == 2 {
            let first = inputs[0].keyword;
            self.emit(
                Diag::error(
                    "E011",
                    format!("a third `input` in rule base `{}`", rb.name.name),
                )
                .at(u.keyword, "one input too many")
                .also(first, "the first input")
                .help("a rule base has one input (s) or two (s and its rate ṡ)"),
            );
            false
        } else {
            inputs.push(u);
            true
        }
    }

    fn universe(&mut self, u: &UniverseAst) -> Option<model::Universe> {
        let what = format!("universe `{}`", u.name.name);
        let range = self.range(&u.range, Kind::Dimensionless, &what)?;
        if !self.check_range_order(range, u.range.span(), &what) {
            return None;
        }
        if !self.check_term_form(u) || !self.check_term_limit(u) {
            return None;
        }
        let names_ok = self.check_duplicate_terms(u);
        let terms = if u.terms.iter().all(|t| t.tri.is_none()) {
            if !self.check_term_count(u) {
                return None;
            }
            even_terms(u, range)
        } else {
            let mut terms = Vec::new();
            let mut ok = true;
            for t in &u.terms {
                let Some(tri) = &t.tri else { continue };
                let v: Vec<Option<f64>> = tri.iter().map(|n| self.check_finite(n)).collect();
                let (Some(a), Some(b), Some(c)) = (v[0], v[1], v[2]) else {
                    ok = false;
                    continue;
                };
                ok &= self.check_triangle(t, a, b, c);
                terms.push(model::Term {
                    name: t.name.name.clone(),
                    a,
                    b,
                    c,
                });
            }
            if !ok {
                return None;
            }
            if !self.check_term_order(u, &terms) {
                return None;
            }
            terms
        };
        if !names_ok {
            return None;
        }
        Some(model::Universe {
            name: u.name.name.clone(),
            range,
            terms,
        })
    }

    /// E033: terms are either all generated evenly or all given with `tri(…)`.
    fn check_term_form(&mut self, u: &UniverseAst) -> bool {
        let explicit = u.terms.iter().filter(|t| t.tri.is_some()).count();
        if explicit == 0 || explicit == u.terms.len() {
            return true;
        }
        let bare = u
            .terms
            .iter()
            .find(|t| t.tri.is_none())
            .map(|t| t.name.span)
            .unwrap_or(u.name.span);
        let given = u
            .terms
            .iter()
            .find(|t| t.tri.is_some())
            .map(|t| t.name.span)
            .unwrap_or(u.name.span);
        self.emit(
            Diag::error(
                "E033",
                format!(
                    "universe `{}` mixes generated and explicit terms",
                    u.name.name
                ),
            )
            .at(bare, "generated term")
            .also(given, "explicit term")
            .help("give every term a `tri(a, b, c)`, or none to space them evenly"),
        );
        false
    }

    /// E034: evenly generated terms come in an odd number ≥ 3 (a ZE term at the centre).
    fn check_term_count(&mut self, u: &UniverseAst) -> bool {
        let n = u.terms.len();
        if n >= 3 && n % 2 == 1 {
            return true;
        }
        self.emit(
            Diag::error("E034", format!("universe `{}` has {n} generated terms; expected an odd number ≥ 3", u.name.name))
                .at(u.name.span, format!("{n} terms"))
                .help("evenly spaced terms need a centre term: use 3, 5, 7 (the thesis), … terms, or give each a `tri(a, b, c)`"),
        );
        false
    }

    /// E035: at most [`MAX_TERMS`] terms per universe (the thesis uses 7); keeps
    /// the exact centroid and the sector check cheap on hostile input.
    fn check_term_limit(&mut self, u: &UniverseAst) -> bool {
        if u.terms.len() <= MAX_TERMS {
            return true;
        }
        self.emit(
            Diag::error(
                "E035",
                format!(
                    "universe `{}` has {} terms; at most {MAX_TERMS} are allowed",
                    u.name.name,
                    u.terms.len()
                ),
            )
            .at(u.name.span, "too many terms")
            .help("a switching term needs few terms: the thesis uses 7"),
        );
        false
    }

    /// E011: term names are unique within a universe.
    fn check_duplicate_terms(&mut self, u: &UniverseAst) -> bool {
        let mut ok = true;
        for (i, t) in u.terms.iter().enumerate() {
            if let Some(first) = u.terms[..i].iter().find(|f| f.name.name == t.name.name) {
                ok = false;
                self.emit(
                    Diag::error(
                        "E011",
                        format!(
                            "duplicate term `{}` in universe `{}`",
                            t.name.name, u.name.name
                        ),
                    )
                    .at(t.name.span, "defined again here")
                    .also(first.name.span, "first defined here")
                    .help("each term needs its own name"),
                );
            }
        }
        ok
    }

    /// E030: a triangle `tri(a, b, c)` needs `a ≤ b ≤ c` and `a < c`.
    fn check_triangle(&mut self, t: &TermAst, a: f64, b: f64, c: f64) -> bool {
        if a <= b && b <= c && a < c {
            return true;
        }
        self.emit(
            Diag::error(
                "E030",
                format!(
                    "triangle `{}` is tri({a}, {b}, {c}): not a ≤ b ≤ c",
                    t.name.name
                ),
            )
            .at(t.span, "corners out of order")
            .help("write tri(left foot, peak, right foot) with left < right"),
        );
        false
    }

    /// E031: terms are listed in order of their peaks (NB before NM …).
    fn check_term_order(&mut self, u: &UniverseAst, terms: &[model::Term]) -> bool {
        for i in 1..terms.len() {
            if terms[i].b < terms[i - 1].b {
                let (cur, prev) = (&u.terms[i], &u.terms[i - 1]);
                self.emit(
                    Diag::error(
                        "E031",
                        format!(
                            "terms out of order in universe `{}`: `{}` (peak {}) after `{}` (peak {})",
                            u.name.name, cur.name.name, terms[i].b, prev.name.name, terms[i - 1].b
                        ),
                    )
                    .at(cur.span, "peak left of the previous term's")
                    .also(prev.span, "previous term")
                    .help("list the terms from the most negative peak to the most positive"),
                );
                return false;
            }
        }
        true
    }

    // ------------------------------------------------------------- surfaces

    fn surfaces(
        &mut self,
        c: &Controller,
        rule_bases: &[(String, Option<model::RuleBase>, Span)],
        plant: Option<&model::Plant>,
    ) -> Option<[model::Surface; 6]> {
        let blocks = self.blocks(c, "surface");
        let mut by_channel: [Option<&Block>; 6] = [None; 6];
        for b in &blocks {
            let Some(name) = &b.name else {
                self.emit(
                    Diag::error("E018", "surface without a channel name")
                        .at(b.kind.span, "expected `surface x { … }`")
                        .help("channels: `x`, `y`, `z`, `roll`, `pitch`, `yaw`"),
                );
                continue;
            };
            let names: Vec<&str> = Channel::ALL.iter().map(|c| c.name()).collect();
            if !self.check_known(name, &names, "surface", "surfaces") {
                continue;
            }
            let ch = Channel::from_name(&name.name).expect("checked above") as usize;
            match by_channel[ch] {
                Some(first) => {
                    let first_span = first
                        .name
                        .as_ref()
                        .map(|n| n.span)
                        .unwrap_or(first.kind.span);
                    self.emit(
                        Diag::error("E011", format!("duplicate surface `{}`", name.name))
                            .at(name.span, "defined again here")
                            .also(first_span, "first defined here")
                            .help("each channel has one surface"),
                    );
                }
                None => by_channel[ch] = Some(b),
            }
        }
        self.check_missing_surfaces(c, &by_channel);
        let mut out: Vec<Option<model::Surface>> = Vec::new();
        for ch in Channel::ALL {
            out.push(by_channel[ch as usize].and_then(|b| self.surface(ch, b, rule_bases, plant)));
        }
        let v: Vec<model::Surface> = out.into_iter().collect::<Option<Vec<_>>>()?;
        v.try_into().ok()
    }

    /// E016: all six surfaces x y z roll pitch yaw are required.
    fn check_missing_surfaces(&mut self, c: &Controller, by_channel: &[Option<&Block>; 6]) {
        let missing: Vec<&str> = Channel::ALL
            .iter()
            .filter(|ch| by_channel[**ch as usize].is_none())
            .map(|ch| ch.name())
            .collect();
        if missing.is_empty() {
            return;
        }
        self.emit(
            Diag::error("E016", format!("missing surfaces {}", list(&missing)))
                .at(
                    c.name.span,
                    format!("{} of 6 surfaces missing", missing.len()),
                )
                .help(format!(
                    "add `surface {} {{ slope …  gain …  switch … }}`",
                    missing[0]
                )),
        );
    }

    fn surface(
        &mut self,
        ch: Channel,
        b: &Block,
        rule_bases: &[(String, Option<model::RuleBase>, Span)],
        plant: Option<&model::Plant>,
    ) -> Option<model::Surface> {
        let known: Vec<&Setting> = b
            .settings
            .iter()
            .filter(|s| {
                self.check_known(
                    &s.key,
                    SURFACE_SETTINGS,
                    "surface setting",
                    "surface settings",
                )
            })
            .collect();
        let seen = self.check_duplicate_settings(&known, "setting");
        let missing: Vec<&str> = SURFACE_REQUIRED
            .iter()
            .copied()
            .filter(|n| !seen.contains_key(n))
            .collect();
        let name_span = b.name.as_ref().map(|n| n.span).unwrap_or(b.kind.span);
        if !missing.is_empty() {
            self.emit(
                Diag::error("E018", format!("surface `{}` has no {}", ch.name(), list(&missing)))
                    .at(name_span, format!("missing {}", list(&missing)))
                    .help("a surface needs `slope c`, `gain k` and `switch sign|sat(w)|tanh(eps)|fuzzy(rulebase, scale s)`"),
            );
        }
        let position = ch.is_position();
        let (gain_kind, rate_kind) = if position {
            (Kind::Force, Kind::Speed)
        } else {
            (Kind::Angle, Kind::AngularRate)
        };
        let slope = seen.get("slope").and_then(|s| {
            let v = self.expect_number(s, Kind::Frequency)?;
            self.check_slope(ch, v, s.value.span()).then_some(v)
        });
        let gain = seen.get("gain").and_then(|s| {
            let k = self.expect_number(s, gain_kind)?;
            match plant {
                Some(p) => self
                    .check_reachability(p, ch, k, s.value.span())
                    .then_some(k),
                None => Some(k),
            }
        });
        let law = seen
            .get("switch")
            .and_then(|s| self.switching_law(s, rate_kind, rule_bases));
        let integral = self.integral(ch, &seen, rate_kind, name_span);
        let input_filter = self.filter_corner(&seen, "input_filter");
        Some(model::Surface {
            channel: ch,
            slope: slope?,
            gain: gain?,
            law: law?,
            integral: integral?,
            input_filter: input_filter.ok()?,
        })
    }

    /// An optional filter corner `key ω` (rad/s or 1/s), positive (E053):
    /// `Ok(None)` when absent, `Err(())` when written but invalid (reported).
    fn filter_corner(&mut self, seen: &Seen<'_>, key: &str) -> Result<Option<f64>, ()> {
        let Some(s) = seen.get(key) else {
            return Ok(None);
        };
        match self.expect_number(s, Kind::Frequency) {
            Some(w) if self.check_law_parameter(key, w, s.value.span()) => Ok(Some(w)),
            _ => Err(()),
        }
    }

    /// `alpha_protection k` and `alpha_protection_lead τ` (docs/model.md
    /// §3.4): positive (E053), with the lift allocation and the lead only
    /// with the protection (E054).
    fn alpha_protection(
        &mut self,
        seen: &Seen<'_>,
        allocation: model::Allocation,
    ) -> Result<(Option<f64>, Option<f64>), ()> {
        let mut ok = true;
        let mut positive = |this: &mut Self, key: &str, kind: Kind| match seen.get(key) {
            None => None,
            Some(s) => match this.expect_number(s, kind) {
                Some(v) if v > 0.0 => Some(v),
                Some(v) => {
                    ok = false;
                    this.emit(
                        Diag::error("E053", format!("`{key}` must be positive, found {v}"))
                            .at(s.value.span(), "not positive")
                            .help(format!("a gain or lead ≤ 0 protects nothing: leave `{key}` out instead (docs/model.md §3.4)")),
                    );
                    None
                }
                None => {
                    ok = false;
                    None
                }
            },
        };
        let gain = positive(self, "alpha_protection", Kind::Dimensionless);
        let lead = positive(self, "alpha_protection_lead", Kind::Time);
        if let (Some(s), None) = (
            seen.get("alpha_protection_lead"),
            seen.get("alpha_protection"),
        ) {
            ok = false;
            self.emit(
                Diag::error("E054", "conflicting options: a lead without protection")
                    .at(s.value.span(), "leads `alpha_protection`, which is off")
                    .help("add `alpha_protection k` or drop `alpha_protection_lead`"),
            );
        }
        if let (model::Allocation::Thesis, Some(ap)) = (allocation, seen.get("alpha_protection")) {
            ok = false;
            let mut d = Diag::error(
                "E054",
                "conflicting options: allocation and alpha protection",
            )
            .at(
                ap.value.span(),
                "only the lift allocation has an α to protect",
            );
            if let Some(a) = seen.get("allocation") {
                d = d.also(a.value.span(), "allocation chosen here");
            }
            self.emit(d.help("use `allocation lift`, or drop `alpha_protection`"));
        }

        if ok {
            Ok((gain, lead))
        } else {
            Err(())
        }
    }

    /// `integral c_i` and `integral_limit B` (docs/model.md §3.1): both or
    /// neither (E018), c_i > 0 and B > 0 (E055). `Some(None)` = no integral.
    fn integral(
        &mut self,
        ch: Channel,
        seen: &Seen<'_>,
        rate_kind: Kind,
        name_span: Span,
    ) -> Option<Option<model::Integral>> {
        let (gain, limit) = (seen.get("integral"), seen.get("integral_limit"));
        if gain.is_none() && limit.is_none() {
            return Some(None);
        }
        let unit = if rate_kind == Kind::Speed {
            "m/s"
        } else {
            "rad/s"
        };
        let (Some(gs), Some(ls)) = (gain, limit) else {
            let (have, lacks, span) = match (gain, limit) {
                (Some(g), None) => ("integral", "integral_limit", g.key.span),
                (None, Some(l)) => ("integral_limit", "integral", l.key.span),
                _ => ("integral", "integral_limit", name_span),
            };
            self.emit(
                Diag::error(
                    "E018",
                    format!("surface `{}` has `{have}` but no `{lacks}`", ch.name()),
                )
                .at(span, format!("needs `{lacks}`"))
                .help(format!(
                    "an integral surface needs both: `integral 0.5  integral_limit 1 {unit}` (c_i in 1/s², the bound on |c_i ∫e| in {unit})"
                )),
            );
            return None;
        };
        let g = self.expect_number(gs, Kind::FrequencySquared);
        let l = self.expect_number(ls, rate_kind);
        let mut ok = true;
        for (v, s, what) in [(g, gs, "integral"), (l, ls, "integral_limit")] {
            if let Some(v) = v {
                if v <= 0.0 {
                    ok = false;
                    self.emit(
                        Diag::error("E055", format!("`{what}` of surface `{}` must be positive, found {v}", ch.name()))
                            .at(s.value.span(), "not positive")
                            .help(if what == "integral" {
                                "s = ė + c e + c_i ∫e: on s = 0 the error decays only for c_i > 0 (and c² > 4 c_i for no overshoot)".to_string()
                            } else {
                                format!("the bound on |c_i ∫e| is a positive {unit}; drop both settings for no integral")
                            }),
                    );
                }
            }
        }
        let (g, l) = (g?, l?);
        ok.then_some(Some(model::Integral { gain: g, limit: l }))
    }

    /// E041: the surface slope c must be positive (s = ė + c·e Hurwitz).
    fn check_slope(&mut self, ch: Channel, c: f64, span: Span) -> bool {
        if c > 0.0 {
            return true;
        }
        self.emit(
            Diag::error(
                "E041",
                format!(
                    "slope of surface `{}` must be positive, found {c}",
                    ch.name()
                ),
            )
            .at(span, "not positive")
            .help("on s = 0 the error obeys ė = −c·e, which decays only for c > 0"),
        );
        false
    }

    /// E043 (g = 0 or changing sign over the envelope), E042 (g·k ≤ 0):
    /// reachability needs g·k > 0 at both ends of the airspeed envelope
    /// (docs/model.md §3.1; docs/corrections.md item 18: k_roll > 0 for the Aerosonde).
    fn check_reachability(&mut self, p: &model::Plant, ch: Channel, k: f64, span: Span) -> bool {
        let (va0, va1) = (p.envelope.airspeed.min, p.envelope.airspeed.max);
        let (g0, g1) = (p.input_gain(ch, va0), p.input_gain(ch, va1));
        let unit = if ch.is_position() { "1/kg" } else { "1/s²" };
        let range = format!(
            "g = {} … {} {unit} over airspeed {} … {} m/s",
            signed(g0),
            signed(g1),
            plain(va0),
            plain(va1)
        );
        if !(g0.is_finite() && g1.is_finite()) || g0 == 0.0 || g1 == 0.0 || (g0 > 0.0) != (g1 > 0.0)
        {
            self.emit(
                Diag::error(
                    "E043",
                    format!("channel `{}` is not controllable: {range}", ch.name()),
                )
                .at(span, "no gain sign can satisfy g·k > 0")
                .help(control_derivative_help(ch)),
            );
            return false;
        }
        if g0 * k > 0.0 {
            return true;
        }
        let want = if g0 > 0.0 { "> 0" } else { "< 0" };
        let problem = if k == 0.0 {
            "is zero"
        } else {
            "has the wrong sign"
        };
        let mut d = Diag::error(
            "E042",
            format!(
                "gain of surface `{}` {problem}: g·k must be > 0",
                ch.name()
            ),
        )
        .at(span, format!("k = {}, needs k {want}", plain(k)))
        .note(range)
        .help(if k == 0.0 {
            // -k would be "-0", which is zero again: say what is needed.
            format!(
                "a zero gain has no reaching term, so the surface is never reached: write a gain {want} (reachability, docs/model.md §3.1)"
            )
        } else {
            format!(
                "write the gain as {} (reachability, docs/model.md §3.1)",
                plain(-k)
            )
        });
        if ch == Channel::Roll {
            d = d.note("the thesis claims k_roll < 0; that is wrong (docs/corrections.md item 18): g_phi2 > 0");
        }
        self.emit(d);
        false
    }

    fn switching_law(
        &mut self,
        s: &Setting,
        rate_kind: Kind,
        rule_bases: &[(String, Option<model::RuleBase>, Span)],
    ) -> Option<model::SwitchingLaw> {
        let Value::Call(c) = &s.value else {
            self.check_value_shape(
                s,
                "a switching law `sign`, `sat(w)`, `tanh(eps)` or `fuzzy(rulebase, scale s)`",
            );
            return None;
        };
        if !self.check_known(&c.name, SWITCH_LAWS, "switching law", "switching laws") {
            return None;
        }
        let args = c.args.as_deref().unwrap_or(&[]);
        match c.name.name.as_str() {
            "sign" => {
                if c.args.is_some() {
                    self.bad_args(c, "`sign` takes no arguments");
                    return None;
                }
                Some(model::SwitchingLaw::Sign)
            }
            "sat" | "tanh" => {
                let key = if c.name.name == "sat" { "width" } else { "eps" };
                let [arg] = args else {
                    self.bad_args(
                        c,
                        &format!(
                            "`{}` takes one argument: `{}({key} …)`",
                            c.name.name, c.name.name
                        ),
                    );
                    return None;
                };
                let q = self.law_arg(c, arg, key)?;
                let v = self.quantity(q, rate_kind, &format!("`{key}`"))?;
                if !self.check_law_parameter(key, v, q.span) {
                    return None;
                }
                Some(if key == "width" {
                    model::SwitchingLaw::Sat { width: v }
                } else {
                    model::SwitchingLaw::Tanh { eps: v }
                })
            }
            _ => {
                let (rb_arg, scale_arg, rate_args) = match args {
                    [rb, scale, rate @ ..] if rate.len() <= 2 => (rb, scale, rate),
                    _ => {
                        self.bad_args(
                            c,
                            "`fuzzy` takes a rule base and a scale: `fuzzy(seven, scale 1)`",
                        );
                        return None;
                    }
                };
                let (Some(rb_name), None) = (&rb_arg.key, &rb_arg.value) else {
                    self.bad_args(c, "the first argument of `fuzzy` is a rule base name");
                    return None;
                };
                let q = self.law_arg(c, scale_arg, "scale");
                let rb = self.check_rule_base_ref(rb_name, rule_bases);
                let v = self.quantity(q?, rate_kind, "`scale`")?;
                if !self.check_law_parameter("scale", v, q?.span) {
                    return None;
                }
                let rb = rb??;
                let rate = self.check_rate_scale(c, &rb, rate_args, rate_kind)?;
                Some(model::SwitchingLaw::Fuzzy {
                    rule_base: Box::new(rb),
                    scale: v,
                    rate,
                })
            }
        }
    }

    /// E019 / E053: a two-input rule base takes `rate_scale`, in the units
    /// of ṡ (m/s² or rad/s²), and optionally `rate_filter`, the corner of
    /// the ṡ estimate's low-pass (rad/s); a one-input one takes neither.
    fn check_rate_scale(
        &mut self,
        c: &Call,
        rb: &model::RuleBase,
        rate_args: &[Arg],
        rate_kind: Kind,
    ) -> Option<Option<model::FuzzyRate>> {
        match (&rb.rate, rate_args) {
            (None, []) => Some(None),
            (None, _) => {
                self.bad_args(
                    c,
                    &format!(
                        "rule base `{}` has one input: `rate_scale` is for two-input rule bases",
                        rb.name
                    ),
                );
                None
            }
            (Some(rate), []) => {
                self.wrong_args(c, "missing `rate_scale`", &format!("rule base `{}` has two inputs: add `rate_scale …`, the ṡ that maps to the edge of `{}`'s universe", rb.name, rate.name));
                None
            }
            (Some(_), [arg, filter @ ..]) => {
                let q = self.law_arg(c, arg, "rate_scale")?;
                let kind = if rate_kind == Kind::Speed {
                    Kind::Acceleration
                } else {
                    Kind::AngularAcceleration
                };
                let v = self.quantity(q, kind, "`rate_scale`")?;
                if !self.check_law_parameter("rate_scale", v, q.span) {
                    return None;
                }
                let mut rate = model::FuzzyRate {
                    scale: v,
                    filter: model::FuzzyRate::DEFAULT_FILTER,
                };
                if let [f] = filter {
                    let q = self.law_arg(c, f, "rate_filter")?;
                    let w = self.quantity(q, Kind::Frequency, "`rate_filter`")?;
                    if !self.check_law_parameter("rate_filter", w, q.span) {
                        return None;
                    }
                    rate.filter = w;
                }
                Some(Some(rate))
            }
        }
    }

    /// `0.5` or `key 0.5`.
    fn law_arg<'a>(&mut self, c: &Call, arg: &'a Arg, key: &str) -> Option<&'a Quantity> {
        match (&arg.key, &arg.value) {
            (None, Some(q)) => Some(q),
            (Some(k), Some(q)) if k.name == key => Some(q),
            (Some(k), Some(_)) => {
                self.emit(
                    Diag::error(
                        "E019",
                        format!("unknown argument `{}` of `{}`", k.name, c.name.name),
                    )
                    .at(k.span, format!("expected `{key}`"))
                    .help(format!("write `{key} …` or just the number")),
                );
                None
            }
            _ => {
                self.bad_args(c, &format!("expected a number for `{key}`"));
                None
            }
        }
    }

    /// E019 for a switching law called with the wrong arguments.
    fn bad_args(&mut self, c: &Call, help: &str) {
        self.wrong_args(c, "unexpected arguments", help);
    }

    /// E019 with the label saying what is wrong (e.g. an argument missing).
    fn wrong_args(&mut self, c: &Call, label: &str, help: &str) {
        self.emit(
            Diag::error("E019", format!("wrong arguments for `{}`", c.name.name))
                .at(c.span, label)
                .help(help.to_string()),
        );
    }

    /// E012: `fuzzy(name, …)` names a declared rule base. Returns `Some(None)`
    /// when it exists but failed its own checks.
    fn check_rule_base_ref(
        &mut self,
        name: &Ident,
        rule_bases: &[(String, Option<model::RuleBase>, Span)],
    ) -> Option<Option<model::RuleBase>> {
        if let Some((_, rb, _)) = rule_bases.iter().find(|(n, _, _)| *n == name.name) {
            return Some(rb.clone());
        }
        let names: Vec<&str> = rule_bases.iter().map(|(n, _, _)| n.as_str()).collect();
        let help = if names.is_empty() {
            "declare it: `rulebase name { input … output … rules { … } }`".to_string()
        } else {
            help_known(&name.name, &names, "the rule bases")
        };
        self.emit(
            Diag::error("E012", format!("unknown rule base `{}`", name.name))
                .at(name.span, "no rule base of this name")
                .help(help),
        );
        None
    }

    /// E053: boundary-layer width, tanh ε, fuzzy scale and filter ω are positive.
    fn check_law_parameter(&mut self, what: &str, v: f64, span: Span) -> bool {
        if v > 0.0 {
            return true;
        }
        self.emit(
            Diag::error("E053", format!("`{what}` must be positive, found {v}"))
                .at(span, "not positive")
                .help(format!("the law divides by `{what}`")),
        );
        false
    }

    // -------------------------------------------------------------- options

    fn options(&mut self, c: &Controller) -> Option<model::Options> {
        let block = self.single_block(c, "options");
        let settings: Vec<&Setting> = block
            .map(|b| {
                b.settings
                    .iter()
                    .filter(|s| self.check_known(&s.key, OPTIONS, "option", "options"))
                    .collect()
            })
            .unwrap_or_default();
        let seen = self.check_duplicate_settings(&settings, "option");
        let mut ok = true;
        let allocation = match seen.get("allocation") {
            Some(s) => match self.check_keyword(s, &["thesis", "lift"]) {
                Some("lift") => model::Allocation::Lift,
                Some(_) => model::Allocation::Thesis,
                None => {
                    ok = false;
                    model::Allocation::Thesis
                }
            },
            None => model::Allocation::Thesis,
        };
        let compensate = match seen.get("compensate") {
            Some(s) => self.compensation(s).unwrap_or_else(|| {
                ok = false;
                model::Compensation {
                    position: false,
                    attitude: false,
                }
            }),
            None => model::Compensation {
                position: false,
                attitude: false,
            },
        };
        let reference_derivatives = match seen.get("reference_derivatives") {
            Some(s) => self.reference_derivatives(s).unwrap_or_else(|| {
                ok = false;
                model::ReferenceDerivatives::Zero
            }),
            None => model::ReferenceDerivatives::Zero,
        };
        let default_roll = match allocation {
            model::Allocation::Lift => model::RollReference::CoordinatedTurn,
            model::Allocation::Thesis => model::RollReference::Zero,
        };
        let flight_path = match seen.get("flight_path") {
            Some(s) => match self.check_keyword(s, &["ground", "air"]) {
                Some("air") => model::FlightPath::Air,
                Some(_) => model::FlightPath::Ground,
                None => {
                    ok = false;
                    model::FlightPath::Ground
                }
            },
            None => model::FlightPath::Ground,
        };
        let [allocation_filter, airspeed_filter] =
            ["allocation_filter", "airspeed_filter"].map(|key| {
                self.filter_corner(&seen, key).unwrap_or_else(|()| {
                    ok = false;
                    None
                })
            });
        let (alpha_protection, alpha_protection_lead) = self
            .alpha_protection(&seen, allocation)
            .unwrap_or_else(|()| {
                ok = false;
                (None, None)
            });
        let roll_reference = match seen.get("roll_reference") {
            Some(s) => match self.check_keyword(s, &["zero", "trajectory", "coordinated_turn"]) {
                Some("zero") => model::RollReference::Zero,
                Some("trajectory") => model::RollReference::Trajectory,
                Some(_) => model::RollReference::CoordinatedTurn,
                None => {
                    ok = false;
                    default_roll
                }
            },
            None => default_roll,
        };
        if let (model::FlightPath::Air, model::Allocation::Thesis, Some(fp)) =
            (flight_path, allocation, seen.get("flight_path"))
        {
            ok = false;
            let mut d = Diag::error("E054", "conflicting options: allocation and flight path").at(
                fp.value.span(),
                "only the lift allocation splits along a flight path",
            );
            if let Some(a) = seen.get("allocation") {
                d = d.also(a.value.span(), "allocation chosen here");
            }
            self.emit(d.help("use `allocation lift`, or drop `flight_path`"));
        }
        if ok {
            ok = self.check_option_conflicts(allocation, roll_reference, &seen);
            self.check_ignored_compensation(allocation, compensate, &seen);
        }
        ok.then_some(model::Options {
            allocation,
            compensate,
            reference_derivatives,
            roll_reference,
            flight_path,
            allocation_filter,
            airspeed_filter,
            alpha_protection,
            alpha_protection_lead,
        })
    }

    /// `none`, `model`, `model(position)`, `model(attitude)`, `model(position, attitude)`.
    fn compensation(&mut self, s: &Setting) -> Option<model::Compensation> {
        let Value::Call(c) = &s.value else {
            self.check_value_shape(s, "`none` or `model`");
            return None;
        };
        match (c.name.name.as_str(), &c.args) {
            ("none", None) => Some(model::Compensation {
                position: false,
                attitude: false,
            }),
            ("model", None) => Some(model::Compensation {
                position: true,
                attitude: true,
            }),
            ("model", Some(args)) => {
                let mut comp = model::Compensation {
                    position: false,
                    attitude: false,
                };
                for a in args {
                    let key = match (&a.key, &a.value) {
                        (Some(k), None) => k,
                        _ => {
                            self.bad_args(c, "write `model(position)`, `model(attitude)` or `model(position, attitude)`");
                            return None;
                        }
                    };
                    match key.name.as_str() {
                        "position" => comp.position = true,
                        "attitude" => comp.attitude = true,
                        _ => {
                            self.emit(
                                Diag::error(
                                    "E014",
                                    format!("unknown loop `{}` in `compensate model(…)`", key.name),
                                )
                                .at(key.span, "not a loop")
                                .help(help_known(
                                    &key.name,
                                    &["position", "attitude"],
                                    "the loops",
                                )),
                            );
                            return None;
                        }
                    }
                }
                Some(comp)
            }
            _ => {
                self.check_keyword(s, &["none", "model"]);
                None
            }
        }
    }

    /// `zero` or `filter(omega 30 rad/s)`.
    fn reference_derivatives(&mut self, s: &Setting) -> Option<model::ReferenceDerivatives> {
        let Value::Call(c) = &s.value else {
            self.check_value_shape(s, "`zero` or `filter(omega …)`");
            return None;
        };
        match (c.name.name.as_str(), c.args.as_deref()) {
            ("zero", None) => Some(model::ReferenceDerivatives::Zero),
            ("filter", Some(args)) if !args.is_empty() => {
                // `filter(omega W)` for all three angles, then optional
                // `roll W`, `pitch W`, `yaw W` overrides.
                let q = self.law_arg(c, &args[0], "omega")?;
                let w = self.quantity(q, Kind::Frequency, "`omega`")?;
                if !self.check_law_parameter("omega", w, q.span) {
                    return None;
                }
                let mut omega = [w; 3];
                let mut ok = true;
                let mut seen_angle = [false; 3];
                for a in &args[1..] {
                    let (Some(k), Some(q)) = (&a.key, &a.value) else {
                        self.bad_args(c, "write `filter(omega 30 rad/s)` or `filter(omega 30 rad/s, yaw 5 rad/s)`");
                        return None;
                    };
                    let Some(i) = ["roll", "pitch", "yaw"].iter().position(|n| *n == k.name) else {
                        self.emit(
                            Diag::error(
                                "E014",
                                format!("unknown angle `{}` in `filter(…)`", k.name),
                            )
                            .at(k.span, "not an attitude angle")
                            .help(help_known(
                                &k.name,
                                &["roll", "pitch", "yaw"],
                                "the angles",
                            )),
                        );
                        return None;
                    };
                    if std::mem::replace(&mut seen_angle[i], true) {
                        self.bad_args(c, &format!("`{}` is given twice", k.name));
                        return None;
                    }
                    match self.quantity(q, Kind::Frequency, &format!("`{}`", k.name)) {
                        Some(v) if self.check_law_parameter(&k.name, v, q.span) => omega[i] = v,
                        _ => ok = false,
                    }
                }
                ok.then_some(model::ReferenceDerivatives::Filter { omega })
            }
            ("filter", _) => {
                self.bad_args(c, "write `filter(omega 30 rad/s)`");
                None
            }
            _ => {
                self.check_keyword(s, &["zero", "filter"]);
                None
            }
        }
    }

    /// E054: `roll_reference coordinated_turn` goes with `allocation lift` and
    /// only with it (the lift allocation sets φ_d itself, docs/model.md §3.4).
    fn check_option_conflicts(
        &mut self,
        a: model::Allocation,
        roll: model::RollReference,
        seen: &Seen<'_>,
    ) -> bool {
        use model::{Allocation::*, RollReference::*};
        let conflict = match (a, roll) {
            (Lift, Zero) | (Lift, Trajectory) => {
                Some("`allocation lift` sets the roll reference itself (coordinated turns, docs/model.md §3.4)")
            }
            (Thesis, CoordinatedTurn) => Some("`roll_reference coordinated_turn` needs `allocation lift`"),
            _ => None,
        };
        let Some(why) = conflict else { return true };
        let mut d = Diag::error("E054", "conflicting options: allocation and roll reference");
        if let Some(s) = seen.get("roll_reference") {
            d = d.at(s.value.span(), "conflicts with the allocation");
        }
        if let Some(s) = seen.get("allocation") {
            d = d.also(s.value.span(), "allocation chosen here");
        }
        let help = match a {
            Lift => "drop `roll_reference` (it defaults to `coordinated_turn`) or use `allocation thesis`",
            Thesis => "use `allocation lift`, or `roll_reference zero` / `trajectory`",
        };
        self.emit(d.note(why).help(help));
        false
    }

    /// W004: `allocation lift` inverts the aerodynamic model itself and
    /// ignores d̂x, d̂y, d̂z (docs/model.md §3.4), so position compensation is a no-op.
    fn check_ignored_compensation(
        &mut self,
        a: model::Allocation,
        c: model::Compensation,
        seen: &Seen<'_>,
    ) {
        let (model::Allocation::Lift, true, Some(s)) = (a, c.position, seen.get("compensate"))
        else {
            return;
        };
        let help = if c.attitude {
            "write `compensate model(attitude)` to say what happens"
        } else {
            "write `compensate none` to say what happens"
        };
        self.emit(
            Diag::warning(
                "W004",
                "position compensation is ignored by `allocation lift`",
            )
            .at(s.value.span(), "d̂x, d̂y, d̂z unused")
            .note("the lift allocation inverts the aerodynamic model itself (docs/model.md §3.4)")
            .help(help),
        );
    }

    // ---------------------------------------------------------- controller

    /// E010: top-level sections are plant, rulebase, limits, surface, options.
    fn check_sections(&mut self, c: &Controller) {
        for s in &c.sections {
            if let Section::Block(b) = s {
                self.check_known(&b.kind, SECTIONS, "section", "sections");
            }
        }
    }

    /// E004: the controller's name is a type name in every backend's language.
    fn check_controller_name(&mut self, name: &Ident) {
        if let Some(why) = names::type_name_problem(&name.name) {
            self.emit(
                Diag::error(
                    "E004",
                    format!("controller name `{}` cannot be a type name", name.name),
                )
                .at(name.span, why)
                .help("name the controller like a type, e.g. `controller AerosondeFsmc { … }`"),
            );
        }
    }

    /// Checks a controller against its plant and builds the model.
    pub(crate) fn controller(&mut self, input: Input<'_>) -> Option<model::Model> {
        let c = input.controller;
        self.check_controller_name(&c.name);
        self.check_sections(c);
        let plant = input.plant.and_then(|p| self.plant(p));
        let mut below_weight = None;
        let limits = self.limits(c, plant.as_ref(), &mut below_weight);
        let rule_bases = self.rule_bases(c);
        let surfaces = self.surfaces(c, &rule_bases, plant.as_ref());
        let options = self.options(c);
        let rate_limits = self.rate_limits(c);
        // With `allocation lift` the wing carries the weight: every
        // airplane's thrust is below it (the J3Cub's a quarter).
        let thrust_carries_weight = options
            .as_ref()
            .map_or(true, |o| o.allocation == model::Allocation::Thesis);
        if let (Some(d), true) = (below_weight, thrust_carries_weight) {
            self.emit(d);
        }
        if let Some(surfaces) = &surfaces {
            for (name, rb, span) in &rule_bases {
                let used = surfaces.iter().any(|s| {
                    matches!(&s.law, model::SwitchingLaw::Fuzzy { rule_base, .. } if rule_base.name == *name)
                });
                if let (true, Some(rb)) = (used, rb) {
                    self.lint_equivalent_sat(rb, *span);
                }
            }
        }
        let model = model::Model {
            name: c.name.name.clone(),
            source: input.source,
            plant: plant?,
            limits: limits?,
            rule_bases: rule_bases
                .into_iter()
                .map(|(_, rb, _)| rb)
                .collect::<Option<Vec<_>>>()?,
            surfaces: surfaces?,
            options: options?,
            rate_limits: rate_limits?,
        };
        (!self.r.has_errors()).then_some(model)
    }
}

fn control_derivative_help(ch: Channel) -> &'static str {
    match ch {
        Channel::Roll => "g_phi2 = ½ρVa²Sb·C_p_delta_a: check C_l_delta_a and C_n_delta_a",
        Channel::Pitch => "g_theta3 = ρVa²cS·C_m_delta_e/(2Jy): check C_m_delta_e",
        Channel::Yaw => "g_psi2 = ½ρVa²Sb·C_r_delta_r: check C_l_delta_r and C_n_delta_r",
        _ => "g = 1/m: check the mass",
    }
}

/// Evenly spaced triangles: peaks b_i across the universe, feet at the
/// neighbouring peaks; the end triangles extend one step beyond the
/// universe (inputs clamp to it), docs/model.md §3.7.
fn even_terms(u: &UniverseAst, range: Interval) -> Vec<model::Term> {
    let n = u.terms.len();
    let (lo, hi) = (range.min, range.max);
    let peak = |i: isize| {
        let k = (n - 1) as f64;
        (lo * (k - i as f64) + hi * i as f64) / k
    };
    u.terms
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let i = i as isize;
            model::Term {
                name: t.name.name.clone(),
                a: peak(i - 1),
                b: peak(i),
                c: peak(i + 1),
            }
        })
        .collect()
}

/// Extreme magnitudes in messages: scientific notation, not 300 digits.
fn extreme(v: f64) -> bool {
    v.is_finite() && v != 0.0 && !(1e-6..1e9).contains(&v.abs())
}

/// A number as written (`{}`), or `1.2346e300` when extreme.
fn plain(v: f64) -> String {
    if extreme(v) {
        format!("{v:.4e}")
    } else {
        format!("{v}")
    }
}

/// A signed number to 4 decimals (`+14.9857`), or `+1.2346e300` when extreme.
fn signed(v: f64) -> String {
    if extreme(v) {
        format!("{v:+.4e}")
    } else {
        format!("{v:+.4}")
    }
}

/// A number to 2 decimals, or scientific when extreme.
fn fixed2(v: f64) -> String {
    if extreme(v) {
        format!("{v:.4e}")
    } else {
        format!("{v:.2}")
    }
}

/// The rule to blame for `x·F(x) ≤ 0` at `x`: of the rules firing there, the
/// strongest whose output term peaks on the wrong side of 0 (or at 0), with
/// that peak. `None` when no single rule is to blame.
#[cfg(test)]
mod number_format_tests {
    use super::*;

    #[test]
    fn extreme_numbers_print_short() {
        assert_eq!(plain(1e300), "1.0000e300");
        assert_eq!(plain(12.0), "12");
        assert_eq!(signed(14.985_712), "+14.9857");
        assert_eq!(signed(-1e-300), "-1.0000e-300");
        assert_eq!(fixed2(132.435), "132.44");
        assert!(fixed2(1e300).len() < 12);
    }
}
