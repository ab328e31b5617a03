//! `fsmc tune`: gains that fly, found by CMA-ES over a spec's own numbers.
//!
//! The search space is the magnitudes of the spec's tunable numbers
//! ([`params`]), in log space relative to the starting spec (coordinate
//! `z = ln(|v|/|v₀|)`, bounded to `±ln 50`); signs never change, so the
//! checker's reachability signs stay true, and every candidate is checked
//! before it flies. The objective ([`objective`]) is printed with the result.
//! The best spec so far is written after every generation that improves it,
//! so stopping the tuner (budget, Ctrl-C) never loses it.
pub mod cmaes;
pub mod objective;
pub mod params;

use std::{
    io::IsTerminal,
    path::{Path, PathBuf},
    process::ExitCode,
    time::{Duration, Instant},
};

use serde_json::json;

use self::{
    cmaes::Cmaes,
    objective::{evaluate_all, Evaluation, Objective, INVALID},
    params::Param,
};

/// Largest excursion of a magnitude from its starting value (a factor of 50).
pub const MAX_FACTOR: f64 = 50.0;
/// Initial step size in log space (about ×1.35 per standard deviation).
pub const SIGMA0: f64 = 0.3;
/// Marks the comment line the tuner writes at the top of its output.
pub const HEADER: &str = "// fsmc tune:";

#[derive(clap::Args, Clone, Debug)]
pub struct TuneArgs {
    /// Spec to tune (it must pass `fsmc check`).
    pub spec: PathBuf,
    /// Scenarios flown for the objective (comma-separated; full plant).
    #[arg(long, default_value = "tnl,helix-wide", value_delimiter = ',')]
    pub scenario: Vec<String>,
    /// Wall-clock budget: `90s`, `10m`, `1h` (stops after the generation in progress).
    #[arg(long, default_value = "10m")]
    pub budget: String,
    /// Stop after this many generations (deterministic; with `--budget`, whichever comes first).
    #[arg(long)]
    pub generations: Option<usize>,
    /// Parameters to search, comma-separated: full names (`roll.gain`), keys
    /// (`slope`, `gain`, `scale`), blocks (`roll`) or `position` / `attitude`.
    /// Default: every tunable number.
    #[arg(long)]
    pub params: Option<String>,
    /// Seed of the search.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Tracking threshold [m] that RMS e_tr is measured against.
    #[arg(long, default_value_t = 2.0)]
    pub max_rms: f64,
    /// Fly only the first seconds of each scenario (quick tuning).
    #[arg(long, value_name = "SECONDS")]
    pub max_duration: Option<f64>,
    /// Fly the scenarios at this airspeed [m/s] instead of their 20 m/s
    /// (docs/scenarios.md "At another airspeed"), e.g. a spec from `fsmc init --airspeed V`.
    #[arg(long, value_name = "V")]
    pub airspeed: Option<f64>,
    /// Worker threads (default: the number of cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Where to write the tuned spec (default: `<spec>_tuned.fsmc` beside it).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also fly every candidate in this environment (a Monte-Carlo campaign
    /// with the same draws for every candidate), e.g. specs/env/realistic.fsmc.
    #[arg(long, value_name = "FILE")]
    pub env: Option<PathBuf>,
    /// Campaign flights per scenario for each candidate (with `--env`).
    #[arg(long, default_value_t = 20, value_name = "N")]
    pub flights: u64,
    /// With `--env`: weight of the campaign's mean command chattering index
    /// (summed over the four actuators, 1/s) in the objective. 0 (the
    /// default) leaves chattering to the nominal flights' 0.001 weight; 1
    /// makes a command that sweeps its range once a second cost as much as
    /// losing a tenth of the flights.
    #[arg(long, default_value_t = 0.0, value_name = "W")]
    pub chattering_weight: f64,
    /// Held-out flights per scenario for the final validation (with `--env`):
    /// start and tuned spec on draws the search never saw.
    #[arg(long, default_value_t = 200, value_name = "N")]
    pub validation_flights: u64,
    /// Print one JSON object instead of the report.
    #[arg(long)]
    pub json: bool,
}

/// Seed of the held-out validation draws: never the search's.
pub fn holdout_seed(seed: u64) -> u64 {
    seed.wrapping_add(1_000_003)
}

/// `10m` → 600 s. Units: ms, s, m (minutes), h; a bare number is seconds.
pub fn parse_budget(text: &str) -> Result<Duration, String> {
    let t = text.trim();
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("--budget `{text}`: expected a duration such as 90s, 10m or 1h"))?;
    let scale = match unit.trim() {
        "" | "s" => 1.0,
        "ms" => 1e-3,
        "m" | "min" => 60.0,
        "h" => 3600.0,
        u => {
            return Err(format!(
                "--budget `{text}`: unknown unit `{u}` (use ms, s, m or h)"
            ))
        }
    };
    let secs = v * scale;
    if !(secs.is_finite() && secs > 0.0) {
        return Err(format!("--budget `{text}`: must be a positive duration"));
    }
    if secs > 7.0 * 86400.0 {
        return Err(format!("--budget `{text}`: more than a week"));
    }
    Ok(Duration::from_secs_f64(secs))
}

/// Everything a finished tuning run reports.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub params: Vec<Param>,
    pub start: Evaluation,
    pub best: Evaluation,
    pub best_values: Vec<f64>,
    pub generations: usize,
    pub evaluations: usize,
    pub elapsed: Duration,
    pub stopped_by: &'static str,
    pub text: String,
    pub out: PathBuf,
    /// Start and tuned spec on the held-out campaign (with `--env`).
    pub validation: Option<(Evaluation, Evaluation)>,
    /// `--chattering-weight` of the campaign part.
    pub chattering_weight: f64,
}

/// An error of the tuner: the message for stderr and the exit code.
type Failed = (String, u8);

fn usage(m: String) -> Failed {
    (m, 2)
}

/// Runs the tuner: every error is a message for stderr and an exit code.
pub fn tune(args: &TuneArgs) -> Result<Outcome, Failed> {
    let budget = check_args(args)?;
    let (text, params) = load_start(args)?;
    let out = args.out.clone().unwrap_or_else(|| default_out(&args.spec));
    if out == args.spec {
        return Err(usage(
            "--out is the input spec; write the tuned spec elsewhere".into(),
        ));
    }
    let threads = args.threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let objective = objective_of(args, threads)?;
    let started = Instant::now();
    let start = evaluate_all(&objective, std::slice::from_ref(&text), threads).remove(0);
    if let Some(why) = &start.invalid {
        return Err((
            format!(
                "{}: cannot fly the starting spec: {why}",
                args.spec.to_string_lossy()
            ),
            1,
        ));
    }
    let run = Search {
        args,
        objective: &objective,
        text: &text,
        params: &params,
        out: &out,
        threads,
    };
    let found = run.search(&start, budget, started)?;
    let values = values_of(&params, &found.best_z);
    let head = header(args, &start, &found.best, found.generations);
    let written =
        write_spec(&args.spec, &out, &text, &params, &values, &head).map_err(|e| (e, 2))?;
    let validation = objective.campaign.as_ref().map(|_| {
        let seed = holdout_seed(args.seed);
        let tuned_text = params::rewrite(&text, &params, &values);
        if !args.json {
            eprintln!(
                "validating start and tuned spec on {} held-out flights per scenario (seed {seed})",
                args.validation_flights
            );
        }
        (
            objective.evaluate_with_campaign(&text, seed, args.validation_flights),
            objective.evaluate_with_campaign(&tuned_text, seed, args.validation_flights),
        )
    });
    Ok(Outcome {
        params,
        start,
        best: found.best,
        best_values: values,
        generations: found.generations,
        evaluations: found.evaluations,
        elapsed: started.elapsed(),
        stopped_by: found.stopped_by,
        text: written,
        out,
        validation,
        chattering_weight: args.chattering_weight,
    })
}

/// The command line's numbers and scenarios, checked; the budget.
fn check_args(args: &TuneArgs) -> Result<Duration, Failed> {
    let budget = parse_budget(&args.budget).map_err(usage)?;
    if args.generations == Some(0) {
        return Err(usage("--generations must be at least 1".into()));
    }
    if args.threads == Some(0) {
        return Err(usage("--threads must be at least 1".into()));
    }
    if !(args.max_rms.is_finite() && args.max_rms > 0.0) {
        return Err(usage(
            "--max-rms must be a positive number of metres".into(),
        ));
    }
    if args.env.is_some() && (args.flights == 0 || args.validation_flights == 0) {
        return Err(usage(
            "--flights and --validation-flights must be at least 1".into(),
        ));
    }
    if !(args.chattering_weight.is_finite() && args.chattering_weight >= 0.0) {
        return Err(usage("--chattering-weight must be a number ≥ 0".into()));
    }
    if let Some(d) = args.max_duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(usage(
                "--max-duration must be a positive number of seconds".into(),
            ));
        }
    }
    if let Some(v) = args.airspeed {
        if !(v.is_finite() && v > 0.0) {
            return Err(usage("--airspeed must be a positive number of m/s".into()));
        }
    }
    for s in &args.scenario {
        if !["tnl", "helix-wide", "step"].contains(&s.as_str()) {
            return Err(usage(format!(
                "--scenario `{s}`: tune flies the full plant; use tnl, helix-wide or step"
            )));
        }
    }
    Ok(budget)
}

/// The starting spec's text (it must check) and the parameters to search.
fn load_start(args: &TuneArgs) -> Result<(String, Vec<Param>), Failed> {
    let text = std::fs::read_to_string(&args.spec)
        .map_err(|e| (format!("cannot read {}: {e}", args.spec.display()), 2))?;
    if let Err(report) = fsmc_dsl::load_file(&args.spec) {
        return Err((
            format!(
                "{}{}: the spec does not check; fix it before tuning",
                report.render(std::io::stderr().is_terminal()),
                args.spec.display()
            ),
            if report.is_io() { 2 } else { 1 },
        ));
    }
    let name = args.spec.to_string_lossy().into_owned();
    let all = params::tunable(&name, &text).map_err(|e| (e, 1))?;
    let params = params::select(&all, args.params.as_deref()).map_err(usage)?;
    if params.is_empty() {
        return Err(usage(format!("{name}: no tunable (non-zero) numbers")));
    }
    Ok((text, params))
}

/// The objective of the command line; with `--env`, its environment loaded
/// once for every candidate's campaign.
fn objective_of(args: &TuneArgs, threads: usize) -> Result<Objective, Failed> {
    let campaign = match &args.env {
        None => None,
        Some(env) => {
            let loaded = fsmc_dsl::load_environment_file(env)
                .map_err(|r| {
                    (
                        r.render(std::io::stderr().is_terminal()),
                        if r.is_io() { 2 } else { 1 },
                    )
                })?
                .environment;
            Some(objective::CampaignObjective {
                environment: env.clone(),
                loaded,
                flights: args.flights,
                seed: args.seed,
                threads,
                chattering_weight: args.chattering_weight,
            })
        }
    };
    Ok(Objective {
        spec: args.spec.clone(),
        scenarios: args.scenario.clone(),
        threshold: args.max_rms,
        max_duration: args.max_duration,
        airspeed: args.airspeed,
        campaign,
    })
}

/// One CMA-ES run over a spec's parameters.
struct Search<'a> {
    args: &'a TuneArgs,
    objective: &'a Objective,
    text: &'a str,
    params: &'a [Param],
    out: &'a Path,
    threads: usize,
}

/// What a search found, and how it stopped.
struct Found {
    best: Evaluation,
    best_z: Vec<f64>,
    generations: usize,
    evaluations: usize,
    stopped_by: &'static str,
}

impl Search<'_> {
    /// Generations until the budget or the generation count is spent; the
    /// best spec so far is written after every generation that improves it.
    fn search(
        &self,
        start: &Evaluation,
        budget: Duration,
        started: Instant,
    ) -> Result<Found, Failed> {
        let (args, params) = (self.args, self.params);
        let bound = MAX_FACTOR.ln();
        let mut es = Cmaes::new(vec![0.0; params.len()], SIGMA0, -bound, bound, args.seed);
        let mut best = (start.clone(), vec![0.0; params.len()]);
        let mut evaluations = 1;
        let show = std::io::stderr().is_terminal();
        let stopped_by = loop {
            if args.generations.is_some_and(|g| es.generation() >= g) {
                break "generations";
            }
            if started.elapsed() >= budget {
                break "budget";
            }
            let xs = es.ask();
            let projected: Vec<(Vec<f64>, f64)> = xs.iter().map(|x| es.project(x)).collect();
            let texts: Vec<String> = projected
                .iter()
                .map(|(z, _)| candidate_text(self.text, params, z))
                .collect();
            let evals = evaluate_all(self.objective, &texts, self.threads);
            evaluations += evals.len();
            let mut improved = false;
            let costs: Vec<f64> = evals
                .iter()
                .zip(&projected)
                .map(|(e, (z, penalty))| {
                    if e.cost < best.0.cost {
                        best = (e.clone(), z.clone());
                        improved = true;
                    }
                    e.cost + penalty
                })
                .collect();
            es.tell(&xs, &costs);
            if improved {
                let values = values_of(params, &best.1);
                let head = header(args, start, &best.0, es.generation());
                write_spec(&args.spec, self.out, self.text, params, &values, &head)
                    .map_err(|e| (e, 2))?;
            }
            let line = format!(
                "generation {:>4}  evaluations {:>6}  best {:.5} (start {:.5})  sigma {:.3}  {:.0}/{:.0} s",
                es.generation(),
                evaluations,
                best.0.cost,
                start.cost,
                es.sigma(),
                started.elapsed().as_secs_f64(),
                budget.as_secs_f64()
            );
            if show {
                eprint!("\r{line} ");
            } else {
                eprintln!("{line}");
            }
        };
        if show {
            eprintln!();
        }
        Ok(Found {
            best: best.0,
            best_z: best.1,
            generations: es.generation(),
            evaluations,
            stopped_by,
        })
    }
}

fn default_out(spec: &Path) -> PathBuf {
    let stem = spec
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "spec".into());
    spec.with_file_name(format!("{stem}_tuned.fsmc"))
}

fn values_of(params: &[Param], z: &[f64]) -> Vec<f64> {
    params
        .iter()
        .zip(z)
        .map(|(p, z)| params::value_at(p, *z))
        .collect()
}

fn candidate_text(text: &str, params: &[Param], z: &[f64]) -> String {
    params::rewrite(text, params, &values_of(params, z))
}

fn header(args: &TuneArgs, start: &Evaluation, best: &Evaluation, generations: usize) -> String {
    let at = args
        .airspeed
        .map(|v| format!(" at {} m/s", params::format_number(v)))
        .unwrap_or_default();
    let env = args
        .env
        .as_ref()
        .map(|e| {
            format!(
                " and {} ({} flights per scenario)",
                e.display(),
                args.flights
            )
        })
        .unwrap_or_default();
    format!(
        "{HEADER} objective {:.5} (start {:.5}) on {}{at}{env} (the project's plant), seed {}, budget {}, {} generations \
         of {} (README, \"Tuning\")",
        best.cost,
        start.cost,
        args.scenario.join(","),
        args.seed,
        args.budget,
        generations,
        args.params.as_deref().unwrap_or("all parameters")
    )
}

/// Writes the tuned text (numbers replaced, the header comment first, the
/// plant include re-pointed if the file moves directory), atomically.
fn write_spec(
    spec: &Path,
    out: &Path,
    text: &str,
    params: &[Param],
    values: &[f64],
    head: &str,
) -> Result<String, String> {
    let mut body = params::rewrite(text, params, values);
    let init = is_init_spec(text);
    body = params::annotate(text, &body, params, values, init);
    if init {
        body = body.replacen(crate::init::UNTUNED, crate::init::TUNED, 1);
    }
    let from_dir = spec.parent().unwrap_or(Path::new(""));
    let to_dir = out.parent().unwrap_or(Path::new(""));
    body = repoint_include(&body, from_dir, to_dir);
    // Replace an earlier tuner header rather than stacking them.
    let rest = match body.split_once('\n') {
        Some((first, rest)) if first.starts_with(HEADER) => rest.to_string(),
        _ => body,
    };
    let full = format!("{head}\n{rest}");
    if !to_dir.as_os_str().is_empty() {
        std::fs::create_dir_all(to_dir)
            .map_err(|e| format!("cannot create {}: {e}", to_dir.display()))?;
    }
    crate::write_whole(out, |partial| std::fs::write(partial, &full))
        .map_err(|e: std::io::Error| format!("cannot write {}: {e}", out.display()))?;
    Ok(full)
}

/// True when `text` was written by `fsmc init` (its first line after any
/// tuner header says so): its comments are init's rules.
fn is_init_spec(text: &str) -> bool {
    text.lines()
        .find(|l| !l.starts_with(HEADER))
        .is_some_and(|l| l.starts_with(crate::init::INIT_MARK))
}

/// `plant "…"` rewritten so it names the same file from `to_dir`.
fn repoint_include(text: &str, from_dir: &Path, to_dir: &Path) -> String {
    let same = match (from_dir.canonicalize(), to_dir.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => from_dir == to_dir,
    };
    if same {
        return text.to_string();
    }
    let Ok(file) = fsmc_dsl::parser::parse(0, text) else {
        return text.to_string();
    };
    for item in &file.items {
        let fsmc_dsl::ast::Item::Controller(c) = item else {
            continue;
        };
        for s in &c.sections {
            if let fsmc_dsl::ast::Section::PlantInclude(inc) = s {
                let span = &text[inc.span.start..inc.span.end];
                let quoted = format!("\"{}\"", inc.path);
                if let Some(at) = span.find(&quoted) {
                    let new = objective::moved_include(&inc.path, from_dir, to_dir);
                    let abs = inc.span.start + at;
                    return format!("{}\"{}\"{}", &text[..abs], new, &text[abs + quoted.len()..]);
                }
            }
        }
    }
    text.to_string()
}

fn scenario_rows(e: &Evaluation) -> Vec<serde_json::Value> {
    e.scenarios
        .iter()
        .map(|s| {
            json!({
                "scenario": s.scenario,
                "completed": s.completed,
                "flown_s": s.flown_s,
                "rms_m": s.rms_m,
                "max_e_tr_m": s.max_e_tr_m,
                "limit_violations": s.limit_violations,
                "held_steps": s.held_steps,
                "chattering_index": s.chattering_index,
                "saturation_fraction": s.saturation_fraction,
                "cost": s.cost,
            })
        })
        .collect()
}

/// The `--json` object.
pub fn outcome_json(o: &Outcome, args: &TuneArgs) -> serde_json::Value {
    json!({
        "spec": args.spec.display().to_string(),
        "out": o.out.display().to_string(),
        "seed": args.seed,
        "budget": args.budget,
        "generations": o.generations,
        "evaluations": o.evaluations,
        "elapsed_s": o.elapsed.as_secs_f64(),
        "stopped_by": o.stopped_by,
        "objective": { "start": o.start.cost, "tuned": o.best.cost },
        "params": o.params.iter().zip(&o.best_values).map(|(p, v)| json!({
            "name": p.name, "start": p.value, "tuned": v,
        })).collect::<Vec<_>>(),
        "start": scenario_rows(&o.start),
        "tuned": scenario_rows(&o.best),
        "search_campaign": o.start.campaign.as_ref().map(|_| json!({
            "start": campaign_json(&o.start),
            "tuned": campaign_json(&o.best),
        })),
        "validation": o.validation.as_ref().map(|(a, b)| json!({
            "seed": holdout_seed(args.seed),
            "flights_per_scenario": args.validation_flights,
            "start": campaign_json(a),
            "tuned": campaign_json(b),
        })),
    })
}

fn campaign_json(e: &Evaluation) -> serde_json::Value {
    match &e.campaign {
        None => serde_json::Value::Null,
        Some(c) => json!({
            "flights": c.flights,
            "tracked": c.tracked,
            "tracked_fraction": c.tracked_fraction,
            "crashed": c.crashed,
            "diverged": c.diverged,
            "stalled": c.stalled,
            "infeasible": c.infeasible,
            "rms_m": { "median": c.median_rms_m, "p95": c.p95_rms_m },
        }),
    }
}

/// The human report.
pub fn report(o: &Outcome) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "tuned {} parameter(s) in {} generations ({} evaluations, {:.0} s, stopped by {})\n",
        o.params.len(),
        o.generations,
        o.evaluations,
        o.elapsed.as_secs_f64(),
        o.stopped_by
    ));
    s.push_str(&format!(
        "objective {:.5} -> {:.5}   (mean over scenarios of RMS/threshold + {} x sum CI + sum saturated; \
         diverged >= 100; defects +{}{})\n",
        o.start.cost,
        o.best.cost,
        objective::CHATTER_WEIGHT,
        objective::DEFECT_COST,
        if o.start.campaign.is_some() {
            if o.chattering_weight > 0.0 {
                format!("; plus campaign 10 x (1 - tracked fraction) + p95 RMS/threshold + {} x sum mean command CI", o.chattering_weight)
            } else {
                "; plus campaign 10 x (1 - tracked fraction) + p95 RMS/threshold".to_string()
            }
        } else {
            String::new()
        }
    ));
    s.push_str(&format!(
        "{:<32} {:>12} {:>12}\n",
        "parameter", "start", "tuned"
    ));
    for (p, v) in o.params.iter().zip(&o.best_values) {
        s.push_str(&format!(
            "{:<32} {:>12} {:>12}\n",
            p.name,
            params::format_number(p.value),
            params::format_number(*v)
        ));
    }
    s.push_str(&format!(
        "{:<12} {:>14} {:>14} {:>10} {:>10}\n",
        "scenario", "start RMS [m]", "tuned RMS [m]", "start", "tuned"
    ));
    for (a, b) in o.start.scenarios.iter().zip(&o.best.scenarios) {
        let status = |x: &objective::ScenarioScore| {
            if !x.completed {
                format!("diverged@{:.1}s", x.flown_s)
            } else if x.limit_violations > 0 || x.held_steps > 0 {
                "defects".into()
            } else {
                "completed".into()
            }
        };
        s.push_str(&format!(
            "{:<12} {:>14.4} {:>14.4} {:>10} {:>10}\n",
            a.scenario,
            a.rms_m,
            b.rms_m,
            status(a),
            status(b)
        ));
    }
    let campaign_line = |what: &str, e: &Evaluation| {
        match &e.campaign {
        Some(c) => format!(
            "{what:<22} tracked {:>5.1} % of all ({}/{}), not tracked {}, crashed {}, diverged {}, stalled {}, infeasible on the wing alone {} (flown), p95 RMS {}\n",
            100.0 * c.tracked_fraction,
            c.tracked,
            c.flights,
            c.flights.saturating_sub(c.tracked + c.crashed + c.diverged + c.stalled),
            c.crashed,
            c.diverged,
            c.stalled,
            c.infeasible,
            c.p95_rms_m.map(|v| format!("{v:.3} m")).unwrap_or_else(|| "failed".into())
        ),
        None => String::new(),
    }
    };
    if o.start.campaign.is_some() {
        s.push_str("search campaign (the draws every candidate flew):\n");
        s.push_str(&campaign_line("  start", &o.start));
        s.push_str(&campaign_line("  tuned", &o.best));
    }
    if let Some((a, b)) = &o.validation {
        s.push_str("held-out campaign (draws the search never saw):\n");
        s.push_str(&campaign_line("  start", a));
        s.push_str(&campaign_line("  tuned", b));
    }
    s.push_str(&format!("wrote {}\n", o.out.display()));
    s
}

pub fn run(args: TuneArgs) -> ExitCode {
    match tune(&args) {
        Ok(o) => {
            if args.json {
                crate::outln!(
                    "{}",
                    serde_json::to_string_pretty(&outcome_json(&o, &args)).unwrap_or_default()
                );
            } else {
                crate::out!("{}", report(&o));
            }
            if o.best.cost >= INVALID {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err((msg, code)) => {
            if msg.starts_with("error") || msg.contains("\n") {
                eprintln!("{msg}");
            } else {
                eprintln!("error: {msg}");
            }
            ExitCode::from(code)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budgets() {
        assert_eq!(parse_budget("10m").unwrap(), Duration::from_secs(600));
        assert_eq!(parse_budget("90s").unwrap(), Duration::from_secs(90));
        assert_eq!(parse_budget("1h").unwrap(), Duration::from_secs(3600));
        assert_eq!(parse_budget("2.5").unwrap(), Duration::from_millis(2500));
        for bad in ["0", "0s", "-1m", "abc", "10 parsecs", "nan", "1e9h"] {
            assert!(parse_budget(bad).is_err(), "{bad}");
        }
    }
}
