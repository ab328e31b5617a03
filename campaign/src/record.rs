//! One small record per flight: the verdict, the scalar metrics and the draw
//! that was flown — never per-step samples.
use serde::{Deserialize, Serialize};

use fsmc_sim::{
    env::{Outcome, PlantFactors},
    world::coefficients::aero_coefficients,
    FlightSummary, PlantKind,
};

/// How a flight ended, in order of precedence.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Flown to the end with RMS e_tr ≤ the campaign's threshold.
    Tracked,
    /// Flown to the end, RMS e_tr above the threshold.
    Untracked,
    /// Hit the ground (the flight ends there).
    Crashed,
    /// Stopped early: non-finite or absurd state (docs/scenarios.md).
    Diverged,
    /// Stopped: beyond the stall onset longer than
    /// [`fsmc_sim::env::outcome::STALL_TIME`] in a row (docs/model.md §1.1).
    Stalled,
}

impl Verdict {
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Tracked => "tracked",
            Verdict::Untracked => "untracked",
            Verdict::Crashed => "crashed",
            Verdict::Diverged => "diverged",
            Verdict::Stalled => "stalled",
        }
    }

    /// Flown to the scheduled end (tracked or not).
    pub fn completed(self) -> bool {
        matches!(self, Verdict::Tracked | Verdict::Untracked)
    }
}

/// The draw a flight flew: what the per-flight CSV and the scatter plots show.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DrawInfo {
    /// Mean wind, NED [m/s].
    pub wind_ned: [f64; 3],
    /// Trim angle of attack of the flown (true) plant at the scenario's
    /// airspeed [rad]; `None` when it has no trim.
    pub trim_alpha_rad: Option<f64>,
    /// Perturbation factors, named by [`crate::Header::factor_names`].
    pub factors: Vec<f64>,
}

impl DrawInfo {
    /// Horizontal-and-vertical mean wind speed [m/s].
    pub fn wind_speed(&self) -> f64 {
        let w = self.wind_ned;
        (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()
    }
}

/// Where and how a `tnl` flight met the runway.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Touchdown {
    /// Along-track position error at contact [m] (positive: long).
    pub along_m: f64,
    /// Cross-track position error at contact [m].
    pub cross_m: f64,
    /// Sink rate at contact [m/s].
    pub sink_m_s: f64,
}

/// One flight of a campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FlightRecord {
    /// Index into [`crate::Header::specs`].
    pub spec: u32,
    /// Index into [`crate::Header::scenarios`].
    pub scenario: u32,
    /// Draw (flight) index: the same draw for every spec.
    pub draw: u64,
    pub verdict: Verdict,
    /// Short reason for crashed, diverged and stalled flights: the stable
    /// key of its typed reason (e.g. "altitude", "beyond stall").
    pub reason: Option<String>,
    /// The full message (with its numbers).
    pub detail: Option<String>,
    /// Simulated time flown [s].
    pub flown_s: f64,
    /// RMS e_tr over the flown part [m] (`None`: not finite or not flown).
    pub rms_m: Option<f64>,
    pub max_e_tr_m: Option<f64>,
    /// Chattering index [1/s] of the commands, [`Actuator::ALL`] order.
    pub chattering_command: [f64; 4],
    /// Chattering index [1/s] of the actuator positions (what the plant saw).
    pub chattering_position: [f64; 4],
    /// Fraction of steps with the command at a limit.
    pub saturation_fraction: [f64; 4],
    /// Fraction of steps with the actuator moving at its rate limit.
    pub rate_limited_fraction: [f64; 4],
    pub touchdown: Option<Touchdown>,
    /// Steps whose command was beyond a limit, and steps at which the
    /// controller held its last command (an input it refused): a flight with
    /// either is counted `defective` in the report, whatever its verdict.
    pub limit_violations: u64,
    pub held_steps: u64,
    pub draw_info: DrawInfo,
    /// The label of a draw the wing alone cannot fly (the point-mass test,
    /// or no trim of its aircraft): its stable key (e.g. "below the
    /// stall-limited airspeed"). The draw was flown and counts like any other.
    #[serde(default)]
    pub infeasible: Option<String>,
    /// That label's full message.
    #[serde(default)]
    pub infeasible_detail: Option<String>,
    /// Time flown beyond the stall onset [s].
    #[serde(default)]
    pub beyond_stall_s: f64,
}

impl FlightRecord {
    /// A draw whose plant could not be started at all (e.g. an external
    /// plant without a trim): counted, as a failure of kind `not flown`,
    /// and labelled with `infeasible`.
    pub fn not_flown(
        (spec, scenario, draw): (u32, u32, u64),
        infeasible: &str,
        detail: &str,
    ) -> FlightRecord {
        FlightRecord {
            spec,
            scenario,
            draw,
            verdict: Verdict::Diverged,
            reason: Some("not flown".to_string()),
            detail: Some(detail.to_string()),
            flown_s: 0.0,
            rms_m: None,
            max_e_tr_m: None,
            chattering_command: [0.0; 4],
            chattering_position: [0.0; 4],
            saturation_fraction: [0.0; 4],
            rate_limited_fraction: [0.0; 4],
            touchdown: None,
            limit_violations: 0,
            held_steps: 0,
            draw_info: DrawInfo::default(),
            infeasible: Some(infeasible.to_string()),
            infeasible_detail: Some(detail.to_string()),
            beyond_stall_s: 0.0,
        }
    }

    pub fn defective(&self) -> bool {
        self.limit_violations > 0 || self.held_steps > 0
    }
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

fn zero_if_nan(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

/// The record of a flight flown by [`fsmc_sim::fly_in`]: its outcome,
/// streaming metrics, touchdown and draw. `held_steps` counts the controller
/// samples at which it held its last command (the caller observes them).
pub fn record_of(
    (spec, scenario, draw): (u32, u32, u64),
    summary: &FlightSummary,
    held_steps: u64,
    factor_names: &[String],
) -> FlightRecord {
    let m = &summary.metrics.metrics;
    let rms = finite(m.rms);
    let reason = summary.outcome.reason_key().map(str::to_string);
    let (verdict, detail) = match &summary.outcome {
        Outcome::Completed if summary.tracked && rms.is_some() => (Verdict::Tracked, None),
        Outcome::Completed => (Verdict::Untracked, None),
        Outcome::Crashed {
            time,
            position,
            reason,
        } => (
            Verdict::Crashed,
            Some(format!(
                "{reason} at t = {time:.3} s, north {:.1} m, east {:.1} m",
                position[0], position[1]
            )),
        ),
        Outcome::Diverged { time, reason } => (
            Verdict::Diverged,
            Some(format!("{reason} at t = {time:.3} s")),
        ),
        Outcome::Stalled { time, beyond } => (
            Verdict::Stalled,
            Some(format!("beyond stall for {beyond:.2} s at t = {time:.3} s")),
        ),
    };
    let per = |f: &dyn Fn(usize) -> f64| [0, 1, 2, 3].map(|i| zero_if_nan(f(i)));
    let d = &summary.draw;
    // Landings only: a crash's ground contact is not a touchdown.
    let touchdown = summary
        .touchdown
        .filter(|t| verdict.completed() && t.contact)
        .and_then(|t| match (t.along, t.cross) {
            (Some(along_m), Some(cross_m)) if along_m.is_finite() && cross_m.is_finite() => {
                Some(Touchdown {
                    along_m,
                    cross_m,
                    sink_m_s: t.sink_rate,
                })
            }
            _ => None,
        });
    FlightRecord {
        spec,
        scenario,
        draw,
        verdict,
        reason,
        detail,
        flown_s: m.flown,
        rms_m: rms,
        max_e_tr_m: finite(m.max_e_tr),
        chattering_command: per(&|i| m.actuators[i].chattering_index),
        chattering_position: per(&|i| summary.metrics.positions[i].chattering_index),
        saturation_fraction: per(&|i| m.actuators[i].saturation_fraction),
        rate_limited_fraction: per(&|i| summary.metrics.rate_limited_fraction[i]),
        touchdown,
        limit_violations: m.limit_violations as u64,
        held_steps,
        draw_info: DrawInfo {
            wind_ned: d.wind_ned,
            trim_alpha_rad: if summary.plant == PlantKind::Full {
                d.trim_alpha(summary.airspeed)
            } else {
                None
            },
            factors: factors_of(d.factors.as_ref(), factor_names),
        },
        infeasible: summary.wing_alone.as_ref().map(|i| i.why.key().to_string()),
        infeasible_detail: summary.wing_alone.as_ref().map(|i| i.reason.clone()),
        beyond_stall_s: summary.beyond_stall_s,
    }
}

/// The perturbation factors a campaign lists per flight, by name: `mass`,
/// `jx`, `jy`, `jz`, `jxz`, and one per aerodynamic coefficient.
pub fn factor_names() -> Vec<String> {
    let mut names: Vec<String> = ["mass", "jx", "jy", "jz", "jxz"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    // The campaign's column names, kept as data in the airframe's table.
    names.extend(aero_coefficients().map(|(_, csv_name, _)| csv_name.to_string()));
    names
}

/// The draw's factors in [`factor_names`] order (1 for an unperturbed draw);
/// an aerodynamic coefficient drawn additively shows its factor (1).
fn factors_of(f: Option<&PlantFactors>, names: &[String]) -> Vec<f64> {
    if names.is_empty() {
        return Vec::new();
    }
    match f {
        None => vec![1.0; names.len()],
        Some(f) => {
            let mut v = vec![f.mass];
            v.extend(f.inertia);
            v.extend(f.aero);
            v.truncate(names.len());
            v
        }
    }
}
