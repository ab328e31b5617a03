//! Actuator models: what the plant sees of the controller's command.
//!
//! Each control surface (δa, δe, δr) is a first-order lag with time constant
//! τ, followed by a rate limit and a position limit; the motor (thrust U1 on
//! the design plant, throttle δt on the full plant, both lagged alike) is a
//! first-order lag. Discretised at the plant step `h` (1 ms), command `c`
//! held over the step, position `y`:
//!
//! ```text
//! lag:         y⁺ = y + (1 − e^(−h/τ)) (c − y)      (exact for a held c; τ = 0: y⁺ = c)
//! rate limit:  y⁺ = y + clamp(y⁺ − y, −ρ h, ρ h)    (ρ = ∞: none)
//! position:    y⁺ = clamp(y⁺, lo, hi)               (none by default)
//! ```
//!
//! `y⁺` is applied over the whole plant step that starts at the command's
//! instant, so a lag leads the continuous one by at most one plant step
//! (1 ms, against τ ≥ 10 ms in practice). The positions start at the first
//! command (the surfaces were already there before the flight started): an
//! actuator adds no start-up transient.
use fsmc_runtime::Command;

/// One control surface.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SurfaceActuator {
    /// First-order lag time constant τ [s]; 0 = none.
    pub tau: f64,
    /// Rate limit [rad/s]; `f64::INFINITY` = none.
    pub rate_limit: f64,
    /// Mechanical stops `[lo, hi]` [rad]; `None` = none (the controller's
    /// own limits still apply to its command).
    pub position_limit: Option<[f64; 2]>,
}

impl SurfaceActuator {
    /// A surface that follows its command exactly.
    pub const IDEAL: SurfaceActuator = SurfaceActuator {
        tau: 0.0,
        rate_limit: f64::INFINITY,
        position_limit: None,
    };

    /// Lag τ [s] and rate limit [rad/s], no stops.
    pub const fn lag_rate(tau: f64, rate_limit: f64) -> SurfaceActuator {
        SurfaceActuator {
            tau,
            rate_limit,
            position_limit: None,
        }
    }

    pub fn is_ideal(&self) -> bool {
        self.tau == 0.0 && self.rate_limit == f64::INFINITY && self.position_limit.is_none()
    }
}

/// All actuators of the aircraft.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Actuators {
    pub aileron: SurfaceActuator,
    pub elevator: SurfaceActuator,
    pub rudder: SurfaceActuator,
    /// Motor (thrust and throttle) lag τ [s]; 0 = none.
    pub motor_tau: f64,
}

impl Actuators {
    pub const IDEAL: Actuators = Actuators {
        aileron: SurfaceActuator::IDEAL,
        elevator: SurfaceActuator::IDEAL,
        rudder: SurfaceActuator::IDEAL,
        motor_tau: 0.0,
    };

    /// The same lag and rate limit on every surface, and a motor lag.
    pub const fn uniform(tau: f64, rate_limit: f64, motor_tau: f64) -> Actuators {
        let s = SurfaceActuator::lag_rate(tau, rate_limit);
        Actuators {
            aileron: s,
            elevator: s,
            rudder: s,
            motor_tau,
        }
    }

    pub fn is_ideal(&self) -> bool {
        self.aileron.is_ideal()
            && self.elevator.is_ideal()
            && self.rudder.is_ideal()
            && self.motor_tau == 0.0
    }

    /// Surfaces in metrics order (δa, δe, δr).
    pub fn surfaces(&self) -> [&SurfaceActuator; 3] {
        [&self.aileron, &self.elevator, &self.rudder]
    }
}

/// One discretised first-order lag channel with optional rate and position limits.
#[derive(Clone, Copy, Debug)]
struct Channel {
    /// `1 − e^(−h/τ)`; 1 when there is no lag.
    gain: f64,
    lagged: bool,
    /// Largest step per plant step (ρ h).
    max_step: f64,
    limit: Option<[f64; 2]>,
    y: f64,
}

impl Channel {
    fn new(tau: f64, rate: f64, limit: Option<[f64; 2]>, h: f64) -> Channel {
        Channel {
            gain: if tau > 0.0 { -(-h / tau).exp_m1() } else { 1.0 },
            lagged: tau > 0.0,
            max_step: rate * h,
            limit,
            y: 0.0,
        }
    }

    /// Advances one plant step under command `c`; returns the new position and
    /// whether the rate limit was active.
    #[inline]
    fn step(&mut self, c: f64) -> bool {
        let mut y = if self.lagged {
            self.y + self.gain * (c - self.y)
        } else {
            c
        };
        let mut rate_limited = false;
        if self.max_step.is_finite() {
            let dy = y - self.y;
            if dy > self.max_step {
                y = self.y + self.max_step;
                rate_limited = true;
            } else if dy < -self.max_step {
                y = self.y - self.max_step;
                rate_limited = true;
            }
        }
        if let Some([lo, hi]) = self.limit {
            y = y.clamp(lo, hi);
        }
        self.y = y;
        rate_limited
    }

    fn start(&mut self, c: f64) {
        self.y = match self.limit {
            Some([lo, hi]) if c.is_finite() => c.clamp(lo, hi),
            _ => c,
        };
    }
}

/// The running actuator state of one flight.
#[derive(Clone, Debug)]
pub struct ActuatorState {
    ideal: bool,
    started: bool,
    /// thrust, δa, δe, δr, δt.
    ch: [Channel; 5],
    position: Command,
    /// Rate-limit activity of the last step, in metrics order (thrust, δa, δe, δr).
    pub rate_limited: [bool; 4],
}

impl ActuatorState {
    /// Actuators stepped every `h` seconds.
    pub fn new(a: &Actuators, h: f64) -> ActuatorState {
        let s = |s: &SurfaceActuator| Channel::new(s.tau, s.rate_limit, s.position_limit, h);
        let motor = Channel::new(a.motor_tau, f64::INFINITY, None, h);
        ActuatorState {
            ideal: a.is_ideal(),
            started: false,
            ch: [motor, s(&a.aileron), s(&a.elevator), s(&a.rudder), motor],
            position: Command::default(),
            rate_limited: [false; 4],
        }
    }

    /// One plant step under the held command `c`: the position the plant sees
    /// over that step. The position carries the command's logging fields.
    #[inline]
    pub fn step(&mut self, c: &Command) -> &Command {
        if self.ideal {
            self.position = *c;
            return &self.position;
        }
        let v = [c.thrust, c.delta_a, c.delta_e, c.delta_r, c.delta_t];
        if !self.started {
            self.started = true;
            for (ch, v) in self.ch.iter_mut().zip(v) {
                ch.start(v);
            }
        }
        let mut out = [0.0; 5];
        for (i, (ch, v)) in self.ch.iter_mut().zip(v).enumerate() {
            let limited = ch.step(v);
            if i < 4 {
                self.rate_limited[i] = limited;
            }
            out[i] = ch.y;
        }
        self.position = Command {
            thrust: out[0],
            delta_a: out[1],
            delta_e: out[2],
            delta_r: out[3],
            delta_t: out[4],
            ..*c
        };
        &self.position
    }

    pub fn position(&self) -> &Command {
        &self.position
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cmd(de: f64) -> Command {
        Command {
            delta_e: de,
            ..Default::default()
        }
    }

    #[test]
    fn ideal_is_the_command() {
        let mut a = ActuatorState::new(&Actuators::IDEAL, 0.001);
        let c = Command {
            thrust: 3.0,
            delta_a: -0.0,
            delta_e: 0.1,
            delta_t: 0.5,
            ..Default::default()
        };
        assert_eq!(a.step(&c), &c);
        assert!(a.step(&c).delta_a.is_sign_negative());
    }

    /// First-order lag: after a unit step, y(t) = 1 − e^(−t/τ) at the plant steps.
    #[test]
    fn lag_step_response() {
        let tau = 0.05;
        let mut act = Actuators::IDEAL;
        act.elevator.tau = tau;
        let mut a = ActuatorState::new(&act, 0.001);
        a.step(&cmd(0.0));
        for k in 1..=200 {
            let y = a.step(&cmd(1.0)).delta_e;
            let t = k as f64 * 0.001;
            let exact = 1.0 - (-t / tau).exp();
            assert!((y - exact).abs() < 1e-12, "k={k}: {y} vs {exact}");
        }
        // At t = τ the response is 63.2 %.
        let mut a = ActuatorState::new(&act, 0.001);
        a.step(&cmd(0.0));
        let y = (0..50).map(|_| a.step(&cmd(1.0)).delta_e).last().unwrap();
        assert!((y - 0.632_120_558).abs() < 1e-6);
    }

    /// The rate limit bounds every step, and a ramp reaches the target at ρ.
    #[test]
    fn rate_limit_never_exceeded() {
        let act = Actuators::uniform(0.0, 3.0, 0.0);
        let mut a = ActuatorState::new(&act, 0.001);
        a.step(&cmd(0.0));
        let mut prev = 0.0;
        let mut limited = 0;
        for k in 0..2000 {
            // A chattering command ±0.5 rad every step, then a hold at 0.3.
            let c = if k < 1000 {
                if k % 2 == 0 {
                    0.5
                } else {
                    -0.5
                }
            } else {
                0.3
            };
            let y = a.step(&cmd(c)).delta_e;
            assert!((y - prev).abs() <= 3.0 * 0.001 * (1.0 + 1e-12), "k={k}");
            limited += a.rate_limited[2] as usize;
            prev = y;
        }
        assert!(limited >= 1000);
        assert!((prev - 0.3).abs() < 1e-12);
        // The rudder, untouched, stays put; thrust has no rate limit.
        assert_eq!(a.position().delta_r, 0.0);
    }

    #[test]
    fn position_limit_and_motor_lag() {
        let mut act = Actuators::IDEAL;
        act.aileron.position_limit = Some([-0.3, 0.3]);
        act.motor_tau = 0.1;
        let mut a = ActuatorState::new(&act, 0.001);
        let mut c = Command {
            delta_a: 0.9,
            delta_t: 0.2,
            thrust: 10.0,
            ..Default::default()
        };
        assert_eq!(a.step(&c).delta_a, 0.3);
        c.delta_t = 1.0;
        c.thrust = 20.0;
        let p = *a.step(&c);
        let g = 1.0 - (-0.01f64).exp();
        assert!((p.delta_t - (0.2 + g * 0.8)).abs() < 1e-15);
        assert!((p.thrust - (10.0 + g * 10.0)).abs() < 1e-13);
    }
}
