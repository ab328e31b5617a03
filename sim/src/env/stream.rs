//! Streaming metrics: the definitions of [`crate::metrics`] (docs/scenarios.md
//! "Metrics") accumulated one 1 kHz sample at a time, in bounded memory, and
//! bit-identical to [`Metrics::of`] on the same samples (the same sums in
//! the same order):
//!
//! - MSTE, RMS, effort: running sums of squares; max e_tr, max |u|: running max;
//! - chattering index: running `Σ|u[k+1] − u[k]|`;
//! - sign changes: the last 50 ms of `u` in a ring, its mean summed oldest first;
//! - saturation and rate-limited fractions: counts;
//! - settling time: per stepping axis, the time of the last sample outside
//!   the 2 % band and whether the latest sample is outside — exactly the
//!   "last time outside" of the batch definition, with no history;
//! - steady-state error: the last 2 s of `(t, e_tr)` in a ring.
use std::collections::VecDeque;

use fsmc_runtime::Command;

use crate::metrics::{ActuatorMetrics, Metrics, SIGN_WINDOW, STEADY_WINDOW};
use crate::scenario::StepChange;
use fsmc_runtime::{Actuator, Limits};

/// Running statistics of one actuator signal.
#[derive(Clone, Debug)]
struct Series {
    n: usize,
    prev: Option<f64>,
    sum_abs_diff: f64,
    sum_sq: f64,
    max_abs: f64,
    saturated: usize,
    window: SignWindow,
    window_len: usize,
    last_sign: f64,
    changes: usize,
    lo: f64,
    hi: f64,
    eps: f64,
}

impl Series {
    fn new(range: [f64; 2], window_len: usize) -> Series {
        let [lo, hi] = range;
        Series {
            n: 0,
            prev: None,
            sum_abs_diff: 0.0,
            sum_sq: 0.0,
            max_abs: 0.0,
            saturated: 0,
            window: SignWindow::new(window_len),
            window_len,
            last_sign: 0.0,
            changes: 0,
            lo,
            hi,
            eps: 1e-9 * (hi - lo).max(1.0),
        }
    }

    #[inline]
    fn push(&mut self, u: f64) {
        self.n += 1;
        if let Some(p) = self.prev {
            self.sum_abs_diff += (u - p).abs();
        }
        self.prev = Some(u);
        self.sum_sq += u * u;
        self.max_abs = self.max_abs.max(u.abs());
        if u <= self.lo + self.eps || u >= self.hi - self.eps {
            self.saturated += 1;
        }
        if self.window_len > 0 {
            if let Some(s) = self.window.push(u, self.eps) {
                if self.last_sign != 0.0 && s != self.last_sign {
                    self.changes += 1;
                }
                self.last_sign = s;
            }
        }
    }

    fn finish(&self, flown: f64) -> ActuatorMetrics {
        let range = self.hi - self.lo;
        let n = self.n as f64;
        ActuatorMetrics {
            chattering_index: if self.n < 2 || flown <= 0.0 || range <= 0.0 {
                0.0
            } else {
                self.sum_abs_diff / (flown * range)
            },
            sign_changes_per_s: if flown <= 0.0 || self.window_len == 0 {
                0.0
            } else {
                self.changes as f64 / flown
            },
            saturation_fraction: if self.n == 0 {
                0.0
            } else {
                self.saturated as f64 / n
            },
            rms: if self.n == 0 {
                0.0
            } else {
                (self.sum_sq / n).sqrt()
            },
            max_abs: self.max_abs,
            limit_abs: self.lo.abs().max(self.hi.abs()),
        }
    }
}

/// The trailing window of the sign-change rate. The batch definition sums
/// the window oldest first at every sample; that sum is needed only when it
/// decides something, so a running sum (recomputed exactly once per window
/// length) answers with a rigorous error bound, and the exact ordered sum is
/// taken only when the bound cannot decide: same result, bit for bit, at
/// about one addition per sample instead of fifty.
#[derive(Clone, Debug)]
struct SignWindow {
    buf: Vec<f64>,
    head: usize,
    len: usize,
    running: f64,
    since_exact: usize,
    /// Largest |u| ever pushed (a bound on every value in the window).
    abs_max: f64,
}

impl SignWindow {
    fn new(cap: usize) -> SignWindow {
        SignWindow {
            buf: vec![0.0; cap.max(1)],
            head: 0,
            len: 0,
            running: 0.0,
            since_exact: 0,
            abs_max: 0.0,
        }
    }

    /// The window's sum in the batch order (oldest first).
    fn exact_sum(&self) -> f64 {
        let cap = self.buf.len();
        if self.len < cap {
            self.buf[..self.len].iter().sum::<f64>()
        } else {
            self.buf[self.head..]
                .iter()
                .chain(&self.buf[..self.head])
                .sum::<f64>()
        }
    }

    /// Pushes `u`; the sign of `u − mean(window)` when it lies outside the
    /// deadband `eps`, else `None` (as [`crate::metrics::sign_change_rate`]).
    #[inline]
    fn push(&mut self, u: f64, eps: f64) -> Option<f64> {
        let cap = self.buf.len();
        if self.len == cap {
            self.running -= self.buf[self.head];
        } else {
            self.len += 1;
        }
        self.buf[self.head] = u;
        self.head = (self.head + 1) % cap;
        self.running += u;
        self.abs_max = self.abs_max.max(u.abs());
        self.since_exact += 1;
        if self.since_exact >= cap {
            self.running = self.exact_sum();
            self.since_exact = 0;
        }
        let n = self.len as f64;
        // |running − exact| ≤ (the ≤ 2·cap roundings since the last exact
        // sum, each ≤ ε (cap + 1) max|u|) + (the exact sum's own ≤ cap
        // roundings) < 8 cap² ε max|u|; then the division and subtraction.
        let c = cap as f64;
        let m = self.running / n;
        let r = u - m;
        let err = 8.0 * c * c * f64::EPSILON * self.abs_max / n
            + 4.0 * f64::EPSILON * (u.abs() + m.abs())
            + f64::MIN_POSITIVE;
        if err.is_finite() && r.is_finite() {
            let a = r.abs();
            if a - eps > err {
                return Some(r.signum());
            }
            if eps - a > err {
                return None;
            }
        }
        let r = u - self.exact_sum() / n;
        (r.abs() > eps || r.is_nan()).then(|| r.signum())
    }
}

/// Settling of one axis.
#[derive(Clone, Copy, Debug)]
struct Settle {
    axis: usize,
    band: f64,
    last_out: Option<f64>,
    /// The latest sample after the step was outside.
    latest_out: bool,
    seen: bool,
}

/// Metrics of the commands and of the actuator positions, accumulated per
/// 1 kHz sample.
#[derive(Clone, Debug)]
pub struct MetricsStream {
    n: usize,
    t_first: Option<f64>,
    t_last: f64,
    sum_e2: f64,
    max_e: f64,
    tail: VecDeque<(f64, f64)>,
    tail_cap: usize,
    step: Option<StepChange>,
    settle: Vec<Settle>,
    commands: [Series; 4],
    positions: [Series; 4],
    rate_limited: [usize; 4],
}

/// Streamed metrics of one flight.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlightMetrics {
    /// Tracking and command metrics, as [`Metrics::of`] gives them on the
    /// flight's samples (commands as the controller issued them, held).
    pub metrics: Metrics,
    /// The same actuator metrics of the actuator positions the plant saw.
    pub positions: [ActuatorMetrics; 4],
    /// Fraction of plant steps on which each actuator's rate limit was
    /// active ([`Actuator::ALL`] order; thrust has none).
    pub rate_limited_fraction: [f64; 4],
}

fn values(c: &Command) -> [f64; 4] {
    Actuator::ALL.map(|a| a.of(c))
}

impl MetricsStream {
    /// For samples `dt` apart, a scenario's step (if any) and the
    /// controller's limits (the ranges of the chattering index).
    pub fn new(dt: f64, step: Option<StepChange>, limits: &Limits) -> MetricsStream {
        let window = ((SIGN_WINDOW / dt).round() as usize).max(1);
        let ranges = Actuator::ALL.map(|a| [limits.of(a).min, limits.of(a).max]);
        let settle = step
            .map(|s| {
                (0..3)
                    .filter(|&a| s.delta[a] != 0.0)
                    .map(|axis| Settle {
                        axis,
                        band: 0.02 * s.delta[axis].abs(),
                        last_out: None,
                        latest_out: false,
                        seen: false,
                    })
                    .collect()
            })
            .unwrap_or_default();
        let tail_cap = if dt > 0.0 {
            ((STEADY_WINDOW + 1e-9) / dt).ceil() as usize + 4
        } else {
            1
        };
        MetricsStream {
            n: 0,
            t_first: None,
            t_last: 0.0,
            sum_e2: 0.0,
            max_e: 0.0,
            tail: VecDeque::with_capacity(tail_cap.min(1 << 20)),
            tail_cap,
            step,
            settle,
            commands: [0, 1, 2, 3].map(|i| Series::new(ranges[i], window)),
            positions: [0, 1, 2, 3].map(|i| Series::new(ranges[i], window)),
            rate_limited: [0; 4],
        }
    }

    /// One sample: time, position (NED), reference position, the command in
    /// force, the actuator position and the rate-limit flags.
    #[inline]
    pub fn push(
        &mut self,
        t: f64,
        p: &[f64; 3],
        p_d: &[f64; 3],
        command: &Command,
        position: &Command,
        rate_limited: &[bool; 4],
    ) {
        let e = crate::metrics::e_tr(p, p_d);
        self.n += 1;
        self.t_first.get_or_insert(t);
        self.t_last = t;
        self.sum_e2 += e * e;
        self.max_e = self.max_e.max(e.abs());
        if self.tail.len() == self.tail_cap {
            self.tail.pop_front();
        }
        self.tail.push_back((t, e));
        if let Some(s) = self.step {
            if t >= s.time {
                for st in &mut self.settle {
                    let ea = p[st.axis] - p_d[st.axis];
                    st.seen = true;
                    st.latest_out = ea.abs() > st.band || !ea.is_finite();
                    if st.latest_out {
                        st.last_out = Some(t);
                    }
                }
            }
        }
        for (s, v) in self.commands.iter_mut().zip(values(command)) {
            s.push(v);
        }
        for (s, v) in self.positions.iter_mut().zip(values(position)) {
            s.push(v);
        }
        for (c, r) in self.rate_limited.iter_mut().zip(rate_limited) {
            *c += *r as usize;
        }
    }

    /// Samples so far.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// The metrics; `completed`, `limit_violations`, `non_finite` as given.
    pub fn finish(
        &self,
        completed: bool,
        limit_violations: usize,
        non_finite: usize,
    ) -> FlightMetrics {
        let flown = match self.t_first {
            Some(a) => self.t_last - a,
            None => 0.0,
        };
        let mste = if self.n == 0 {
            0.0
        } else {
            self.sum_e2 / self.n as f64
        };
        let from = self.t_last - STEADY_WINDOW - 1e-9;
        let (sum, n) = self
            .tail
            .iter()
            .filter(|(ti, _)| *ti >= from)
            .fold((0.0, 0usize), |(s, n), (_, v)| (s + v, n + 1));
        let steady = if self.n == 0 || n == 0 {
            0.0
        } else {
            sum / n as f64
        };
        let settling_time = self.step.and_then(|s| {
            let mut worst = Some(0.0_f64);
            for st in &self.settle {
                let v = match (st.last_out, st.seen) {
                    (Some(_), true) if st.latest_out => None,
                    (Some(o), _) => Some(o - s.time),
                    (None, true) => Some(0.0),
                    (None, false) => None,
                };
                worst = match (worst, v) {
                    (Some(w), Some(v)) => Some(w.max(v)),
                    _ => None,
                };
            }
            worst
        });
        let n = self.n as f64;
        FlightMetrics {
            metrics: Metrics {
                samples: self.n,
                flown,
                completed,
                mste,
                rms: mste.sqrt(),
                max_e_tr: self.max_e,
                steady_state_error: steady,
                settling_time,
                has_step: self.step.is_some(),
                actuators: [0, 1, 2, 3].map(|i| self.commands[i].finish(flown)),
                limit_violations,
                non_finite,
            },
            positions: [0, 1, 2, 3].map(|i| self.positions[i].finish(flown)),
            rate_limited_fraction: self.rate_limited.map(|c| {
                if self.n == 0 {
                    0.0
                } else {
                    c as f64 / n
                }
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::rng::Rng;
    use crate::metrics::sign_change_rate;

    fn streamed_changes(u: &[f64], window: usize, eps: f64) -> usize {
        let mut s = Series::new([-1.0, 1.0], window);
        s.eps = eps;
        for &v in u {
            s.push(v);
        }
        s.changes
    }

    /// The fast sign window decides exactly as the batch definition, on
    /// sequences built to sit on the deadband's edge, constant, chattering,
    /// large and tiny, and with non-finite values.
    #[test]
    fn sign_window_equals_batch() {
        let mut rng = Rng::new(3);
        let mut cases: Vec<Vec<f64>> = vec![
            vec![0.3; 500],
            (0..500)
                .map(|k| if k % 2 == 0 { 0.5 } else { -0.5 })
                .collect(),
            (0..500).map(|k| 1e-9 * (k % 7) as f64).collect(),
            (0..500)
                .map(|k| 0.1 + 1e-9 * ((k * 37) % 11) as f64 / 5.0)
                .collect(),
            (0..2000).map(|_| 270.0 * rng.unit()).collect(),
            (0..2000)
                .map(|k| 1e6 * (k as f64 * 0.01).sin() + rng.gauss())
                .collect(),
            (0..500)
                .map(|k| if k == 200 { f64::NAN } else { (k as f64).cos() })
                .collect(),
            (0..500)
                .map(|k| if k == 100 { f64::INFINITY } else { 0.2 })
                .collect(),
        ];
        // Values whose residual lands within a few ulps of the deadband.
        let eps = 1e-9;
        cases.push(
            (0..1000)
                .map(|k| 0.7 + if k % 3 == 0 { eps * 1.5 } else { 0.0 })
                .collect(),
        );
        for (i, u) in cases.iter().enumerate() {
            for window in [1, 2, 50] {
                for e in [1e-9, 1e-12, 0.01] {
                    let batch = sign_change_rate(u, window, 1.0, e);
                    let stream = streamed_changes(u, window, e) as f64;
                    assert_eq!(batch, stream, "case {i}, window {window}, eps {e}");
                }
            }
        }
    }
}
