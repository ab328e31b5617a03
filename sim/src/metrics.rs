//! The metrics of docs/scenarios.md (eq. 5.4–5.6 plus chattering), over every
//! 1 kHz step of a [`Flight`]. Each is a pure function of plain slices.
use crate::scenario::{Flight, StepChange};
use fsmc_runtime::Actuator;

/// `e_tr = |p − p_d|` (eq. 5.4).
pub fn e_tr(p: &[f64; 3], p_d: &[f64; 3]) -> f64 {
    ((p[0] - p_d[0]).powi(2) + (p[1] - p_d[1]).powi(2) + (p[2] - p_d[2]).powi(2)).sqrt()
}

/// Mean of `e²` (MSTE, eq. 5.5); 0 for no samples.
pub fn mste(e: &[f64]) -> f64 {
    if e.is_empty() {
        return 0.0;
    }
    e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64
}

/// Root mean square; 0 for no samples.
pub fn rms(u: &[f64]) -> f64 {
    mste(u).sqrt()
}

/// Trajectory improvement percentage `(MSTE_SMC − MSTE_FSMC)/MSTE_SMC · 100` (eq. 5.6).
pub fn tip(mste_smc: f64, mste_fsmc: f64) -> f64 {
    (mste_smc - mste_fsmc) / mste_smc * 100.0
}

/// 2 % settling time of one axis after a step of size `delta` at `t_step`:
/// the last time (from the step) at which `|e| > 0.02 |delta|`; `Some(0)`
/// if never outside, `None` ("not settled") if outside at the last sample.
pub fn settling_time(t: &[f64], e: &[f64], t_step: f64, delta: f64) -> Option<f64> {
    let band = 0.02 * delta.abs();
    let mut last_out = None;
    let mut last_seen = None;
    for (i, (&ti, &ei)) in t.iter().zip(e).enumerate() {
        if ti < t_step {
            continue;
        }
        last_seen = Some(i);
        if ei.abs() > band || !ei.is_finite() {
            last_out = Some(i);
        }
    }
    match (last_out, last_seen) {
        (Some(o), Some(s)) if o == s => None,
        (Some(o), _) => Some(t[o] - t_step),
        (None, Some(_)) => Some(0.0),
        (None, None) => None,
    }
}

/// Mean of `e` over samples with `t ≥ t_end − window` (steady-state error).
pub fn tail_mean(t: &[f64], e: &[f64], window: f64) -> f64 {
    let Some(&t_end) = t.last() else { return 0.0 };
    let from = t_end - window - 1e-9;
    let (sum, n) = t
        .iter()
        .zip(e)
        .filter(|(ti, _)| **ti >= from)
        .fold((0.0, 0usize), |(s, n), (_, v)| (s + v, n + 1));
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}

/// Chattering index `Σ|u[k+1] − u[k]| / (T · (u_max − u_min))`.
pub fn chattering_index(u: &[f64], duration: f64, range: f64) -> f64 {
    if u.len() < 2 || duration <= 0.0 || range <= 0.0 {
        return 0.0;
    }
    u.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>() / (duration * range)
}

/// Sign changes per second of `u − (trailing mean of u over `window` samples,
/// the current one included)`; residuals within `deadband` of zero carry no
/// sign (so a constant command counts none).
pub fn sign_change_rate(u: &[f64], window: usize, duration: f64, deadband: f64) -> f64 {
    if duration <= 0.0 || window == 0 {
        return 0.0;
    }
    let mut last_sign = 0.0;
    let mut changes = 0usize;
    for k in 0..u.len() {
        let lo = (k + 1).saturating_sub(window);
        let mean = u[lo..=k].iter().sum::<f64>() / (k + 1 - lo) as f64;
        let r = u[k] - mean;
        if r.abs() <= deadband {
            continue;
        }
        let s = r.signum();
        if last_sign != 0.0 && s != last_sign {
            changes += 1;
        }
        last_sign = s;
    }
    changes as f64 / duration
}

/// Fraction of samples at (or beyond) a limit, within `eps`.
pub fn saturation_fraction(u: &[f64], lo: f64, hi: f64, eps: f64) -> f64 {
    if u.is_empty() {
        return 0.0;
    }
    u.iter()
        .filter(|&&v| v <= lo + eps || v >= hi - eps)
        .count() as f64
        / u.len() as f64
}

/// Largest |u|.
pub fn max_abs(u: &[f64]) -> f64 {
    u.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Per-actuator metrics.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ActuatorMetrics {
    /// Chattering index [1/s] over the actuator's range.
    pub chattering_index: f64,
    /// Sign changes per second of u − trailing 50 ms mean.
    pub sign_changes_per_s: f64,
    /// Fraction of steps at a limit.
    pub saturation_fraction: f64,
    /// RMS effort.
    pub rms: f64,
    /// Largest |u| and the largest |limit| it is compared with.
    pub max_abs: f64,
    pub limit_abs: f64,
}

/// All metrics of one flight.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Metrics {
    /// 1 kHz samples used and the flown time span [s].
    pub samples: usize,
    pub flown: f64,
    pub completed: bool,
    pub mste: f64,
    /// √MSTE, the thesis's "trajectory error".
    pub rms: f64,
    pub max_e_tr: f64,
    /// Mean e_tr over the last 2 s.
    pub steady_state_error: f64,
    /// Largest 2 % settling time over the axes that step; `None`: not settled
    /// or no step in the scenario (see `has_step`).
    pub settling_time: Option<f64>,
    pub has_step: bool,
    /// In [`Actuator::ALL`] order: thrust, δa, δe, δr.
    pub actuators: [ActuatorMetrics; 4],
    pub limit_violations: usize,
    pub non_finite: usize,
}

/// Trailing-mean window of the sign-change rate [s].
pub const SIGN_WINDOW: f64 = 0.05;
/// Steady-state window [s].
pub const STEADY_WINDOW: f64 = 2.0;

impl Metrics {
    pub fn of(flight: &Flight) -> Metrics {
        let s = &flight.samples;
        let t: Vec<f64> = s.iter().map(|x| x.t).collect();
        let e: Vec<f64> = s
            .iter()
            .map(|x| e_tr(&[x.x[0], x.x[1], x.x[2]], &x.reference.position))
            .collect();
        let flown = match (t.first(), t.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        };
        let settling_time = flight.step.and_then(|StepChange { time, delta }| {
            let mut worst = Some(0.0_f64);
            for (axis, &d) in delta.iter().enumerate() {
                if d == 0.0 {
                    continue;
                }
                let ea: Vec<f64> = s
                    .iter()
                    .map(|x| x.x[axis] - x.reference.position[axis])
                    .collect();
                worst = match (worst, settling_time(&t, &ea, time, d)) {
                    (Some(w), Some(v)) => Some(w.max(v)),
                    _ => None,
                };
            }
            worst
        });
        let window = ((SIGN_WINDOW / flight.dt).round() as usize).max(1);
        let actuators = [0, 1, 2, 3].map(|i| {
            let a = Actuator::ALL[i];
            let u: Vec<f64> = s.iter().map(|x| a.of(&x.command)).collect();
            let (lo, hi) = (flight.limits.of(a).min, flight.limits.of(a).max);
            let range = hi - lo;
            ActuatorMetrics {
                chattering_index: chattering_index(&u, flown, range),
                sign_changes_per_s: sign_change_rate(&u, window, flown, 1e-9 * range.max(1.0)),
                saturation_fraction: saturation_fraction(&u, lo, hi, 1e-9 * range.max(1.0)),
                rms: rms(&u),
                max_abs: max_abs(&u),
                limit_abs: lo.abs().max(hi.abs()),
            }
        });
        let m = mste(&e);
        Metrics {
            samples: s.len(),
            flown,
            completed: flight.completed(),
            mste: m,
            rms: m.sqrt(),
            max_e_tr: max_abs(&e),
            steady_state_error: tail_mean(&t, &e, STEADY_WINDOW),
            settling_time,
            has_step: flight.step.is_some(),
            actuators,
            limit_violations: flight.defects.limit_violations,
            non_finite: flight.defects.non_finite,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracking_error_mste_rms_tip() {
        assert_eq!(e_tr(&[1.0, 2.0, 2.0], &[0.0, 0.0, 0.0]), 3.0);
        assert_eq!(mste(&[1.0, 3.0]), 5.0);
        assert_eq!(rms(&[3.0, -3.0]), 3.0);
        // The thesis's numbers: 0.3774 vs 0.07825 → 79.266 %.
        assert!((tip(0.3774, 0.07825) - 79.266).abs() < 1e-3);
        assert_eq!(mste(&[]), 0.0);
    }

    #[test]
    fn settling() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        // Step of 10 at t = 1: band 0.2.
        let e = [5.0, -10.0, 0.3, 0.1, -0.15];
        assert_eq!(settling_time(&t, &e, 1.0, 10.0), Some(1.0));
        assert_eq!(
            settling_time(&t, &[0.0, 0.0, 0.0, 0.0, 0.3], 1.0, 10.0),
            None
        );
        assert_eq!(
            settling_time(&t, &[9.0, 0.1, 0.0, 0.0, 0.0], 1.0, -10.0),
            Some(0.0)
        );
    }

    #[test]
    fn steady_state_is_the_tail_mean() {
        let t: Vec<f64> = (0..=10).map(|k| k as f64 * 0.5).collect(); // 0…5 s
        let e: Vec<f64> = (0..=10).map(|k| k as f64).collect();
        // last 2 s: t = 3, 3.5, 4, 4.5, 5 → e = 6…10, mean 8.
        assert_eq!(tail_mean(&t, &e, 2.0), 8.0);
    }

    #[test]
    fn chattering_and_sign_changes() {
        // 0, 1, 0, 1, 0 over 4 s, range 2: Σ|Δu| = 4 → 4 / (4·2) = 0.5.
        let u = [0.0, 1.0, 0.0, 1.0, 0.0];
        assert_eq!(chattering_index(&u, 4.0, 2.0), 0.5);
        // Window 2: residuals 0, +0.5, −0.5, +0.5, −0.5 → 3 changes in 4 s.
        assert_eq!(sign_change_rate(&u, 2, 4.0, 1e-12), 0.75);
        assert_eq!(sign_change_rate(&[0.3; 100], 50, 1.0, 1e-12), 0.0);
        assert_eq!(chattering_index(&[0.3; 100], 1.0, 1.0), 0.0);
    }

    #[test]
    fn saturation_effort_and_max() {
        let u = [0.92, -0.92, 0.0, 0.5];
        assert_eq!(saturation_fraction(&u, -0.92, 0.92, 1e-9), 0.5);
        assert_eq!(rms(&[1.0, -1.0, 1.0, -1.0]), 1.0);
        assert_eq!(max_abs(&u), 0.92);
    }
}

#[cfg(test)]
mod flight_tests {
    use super::*;
    use crate::scenario::{fly, PlantKind, Scenario};
    use crate::{Aircraft, FullPlant};
    use fsmc_runtime::Limits;
    use fsmc_runtime::{Command, HoldCommand};

    /// Holding the trim through the full step scenario: exact tracking for
    /// 5 s, then the 10 m east / 10 m up offset is never removed.
    #[test]
    fn metrics_of_a_trim_hold_on_step() {
        let a = Aircraft::aerosonde();
        let t = FullPlant::new(a).trim(20.0).unwrap();
        let cmd = Command {
            thrust: t.thrust,
            delta_e: t.delta_e,
            delta_t: t.delta_t,
            ..Default::default()
        };
        let sc = Scenario::step(a, PlantKind::Full).unwrap();
        let f = fly(&mut HoldCommand(cmd), &sc, &Limits::thesis());
        let m = Metrics::of(&f);
        let off = 200f64.sqrt();
        assert_eq!(m.samples, 30_001);
        assert!((m.flown - 30.0).abs() < 1e-9);
        assert!((m.steady_state_error - off).abs() < 1e-4);
        // 25 s of 200 m² out of 30 s.
        assert!((m.mste - 200.0 * 25.0 / 30.0).abs() < 0.02, "{}", m.mste);
        assert_eq!(m.settling_time, None);
        assert!(m.has_step && m.completed && m.limit_violations == 0);
        let thrust = m.actuators[0];
        assert_eq!(
            (thrust.chattering_index, thrust.sign_changes_per_s),
            (0.0, 0.0)
        );
        assert!((thrust.rms - t.thrust).abs() < 1e-9 && thrust.limit_abs == 270.0);
        assert_eq!(m.actuators[1].saturation_fraction, 0.0);
    }
}
