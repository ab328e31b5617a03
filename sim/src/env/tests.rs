//! Tests of the flight loop in its environment (the models' own tests are in
//! their modules).
use fsmc_runtime::{Command, Controller, Reference, State};

use super::*;
use crate::metrics::Metrics;
use crate::plant::{Aircraft, FullPlant};
use crate::scenario::{fly, Flight, PlantKind, Sample, Scenario};
use fsmc_runtime::Limits;

/// A frozen copy of `scenario::fly_with_progress` before it became a call of
/// `fly_in` (commit d56681d), verbatim: the yardstick of
/// "ideal reproduces today's flights bit for bit".
mod baseline {
    use crate::design::{DesignInputs, DesignPlant};
    use crate::env::DivergeReason;
    use crate::plant::{FullPlant, Inputs};
    use crate::scenario::*;
    use fsmc_runtime::{Actuator, Controller, Limits};

    #[allow(clippy::large_enum_variant)]
    enum Model {
        Full(FullPlant),
        Design(DesignPlant),
    }

    fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    }

    /// Why the state is beyond saving (the frozen checks, typed).
    fn absurd(
        x: &[f64; 12],
        r: &fsmc_runtime::Reference,
        plant: PlantKind,
    ) -> Option<DivergeReason> {
        if !x.iter().all(|v| v.is_finite()) {
            return Some(DivergeReason::NonFiniteState);
        }
        let e = distance(&[x[0], x[1], x[2]], &r.position);
        if e > MAX_POSITION_ERROR {
            return Some(DivergeReason::PositionError(e));
        }
        if -x[2] < MIN_ALTITUDE {
            return Some(DivergeReason::FarBelowGround(-x[2]));
        }
        let speed = (x[3] * x[3] + x[4] * x[4] + x[5] * x[5]).sqrt();
        if speed > MAX_SPEED {
            return Some(DivergeReason::Speed(speed));
        }
        if plant == PlantKind::Full && x[9..].iter().any(|w| w.abs() > 100.0) {
            return Some(DivergeReason::BodyRate);
        }
        None
    }

    pub fn fly(
        controller: &mut dyn Controller,
        scenario: &Scenario,
        limits: &Limits,
        mut progress: Option<&mut dyn FnMut(&Progress)>,
    ) -> Flight {
        controller.reset();
        let model = match scenario.plant {
            PlantKind::Full => {
                Model::Full(FullPlant::new(scenario.aircraft).with_wind(scenario.wind_ned))
            }
            PlantKind::Design => Model::Design(DesignPlant::new(&scenario.aircraft)),
        };
        let dt = scenario.dt;
        let n = scenario.steps();
        let per_second = ((1.0 / dt).round() as usize).max(1);
        let on_grid = (dt - 0.001).abs() < 1e-15;
        let mass = scenario.aircraft.mass;
        let mut flight = Flight {
            scenario: scenario.name.clone(),
            plant: scenario.plant,
            dt,
            duration: scenario.duration,
            limits: *limits,
            step: scenario.step,
            samples: Vec::with_capacity(n + 1),
            defects: Defects::default(),
            diverged: None,
        };
        let mut x = scenario.initial_state().unwrap();
        for k in 0..=n {
            let t = k as f64 * dt;
            let state = match &model {
                Model::Full(p) => p.measure(&x),
                Model::Design(p) => p.measure(&x),
            };
            let reference = scenario.trajectory.reference(t);
            let command = controller.step(&state, &reference, dt);
            let e_tr = distance(&[x[0], x[1], x[2]], &reference.position);

            let values = [
                command.thrust,
                command.delta_a,
                command.delta_e,
                command.delta_r,
            ];
            let finite = values.iter().all(|v| v.is_finite())
                && (scenario.plant == PlantKind::Design || command.delta_t.is_finite());
            if !finite {
                note_non_finite(&mut flight.defects, t);
            } else {
                let mut bad = Actuator::ALL
                    .iter()
                    .zip(&values)
                    .find(|(a, v)| !within(**v, limits.of(**a).min, limits.of(**a).max))
                    .map(|(a, _)| a.field());
                if scenario.plant == PlantKind::Full
                    && bad.is_none()
                    && !within(command.delta_t, 0.0, 1.0)
                {
                    bad = Some("delta_t");
                }
                if let Some(name) = bad {
                    flight.defects.limit_violations += 1;
                    flight
                        .defects
                        .first_limit_violation
                        .get_or_insert((t, name));
                }
            }
            flight.samples.push(Sample {
                t,
                x,
                state,
                reference,
                command,
            });
            if let Some(p) = progress.as_deref_mut() {
                if k % per_second == 0 && k > 0 {
                    p(&Progress {
                        t,
                        duration: scenario.duration,
                        e_tr,
                    });
                }
            }
            if !finite {
                flight.diverged = Some(Divergence {
                    time: t,
                    reason: Stop::Diverged(DivergeReason::NonFiniteCommand),
                });
                break;
            }
            if k == n {
                break;
            }

            let a = match &scenario.disturbance {
                Some(d) if on_grid => d.at_step(k),
                Some(d) => d.at_time(t),
                None => [0.0; 3],
            };
            let force = [mass * a[0], mass * a[1], mass * a[2]];
            x = match &model {
                Model::Full(p) => {
                    let u = Inputs {
                        delta_e: command.delta_e,
                        delta_a: command.delta_a,
                        delta_r: command.delta_r,
                        delta_t: command.delta_t,
                    };
                    p.step(&x, &u, &force, dt)
                }
                Model::Design(p) => {
                    let u = DesignInputs {
                        thrust: command.thrust,
                        delta_a: command.delta_a,
                        delta_e: command.delta_e,
                        delta_r: command.delta_r,
                    };
                    p.step(&x, &u, &force, dt)
                }
            };
            let t_next = t + dt;
            if let Some(reason) = absurd(&x, &scenario.trajectory.reference(t_next), scenario.plant)
            {
                if reason.non_finite() {
                    note_non_finite(&mut flight.defects, t_next);
                }
                flight.diverged = Some(Divergence {
                    time: t_next,
                    reason: Stop::Diverged(reason),
                });
                break;
            }
        }
        flight
    }
}

/// A small feedback controller around the 20 m/s trim, with a dither so
/// that every command changes every step; records what it was given.
struct Probe {
    trim: crate::plant::Trim,
    calls: usize,
    dts: Vec<f64>,
    seen: Vec<State>,
    chatter: bool,
}

impl Probe {
    fn new() -> Probe {
        Probe {
            trim: FullPlant::new(Aircraft::aerosonde()).trim(20.0).unwrap(),
            calls: 0,
            dts: Vec::new(),
            seen: Vec::new(),
            chatter: false,
        }
    }
}

impl Controller for Probe {
    fn step(&mut self, s: &State, r: &Reference, dt: f64) -> Command {
        self.calls += 1;
        self.dts.push(dt);
        self.seen.push(*s);
        let k = self.calls as f64;
        let tr = &self.trim;
        let dh = (-r.position[2]) - (-s.pd);
        let de = tr.delta_e - 0.3 * (tr.theta + 0.02 * dh - s.theta) + 0.2 * s.q;
        let mut da = -0.3 * s.phi - 0.05 * s.p + 0.001 * (0.37 * k).sin();
        if self.chatter {
            da = if self.calls % 2 == 0 { 0.5 } else { -0.5 };
        }
        Command {
            thrust: tr.thrust + 5.0 * (20.0 - s.va),
            delta_a: da,
            delta_e: de.clamp(-0.92, 0.92),
            delta_r: 0.1 * s.beta - 0.05 * s.r,
            delta_t: (tr.delta_t + 0.02 * (20.0 - s.va)).clamp(0.0, 1.0),
            ..Default::default()
        }
    }
    fn reset(&mut self) {
        self.calls = 0;
        self.dts.clear();
        self.seen.clear();
    }
}

fn bits(s: &Sample) -> Vec<u64> {
    let c = &s.command;
    let st = s.state.to_array();
    let mut v: Vec<u64> = s.x.iter().chain(&st).map(|v| v.to_bits()).collect();
    v.extend(
        [c.thrust, c.delta_a, c.delta_e, c.delta_r, c.delta_t, s.t]
            .iter()
            .chain(&s.reference.position)
            .map(|v| v.to_bits()),
    );
    v
}

fn assert_same(a: &Flight, b: &Flight, what: &str) {
    assert_eq!(a.samples.len(), b.samples.len(), "{what}: sample count");
    for (i, (x, y)) in a.samples.iter().zip(&b.samples).enumerate() {
        assert_eq!(bits(x), bits(y), "{what}: sample {i} differs");
    }
    assert_eq!(a.defects, b.defects, "{what}");
    assert_eq!(a.diverged, b.diverged, "{what}");
}

fn short(mut s: Scenario, duration: f64) -> Scenario {
    s.duration = duration;
    s
}

/// `fly` (now a call of `fly_in` in the ideal environment) reproduces the
/// frozen loop bit for bit: full plant with a step and a wind, design plant
/// with the disturbance, and a flight that diverges.
#[test]
fn ideal_reproduces_todays_fly_bit_for_bit() {
    let a = Aircraft::aerosonde();
    let lim = Limits::thesis();
    let cases = [
        (
            "step",
            short(Scenario::step(a, PlantKind::Full).unwrap(), 8.0),
        ),
        (
            "helix-wide + wind + disturbance",
            short(
                Scenario::helix_wide(a)
                    .unwrap()
                    .with_wind([2.0, -1.0, 0.0])
                    .with_disturbance(3),
                12.0,
            ),
        ),
        ("tnl", short(Scenario::tnl(a, PlantKind::Full), 6.0)),
        (
            "helix design",
            short(Scenario::helix(a).with_disturbance(7), 11.0),
        ),
    ];
    for (what, sc) in &cases {
        let old = baseline::fly(&mut Probe::new(), sc, &lim, None);
        let new = fly(&mut Probe::new(), sc, &lim);
        assert!(old.samples.len() > 100, "{what}");
        assert_same(&old, &new, what);
        // And fly_in itself, through its observer and metrics.
        let mut states = Vec::new();
        let mut obs = |s: &EnvSample| states.push(s.x);
        let sum = fly_in(
            &mut Probe::new(),
            sc,
            &lim,
            &Environment::ideal(),
            &Draw::nominal(&a),
            Some(&mut obs),
        )
        .unwrap();
        assert_eq!(states.len(), old.samples.len(), "{what}");
        assert!(states
            .iter()
            .zip(&old.samples)
            .all(|(x, s)| x.map(f64::to_bits) == s.x.map(f64::to_bits)));
        assert_eq!(sum.metrics.metrics, Metrics::of(&old), "{what}");
        assert_eq!(sum.completed(), old.completed(), "{what}");
    }
}

/// The streaming metrics equal the batch definitions on the same samples,
/// for the commands and (through the observer's trace) for the positions.
#[test]
fn streaming_metrics_equal_batch() {
    let a = Aircraft::aerosonde();
    let lim = Limits::thesis();
    let sc = Scenario::step(a, PlantKind::Full).unwrap();
    let flight = fly(&mut Probe::new(), &sc, &lim);
    let batch = Metrics::of(&flight);
    let sum = fly_in(
        &mut Probe::new(),
        &sc,
        &lim,
        &Environment::ideal(),
        &Draw::nominal(&a),
        None,
    )
    .unwrap();
    let m = &sum.metrics.metrics;
    assert!(batch.has_step && batch.samples == 30_001);
    assert_eq!(m, &batch);
    assert_eq!(m.rms.to_bits(), batch.rms.to_bits());
    assert_eq!(
        m.steady_state_error.to_bits(),
        batch.steady_state_error.to_bits()
    );
    assert!(batch.actuators[1].sign_changes_per_s > 0.0);
    // Positions: a lagged, rate-limited flight; rebuild a batch Flight whose
    // commands are the positions.
    let mut env = Environment::ideal();
    env.actuators = Actuators::uniform(0.02, 5.0, 0.1);
    let mut trace = Vec::new();
    let mut obs = |s: &EnvSample| {
        trace.push(Sample {
            t: s.t,
            x: s.x,
            state: s.measured,
            reference: s.reference,
            command: s.position,
        })
    };
    let sum = fly_in(
        &mut Probe::new(),
        &sc,
        &lim,
        &env,
        &Draw::nominal(&a),
        Some(&mut obs),
    )
    .unwrap();
    let mut f = flight.clone();
    f.samples = trace;
    let pos = Metrics::of(&f);
    assert_eq!(sum.metrics.positions, pos.actuators);
    assert_eq!(sum.metrics.metrics.rms, pos.rms);
    assert_eq!(sum.metrics.metrics.settling_time, pos.settling_time);
}

/// The controller runs every N plant steps with dt = N/1000, its input and
/// output held in between; with the delay its command arrives one period late.
#[test]
fn controller_rate_hold_and_delay() {
    struct Count(usize);
    impl Controller for Count {
        fn step(&mut self, _s: &State, _r: &Reference, dt: f64) -> Command {
            assert_eq!(dt, 0.005);
            self.0 += 1;
            Command {
                thrust: self.0 as f64,
                delta_t: 0.5,
                ..Default::default()
            }
        }
        fn reset(&mut self) {
            self.0 = 0;
        }
    }
    let a = Aircraft::aerosonde();
    let sc = short(Scenario::helix_wide(a).unwrap(), 1.0);
    for delay in [false, true] {
        let mut env = Environment::ideal();
        env.timing = Timing {
            rate_hz: 200,
            delay,
        };
        let mut log = Vec::new();
        let mut obs =
            |s: &EnvSample| log.push((s.k, s.controller_ran, s.command.thrust, s.measured));
        let mut c = Count(0);
        let sum = fly_in(
            &mut c,
            &sc,
            &Limits::thesis(),
            &env,
            &Draw::nominal(&a),
            Some(&mut obs),
        )
        .unwrap();
        assert_eq!(log.len(), 1001);
        assert_eq!(c.0, 201);
        assert_eq!(sum.controller_steps, 201);
        assert_eq!(sum.controller_dt, 0.005);
        for &(k, ran, thrust, measured) in &log {
            assert_eq!(ran, k % 5 == 0, "k={k}");
            let j = (k / 5) as f64 + 1.0; // the command computed at this period
            let expect = if delay { (j - 1.0).max(1.0) } else { j };
            assert_eq!(thrust, expect, "delay={delay} k={k}");
            // The measurement is held: the one of the period's first step.
            assert_eq!(measured, log[k - k % 5].3);
        }
    }
    let mut env = Environment::ideal();
    env.timing.rate_hz = 300;
    let e = fly_in(
        &mut Count(0),
        &sc,
        &Limits::thesis(),
        &env,
        &Draw::nominal(&a),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(e, EnvError::ControllerRate { rate_hz: 300, .. }),
        "{e}"
    );
}

fn realistic() -> Environment {
    let e = Environment::realistic();
    e.validate().unwrap();
    Environment::severe().validate().unwrap();
    assert_eq!(Environment::severe().timing.rate_hz, 100);
    e
}

/// Same seed and index: the same draw and the same flight. Other indices
/// draw differently. Switching sensor noise off changes no other stream:
/// the turbulence, wind and plant drawn stay the same.
#[test]
fn deterministic_with_independent_streams() {
    let a = Aircraft::aerosonde();
    let lim = Limits::thesis();
    let sc = short(Scenario::helix_wide(a).unwrap(), 3.0);
    let env = realistic();
    let d1 = Draw::new(&env, &a, &sc, 42, 3);
    assert_eq!(d1, Draw::new(&env, &a, &sc, 42, 3));
    assert_ne!(d1, Draw::new(&env, &a, &sc, 42, 4));
    assert_ne!(d1.truth, a);
    let fly_gusts = |env: &Environment, d: &Draw| {
        let mut g = Vec::new();
        let mut obs = |s: &EnvSample| g.push(s.gust_body);
        let s = fly_in(&mut Probe::new(), &sc, &lim, env, d, Some(&mut obs)).unwrap();
        (s, g)
    };
    let (s1, g1) = fly_gusts(&env, &d1);
    let (s2, g2) = fly_gusts(&env, &d1);
    assert_eq!(s1, s2);
    assert_eq!(g1, g2);
    assert!(g1.iter().any(|g| g[2] != 0.0));
    let mut quiet = env.clone();
    quiet.sensors = Sensors::PERFECT;
    let dq = Draw::new(&quiet, &a, &sc, 42, 3);
    assert_eq!((dq.truth, dq.wind_ned), (d1.truth, d1.wind_ned));
    let (sq, gq) = fly_gusts(&quiet, &dq);
    assert_eq!(gq, g1, "the turbulence does not depend on the noise");
    assert_ne!(
        sq.metrics, s1.metrics,
        "the noise does reach the controller"
    );
    // The headwind sector is ignored without a runway: any direction.
    let dirs: Vec<f64> = (0..50)
        .map(|i| Draw::new(&env, &a, &sc, 1, i).wind_from)
        .collect();
    assert!(dirs.iter().any(|d| *d > 3.0));
    let tnl = Scenario::tnl(a, PlantKind::Full);
    for i in 0..50 {
        let d = Draw::new(&env, &a, &tnl, 1, i);
        assert!(d.wind_from.abs() <= std::f64::consts::FRAC_PI_4 + 1e-12);
        assert!(d.wind_speed <= 3.0);
        // From the north: blows south (−north).
        assert!(d.wind_ned[0] <= 0.0);
    }
}

/// Noise in the loop: what the controller receives has the configured σ.
#[test]
fn noise_reaches_the_controller_with_its_sigma() {
    let a = Aircraft::aerosonde();
    let sc = short(Scenario::helix_wide(a).unwrap(), 4.0);
    let mut env = Environment::ideal();
    env.sensors.position = SensorGroup::noise(0.5);
    env.sensors.airspeed = SensorGroup::noise(0.2);
    env.timing.rate_hz = 500;
    let mut e = (Vec::new(), Vec::new());
    let mut obs = |s: &EnvSample| {
        if s.controller_ran {
            e.0.push(s.measured.pn - s.truth.pn);
            e.1.push(s.measured.va - s.truth.va);
        }
    };
    let d = Draw::new(&env, &a, &sc, 9, 0);
    fly_in(
        &mut Probe::new(),
        &sc,
        &Limits::thesis(),
        &env,
        &d,
        Some(&mut obs),
    )
    .unwrap();
    let sd = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    assert_eq!(e.0.len(), 2001);
    assert!((sd(&e.0) / 0.5 - 1.0).abs() < 0.06, "{}", sd(&e.0));
    assert!((sd(&e.1) / 0.2 - 1.0).abs() < 0.06, "{}", sd(&e.1));
}

/// The rate limit holds in the flown trace, with a controller that chatters
/// its aileron ±0.5 rad every step.
#[test]
fn rate_limit_never_exceeded_in_the_trace() {
    let a = Aircraft::aerosonde();
    let sc = short(Scenario::helix_wide(a).unwrap(), 3.0);
    let mut env = Environment::ideal();
    env.actuators = Actuators::uniform(0.02, 3.0, 0.1);
    let mut prev: Option<Command> = None;
    let mut worst: f64 = 0.0;
    let mut obs = |s: &EnvSample| {
        if let Some(p) = prev {
            for (a, b) in [
                (p.delta_a, s.position.delta_a),
                (p.delta_e, s.position.delta_e),
                (p.delta_r, s.position.delta_r),
            ] {
                worst = worst.max((b - a).abs());
            }
        }
        prev = Some(s.position);
    };
    let mut c = Probe::new();
    c.chatter = true;
    let sum = fly_in(
        &mut c,
        &sc,
        &Limits::thesis(),
        &env,
        &Draw::nominal(&a),
        Some(&mut obs),
    )
    .unwrap();
    assert!(worst <= 3.0 * 0.001 * (1.0 + 1e-12), "{worst}");
    assert!(worst > 2.9e-3);
    let m = &sum.metrics;
    assert!(
        m.rate_limited_fraction[1] > 0.5,
        "{:?}",
        m.rate_limited_fraction
    );
    // The command chatters, the position much less.
    assert!(m.metrics.actuators[1].chattering_index > 100.0 * m.positions[1].chattering_index);
}

/// Full-down elevator off tnl's catapult: into the ground hard, short of the
/// runway, a crash with its time and place; a gentle dive from helix-wide's
/// trim hits the ground in a scenario that does not land. Without a ground
/// in the environment (ideal) the full plant flies over the default one:
/// the same crash.
#[test]
fn full_down_elevator_crashes() {
    struct Dive(Command);
    impl Controller for Dive {
        fn step(&mut self, _s: &State, _r: &Reference, _dt: f64) -> Command {
            self.0
        }
        fn reset(&mut self) {}
    }
    let a = Aircraft::aerosonde();
    let lim = Limits::thesis();
    let trim = FullPlant::new(a).trim(20.0).unwrap();
    let dive = |de: f64| Command {
        thrust: trim.thrust,
        delta_e: de,
        delta_t: trim.delta_t,
        ..Default::default()
    };
    let mut env = Environment::ideal();
    env.ground = Some(Ground::RUNWAY);
    for (sc, de, why) in [
        (Scenario::tnl(a, PlantKind::Full), 0.92, "sink rate"),
        (
            Scenario::helix_wide(a).unwrap(),
            trim.delta_e + 0.15,
            "does not land",
        ),
    ] {
        let mut last = [0.0; 12];
        let mut obs = |s: &EnvSample| last = s.x;
        let s = fly_in(
            &mut Dive(dive(de)),
            &sc,
            &lim,
            &env,
            &Draw::nominal(&a),
            Some(&mut obs),
        )
        .unwrap();
        let Outcome::Crashed {
            time,
            position,
            reason,
        } = &s.outcome
        else {
            panic!("{}: {:?}", sc.name, s.outcome)
        };
        eprintln!(
            "{}: crashed at t = {time:.3} s at {position:?}: {reason}",
            sc.name
        );
        assert!(*time > 0.0 && *time < sc.duration, "{time}");
        assert!(reason.to_string().contains(why), "{reason}");
        assert_eq!(position[2], 0.0);
        assert!((position[0] - last[0]).abs() < 0.1 && (position[1] - last[1]).abs() < 0.1);
        assert!(
            -last[2] > 0.0 && -last[2] < 0.1,
            "last sample just above the ground: {}",
            -last[2]
        );
        assert!(!s.tracked && !s.completed() && !s.metrics.metrics.completed);
        assert!((s.metrics.metrics.flown - time).abs() < 0.001);
        let ideal = fly_in(
            &mut Dive(dive(de)),
            &sc,
            &lim,
            &Environment::ideal(),
            &Draw::nominal(&a),
            None,
        )
        .unwrap();
        assert_eq!(ideal.outcome, s.outcome, "{}", sc.name);
    }
}

/// Bad environments are errors, never a NaN flight.
#[test]
fn bad_environments_are_errors() {
    let a = Aircraft::aerosonde();
    let sc = short(Scenario::helix_wide(a).unwrap(), 0.1);
    let lim = Limits::thesis();
    let fly_env = |env: &Environment, sc: &Scenario| {
        fly_in(&mut Probe::new(), sc, &lim, env, &Draw::nominal(&a), None)
    };
    type Edit = Box<dyn Fn(&mut Environment)>;
    let bad: Vec<Edit> = vec![
        Box::new(|e| e.sensors.position.noise = -0.1),
        Box::new(|e| e.sensors.rates.noise = f64::NAN),
        Box::new(|e| e.actuators.elevator.tau = -0.01),
        Box::new(|e| e.actuators.aileron.rate_limit = 0.0),
        Box::new(|e| e.actuators.rudder.position_limit = Some([0.3, -0.3])),
        Box::new(|e| e.wind.speed = [0.0, 1e300]),
        Box::new(|e| e.wind.speed = [3.0, 1.0]),
        Box::new(|e| {
            e.turbulence = Some(Dryden {
                length: [0.0, 200.0, 50.0],
                ..Dryden::LIGHT
            })
        }),
        Box::new(|e| {
            e.gusts.push(Gust {
                start: 1.0,
                duration: 0.0,
                amplitude: [1.0; 3],
            })
        }),
        Box::new(|e| {
            e.truth = Truth::Perturbed(Perturbation {
                aero: 1.5,
                ..Perturbation::NONE
            })
        }),
        Box::new(|e| e.tracking_threshold = 0.0),
        Box::new(|e| e.timing.rate_hz = 0),
        Box::new(|e| e.timing.rate_hz = 3000),
        Box::new(|e| {
            e.sensors.position_drift = Some(GaussMarkov {
                sigma: 1.0,
                tau: 0.0,
            })
        }),
    ];
    for (i, f) in bad.iter().enumerate() {
        let mut env = Environment::ideal();
        f(&mut env);
        let e = fly_env(&env, &sc).unwrap_err();
        assert!(!e.to_string().is_empty(), "case {i}");
    }
    let mut windy = Environment::ideal();
    windy.turbulence = Some(Dryden::LIGHT);
    let e = fly_env(&windy, &Scenario::helix(a)).unwrap_err();
    assert!(matches!(e, EnvError::NoAir { .. }), "{e}");
    assert!(fly_env(&windy, &sc).is_ok());
}

/// A draw whose tailwind puts tnl's glide below the stall limit is flown
/// all the same, and labelled infeasible on the wing alone with the reason.
#[test]
fn infeasible_draw_is_flown_and_labelled() {
    let a = Aircraft::aerosonde();
    let sc = Scenario::tnl(a, PlantKind::Full);
    let mut env = Environment::ideal();
    env.feasibility = Some(Feasibility::aerosonde());
    env.wind = Wind {
        speed: [7.0, 7.0],
        direction: WindDirection::From(std::f64::consts::PI + std::f64::consts::FRAC_PI_4),
    };
    let d = Draw::new(&env, &a, &sc, 1, 0);
    let mut c = Probe::new();
    let s = fly_in(&mut c, &sc, &Limits::thesis(), &env, &d, None).unwrap();
    let why = s.wing_alone.as_ref().expect("labelled");
    assert!(why.reason.contains("stall"), "{why:?}");
    assert_eq!(why.why, Unflyable::StallLift);
    assert!(
        c.calls > 0 && s.metrics.metrics.samples > 0,
        "{:?}",
        s.outcome
    );
}

/// A perturbed truth starts from its own trim: a trim hold on the truth
/// flies level (no start-up transient from the base's trim).
#[test]
fn perturbed_truth_starts_in_its_own_trim() {
    let a = Aircraft::aerosonde();
    let sc = short(Scenario::helix_wide(a).unwrap(), 1.0);
    let mut env = Environment::ideal();
    env.truth = Truth::Perturbed(Perturbation {
        aero: 0.2,
        aero_zero: 0.0,
        mass: 0.1,
        inertia: 0.1,
    });
    env.wind = Wind {
        speed: [3.0, 3.0],
        direction: WindDirection::Any,
    };
    let d = Draw::new(&env, &a, &sc, 5, 0);
    let mut first = None;
    let mut obs = |s: &EnvSample| {
        first.get_or_insert(s.truth);
    };
    fly_in(
        &mut Probe::new(),
        &sc,
        &Limits::thesis(),
        &env,
        &d,
        Some(&mut obs),
    )
    .unwrap();
    let s = first.unwrap();
    let trim = FullPlant::new(d.truth).trim(20.0).unwrap();
    assert!(
        (s.va - 20.0).abs() < 1e-9 && (s.alpha - trim.alpha).abs() < 1e-9,
        "{s:?}"
    );
    assert!(d.trim_alpha(20.0).is_some());
}

/// The Aerosonde as a plant file flies it: stalling 2° beyond its α
/// envelope (docs/model.md §1.1).
fn stalling_aerosonde() -> Aircraft {
    Aircraft {
        stall: fsmc_world::Stall::beyond(fsmc_runtime::Interval::new(
            (-10f64).to_radians(),
            16f64.to_radians(),
        )),
        ..Aircraft::aerosonde()
    }
}

/// Full nose-up elevator held from the 20 m/s trim: beyond the stall onset
/// for more than STALL_TIME in a row is a failure of its own, `stalled`;
/// the linear aircraft under the same commands never stalls.
#[test]
fn a_flight_held_beyond_stall_is_stalled() {
    struct Pull(Command);
    impl Controller for Pull {
        fn step(&mut self, _s: &State, _r: &Reference, _dt: f64) -> Command {
            self.0
        }
        fn reset(&mut self) {}
    }
    let lim = Limits::thesis();
    let pull = Command {
        thrust: 100.0,
        delta_e: -0.6,
        delta_t: 0.6,
        ..Default::default()
    };
    for (a, stalls) in [(stalling_aerosonde(), true), (Aircraft::aerosonde(), false)] {
        let sc = short(Scenario::helix_wide(a).unwrap(), 8.0);
        let env = Environment::ideal();
        let s = fly_in(&mut Pull(pull), &sc, &lim, &env, &Draw::nominal(&a), None).unwrap();
        match (&s.outcome, stalls) {
            (Outcome::Stalled { time, beyond }, true) => {
                assert!(
                    *beyond > outcome::STALL_TIME && *time > *beyond,
                    "{:?}",
                    s.outcome
                );
                assert_eq!(s.outcome.reason_key(), Some(outcome::STALLED_KEY));
                assert!(s.beyond_stall_s > outcome::STALL_TIME && !s.tracked);
            }
            (o, false) => {
                assert!(!matches!(o, Outcome::Stalled { .. }), "{o:?}");
                assert_eq!(s.beyond_stall_s, 0.0);
            }
            (o, true) => panic!("not stalled: {o:?}"),
        }
    }
}

/// A truth too heavy to trim at the start's 20 m/s on its stalling wing is
/// not skipped: it is released wings-level, flown, and labelled.
#[test]
fn an_untrimmable_truth_is_released_and_flown() {
    let a = stalling_aerosonde();
    let heavy = Aircraft {
        mass: 2.0 * a.mass,
        ..a
    };
    assert!(FullPlant::new(heavy).trim(20.0).is_err());
    let sc = short(Scenario::helix_wide(a).unwrap(), 1.0);
    let mut env = Environment::ideal();
    env.truth = Truth::Fixed(heavy);
    let d = Draw::new(&env, &a, &sc, 1, 0);
    let mut c = Probe::new();
    let s = fly_in(&mut c, &sc, &Limits::thesis(), &env, &d, None).unwrap();
    let why = s.wing_alone.as_ref().expect("labelled");
    assert_eq!(why.why, Unflyable::NoTrim);
    assert_eq!(why.why.key(), "no trim of the drawn aircraft");
    assert!(
        c.calls > 0 && s.metrics.metrics.samples > 0,
        "{:?}",
        s.outcome
    );
    // Released level at the onset's α, at the start's airspeed.
    let x = FullPlant::new(heavy).release(20.0);
    assert!((x[7] - heavy.stall.alpha_max).abs() < 1e-12);
    assert!(((x[3] * x[3] + x[5] * x[5]).sqrt() - 20.0).abs() < 1e-12);
}
