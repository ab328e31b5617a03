//! The plant seam: what the flight loop ([`crate::env::fly_in`]) needs from
//! a plant, so that it flies any plant that implements [`Plant`] — the two
//! built-in ones here ([`FullPlant`], [`DesignPlant`]) and, later, an
//! external one (a JSBSim aircraft) that keeps its state elsewhere.
//!
//! A [`Plant`] owns its state: the loop starts it ([`Start`]: a state, or
//! the plant's own wings-level trim at an airspeed), reads back the true
//! state and air data ([`Plant::truth`]), steps it with the actuator
//! positions, the body gust and the scenario's disturbance force, and asks
//! it whether it diverged. Its state vector ([`Plant::state`]) is its own
//! layout, recorded as is; every layout keeps the NED position in `[0..3]`
//! and the Euler angles in `[6..9]`.
use fsmc_runtime::{Command, Reference, State};
use nalgebra::Vector3;

use crate::design::{euler_rates, DesignInputs, DesignPlant};
use crate::env::outcome::DivergeReason;
use crate::env::{Dryden, PlantFactors};
use crate::plant::{rotation, Aircraft, FullPlant, Inputs, TrimError};

use crate::scenario::{PlantKind, MAX_POSITION_ERROR, MAX_SPEED, MIN_ALTITUDE};

/// How a flight starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// This state, in the full plant's layout `[pn pe pd u v w φ θ ψ p q r]`
    /// (NED position, body velocity over the ground, Euler angles, body
    /// rates), whatever the wind.
    State([f64; 12]),
    /// The plant's wings-level trim at `airspeed` [m/s], placed at
    /// `position` (NED) heading `heading` [rad]; in wind it keeps its
    /// air-relative velocity (its ground velocity gains the wind).
    Trim {
        airspeed: f64,
        position: [f64; 3],
        heading: f64,
    },
}

/// Why a plant could not be started.
#[derive(Clone, Debug, PartialEq)]
pub enum StartError {
    /// Its trim at the start's airspeed failed.
    Trim(TrimError),
    /// It has no trim at all (the design plant has no aerodynamics).
    NoTrim { plant: &'static str },
    /// An external plant refused the start, in its own words (e.g. JSBSim's
    /// trim failure, docs/jsbsim.md).
    Refused(String),
}

impl std::fmt::Display for StartError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StartError::Trim(e) => e.fmt(f),
            StartError::NoTrim { plant } => write!(
                f,
                "the {plant} plant has no trim (no aerodynamics, docs/model.md §2)"
            ),
            StartError::Refused(why) => f.write_str(why),
        }
    }
}

impl std::error::Error for StartError {}

impl From<TrimError> for StartError {
    fn from(e: TrimError) -> Self {
        StartError::Trim(e)
    }
}

/// What the environment's plant perturbation can change in a plant. A
/// plant that cannot change a quantity reports it here, and a flight on it
/// reports that part of the perturbation as not applied.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Perturbable {
    pub aero: bool,
    pub mass: bool,
    pub inertia: bool,
}

impl Perturbable {
    /// Everything (a plant built from the drawn [`Aircraft`]).
    pub const ALL: Perturbable = Perturbable {
        aero: true,
        mass: true,
        inertia: true,
    };
}

/// Which command moves the plant along its path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Propulsion {
    /// The throttle δt ∈ [0, 1] through a propeller model (the full plant).
    Throttle,
    /// The thrust U1 [N] directly (the design plant).
    Thrust,
}

/// What a plant is, as the flight loop needs to know it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Profile {
    /// Which built-in plant it is (or stands for), for the flight's record.
    pub kind: PlantKind,
    /// Which command it consumes besides the three surfaces.
    pub propulsion: Propulsion,
    /// True when wind, turbulence and gusts act on it (and it has a ground).
    pub air: bool,
    /// What the plant perturbation can change in it.
    pub perturbable: Perturbable,
}

/// A plant the flight loop can fly.
pub trait Plant {
    /// What it is (kind, propulsion, air, what can be perturbed).
    fn profile(&self) -> Profile;
    /// Puts it at `start` in the steady wind `wind_ned` [m/s] (NED), the
    /// wind it then flies in. Errors: a trim start it cannot trim at.
    fn start(&mut self, start: &Start, wind_ned: [f64; 3]) -> Result<(), StartError>;
    /// Its state vector (its own layout; see the module docs).
    fn state(&self) -> [f64; 12];
    /// The true state and air data: what perfect sensors measure.
    fn truth(&self) -> State;
    /// Its velocity over the ground, NED [m/s].
    fn ned_velocity(&self) -> [f64; 3];
    /// Its NED position [m].
    fn position(&self) -> [f64; 3] {
        let x = self.state();
        [x[0], x[1], x[2]]
    }
    /// Sets the body gust [m/s] held over the coming step; the air data of
    /// [`Plant::truth`] see it. A plant without air ignores it.
    fn set_gust(&mut self, gust_body: [f64; 3]);
    /// One plant step of `dt` [s] with the actuator `position`s and the
    /// extra NED force [N] held over it.
    fn step(&mut self, position: &Command, force_ned: [f64; 3], dt: f64);
    /// True when it takes the coming steps' inputs ahead ([`Plant::ahead`]).
    fn looks_ahead(&self) -> bool {
        false
    }
    /// The inputs of the coming steps, from the one about to be stepped to
    /// the last before the controller's next run: each step's actuator
    /// positions and body gust. The flight loop knows them when the
    /// controller has just run (its command is held until the next run; the
    /// actuators and the air depend on nothing else) and then steps with
    /// exactly these. A plant whose every step is a round trip (JSBSim's
    /// bridge) can take them at once; the default ignores them.
    fn ahead(&mut self, _inputs: &[(Command, [f64; 3])]) {}
    /// Takes the environment's turbulence into the plant's own model
    /// (seeded `seed`) for the coming flight; true when it did, and the loop
    /// then adds no Dryden gust of its own (docs/jsbsim.md). The
    /// default, false: the plant only sees [`Plant::set_gust`].
    fn own_turbulence(&mut self, _dryden: &Dryden, _airspeed: f64, _seed: u64) -> bool {
        false
    }
    /// Applies a drawn plant perturbation for the coming flight, as far as
    /// [`Profile::perturbable`] says it can. The default does nothing: a
    /// built-in plant is built from the drawn aircraft itself.
    fn perturb(&mut self, _factors: &PlantFactors) {}
    /// Why its state is beyond saving against `reference`, if it is.
    fn divergence(&self, reference: &Reference) -> Option<DivergeReason> {
        kinematic_divergence(&self.state(), self.position(), reference)
    }
}

/// The checks every plant shares, in order: a non-finite state, a position
/// error over [`MAX_POSITION_ERROR`], an altitude under [`MIN_ALTITUDE`], a
/// speed (`|x[3..6]|`, body or NED velocity) over [`MAX_SPEED`].
pub fn kinematic_divergence(
    x: &[f64; 12],
    position: [f64; 3],
    r: &Reference,
) -> Option<DivergeReason> {
    if !x.iter().all(|v| v.is_finite()) {
        return Some(DivergeReason::NonFiniteState);
    }
    let p = &r.position;
    let e = ((position[0] - p[0]).powi(2)
        + (position[1] - p[1]).powi(2)
        + (position[2] - p[2]).powi(2))
    .sqrt();
    if e > MAX_POSITION_ERROR {
        return Some(DivergeReason::PositionError(e));
    }
    if -position[2] < MIN_ALTITUDE {
        return Some(DivergeReason::FarBelowGround(-position[2]));
    }
    let speed = (x[3] * x[3] + x[4] * x[4] + x[5] * x[5]).sqrt();
    if speed > MAX_SPEED {
        return Some(DivergeReason::Speed(speed));
    }
    None
}

/// A wings-level state at the origin heading north (a trim's), placed at
/// `position` (NED) heading `heading`; in the wind `wind_ned` it keeps its
/// air-relative velocity (its ground velocity gains the wind).
pub fn placed(state: [f64; 12], position: [f64; 3], heading: f64, wind_ned: [f64; 3]) -> [f64; 12] {
    let mut x = state;
    x[0..3].copy_from_slice(&position);
    x[8] = heading;
    if wind_ned != [0.0; 3] {
        let dw = rotation(x[6], x[7], x[8]).tr_mul(&Vector3::from(wind_ned));
        x[3] += dw.x;
        x[4] += dw.y;
        x[5] += dw.z;
    }
    x
}

/// A built-in plant in flight: its parameters and its state.
#[derive(Clone, Copy, Debug)]
pub struct InFlight<P> {
    pub plant: P,
    pub x: [f64; 12],
}

impl PlantKind {
    /// The built-in plant of this kind for `aircraft`, at rest at the origin.
    pub fn plant(self, aircraft: &Aircraft) -> Box<dyn Plant> {
        match self {
            PlantKind::Full => Box::new(InFlight {
                plant: FullPlant::new(*aircraft),
                x: [0.0; 12],
            }),
            PlantKind::Design => Box::new(InFlight {
                plant: DesignPlant::new(aircraft),
                x: [0.0; 12],
            }),
        }
    }
}

/// Body-rate magnitude beyond which a full-plant flight is abandoned [rad/s].
pub const MAX_BODY_RATE: f64 = 100.0;

impl Plant for InFlight<FullPlant> {
    fn profile(&self) -> Profile {
        Profile {
            kind: PlantKind::Full,
            propulsion: Propulsion::Throttle,
            air: true,
            perturbable: Perturbable::ALL,
        }
    }

    fn start(&mut self, start: &Start, wind_ned: [f64; 3]) -> Result<(), StartError> {
        self.plant.wind_ned = wind_ned;
        self.x = match *start {
            Start::State(x) => x,
            Start::Trim {
                airspeed,
                position,
                heading,
            } => placed(
                self.plant.trim(airspeed)?.state,
                position,
                heading,
                wind_ned,
            ),
        };
        Ok(())
    }

    fn state(&self) -> [f64; 12] {
        self.x
    }

    fn truth(&self) -> State {
        self.plant.measure(&self.x)
    }

    fn ned_velocity(&self) -> [f64; 3] {
        let x = &self.x;
        let v = rotation(x[6], x[7], x[8]) * Vector3::new(x[3], x[4], x[5]);
        [v.x, v.y, v.z]
    }

    fn set_gust(&mut self, gust_body: [f64; 3]) {
        self.plant.gust_body = gust_body;
    }

    fn step(&mut self, position: &Command, force_ned: [f64; 3], dt: f64) {
        let u = Inputs {
            delta_e: position.delta_e,
            delta_a: position.delta_a,
            delta_r: position.delta_r,
            delta_t: position.delta_t,
        };
        self.x = self.plant.step(&self.x, &u, &force_ned, dt);
    }

    fn divergence(&self, reference: &Reference) -> Option<DivergeReason> {
        kinematic_divergence(&self.x, self.position(), reference).or_else(|| {
            self.x[9..]
                .iter()
                .any(|w| w.abs() > MAX_BODY_RATE)
                .then_some(DivergeReason::BodyRate)
        })
    }
}

impl Plant for InFlight<DesignPlant> {
    /// No air (docs/model.md §2, d = 0), thrust directly.
    fn profile(&self) -> Profile {
        Profile {
            kind: PlantKind::Design,
            propulsion: Propulsion::Thrust,
            air: false,
            perturbable: Perturbable::ALL,
        }
    }

    /// A state start in its layout `[pn pe pd vn ve vd φ θ ψ φ' θ' ψ']`
    /// (velocity rotated to NED, body rates to Euler rates). It has no
    /// aerodynamics, hence no trim.
    fn start(&mut self, start: &Start, _wind_ned: [f64; 3]) -> Result<(), StartError> {
        let Start::State(x) = *start else {
            return Err(StartError::NoTrim { plant: "design" });
        };
        let (phi, theta, psi) = (x[6], x[7], x[8]);
        let v = rotation(phi, theta, psi) * Vector3::new(x[3], x[4], x[5]);
        let [dphi, dtheta, dpsi] = if x[9..] == [0.0; 3] {
            [0.0; 3]
        } else {
            euler_rates(phi, theta, x[9], x[10], x[11])
        };
        self.x = [
            x[0], x[1], x[2], v.x, v.y, v.z, phi, theta, psi, dphi, dtheta, dpsi,
        ];
        Ok(())
    }

    fn state(&self) -> [f64; 12] {
        self.x
    }

    fn truth(&self) -> State {
        self.plant.measure(&self.x)
    }

    fn ned_velocity(&self) -> [f64; 3] {
        [self.x[3], self.x[4], self.x[5]]
    }

    fn set_gust(&mut self, _gust_body: [f64; 3]) {}

    fn step(&mut self, position: &Command, force_ned: [f64; 3], dt: f64) {
        let u = DesignInputs {
            thrust: position.thrust,
            delta_a: position.delta_a,
            delta_e: position.delta_e,
            delta_r: position.delta_r,
        };
        self.x = self.plant.step(&self.x, &u, &force_ned, dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::body_rates;

    /// A body-rate start on the design plant becomes the Euler rates whose
    /// body rates it is.
    #[test]
    fn design_start_converts_body_rates_and_velocity() {
        let mut p = PlantKind::Design.plant(&Aircraft::aerosonde());
        let x = [
            1.0, 2.0, -3.0, 15.0, 0.5, -1.0, 0.2, 0.3, -0.4, 0.1, -0.2, 0.3,
        ];
        p.start(&Start::State(x), [0.0; 3]).unwrap();
        let y = p.state();
        let [bp, bq, br] = body_rates(y[6], y[7], y[9], y[10], y[11]);
        for (a, b) in [(bp, 0.1), (bq, -0.2), (br, 0.3)] {
            assert!((a - b).abs() < 1e-15, "{a} vs {b}");
        }
        let speed = |v: &[f64]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        assert!((speed(&y[3..6]) - speed(&x[3..6])).abs() < 1e-12);
        let trim = Start::Trim {
            airspeed: 20.0,
            position: [0.0; 3],
            heading: 0.0,
        };
        assert_eq!(
            p.start(&trim, [0.0; 3]),
            Err(StartError::NoTrim { plant: "design" })
        );
    }

    /// The full plant's trim start keeps its airspeed in wind.
    #[test]
    fn full_trim_start_keeps_airspeed_in_wind() {
        let mut p = PlantKind::Full.plant(&Aircraft::aerosonde());
        let trim = Start::Trim {
            airspeed: 20.0,
            position: [0.0, 0.0, -100.0],
            heading: 0.5,
        };
        p.start(&trim, [3.0, -2.0, 0.5]).unwrap();
        assert!((p.truth().va - 20.0).abs() < 1e-12);
        assert_eq!(p.position(), [0.0, 0.0, -100.0]);
    }
}
