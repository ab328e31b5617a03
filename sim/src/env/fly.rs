//! The flight loop: reference → sensors → controller at its rate (hold,
//! delay) → actuators → plant at 1 kHz (RK4, wind and gust input) → metrics,
//! with the ground and the divergence checks after each plant step.
use fsmc_runtime::{Command, Controller, Reference, State};
use nalgebra::Vector3;

use super::actuator::ActuatorState;
use super::feasible::{self, Infeasible};
use super::ground::Touchdown;
use super::sensor::SensorState;
use super::stream::{FlightMetrics, MetricsStream};
use super::turbulence::DrydenState;
use super::{check_plant, Draw, EnvError, Environment};
use crate::design::{DesignInputs, DesignPlant};
use crate::plant::{rotation, FullPlant, Inputs};
use crate::scenario::{absurd, note_non_finite, within, Defects, PlantKind, Sample, Scenario};
use fsmc_runtime::{Actuator, Limits};

/// One 1 kHz step as the observer sees it (e.g. for a 100 Hz trace).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvSample {
    /// Plant step and its time [s].
    pub k: usize,
    pub t: f64,
    /// True plant state (its own layout, see [`Scenario::initial`]).
    pub x: [f64; 12],
    /// True state and air data.
    pub truth: State,
    /// What the controller last received (held between its samples).
    pub measured: State,
    pub reference: Reference,
    /// The command in force on this step (after hold and delay).
    pub command: Command,
    /// The actuator positions the plant sees on this step.
    pub position: Command,
    /// Body-axis gust (turbulence + discrete gusts) on this step [m/s].
    pub gust_body: [f64; 3],
    /// |p − p_d| [m].
    pub e_tr: f64,
    /// True when the controller ran at this step.
    pub controller_ran: bool,
}

impl EnvSample {
    /// This step as a flight's recorded [`Sample`]: the true plant state,
    /// the measurement the controller last received, the command in force.
    pub fn sample(&self) -> Sample {
        Sample {
            t: self.t,
            x: self.x,
            state: self.measured,
            reference: self.reference,
            command: self.command,
        }
    }
}

/// How a flight ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Outcome {
    /// Flown to the end of the reference, or to a touchdown.
    Completed,
    /// Hit the ground (see [`super::ground`]): when, where (north, east, h
    /// [m]) and why.
    Crashed {
        time: f64,
        position: [f64; 3],
        reason: String,
    },
    /// Stopped: non-finite or absurd state or command.
    Diverged { time: f64, reason: String },
    /// Not flown: the draw makes the reference unflyable.
    Infeasible(Infeasible),
}

impl Outcome {
    pub fn name(&self) -> &'static str {
        match self {
            Outcome::Completed => "completed",
            Outcome::Crashed { .. } => "crashed",
            Outcome::Diverged { .. } => "diverged",
            Outcome::Infeasible(_) => "infeasible",
        }
    }
}

/// The result of one flight in an environment, without its samples.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlightSummary {
    pub scenario: String,
    pub plant: PlantKind,
    /// Scheduled duration [s].
    pub duration: f64,
    pub outcome: Outcome,
    /// Completed with RMS e_tr ≤ the environment's tracking threshold.
    pub tracked: bool,
    pub metrics: FlightMetrics,
    /// First ground contact (touchdown or crash), or the end of a landing
    /// within the flare height.
    pub touchdown: Option<Touchdown>,
    pub draw: Draw,
    /// Controller calls made and its period [s].
    pub controller_steps: usize,
    pub controller_dt: f64,
    /// Limit violations and non-finite values (counts also in `metrics`).
    #[serde(skip)]
    pub defects: Defects,
}

impl FlightSummary {
    pub fn completed(&self) -> bool {
        self.outcome == Outcome::Completed
    }
}

#[allow(clippy::large_enum_variant)] // one per flight, never moved in the loop
enum Model {
    Full(FullPlant),
    Design(DesignPlant),
}

/// The initial state of `scenario` for the draw's truth and total wind.
fn initial_state(scenario: &Scenario, draw: &Draw, wind: [f64; 3]) -> Result<[f64; 12], EnvError> {
    let same = draw.truth == scenario.aircraft && draw.wind_ned == [0.0; 3];
    if same || !scenario.trimmed || scenario.plant != PlantKind::Full {
        return Ok(scenario.initial);
    }
    let i = &scenario.initial;
    let trim = FullPlant::new(draw.truth)
        .trim(20.0)
        .map_err(|e| EnvError::Trim(e.to_string()))?;
    let mut x = trim.state_at([i[0], i[1], i[2]], i[8]);
    let dw = rotation(x[6], x[7], x[8]).tr_mul(&Vector3::from(wind));
    x[3] += dw.x;
    x[4] += dw.y;
    x[5] += dw.z;
    Ok(x)
}

/// Flies `controller` (reset first) on `scenario` in `env` with one `draw`
/// of it, at plant step `scenario.dt` (1 ms). Per plant step `k` (`t = k·dt`):
///
/// 1. the gust input (Dryden + 1 − cos gusts) is set and held over the step;
/// 2. every `N = 1000 / rate` steps the sensors measure the true state and
///    air data, and the controller steps with `dt = N·scenario.dt`; its
///    command is held for N steps (and, with `delay`, applied one period late);
/// 3. the actuators follow the command in force; the plant sees their position;
/// 4. the metrics stream takes the sample; `observer` sees it;
/// 5. the plant steps (RK4, inputs, gust and scenario disturbance held);
///    divergence (as in [`crate::scenario::fly`]) and then the ground are
///    checked at `t + dt`.
///
/// Draws that fail the environment's feasibility test are not flown
/// ([`Outcome::Infeasible`]). Errors: an invalid environment, a controller
/// rate that does not divide the plant rate, air on the design plant, a
/// truth aircraft without a trim for a trimmed start.
pub fn fly_in(
    controller: &mut dyn Controller,
    scenario: &Scenario,
    limits: &Limits,
    env: &Environment,
    draw: &Draw,
    observer: Option<&mut dyn FnMut(&EnvSample)>,
) -> Result<FlightSummary, EnvError> {
    let hold = env.hold_steps(scenario)?;
    fly_held(controller, scenario, limits, env, draw, hold, observer)
}

/// [`fly_in`] with the controller every `hold` plant steps, whatever the
/// environment's rate says ([`crate::scenario::fly`] at any scenario dt).
pub(crate) fn fly_held(
    controller: &mut dyn Controller,
    scenario: &Scenario,
    limits: &Limits,
    env: &Environment,
    draw: &Draw,
    hold: usize,
    mut observer: Option<&mut dyn FnMut(&EnvSample)>,
) -> Result<FlightSummary, EnvError> {
    env.validate()?;
    check_plant(env, scenario)?;
    let hold = hold.max(1);
    let dt = scenario.dt;
    let dt_c = hold as f64 * dt;
    let wind = if draw.wind_ned == [0.0; 3] {
        scenario.wind_ned
    } else {
        [0, 1, 2].map(|i| scenario.wind_ned[i] + draw.wind_ned[i])
    };
    let mut summary = FlightSummary {
        scenario: scenario.name.clone(),
        plant: scenario.plant,
        duration: scenario.duration,
        outcome: Outcome::Completed,
        tracked: false,
        metrics: FlightMetrics::default(),
        touchdown: None,
        draw: draw.clone(),
        controller_steps: 0,
        controller_dt: dt_c,
        defects: Defects::default(),
    };
    if let Some(test) = &env.feasibility {
        if let Err(why) = feasible::check(scenario, &draw.truth, wind, limits, test) {
            summary.outcome = Outcome::Infeasible(why);
            return Ok(summary);
        }
    }
    let mut x = initial_state(scenario, draw, wind)?;
    controller.reset();
    let mut model = match scenario.plant {
        PlantKind::Full => Model::Full(FullPlant::new(draw.truth).with_wind(wind)),
        PlantKind::Design => Model::Design(DesignPlant::new(&draw.truth)),
    };
    let mut turbulence = env
        .turbulence
        .as_ref()
        .map(|d| DrydenState::new(d, dt, draw.turbulence_seed));
    let mut sensors = SensorState::new(
        &env.sensors,
        draw.biases,
        draw.noise_seed,
        draw.drift_seed,
        dt_c,
    );
    let mut actuators = ActuatorState::new(&env.actuators, dt);
    let mut stream = MetricsStream::new(dt, scenario.step, limits);
    let landing = scenario.landing();
    let n = scenario.steps();
    let on_grid = (dt - 0.001).abs() < 1e-15;
    let mass = draw.truth.mass;
    let air = env.has_air();
    let mut measured = State::default();
    let mut applied = Command::default();
    let mut pending: Option<Command> = None;
    let mut defects = Defects::default();
    let mut last_t = 0.0;
    for k in 0..=n {
        let t = k as f64 * dt;
        last_t = t;
        let mut gust = [0.0; 3];
        if air {
            if let Some(d) = turbulence.as_mut() {
                gust = d.step();
            }
            for g in &env.gusts {
                let v = g.at(t);
                gust = [gust[0] + v[0], gust[1] + v[1], gust[2] + v[2]];
            }
            if let Model::Full(p) = &mut model {
                p.gust_body = gust;
            }
        }
        let truth = match &model {
            Model::Full(p) => p.measure(&x),
            Model::Design(p) => p.measure(&x),
        };
        let reference = scenario.trajectory.reference(t);
        let ran = k % hold == 0;
        let mut finite = true;
        if ran {
            measured = sensors.measure(&truth);
            let new = controller.step(&measured, &reference, dt_c);
            summary.controller_steps += 1;
            let v = [new.thrust, new.delta_a, new.delta_e, new.delta_r];
            finite = v.iter().all(|v| v.is_finite())
                && (scenario.plant == PlantKind::Design || new.delta_t.is_finite());
            applied = if env.timing.delay {
                pending.replace(new).unwrap_or(new)
            } else {
                new
            };
        }
        let position = *actuators.step(&applied);
        let e_tr = crate::metrics::e_tr(&[x[0], x[1], x[2]], &reference.position);
        if !finite {
            note_non_finite(&mut defects, t);
        } else {
            let values = [
                applied.thrust,
                applied.delta_a,
                applied.delta_e,
                applied.delta_r,
            ];
            let mut bad = Actuator::ALL
                .iter()
                .zip(&values)
                .find(|(a, v)| !within(**v, limits.of(**a).min, limits.of(**a).max))
                .map(|(a, _)| a.field());
            if scenario.plant == PlantKind::Full
                && bad.is_none()
                && !within(applied.delta_t, 0.0, 1.0)
            {
                bad = Some("delta_t");
            }
            if let Some(name) = bad {
                defects.limit_violations += 1;
                defects.first_limit_violation.get_or_insert((t, name));
            }
        }
        stream.push(
            t,
            &[x[0], x[1], x[2]],
            &reference.position,
            &applied,
            &position,
            &actuators.rate_limited,
        );
        if let Some(obs) = observer.as_deref_mut() {
            obs(&EnvSample {
                k,
                t,
                x,
                truth,
                measured,
                reference,
                command: applied,
                position,
                gust_body: gust,
                e_tr,
                controller_ran: ran,
            });
        }
        if !finite {
            summary.outcome = Outcome::Diverged {
                time: t,
                reason: "non-finite command".into(),
            };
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
        let next = match &model {
            Model::Full(p) => {
                let u = Inputs {
                    delta_e: position.delta_e,
                    delta_a: position.delta_a,
                    delta_r: position.delta_r,
                    delta_t: position.delta_t,
                };
                p.step(&x, &u, &force, dt)
            }
            Model::Design(p) => {
                let u = DesignInputs {
                    thrust: position.thrust,
                    delta_a: position.delta_a,
                    delta_e: position.delta_e,
                    delta_r: position.delta_r,
                };
                p.step(&x, &u, &force, dt)
            }
        };
        let t_next = t + dt;
        if let Some(reason) = absurd(
            &next,
            &scenario.trajectory.reference(t_next),
            scenario.plant,
        ) {
            if reason.starts_with("non-finite") {
                note_non_finite(&mut defects, t_next);
            }
            summary.outcome = Outcome::Diverged {
                time: t_next,
                reason,
            };
            break;
        }
        if let Some(g) = &env.ground {
            let v = ned_velocity(scenario.plant, &next);
            if let Some(td) = g.contact(t, &x, t_next, &next, v, landing.as_ref()) {
                if let Some(reason) = g.crash_reason(&td, landing.as_ref()) {
                    summary.outcome = Outcome::Crashed {
                        time: td.time,
                        position: [td.position[0], td.position[1], g.altitude],
                        reason,
                    };
                }
                summary.touchdown = Some(td);
                break;
            }
        }
        x = next;
    }
    if let (Some(g), Some(l), Outcome::Completed, None) =
        (&env.ground, &landing, &summary.outcome, &summary.touchdown)
    {
        if g.height(x[2]) <= g.flare_height {
            let v = ned_velocity(scenario.plant, &x);
            summary.touchdown = Some(g.touchdown(last_t, [x[0], x[1]], v, Some(l), false));
        }
    }
    let completed = summary.outcome == Outcome::Completed;
    summary.metrics = stream.finish(completed, defects.limit_violations, defects.non_finite);
    summary.tracked = completed && summary.metrics.metrics.rms <= env.tracking_threshold;
    summary.defects = defects;
    Ok(summary)
}

/// NED velocity of a state of either plant.
fn ned_velocity(plant: PlantKind, x: &[f64; 12]) -> [f64; 3] {
    match plant {
        PlantKind::Full => super::ground::ned_velocity(x),
        PlantKind::Design => [x[3], x[4], x[5]],
    }
}
