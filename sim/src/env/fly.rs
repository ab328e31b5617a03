//! The flight loop: reference → sensors → controller at its rate (hold,
//! delay) → actuators → plant at 1 kHz (RK4, wind and gust input) → metrics,
//! with the divergence and ground checks after each plant step. Each stage
//! is its own small piece here ([`Air`], [`ControllerTiming`],
//! [`check_command`], [`GroundStage`]); the plant is any
//! [`crate::flight_plant::Plant`].
use fsmc_runtime::{Actuator, Command, Controller, Limits, Reference, State};

use super::actuator::ActuatorState;
use super::feasible::{self, Infeasible, Unflyable};
use super::ground::{Ground, Landing, Touchdown};
use super::outcome::{DivergeReason, Outcome, STALL_TIME};
use super::sensor::SensorState;
use super::stream::{FlightMetrics, MetricsStream};
use super::turbulence::{DrydenState, Gust};
use super::{Draw, EnvError, Environment};
use crate::flight_plant::{Plant, Propulsion, Start, StartError};
use crate::scenario::{note_non_finite, within, Defects, PlantKind, Sample, Scenario};

/// One 1 kHz step as the observer sees it (e.g. for a 100 Hz trace).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvSample {
    /// Plant step and its time [s].
    pub k: usize,
    pub t: f64,
    /// True plant state (its own layout, see [`crate::flight_plant`]).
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

/// The result of one flight in an environment, without its samples.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlightSummary {
    pub scenario: String,
    pub plant: PlantKind,
    /// The scenario's airspeed [m/s] (its trim and turbulence speed).
    #[serde(default = "default_airspeed")]
    pub airspeed: f64,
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
    /// The label of a draw the wing alone cannot fly (the point-mass test
    /// of [`feasible`], or no trim of the true aircraft at the start): the
    /// draw is flown all the same, and counted with every other.
    #[serde(default)]
    pub wing_alone: Option<Infeasible>,
    /// Time flown beyond the true aircraft's stall onset [s] (docs/model.md §1.1).
    #[serde(default)]
    pub beyond_stall_s: f64,
}

impl FlightSummary {
    pub fn completed(&self) -> bool {
        self.outcome == Outcome::Completed
    }
}

fn default_airspeed() -> f64 {
    crate::scenario::AIRSPEED
}

impl FlightSummary {
    /// A flight of `scenario` with `draw`, completed until told otherwise.
    fn start(scenario: &Scenario, draw: &Draw, controller_dt: f64) -> FlightSummary {
        FlightSummary {
            scenario: scenario.name.clone(),
            plant: scenario.plant,
            airspeed: scenario.airspeed,
            duration: scenario.duration,
            outcome: Outcome::Completed,
            tracked: false,
            metrics: FlightMetrics::default(),
            touchdown: None,
            draw: draw.clone(),
            controller_steps: 0,
            controller_dt,
            defects: Defects::default(),
            wing_alone: None,
            beyond_stall_s: 0.0,
        }
    }
}

/// Flies `controller` (reset first) on `scenario` in `env` with one `draw`
/// of it, on the built-in plant `scenario.plant` of the draw's truth, at
/// plant step `scenario.dt` (1 ms). Per plant step `k` (`t = k·dt`):
///
/// 1. the gust input (Dryden + 1 − cos gusts) is set and held over the step;
/// 2. every `N = 1000 / rate` steps the sensors measure the true state and
///    air data, and the controller steps with `dt = N·scenario.dt`; its
///    command is held for N steps (and, with `delay`, applied one period late);
/// 3. the actuators follow the command in force; the plant sees their position;
/// 4. the metrics stream takes the sample; `observer` sees it;
/// 5. the plant steps (inputs, gust and scenario disturbance held);
///    divergence (as in [`crate::scenario::fly`]) and then the ground are
///    checked at `t + dt`.
///
/// Every draw is flown. One that fails the environment's feasibility test
/// is labelled ([`FlightSummary::wing_alone`]), as is a truth aircraft
/// without a trim at a trimmed start, which is then released wings-level at
/// the start's airspeed ([`crate::plant::FullPlant::release`]). A flight
/// beyond the truth's stall onset for more than [`STALL_TIME`] in a row is
/// [`Outcome::Stalled`]. Errors: those of [`check_flyable`], and a plant
/// that cannot start.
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

/// [`fly_in`] on any `plant` (built for the draw's truth; it is started by
/// the flight).
pub fn fly_plant(
    controller: &mut dyn Controller,
    plant: &mut dyn Plant,
    flight: Setup<'_>,
    observer: Option<&mut dyn FnMut(&EnvSample)>,
) -> Result<FlightSummary, EnvError> {
    let hold = flight.env.hold_steps(flight.scenario)?;
    fly_stages(controller, plant, flight, hold, observer)
}

/// What a flight flies besides its controller and plant.
#[derive(Clone, Copy)]
pub struct Setup<'a> {
    pub scenario: &'a Scenario,
    pub limits: &'a Limits,
    pub env: &'a Environment,
    pub draw: &'a Draw,
}

/// The errors [`fly_in`] can return before flying, checked once (e.g. for
/// every spec and scenario of a campaign): an invalid environment, a
/// controller rate that does not divide the plant rate, air on a plant
/// without air.
pub fn check_flyable(env: &Environment, scenario: &Scenario) -> Result<(), EnvError> {
    env.validate()?;
    env.hold_steps(scenario)?;
    check_air(env, scenario, scenario.plant == PlantKind::Full)
}

/// Wind, turbulence and gusts need a plant with air.
fn check_air(env: &Environment, scenario: &Scenario, has_air: bool) -> Result<(), EnvError> {
    if !has_air && env.has_air() {
        return Err(EnvError::NoAir {
            scenario: scenario.name.clone(),
        });
    }
    Ok(())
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
    observer: Option<&mut dyn FnMut(&EnvSample)>,
) -> Result<FlightSummary, EnvError> {
    let mut plant = scenario.plant.plant(&draw.truth);
    let flight = Setup {
        scenario,
        limits,
        env,
        draw,
    };
    fly_stages(controller, plant.as_mut(), flight, hold, observer)
}

/// The steady wind of a flight: the scenario's plus the draw's (NED, m/s).
fn total_wind(scenario: &Scenario, draw: &Draw) -> [f64; 3] {
    if draw.wind_ned == [0.0; 3] {
        scenario.wind_ned
    } else {
        [0, 1, 2].map(|i| scenario.wind_ned[i] + draw.wind_ned[i])
    }
}

/// The loop of [`fly_in`] over its stages.
fn fly_stages(
    controller: &mut dyn Controller,
    plant: &mut dyn Plant,
    flight: Setup<'_>,
    hold: usize,
    mut observer: Option<&mut dyn FnMut(&EnvSample)>,
) -> Result<FlightSummary, EnvError> {
    let Setup {
        scenario,
        limits,
        env,
        draw,
    } = flight;
    env.validate()?;
    check_air(env, scenario, plant.profile().air)?;
    let hold = hold.max(1);
    let dt = scenario.dt;
    let wind = total_wind(scenario, draw);
    let mut summary = FlightSummary::start(scenario, draw, hold as f64 * dt);
    if let Some(test) = &env.feasibility {
        summary.wing_alone = feasible::check(scenario, &draw.truth, wind, limits, test).err();
    }
    if let Some(factors) = &draw.factors {
        plant.perturb(factors);
    }
    let own_turbulence = env
        .turbulence
        .as_ref()
        .is_some_and(|d| plant.own_turbulence(d, scenario.airspeed, draw.turbulence_seed));
    start(plant, &scenario.start, draw, wind, &mut summary)?;
    let stall = draw.truth.stall;
    let stalls = plant.profile().air && !stall.is_none();
    let mut beyond_since: Option<f64> = None;
    controller.reset();
    let mut air = Air::new(env, scenario, draw);
    if own_turbulence {
        air.turbulence = None;
    }
    let mut timing = ControllerTiming::new(env, draw, hold, dt, plant.profile().propulsion);
    let mut actuators = ActuatorState::new(&env.actuators, dt);
    let mut stream = MetricsStream::new(dt, scenario.step, limits);
    let ground = GroundStage::new(env, scenario, plant);
    let disturbance = Disturbing::new(scenario, draw);
    let mut defects = Defects::default();
    let looks_ahead = plant.looks_ahead();
    let n = scenario.steps();
    let mut last_t = 0.0;
    for k in 0..=n {
        let t = k as f64 * dt;
        last_t = t;
        let gust = air.at(t);
        if air.on {
            plant.set_gust(gust);
        }
        let truth = plant.truth();
        let reference = scenario.trajectory.reference(t);
        let ran = timing.tick(k, controller, &truth, &reference);
        let applied = timing.applied;
        let position = *actuators.step(&applied);
        if ran && looks_ahead && k < n {
            let end = n.min(k + hold);
            plant.ahead(&inputs_ahead(
                &actuators,
                &air,
                (position, gust),
                &applied,
                k..end,
                dt,
            ));
        }
        let x = plant.state();
        let p = [x[0], x[1], x[2]];
        let e_tr = crate::metrics::e_tr(&p, &reference.position);
        check_command(
            &applied,
            timing.finite,
            limits,
            timing.propulsion,
            t,
            &mut defects,
        );
        stream.push(
            t,
            &p,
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
                measured: timing.measured,
                reference,
                command: applied,
                position,
                gust_body: gust,
                e_tr,
                controller_ran: ran,
            });
        }
        if stalls && stall.is_beyond(truth.alpha) {
            summary.beyond_stall_s += dt;
            let since = *beyond_since.get_or_insert(t);
            if t - since > STALL_TIME {
                summary.outcome = Outcome::Stalled {
                    time: t,
                    beyond: t - since,
                };
                break;
            }
        } else {
            beyond_since = None;
        }
        if !timing.finite {
            summary.outcome = Outcome::Diverged {
                time: t,
                reason: DivergeReason::NonFiniteCommand,
            };
            break;
        }
        if k == n {
            break;
        }
        plant.step(&position, disturbance.force(k, t), dt);
        let t_next = t + dt;
        if let Some(reason) = plant.divergence(&scenario.trajectory.reference(t_next)) {
            if reason.non_finite() {
                note_non_finite(&mut defects, t_next);
            }
            summary.outcome = Outcome::Diverged {
                time: t_next,
                reason,
            };
            break;
        }
        if let Some(end) = ground.contact((t, p), (t_next, plant.position()), plant) {
            summary.touchdown = Some(end.touchdown);
            if let Some(crash) = end.crash {
                summary.outcome = crash;
            }
            break;
        }
    }
    summary.controller_steps = timing.steps;
    ground.finish(&mut summary, last_t, plant);
    let completed = summary.outcome == Outcome::Completed;
    summary.metrics = stream.finish(completed, defects.limit_violations, defects.non_finite);
    summary.tracked = completed && summary.metrics.metrics.rms <= env.tracking_threshold;
    summary.defects = defects;
    Ok(summary)
}

/// The plant inputs (actuator positions, body gust) of the plant steps
/// `steps`, the first of which has `first`, for [`Plant::ahead`]: the held
/// command `applied` through copies of the actuators and the air, so the
/// flight's own go on untouched.
fn inputs_ahead(
    actuators: &ActuatorState,
    air: &Air<'_>,
    first: (Command, [f64; 3]),
    applied: &Command,
    steps: std::ops::Range<usize>,
    dt: f64,
) -> Vec<(Command, [f64; 3])> {
    let mut actuators = actuators.clone();
    let mut air = air.clone();
    let mut inputs = Vec::with_capacity(steps.len());
    inputs.push(first);
    for j in steps.skip(1) {
        let gust = air.at(j as f64 * dt);
        inputs.push((*actuators.step(applied), gust));
    }
    inputs
}

/// Starts `plant` at `start`. A trimmed start the true aircraft cannot
/// trim at is labelled ([`Unflyable::NoTrim`]) and released wings-level at
/// the start's airspeed instead (docs/model.md §1.1): every draw is flown.
fn start(
    plant: &mut dyn Plant,
    start: &Start,
    draw: &Draw,
    wind: [f64; 3],
    summary: &mut FlightSummary,
) -> Result<(), EnvError> {
    let err = |e: StartError| EnvError::Trim(e.to_string());
    match (plant.start(start, wind), *start) {
        (Ok(()), _) => Ok(()),
        (
            Err(StartError::Trim(e)),
            Start::Trim {
                airspeed,
                position,
                heading,
            },
        ) => {
            let released = crate::plant::FullPlant::new(draw.truth).release(airspeed);
            let x = crate::flight_plant::placed(released, position, heading, wind);
            plant.start(&Start::State(x), wind).map_err(err)?;
            summary.wing_alone.get_or_insert(Infeasible {
                from: 0.0,
                length: 0.0,
                reason: format!("released untrimmed: {e}"),
                why: Unflyable::NoTrim,
            });
            Ok(())
        }
        (Err(e), _) => Err(err(e)),
    }
}

/// The air stage: Dryden turbulence plus the discrete gusts, as the body
/// gust of each plant step (zero when the environment has no air).
#[derive(Clone)]
struct Air<'a> {
    on: bool,
    turbulence: Option<DrydenState>,
    gusts: &'a [Gust],
}

impl<'a> Air<'a> {
    /// The turbulence at the scenario's airspeed, from the draw's stream.
    fn new(env: &'a Environment, scenario: &Scenario, draw: &Draw) -> Air<'a> {
        Air {
            on: env.has_air(),
            turbulence: env
                .turbulence
                .as_ref()
                .map(|d| DrydenState::new(d, scenario.airspeed, scenario.dt, draw.turbulence_seed)),
            gusts: &env.gusts,
        }
    }

    /// The body gust over the step at `t` [m/s]; advances the turbulence.
    fn at(&mut self, t: f64) -> [f64; 3] {
        let mut gust = [0.0; 3];
        if !self.on {
            return gust;
        }
        if let Some(d) = self.turbulence.as_mut() {
            gust = d.step();
        }
        for g in self.gusts {
            let v = g.at(t);
            gust = [gust[0] + v[0], gust[1] + v[1], gust[2] + v[2]];
        }
        gust
    }
}

/// The sensor and controller-timing stage: every `hold` plant steps the
/// sensors measure and the controller steps; its command is held in
/// between and, with `delay`, applied one period late.
struct ControllerTiming {
    sensors: SensorState,
    hold: usize,
    dt: f64,
    delay: bool,
    propulsion: Propulsion,
    pending: Option<Command>,
    /// The command in force and the measurement the controller last saw.
    applied: Command,
    measured: State,
    /// False once the controller returned a non-finite command.
    finite: bool,
    /// Controller calls made.
    steps: usize,
}

impl ControllerTiming {
    fn new(
        env: &Environment,
        draw: &Draw,
        hold: usize,
        plant_dt: f64,
        propulsion: Propulsion,
    ) -> ControllerTiming {
        let dt = hold as f64 * plant_dt;
        ControllerTiming {
            sensors: SensorState::new(
                &env.sensors,
                draw.biases,
                draw.noise_seed,
                draw.drift_seed,
                dt,
            ),
            hold,
            dt,
            delay: env.timing.delay,
            propulsion,
            pending: None,
            applied: Command::default(),
            measured: State::default(),
            finite: true,
            steps: 0,
        }
    }

    /// Plant step `k`: runs the controller when it is due; true when it ran.
    fn tick(
        &mut self,
        k: usize,
        controller: &mut dyn Controller,
        truth: &State,
        reference: &Reference,
    ) -> bool {
        self.finite = true;
        if k % self.hold != 0 {
            return false;
        }
        self.measured = self.sensors.measure(truth);
        let new = controller.step(&self.measured, reference, self.dt);
        self.steps += 1;
        let v = [new.thrust, new.delta_a, new.delta_e, new.delta_r];
        self.finite = v.iter().all(|v| v.is_finite())
            && (self.propulsion == Propulsion::Thrust || new.delta_t.is_finite());
        self.applied = if self.delay {
            self.pending.replace(new).unwrap_or(new)
        } else {
            new
        };
        true
    }
}

/// The command check: a non-finite command, or one beyond `limits` (the
/// throttle within [0, 1] on a plant it drives), is a defect at `t`.
fn check_command(
    applied: &Command,
    finite: bool,
    limits: &Limits,
    propulsion: Propulsion,
    t: f64,
    defects: &mut Defects,
) {
    if !finite {
        note_non_finite(defects, t);
        return;
    }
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
    if propulsion == Propulsion::Throttle && bad.is_none() && !within(applied.delta_t, 0.0, 1.0) {
        bad = Some("delta_t");
    }
    if let Some(name) = bad {
        defects.limit_violations += 1;
        defects.first_limit_violation.get_or_insert((t, name));
    }
}

/// The scenario's random disturbance as a force on the true mass.
struct Disturbing<'a> {
    disturbance: Option<&'a crate::disturbance::Disturbance>,
    on_grid: bool,
    mass: f64,
}

impl<'a> Disturbing<'a> {
    fn new(scenario: &'a Scenario, draw: &Draw) -> Disturbing<'a> {
        Disturbing {
            disturbance: scenario.disturbance.as_ref(),
            on_grid: (scenario.dt - 0.001).abs() < 1e-15,
            mass: draw.truth.mass,
        }
    }

    /// The NED force [N] over plant step `k` at `t`.
    fn force(&self, k: usize, t: f64) -> [f64; 3] {
        let a = match self.disturbance {
            Some(d) if self.on_grid => d.at_step(k),
            Some(d) => d.at_time(t),
            None => [0.0; 3],
        };
        [self.mass * a[0], self.mass * a[1], self.mass * a[2]]
    }
}

/// A ground contact: the touchdown, and the crash outcome if it is one.
struct Contact {
    touchdown: Touchdown,
    crash: Option<Outcome>,
}

/// The ground stage: the environment's ground, or, under a plant with air
/// without one, the default runway ([`Ground::RUNWAY`]): a flight that
/// reaches the ground is a crash in every environment.
struct GroundStage {
    ground: Option<Ground>,
    landing: Option<Landing>,
}

impl GroundStage {
    fn new(env: &Environment, scenario: &Scenario, plant: &dyn Plant) -> GroundStage {
        let default = plant.profile().air.then_some(Ground::RUNWAY);
        GroundStage {
            ground: env.ground.or(default),
            landing: scenario.landing(),
        }
    }

    /// The contact on the step from `(t0, p0)` to `(t1, p1)`, if any.
    fn contact(
        &self,
        before: (f64, [f64; 3]),
        after: (f64, [f64; 3]),
        plant: &dyn Plant,
    ) -> Option<Contact> {
        let g = self.ground.as_ref()?;
        let landing = self.landing.as_ref();
        let td = g.contact(before, after, plant.ned_velocity(), landing)?;
        let crash = g.crash_reason(&td, landing).map(|reason| Outcome::Crashed {
            time: td.time,
            position: [td.position[0], td.position[1], g.altitude],
            reason,
        });
        Some(Contact {
            touchdown: td,
            crash,
        })
    }

    /// A landing that ends airborne within the flare height has touched
    /// down at its last sample `t`.
    fn finish(&self, summary: &mut FlightSummary, t: f64, plant: &dyn Plant) {
        if let (Some(g), Some(l), Outcome::Completed, None) = (
            &self.ground,
            &self.landing,
            &summary.outcome,
            &summary.touchdown,
        ) {
            let p = plant.position();
            if g.height(p[2]) <= g.flare_height {
                let v = plant.ned_velocity();
                summary.touchdown = Some(g.touchdown(t, [p[0], p[1]], v, Some(l), false));
            }
        }
    }
}
