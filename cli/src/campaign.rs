//! `fsmc campaign`: Monte-Carlo flights of several specs in one environment
//! (paired draws, parallel, shardable), and `fsmc campaign merge` of shard
//! outputs. The machinery is the `fsmc-campaign` crate; this module loads the
//! files, flies the jobs and prints and writes the results.
use std::{
    fmt::Write as _,
    io::{BufWriter, IsTerminal, Write as _},
    path::{Path, PathBuf},
    process::ExitCode,
    sync::Mutex,
    time::Instant,
};

use fsmc_campaign::{
    factor_names, merge, record_of, report, run, shard::sha256_hex, shard::FORMAT, FlightRecord,
    Header, Job, PerActuator, Report, Shard, ShardResult, SpecId, Stats,
};
use fsmc_codegen::ir::Precision;
use fsmc_codegen::AnyPrecision;
use fsmc_dsl::model::Model;
use fsmc_runtime::{Actuator, Limits};
use fsmc_sim::{
    env::{check_flyable, fly_in, fly_plant, Draw, EnvError, EnvSample, Setup, Truth},
    jsbsim::JsbsimPlant,
    scenario::Scenario,
};

use crate::{
    environment::sim_environment,
    plot::campaign::{self as campaign_plot, WorstPath},
    sim::{aircraft_of, Failure},
};

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct CampaignArgs {
    #[command(subcommand)]
    pub command: Option<CampaignCommand>,
    #[command(flatten)]
    pub run: RunArgs,
}

#[derive(clap::Subcommand)]
pub enum CampaignCommand {
    /// Combine the shard outputs (`--out DIR` of each shard) into the report
    /// of the unsharded campaign.
    Merge(MergeArgs),
}

/// `fsmc campaign SPEC... --env FILE …`.
#[derive(clap::Args, Clone, Debug)]
pub struct RunArgs {
    /// Specs to fly; every spec flies the same draws (paired).
    #[arg(required = true)]
    pub specs: Vec<PathBuf>,
    /// Environment file (`environment NAME { … }`, e.g. specs/env/realistic.fsmc).
    #[arg(long, value_name = "FILE", required = true)]
    pub env: Option<PathBuf>,
    /// Flights per spec and scenario (draw indices 0..N).
    #[arg(long, default_value_t = 100, value_name = "N")]
    pub flights: u64,
    /// Seed of the draws.
    #[arg(long, default_value_t = 1, value_name = "S")]
    pub seed: u64,
    /// Built-in scenarios, comma-separated (helix, helix-wide, tnl, step).
    #[arg(long, default_value = "tnl,helix-wide", value_name = "A,B")]
    pub scenario: String,
    /// Worker threads (default: one per core).
    #[arg(long, value_name = "T")]
    pub threads: Option<usize>,
    /// Fly only shard K of N (1 ≤ K ≤ N): the K-th slice of the draw indices.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Fly only the first S seconds of each scenario (quick checks; part of
    /// the campaign's identity).
    #[arg(long, value_name = "S", hide = true)]
    pub duration: Option<f64>,
    /// Print one JSON object (keys in the README) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the per-flight CSV, this shard's result (for merge), the report
    /// JSON and the plots here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Fly the controllers in f32 (the interpreter in single precision;
    /// labels become `spec@f32`; docs/precision.md).
    #[arg(long, value_parser = crate::parse_precision, default_value = "f64", value_name = "f32|f64")]
    pub precision: Precision,
    /// Fly on this plant: full (default) or jsbsim:AIRCRAFT (docs/jsbsim.md;
    /// one JSBSim process per worker thread).
    #[arg(long, value_name = "PLANT", value_parser = crate::sim::PlantArg::parse)]
    pub plant: Option<crate::sim::PlantArg>,
    /// Fly the scenarios at this airspeed [m/s] (docs/scenarios.md "At
    /// another airspeed").
    #[arg(long, value_name = "V")]
    pub airspeed: Option<f64>,
}

impl RunArgs {
    /// A campaign with the command line's defaults, for library callers.
    pub fn new(specs: &[&Path], env: &Path, flights: u64, scenarios: &str) -> RunArgs {
        RunArgs {
            specs: specs.iter().map(|p| p.to_path_buf()).collect(),
            env: Some(env.to_path_buf()),
            flights,
            seed: 1,
            scenario: scenarios.into(),
            threads: Some(1),
            shard: None,
            duration: None,
            json: false,
            out: None,
            precision: Precision::F64,
            plant: None,
            airspeed: None,
        }
    }

    /// The JSBSim aircraft flown, if `--plant jsbsim:AIRCRAFT`.
    fn jsbsim(&self) -> Option<&str> {
        self.plant.as_ref().and_then(crate::sim::PlantArg::jsbsim)
    }
}

#[derive(clap::Args, Clone, Debug)]
pub struct MergeArgs {
    /// Shard output folders (or `shard-K-of-N.json` files).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the merged per-flight CSV, result, report JSON and plots here
    /// (`worst_path`: the worst flight flown again from the spec and
    /// environment files the shards recorded, if they are still the same).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// A spec ready to fly: its controller (cloned per flight), its airframe's
/// scenarios and its limits.
struct Flyer {
    path: PathBuf,
    controller: AnyPrecision,
    limits: Limits,
    /// The environment as the flight loop flies it for this spec.
    env: fsmc_sim::Environment,
    /// One per campaign scenario, in the header's order.
    scenarios: Vec<Scenario>,
}

/// A loaded campaign, ready to run.
pub struct Prepared {
    pub header: Header,
    pub shard: Shard,
    pub threads: usize,
    env_path: PathBuf,
    flyers: Vec<Flyer>,
    /// The JSBSim aircraft flown instead of the built-in plant, if any.
    jsbsim: Option<JsbsimPool>,
}

/// Idle JSBSim bridges of one aircraft: a flight takes one (or opens a new
/// one) and gives it back, so each worker thread keeps its own process.
struct JsbsimPool {
    aircraft: String,
    idle: Mutex<Vec<JsbsimPlant>>,
}

impl JsbsimPool {
    /// The pool with one bridge opened (so a missing JSBSim or an unknown
    /// aircraft fails before the campaign).
    fn open(aircraft: &str) -> Result<JsbsimPool, Failure> {
        let first = crate::sim::open_jsbsim(aircraft)?;
        Ok(JsbsimPool {
            aircraft: aircraft.to_string(),
            idle: Mutex::new(vec![first]),
        })
    }

    /// Flies `fly` on an idle bridge (a new one when none is idle).
    fn with<T>(&self, fly: impl FnOnce(&mut JsbsimPlant) -> T) -> Result<T, String> {
        let idle = self.idle.lock().unwrap_or_else(|p| p.into_inner()).pop();
        let mut plant = match idle {
            Some(p) => p,
            None => JsbsimPlant::open(&self.aircraft).map_err(|e| e.to_string())?,
        };
        let out = fly(&mut plant);
        if plant.failure().is_none() {
            self.idle
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .push(plant);
        }
        Ok(out)
    }
}

fn usage(msg: impl Into<String>) -> Failure {
    Failure::Usage(msg.into())
}

fn spec_failure(r: fsmc_dsl::Report) -> Failure {
    Failure::Spec {
        rendered: r.render(std::io::stderr().is_terminal()),
        io: r.is_io(),
    }
}

fn label_of(path: &Path, model: &Model, precision: Precision) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| model.name.clone());
    match precision {
        Precision::F64 => stem,
        // Part of the campaign's identity: f32 and f64 shards never merge.
        p => format!("{stem}{}{}", PRECISION_MARK, p.name()),
    }
}

/// Between a spec's label and the precision it flies in, when not f64
/// (`aerosonde_fsmc@f32`).
const PRECISION_MARK: char = '@';

/// The precision a campaign's labels name (`merge` flies its worst flight
/// again in it).
fn precision_of(header: &Header) -> Precision {
    let named = |s: &SpecId| {
        s.label
            .rsplit_once(PRECISION_MARK)
            .and_then(|(_, p)| Precision::from_name(p))
    };
    header
        .specs
        .first()
        .and_then(named)
        .unwrap_or(Precision::F64)
}

/// A checked spec a campaign flies: its model and the path it is known by
/// (its label and the record's spec path; the file need not exist).
#[derive(Clone, Debug)]
pub struct CheckedSpec {
    pub path: PathBuf,
    pub model: Model,
}

/// Checks the arguments and loads specs and environment.
pub fn prepare(args: &RunArgs) -> Result<Prepared, Failure> {
    check_run_args(args)?;
    let env_path = args
        .env
        .clone()
        .ok_or_else(|| usage("--env FILE is required (e.g. specs/env/ideal.fsmc)"))?;
    let environment = fsmc_dsl::load_environment_file(&env_path)
        .map_err(spec_failure)?
        .environment;
    let specs = args
        .specs
        .iter()
        .map(|path| {
            let model = fsmc_dsl::load_file(path).map_err(spec_failure)?.model;
            Ok(CheckedSpec {
                path: path.clone(),
                model,
            })
        })
        .collect::<Result<Vec<_>, Failure>>()?;
    prepare_checked(args, &specs, &environment, &env_path)
}

/// The command line's numbers, shard and scenarios, checked.
fn check_run_args(args: &RunArgs) -> Result<(Shard, Vec<String>), Failure> {
    if args.flights == 0 {
        return Err(usage("--flights must be at least 1"));
    }
    if args.duration.is_some_and(|d| !(d.is_finite() && d > 0.0)) {
        return Err(usage("--duration must be a positive number of seconds"));
    }
    if args.threads == Some(0) {
        return Err(usage("--threads must be at least 1"));
    }
    match &args.plant {
        Some(crate::sim::PlantArg::Design) => {
            return Err(usage(
                "--plant design: a campaign flies in air (full or jsbsim:AIRCRAFT)",
            ))
        }
        Some(crate::sim::PlantArg::Jsbsim(_)) if args.shard.is_some() => {
            return Err(usage(
                "--shard: a campaign on JSBSim runs whole (its merge would fly the worst \
                 flight again on the built-in plant)",
            ))
        }
        _ => {}
    }
    let shard = match &args.shard {
        Some(s) => Shard::parse(s).map_err(|e| usage(e.to_string()))?,
        None => Shard::ALL,
    };
    Ok((shard, scenario_names(args)?))
}

/// `--scenario A,B`: known built-in names, each once.
fn scenario_names(args: &RunArgs) -> Result<Vec<String>, Failure> {
    let names: Vec<String> = args
        .scenario
        .split(',')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect();
    if names.is_empty() {
        return Err(usage(format!(
            "--scenario: no scenario given (known: {})",
            Scenario::NAMES.join(", ")
        )));
    }
    for (i, n) in names.iter().enumerate() {
        if !Scenario::NAMES.contains(&n.as_str()) {
            return Err(usage(format!(
                "--scenario: unknown scenario '{n}' (known: {})",
                Scenario::NAMES.join(", ")
            )));
        }
        if names[..i].contains(n) {
            return Err(usage(format!("--scenario: '{n}' is listed twice")));
        }
    }
    Ok(names)
}

/// The in-memory campaign: checked `specs` in a loaded `environment` (known
/// by `env_path`), with the flights, seed, scenarios, shard, threads and
/// duration of `args` (its `specs` and `env` are not read). `fsmc tune`
/// flies its candidates through this, as `fsmc campaign` does its files.
pub fn prepare_checked(
    args: &RunArgs,
    specs: &[CheckedSpec],
    environment: &fsmc_dsl::environment::Environment,
    env_path: &Path,
) -> Result<Prepared, Failure> {
    let (shard, names) = check_run_args(args)?;
    let flyers = specs
        .iter()
        .map(|spec| flyer(args, spec, &names, environment, env_path))
        .collect::<Result<Vec<_>, Failure>>()?;
    let threads = args.threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let environment_sha256 = if environment.source.hash.is_empty() {
        sha256_hex(format!("{environment:?}").as_bytes())
    } else {
        environment.source.hash.clone()
    };
    let header = Header {
        format: FORMAT,
        specs: specs
            .iter()
            .map(|s| SpecId {
                label: label_of(&s.path, &s.model, args.precision),
                sha256: s.model.source.hash.clone(),
            })
            .collect(),
        environment: environment.name.clone(),
        environment_sha256,
        seed: args.seed,
        flights: args.flights,
        scenarios: names,
        duration_s: args.duration,
        threshold_m: environment.tracking.max_rms,
        factor_names: if flyers
            .iter()
            .any(|f| matches!(f.env.truth, Truth::Perturbed(_)))
        {
            factor_names()
        } else {
            Vec::new()
        },
    };
    let jsbsim = args.jsbsim().map(JsbsimPool::open).transpose()?;
    if let (Some(pool), Some(f)) = (&jsbsim, flyers.first()) {
        let _ = pool.with(|plant| crate::sim::note_not_applied(&f.env, plant));
    }
    Ok(Prepared {
        header,
        shard,
        threads,
        env_path: env_path.to_path_buf(),
        flyers,
        jsbsim,
    })
}

/// One spec made ready to fly the campaign's scenarios in its environment.
fn flyer(
    args: &RunArgs,
    spec: &CheckedSpec,
    names: &[String],
    environment: &fsmc_dsl::environment::Environment,
    env_path: &Path,
) -> Result<Flyer, Failure> {
    let (path, model) = (&spec.path, &spec.model);
    let controller = AnyPrecision::new(model, args.precision).map_err(|e| Failure::Spec {
        rendered: format!("error: {}: {e}\n", path.display()),
        io: false,
    })?;
    let aircraft = aircraft_of(&model.plant);
    let mut scenarios = names
        .iter()
        .map(|n| {
            // A JSBSim aircraft starts in its own trim (docs/jsbsim.md).
            if args.jsbsim().is_some() {
                Scenario::by_name_at_untrimmed(n, None, aircraft, args.airspeed)
            } else {
                Scenario::by_name_at(n, None, aircraft, args.airspeed)
            }
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| match e {
            // Only the airspeed scaling says this (a bad or too slow V).
            fsmc_sim::scenario::ScenarioError::BadTrajectory(_) => {
                usage(format!("--airspeed: {e}"))
            }
            e => Failure::Data(format!("{}: {e}", path.display())),
        })?;
    if args.jsbsim().is_some() {
        scenarios = scenarios.into_iter().map(Scenario::airborne).collect();
    }
    if let Some(d) = args.duration {
        for s in &mut scenarios {
            s.duration = s.duration.min(d);
        }
    }
    let env = sim_environment(environment, model, None)
        .map_err(|e| usage(format!("{}: {e}", env_path.display())))?;
    for s in &scenarios {
        check_flyable(&env, s).map_err(|e| usage(format!("{}: {e}", env_path.display())))?;
    }
    Ok(Flyer {
        path: path.clone(),
        limits: model.limits,
        env,
        controller,
        scenarios,
    })
}

impl Prepared {
    /// The worst of `records` ([`worst`]) flown again, with its path for
    /// the `worst_path` plot.
    fn fly_worst(&self, records: &[FlightRecord]) -> Option<(FlightRecord, WorstPath)> {
        let w = worst(records)?;
        let job = Job {
            spec: w.spec as usize,
            scenario: w.scenario as usize,
            draw: w.draw,
        };
        let mut path = WorstPath::default();
        self.fly_observed(job, Some(&mut path));
        Some((w.clone(), path))
    }

    /// Flies one job; `path` collects the flown and reference positions
    /// at 100 Hz (for the worst flight's plot).
    fn fly_observed(&self, job: Job, mut path: Option<&mut WorstPath>) -> FlightRecord {
        let f = &self.flyers[job.spec];
        let scenario = &f.scenarios[job.scenario];
        let draw = Draw::new(
            &f.env,
            &scenario.aircraft,
            scenario,
            self.header.seed,
            job.draw,
        );
        let mut controller = f.controller.clone();
        let mut held = 0u64;
        let mut observer = |s: &EnvSample| {
            if s.controller_ran && s.command.held {
                held += 1;
            }
            if let Some(p) = path.as_deref_mut() {
                if s.k % 10 == 0 {
                    p.flown.push([s.x[0], s.x[1], -s.x[2]]);
                    let r = s.reference.position;
                    p.reference.push([r[0], r[1], -r[2]]);
                }
            }
        };
        let key = (job.spec as u32, job.scenario as u32, job.draw);
        let flown = match &self.jsbsim {
            Some(pool) => {
                let setup = Setup {
                    scenario,
                    limits: &f.limits,
                    env: &f.env,
                    draw: &draw,
                };
                pool.with(|plant| fly_plant(&mut controller, plant, setup, Some(&mut observer)))
                    .unwrap_or_else(|e| Err(EnvError::Trim(e)))
            }
            None => fly_in(
                &mut controller,
                scenario,
                &f.limits,
                &f.env,
                &draw,
                Some(&mut observer),
            ),
        };
        match flown {
            Ok(summary) => record_of(key, &summary, held, &self.header.factor_names),
            // Only the draw can fail here: `prepare` checked the environment
            // against every spec and scenario (`check_flyable`).
            Err(e @ EnvError::Trim(_)) => {
                FlightRecord::not_flown(key, "no trim of the drawn aircraft", &e.to_string())
            }
            Err(e) => unreachable!("checked before the campaign: {e}"),
        }
    }

    /// Flies one job: the one place that knows how a campaign flight is flown.
    fn fly_job(&self, job: Job) -> FlightRecord {
        self.fly_observed(job, None)
    }

    /// Flies this shard; a progress bar on stderr when `progress`.
    pub fn run(&self, progress: bool) -> Result<ShardResult, Failure> {
        let started = Instant::now();
        let last = Mutex::new(None::<Instant>);
        let bar = |done: usize, total: usize| {
            if !progress {
                return;
            }
            let mut last = last.lock().unwrap_or_else(|p| p.into_inner());
            let now = Instant::now();
            if done < total && last.is_some_and(|l| now.duration_since(l).as_secs_f64() < 0.2) {
                return;
            }
            *last = Some(now);
            eprint!(
                "\r{}",
                progress_line(done, total, started.elapsed().as_secs_f64())
            );
            if done == total {
                eprintln!();
            }
        };
        let records = run(
            &self.header,
            self.shard,
            self.threads,
            &|job| self.fly_job(job),
            &bar,
        )
        .map_err(|e| usage(e.to_string()))?;
        Ok(ShardResult {
            campaign: self.header.clone(),
            shard: self.shard,
            spec_paths: self
                .flyers
                .iter()
                .map(|f| f.path.display().to_string())
                .collect(),
            environment_path: self.env_path.display().to_string(),
            records,
        })
    }
}

/// `[#####-----]  412/1000 flights  41 %  20 s, ETA 28 s`.
pub fn progress_line(done: usize, total: usize, elapsed: f64) -> String {
    const WIDTH: usize = 30;
    let frac = if total == 0 {
        1.0
    } else {
        done as f64 / total as f64
    };
    let filled = ((frac * WIDTH as f64).round() as usize).min(WIDTH);
    let eta = if done == 0 {
        "ETA —".to_string()
    } else if done == total {
        "done".to_string()
    } else {
        format!(
            "ETA {}",
            clock(elapsed / done as f64 * (total - done) as f64)
        )
    };
    format!(
        "  [{}{}] {done:>w$}/{total} flights {:>3.0} %  {}, {eta}   ",
        "#".repeat(filled),
        "-".repeat(WIDTH - filled),
        frac * 100.0,
        clock(elapsed),
        w = total.to_string().len()
    )
}

fn clock(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    if s >= 3600 {
        format!("{}h{:02}m", s / 3600, s / 60 % 60)
    } else if s >= 60 {
        format!("{}m{:02}s", s / 60, s % 60)
    } else {
        format!("{s} s")
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v:.digits$}"),
        _ => "—".into(),
    }
}

fn per(v: Option<PerActuator>, i: usize, digits: usize) -> String {
    opt(v.map(|p| p.of(Actuator::ALL[i])), digits)
}

fn reasons(m: &std::collections::BTreeMap<String, u64>) -> String {
    m.iter()
        .map(|(k, v)| format!("{v} {k}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The campaign table: one column per spec, a section per scenario and one
/// over all scenarios.
pub fn table(r: &Report) -> String {
    let mut out = String::new();
    let h = &r.campaign;
    let _ = writeln!(
        out,
        "campaign: environment {} ({}…), seed {}, {} flights per spec and scenario, \
         tracked = completed with RMS e_tr ≤ {} m",
        h.environment,
        &h.environment_sha256[..h.environment_sha256.len().min(12)],
        h.seed,
        h.flights,
        h.threshold_m
    );
    let width = r
        .specs
        .iter()
        .map(|s| s.spec.chars().count())
        .max()
        .unwrap_or(0)
        .max(12)
        + 2;
    let mut sections: Vec<(String, Vec<&Stats>)> = h
        .scenarios
        .iter()
        .map(|name| {
            (
                format!("scenario {name}"),
                r.specs.iter().map(|s| &s.scenarios[name]).collect(),
            )
        })
        .collect();
    if h.scenarios.len() > 1 {
        sections.push((
            "all scenarios".into(),
            r.specs.iter().map(|s| &s.overall).collect(),
        ));
    }
    for (title, stats) in sections {
        let _ = writeln!(out);
        let _ = write!(out, "{title:<34}");
        for s in &r.specs {
            let _ = write!(out, "{:>width$}", s.spec);
        }
        let _ = writeln!(out);
        let mut row = |name: &str, f: &dyn Fn(&Stats) -> String| {
            let _ = write!(out, "  {name:<32}");
            for s in &stats {
                let _ = write!(out, "{:>width$}", f(s));
            }
            let _ = writeln!(out);
        };
        let pct = |f: Option<f64>| f.map_or("—".into(), |f| format!("{:.1} %", f * 100.0));
        row("flights", &|s| s.flights.to_string());
        row("tracked fraction (of all)", &|s| pct(s.tracked_fraction));
        row("tracked", &|s| s.tracked.to_string());
        row("untracked (completed)", &|s| s.untracked.to_string());
        row("crashed", &|s| s.crashed.to_string());
        row("diverged", &|s| s.diverged.to_string());
        row("stalled", &|s| s.stalled.to_string());
        row("infeasible on the wing alone", &|s| {
            format!("{} ({} tracked)", s.infeasible, s.infeasible_tracked)
        });
        row("tracked of the others", &|s| {
            pct(s.tracked_fraction_of_feasible)
        });
        row("defective (limit/held)", &|s| s.defective.to_string());
        row("RMS e_tr median [m]", &|s| opt(s.rms_m.median, 3));
        row("RMS e_tr p95 [m]", &|s| opt(s.rms_m.p95, 3));
        row("RMS e_tr max [m]", &|s| opt(s.rms_m.max, 3));
        row("max e_tr, completed [m]", &|s| opt(s.max_e_tr_m, 3));
        let names = Actuator::ALL.map(Actuator::name);
        for (i, a) in names.iter().enumerate() {
            row(&format!("chattering cmd {a} [1/s]"), &|s| {
                per(s.chattering_command, i, 4)
            });
        }
        for (i, a) in names.iter().enumerate() {
            row(&format!("chattering pos {a} [1/s]"), &|s| {
                per(s.chattering_position, i, 4)
            });
        }
        for (i, a) in names.iter().enumerate() {
            row(&format!("saturated {a}"), &|s| {
                per(s.saturation_fraction, i, 4)
            });
        }
        for (i, a) in names.iter().enumerate() {
            row(&format!("rate-limited {a}"), &|s| {
                per(s.rate_limited_fraction, i, 4)
            });
        }
        if stats.iter().any(|s| s.touchdown.is_some()) {
            fn td(s: &Stats, f: &dyn Fn(&fsmc_campaign::TouchdownStats) -> String) -> String {
                s.touchdown.as_ref().map_or("—".into(), f)
            }
            row("touchdowns", &|s| td(s, &|t| t.count.to_string()));
            row("touchdown along mean ± σ [m]", &|s| {
                td(s, &|t| {
                    format!("{:.1} ± {:.1}", t.along_mean_m, t.along_std_m)
                })
            });
            row("touchdown cross mean ± σ [m]", &|s| {
                td(s, &|t| {
                    format!("{:.2} ± {:.2}", t.cross_mean_m, t.cross_std_m)
                })
            });
            row("sink rate mean / max [m/s]", &|s| {
                td(s, &|t| {
                    format!("{:.2} / {:.2}", t.sink_mean_m_s, t.sink_max_m_s)
                })
            });
        }
        let notes: Vec<String> = r
            .specs
            .iter()
            .zip(&stats)
            .filter_map(|(spec, s)| {
                let mut parts = Vec::new();
                if !s.failure_reasons.is_empty() {
                    parts.push(format!("failed: {}", reasons(&s.failure_reasons)));
                }
                if !s.infeasible_reasons.is_empty() {
                    parts.push(format!("infeasible: {}", reasons(&s.infeasible_reasons)));
                }
                (!parts.is_empty()).then(|| format!("  {}: {}", spec.spec, parts.join("; ")))
            })
            .collect();
        for n in notes {
            let _ = writeln!(out, "{n}");
        }
    }
    out
}

/// Quotes a command-line word for a POSIX shell when it needs it.
fn shell_word(w: &str) -> String {
    if !w.is_empty()
        && w.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
    {
        w.to_string()
    } else {
        format!("'{}'", w.replace('\'', r"'\''"))
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn num_or_empty(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite())
        .map_or(String::new(), |v| v.to_string())
}

/// The per-flight CSV: one row per flight, with the command that flies that
/// flight again.
pub fn flights_csv(result: &ShardResult, out: &mut dyn std::io::Write) -> std::io::Result<()> {
    let h = &result.campaign;
    let mut cols: Vec<String> = [
        "seed",
        "draw",
        "spec",
        "scenario",
        "verdict",
        "reason",
        "flown_s",
        "rms_m",
        "max_e_tr_m",
        "wind_n_m_s",
        "wind_e_m_s",
        "wind_d_m_s",
        "wind_speed_m_s",
        "trim_alpha_deg",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    cols.extend(h.factor_names.iter().map(|f| format!("factor_{f}")));
    for group in [
        "chattering_cmd",
        "chattering_pos",
        "saturated",
        "rate_limited",
    ] {
        cols.extend(Actuator::ALL.map(|a| format!("{group}_{}", a.name())));
    }
    cols.extend(
        [
            "touchdown_along_m",
            "touchdown_cross_m",
            "touchdown_sink_m_s",
            "limit_violations",
            "held_steps",
            "detail",
            "beyond_stall_s",
            "infeasible",
            "infeasible_detail",
            "fly_again",
        ]
        .iter()
        .map(|s| s.to_string()),
    );
    writeln!(out, "{}", cols.join(","))?;
    for r in &result.records {
        let spec_path = result
            .spec_paths
            .get(r.spec as usize)
            .cloned()
            .unwrap_or_default();
        let scenario = &h.scenarios[r.scenario as usize];
        let d = &r.draw_info;
        let mut row = vec![
            h.seed.to_string(),
            r.draw.to_string(),
            csv_field(&h.specs[r.spec as usize].label),
            scenario.clone(),
            r.verdict.name().to_string(),
            csv_field(r.reason.as_deref().unwrap_or("")),
            r.flown_s.to_string(),
            num_or_empty(r.rms_m),
            num_or_empty(r.max_e_tr_m),
            d.wind_ned[0].to_string(),
            d.wind_ned[1].to_string(),
            d.wind_ned[2].to_string(),
            d.wind_speed().to_string(),
            num_or_empty(d.trim_alpha_rad.map(f64::to_degrees)),
        ];
        row.extend(d.factors.iter().map(|f| f.to_string()));
        for group in [
            r.chattering_command,
            r.chattering_position,
            r.saturation_fraction,
            r.rate_limited_fraction,
        ] {
            row.extend(group.iter().map(|v| v.to_string()));
        }
        let td = r.touchdown;
        row.push(num_or_empty(td.map(|t| t.along_m)));
        row.push(num_or_empty(td.map(|t| t.cross_m)));
        row.push(num_or_empty(td.map(|t| t.sink_m_s)));
        row.push(r.limit_violations.to_string());
        row.push(r.held_steps.to_string());
        row.push(csv_field(r.detail.as_deref().unwrap_or("")));
        row.push(r.beyond_stall_s.to_string());
        row.push(csv_field(r.infeasible.as_deref().unwrap_or("")));
        row.push(csv_field(r.infeasible_detail.as_deref().unwrap_or("")));
        let again = format!(
            "fsmc sim {} --scenario {} --env {} --draw {} --seed {}",
            shell_word(&spec_path),
            shell_word(scenario),
            shell_word(&result.environment_path),
            r.draw,
            h.seed
        );
        row.push(csv_field(&again));
        writeln!(out, "{}", row.join(","))?;
    }
    Ok(())
}

/// Writes `path` through a buffered file, whole ([`crate::write_whole`]).
fn write_whole(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), Failure> {
    crate::write_whole(path, |partial| {
        let mut w = BufWriter::new(std::fs::File::create(partial)?);
        write(&mut w)?;
        w.flush()
    })
    .map_err(|e: std::io::Error| usage(format!("cannot write {}: {e}", path.display())))
}

fn write_json<T: serde::Serialize>(path: &Path, value: &T, pretty: bool) -> Result<(), Failure> {
    write_whole(path, |w| {
        if pretty {
            serde_json::to_writer_pretty(&mut *w, value)?;
        } else {
            serde_json::to_writer(&mut *w, value)?;
        }
        w.write_all(b"\n")
    })
}

/// The worst completed-or-not flight: the highest RMS among all flights, a
/// failed flight (crashed, diverged, stalled) before any completed one.
pub fn worst(records: &[FlightRecord]) -> Option<&FlightRecord> {
    records.iter().filter(|r| r.flown_s > 0.0).max_by(|a, b| {
        let key = |r: &FlightRecord| {
            if r.verdict.completed() {
                r.rms_m.unwrap_or(f64::INFINITY)
            } else {
                f64::INFINITY
            }
        };
        key(a).total_cmp(&key(b)).then(b.draw.cmp(&a.draw))
    })
}

/// Writes `DIR/shard-K-of-N.json` (for merge), `DIR/flights[-K-of-N].csv`,
/// `DIR/report[-K-of-N].json` and the plots; `worst_path` is the flown path
/// and reference of the worst flight, when it could be flown again.
pub fn write_outputs(
    dir: &Path,
    result: &ShardResult,
    report: &Report,
    worst_path: Option<(&FlightRecord, &WorstPath)>,
) -> Result<Vec<PathBuf>, Failure> {
    std::fs::create_dir_all(dir)
        .map_err(|e| usage(format!("cannot create {}: {e}", dir.display())))?;
    let suffix = if result.shard == Shard::ALL {
        String::new()
    } else {
        format!("-{}-of-{}", result.shard.k, result.shard.n)
    };
    let mut written = Vec::new();
    let shard_path = dir.join(format!("{}.json", result.shard.stem()));
    write_json(&shard_path, result, false)?;
    written.push(shard_path);
    let report_path = dir.join(format!("report{suffix}.json"));
    write_json(&report_path, report, true)?;
    written.push(report_path);
    let csv_path = dir.join(format!("flights{suffix}.csv"));
    write_whole(&csv_path, |w| flights_csv(result, w))?;
    written.push(csv_path.clone());
    let plots = campaign_plot::write_all(dir, &suffix, result, worst_path)
        .map_err(|e| usage(format!("cannot write the plots in {}: {e}", dir.display())))?;
    written.extend(plots);
    Ok(written)
}

/// Runs a campaign (or a shard of it) as the command line describes.
pub fn run_campaign(args: &RunArgs, progress: bool) -> Result<(ShardResult, Report), Failure> {
    run_prepared(args, &prepare(args)?, progress)
}

/// Flies a prepared campaign, writes `args.out` if set, and reports.
pub fn run_prepared(
    args: &RunArgs,
    prepared: &Prepared,
    progress: bool,
) -> Result<(ShardResult, Report), Failure> {
    let result = prepared.run(progress)?;
    let report = report(&result.campaign, &result.records);
    if let Some(dir) = &args.out {
        let worst = prepared.fly_worst(&result.records);
        write_outputs(dir, &result, &report, worst.as_ref().map(|(r, f)| (r, f)))?;
    }
    Ok((result, report))
}

/// Shard files in `path`: the file itself, or every `shard-K-of-N.json` in
/// the folder.
fn shard_files(path: &Path) -> Result<Vec<PathBuf>, Failure> {
    if path.is_file() {
        return Ok(vec![path.to_path_buf()]);
    }
    let entries = std::fs::read_dir(path)
        .map_err(|e| usage(format!("cannot read {}: {e}", path.display())))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                n.starts_with("shard-") && n.ends_with(".json") && n.contains("-of-")
            })
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(usage(format!(
            "{}: no shard-K-of-N.json in this folder (write them with `fsmc campaign … --out DIR`)",
            path.display()
        )));
    }
    Ok(files)
}

/// Reads and merges shard outputs.
pub fn merge_paths(paths: &[PathBuf]) -> Result<(ShardResult, Report), Failure> {
    let mut shards = Vec::new();
    for p in paths {
        for file in shard_files(p)? {
            let text = std::fs::read_to_string(&file)
                .map_err(|e| usage(format!("cannot read {}: {e}", file.display())))?;
            let shard: ShardResult = serde_json::from_str(&text).map_err(|e| {
                Failure::Data(format!(
                    "{}: not a campaign shard file ({e})",
                    file.display()
                ))
            })?;
            shards.push((file.display().to_string(), shard));
        }
    }
    let merged = merge(shards).map_err(|e| Failure::Data(format!("cannot merge: {e}")))?;
    let report = report(&merged.campaign, &merged.records);
    Ok((merged, report))
}

/// The worst flight of merged shards flown again for its `worst_path` plot
/// (merge flies no other flight), from the spec and environment paths the
/// shards recorded, relative to where they flew. Refused, with the reason,
/// when those files no longer make the same campaign (another folder, an
/// edited spec): the plot would show another flight.
fn fly_worst_again(merged: &ShardResult) -> Result<Option<(FlightRecord, WorstPath)>, String> {
    if worst(&merged.records).is_none() {
        return Ok(None);
    }
    let h = &merged.campaign;
    let specs: Vec<&Path> = merged.spec_paths.iter().map(Path::new).collect();
    let env = Path::new(&merged.environment_path);
    let mut args = RunArgs::new(&specs, env, h.flights, &h.scenarios.join(","));
    args.seed = h.seed;
    args.duration = h.duration_s;
    args.precision = precision_of(h);
    let why = |what: String| {
        format!(
            "merge flies the worst flight again from the specs and environment the shards \
             recorded ({} --env {}), and {what}",
            merged.spec_paths.join(" "),
            merged.environment_path
        )
    };
    let prepared =
        prepare(&args).map_err(|f| why(format!("they do not load: {}", f.message().trim_end())))?;
    if prepared.header != *h {
        return Err(why("they are no longer those of this campaign".into()));
    }
    Ok(prepared.fly_worst(&merged.records))
}

fn print(report: &Report, json: bool) {
    if json {
        match serde_json::to_string_pretty(report) {
            Ok(s) => crate::outln!("{s}"),
            Err(e) => eprintln!("error: {e}"),
        }
    } else {
        crate::out!("{}", table(report));
    }
}

pub fn run_cli(args: CampaignArgs) -> ExitCode {
    match args.command {
        Some(CampaignCommand::Merge(m)) => match merge_paths(&m.dirs) {
            Ok((merged, report)) => {
                if let Some(dir) = &m.out {
                    let worst = fly_worst_again(&merged).unwrap_or_else(|why| {
                        eprintln!("note: no worst_path plot: {why}");
                        None
                    });
                    let worst = worst.as_ref().map(|(r, p)| (r, p));
                    if let Err(f) = write_outputs(dir, &merged, &report, worst) {
                        return f.exit();
                    }
                }
                print(&report, m.json);
                ExitCode::SUCCESS
            }
            Err(f) => f.exit(),
        },
        None => {
            let progress = std::io::stderr().is_terminal();
            let started = Instant::now();
            match run_campaign(&args.run, progress) {
                Ok((result, report)) => {
                    if let Some(name) = args.run.jsbsim() {
                        let n = result.records.len().max(1) as f64;
                        let t = started.elapsed().as_secs_f64();
                        eprintln!(
                            "jsbsim:{name}: {} flights in {t:.1} s, {:.2} s per flight",
                            result.records.len(),
                            t / n
                        );
                    }
                    print(&report, args.run.json);
                    ExitCode::SUCCESS
                }
                Err(f) => f.exit(),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_line_and_words() {
        let l = progress_line(250, 1000, 10.0);
        assert!(l.contains(" 250/1000 flights  25 %"), "{l}");
        assert!(l.contains("ETA 30 s"), "{l}");
        assert!(progress_line(1000, 1000, 75.0).contains("1m15s, done"));
        assert_eq!(shell_word("specs/a.fsmc"), "specs/a.fsmc");
        assert_eq!(shell_word("my spec.fsmc"), "'my spec.fsmc'");
        assert_eq!(csv_field("a, b"), "\"a, b\"");
    }
}
