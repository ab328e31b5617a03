//! `fsmc-runtime`: the small, `no_std`, allocation-free vocabulary shared by
//! controllers that fsmc generates, the fsmc interpreter and the simulators.
//!
//! * [`State`] — what the controller measures: the 12 plant states of
//!   `docs/model.md` §0 plus the air data (`Va`, `α`, `β`) of §3.0.
//! * [`Reference`] — what it must track: position, velocity and acceleration
//!   in NED, and the roll reference.
//! * [`Command`] — what it outputs: thrust and throttle, the three surface
//!   deflections, and the six sliding-surface values for logging.
//! * [`Actuator`], [`Limits`], [`Interval`] — the fixed-wing vocabulary the
//!   front end, the simulator and the CLI share (the airframe's parameters
//!   are `fsmc-world`'s: no generated code needs them).
//! * [`Controller`] — the one trait every controller implements, so a
//!   simulator can fly generated and interpreted controllers alike.
//! * [`math`] — the scalar kernels (over `libm`, never the platform libm) that
//!   generated code and the interpreter both call, so they agree bit for bit.
#![no_std]
#![forbid(unsafe_code)]

pub mod fuzzy;
pub mod math;
pub mod math32;
mod real;

pub use real::Real;

/// Index of each sliding-surface channel, in the order used by [`Command::surfaces`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Channel {
    /// North position.
    X = 0,
    /// East position.
    Y = 1,
    /// Down position (`pd`, NED).
    Z = 2,
    /// Roll angle φ.
    Roll = 3,
    /// Pitch angle θ.
    Pitch = 4,
    /// Yaw angle ψ.
    Yaw = 5,
}

impl Channel {
    /// All six channels in [`Command::surfaces`] order.
    pub const ALL: [Channel; 6] = [
        Channel::X,
        Channel::Y,
        Channel::Z,
        Channel::Roll,
        Channel::Pitch,
        Channel::Yaw,
    ];

    /// The name used in `.fsmc` specs (`surface x { … }`).
    pub const fn name(self) -> &'static str {
        match self {
            Channel::X => "x",
            Channel::Y => "y",
            Channel::Z => "z",
            Channel::Roll => "roll",
            Channel::Pitch => "pitch",
            Channel::Yaw => "yaw",
        }
    }

    /// True for the outer-loop position channels x, y, z (NED); false for
    /// the attitude channels roll, pitch, yaw.
    pub const fn is_position(self) -> bool {
        matches!(self, Channel::X | Channel::Y | Channel::Z)
    }

    /// Inverse of [`Channel::name`].
    pub fn from_name(name: &str) -> Option<Channel> {
        Channel::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// A closed interval `[min, max]` in SI units (default `[0, 0]`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Interval {
    pub min: f64,
    pub max: f64,
}

impl Interval {
    pub const fn new(min: f64, max: f64) -> Self {
        Interval { min, max }
    }
    pub fn contains(&self, x: f64) -> bool {
        self.min <= x && x <= self.max
    }
}

/// The four actuators a controller commands, in this order everywhere
/// (a spec's `limits { … }`, metrics, reports, plots).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Actuator {
    /// Thrust U1 [N].
    Thrust,
    /// Aileron δa [rad].
    Aileron,
    /// Elevator δe [rad].
    Elevator,
    /// Rudder δr [rad].
    Rudder,
}

impl Actuator {
    /// All four in [`Limits`] order.
    pub const ALL: [Actuator; 4] = [
        Actuator::Thrust,
        Actuator::Aileron,
        Actuator::Elevator,
        Actuator::Rudder,
    ];

    /// The name in specs (`limits { aileron ±0.92 rad }`), JSON and tables.
    pub const fn name(self) -> &'static str {
        match self {
            Actuator::Thrust => "thrust",
            Actuator::Aileron => "aileron",
            Actuator::Elevator => "elevator",
            Actuator::Rudder => "rudder",
        }
    }

    /// The [`Command`] field (`delta_a`), as in CSV columns and defect reports.
    pub const fn field(self) -> &'static str {
        match self {
            Actuator::Thrust => "thrust",
            Actuator::Aileron => "delta_a",
            Actuator::Elevator => "delta_e",
            Actuator::Rudder => "delta_r",
        }
    }

    /// SI unit of the command.
    pub const fn unit(self) -> &'static str {
        match self {
            Actuator::Thrust => "N",
            _ => "rad",
        }
    }

    /// This actuator's value in a command.
    pub const fn of(self, c: &Command) -> f64 {
        match self {
            Actuator::Thrust => c.thrust,
            Actuator::Aileron => c.delta_a,
            Actuator::Elevator => c.delta_e,
            Actuator::Rudder => c.delta_r,
        }
    }
}

/// Actuator limits (thesis Table 4.2 in the shipped specs), one interval per
/// [`Actuator`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Thrust U1 [N].
    pub thrust: Interval,
    /// Aileron δa [rad].
    pub aileron: Interval,
    /// Elevator δe [rad].
    pub elevator: Interval,
    /// Rudder δr [rad].
    pub rudder: Interval,
}

impl Limits {
    /// Table 4.2: 0 ≤ U1 ≤ 270 N, |δa|, |δe|, |δr| ≤ 0.92 rad.
    pub const fn thesis() -> Limits {
        Limits {
            thrust: Interval::new(0.0, 270.0),
            aileron: Interval::new(-0.92, 0.92),
            elevator: Interval::new(-0.92, 0.92),
            rudder: Interval::new(-0.92, 0.92),
        }
    }

    /// The limits of one actuator.
    pub const fn of(&self, a: Actuator) -> Interval {
        match a {
            Actuator::Thrust => self.thrust,
            Actuator::Aileron => self.aileron,
            Actuator::Elevator => self.elevator,
            Actuator::Rudder => self.rudder,
        }
    }
}

/// Measured aircraft state: the 12 states of `docs/model.md` §0 and the air data
/// of §3.0. SI units, angles in radians.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State<F = f64> {
    /// North position [m].
    pub pn: F,
    /// East position [m].
    pub pe: F,
    /// Down position [m] (altitude is `-pd`).
    pub pd: F,
    /// Body-x ground velocity [m/s].
    pub u: F,
    /// Body-y ground velocity [m/s].
    pub v: F,
    /// Body-z ground velocity [m/s].
    pub w: F,
    /// Roll φ [rad].
    pub phi: F,
    /// Pitch θ [rad].
    pub theta: F,
    /// Yaw ψ [rad].
    pub psi: F,
    /// Body roll rate [rad/s].
    pub p: F,
    /// Body pitch rate [rad/s].
    pub q: F,
    /// Body yaw rate [rad/s].
    pub r: F,
    /// Airspeed `Va` [m/s] (pitot-static). Wind included on the full plant.
    pub va: F,
    /// Angle of attack α [rad] (vane).
    pub alpha: F,
    /// Sideslip β [rad] (vane).
    pub beta: F,
}

impl<F: Real> State<F> {
    /// The 12 plant states in `docs/model.md` order `pn pe pd u v w φ θ ψ p q r`.
    pub const fn to_array(&self) -> [F; 12] {
        [
            self.pn, self.pe, self.pd, self.u, self.v, self.w, self.phi, self.theta, self.psi,
            self.p, self.q, self.r,
        ]
    }

    /// Builds a state from the 12 plant states and the air data.
    pub const fn from_array(x: [F; 12], va: F, alpha: F, beta: F) -> State<F> {
        State {
            pn: x[0],
            pe: x[1],
            pd: x[2],
            u: x[3],
            v: x[4],
            w: x[5],
            phi: x[6],
            theta: x[7],
            psi: x[8],
            p: x[9],
            q: x[10],
            r: x[11],
            va,
            alpha,
            beta,
        }
    }

    /// True when every field is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
            && self.va.is_finite()
            && self.alpha.is_finite()
            && self.beta.is_finite()
    }
}

/// What the controller tracks at one instant: NED position, velocity and
/// acceleration (the trajectory's analytic derivatives) and the roll reference
/// used by `roll_reference zero`-style allocations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reference<F = f64> {
    /// Desired position `[north, east, down]` [m].
    pub position: [F; 3],
    /// Desired velocity `[north, east, down]` [m/s].
    pub velocity: [F; 3],
    /// Desired acceleration `[north, east, down]` [m/s²].
    pub acceleration: [F; 3],
    /// Desired roll φ_d [rad] (thesis: 0).
    pub roll: F,
}

impl<F: Real> Reference<F> {
    /// True when every field is finite.
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(&self.velocity)
            .chain(&self.acceleration)
            .all(|v| v.is_finite())
            && self.roll.is_finite()
    }
}

/// One actuator command, already saturated to the spec's limits.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command<F = f64> {
    /// Thrust `U1` [N] (consumed by the design plant).
    pub thrust: F,
    /// Aileron δa [rad].
    pub delta_a: F,
    /// Elevator δe [rad].
    pub delta_e: F,
    /// Rudder δr [rad].
    pub delta_r: F,
    /// Throttle δt ∈ [0, 1] (consumed by the full plant), from thrust by the
    /// inverse propeller law (`docs/model.md` §3.6).
    pub delta_t: F,
    /// Sliding-surface values `s` in [`Channel`] order, for logging.
    pub surfaces: [F; 6],
    /// Attitude reference `[φ_d, θ_d, ψ_d]` [rad] the inner loop tracked this
    /// step (after the reference filter), for logging and plots.
    pub attitude_reference: [F; 3],
    /// True when this step's input was not usable (non-finite or absurd) and
    /// the controller held its last good command instead.
    pub held: bool,
}

/// A trajectory-tracking controller: measured state and reference in,
/// saturated actuator command out. Implementations must not allocate, and
/// must return finite commands within their limits for every input.
///
/// `F` is the float type it computes in (`f64`, or `f32` for a controller
/// generated with `precision f32`: `docs/precision.md`); [`Widened`] flies
/// an f32 controller where an f64 one is expected.
pub trait Controller<F = f64> {
    /// One control step of length `dt` [s].
    fn step(&mut self, state: &State<F>, reference: &Reference<F>, dt: F) -> Command<F>;
    /// Forget all memory (filters, previous command), as after `new()`.
    fn reset(&mut self);
}

impl<F, C: Controller<F> + ?Sized> Controller<F> for &mut C {
    fn step(&mut self, state: &State<F>, reference: &Reference<F>, dt: F) -> Command<F> {
        (**self).step(state, reference, dt)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

/// A controller that holds one command: open-loop flights (a trim held,
/// the baseline of a doublet) and the cost of a flight loop by itself.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HoldCommand<F = f64>(pub Command<F>);

impl<F: Copy> Controller<F> for HoldCommand<F> {
    fn step(&mut self, _: &State<F>, _: &Reference<F>, _: F) -> Command<F> {
        self.0
    }
    fn reset(&mut self) {}
}

/// Each field of `F` as a `G`: rounded to nearest when narrowing (f64 →
/// f32), exact when widening.
#[inline]
fn cast<F: Real, G: Real>(x: F) -> G {
    G::from_f64(x.to_f64())
}

impl<F: Real> State<F> {
    /// The state in another precision ([`cast`]: f64 → f32 rounds each
    /// field to nearest once, f32 → f64 is exact).
    pub fn cast<G: Real>(&self) -> State<G> {
        let x = self.to_array().map(cast);
        State::from_array(x, cast(self.va), cast(self.alpha), cast(self.beta))
    }
}

impl<F: Real> Reference<F> {
    /// The reference in another precision (as [`State::cast`]).
    pub fn cast<G: Real>(&self) -> Reference<G> {
        Reference {
            position: self.position.map(cast),
            velocity: self.velocity.map(cast),
            acceleration: self.acceleration.map(cast),
            roll: cast(self.roll),
        }
    }
}

impl<F: Real> Command<F> {
    /// The command in another precision (as [`State::cast`]).
    pub fn cast<G: Real>(&self) -> Command<G> {
        Command {
            thrust: cast(self.thrust),
            delta_a: cast(self.delta_a),
            delta_e: cast(self.delta_e),
            delta_r: cast(self.delta_r),
            delta_t: cast(self.delta_t),
            surfaces: self.surfaces.map(cast),
            attitude_reference: self.attitude_reference.map(cast),
            held: self.held,
        }
    }
}

/// An f32 controller flown where an f64 one is expected (the simulator,
/// the campaign): each step rounds the f64 state, reference and `dt` to
/// f32 once, to nearest — what an autopilot's f32 sensor interface hands
/// over — runs the f32 step, and widens its command exactly. So the f64
/// side sees precisely the f32 controller's outputs (`docs/precision.md`).
#[derive(Clone, Debug, Default)]
pub struct Widened<C>(pub C);

impl<C: Controller<f32>> Controller for Widened<C> {
    fn step(&mut self, state: &State, reference: &Reference, dt: f64) -> Command {
        self.0
            .step(&state.cast(), &reference.cast(), dt as f32)
            .cast()
    }
    fn reset(&mut self) {
        self.0.reset()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each actuator reads its own command field and its own limit, and the
    /// names are the spec's (`limits { aileron … }`) and the command's
    /// (`delta_a`, as in CSV columns and defect reports).
    #[test]
    fn actuators_read_their_own_field_and_limit() {
        let c = Command {
            thrust: 1.0,
            delta_a: 2.0,
            delta_e: 3.0,
            delta_r: 4.0,
            ..Command::default()
        };
        let l = Limits {
            thrust: Interval::new(0.0, 10.0),
            aileron: Interval::new(-1.0, 1.0),
            elevator: Interval::new(-2.0, 2.0),
            rudder: Interval::new(-3.0, 3.0),
        };
        assert_eq!(Actuator::ALL.map(|a| a.of(&c)), [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(Actuator::ALL.map(|a| l.of(a).max), [10.0, 1.0, 2.0, 3.0]);
        assert_eq!(
            Actuator::ALL.map(Actuator::name),
            ["thrust", "aileron", "elevator", "rudder"]
        );
        assert_eq!(
            Actuator::ALL.map(Actuator::field),
            ["thrust", "delta_a", "delta_e", "delta_r"]
        );
        assert_eq!(
            Actuator::ALL.map(Actuator::unit),
            ["N", "rad", "rad", "rad"]
        );
        assert!(
            Limits::thesis().rudder.contains(-0.92) && !Limits::thesis().thrust.contains(-1e-9)
        );
        assert_eq!(
            Channel::ALL.map(Channel::is_position),
            [true, true, true, false, false, false]
        );
    }
}
