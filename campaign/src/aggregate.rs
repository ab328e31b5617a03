//! The campaign report: per spec × scenario and per spec over all scenarios,
//! a pure function of the header and the sorted records.
//!
//! Rules (the README's "Monte-Carlo campaigns" repeats them):
//! - Every draw is flown and counted: `tracked_fraction = tracked / flights`.
//!   `infeasible` counts the flights labelled infeasible on the wing alone
//!   (flown all the same, each also under its verdict);
//!   `tracked_fraction_of_feasible` is the share tracked of the others.
//! - `rms_m.{median,p95,max}` are exact nearest-rank percentiles over all
//!   flights, where a flight that did not complete (crashed, diverged,
//!   stalled) ranks above every completed one: the value is `null` when the
//!   percentile falls on such a flight.
//! - `max_e_tr_m`, chattering, saturation and rate-limited fractions are over
//!   the completed flights (max, and means).
use std::collections::BTreeMap;

use serde::Serialize;

use crate::{
    record::{FlightRecord, Verdict},
    shard::Header,
};

/// Nearest-rank percentiles of a distribution; `None`: beyond every
/// completed flight (the percentile is a failed flight).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Percentiles {
    pub median: Option<f64>,
    pub p95: Option<f64>,
    pub max: Option<f64>,
}

/// The nearest-rank `p`-quantile (0 < p ≤ 1) of sorted values: the value of
/// rank ⌈p·n⌉.
fn nearest_rank(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let rank = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    Some(sorted[rank - 1]).filter(|v| v.is_finite())
}

impl Percentiles {
    /// Of `values`, where `+∞` stands for a failed flight.
    pub fn of(mut values: Vec<f64>) -> Percentiles {
        values.sort_by(f64::total_cmp);
        Percentiles {
            median: nearest_rank(&values, 0.5),
            p95: nearest_rank(&values, 0.95),
            max: nearest_rank(&values, 1.0),
        }
    }
}

/// One figure per actuator (JSON keys are [`fsmc_runtime::Actuator::name`]s).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PerActuator {
    pub thrust: f64,
    pub aileron: f64,
    pub elevator: f64,
    pub rudder: f64,
}

impl PerActuator {
    /// The figure of one actuator.
    pub fn of(&self, a: fsmc_runtime::Actuator) -> f64 {
        use fsmc_runtime::Actuator::*;
        match a {
            Thrust => self.thrust,
            Aileron => self.aileron,
            Elevator => self.elevator,
            Rudder => self.rudder,
        }
    }

    fn from(v: [f64; 4]) -> PerActuator {
        PerActuator {
            thrust: v[0],
            aileron: v[1],
            elevator: v[2],
            rudder: v[3],
        }
    }
}

/// Touchdown dispersion of the flights that reported a touchdown (tnl).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TouchdownStats {
    pub count: u64,
    pub along_mean_m: f64,
    pub along_std_m: f64,
    pub cross_mean_m: f64,
    pub cross_std_m: f64,
    pub sink_mean_m_s: f64,
    pub sink_max_m_s: f64,
}

/// The figures of one set of flights.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Stats {
    pub flights: u64,
    pub tracked: u64,
    /// `tracked / flights`, of every draw; `None` when there are none.
    pub tracked_fraction: Option<f64>,
    /// Tracked of the flights not labelled infeasible on the wing alone
    /// (the old headline, named for what it is); `None` when all are.
    pub tracked_fraction_of_feasible: Option<f64>,
    /// Completed, RMS above the threshold.
    pub untracked: u64,
    pub crashed: u64,
    pub diverged: u64,
    /// Beyond the stall onset too long (docs/model.md §1.1).
    pub stalled: u64,
    /// Flights labelled infeasible on the wing alone (flown and counted
    /// under their verdicts too), and how many of them tracked.
    pub infeasible: u64,
    pub infeasible_tracked: u64,
    /// The infeasible labels by reason.
    pub infeasible_reasons: BTreeMap<String, u64>,
    /// Crashed, diverged and stalled flights by reason.
    pub failure_reasons: BTreeMap<String, u64>,
    /// Flights with a command beyond a limit or a held command.
    pub defective: u64,
    pub rms_m: Percentiles,
    pub max_e_tr_m: Option<f64>,
    /// Means over completed flights [1/s]; `None` when none completed.
    pub chattering_command: Option<PerActuator>,
    pub chattering_position: Option<PerActuator>,
    pub saturation_fraction: Option<PerActuator>,
    pub rate_limited_fraction: Option<PerActuator>,
    pub touchdown: Option<TouchdownStats>,
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

impl Stats {
    /// Of `records` (in a fixed order: sums are taken in that order).
    pub fn of<'a>(records: impl Iterator<Item = &'a FlightRecord>) -> Stats {
        let records: Vec<&FlightRecord> = records.collect();
        let count = |v: Verdict| records.iter().filter(|r| r.verdict == v).count() as u64;
        let (tracked, untracked) = (count(Verdict::Tracked), count(Verdict::Untracked));
        let (crashed, diverged) = (count(Verdict::Crashed), count(Verdict::Diverged));
        let stalled = count(Verdict::Stalled);
        let flights = records.len() as u64;
        let labelled = |r: &&&FlightRecord| r.infeasible.is_some();
        let infeasible = records.iter().filter(labelled).count() as u64;
        let infeasible_tracked = records
            .iter()
            .filter(|r| labelled(r) && r.verdict == Verdict::Tracked)
            .count() as u64;
        let mut infeasible_reasons = BTreeMap::new();
        let mut failure_reasons = BTreeMap::new();
        for r in &records {
            if let Some(why) = &r.infeasible {
                *infeasible_reasons.entry(why.clone()).or_insert(0) += 1;
            }
            if !r.verdict.completed() {
                let reason = r.reason.clone().unwrap_or_else(|| "unspecified".into());
                *failure_reasons.entry(reason).or_insert(0) += 1;
            }
        }
        let feasible = flights - infeasible;
        let rms: Vec<f64> = records
            .iter()
            .map(|r| match (r.verdict.completed(), r.rms_m) {
                (true, Some(v)) => v,
                _ => f64::INFINITY,
            })
            .collect();
        let completed: Vec<&&FlightRecord> =
            records.iter().filter(|r| r.verdict.completed()).collect();
        let mean = |f: &dyn Fn(&FlightRecord) -> [f64; 4]| {
            if completed.is_empty() {
                return None;
            }
            let mut sum = [0.0; 4];
            for r in &completed {
                for (s, v) in sum.iter_mut().zip(f(r)) {
                    *s += v;
                }
            }
            Some(PerActuator::from(sum.map(|s| s / completed.len() as f64)))
        };
        let touchdowns: Vec<_> = records.iter().filter_map(|r| r.touchdown).collect();
        let touchdown = (!touchdowns.is_empty()).then(|| {
            let (along_mean_m, along_std_m) =
                mean_std(&touchdowns.iter().map(|t| t.along_m).collect::<Vec<_>>());
            let (cross_mean_m, cross_std_m) =
                mean_std(&touchdowns.iter().map(|t| t.cross_m).collect::<Vec<_>>());
            let sinks: Vec<f64> = touchdowns.iter().map(|t| t.sink_m_s).collect();
            TouchdownStats {
                count: touchdowns.len() as u64,
                along_mean_m,
                along_std_m,
                cross_mean_m,
                cross_std_m,
                sink_mean_m_s: mean_std(&sinks).0,
                sink_max_m_s: sinks.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v)),
            }
        });
        Stats {
            flights,
            tracked,
            tracked_fraction: (flights > 0).then(|| tracked as f64 / flights as f64),
            tracked_fraction_of_feasible: (feasible > 0)
                .then(|| (tracked - infeasible_tracked) as f64 / feasible as f64),
            untracked,
            crashed,
            diverged,
            stalled,
            infeasible,
            infeasible_tracked,
            infeasible_reasons,
            failure_reasons,
            defective: records.iter().filter(|r| r.defective()).count() as u64,
            rms_m: Percentiles::of(rms),
            max_e_tr_m: completed
                .iter()
                .filter_map(|r| r.max_e_tr_m)
                .reduce(f64::max),
            chattering_command: mean(&|r| r.chattering_command),
            chattering_position: mean(&|r| r.chattering_position),
            saturation_fraction: mean(&|r| r.saturation_fraction),
            rate_limited_fraction: mean(&|r| r.rate_limited_fraction),
            touchdown,
        }
    }
}

/// One spec's figures, over all scenarios and per scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpecReport {
    pub spec: String,
    pub sha256: String,
    pub overall: Stats,
    pub scenarios: BTreeMap<String, Stats>,
}

/// The campaign report (`fsmc campaign --json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    pub campaign: Header,
    pub specs: Vec<SpecReport>,
}

/// The report of a campaign from its records (any order: they are sorted by
/// (spec, scenario, draw) first).
pub fn report(header: &Header, records: &[FlightRecord]) -> Report {
    let mut sorted: Vec<&FlightRecord> = records.iter().collect();
    sorted.sort_by_key(|r| (r.spec, r.scenario, r.draw));
    let specs = header
        .specs
        .iter()
        .enumerate()
        .map(|(i, id)| {
            let of_spec = || sorted.iter().copied().filter(move |r| r.spec as usize == i);
            SpecReport {
                spec: id.label.clone(),
                sha256: id.sha256.clone(),
                overall: Stats::of(of_spec()),
                scenarios: header
                    .scenarios
                    .iter()
                    .enumerate()
                    .map(|(j, name)| {
                        (
                            name.clone(),
                            Stats::of(of_spec().filter(|r| r.scenario as usize == j)),
                        )
                    })
                    .collect(),
            }
        })
        .collect();
    Report {
        campaign: header.clone(),
        specs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let p = Percentiles::of((1..=100).map(f64::from).rev().collect());
        assert_eq!(
            (p.median, p.p95, p.max),
            (Some(50.0), Some(95.0), Some(100.0))
        );
        // 10 % failed: p95 lands on a failure, the median does not.
        let mut v: Vec<f64> = (1..=90).map(f64::from).collect();
        v.extend([f64::INFINITY; 10]);
        let p = Percentiles::of(v);
        assert_eq!((p.median, p.p95, p.max), (Some(50.0), None, None));
        assert_eq!(Percentiles::of(vec![]), Percentiles::default());
        assert_eq!(Percentiles::of(vec![3.0]).median, Some(3.0));
    }
}
