//! `fsmc snapshot SPEC --precision f32`: how far the f32 controller is from
//! the f64 one (docs/precision.md). Over the snapshot's canonical cases and
//! over whole flights, both controllers get the same inputs — the flight's
//! are the f64 controller's, flown closed-loop, and the f32 one shadows it
//! (same state and reference every step, its own memory) — and every command
//! field's largest difference is compared with its bound
//! ([`fsmc_codegen::ir::error::ErrorBound`], derived in docs/precision.md).
//! Then both fly closed-loop on their own, and their RMS e_tr are compared.
use std::fmt::Write as _;

use fsmc_codegen::ir::error::ErrorBound;
use fsmc_codegen::ir::Precision;
use fsmc_codegen::lower::lower_in;
use fsmc_codegen::snapshot::canonical_cases;
use fsmc_codegen::{AnyPrecision, Interpreted};
use fsmc_dsl::model::Model;
use fsmc_runtime::{Command, Controller, Reference, State};
use fsmc_sim::scenario::{fly, Scenario};
use fsmc_sim::{metrics, PlantKind};

use crate::sim::aircraft_of;
use crate::snapshot::{operating_point, SnapshotError};

/// The command fields in [`ErrorBound`]'s order.
pub const FIELDS: [&str; 14] = [
    "thrust", "delta_a", "delta_e", "delta_r", "delta_t", "s_x", "s_y", "s_z", "s_roll", "s_pitch",
    "s_yaw", "phi_d", "theta_d", "psi_d",
];

/// Largest relative difference of the f32 flights' RMS e_tr from the f64
/// ones' (issue 24), for flights that track.
pub const RMS_TOLERANCE: f64 = 0.02;

/// Scenarios whose whole flights are compared (full plant).
pub const FLIGHTS: [&str; 2] = ["tnl", "helix-wide"];

fn fields(c: &Command) -> [f64; 14] {
    let mut v = [0.0; 14];
    v[..5].copy_from_slice(&[c.thrust, c.delta_a, c.delta_e, c.delta_r, c.delta_t]);
    v[5..11].copy_from_slice(&c.surfaces);
    v[11..].copy_from_slice(&c.attitude_reference);
    v
}

/// One field's largest f32-vs-f64 difference and how it compares with the
/// bound.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FieldDiff {
    /// Largest |f32 − f64|.
    pub max_diff: f64,
    /// Largest bound seen (finite steps only).
    pub max_bound: f64,
    /// Largest |f32 − f64| / bound (≤ 1 when the bound holds).
    pub worst_ratio: f64,
    /// Steps where the difference exceeded the bound.
    pub violations: usize,
}

/// Differences over one set of steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// `canonical (N cases)`, `tnl`, …
    pub label: String,
    pub steps: usize,
    /// Steps whose hold test was undecided (bound infinite, not compared).
    pub undecided: usize,
    /// Steps where one held and the other did not.
    pub held_apart: usize,
    pub fields: [FieldDiff; 14],
}

impl Comparison {
    fn new(label: String) -> Self {
        Comparison {
            label,
            steps: 0,
            undecided: 0,
            held_apart: 0,
            fields: [FieldDiff::default(); 14],
        }
    }

    /// Whether every compared difference was within its bound.
    pub fn within_bound(&self) -> bool {
        self.held_apart == 0 && self.fields.iter().all(|f| f.violations == 0)
    }
}

/// The f64 interpreter (whose commands are returned), the f32 one fed the
/// same inputs, and the bound, stepped together.
pub struct Shadow {
    f64: Interpreted,
    f32: AnyPrecision,
    bound: ErrorBound,
    pub comparison: Comparison,
}

impl Shadow {
    pub fn new(model: &Model, label: String) -> Result<Self, SnapshotError> {
        let lower = |p| lower_in(model, p).map_err(fsmc_codegen::Error::from);
        let (p64, p32) = (lower(Precision::F64)?, lower(Precision::F32)?);
        Ok(Shadow {
            f64: Interpreted::from_program(p64.clone()),
            f32: AnyPrecision::new(model, Precision::F32).map_err(fsmc_codegen::Error::from)?,
            bound: ErrorBound::new(p64, p32),
            comparison: Comparison::new(label),
        })
    }

    /// One step of all three; records the step when `record`.
    fn step_recorded(&mut self, x: &State, r: &Reference, dt: f64, record: bool) -> Command {
        self.bound
            .sync_memory(self.f64.memory(), &self.f32.memory_f64());
        let a = self.f64.step(x, r, dt);
        let b = self.f32.step(x, r, dt);
        let bounded = self.bound.step(x, r, dt);
        debug_assert_eq!(
            fields(&a).map(f64::to_bits),
            fields(&bounded.command).map(f64::to_bits)
        );
        if record {
            let c = &mut self.comparison;
            c.steps += 1;
            if bounded.undecided_hold {
                c.undecided += 1;
            } else if a.held != b.held {
                c.held_apart += 1;
            } else {
                let (fa, fb) = (fields(&a), fields(&b));
                for k in 0..14 {
                    let d = (fa[k] - fb[k]).abs();
                    let e = bounded.bound[k];
                    let f = &mut c.fields[k];
                    f.max_diff = f.max_diff.max(d);
                    f.max_bound = f.max_bound.max(e);
                    if d > 0.0 {
                        f.worst_ratio = f.worst_ratio.max(d / e);
                    }
                    // NaN counts as over.
                    if d.is_nan() || d > e {
                        f.violations += 1;
                    }
                }
            }
        }
        a
    }
}

impl Controller for Shadow {
    fn step(&mut self, x: &State, r: &Reference, dt: f64) -> Command {
        self.step_recorded(x, r, dt, true)
    }
    fn reset(&mut self) {
        self.f64.reset();
        self.f32.reset();
        self.bound.reset();
    }
}

/// The canonical cases of the snapshot (`fsmc snapshot --behaviour`), each
/// from rest: only each case's measured step is compared.
pub fn canonical(model: &Model) -> Result<Comparison, SnapshotError> {
    let point = operating_point(model)?;
    let mut f64 = Interpreted::new(model).map_err(fsmc_codegen::Error::from)?;
    let cases = canonical_cases(model, &point, &mut f64);
    let mut shadow = Shadow::new(model, format!("canonical ({} cases)", cases.len()))?;
    for case in &cases {
        shadow.reset();
        if let Some((x, r)) = &case.before {
            shadow.step_recorded(x, r, case.dt, false);
        }
        shadow.step_recorded(&case.state, &case.reference, case.dt, true);
    }
    Ok(shadow.comparison)
}

fn scenario(model: &Model, name: &str) -> Result<Scenario, SnapshotError> {
    Scenario::by_name(name, Some(PlantKind::Full), aircraft_of(&model.plant))
        .map_err(|e| SnapshotError::Plant(e.to_string()))
}

/// A whole flight of `scenario` (full plant) flown by the f64 controller,
/// the f32 one shadowing it.
pub fn flight(model: &Model, name: &str) -> Result<Comparison, SnapshotError> {
    let s = scenario(model, name)?;
    let mut shadow = Shadow::new(model, name.to_string())?;
    fly(&mut shadow, &s, &model.limits);
    Ok(shadow.comparison)
}

/// RMS e_tr [m] of a closed-loop flight of `scenario` (full plant) in
/// `precision`.
pub fn rms_e_tr(model: &Model, name: &str, precision: Precision) -> Result<f64, SnapshotError> {
    let s = scenario(model, name)?;
    let mut c = AnyPrecision::new(model, precision).map_err(fsmc_codegen::Error::from)?;
    let flight = fly(&mut c, &s, &model.limits);
    Ok(metrics::Metrics::of(&flight).rms)
}

/// The report of `fsmc snapshot SPEC --precision f32`.
pub fn report(model: &Model) -> Result<(String, bool), SnapshotError> {
    let mut comparisons = vec![canonical(model)?];
    for name in FLIGHTS {
        comparisons.push(flight(model, name)?);
    }
    let mut t = String::new();
    let _ = writeln!(
        t,
        "f32 vs f64: {} — largest |f32 − f64| of each command field, the same inputs to both \
         (flights: the f64 one's, full plant), against the bound of docs/precision.md",
        model.name
    );
    for c in &comparisons {
        let _ = writeln!(
            t,
            "\n{}: {} steps compared, {} with an undecided hold, {} held apart",
            c.label,
            c.steps - c.undecided,
            c.undecided,
            c.held_apart
        );
        let _ = writeln!(
            t,
            "  {:<8} {:>12} {:>12} {:>10} {:>6}",
            "field", "max |Δ|", "max bound", "|Δ|/bound", "over"
        );
        for (name, f) in FIELDS.iter().zip(&c.fields) {
            let _ = writeln!(
                t,
                "  {:<8} {:>12.3e} {:>12.3e} {:>10.3} {:>6}",
                name, f.max_diff, f.max_bound, f.worst_ratio, f.violations
            );
        }
    }
    let _ = writeln!(
        t,
        "\nclosed loop (each flies on its own, full plant): RMS e_tr [m]"
    );
    let mut ok = comparisons.iter().all(Comparison::within_bound);
    for name in FLIGHTS {
        let (a, b) = (
            rms_e_tr(model, name, Precision::F64)?,
            rms_e_tr(model, name, Precision::F32)?,
        );
        let rel = (b - a) / a;
        // Only a flight that tracks is a trajectory to compare: an untracked
        // one (the sign law crashing on tnl) is chaotic in either precision.
        let tracked = a <= crate::sim::DEFAULT_MAX_RMS;
        let _ = writeln!(
            t,
            "  {name:<11} f64 {a:.6}  f32 {b:.6}  ({:+.3} %){}",
            100.0 * rel,
            if tracked {
                ""
            } else {
                "  not tracked in f64: not held to 2 %"
            }
        );
        ok &= !tracked || rel.abs() <= RMS_TOLERANCE;
    }
    let _ = writeln!(
        t,
        "\n{}",
        if ok {
            "within the bound on every field, closed-loop RMS within 2 % (tracked flights)"
        } else {
            "NOT within the bound (see `over`) or the closed-loop RMS differs by more than 2 %"
        }
    );
    Ok((t, ok))
}
