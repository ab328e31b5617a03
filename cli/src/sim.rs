//! `fsmc sim` and `fsmc compare`: fly specs (interpreted) on the reference
//! plants and report the metrics of `docs/scenarios.md`.
use std::{
    io::IsTerminal,
    path::{Path, PathBuf},
    process::ExitCode,
    time::Instant,
};

use fsmc_codegen::ir::Precision;
use fsmc_codegen::AnyPrecision;
use fsmc_dsl::model::{Model, Plant};
use fsmc_sim::{
    feasibility::{self, FlightLimits, Knot},
    fmt::num,
    metrics::Metrics,
    scenario::{fly_with_progress, Flight, PlantKind, Progress, Scenario},
    trajectory::CsvTrajectory,
    Aircraft,
};

use crate::report;

/// Which plant to fly on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PlantArg {
    /// The 12-state 6-DoF plant (docs/model.md §1).
    Full,
    /// The decoupled design model with d = 0 (docs/model.md §2; the thesis's "pure scenario").
    Design,
    /// A JSBSim aircraft of the installed `jsbsim` package, by its
    /// directory name (`jsbsim:J3Cub`, docs/jsbsim.md).
    Jsbsim(String),
}

impl PlantArg {
    /// `full`, `design` or `jsbsim:AIRCRAFT` (the `--plant` parser).
    pub fn parse(text: &str) -> Result<PlantArg, String> {
        match text {
            "full" => Ok(PlantArg::Full),
            "design" => Ok(PlantArg::Design),
            _ => match text.strip_prefix("jsbsim:") {
                Some(name) if !name.is_empty() && !name.contains(['/', '\\']) => {
                    Ok(PlantArg::Jsbsim(name.to_string()))
                }
                Some(_) => Err("jsbsim:AIRCRAFT needs an aircraft name, e.g. jsbsim:J3Cub".into()),
                None => Err(format!(
                    "unknown plant '{text}' (full, design, or jsbsim:AIRCRAFT such as jsbsim:J3Cub)"
                )),
            },
        }
    }

    /// The built-in plant a scenario is built for (a JSBSim aircraft
    /// stands for the full plant).
    pub fn kind(&self) -> PlantKind {
        match self {
            PlantArg::Design => PlantKind::Design,
            PlantArg::Full | PlantArg::Jsbsim(_) => PlantKind::Full,
        }
    }

    /// The JSBSim aircraft's name, if it is one.
    pub fn jsbsim(&self) -> Option<&str> {
        match self {
            PlantArg::Jsbsim(name) => Some(name),
            _ => None,
        }
    }
}

/// The built-in scenarios of docs/scenarios.md.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ScenarioArg {
    /// Thesis 5.2.1 helix, design plant, from rest (docs/scenarios.md).
    Helix,
    /// The flyable helix: radius 150 m, 20 m/s, climb 1 m/s, 60 s (full plant).
    HelixWide,
    /// Take-off → cruise → banked turn → landing, 84.5 s (full plant by default).
    Tnl,
    /// A 10 m east / 10 m up step of the line at t = 5 s (full plant by default).
    Step,
}

impl ScenarioArg {
    /// The name `--scenario` takes and flights report.
    pub fn name(self) -> &'static str {
        match self {
            ScenarioArg::Helix => "helix",
            ScenarioArg::HelixWide => "helix-wide",
            ScenarioArg::Tnl => "tnl",
            ScenarioArg::Step => "step",
        }
    }

    /// The scenario called `name`, if built in.
    pub fn from_name(name: &str) -> Option<ScenarioArg> {
        <ScenarioArg as clap::ValueEnum>::from_str(name, false).ok()
    }
}

/// Default of `--max-rms`: the RMS e_tr [m] up to which a flight counts as
/// tracked (about a wing chord's worth of the Aerosonde's 2.9 m span; the
/// shipped FSMC stays under 0.5 m, a drifting sign-SMC is at 5.8 m), the
/// environment's default tracking threshold.
pub use fsmc_dsl::environment::DEFAULT_MAX_RMS;

/// Options shared by `sim` and `compare`.
#[derive(clap::Args, Clone, Debug)]
#[command(group = clap::ArgGroup::new("seeded").args(["disturbance", "env"]).multiple(true))]
pub struct FlightOptions {
    /// Built-in scenario (docs/scenarios.md).
    #[arg(long, value_enum, default_value_t = ScenarioArg::Tnl, conflicts_with = "trajectory")]
    pub scenario: ScenarioArg,
    /// Plant: full, design, or jsbsim:AIRCRAFT (a JSBSim aircraft, e.g.
    /// jsbsim:J3Cub; docs/jsbsim.md). Default: the scenario's own — design
    /// for helix, full otherwise.
    #[arg(long, value_name = "PLANT", value_parser = PlantArg::parse)]
    pub plant: Option<PlantArg>,
    /// Fly the scenario at this airspeed [m/s] instead of its 20 m/s, scaled
    /// (docs/scenarios.md "At another airspeed": time × V/20, positions ×
    /// (V/20)², so bank and flight-path angles stay). With --trajectory:
    /// the airspeed of its trimmed start (the path keeps its own speed).
    #[arg(long, value_name = "V")]
    pub airspeed: Option<f64>,
    /// Add the seeded random acceleration of docs/scenarios.md (10 ≤ t < 20 s).
    #[arg(long)]
    pub disturbance: bool,
    /// Seed of the disturbance and of the environment's draws (needs
    /// --disturbance or --env).
    #[arg(long, default_value_t = 7, requires = "seeded")]
    pub seed: u64,
    /// Fly a user trajectory CSV (`t,north,east,h[,vn,ve,vh,an,ae,ah]`) on the
    /// full plant instead of a built-in scenario.
    #[arg(long, value_name = "FILE.csv")]
    pub trajectory: Option<PathBuf>,
    /// Fly a --trajectory even when the feasibility check finds a point the
    /// plant cannot fly (it then only warns).
    #[arg(long, requires = "trajectory")]
    pub fly_infeasible: bool,
    /// Steady wind `n,e,d` [m/s] (full plant).
    #[arg(long, value_name = "N,E,D")]
    pub wind: Option<String>,
    /// A flight is "tracked" when its RMS e_tr is at most this [m] (for a
    /// step scenario: once settled, the transient left out); otherwise
    /// "not tracked", exit 1.
    #[arg(long, value_name = "M", default_value_t = DEFAULT_MAX_RMS)]
    pub max_rms: f64,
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
    /// Fly the controller in f32 (the interpreter in single precision, bit
    /// for bit the `fsmc gen --precision f32` code; docs/precision.md).
    #[arg(long, value_parser = crate::parse_precision, default_value = "f64", value_name = "f32|f64")]
    pub precision: Precision,
}

impl FlightOptions {
    /// A built-in scenario on `plant` with the command line's defaults (no
    /// disturbance, seed 7, no wind, no output files) — for library callers.
    ///
    /// # Panics
    /// When `scenario` is not a built-in name ([`Scenario::NAMES`]).
    pub fn new(scenario: &str, plant: PlantArg) -> Self {
        let Some(scenario) = ScenarioArg::from_name(scenario) else {
            panic!(
                "unknown scenario '{scenario}' (known: {})",
                Scenario::NAMES.join(", ")
            )
        };
        FlightOptions {
            scenario,
            plant: Some(plant),
            airspeed: None,
            disturbance: false,
            seed: 7,
            trajectory: None,
            fly_infeasible: false,
            wind: None,
            max_rms: DEFAULT_MAX_RMS,
            out: None,
            json: false,
            env: None,
            draw: None,
            truth: None,
            precision: Precision::F64,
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
    /// The tracking threshold of the verdict [m] (`--max-rms`).
    pub max_rms: f64,
    /// Wind and disturbance, in words (plot titles).
    pub environment: String,
    /// The plant flown, when it is not a built-in one (`jsbsim:J3Cub`).
    pub external_plant: Option<String>,
}

impl Run {
    /// Short column label: the spec's file stem.
    pub fn label(&self) -> String {
        self.spec
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| self.model.name.clone())
    }

    /// Completed with no defect, and the controller never had to hold its
    /// command (a held step flew no control law).
    pub fn flew_clean(&self) -> bool {
        self.flight.completed() && self.flight.defects.is_clean() && self.held_steps == 0
    }

    /// The RMS e_tr [m] the verdict compares with `max_rms`: over the whole
    /// flight, or for a scenario with a reference step over the flight
    /// without its transient (from the step until settled, 2 %). `None` when
    /// the step never settles.
    pub fn tracking_rms(&self) -> Option<f64> {
        let Some(step) = self.flight.step else {
            return Some(self.metrics.rms);
        };
        let settled = step.time + self.metrics.settling_time?;
        let e: Vec<f64> = self
            .flight
            .samples
            .iter()
            .filter(|s| s.t < step.time || s.t >= settled)
            .map(|s| fsmc_sim::metrics::e_tr(&[s.x[0], s.x[1], s.x[2]], &s.reference.position))
            .collect();
        Some(fsmc_sim::metrics::mste(&e).sqrt())
    }

    /// RMS e_tr within `max_rms` (see [`Run::tracking_rms`]).
    pub fn tracked(&self) -> bool {
        self.tracking_rms().is_some_and(|r| r <= self.max_rms)
    }

    /// A flight is good when it flew clean and tracked.
    pub fn ok(&self) -> bool {
        self.flew_clean() && self.tracked()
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
    /// The failure as one message (a spec's rendered diagnostics, or the text),
    /// for callers that report it themselves.
    pub fn message(self) -> String {
        match self {
            Failure::Spec { rendered, .. } => rendered,
            Failure::Usage(msg) | Failure::Data(msg) => msg,
        }
    }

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
/// another airframe is flown on that airframe (the equations stay the sim's
/// own): the block's airframe (`fsmc_sim::world::Airframe`); its name and envelope are the
/// controller's alone.
pub fn aircraft_of(p: &Plant) -> Aircraft {
    p.airframe
}

/// Largest wind component `--wind` takes [m/s] (a hurricane is ~70 m/s).
pub const MAX_WIND: f64 = 100.0;

fn parse_wind(text: &str) -> Result<[f64; 3], Failure> {
    let wind = fsmc_sim::replay::parse_vector::<3>(text, "--wind").map_err(Failure::Usage)?;
    if let Some(w) = wind.iter().find(|w| w.abs() > MAX_WIND) {
        return Err(Failure::Usage(format!(
            "--wind: {} m/s is beyond any physical wind (at most {MAX_WIND} m/s a component)",
            num(*w)
        )));
    }
    Ok(wind)
}

/// Builds the scenario the options describe, for a spec's airframe.
pub fn scenario_of(o: &FlightOptions, aircraft: Aircraft) -> Result<Scenario, Failure> {
    scenario_and_knots(o, aircraft).map(|(s, _)| s)
}

/// [`scenario_of`] and, for a `--trajectory`, the file's knots (for
/// messages that name a row).
fn scenario_and_knots(
    o: &FlightOptions,
    aircraft: Aircraft,
) -> Result<(Scenario, Vec<Knot>), Failure> {
    let mut knots = Vec::new();
    let plant = o.plant.as_ref().map(PlantArg::kind);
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
        knots = trajectory.knots().to_vec();
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "trajectory".into());
        Scenario::from_trajectory(&name, aircraft, trajectory)
            .map_err(|e| Failure::Data(format!("{}: {e}", path.display())))?
    } else {
        // A JSBSim aircraft starts in its own trim: the spec's plant need
        // not trim at V (docs/jsbsim.md).
        let build = if o.plant.as_ref().and_then(PlantArg::jsbsim).is_some() {
            Scenario::by_name_at_untrimmed
        } else {
            Scenario::by_name_at
        };
        build(o.scenario.name(), plant, aircraft, o.airspeed).map_err(|e| {
            match e {
                // Only the airspeed scaling says this (a bad or too slow V).
                fsmc_sim::scenario::ScenarioError::BadTrajectory(_) => {
                    Failure::Usage(format!("--airspeed: {e}"))
                }
                e => Failure::Usage(e.to_string()),
            }
        })?
    };
    if let (Some(v), true) = (o.airspeed, o.trajectory.is_some()) {
        scenario = trim_at(scenario, v)?;
    }
    if let Some(name) = o.plant.as_ref().and_then(PlantArg::jsbsim) {
        if o.disturbance {
            return Err(Failure::Usage(format!(
                "--disturbance: the JSBSim aircraft {name} takes no external force \
                 (docs/jsbsim.md); fly it in an --env instead"
            )));
        }
        scenario = scenario.airborne();
    }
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
    Ok((scenario, knots))
}

/// A user trajectory flies at its own speed: `--airspeed V` only sets the
/// airspeed of its trimmed start.
fn trim_at(mut scenario: Scenario, v: f64) -> Result<Scenario, Failure> {
    if !(v.is_finite() && v > 0.0) {
        return Err(Failure::Usage(format!(
            "--airspeed {} must be a positive number of m/s",
            num(v)
        )));
    }
    if let fsmc_sim::Start::Trim { airspeed, .. } = &mut scenario.start {
        *airspeed = v;
    }
    scenario.airspeed = v;
    Ok(scenario)
}

/// The feasibility check of a user trajectory (docs/scenarios.md): the first
/// point the spec's airframe cannot fly within its α envelope and thrust
/// limit, as an error (or a warning with `--fly-infeasible`).
fn check_feasible(
    spec: &Path,
    o: &FlightOptions,
    model: &Model,
    scenario: &Scenario,
    knots: &[Knot],
) -> Result<(), Failure> {
    let Some(path) = &o.trajectory else {
        return Ok(());
    };
    let aircraft = aircraft_of(&model.plant);
    let alpha_max = model.plant.envelope.alpha.max;
    let Some(limits) = FlightLimits::of(&aircraft, alpha_max, model.limits.thrust.max) else {
        return Err(Failure::Data(format!(
            "{}: the airframe of {} has no level trim within α ≤ {} deg and thrust ≤ {} N",
            path.display(),
            spec.display(),
            num(alpha_max.to_degrees()),
            num(model.limits.thrust.max)
        )));
    };
    let trajectory = scenario.trajectory.as_ref();
    if let Err(e) = feasibility::check(&aircraft, &limits, trajectory, scenario.wind_ned, knots) {
        let msg = format!(
            "{}: {e}; the plant flies level between {} and {} m/s (α ≤ {} deg, thrust ≤ {} N)",
            path.display(),
            num(limits.v_min),
            num(limits.v_max),
            num(alpha_max.to_degrees()),
            num(limits.thrust_max)
        );
        if !o.fly_infeasible {
            return Err(Failure::Data(format!(
                "{msg} (--fly-infeasible flies it anyway)"
            )));
        }
        eprintln!("warning: {msg}; flying it anyway (--fly-infeasible)");
    }
    // Feasible for the plant but outside the airspeed the controller is
    // designed for: it clamps the measured Va into its envelope
    // (docs/model.md §3.0), so say so.
    let envelope = model.plant.envelope.airspeed;
    let ((v_lo, t_lo), (v_hi, t_hi)) =
        feasibility::airspeed_extremes(trajectory, scenario.wind_ned);
    for (v, t, beyond) in [
        (v_lo, t_lo, v_lo < envelope.min),
        (v_hi, t_hi, v_hi > envelope.max),
    ] {
        if beyond {
            eprintln!(
                "warning: {}: the path's airspeed reaches {} m/s at t = {} s, outside the \
                 spec's airspeed envelope {} .. {} m/s (the controller clamps Va into it, \
                 docs/model.md §3.0)",
                path.display(),
                num(v),
                num(t),
                num(envelope.min),
                num(envelope.max)
            );
        }
    }
    // Scenario::from_trajectory starts every user path in the trim at the
    // scenario's airspeed.
    let v0 = trajectory.reference(0.0).velocity;
    let va0 = ((v0[0] - scenario.wind_ned[0]).powi(2)
        + (v0[1] - scenario.wind_ned[1]).powi(2)
        + (v0[2] - scenario.wind_ned[2]).powi(2))
    .sqrt();
    if (va0 - scenario.airspeed).abs() > 2.0 {
        eprintln!(
            "warning: {}: the path starts at an airspeed of {} m/s, the flight in the {} m/s \
             trim: expect a transient at the start",
            path.display(),
            num(va0),
            num(scenario.airspeed)
        );
    }
    Ok(())
}

/// The wind and disturbance of a scenario, in words.
pub fn environment_of(s: &Scenario) -> String {
    let wind = if s.wind_ned == [0.0; 3] {
        "no wind".to_string()
    } else {
        let [n, e, d] = s.wind_ned.map(num);
        format!("wind (n, e, d) = ({n}, {e}, {d}) m/s")
    };
    match &s.disturbance {
        Some(d) => format!("{wind}, random disturbance 10–20 s (seed {})", d.seed),
        None => format!("{wind}, no disturbance"),
    }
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
    let mut controller = AnyPrecision::new(&model, o.precision).map_err(|e| Failure::Spec {
        rendered: format!("error: {}: {e}\n", spec.display()),
        io: false,
    })?;
    if !(o.max_rms.is_finite() && o.max_rms > 0.0) {
        return Err(Failure::Usage(format!(
            "--max-rms {} must be a positive number of metres",
            num(o.max_rms)
        )));
    }
    let (scenario, knots) = scenario_and_knots(o, aircraft_of(&model.plant))?;
    check_feasible(spec, o, &model, &scenario, &knots)?;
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
    let limits = model.limits;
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
    let jsbsim = o.plant.as_ref().and_then(PlantArg::jsbsim).is_some();
    let (flight, metrics) = if o.env.is_some() || o.truth.is_some() || o.draw.is_some() || jsbsim {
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
        max_rms: o.max_rms,
        environment: match o.precision {
            Precision::F64 => environment_of(&scenario),
            p => format!("{}, controller in {}", environment_of(&scenario), p.name()),
        },
        external_plant: o
            .plant
            .as_ref()
            .and_then(PlantArg::jsbsim)
            .map(|n| format!("jsbsim:{n}")),
    })
}

/// Flies one draw of `--env` (and/or the `--truth` aircraft) with
/// `fsmc_sim::fly_in`, keeping every 1 kHz sample for the trace and plots:
/// the state is the true one, the command the one in force. A crash or an
/// infeasible draw ends the flight early with its typed reason.
pub(crate) fn fly_in_environment(
    controller: &mut dyn fsmc_runtime::Controller,
    scenario: &Scenario,
    model: &Model,
    o: &FlightOptions,
) -> Result<(Flight, Metrics), Failure> {
    use fsmc_sim::env::{fly_in, Draw};
    use fsmc_sim::scenario::Divergence;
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
    let mut jsbsim =
        match o.plant.as_ref().and_then(PlantArg::jsbsim) {
            Some(_) if o.truth.is_some() => return Err(Failure::Usage(
                "--truth flies a plant file on the full plant; a JSBSim aircraft is its own truth"
                    .into(),
            )),
            Some(name) => Some(open_jsbsim(name)?),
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
    let limits = model.limits;
    let mut samples = Vec::with_capacity(scenario.steps() + 1);
    let mut observe = |s: &fsmc_sim::env::EnvSample| samples.push(s.sample());
    let summary = match jsbsim.as_mut() {
        Some(plant) => {
            let setup = fsmc_sim::env::Setup {
                scenario,
                limits: &limits,
                env: &env,
                draw: &draw,
            };
            let flown = fsmc_sim::env::fly_plant(controller, plant, setup, Some(&mut observe));
            note_not_applied(&env, plant);
            flown.map_err(|e| jsbsim_failure(plant, e))?
        }
        None => fly_in(
            controller,
            scenario,
            &limits,
            &env,
            &draw,
            Some(&mut observe),
        )
        .map_err(|e| Failure::Usage(format!("--env: {e}")))?,
    };
    let diverged = Divergence::of(&summary.outcome);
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

/// Starts the bridge on a JSBSim aircraft (docs/jsbsim.md); without JSBSim,
/// one line says how to install it (exit 2).
pub fn open_jsbsim(name: &str) -> Result<fsmc_sim::jsbsim::JsbsimPlant, Failure> {
    fsmc_sim::jsbsim::JsbsimPlant::open(name)
        .map_err(|e| Failure::Usage(format!("--plant jsbsim:{name}: {e}")))
}

/// A JSBSim flight that could not be flown: its trim failure (JSBSim's own
/// words) is bad data for that aircraft (exit 1); the rest is the environment's.
pub fn jsbsim_failure(
    plant: &fsmc_sim::jsbsim::JsbsimPlant,
    e: fsmc_sim::env::EnvError,
) -> Failure {
    match e {
        fsmc_sim::env::EnvError::Trim(why) => {
            Failure::Data(format!("jsbsim:{}: {why}", plant.info().aircraft))
        }
        e => Failure::Usage(format!("--env: {e}")),
    }
}

/// Says which part of the environment's plant perturbation a JSBSim
/// aircraft cannot take (docs/jsbsim.md): all but its mass, through a point
/// mass when it has one.
pub fn note_not_applied(env: &fsmc_sim::Environment, plant: &fsmc_sim::jsbsim::JsbsimPlant) {
    use fsmc_sim::flight_plant::Plant;
    let fsmc_sim::env::Truth::Perturbed(p) = env.truth else {
        return;
    };
    let can = plant.profile().perturbable;
    let mut skipped = Vec::new();
    if p.aero > 0.0 || p.aero_zero > 0.0 {
        skipped.push("aerodynamic coefficients");
    }
    if p.mass > 0.0 && !can.mass {
        skipped.push("mass (the aircraft has no point mass)");
    }
    if p.inertia > 0.0 {
        skipped.push("inertia");
    }
    if !skipped.is_empty() {
        eprintln!(
            "note: the environment's plant perturbation of {} is not applied to JSBSim's {} \
             (docs/jsbsim.md){}",
            skipped.join(", "),
            plant.info().aircraft,
            if can.mass && p.mass > 0.0 {
                "; its mass is"
            } else {
                ""
            }
        );
    }
}

/// Sub-folder names of `compare --out`: each run's label, made distinct
/// (`x`, `x-2`, …) when two specs share a file stem (`compare A A`).
pub fn folder_names(runs: &[Run]) -> Vec<String> {
    let mut names: Vec<String> = Vec::with_capacity(runs.len());
    for run in runs {
        let label = run.label();
        let mut name = label.clone();
        let mut k = 1;
        while names.contains(&name) {
            k += 1;
            name = format!("{label}-{k}");
        }
        names.push(name);
    }
    names
}

fn write_outputs(dir: &Path, runs: &[Run]) -> Result<(), Failure> {
    let io = |e: std::io::Error| Failure::Usage(format!("cannot write to {}: {e}", dir.display()));
    std::fs::create_dir_all(dir).map_err(io)?;
    let names = folder_names(runs);
    for (run, name) in runs.iter().zip(&names) {
        let sub = if runs.len() == 1 {
            dir.to_path_buf()
        } else {
            dir.join(name)
        };
        std::fs::create_dir_all(&sub).map_err(io)?;
        report::write_run(&sub, run)
            .map_err(|e| Failure::Usage(format!("{}: {e}", sub.display())))?;
    }
    if runs.len() > 1 {
        // One set of figures with every spec overlaid (the thesis's Figs. 5.x).
        report::write_overlay(dir, runs, &names)
            .map_err(|e| Failure::Usage(format!("{}: {e}", dir.display())))?;
    }
    Ok(())
}

/// The exit code of `sim` (`compare == false`): 1 unless the flight is
/// tracked and clean. For `compare` a spec that flies cleanly but does not
/// track is a result of the comparison (a baseline such as the sign-SMC is
/// there to be worse), reported on stderr and in the table's status row;
/// only a flight that fails — diverges, crashes, leaves a limit, holds its
/// command — makes it exit 1.
/// The exit code of `sim` (its flight must be tracked and clean) and of
/// `compare`: there the first spec must fly clean, and a baseline (every
/// later spec) fails the command only with a defect of its own (a command
/// beyond a limit, a held step); a baseline that does not track or leaves
/// the path is a result of the comparison, noted on stderr.
fn finish(runs: &[Run], compare: bool) -> ExitCode {
    let mut code = ExitCode::SUCCESS;
    for (i, run) in runs.iter().enumerate() {
        if !run.ok() {
            let defect_free = run.flight.defects.is_clean() && run.held_steps == 0;
            let fails = !compare || (i == 0 && !run.flew_clean()) || (i > 0 && !defect_free);
            eprintln!(
                "{}{}: {}",
                if fails { "" } else { "note: " },
                run.spec.display(),
                report::verdict(run)
            );
            if fails {
                code = ExitCode::from(1);
            }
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
    finish(&runs, false)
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
    finish(&runs, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 3.2 is typed in the plant file and, for the simulator that must
    /// not read the controller's files, in `Aircraft::aerosonde()`: the two
    /// agree to the bit, through the one bridge. The file's plant also
    /// stalls, by default 2° beyond its α envelope (docs/model.md §1.1);
    /// Table 3.2 itself is linear.
    #[test]
    fn shipped_plant_file_is_the_simulators_aerosonde() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/aerosonde_plant.fsmc");
        let plant = fsmc_dsl::load_plant_file(&path)
            .unwrap_or_else(|r| panic!("{}", r.render(false)))
            .plant;
        let stall = fsmc_sim::world::Stall::beyond(plant.envelope.alpha);
        assert_eq!(
            aircraft_of(&plant),
            Aircraft {
                stall,
                ..Aircraft::aerosonde()
            }
        );
    }
}
