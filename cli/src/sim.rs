//! `fsmc sim` and `fsmc compare`: fly specs (interpreted) on the reference
//! plants and report the metrics of `docs/scenarios.md`.
use std::{
    io::IsTerminal,
    path::{Path, PathBuf},
    process::ExitCode,
    time::Instant,
};

use fsmc_codegen::Interpreted;
use fsmc_dsl::model::{Model, Plant};
use fsmc_sim::{
    metrics::Metrics,
    scenario::{fly_with_progress, ActuatorLimits, Flight, PlantKind, Progress, Scenario},
    trajectory::CsvTrajectory,
    Aircraft,
};

use crate::report;

/// Which plant to fly on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PlantArg {
    /// The 12-state 6-DoF plant (docs/model.md §1).
    Full,
    /// The decoupled design model with d = 0 (docs/model.md §2; the thesis's "pure scenario").
    Design,
}

/// Options shared by `sim` and `compare`.
#[derive(clap::Args, Clone, Debug)]
pub struct FlightOptions {
    /// Built-in scenario: helix, helix-wide, tnl, step.
    #[arg(long, default_value = "tnl")]
    pub scenario: String,
    /// Plant (default: the scenario's own — design for helix, full otherwise).
    #[arg(long, value_enum)]
    pub plant: Option<PlantArg>,
    /// Add the seeded random acceleration of docs/scenarios.md (10 ≤ t < 20 s).
    #[arg(long)]
    pub disturbance: bool,
    /// Seed of the disturbance.
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
    /// Fly a user trajectory CSV (`t,north,east,h[,vn,ve,vh,an,ae,ah]`) on the
    /// full plant instead of a built-in scenario.
    #[arg(long, value_name = "FILE.csv")]
    pub trajectory: Option<PathBuf>,
    /// Steady wind `n,e,d` [m/s] (full plant).
    #[arg(long, value_name = "N,E,D")]
    pub wind: Option<String>,
    /// Write the 100 Hz trace CSV, metrics JSON and plots (PNG + SVG) here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Fly in this environment (`environment NAME { … }`, e.g.
    /// specs/env/realistic.fsmc): one draw of it, chosen by --draw and --seed.
    #[arg(long, value_name = "FILE")]
    pub env: Option<PathBuf>,
    /// Draw index of the environment (as in a campaign's per-flight CSV).
    #[arg(long, value_name = "K")]
    pub draw: Option<u64>,
    /// Fly this plant file's aircraft instead of the spec's own plant (a
    /// mismatched plant); the controller still uses the spec's.
    #[arg(long, value_name = "PLANT.fsmc")]
    pub truth: Option<PathBuf>,
}

impl FlightOptions {
    /// A built-in scenario on `plant` with the command line's defaults (no
    /// disturbance, seed 7, no wind, no output files) — for library callers.
    pub fn new(scenario: &str, plant: PlantArg) -> Self {
        FlightOptions {
            scenario: scenario.into(),
            plant: Some(plant),
            disturbance: false,
            seed: 7,
            trajectory: None,
            wind: None,
            out: None,
            json: false,
            env: None,
            draw: None,
            truth: None,
        }
    }
}

#[derive(clap::Args)]
pub struct SimArgs {
    /// Spec to fly.
    pub spec: PathBuf,
    #[command(flatten)]
    pub options: FlightOptions,
}

#[derive(clap::Args)]
pub struct CompareArgs {
    /// Specs to fly; TIP is computed against the first.
    #[arg(required = true)]
    pub specs: Vec<PathBuf>,
    #[command(flatten)]
    pub options: FlightOptions,
}

/// One spec flown on one scenario.
pub struct Run {
    pub spec: PathBuf,
    pub model: Model,
    pub flight: Flight,
    pub metrics: Metrics,
    /// Steps at which the controller held its last good command.
    pub held_steps: usize,
}

impl Run {
    /// Short column label: the spec's file stem.
    pub fn label(&self) -> String {
        self.spec
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| self.model.name.clone())
    }

    /// A flight is good when it completed with no defect and the controller
    /// never had to hold its command (a held step flew no control law).
    pub fn ok(&self) -> bool {
        self.flight.completed() && self.flight.defects.is_clean() && self.held_steps == 0
    }
}

/// Why a run could not start.
#[derive(Debug)]
pub enum Failure {
    /// Invalid spec: diagnostics to print, exit 1 (or 2 when `io`).
    Spec { rendered: String, io: bool },
    /// Usage or I/O problem: exit 2.
    Usage(String),
    /// Bad data in an input file (trajectory CSV): exit 1.
    Data(String),
}

impl Failure {
    pub fn exit(self) -> ExitCode {
        match self {
            Failure::Spec { rendered, io } => {
                eprint!("{rendered}");
                ExitCode::from(if io { 2 } else { 1 })
            }
            Failure::Usage(msg) => {
                eprintln!("error: {msg}");
                ExitCode::from(2)
            }
            Failure::Data(msg) => {
                eprintln!("error: {msg}");
                ExitCode::from(1)
            }
        }
    }
}

/// The reference plant's parameters from a spec's plant block, so a spec for
/// another airframe is flown on that airframe (the equations stay the sim's own).
pub fn aircraft_of(p: &Plant) -> Aircraft {
    let a = &p.aero;
    Aircraft {
        mass: p.mass,
        jx: p.jx,
        jy: p.jy,
        jz: p.jz,
        jxz: p.jxz,
        s: p.wing_area,
        b: p.span,
        c: p.chord,
        s_prop: p.s_prop,
        rho: p.rho,
        k_motor: p.k_motor,
        k_tp: p.k_tp,
        k_omega: p.k_omega,
        c_prop: p.c_prop,
        g: p.gravity,
        c_l0: a.c_l_0,
        c_l_alpha: a.c_l_alpha,
        c_l_q: a.c_l_q,
        c_l_delta_e: a.c_l_delta_e,
        c_d0: a.c_d_0,
        c_d_alpha: a.c_d_alpha,
        c_d_q: a.c_d_q,
        c_d_delta_e: a.c_d_delta_e,
        c_m0: a.c_m_0,
        c_m_alpha: a.c_m_alpha,
        c_m_q: a.c_m_q,
        c_m_delta_e: a.c_m_delta_e,
        c_y0: a.c_y_0,
        c_y_beta: a.c_y_beta,
        c_y_p: a.c_y_p,
        c_y_r: a.c_y_r,
        c_y_delta_a: a.c_y_delta_a,
        c_y_delta_r: a.c_y_delta_r,
        c_ell0: a.c_ell_0,
        c_ell_beta: a.c_ell_beta,
        c_ell_p: a.c_ell_p,
        c_ell_r: a.c_ell_r,
        c_ell_delta_a: a.c_ell_delta_a,
        c_ell_delta_r: a.c_ell_delta_r,
        c_n0: a.c_n_0,
        c_n_beta: a.c_n_beta,
        c_n_p: a.c_n_p,
        c_n_r: a.c_n_r,
        c_n_delta_a: a.c_n_delta_a,
        c_n_delta_r: a.c_n_delta_r,
    }
}

/// The spec's actuator limits, for the runner's defect check and the metrics.
pub fn limits_of(m: &Model) -> ActuatorLimits {
    let l = &m.limits;
    ActuatorLimits {
        thrust_min: l.thrust.min,
        thrust_max: l.thrust.max,
        aileron_min: l.aileron.min,
        aileron_max: l.aileron.max,
        elevator_min: l.elevator.min,
        elevator_max: l.elevator.max,
        rudder_min: l.rudder.min,
        rudder_max: l.rudder.max,
    }
}

fn parse_wind(text: &str) -> Result<[f64; 3], Failure> {
    fsmc_sim::replay::parse_vector::<3>(text, "--wind").map_err(Failure::Usage)
}

/// Builds the scenario the options describe, for a spec's airframe.
pub fn scenario_of(o: &FlightOptions, aircraft: Aircraft) -> Result<Scenario, Failure> {
    let plant = o.plant.map(|p| match p {
        PlantArg::Full => PlantKind::Full,
        PlantArg::Design => PlantKind::Design,
    });
    let mut scenario = if let Some(path) = &o.trajectory {
        if plant == Some(PlantKind::Design) {
            return Err(Failure::Usage(
                "--trajectory flies on the full plant only".into(),
            ));
        }
        let text = std::fs::read_to_string(path)
            .map_err(|e| Failure::Usage(format!("cannot read {}: {e}", path.display())))?;
        let trajectory = CsvTrajectory::parse(&text)
            .map_err(|e| Failure::Data(format!("{}: {e}", path.display())))?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "trajectory".into());
        Scenario::from_trajectory(&name, aircraft, trajectory)
            .map_err(|e| Failure::Data(format!("{}: {e}", path.display())))?
    } else {
        Scenario::by_name(&o.scenario, plant, aircraft)
            .map_err(|e| Failure::Usage(e.to_string()))?
    };
    if o.disturbance {
        scenario = scenario.with_disturbance(o.seed);
    }
    if let Some(w) = &o.wind {
        let wind = parse_wind(w)?;
        if scenario.plant == PlantKind::Design && wind != [0.0; 3] {
            return Err(Failure::Usage("--wind needs the full plant".into()));
        }
        scenario = scenario.with_wind(wind);
    }
    Ok(scenario)
}

/// Loads a spec and flies it; prints a progress line on stderr (terminal
/// only) when the flight takes more than a second of wall time.
pub fn fly_spec(spec: &Path, o: &FlightOptions) -> Result<Run, Failure> {
    let model = fsmc_dsl::load_file(spec)
        .map(|l| l.model)
        .map_err(|r| Failure::Spec {
            rendered: r.render(std::io::stderr().is_terminal()),
            io: r.is_io(),
        })?;
    let mut controller = Interpreted::new(&model).map_err(|e| Failure::Spec {
        rendered: format!("error: {}: {e}\n", spec.display()),
        io: false,
    })?;
    let scenario = scenario_of(o, aircraft_of(&model.plant))?;
    if scenario.plant == PlantKind::Design
        && model.options.allocation == fsmc_dsl::model::Allocation::Lift
    {
        eprintln!(
            "warning: {}: `allocation lift` inverts the lift model, but the design plant has no \
             aerodynamics (docs/model.md §2, d = 0); expect it not to fly. The thesis allocation \
             (`allocation thesis`) is the one for the design plant.",
            spec.display()
        );
    }
    let limits = limits_of(&model);
    let started = Instant::now();
    let show = std::io::stderr().is_terminal();
    let label = spec.display().to_string();
    let mut shown = false;
    let mut progress = |p: &Progress| {
        if show && started.elapsed().as_secs_f64() > 1.0 {
            shown = true;
            eprint!(
                "\r  {label}: {:5.1} / {:.1} s   e_tr {:8.3} m ",
                p.t, p.duration, p.e_tr
            );
        }
    };
    let (flight, metrics) = if o.env.is_some() || o.truth.is_some() || o.draw.is_some() {
        fly_in_environment(&mut controller, &scenario, &model, o)?
    } else {
        let flight = fly_with_progress(&mut controller, &scenario, &limits, Some(&mut progress));
        let metrics = Metrics::of(&flight);
        (flight, metrics)
    };
    if shown {
        eprintln!();
    }
    let held_steps = flight.samples.iter().filter(|s| s.command.held).count();
    Ok(Run {
        spec: spec.to_path_buf(),
        model,
        flight,
        metrics,
        held_steps,
    })
}

/// Flies one draw of `--env` (and/or the `--truth` aircraft) with
/// `fsmc_sim::fly_in`, keeping every 1 kHz sample for the trace and plots:
/// the state is the true one, the command the one in force. A crash or an
/// infeasible draw ends the flight as a divergence with its reason.
fn fly_in_environment(
    controller: &mut Interpreted,
    scenario: &Scenario,
    model: &Model,
    o: &FlightOptions,
) -> Result<(Flight, Metrics), Failure> {
    use fsmc_sim::env::{fly_in, Draw, Outcome};
    use fsmc_sim::scenario::{Divergence, Sample};
    let env_file = match &o.env {
        Some(path) => Some(
            fsmc_dsl::load_environment_file(path)
                .map_err(|r| Failure::Spec {
                    rendered: r.render(std::io::stderr().is_terminal()),
                    io: r.is_io(),
                })?
                .environment,
        ),
        None if o.draw.is_some() => {
            return Err(Failure::Usage("--draw needs --env FILE".into()));
        }
        None => None,
    };
    let truth = match &o.truth {
        Some(path) => Some(aircraft_of(
            &fsmc_dsl::load_plant_file(path)
                .map_err(|r| Failure::Spec {
                    rendered: r.render(std::io::stderr().is_terminal()),
                    io: r.is_io(),
                })?
                .plant,
        )),
        None => None,
    };
    let env_file = env_file.unwrap_or_else(fsmc_dsl::environment::Environment::ideal);
    let env = crate::environment::sim_environment(&env_file, model, truth)
        .map_err(|e| Failure::Usage(format!("--env: {e}")))?;
    let draw = Draw::new(
        &env,
        &scenario.aircraft,
        scenario,
        o.seed,
        o.draw.unwrap_or(0),
    );
    let limits = limits_of(model);
    let mut samples = Vec::with_capacity(scenario.steps() + 1);
    let mut observe = |s: &fsmc_sim::env::EnvSample| {
        samples.push(Sample {
            t: s.t,
            x: s.x,
            state: s.measured,
            reference: s.reference,
            command: s.command,
        })
    };
    let summary = fly_in(
        controller,
        scenario,
        &limits,
        &env,
        &draw,
        Some(&mut observe),
    )
    .map_err(|e| Failure::Usage(format!("--env: {e}")))?;
    let diverged = match &summary.outcome {
        Outcome::Completed => None,
        Outcome::Crashed {
            time,
            position,
            reason,
        } => Some(Divergence {
            time: *time,
            reason: format!(
                "crashed: {reason} (north {:.1} m, east {:.1} m)",
                position[0], position[1]
            ),
        }),
        Outcome::Diverged { time, reason } => Some(Divergence {
            time: *time,
            reason: reason.clone(),
        }),
        Outcome::Infeasible(i) => Some(Divergence {
            time: i.from,
            reason: format!("infeasible draw: {} for {:.1} s", i.reason, i.length),
        }),
    };
    if let Some(t) = summary.touchdown.filter(|t| t.contact) {
        if let (Some(along), Some(cross)) = (t.along, t.cross) {
            eprintln!(
                "touchdown at t = {:.2} s: along {along:+.1} m, cross {cross:+.2} m, sink {:.2} m/s",
                t.time, t.sink_rate
            );
        }
    }
    let flight = Flight {
        scenario: scenario.name.clone(),
        plant: scenario.plant,
        dt: scenario.dt,
        duration: scenario.duration,
        limits,
        step: scenario.step,
        samples,
        defects: summary.defects.clone(),
        diverged,
    };
    Ok((flight, summary.metrics.metrics.clone()))
}

fn write_outputs(dir: &Path, runs: &[Run]) -> Result<(), Failure> {
    let io = |e: std::io::Error| Failure::Usage(format!("cannot write to {}: {e}", dir.display()));
    std::fs::create_dir_all(dir).map_err(io)?;
    for run in runs {
        let sub = if runs.len() == 1 {
            dir.to_path_buf()
        } else {
            dir.join(run.label())
        };
        std::fs::create_dir_all(&sub).map_err(io)?;
        report::write_run(&sub, run)
            .map_err(|e| Failure::Usage(format!("{}: {e}", sub.display())))?;
    }
    Ok(())
}

fn finish(runs: &[Run]) -> ExitCode {
    let mut code = ExitCode::SUCCESS;
    for run in runs {
        if !run.ok() {
            eprintln!("{}: {}", run.spec.display(), report::verdict(run));
            code = ExitCode::from(1);
        }
    }
    code
}

pub fn run_sim(args: SimArgs) -> ExitCode {
    let run = match fly_spec(&args.spec, &args.options) {
        Ok(r) => r,
        Err(f) => return f.exit(),
    };
    let runs = [run];
    if let Some(dir) = &args.options.out {
        if let Err(f) = write_outputs(dir, &runs) {
            return f.exit();
        }
    }
    if args.options.json {
        crate::outln!("{}", report::run_json(&runs[0], None));
    } else {
        crate::out!("{}", report::table(&runs));
    }
    finish(&runs)
}

pub fn run_compare(args: CompareArgs) -> ExitCode {
    let mut runs = Vec::new();
    for spec in &args.specs {
        match fly_spec(spec, &args.options) {
            Ok(r) => runs.push(r),
            Err(f) => return f.exit(),
        }
    }
    if let Some(dir) = &args.options.out {
        if let Err(f) = write_outputs(dir, &runs) {
            return f.exit();
        }
    }
    if args.options.json {
        crate::outln!("{}", report::compare_json(&runs));
    } else {
        crate::out!("{}", report::table(&runs));
    }
    finish(&runs)
}
