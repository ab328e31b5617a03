//! `fsmc plant trim` and `fsmc plant replay`: the reference plant on its own.
//!
//! Exit codes: 0 success, 1 bad data (unusable input file, no trim),
//! 2 usage or I/O error.
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use fsmc_sim::csv::CsvErrorKind;
use fsmc_sim::fmt::num;
use fsmc_sim::replay::{parse_inputs, parse_vector, replay, write_output};
use fsmc_sim::{Aircraft, FullPlant};

#[derive(clap::Subcommand)]
pub enum PlantCommand {
    /// Print the wings-level trim at an airspeed.
    Trim {
        /// Airspeed [m/s].
        #[arg(long, default_value_t = 20.0)]
        airspeed: f64,
        /// Plant file to trim (default: the built-in Aerosonde of Table 3.2),
        /// e.g. specs/aerosonde_plant.fsmc.
        #[arg(long, value_name = "FILE.fsmc")]
        plant_file: Option<PathBuf>,
    },
    /// Fit a plant file in the project's linear form to a JSBSim aircraft,
    /// probed around JSBSim's trim (docs/jsbsim.md "Plant import").
    Import {
        /// The aircraft, `jsbsim:AIRCRAFT` (e.g. jsbsim:J3Cub).
        source: String,
        /// Airspeed of the trim the coefficients are fitted around [m/s].
        #[arg(long)]
        airspeed: f64,
        /// Altitude above sea level [m] (the air density).
        #[arg(long, default_value_t = 300.0)]
        altitude: f64,
        /// The plant file to write.
        #[arg(short = 'o', long = "out", value_name = "PLANT.fsmc")]
        out: PathBuf,
    },
    /// Replay the same surface doublets open loop on a JSBSim aircraft and
    /// on a plant file's plant, each from its trim, and report how fast they
    /// part after 1, 5 and 10 s (docs/jsbsim.md "Plant import").
    Compare {
        /// The aircraft, `jsbsim:AIRCRAFT`.
        source: String,
        /// The plant file (e.g. from `fsmc plant import`).
        plant_file: PathBuf,
        /// Airspeed of both trims [m/s].
        #[arg(long)]
        airspeed: f64,
        /// Altitude above sea level [m].
        #[arg(long, default_value_t = 300.0)]
        altitude: f64,
    },
    /// Replay recorded inputs open loop through the full plant (Table 3.2).
    Replay {
        /// Initial state `pn,pe,pd,u,v,w,phi,theta,psi,p,q,r`.
        #[arg(long, allow_hyphen_values = true)]
        initial: String,
        /// Input CSV with a header and at least t,delta_e,delta_a,delta_r,delta_t.
        #[arg(long)]
        inputs: PathBuf,
        /// Step [s]: row k's inputs act on [t_k, t_k + dt).
        #[arg(long, default_value_t = 0.01)]
        dt: f64,
        /// Steady wind `n,e,d` [m/s].
        #[arg(long, allow_hyphen_values = true)]
        wind: Option<String>,
        /// Output CSV (one row per input row, the state at t_k).
        #[arg(long)]
        out: PathBuf,
    },
}

pub fn run(cmd: PlantCommand) -> ExitCode {
    match cmd {
        PlantCommand::Trim {
            airspeed,
            plant_file,
        } => trim(airspeed, plant_file.as_deref()),
        PlantCommand::Import {
            source,
            airspeed,
            altitude,
            out,
        } => crate::plant_import::run(&source, airspeed, altitude, &out),
        PlantCommand::Compare {
            source,
            plant_file,
            airspeed,
            altitude,
        } => crate::plant_compare::run(&source, &plant_file, airspeed, altitude),
        PlantCommand::Replay {
            initial,
            inputs,
            dt,
            wind,
            out,
        } => run_replay(&initial, &inputs, dt, wind.as_deref(), &out),
    }
}

/// Surface limit of the trim warning [rad]: thesis Table 4.2 (a plant file
/// has no limits; they belong to the controller spec).
const SURFACE_LIMIT: f64 = 0.92;

fn trim(airspeed: f64, plant_file: Option<&std::path::Path>) -> ExitCode {
    // The α envelope of the warning: the plant file's, or the shipped 16°.
    let (aircraft, source, alpha_max) = match plant_file {
        None => (
            Aircraft::aerosonde(),
            "Table 3.2, g = 9.81".to_string(),
            16f64.to_radians(),
        ),
        Some(path) => match fsmc_dsl::load_plant_file(path) {
            Ok(loaded) => {
                eprint!(
                    "{}",
                    loaded.warnings.render(std::io::stderr().is_terminal())
                );
                (
                    crate::sim::aircraft_of(&loaded.plant),
                    format!("{}, g = {}", path.display(), num(loaded.plant.gravity)),
                    loaded.plant.envelope.alpha.max,
                )
            }
            Err(report) => {
                eprint!("{}", report.render(std::io::stderr().is_terminal()));
                return ExitCode::from(if report.is_io() { 2 } else { 1 });
            }
        },
    };
    let plant = FullPlant::new(aircraft);
    match plant.trim(airspeed) {
        Ok(t) => {
            crate::outln!("wings-level trim at Va = {} m/s ({source})", num(t.va));
            crate::outln!(
                "  alpha   = {:.9} rad ({:.4} deg)",
                t.alpha,
                t.alpha.to_degrees()
            );
            crate::outln!("  theta   = {:.9} rad", t.theta);
            crate::outln!("  u, w    = {:.9}, {:.9} m/s", t.state[3], t.state[5]);
            crate::outln!("  delta_e = {:.9} rad", t.delta_e);
            crate::outln!("  delta_t = {:.9}", t.delta_t);
            crate::outln!("  thrust  = {:.6} N", t.thrust);
            crate::outln!(
                "  residual (max |state derivative| but position) = {:.1e}",
                t.residual
            );
            if t.delta_e.abs() > SURFACE_LIMIT {
                eprintln!(
                    "warning: the trim needs δe = {} rad, beyond the ±{SURFACE_LIMIT} rad elevator \
                     limit (Table 4.2): no controller within its limits holds this airspeed",
                    num(t.delta_e)
                );
            }
            if t.alpha > alpha_max {
                eprintln!(
                    "warning: α = {} deg is beyond the envelope's {} deg: the linear lift \
                     model has no stall, a real wing would",
                    num(t.alpha.to_degrees()),
                    num(alpha_max.to_degrees())
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(if airspeed.is_finite() && airspeed > 0.0 {
                1
            } else {
                2
            })
        }
    }
}

fn run_replay(
    initial: &str,
    inputs: &PathBuf,
    dt: f64,
    wind: Option<&str>,
    out: &PathBuf,
) -> ExitCode {
    let usage = |msg: String| {
        eprintln!("error: {msg}");
        ExitCode::from(2)
    };
    let x0: [f64; 12] = match parse_vector(initial, "--initial") {
        Ok(v) => v,
        Err(e) => return usage(e),
    };
    let wind: [f64; 3] = match wind.map(|w| parse_vector(w, "--wind")).transpose() {
        Ok(w) => w.unwrap_or([0.0; 3]),
        Err(e) => return usage(e),
    };
    if !(dt.is_finite() && dt > 0.0) {
        return usage(format!("--dt {} must be positive", num(dt)));
    }
    let text = match std::fs::read_to_string(inputs) {
        Ok(t) => t,
        Err(e) => return usage(format!("cannot read {}: {e}", inputs.display())),
    };
    let trace = match parse_inputs(&text) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {}: {e}", inputs.display());
            return ExitCode::from(if e.kind == CsvErrorKind::Io { 2 } else { 1 });
        }
    };
    // Row k's inputs act on [t_k, t_k + dt): warn when the file's spacing is
    // not dt, since the output rows are then not at the file's times.
    if let Some(k) = trace
        .t
        .windows(2)
        .position(|w| ((w[1] - w[0]) - dt).abs() > 1e-9 * dt.max(1.0))
    {
        eprintln!(
            "warning: rows {} and {} are {} s apart, not --dt {} s; every row is stepped by --dt",
            k + 2,
            k + 3,
            num(trace.t[k + 1] - trace.t[k]),
            num(dt)
        );
    }
    let plant = FullPlant::new(Aircraft::aerosonde()).with_wind(wind);
    let states = replay(&plant, x0, &trace, dt);
    if let Err(e) = std::fs::write(out, write_output(&plant, &trace, &states)) {
        return usage(format!("cannot write {}: {e}", out.display()));
    }
    eprintln!("{} rows written to {}", states.len(), out.display());
    if let Some(k) = states.iter().position(|x| !x.iter().all(|v| v.is_finite())) {
        eprintln!(
            "error: the state became non-finite at row {} (t = {}): inputs out of range?",
            k + 2,
            num(trace.t[k])
        );
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}
