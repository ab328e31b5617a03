//! `fsmc snapshot`, and the library calls a user's snapshot tests make:
//! [`code`] (the generated file, volatile header parts redacted) and
//! [`behaviour`] (the canonical-case table of
//! [`fsmc_codegen::snapshot::Behaviour`] at the reference plant's trim, plus
//! short closed-loop figures).
//!
//! The closed-loop part lives here, not in `fsmc-codegen`, because it needs
//! the reference plant (`fsmc-sim`), and the code generator must not depend
//! on the simulator (generated code depends on `fsmc-runtime` only; the CLI
//! crate is the one that joins codegen and sim).
//!
//! Exit codes: 0 success, 1 invalid spec, 2 usage or I/O error.
use std::{fmt::Write as _, path::PathBuf, process::ExitCode};

use fsmc_codegen::snapshot::{self as snap, Behaviour, CodeOptions, OperatingPoint};
use fsmc_codegen::Interpreted;
use fsmc_dsl::model::Model;
use fsmc_runtime::{Actuator, Controller};
use fsmc_sim::{
    metrics,
    scenario::{fly, Scenario},
    FullPlant, PlantKind,
};

use crate::sim::aircraft_of;

#[derive(clap::Args)]
pub struct SnapshotArgs {
    /// Spec file.
    pub spec: PathBuf,
    /// Only the generated code (version and spec hash redacted).
    #[arg(long, conflicts_with = "behaviour")]
    pub code: bool,
    /// Only the behavioural fingerprint (canonical cases and closed-loop figures).
    #[arg(long)]
    pub behaviour: bool,
    /// `f32`: instead, how far the f32 controller is from the f64 one — every
    /// command field's largest difference over the canonical cases and whole
    /// flights against its derived bound, and the closed-loop RMS e_tr of
    /// both (docs/precision.md); exit 1 when a bound does not hold.
    #[arg(long, value_parser = crate::parse_precision, value_name = "f32", conflicts_with_all = ["code", "behaviour"])]
    pub precision: Option<fsmc_codegen::ir::Precision>,
}

/// Why a snapshot could not be taken.
#[derive(Debug)]
pub enum SnapshotError {
    /// The spec is invalid or unreadable (see [`fsmc_codegen::Error`]).
    Spec(fsmc_codegen::Error),
    /// The spec's plant cannot be flown: no wings-level trim at [`TRIM_AIRSPEED`].
    Plant(String),
}

impl std::fmt::Display for SnapshotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SnapshotError::Spec(e) => write!(f, "{e}"),
            SnapshotError::Plant(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SnapshotError {}

impl From<fsmc_codegen::Error> for SnapshotError {
    fn from(e: fsmc_codegen::Error) -> Self {
        SnapshotError::Spec(e)
    }
}

/// Airspeed of the operating point [m/s]: the trim every full-plant
/// scenario starts from (docs/scenarios.md).
pub const TRIM_AIRSPEED: f64 = 20.0;
/// Altitude of the operating point [m] (the step and helix-wide start).
pub const TRIM_ALTITUDE: f64 = 100.0;
/// Significant digits kept of the trim angle of attack: the trim solver uses
/// the platform's libm, so its last bits may differ between systems; rounded,
/// the canonical cases have the same bits everywhere.
pub const TRIM_DIGITS: usize = 9;

/// Loads and checks the spec `rel` of a crate whose manifest directory is
/// `manifest_dir` (pass `env!("CARGO_MANIFEST_DIR")`), the way
/// `fsmc_macros::controller!(rel)` does: files read under it, named relative
/// to it.
pub fn load_spec(manifest_dir: &std::path::Path, rel: &str) -> Result<Model, SnapshotError> {
    Ok(fsmc_codegen::load_spec_at(manifest_dir, rel)?)
}

/// The generated code of `model` as a snapshot: [`snap::code`] with the
/// default options (version and hash redacted, spec named by its path).
pub fn code(model: &Model) -> Result<String, SnapshotError> {
    let program = fsmc_codegen::lower(model).map_err(fsmc_codegen::Error::from)?;
    Ok(snap::code(&program, &CodeOptions::default()))
}

/// The operating point of the canonical cases: the wings-level trim of the
/// spec's plant at [`TRIM_AIRSPEED`], [`TRIM_ALTITUDE`] m, heading north
/// (α rounded to [`TRIM_DIGITS`] digits).
pub fn operating_point(model: &Model) -> Result<OperatingPoint, SnapshotError> {
    let trim = FullPlant::new(aircraft_of(&model.plant))
        .trim(TRIM_AIRSPEED)
        .map_err(|e| {
            SnapshotError::Plant(format!(
                "no wings-level trim at {TRIM_AIRSPEED} m/s for the spec's plant: {e}"
            ))
        })?;
    let alpha: f64 = format!("{:.*e}", TRIM_DIGITS - 1, trim.alpha)
        .parse()
        .unwrap_or(trim.alpha);
    Ok(OperatingPoint::level(TRIM_AIRSPEED, alpha, TRIM_ALTITUDE))
}

/// A short closed-loop flight of the fingerprint: scenario, plant, how long.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Excerpt {
    pub scenario: &'static str,
    /// Flown for this long from the scenario's start [s].
    pub seconds: f64,
}

/// The closed-loop excerpts, on the full plant: the step scenario through
/// its 14 m step at 5 s, and the start of helix-wide. Short, so a snapshot
/// test stays fast (about 22 000 steps).
pub const EXCERPTS: [Excerpt; 2] = [
    Excerpt {
        scenario: "step",
        seconds: 12.0,
    },
    Excerpt {
        scenario: "helix-wide",
        seconds: 10.0,
    },
];

/// Closed-loop figures of `controller` (which must be `model`'s) on the
/// [`EXCERPTS`]: RMS, final and peak e_tr, RMS and peak of each actuator
/// command, held steps. Printed to 6 significant digits only: the plant uses
/// the platform's libm, so the last bits of a flight may differ between
/// systems (the canonical cases pin the bits).
pub fn closed_loop(
    model: &Model,
    controller: &mut dyn Controller,
) -> Result<String, SnapshotError> {
    let aircraft = aircraft_of(&model.plant);
    let limits = model.limits;
    let mut t = String::from("closed loop (full plant, 1 kHz, 6 significant digits)\n");
    for ex in EXCERPTS {
        let mut scenario = Scenario::by_name(ex.scenario, Some(PlantKind::Full), aircraft)
            .map_err(|e| SnapshotError::Plant(e.to_string()))?;
        scenario.duration = scenario.duration.min(ex.seconds);
        let flight = fly(controller, &scenario, &limits);
        controller.reset();
        let e: Vec<f64> = flight
            .samples
            .iter()
            .map(|s| metrics::e_tr(&[s.x[0], s.x[1], s.x[2]], &s.reference.position))
            .collect();
        let id = format!("{} 0..{} s", ex.scenario, snap::readable(ex.seconds));
        let mut row = |name: &str, v: String, unit: &str| {
            let line = format!("  {id:<20}  {name:<20} {v:>12} {unit}");
            let _ = writeln!(t, "{}", line.trim_end());
        };
        let status = match &flight.diverged {
            None => "completed".to_string(),
            Some(d) => format!(
                "{} at {} s: {}",
                d.reason.verdict(),
                snap::readable(d.time),
                d.reason
            ),
        };
        row("status", status, "");
        row("RMS e_tr", snap::readable(metrics::rms(&e)), "m");
        row(
            "max e_tr",
            snap::readable(e.iter().cloned().fold(0.0, f64::max)),
            "m",
        );
        row(
            "final e_tr",
            snap::readable(e.last().copied().unwrap_or(f64::NAN)),
            "m",
        );
        for a in Actuator::ALL {
            let u: Vec<f64> = flight.samples.iter().map(|s| a.of(&s.command)).collect();
            let unit = a.unit();
            row(
                &format!("{}: RMS", a.field()),
                snap::readable(metrics::rms(&u)),
                unit,
            );
            row(
                &format!("{}: peak |u|", a.field()),
                snap::readable(metrics::max_abs(&u)),
                unit,
            );
        }
        let held = flight.samples.iter().filter(|s| s.command.held).count();
        row("held steps", held.to_string(), "");
        let _ = writeln!(t);
    }
    Ok(t)
}

/// The behavioural fingerprint of `controller` (which must be `model`'s —
/// the macro's struct, a `Builder` file's, or [`Interpreted`]): the
/// canonical-case table at [`operating_point`], then [`closed_loop`].
pub fn behaviour(model: &Model, controller: &mut dyn Controller) -> Result<String, SnapshotError> {
    let point = operating_point(model)?;
    let table = Behaviour::measure(model, &point, controller);
    Ok(format!("{table}\n{}", closed_loop(model, controller)?))
}

/// The fingerprint of a spec flown by the interpreter.
pub fn behaviour_of_spec(model: &Model) -> Result<String, SnapshotError> {
    let mut c = Interpreted::new(model).map_err(fsmc_codegen::Error::from)?;
    behaviour(model, &mut c)
}

pub fn run(args: SnapshotArgs) -> ExitCode {
    let model = match fsmc_codegen::load_spec(&args.spec) {
        Ok(m) => m,
        Err(e) => return fail(&e.into()),
    };
    if let Some(p) = args.precision {
        if p != fsmc_codegen::ir::Precision::F32 {
            eprintln!("error: --precision compares f32 with f64: give --precision f32");
            return ExitCode::from(2);
        }
        return match crate::precision::report(&model) {
            Ok((text, ok)) => {
                crate::out::write(&text);
                if ok {
                    ExitCode::SUCCESS
                } else {
                    ExitCode::from(1)
                }
            }
            Err(e) => fail(&e),
        };
    }
    let both = !args.code && !args.behaviour;
    let mut text = String::new();
    if args.code || both {
        match code(&model) {
            Ok(c) => text.push_str(&c),
            Err(e) => return fail(&e),
        }
    }
    if both {
        text.push('\n');
    }
    if args.behaviour || both {
        match behaviour_of_spec(&model) {
            Ok(b) => text.push_str(&b),
            Err(e) => return fail(&e),
        }
    }
    crate::out::write(&text);
    ExitCode::SUCCESS
}

fn fail(e: &SnapshotError) -> ExitCode {
    eprintln!("{e}");
    match e {
        SnapshotError::Spec(fsmc_codegen::Error::Spec { io: true, .. })
        | SnapshotError::Spec(fsmc_codegen::Error::Io { .. }) => ExitCode::from(2),
        _ => ExitCode::from(1),
    }
}
