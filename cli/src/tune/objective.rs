//! What `fsmc tune` minimises, and the flights that measure it.
//!
//! For every scenario the candidate spec flies on the full plant (nominal,
//! the perfect world of the spec's own plant):
//!
//! * a flight that is abandoned (diverged) costs `100 + 100·(1 − flown/duration)`,
//!   so among failures the one that flies longer ranks better;
//! * a completed flight costs
//!   `RMS/threshold + 0.001·Σ CI + Σ sat + 10·[limit violated] + 10·[held]`
//!   with RMS e_tr in metres against the tracking threshold (default 2 m),
//!   Σ CI the chattering indices of the four actuators in 1/s (0.001 makes a
//!   sign-SMC's ≈ 500 1/s cost as much as 0.5 of the threshold, a boundary
//!   layer's ≈ 0.1 1/s nothing), Σ sat their saturated fractions.
//!
//! The objective is the mean of the scenario costs. With an environment
//! (`--env FILE --flights N`), every candidate also flies the same
//! Monte-Carlo campaign (the same N draws per scenario, seed `--seed`:
//! common random numbers, so candidates differ only by their gains), which
//! adds `10·(1 − tracked fraction) + p95 RMS/threshold` (a p95 that is a
//! failed flight counts as 10), plus `--chattering-weight` times the sum of
//! the campaign's mean command chattering indices. A candidate that does not pass the checker
//! (a bound it enforces) costs [`INVALID`].
use std::path::{Path, PathBuf};

use fsmc_codegen::Interpreted;
use fsmc_dsl::{model::Model, FsLoader};
use fsmc_runtime::Limits;
use fsmc_sim::{
    metrics::Metrics,
    scenario::{fly, Scenario},
};

use crate::sim::{aircraft_of, scenario_of, FlightOptions, PlantArg};

/// Cost of a candidate the checker rejects.
pub const INVALID: f64 = 1.0e6;
/// Weight of the chattering index [per 1/s].
pub const CHATTER_WEIGHT: f64 = 1.0e-3;
/// Cost added for a limit violation or a held step.
pub const DEFECT_COST: f64 = 10.0;

/// How a candidate is judged.
#[derive(Clone, Debug)]
pub struct Objective {
    /// The spec's path: names the candidate text and resolves its plant include.
    pub spec: PathBuf,
    pub scenarios: Vec<String>,
    /// Tracking threshold [m].
    pub threshold: f64,
    /// Fly only the first seconds of each scenario (`None`: all of it).
    pub max_duration: Option<f64>,
    /// Fly the scenarios at this airspeed [m/s] (`None`: their own).
    pub airspeed: Option<f64>,
    /// The campaign every candidate also flies, if any.
    pub campaign: Option<CampaignObjective>,
}

/// A Monte-Carlo campaign as part of the objective.
#[derive(Clone, Debug)]
pub struct CampaignObjective {
    /// The environment file, and the environment loaded from it (once).
    pub environment: PathBuf,
    pub loaded: fsmc_dsl::environment::Environment,
    pub flights: u64,
    pub seed: u64,
    /// Weight of the campaign's mean command chattering index (Σ over the
    /// four actuators, 1/s).
    pub chattering_weight: f64,
    pub threads: usize,
}

/// A candidate's campaign figures (over all its scenarios).
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignScore {
    pub flights: u64,
    pub tracked: u64,
    /// Tracked of every draw (the campaign's `tracked_fraction`).
    pub tracked_fraction: f64,
    pub crashed: u64,
    pub diverged: u64,
    pub stalled: u64,
    /// Flights labelled infeasible on the wing alone (flown and counted).
    pub infeasible: u64,
    /// `None`: the 95th percentile is a failed flight.
    pub p95_rms_m: Option<f64>,
    pub median_rms_m: Option<f64>,
    pub cost: f64,
}

/// One scenario flown by one candidate.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioScore {
    pub scenario: String,
    pub completed: bool,
    pub flown_s: f64,
    pub duration_s: f64,
    pub rms_m: f64,
    pub max_e_tr_m: f64,
    pub limit_violations: usize,
    pub held_steps: usize,
    /// Thrust, aileron, elevator, rudder.
    pub chattering_index: [f64; 4],
    pub saturation_fraction: [f64; 4],
    pub cost: f64,
}

/// A candidate's objective and what it is made of.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    pub cost: f64,
    pub scenarios: Vec<ScenarioScore>,
    /// Why the candidate could not be flown (checker or lowering error).
    pub invalid: Option<String>,
    pub campaign: Option<CampaignScore>,
}

impl Objective {
    /// The candidate spec `text`, checked and flown on every scenario.
    pub fn evaluate(&self, text: &str) -> Evaluation {
        match self.check(text) {
            Ok(model) => self.evaluate_model(&model),
            Err(why) => invalid(why),
        }
    }

    /// The candidate `text` as a checked model, in memory (named by the
    /// spec's path, so its plant include resolves beside it).
    fn check(&self, text: &str) -> Result<Model, String> {
        let name = self.spec.to_string_lossy();
        fsmc_dsl::load_str(&name, text, &FsLoader)
            .map(|l| l.model)
            .map_err(|report| report.render(false))
    }

    /// [`evaluate`](Self::evaluate) of a checked model.
    pub fn evaluate_model(&self, model: &Model) -> Evaluation {
        let limits = model.limits;
        // Lowered once; each scenario flies a fresh copy (`fly` resets it).
        let controller = match Interpreted::new(model) {
            Ok(c) => c,
            Err(e) => return invalid(e.to_string()),
        };
        let mut scores = Vec::with_capacity(self.scenarios.len());
        for name in &self.scenarios {
            let scenario = match self.scenario(model, name) {
                Ok(s) => s,
                Err(e) => return invalid(e),
            };
            scores.push(self.score(&mut controller.clone(), &scenario, &limits));
        }
        let cost = scores.iter().map(|s| s.cost).sum::<f64>() / scores.len().max(1) as f64;
        Evaluation {
            cost,
            scenarios: scores,
            invalid: None,
            campaign: None,
        }
    }

    /// [`evaluate`](Self::evaluate) plus the campaign of `self.campaign`
    /// (with `seed`, so validation can fly held-out draws).
    pub fn evaluate_with_campaign(&self, text: &str, seed: u64, flights: u64) -> Evaluation {
        let model = match self.check(text) {
            Ok(model) => model,
            Err(why) => return invalid(why),
        };
        let mut e = self.evaluate_model(&model);
        let Some(c) = &self.campaign else { return e };
        if e.invalid.is_some() {
            return e;
        }
        match self.campaign_score(&model, c, seed, flights) {
            Ok(score) => {
                e.cost += score.cost;
                e.campaign = Some(score);
            }
            Err(why) => {
                e.cost = INVALID;
                e.invalid = Some(why);
            }
        }
        e
    }

    /// Flies the candidate's campaign through the in-memory campaign API
    /// (the checked model, never a file).
    fn campaign_score(
        &self,
        model: &Model,
        c: &CampaignObjective,
        seed: u64,
        flights: u64,
    ) -> Result<CampaignScore, String> {
        use crate::campaign::{prepare_checked, run_prepared, CheckedSpec, RunArgs};
        let scenarios = self.scenarios.join(",");
        let mut args = RunArgs::new(&[&self.spec], &c.environment, flights, &scenarios);
        args.seed = seed;
        args.threads = Some(c.threads.max(1));
        args.duration = self.max_duration;
        args.airspeed = self.airspeed;
        let spec = CheckedSpec {
            path: self.spec.clone(),
            model: model.clone(),
        };
        let (_, report) = prepare_checked(&args, &[spec], &c.loaded, &c.environment)
            .and_then(|prepared| run_prepared(&args, &prepared, false))
            .map_err(crate::sim::Failure::message)?;
        let s = &report
            .specs
            .first()
            .ok_or_else(|| "the campaign flew no spec".to_string())?
            .overall;
        let fraction = s.tracked_fraction.unwrap_or(0.0);
        let p95 = s.rms_m.p95;
        let chattering = s
            .chattering_command
            .map(|c| c.thrust + c.aileron + c.elevator + c.rudder)
            .unwrap_or(0.0);
        let cost = 10.0 * (1.0 - fraction)
            + p95.map(|v| (v / self.threshold).min(10.0)).unwrap_or(10.0)
            + c.chattering_weight * chattering;
        Ok(CampaignScore {
            flights: s.flights,
            tracked: s.tracked,
            tracked_fraction: fraction,
            crashed: s.crashed,
            diverged: s.diverged,
            stalled: s.stalled,
            infeasible: s.infeasible,
            p95_rms_m: p95,
            median_rms_m: s.rms_m.median,
            cost,
        })
    }

    fn scenario(&self, model: &Model, name: &str) -> Result<Scenario, String> {
        let mut options = FlightOptions::new(name, PlantArg::Full);
        options.airspeed = self.airspeed;
        let mut s = scenario_of(&options, aircraft_of(&model.plant))
            .map_err(crate::sim::Failure::message)?;
        if let Some(d) = self.max_duration {
            s.duration = s.duration.min(d);
        }
        Ok(s)
    }

    fn score(
        &self,
        controller: &mut Interpreted,
        scenario: &Scenario,
        limits: &Limits,
    ) -> ScenarioScore {
        let flight = fly(controller, scenario, limits);
        let m = Metrics::of(&flight);
        let held_steps = flight.samples.iter().filter(|s| s.command.held).count();
        let chattering_index = m.actuators.map(|a| a.chattering_index);
        let saturation_fraction = m.actuators.map(|a| a.saturation_fraction);
        let cost = if !m.completed {
            100.0 + 100.0 * (1.0 - m.flown / scenario.duration.max(1e-9)).clamp(0.0, 1.0)
        } else {
            let mut c = m.rms / self.threshold
                + CHATTER_WEIGHT * chattering_index.iter().sum::<f64>()
                + saturation_fraction.iter().sum::<f64>();
            if m.limit_violations > 0 {
                c += DEFECT_COST;
            }
            if held_steps > 0 {
                c += DEFECT_COST;
            }
            if c.is_finite() {
                c
            } else {
                INVALID
            }
        };
        ScenarioScore {
            scenario: scenario.name.clone(),
            completed: m.completed,
            flown_s: m.flown,
            duration_s: scenario.duration,
            rms_m: m.rms,
            max_e_tr_m: m.max_e_tr,
            limit_violations: m.limit_violations,
            held_steps,
            chattering_index,
            saturation_fraction,
            cost,
        }
    }
}

fn invalid(why: String) -> Evaluation {
    Evaluation {
        cost: INVALID,
        scenarios: Vec::new(),
        invalid: Some(why),
        campaign: None,
    }
}

/// Evaluates every text on `threads` worker threads; results in input order.
/// With a campaign, candidates go one after another and each campaign flies
/// in parallel instead.
pub fn evaluate_all(objective: &Objective, texts: &[String], threads: usize) -> Vec<Evaluation> {
    if let Some(c) = &objective.campaign {
        return texts
            .iter()
            .map(|t| objective.evaluate_with_campaign(t, c.seed, c.flights))
            .collect();
    }
    use std::sync::{
        atomic::{AtomicUsize, Ordering},
        Mutex,
    };
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Evaluation>>> = Mutex::new(vec![None; texts.len()]);
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, texts.len().max(1)) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(text) = texts.get(i) else { break };
                let e = objective.evaluate(text);
                results.lock().unwrap_or_else(|p| p.into_inner())[i] = Some(e);
            });
        }
    });
    results
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
        .into_iter()
        .map(|e| e.unwrap_or_else(|| invalid("not evaluated".into())))
        .collect()
}

/// The include path to write in a spec moved from `from_dir` to `to_dir` so
/// it still names the same plant file.
pub fn moved_include(include: &str, from_dir: &Path, to_dir: &Path) -> String {
    let target = from_dir.join(include);
    let (Ok(target), Ok(to)) = (absolute(&target), absolute(to_dir)) else {
        return include.to_string();
    };
    let t: Vec<_> = target.components().collect();
    let d: Vec<_> = to.components().collect();
    let common = t.iter().zip(&d).take_while(|(a, b)| a == b).count();
    let mut rel = PathBuf::new();
    for _ in common..d.len() {
        rel.push("..");
    }
    for c in &t[common..] {
        rel.push(c);
    }
    rel.to_string_lossy().into_owned()
}

/// `p` made absolute and free of `.`/`..` where the file system allows.
fn absolute(p: &Path) -> std::io::Result<PathBuf> {
    let p = if p.as_os_str().is_empty() {
        Path::new(".")
    } else {
        p
    };
    match p.canonicalize() {
        Ok(c) => Ok(c),
        Err(_) => {
            // A directory that does not exist yet: its parent's canonical path.
            let parent = p.parent().map(absolute).transpose()?;
            let name = p.file_name().map(PathBuf::from).unwrap_or_default();
            Ok(parent.unwrap_or_else(|| PathBuf::from(".")).join(name))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn includes_follow_the_spec() {
        let root = std::env::temp_dir().join(format!("fsmc-tune-inc-{}", std::process::id()));
        std::fs::create_dir_all(root.join("specs")).unwrap();
        std::fs::create_dir_all(root.join("out/deep")).unwrap();
        std::fs::write(root.join("specs/p.fsmc"), "").unwrap();
        assert_eq!(
            moved_include("p.fsmc", &root.join("specs"), &root.join("out/deep")),
            "../../specs/p.fsmc"
        );
        assert_eq!(
            moved_include("p.fsmc", &root.join("specs"), &root.join("specs")),
            "p.fsmc"
        );
        std::fs::remove_dir_all(&root).ok();
    }
}
