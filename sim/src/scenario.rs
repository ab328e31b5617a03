//! Scenarios of docs/scenarios.md and the closed-loop runner [`fly`].
use std::fmt;
use std::sync::Arc;

use fsmc_runtime::{Command, Controller, Limits, Reference, State};

use crate::disturbance::Disturbance;
use crate::env::{CrashReason, DivergeReason};
use crate::env::{Draw, EnvSample, Environment, Outcome};
use crate::flight_plant::Start;
use crate::plant::{Aircraft, FullPlant, TrimError};
use crate::trajectory::{CsvTrajectory, Helix, HelixWide, Step, Tnl, Trajectory};

/// Which built-in plant a scenario flies (docs/model.md §1 or §2); the
/// flight loop flies it through [`crate::flight_plant::Plant`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum PlantKind {
    /// The 12-state 6-DoF plant; consumes δt and the surfaces.
    Full,
    /// The decoupled design plant (d = 0); consumes thrust U1 and the surfaces.
    Design,
}

impl PlantKind {
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Full => "full",
            PlantKind::Design => "design",
        }
    }
}

/// A reference step, for the settling-time metric: time [s], size (NED) [m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepChange {
    pub time: f64,
    pub delta: [f64; 3],
}

/// One closed-loop test case.
#[derive(Clone)]
pub struct Scenario {
    pub name: String,
    pub plant: PlantKind,
    pub aircraft: Aircraft,
    pub trajectory: Arc<dyn Trajectory>,
    /// How the flight starts: a state, or the plant's trim at `airspeed`.
    pub start: Start,
    /// The airspeed the scenario is defined at [m/s]: its trim start's and
    /// the turbulence's mean airspeed.
    pub airspeed: f64,
    pub duration: f64,
    /// Controller and plant step [s] (1 kHz).
    pub dt: f64,
    pub disturbance: Option<Disturbance>,
    /// Steady wind in NED [m/s] (full plant only; the design plant has no air).
    pub wind_ned: [f64; 3],
    pub step: Option<StepChange>,
}

impl fmt::Debug for Scenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Scenario")
            .field("name", &self.name)
            .field("plant", &self.plant)
            .field("start", &self.start)
            .field("airspeed", &self.airspeed)
            .field("duration", &self.duration)
            .field("dt", &self.dt)
            .field("disturbance", &self.disturbance.as_ref().map(|d| d.seed))
            .field("wind_ned", &self.wind_ned)
            .finish()
    }
}

/// Why a scenario could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum ScenarioError {
    UnknownName(String),
    /// The scenario exists only on the other plant.
    WrongPlant {
        name: &'static str,
        plant: PlantKind,
    },
    Trim(TrimError),
    BadTrajectory(String),
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScenarioError::UnknownName(n) => write!(
                f,
                "unknown scenario '{n}' (known: {})",
                Scenario::NAMES.join(", ")
            ),
            ScenarioError::WrongPlant { name, plant } => {
                write!(
                    f,
                    "scenario '{name}' is not defined on the {} plant",
                    plant.name()
                )
            }
            ScenarioError::Trim(e) => write!(f, "initial trim failed: {e}"),
            ScenarioError::BadTrajectory(e) => write!(f, "trajectory: {e}"),
        }
    }
}

impl std::error::Error for ScenarioError {}

impl From<TrimError> for ScenarioError {
    fn from(e: TrimError) -> Self {
        ScenarioError::Trim(e)
    }
}

/// The 1 kHz step of every scenario (docs/scenarios.md).
pub const DT: f64 = 0.001;

/// The airspeed the built-in scenarios are defined at [m/s]
/// (docs/scenarios.md: the Aerosonde's cruise).
pub const AIRSPEED: f64 = 20.0;

/// Longest user trajectory [s]: a flight keeps every 1 kHz sample (about
/// 0.4 kB each) for the metrics, so 10 minutes is about 250 MB.
pub const MAX_DURATION: f64 = 600.0;

impl Scenario {
    /// Built-in scenario names.
    pub const NAMES: [&'static str; 4] = ["helix", "helix-wide", "tnl", "step"];

    fn base(
        name: &str,
        plant: PlantKind,
        aircraft: Aircraft,
        trajectory: Arc<dyn Trajectory>,
    ) -> Scenario {
        Scenario {
            name: name.to_string(),
            plant,
            aircraft,
            duration: trajectory.duration(),
            trajectory,
            start: Start::State([0.0; 12]),
            airspeed: AIRSPEED,
            dt: DT,
            disturbance: None,
            wind_ned: [0.0; 3],
            step: None,
        }
    }

    /// A built-in scenario by name on `plant` (`None`: the scenario's own plant;
    /// tnl and step default to the full plant).
    pub fn by_name(
        name: &str,
        plant: Option<PlantKind>,
        aircraft: Aircraft,
    ) -> Result<Scenario, ScenarioError> {
        let s = Scenario::by_name_unchecked(name, plant, aircraft)?;
        s.check_trim()?;
        Ok(s)
    }

    /// [`Scenario::by_name`] flown at airspeed `v` ([`Scenario::at_airspeed`]);
    /// the trimmed start is checked at `v` only, so an aircraft whose
    /// envelope excludes the definition's 20 m/s flies it at its own speed.
    pub fn by_name_at(
        name: &str,
        plant: Option<PlantKind>,
        aircraft: Aircraft,
        v: Option<f64>,
    ) -> Result<Scenario, ScenarioError> {
        let Some(v) = v else {
            return Scenario::by_name(name, plant, aircraft);
        };
        let s = Scenario::by_name_unchecked(name, plant, aircraft)?.at_airspeed(v)?;
        s.check_trim()?;
        Ok(s)
    }

    /// [`Scenario::by_name_at`] without the trim check, for a plant that
    /// trims itself (JSBSim's aircraft, docs/jsbsim.md): the spec's own plant
    /// need not trim where the flown aircraft does.
    pub fn by_name_at_untrimmed(
        name: &str,
        plant: Option<PlantKind>,
        aircraft: Aircraft,
        v: Option<f64>,
    ) -> Result<Scenario, ScenarioError> {
        let s = Scenario::by_name_unchecked(name, plant, aircraft)?;
        match v {
            Some(v) => s.at_airspeed(v),
            None => Ok(s),
        }
    }

    fn by_name_unchecked(
        name: &str,
        plant: Option<PlantKind>,
        aircraft: Aircraft,
    ) -> Result<Scenario, ScenarioError> {
        match (name, plant) {
            ("helix", None | Some(PlantKind::Design)) => Ok(Scenario::helix(aircraft)),
            ("helix", Some(p)) => Err(ScenarioError::WrongPlant {
                name: "helix",
                plant: p,
            }),
            ("helix-wide", None | Some(PlantKind::Full)) => {
                Ok(Scenario::helix_wide_unchecked(aircraft))
            }
            ("helix-wide", Some(p)) => Err(ScenarioError::WrongPlant {
                name: "helix-wide",
                plant: p,
            }),
            ("tnl", p) => Ok(Scenario::tnl(aircraft, p.unwrap_or(PlantKind::Full))),
            ("step", p) => Ok(Scenario::step_unchecked(
                aircraft,
                p.unwrap_or(PlantKind::Full),
            )),
            _ => Err(ScenarioError::UnknownName(name.to_string())),
        }
    }

    /// A trimmed start must trim on the full plant at the scenario's airspeed.
    fn check_trim(&self) -> Result<(), ScenarioError> {
        if let Start::Trim { airspeed, .. } = self.start {
            FullPlant::new(self.aircraft).trim(airspeed)?;
        }
        Ok(())
    }

    /// Thesis 5.2.1 on the design plant, from rest at the origin, level, ψ = 0.
    pub fn helix(aircraft: Aircraft) -> Scenario {
        Scenario::base("helix", PlantKind::Design, aircraft, Arc::new(Helix))
    }

    /// The flyable helix on the full plant, from the 20 m/s trim at
    /// (0, 0, h = 100) heading north.
    pub fn helix_wide(aircraft: Aircraft) -> Result<Scenario, ScenarioError> {
        let s = Scenario::helix_wide_unchecked(aircraft);
        s.check_trim()?;
        Ok(s)
    }

    fn helix_wide_unchecked(aircraft: Aircraft) -> Scenario {
        let mut s = Scenario::base("helix-wide", PlantKind::Full, aircraft, Arc::new(HelixWide));
        s.start = s.trim_start_unchecked([0.0, 0.0, -100.0], 0.0);
        s
    }

    /// Take-off, navigation, landing from the catapult release: (0, 0, −1.45),
    /// θ = 15°, 15 m/s along the body axis (α = 0).
    pub fn tnl(aircraft: Aircraft, plant: PlantKind) -> Scenario {
        let mut s = Scenario::base("tnl", plant, aircraft, Arc::new(Tnl::new()));
        let theta = 15f64.to_radians();
        s.start = Start::State([
            0.0, 0.0, -1.45, 15.0, 0.0, 0.0, 0.0, theta, 0.0, 0.0, 0.0, 0.0,
        ]);
        s
    }

    /// The step response (thesis 5.5–5.6): design plant from rest at the
    /// origin to (5, 5, h = 5); full plant from the 20 m/s trim at h = 100 with
    /// a 10 m east / 10 m up shift of the line at t = 5 s.
    pub fn step(aircraft: Aircraft, plant: PlantKind) -> Result<Scenario, ScenarioError> {
        let s = Scenario::step_unchecked(aircraft, plant);
        s.check_trim()?;
        Ok(s)
    }

    fn step_unchecked(aircraft: Aircraft, plant: PlantKind) -> Scenario {
        let traj = match plant {
            PlantKind::Full => Step::Full,
            PlantKind::Design => Step::Design,
        };
        let (time, delta) = traj.change();
        let mut s = Scenario::base("step", plant, aircraft, Arc::new(traj));
        s.step = Some(StepChange { time, delta });
        if plant == PlantKind::Full {
            s.start = s.trim_start_unchecked([0.0, 0.0, -100.0], 0.0);
        }
        s
    }

    /// A user trajectory on the full plant, starting in the wings-level trim
    /// at [`AIRSPEED`] at its first point, heading along its first velocity.
    pub fn from_trajectory(
        name: &str,
        aircraft: Aircraft,
        trajectory: CsvTrajectory,
    ) -> Result<Scenario, ScenarioError> {
        let duration = trajectory.duration();
        if duration.is_nan() || duration < 2.0 * DT {
            return Err(ScenarioError::BadTrajectory(format!(
                "duration {} s is shorter than two control steps ({} s)",
                crate::fmt::num(duration),
                2.0 * DT
            )));
        }
        if duration > MAX_DURATION {
            return Err(ScenarioError::BadTrajectory(format!(
                "duration {} s is longer than the {MAX_DURATION} s a flight may last \
                 (every 1 kHz step is kept for the metrics)",
                crate::fmt::num(duration)
            )));
        }
        let r0 = trajectory.reference(0.0);
        let v = r0.velocity;
        let psi = if v[0].hypot(v[1]) > 1e-9 {
            v[1].atan2(v[0])
        } else {
            0.0
        };
        let mut s = Scenario::base(name, PlantKind::Full, aircraft, Arc::new(trajectory));
        s.start = s.trim_start(r0.position, psi)?;
        Ok(s)
    }

    /// Adds the seeded random acceleration (10 ≤ t < 20 s).
    pub fn with_disturbance(mut self, seed: u64) -> Scenario {
        self.disturbance = Some(Disturbance::new(seed));
        self
    }

    /// The scenario flown at airspeed `v` [m/s] instead of its
    /// [`Scenario::airspeed`] (docs/scenarios.md "At another airspeed"):
    /// with `k = v / airspeed`, time × k, positions (the start's too) and the
    /// step's size × k², the start's velocity × k; the disturbance keeps its
    /// times. At its own airspeed it is returned unchanged, bit for bit.
    pub fn at_airspeed(mut self, v: f64) -> Result<Scenario, ScenarioError> {
        if v == self.airspeed {
            return Ok(self);
        }
        if !(v.is_finite() && v > 0.0) {
            return Err(ScenarioError::BadTrajectory(format!(
                "airspeed {} m/s must be a positive number",
                crate::fmt::num(v)
            )));
        }
        let k = v / self.airspeed;
        let k2 = k * k;
        let trajectory = crate::trajectory::AtSpeed {
            inner: self.trajectory.clone(),
            k,
        };
        if self.duration * k > MAX_DURATION {
            return Err(ScenarioError::BadTrajectory(format!(
                "at {} m/s '{}' lasts {} s, longer than the {MAX_DURATION} s a flight may last",
                crate::fmt::num(v),
                self.name,
                crate::fmt::num(self.duration * k)
            )));
        }
        self.duration = trajectory.duration();
        self.trajectory = Arc::new(trajectory);
        self.airspeed = v;
        self.start = match self.start {
            Start::Trim {
                position, heading, ..
            } => Start::Trim {
                airspeed: v,
                position: position.map(|p| k2 * p),
                heading,
            },
            Start::State(mut x) => {
                for (i, s) in x.iter_mut().enumerate().take(6) {
                    *s *= if i < 3 { k2 } else { k };
                }
                Start::State(x)
            }
        };
        if let Some(step) = self.step.as_mut() {
            step.time *= k;
            step.delta = step.delta.map(|d| k2 * d);
        }
        Ok(self)
    }

    /// The scenario started in the trim at its airspeed, at its start's
    /// position and heading, whatever its start was (a take-off's catapult
    /// release becomes a trimmed pass over the same point): for a plant
    /// that is flown from the air only (JSBSim, docs/jsbsim.md).
    pub fn airborne(mut self) -> Scenario {
        if let Start::State(x) = self.start {
            self.start = Start::Trim {
                airspeed: self.airspeed,
                position: [x[0], x[1], x[2]],
                heading: x[8],
            };
        }
        self
    }

    /// Sets the steady NED wind. A trimmed start keeps its airspeed (its
    /// ground velocity gains the wind, see [`Start::Trim`]).
    pub fn with_wind(mut self, wind_ned: [f64; 3]) -> Scenario {
        self.wind_ned = wind_ned;
        self
    }

    /// The trim start at [`Scenario::airspeed`] at `position` heading `psi`,
    /// once checked: the scenario's own aircraft trims there.
    fn trim_start(&self, position: [f64; 3], psi: f64) -> Result<Start, ScenarioError> {
        FullPlant::new(self.aircraft).trim(self.airspeed)?;
        Ok(self.trim_start_unchecked(position, psi))
    }

    /// The trimmed start, its trim not yet checked ([`Scenario::check_trim`]).
    fn trim_start_unchecked(&self, position: [f64; 3], psi: f64) -> Start {
        Start::Trim {
            airspeed: self.airspeed,
            position,
            heading: psi,
        }
    }

    /// The state its own aircraft starts in on its plant, in its wind
    /// (the plant's layout, see [`crate::flight_plant`]).
    pub fn initial_state(&self) -> Result<[f64; 12], crate::flight_plant::StartError> {
        let mut plant = self.plant.plant(&self.aircraft);
        plant.start(&self.start, self.wind_ned)?;
        Ok(plant.state())
    }

    /// Steps of the run (samples are `0..=steps()`).
    pub fn steps(&self) -> usize {
        (self.duration / self.dt).round().max(0.0) as usize
    }
}

/// Slack before a command counts as beyond a limit (relative to the limit).
pub const LIMIT_EPS: f64 = 1e-9;

/// True when `v` lies within `[lo, hi]` up to [`LIMIT_EPS`].
pub fn within(v: f64, lo: f64, hi: f64) -> bool {
    v >= lo - LIMIT_EPS * lo.abs().max(1.0) && v <= hi + LIMIT_EPS * hi.abs().max(1.0)
}

/// One recorded 1 kHz step: the state at `t` and the command applied on
/// `[t, t + dt)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    /// Plant state (its own layout, see [`crate::flight_plant`]).
    pub x: [f64; 12],
    pub state: State,
    pub reference: Reference,
    pub command: Command,
}

/// Things a correct controller never does.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Defects {
    /// Steps whose command was beyond a limit (by more than [`LIMIT_EPS`]).
    pub limit_violations: usize,
    /// Time and actuator of the first violation.
    pub first_limit_violation: Option<(f64, &'static str)>,
    /// Steps with a non-finite command or state.
    pub non_finite: usize,
    pub first_non_finite: Option<f64>,
}

impl Defects {
    pub fn is_clean(&self) -> bool {
        self.limit_violations == 0 && self.non_finite == 0
    }
}

/// Why a flight was stopped early.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    pub time: f64,
    pub reason: Stop,
}

/// How a flight stopped before its end, typed ([`Stop::verdict`] names it).
#[derive(Clone, Debug, PartialEq)]
pub enum Stop {
    Diverged(DivergeReason),
    /// Hit the ground, at (north, east) [m].
    Crashed {
        reason: CrashReason,
        position: [f64; 2],
    },
    /// Beyond the stall onset for `beyond` [s] in a row (docs/model.md §1.1).
    Stalled {
        beyond: f64,
    },
    /// The flight could not be set up (e.g. its aircraft has no trim).
    Error(String),
}

impl Stop {
    /// The word of a verdict: "diverged", "crashed", "stalled", "not flown".
    pub fn verdict(&self) -> &'static str {
        match self {
            Stop::Diverged(_) => "diverged",
            Stop::Crashed { .. } => "crashed",
            Stop::Stalled { .. } => "stalled",
            Stop::Error(_) => "not flown",
        }
    }

    /// True for a non-finite state or command.
    pub fn non_finite(&self) -> bool {
        matches!(self, Stop::Diverged(d) if d.non_finite())
    }
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stop::Diverged(d) => d.fmt(f),
            // A landing's reasons say where relative to the runway; add the place.
            Stop::Crashed {
                reason: reason @ CrashReason::NoLanding { .. },
                ..
            } => reason.fmt(f),
            Stop::Crashed { reason, position } => write!(
                f,
                "{reason} (north {:.1} m, east {:.1} m)",
                position[0], position[1]
            ),
            Stop::Stalled { beyond } => write!(
                f,
                "beyond stall for {beyond:.2} s (more than {} s in a row)",
                crate::env::outcome::STALL_TIME
            ),
            Stop::Error(e) => f.write_str(e),
        }
    }
}

impl Divergence {
    /// The early end of a flight in an environment, if it ended early.
    pub fn of(outcome: &Outcome) -> Option<Divergence> {
        match outcome {
            Outcome::Completed => None,
            Outcome::Crashed {
                time,
                position,
                reason,
            } => Some(Divergence {
                time: *time,
                reason: Stop::Crashed {
                    reason: *reason,
                    position: [position[0], position[1]],
                },
            }),
            Outcome::Diverged { time, reason } => Some(Divergence {
                time: *time,
                reason: Stop::Diverged(*reason),
            }),
            Outcome::Stalled { time, beyond } => Some(Divergence {
                time: *time,
                reason: Stop::Stalled { beyond: *beyond },
            }),
        }
    }
}

/// A flown scenario.
#[derive(Clone, Debug)]
pub struct Flight {
    pub scenario: String,
    pub plant: PlantKind,
    pub dt: f64,
    /// Scheduled duration [s] (the samples stop earlier if diverged).
    pub duration: f64,
    pub limits: Limits,
    pub step: Option<StepChange>,
    pub samples: Vec<Sample>,
    pub defects: Defects,
    pub diverged: Option<Divergence>,
}

impl Flight {
    /// Every 10th sample at 1 kHz (the 100 Hz log).
    pub fn trace_100hz(&self) -> impl Iterator<Item = &Sample> {
        let n = ((0.01 / self.dt).round() as usize).max(1);
        self.samples.iter().step_by(n)
    }

    /// Flown to the end without divergence.
    pub fn completed(&self) -> bool {
        self.diverged.is_none()
    }
}

/// Passed to the progress hook once per simulated second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    pub t: f64,
    pub duration: f64,
    /// Current |p − p_d| [m].
    pub e_tr: f64,
}

/// Position error beyond which a flight is abandoned [m].
pub const MAX_POSITION_ERROR: f64 = 1000.0;
/// Altitude below which a flight is abandoned [m] (far below the ground;
/// the design plant, which has no ground).
pub const MIN_ALTITUDE: f64 = -100.0;
/// Body speed beyond which a flight is abandoned [m/s].
pub const MAX_SPEED: f64 = 500.0;

/// Flies `controller` (reset first) on `scenario`; see [`fly_with_progress`].
pub fn fly(controller: &mut dyn Controller, scenario: &Scenario, limits: &Limits) -> Flight {
    fly_with_progress(controller, scenario, limits, None)
}

/// Flies the scenario at its dt: at each step the controller sees the
/// plant's measurement and the reference, its command is checked against
/// `limits` (a violation is a defect, applied unclipped), and the plant steps
/// by RK4 with the command and the disturbance held. Stops early when the
/// state becomes non-finite or absurd. `progress` is called every simulated
/// second.
///
/// This is [`crate::env::fly_in`] in [`Environment::ideal`] (controller at
/// the plant's rate, exact sensors and actuators, the spec's own plant, the
/// default ground under the full plant), keeping every sample.
pub fn fly_with_progress(
    controller: &mut dyn Controller,
    scenario: &Scenario,
    limits: &Limits,
    mut progress: Option<&mut dyn FnMut(&Progress)>,
) -> Flight {
    let dt = scenario.dt;
    let per_second = ((1.0 / dt).round() as usize).max(1);
    let mut samples = Vec::with_capacity(scenario.steps() + 1);
    let mut record = |s: &EnvSample| {
        samples.push(s.sample());
        if let Some(p) = progress.as_deref_mut() {
            if s.k % per_second == 0 && s.k > 0 {
                p(&Progress {
                    t: s.t,
                    duration: scenario.duration,
                    e_tr: s.e_tr,
                });
            }
        }
    };
    let env = Environment::ideal();
    let draw = Draw::nominal(&scenario.aircraft);
    let result = crate::env::fly_held(
        controller,
        scenario,
        limits,
        &env,
        &draw,
        1,
        Some(&mut record),
    );
    let (defects, diverged) = match result {
        Ok(summary) => (summary.defects, Divergence::of(&summary.outcome)),
        // The ideal environment has nothing that can fail but the start's
        // trim (checked when the scenario was built); say so if it did.
        Err(e) => (
            Defects::default(),
            Some(Divergence {
                time: 0.0,
                reason: Stop::Error(e.to_string()),
            }),
        ),
    };
    Flight {
        scenario: scenario.name.clone(),
        plant: scenario.plant,
        dt,
        duration: scenario.duration,
        limits: *limits,
        step: scenario.step,
        samples,
        defects,
        diverged,
    }
}

pub(crate) fn note_non_finite(d: &mut Defects, t: f64) {
    d.non_finite += 1;
    d.first_non_finite.get_or_insert(t);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Holds a fixed command (for the trim) — a stand-in controller.
    struct Hold(Command, usize);
    impl Controller for Hold {
        fn step(&mut self, _s: &State, _r: &Reference, _dt: f64) -> Command {
            self.1 += 1;
            self.0
        }
        fn reset(&mut self) {
            self.1 = 0;
        }
    }

    fn trim_command() -> Command {
        let t = FullPlant::new(Aircraft::aerosonde()).trim(20.0).unwrap();
        Command {
            thrust: t.thrust,
            delta_e: t.delta_e,
            delta_t: t.delta_t,
            ..Default::default()
        }
    }

    #[test]
    fn trim_flies_the_first_seconds_of_step() {
        let sc = Scenario::step(Aircraft::aerosonde(), PlantKind::Full).unwrap();
        let mut c = Hold(trim_command(), 0);
        let f = fly(&mut c, &sc, &Limits::thesis());
        assert!(
            f.completed() && f.defects.is_clean(),
            "{:?} {:?}",
            f.diverged,
            f.defects
        );
        assert_eq!(f.samples.len(), 30_001);
        assert_eq!(c.1, 30_001);
        // Before the step the trim tracks the line exactly.
        let s = &f.samples[4_000];
        assert!((s.t - 4.0).abs() < 1e-12);
        assert!(
            (s.x[0] - s.reference.position[0]).abs() < 1e-6,
            "{}",
            s.x[0]
        );
        assert!((s.state.va - 20.0).abs() < 1e-9);
        assert_eq!(f.trace_100hz().count(), 3_001);
        assert_eq!(f.step.unwrap().delta, [0.0, 10.0, -10.0]);
    }

    #[test]
    fn limit_violations_are_defects_not_clipped() {
        let sc = Scenario::step(Aircraft::aerosonde(), PlantKind::Full).unwrap();
        let mut cmd = trim_command();
        cmd.delta_a = 0.93;
        let mut limits = Limits::thesis();
        limits.elevator.max = 0.92;
        let f = fly(&mut Hold(cmd, 0), &sc, &limits);
        assert_eq!(f.defects.first_limit_violation, Some((0.0, "delta_a")));
        assert!(f.defects.limit_violations > 0);
        // The roll really responds to 0.93 rad of aileron.
        assert!(f.samples.iter().any(|s| s.x[6].abs() > 0.5));
    }

    #[test]
    fn divergence_and_non_finite_stop_early() {
        let sc = Scenario::step(Aircraft::aerosonde(), PlantKind::Full).unwrap();
        let mut cmd = trim_command();
        cmd.delta_e = f64::NAN;
        let f = fly(&mut Hold(cmd, 0), &sc, &Limits::thesis());
        assert_eq!(f.defects.non_finite, 1);
        assert_eq!(f.samples.len(), 1);
        assert!(!f.completed());
        // Zero thrust on the design plant: free fall until the reference is 1 km away… or
        // the ground is far below: either way early.
        let sc = Scenario::step(Aircraft::aerosonde(), PlantKind::Design).unwrap();
        let f = fly(&mut Hold(Command::default(), 0), &sc, &Limits::thesis());
        let d = f.diverged.clone().unwrap();
        assert!(
            matches!(d.reason, Stop::Diverged(DivergeReason::FarBelowGround(_))),
            "{d:?}"
        );
        assert!(d.time < 5.0 && f.samples.len() < 5_000);
    }

    #[test]
    fn design_plant_consumes_thrust_and_progress_ticks() {
        let sc = Scenario::helix(Aircraft::aerosonde()).with_disturbance(7);
        let a = Aircraft::aerosonde();
        // Nose up, thrust = weight: hovers (no disturbance before 10 s).
        let mut sc = sc;
        let theta = std::f64::consts::FRAC_PI_2;
        sc.start = Start::State([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, theta, 0.0, 0.0, 0.0, 0.0]);
        sc.duration = 3.0;
        let g = a.design_gains(20.0);
        let cmd = Command {
            thrust: a.mass * a.gravity,
            delta_e: -g.g_theta2 * theta / g.g_theta3,
            ..Default::default()
        };
        let mut ticks = Vec::new();
        let mut hook = |p: &Progress| ticks.push(p.t);
        let f = fly_with_progress(&mut Hold(cmd, 0), &sc, &Limits::thesis(), Some(&mut hook));
        assert_eq!(ticks, vec![1.0, 2.0, 3.0]);
        let last = f.samples.last().unwrap();
        assert!(last.x[..3].iter().all(|v| v.abs() < 1e-9), "{:?}", last.x);
    }

    #[test]
    fn disturbance_is_applied_as_force() {
        let a = Aircraft::aerosonde();
        let mut sc = Scenario::step(a, PlantKind::Design)
            .unwrap()
            .with_disturbance(7);
        sc.duration = 10.5;
        let theta = std::f64::consts::FRAC_PI_2;
        sc.start = Start::State([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, theta, 0.0, 0.0, 0.0, 0.0]);
        let g = a.design_gains(20.0);
        let cmd = Command {
            thrust: a.mass * a.gravity,
            delta_e: -g.g_theta2 * theta / g.g_theta3,
            ..Default::default()
        };
        let f = fly(&mut Hold(cmd, 0), &sc, &Limits::thesis());
        let acc = Disturbance::new(7).levels()[0];
        let last = f.samples.last().unwrap();
        // Half a second of constant acceleration from rest: v = a t, p = a t²/2.
        for (i, a) in acc.iter().enumerate() {
            assert!((last.x[3 + i] - a * 0.5).abs() < 1e-9);
            assert!((last.x[i] - a * 0.125).abs() < 1e-9);
        }
    }

    /// At its own 20 m/s a scenario is unchanged, bit for bit; at 30 m/s
    /// time × 1.5, positions × 2.25, velocities × 1.5, accelerations kept.
    #[test]
    fn at_airspeed_scales_and_keeps_its_own_speed() {
        let a = Aircraft::aerosonde();
        for name in ["helix-wide", "tnl", "step"] {
            let base = Scenario::by_name(name, None, a).unwrap();
            let same = base.clone().at_airspeed(AIRSPEED).unwrap();
            assert_eq!(format!("{same:?}"), format!("{base:?}"));
            for t in [0.0, 1.234, 17.0, base.duration] {
                let (r, q) = (base.trajectory.reference(t), same.trajectory.reference(t));
                assert_eq!(format!("{r:?}"), format!("{q:?}"));
            }
            let k = 1.5;
            let fast = base.clone().at_airspeed(30.0).unwrap();
            assert_eq!(fast.airspeed, 30.0);
            assert!((fast.duration - k * base.duration).abs() < 1e-9);
            for t in [0.0, 3.0, 12.5, base.duration] {
                let r = base.trajectory.reference(t);
                let q = fast.trajectory.reference(k * t);
                for i in 0..3 {
                    assert!((q.position[i] - k * k * r.position[i]).abs() < 1e-9);
                    assert!((q.velocity[i] - k * r.velocity[i]).abs() < 1e-9);
                    assert!((q.acceleration[i] - r.acceleration[i]).abs() < 1e-12);
                }
            }
            match (base.start, fast.start) {
                (
                    Start::Trim { position: p, .. },
                    Start::Trim {
                        airspeed,
                        position: q,
                        ..
                    },
                ) => {
                    assert_eq!(airspeed, 30.0);
                    assert_eq!(q, p.map(|v| k * k * v));
                }
                (Start::State(x), Start::State(y)) => assert_eq!(y[3], k * x[3]),
                other => panic!("{other:?}"),
            }
        }
        let step = Scenario::step(a, PlantKind::Full)
            .unwrap()
            .at_airspeed(30.0)
            .unwrap();
        let change = step.step.unwrap();
        assert_eq!((change.time, change.delta), (7.5, [0.0, 22.5, -22.5]));
        assert!(Scenario::helix_wide(a).unwrap().at_airspeed(-1.0).is_err());
        // A take-off starts airborne, in the trim over its release point.
        let tnl = Scenario::tnl(a, PlantKind::Full).airborne();
        assert_eq!(
            tnl.start,
            Start::Trim {
                airspeed: AIRSPEED,
                position: [0.0, 0.0, -1.45],
                heading: 0.0
            }
        );
    }

    #[test]
    fn scenarios_by_name_and_initial_states() {
        let a = Aircraft::aerosonde();
        for name in Scenario::NAMES {
            let s = Scenario::by_name(name, None, a).unwrap();
            assert_eq!(s.dt, 0.001);
            assert!(s.trajectory.reference(0.0).is_finite());
        }
        assert!(Scenario::by_name("helix", Some(PlantKind::Full), a).is_err());
        assert!(Scenario::by_name("nope", None, a).is_err());
        let t = Scenario::tnl(a, PlantKind::Design).initial_state().unwrap();
        assert!((t[3] - 15.0 * 15f64.to_radians().cos()).abs() < 1e-12);
        assert!((t[5] + 15.0 * 15f64.to_radians().sin()).abs() < 1e-12);
        assert_eq!(Scenario::tnl(a, PlantKind::Full).duration, 84.5);
        // Wind keeps the trimmed airspeed.
        let s = Scenario::helix_wide(a).unwrap().with_wind([3.0, -2.0, 0.5]);
        let p = FullPlant::new(a).with_wind(s.wind_ned);
        assert!((p.air_data(&s.initial_state().unwrap()).0 - 20.0).abs() < 1e-12);
        // A CSV trajectory heading east starts heading east.
        let csv = "t,north,east,h\n0,0,0,50\n1,0,20,50\n2,0,40,50\n";
        let s = Scenario::from_trajectory("user", a, CsvTrajectory::parse(csv).unwrap()).unwrap();
        let x = s.initial_state().unwrap();
        assert!((x[8] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(x[2], -50.0);
    }
}
