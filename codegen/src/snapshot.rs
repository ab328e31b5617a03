//! Snapshot testing of a generated controller: what it *is* (its code as
//! text, with the volatile header parts redacted) and what it *does* (a
//! behavioural fingerprint over a fixed, documented set of canonical cases).
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use fsmc_codegen::snapshot::{self, CodeOptions, OperatingPoint};
//! let model = fsmc_codegen::load_spec_at(std::path::Path::new("."), "specs/my_uav.fsmc")?;
//! let program = fsmc_codegen::lower(&model)?;
//! let code = snapshot::code(&program, &CodeOptions::default());
//! // Any `fsmc_runtime::Controller`: the interpreter, or the macro's struct.
//! let mut controller = fsmc_codegen::Interpreted::from_program(program);
//! let point = OperatingPoint::level(20.0, 0.05, 100.0);
//! let table = snapshot::Behaviour::measure(&model, &point, &mut controller);
//! println!("{code}\n{table}");
//! # Ok(()) }
//! ```
//!
//! The `fsmc` crate adds the reference plant's trim as operating point and
//! short closed-loop figures (`fsmc::snapshot`); this module needs no plant.
//!
//! # Canonical cases
//! Every case is **one control step of `dt` from `reset()`** at an
//! [`OperatingPoint`] (wings-level flight, reference on the path), changed in
//! one place:
//! * `base`: the operating point itself;
//! * `<channel>.<region>` for every channel and every region of its switching
//!   law ([`regions`]): one input moved so that the channel's switching input
//!   `x = s/scale` lies in the middle of that region (for a rule base: between
//!   two neighbouring term peaks, or beyond the universe, where the input is
//!   clamped). The input moved is the reference position along the axis for
//!   x, y, z (`∂s/∂p_d = −c`) and the body rate p, q, r for roll, pitch, yaw
//!   (`docs/model.md` §1: `∂φ̇/∂p = 1`, `∂θ̇/∂q = cos φ`, `∂ψ̇/∂r = cos φ / cos θ`);
//!   its value is found by a few Newton steps on the controller's own surface
//!   output ([`Command::surfaces`]), so the cases follow the spec's slopes,
//!   scales and rule bases;
//! * `ref.*` and `state.*`: references and states around the operating point
//!   (climb, speed change, turn; banked, yawed, gust, slow);
//! * `hold.*`: the hold path (`docs/model.md` §3.6): a NaN input after one good
//!   step (the last good command comes back with `held`), and a NaN
//!   reference straight after reset.
//!
//! # Numbers
//! Each value is printed twice: readable (6 significant digits, with its unit)
//! and exact (Rust's shortest decimal that parses back to the same `f64`
//! bits), so a change of one ulp anywhere in a command or surface changes
//! the text, while a reviewer reads the first column.
use std::fmt::{self, Write as _};

use fsmc_dsl::model::{Model, SwitchingLaw};
use fsmc_runtime::{math, Channel, Command, Controller, Reference, State};

use crate::back::rust as emit;
use crate::Program;

// ---------------------------------------------------------------------------
// Code
// ---------------------------------------------------------------------------

/// Replaces the fsmc version in a redacted header.
pub const VERSION_PLACEHOLDER: &str = "<version>";
/// Replaces the spec hash in a redacted header.
pub const HASH_PLACEHOLDER: &str = "<sha256>";

/// What [`code`] keeps of the volatile parts of the `@generated` header.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CodeOptions {
    /// How the spec is named in the file; `None`: the path the spec was
    /// loaded by, reduced to its file name when it is absolute (so a
    /// snapshot does not depend on where the checkout is).
    pub spec_path: Option<String>,
    /// Replace the fsmc version by [`VERSION_PLACEHOLDER`] (default: yes), so
    /// an fsmc release that generates the same code changes nothing.
    pub redact_version: bool,
    /// Replace the SHA-256 of the spec files by [`HASH_PLACEHOLDER`]
    /// (default: yes): the hash changes with every comment of the spec.
    pub redact_hash: bool,
}

impl Default for CodeOptions {
    fn default() -> Self {
        CodeOptions {
            spec_path: None,
            redact_version: true,
            redact_hash: true,
        }
    }
}

/// The generated file of `program` (as `fsmc gen` writes it) with the
/// header's volatile parts redacted as `options` says.
pub fn code(program: &Program, options: &CodeOptions) -> String {
    let mut p = program.clone();
    let shown = options
        .spec_path
        .clone()
        .unwrap_or_else(|| portable_path(&p.source.path));
    p.source.path = shown.clone();
    p.source.files = p.source.files.iter().map(|f| portable_path(f)).collect();
    if options.redact_hash {
        p.source.hash = HASH_PLACEHOLDER.to_string();
    }
    let text = emit::file(&p, &emit::Header::new(&p, &shown));
    if options.redact_version {
        redact_version(&text, emit::FSMC_VERSION)
    } else {
        text
    }
}

/// `path` with `/` separators; only its file name when it is absolute.
fn portable_path(path: &str) -> String {
    let p = std::path::Path::new(path);
    let shown = if p.is_absolute() || path.starts_with('/') {
        p.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| path.to_string())
    } else {
        path.to_string()
    };
    shown.replace('\\', "/")
}

/// Replaces `version` (as a whole word) by [`VERSION_PLACEHOLDER`] in the
/// leading `//` comment block of a generated file; the code is untouched.
pub fn redact_version(code: &str, version: &str) -> String {
    let mut out = String::with_capacity(code.len());
    let mut in_header = true;
    for line in code.split_inclusive('\n') {
        let t = line.trim_start();
        if in_header && !t.trim().is_empty() && !t.starts_with("//") {
            in_header = false;
        }
        if in_header && t.starts_with("//") && !version.is_empty() {
            out.push_str(&replace_word(line, version, VERSION_PLACEHOLDER));
        } else {
            out.push_str(line);
        }
    }
    out
}

/// Replaces `word` where it stands alone: not preceded by a letter, digit
/// or `.`, not followed by a letter, digit or `.digit` (so `0.1.0` is not
/// found inside `10.1.0` or `0.1.0.1`).
fn replace_word(line: &str, word: &str, by: &str) -> String {
    let mut out = String::new();
    let mut rest = line;
    while let Some(i) = rest.find(word) {
        let before = rest[..i].chars().next_back();
        let mut after = rest[i + word.len()..].chars();
        let next = after.next();
        let joined_before = before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '.');
        let joined_after = next.is_some_and(|c| c.is_ascii_alphanumeric())
            || (next == Some('.') && after.next().is_some_and(|c| c.is_ascii_digit()));
        let alone = !joined_before && !joined_after;
        out.push_str(&rest[..i]);
        out.push_str(if alone { by } else { word });
        rest = &rest[i + word.len()..];
    }
    out.push_str(rest);
    out
}

// ---------------------------------------------------------------------------
// Canonical cases
// ---------------------------------------------------------------------------

/// Where the canonical cases start: a state and the reference it should
/// track, and the control step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OperatingPoint {
    pub state: State,
    pub reference: Reference,
    /// Control step [s].
    pub dt: f64,
}

impl OperatingPoint {
    /// Wings-level flight heading north at `altitude` [m], airspeed `va`
    /// [m/s], angle of attack `alpha` = pitch θ (no climb), no wind, body
    /// rates zero; the reference is on the path (position here, velocity
    /// `va` north, no acceleration, roll 0); `dt` = 1 ms. Trigonometry goes
    /// through `fsmc_runtime::math` (libm), so the state has the same bits on
    /// every platform.
    pub fn level(va: f64, alpha: f64, altitude: f64) -> OperatingPoint {
        let (sa, ca) = math::sin_cos(alpha);
        let state = State {
            pd: -altitude,
            u: va * ca,
            w: va * sa,
            theta: alpha,
            va,
            alpha,
            ..State::default()
        };
        let reference = Reference {
            position: [0.0, 0.0, -altitude],
            velocity: [va, 0.0, 0.0],
            ..Reference::default()
        };
        OperatingPoint {
            state,
            reference,
            dt: 0.001,
        }
    }
}

/// One region of a switching law, in its normalised input `x = s/scale`:
/// `lo < x < hi` (an open end is `None`).
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// `NB..NM` (between two term peaks), `<NB` / `>PB` (beyond the
    /// outermost peaks or the universe, where the input is clamped).
    pub label: String,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
    /// The representative input: the middle of the region, or a quarter of
    /// the universe beyond an open end.
    pub target: f64,
}

impl Region {
    /// True when `x` lies strictly inside the region.
    pub fn contains(&self, x: f64) -> bool {
        self.lo.map_or(true, |lo| x > lo) && self.hi.map_or(true, |hi| x < hi)
    }
}

/// The scale `x = s/scale` and the regions of a switching law
/// (`docs/model.md` §3.1, §3.7):
/// * fuzzy: split at every distinct input-term peak inside the universe and at
///   the universe ends (the defuzzified output is one smooth piece between
///   neighbouring peaks), plus below and above;
/// * `sat(s/Φ)`: below −1, −1..0, 0..1, above 1 (scale Φ);
/// * `tanh(s/ε)`: the same split at −1, 0, 1 (scale ε);
/// * `sign(s)`: below and above 0 (scale 1 in the channel's unit).
pub fn regions(law: &SwitchingLaw) -> (f64, Vec<Region>) {
    let (scale, points): (f64, Vec<(f64, String)>) = match law {
        SwitchingLaw::Sign => (1.0, vec![(0.0, "0".into())]),
        SwitchingLaw::Sat { width } => (*width, signed_unit_points()),
        SwitchingLaw::Tanh { eps } => (*eps, signed_unit_points()),
        SwitchingLaw::Fuzzy {
            rule_base, scale, ..
        } => {
            let (lo, hi) = (rule_base.input.range.min, rule_base.input.range.max);
            let mut pts: Vec<(f64, String)> = Vec::new();
            let mut terms: Vec<(f64, &str)> = rule_base
                .input
                .terms
                .iter()
                .map(|t| (t.b, t.name.as_str()))
                .filter(|(b, _)| *b >= lo && *b <= hi)
                .collect();
            terms.sort_by(|a, b| a.0.total_cmp(&b.0));
            if terms.first().map_or(true, |t| t.0 > lo) {
                pts.push((lo, "min".into()));
            }
            for (b, n) in terms {
                match pts.last_mut() {
                    Some(last) if last.0 == b => last.1 = format!("{}={n}", last.1),
                    _ => pts.push((b, n.to_string())),
                }
            }
            if pts.last().map_or(true, |t| t.0 < hi) {
                pts.push((hi, "max".into()));
            }
            (*scale, pts)
        }
    };
    let first = points[0].0;
    let last = points[points.len() - 1].0;
    let beyond = if last > first {
        0.25 * (last - first)
    } else {
        0.5
    };
    let mut out = vec![Region {
        label: format!("<{}", points[0].1),
        lo: None,
        hi: Some(first),
        target: first - beyond,
    }];
    for w in points.windows(2) {
        out.push(Region {
            label: format!("{}..{}", w[0].1, w[1].1),
            lo: Some(w[0].0),
            hi: Some(w[1].0),
            target: 0.5 * (w[0].0 + w[1].0),
        });
    }
    out.push(Region {
        label: format!(">{}", points[points.len() - 1].1),
        lo: Some(last),
        hi: None,
        target: last + beyond,
    });
    (scale, out)
}

fn signed_unit_points() -> Vec<(f64, String)> {
    vec![(-1.0, "-1".into()), (0.0, "0".into()), (1.0, "+1".into())]
}

/// The input a region case moves, per channel (see the module docs).
fn knob_name(c: Channel) -> &'static str {
    match c {
        Channel::X => "reference north [m]",
        Channel::Y => "reference east [m]",
        Channel::Z => "reference down [m]",
        Channel::Roll => "p [rad/s]",
        Channel::Pitch => "q [rad/s]",
        Channel::Yaw => "r [rad/s]",
    }
}

fn apply_knob(c: Channel, op: &OperatingPoint, k: f64) -> (State, Reference) {
    let (mut x, mut r) = (op.state, op.reference);
    match c {
        Channel::X => r.position[0] += k,
        Channel::Y => r.position[1] += k,
        Channel::Z => r.position[2] += k,
        Channel::Roll => x.p += k,
        Channel::Pitch => x.q += k,
        Channel::Yaw => x.r += k,
    }
    (x, r)
}

/// `∂s/∂knob` from the kinematics alone (the Newton steps correct the rest).
fn knob_gain(model: &Model, c: Channel, op: &OperatingPoint) -> f64 {
    let (phi, theta) = (op.state.phi, op.state.theta);
    match c {
        Channel::X | Channel::Y | Channel::Z => -model.surface(c).slope,
        Channel::Roll => 1.0,
        Channel::Pitch => math::cos(phi),
        Channel::Yaw => math::cos(phi) / math::cos(theta),
    }
}

/// A region case's aim: channel, region, and the knob value found.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    pub channel: Channel,
    pub region: Region,
    /// The switching law's scale (`x = s/scale`).
    pub scale: f64,
    /// What is moved (`p [rad/s]`, `reference north [m]`).
    pub knob: &'static str,
    /// How far it is moved from the operating point.
    pub offset: f64,
}

/// One canonical input.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// Stable identifier, e.g. `base`, `roll.NS..ZE`, `hold.nan_airspeed`.
    pub id: String,
    /// What the case is, for the reader.
    pub what: String,
    /// A good step taken after `reset()` before the measured one (hold cases).
    pub before: Option<(State, Reference)>,
    pub state: State,
    pub reference: Reference,
    pub dt: f64,
    /// For region cases: what must be reached.
    pub probe: Option<Probe>,
}

impl Case {
    /// Runs the case on `controller`: `reset()`, the optional good step, then
    /// the measured step.
    pub fn run(&self, controller: &mut dyn Controller) -> Command {
        controller.reset();
        if let Some((x, r)) = &self.before {
            controller.step(x, r, self.dt);
        }
        let out = controller.step(&self.state, &self.reference, self.dt);
        controller.reset();
        out
    }
}

fn simple(id: &str, what: &str, op: &OperatingPoint, x: State, r: Reference) -> Case {
    Case {
        id: id.into(),
        what: what.into(),
        before: None,
        state: x,
        reference: r,
        dt: op.dt,
        probe: None,
    }
}

/// Newton steps allowed per region case.
const NEWTON_STEPS: usize = 6;

/// The canonical cases of `model` at `op` (see the module docs). The region
/// cases are solved on `controller`, which must be `model`'s controller.
/// The knob value `k` with `surface(k) = goal`: Newton steps with the
/// kinematic gain, which converge in a few steps where `s` is linear in the
/// knob; where a step overshoots across a kink (a saturation inside the law's
/// inputs makes `s` steeper beyond it) without halving the miss, bisection of
/// the bracket the overshoot found, which cannot oscillate.
fn solve_knob(goal: f64, gain: f64, scale: f64, mut surface: impl FnMut(f64) -> f64) -> f64 {
    let done = |miss: f64| !miss.is_finite() || miss.abs() <= 1e-12 * scale.abs().max(goal.abs());
    let (mut k, mut last): (f64, Option<(f64, f64)>) = (0.0, None);
    for _ in 0..NEWTON_STEPS {
        let miss = goal - surface(k);
        if done(miss) {
            return k;
        }
        if let Some((k0, m0)) = last {
            if miss.signum() != m0.signum() && miss.abs() > 0.5 * m0.abs() {
                return bisect(k0, m0, k, |k| goal - surface(k), done);
            }
        }
        last = Some((k, miss));
        k += miss / gain;
    }
    k
}

/// Bisection of `[a, b]` (misses of opposite signs) to `done` or 60 halvings.
fn bisect(
    mut a: f64,
    miss_a: f64,
    mut b: f64,
    mut miss: impl FnMut(f64) -> f64,
    done: impl Fn(f64) -> bool,
) -> f64 {
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        let mm = miss(m);
        if done(mm) {
            return m;
        }
        if mm.signum() == miss_a.signum() {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

pub fn canonical_cases(
    model: &Model,
    op: &OperatingPoint,
    controller: &mut dyn Controller,
) -> Vec<Case> {
    let mut cases = vec![simple(
        "base",
        "operating point, reference on the path",
        op,
        op.state,
        op.reference,
    )];
    for c in Channel::ALL {
        let law = &model.surface(c).law;
        let (scale, regs) = regions(law);
        let gain = knob_gain(model, c, op);
        // Every region, then a small positive x: there |k σ| is small, so
        // the command is not saturated and the gain shows in it.
        let span = regs.last().and_then(|r| r.lo).unwrap_or(0.0)
            - regs.first().and_then(|r| r.hi).unwrap_or(0.0);
        let small = if span > 0.0 { span / 100.0 } else { 0.01 };
        let mut aims: Vec<(String, Region)> =
            regs.iter().map(|r| (r.label.clone(), r.clone())).collect();
        if let Some(r) = regs.iter().find(|r| r.contains(small)) {
            let mut r = r.clone();
            r.target = small;
            aims.push(("small".into(), r));
        }
        for (label, region) in aims {
            let goal = region.target * scale;
            let k = solve_knob(goal, gain, scale, |k| {
                let (x, r) = apply_knob(c, op, k);
                simple("", "", op, x, r).run(controller).surfaces[c as usize]
            });
            let (x, r) = apply_knob(c, op, k);
            let mut case = simple(
                &format!("{}.{label}", c.name()),
                &format!(
                    "x = s_{}/{} → {} in {} of {}, by {}",
                    c.name(),
                    readable(scale),
                    readable(region.target),
                    region.label,
                    law_name(law),
                    knob_name(c),
                ),
                op,
                x,
                r,
            );
            case.probe = Some(Probe {
                channel: c,
                region,
                scale,
                knob: knob_name(c),
                offset: k,
            });
            cases.push(case);
        }
    }
    let (x0, r0) = (op.state, op.reference);
    let va = x0.va;
    let mut r = r0;
    r.velocity[2] -= 1.0;
    cases.push(simple("ref.climb", "reference climbs at 1 m/s", op, x0, r));
    let mut r = r0;
    r.velocity[0] += 2.0;
    cases.push(simple(
        "ref.faster",
        "reference 2 m/s faster (north)",
        op,
        x0,
        r,
    ));
    let mut r = r0;
    r.acceleration[1] += 2.0;
    cases.push(simple(
        "ref.turn",
        "reference turns right: 2 m/s² east",
        op,
        x0,
        r,
    ));
    let mut r = r0;
    r.roll = 0.1;
    cases.push(simple("ref.roll", "roll reference 0.1 rad", op, x0, r));
    let mut x = x0;
    x.phi += 0.2;
    cases.push(simple("state.banked", "banked: φ + 0.2 rad", op, x, r0));
    let mut x = x0;
    x.psi += 0.3;
    cases.push(simple("state.yawed", "heading off: ψ + 0.3 rad", op, x, r0));
    let mut x = x0;
    x.alpha += 0.05;
    cases.push(simple(
        "state.gust",
        "vertical gust: α + 0.05 rad (vane only)",
        op,
        x,
        r0,
    ));
    let mut x = x0;
    x.va = 0.75 * va;
    cases.push(simple(
        "state.slow",
        "airspeed reads 3/4 of the operating point's",
        op,
        x,
        r0,
    ));
    let mut x = x0;
    x.va = f64::NAN;
    let mut hold = simple(
        "hold.nan_airspeed",
        "NaN airspeed after one good step at base: last good command, held",
        op,
        x,
        r0,
    );
    hold.before = Some((x0, r0));
    cases.push(hold);
    let mut r = r0;
    r.position[0] = f64::NAN;
    cases.push(simple(
        "hold.nan_reference",
        "NaN reference straight after reset: the initial command, held",
        op,
        x0,
        r,
    ));
    cases
}

fn law_name(law: &SwitchingLaw) -> String {
    match law {
        SwitchingLaw::Sign => "sign".into(),
        SwitchingLaw::Sat { .. } => "sat".into(),
        SwitchingLaw::Tanh { .. } => "tanh".into(),
        SwitchingLaw::Fuzzy { rule_base, .. } => format!("fuzzy {}", rule_base.name),
    }
}

// ---------------------------------------------------------------------------
// Behaviour
// ---------------------------------------------------------------------------

/// The behavioural fingerprint: every canonical case and the command the
/// controller returned for it. `Display` is the snapshot table.
#[derive(Clone, Debug, PartialEq)]
pub struct Behaviour {
    /// The controller's name (`controller MyUav { … }`).
    pub controller: String,
    pub point: OperatingPoint,
    pub cases: Vec<Case>,
    /// `commands[i]` answers `cases[i]`.
    pub commands: Vec<Command>,
}

/// One channel region and whether its case reached it.
#[derive(Clone, Debug, PartialEq)]
pub struct Coverage {
    pub channel: Channel,
    pub region: String,
    /// The switching input `x = s/scale` the case produced.
    pub x: f64,
    pub reached: bool,
}

impl Behaviour {
    /// Builds the canonical cases of `model` at `point` and runs each on
    /// `controller` (left reset).
    pub fn measure(
        model: &Model,
        point: &OperatingPoint,
        controller: &mut dyn Controller,
    ) -> Behaviour {
        let cases = canonical_cases(model, point, controller);
        let commands = cases.iter().map(|c| c.run(controller)).collect();
        Behaviour {
            controller: model.name.clone(),
            point: *point,
            cases,
            commands,
        }
    }

    /// For every region case: the switching input reached and whether it lies
    /// in its region (and the step was not held).
    pub fn coverage(&self) -> Vec<Coverage> {
        self.cases
            .iter()
            .zip(&self.commands)
            .filter_map(|(case, cmd)| {
                let p = case.probe.as_ref()?;
                let x = cmd.surfaces[p.channel as usize] / p.scale;
                Some(Coverage {
                    channel: p.channel,
                    region: p.region.label.clone(),
                    x,
                    reached: !cmd.held && p.region.contains(x),
                })
            })
            .collect()
    }

    /// The command of the case `id`.
    pub fn command(&self, id: &str) -> Option<&Command> {
        self.cases
            .iter()
            .position(|c| c.id == id)
            .map(|i| &self.commands[i])
    }
}

/// Quantities of a command in the table, with their units.
const QUANTITIES: [(&str, &str); 11] = [
    ("thrust", "N"),
    ("delta_t", "1"),
    ("delta_a", "rad"),
    ("delta_e", "rad"),
    ("delta_r", "rad"),
    ("s_x", "m/s"),
    ("s_y", "m/s"),
    ("s_z", "m/s"),
    ("s_roll", "rad/s"),
    ("s_pitch", "rad/s"),
    ("s_yaw", "rad/s"),
];

fn quantity(c: &Command, i: usize) -> f64 {
    match i {
        0 => c.thrust,
        1 => c.delta_t,
        2 => c.delta_a,
        3 => c.delta_e,
        4 => c.delta_r,
        k => c.surfaces[k - 5],
    }
}

impl fmt::Display for Behaviour {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut t = String::new();
        let p = &self.point;
        let _ = writeln!(t, "behaviour of controller {}", self.controller);
        let _ = writeln!(
            t,
            "one step of dt = {} s from reset() per case; readable value (6 digits) and exact value (round-trips to the same f64)",
            readable(p.dt)
        );
        let x = &p.state;
        let _ = writeln!(
            t,
            "operating point: Va {} m/s, α {} rad, θ {} rad, h {} m, heading north; reference on the path",
            exact(x.va),
            exact(x.alpha),
            exact(x.theta),
            exact(-x.pd)
        );
        let width = self.cases.iter().map(|c| c.id.len()).max().unwrap_or(4);
        let _ = writeln!(t, "\ncases");
        let cov = self.coverage();
        let mut cov_it = cov.iter();
        for (case, cmd) in self.cases.iter().zip(&self.commands) {
            let mut flags = String::new();
            if cmd.held {
                flags.push_str("  [held]");
            }
            if let Some(pr) = &case.probe {
                if let Some(c) = cov_it.next() {
                    let _ = write!(
                        flags,
                        "{} moved by {}: x = {}",
                        if c.reached { ";" } else { "; REGION MISSED," },
                        exact(pr.offset),
                        readable(c.x),
                    );
                }
            }
            let _ = writeln!(t, "  {:<width$}  {}{}", case.id, case.what, flags);
        }
        let _ = writeln!(t, "\nvalues");
        for (case, cmd) in self.cases.iter().zip(&self.commands) {
            for (i, (name, unit)) in QUANTITIES.iter().enumerate() {
                let v = quantity(cmd, i);
                let _ = writeln!(
                    t,
                    "  {:<width$}  {:<7}  {:>12} {:<5}  {}",
                    case.id,
                    name,
                    readable(v),
                    unit,
                    exact(v)
                );
            }
        }
        f.write_str(&t)
    }
}

/// 6 significant digits, fixed notation for 1e-4 ≤ |v| < 1e6, else scientific.
pub fn readable(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-4..1e6).contains(&a) {
        let digits = (5 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.5e}")
    }
}

/// The shortest decimal that parses back to exactly `v` (Rust's `{:?}`).
pub fn exact(v: f64) -> String {
    format!("{v:?}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readable_keeps_six_significant_digits() {
        assert_eq!(readable(11.529563664318392), "11.5296");
        assert_eq!(readable(0.92), "0.92");
        assert_eq!(readable(-0.130504485), "-0.130504");
        assert_eq!(readable(-5.0821078830531885e-5), "-5.08211e-5");
        assert_eq!(readable(0.0), "0");
        assert_eq!(readable(f64::NAN), "NaN");
        assert_eq!(readable(2.5e7), "2.50000e7");
        // Exact values tell neighbouring f64 apart.
        let v = 0.1f64;
        assert_ne!(exact(v), exact(f64::from_bits(v.to_bits() + 1)));
        assert_eq!(exact(v), "0.1");
    }

    #[test]
    fn sign_sat_tanh_regions() {
        let labels = |law: SwitchingLaw| -> (f64, Vec<String>) {
            let (s, r) = regions(&law);
            (s, r.into_iter().map(|r| r.label).collect())
        };
        assert_eq!(
            labels(SwitchingLaw::Sign),
            (1.0, vec!["<0".into(), ">0".into()])
        );
        let (w, sat) = labels(SwitchingLaw::Sat { width: 0.5 });
        assert_eq!(w, 0.5);
        assert_eq!(sat, ["<-1", "-1..0", "0..+1", ">+1"]);
        let (_, r) = regions(&SwitchingLaw::Tanh { eps: 2.0 });
        assert_eq!(r[0].target, -1.5);
        assert_eq!(r[3].target, 1.5);
        assert!(r[1].contains(-0.5) && !r[1].contains(0.0));
    }

    #[test]
    fn absolute_paths_become_file_names() {
        assert_eq!(portable_path("/home/me/uav/specs/a.fsmc"), "a.fsmc");
        assert_eq!(portable_path("specs/a.fsmc"), "specs/a.fsmc");
        assert_eq!(portable_path("specs\\a.fsmc"), "specs/a.fsmc");
    }

    #[test]
    fn only_the_header_version_is_redacted() {
        let code = "// @generated by fsmc 1.2.3 from `a`.\n// fsmc: 1.2.3\n\nconst V: &str = \"1.2.3\";\n// 1.2.3\n";
        assert_eq!(
            redact_version(code, "1.2.3"),
            "// @generated by fsmc <version> from `a`.\n// fsmc: <version>\n\nconst V: &str = \"1.2.3\";\n// 1.2.3\n"
        );
    }
}
