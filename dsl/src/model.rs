//! The checked model: what a valid `.fsmc` spec means, every number in SI
//! (angles in radians). This is the contract between the language front end
//! (`fsmc-dsl`) and its consumers (`fsmc-codegen`, the CLI).
//!
//! A `Model` is only ever built by the checker, so its invariants hold:
//! positive mass/inertia/geometry, `Jx Jz > Jxz²`, an airspeed envelope that
//! excludes 0, `slope > 0`, `g·k > 0` over the envelope, rule bases that are
//! complete, ordered, gap-free and sector-bounded, limits with `min < max`.

use fsmc_runtime::Channel;

/// The fixed-wing vocabulary is the runtime's and the airframe's
/// (`fsmc-world`): the simulator and the CLI use the same types.
pub use fsmc_runtime::{Actuator, Interval, Limits};
pub use fsmc_world::{Aero, Airframe, Envelope};

/// Where the model came from, for the `@generated` header.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SourceInfo {
    /// Path of the spec as given by the user (not canonicalised).
    pub path: String,
    /// Every file read to build the model (the spec and its plant files).
    pub files: Vec<String>,
    /// Hex SHA-256 of the concatenated contents of `files`, in order.
    pub hash: String,
}

/// A checked controller spec.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The controller's name (`controller AerosondeFsmc { … }`), a Rust type name.
    pub name: String,
    pub source: SourceInfo,
    pub plant: Plant,
    pub limits: Limits,
    /// Every rule base declared in the spec, in declaration order.
    pub rule_bases: Vec<RuleBase>,
    /// The six surfaces, indexed by `Channel as usize` (x, y, z, roll, pitch, yaw).
    pub surfaces: [Surface; 6],
    pub options: Options,
    /// Actuator rate limits the controller respects (`rate_limits { … }`).
    pub rate_limits: RateLimits,
}

impl Model {
    pub fn surface(&self, channel: Channel) -> &Surface {
        &self.surfaces[channel as usize]
    }
}

/// A checked plant block: a named airframe (thesis Table 3.2, SI) and the
/// flight envelope the controller is designed for. Reads as its
/// [`Airframe`] (`plant.mass`, `plant.aero`), the struct the simulator flies.
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    /// Name of the plant block (`plant fixed_wing { … }`).
    pub name: String,
    pub airframe: Airframe,
    pub envelope: Envelope,
}

impl std::ops::Deref for Plant {
    type Target = Airframe;
    fn deref(&self) -> &Airframe {
        &self.airframe
    }
}

impl std::ops::DerefMut for Plant {
    fn deref_mut(&mut self) -> &mut Airframe {
        &mut self.airframe
    }
}

/// How fast each actuator may be commanded to move (`rate_limits { … }`):
/// the controller never asks for more than `rate · dt` per step
/// (docs/model.md §3.6). `None` = no limit.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RateLimits {
    /// Thrust U1 [N/s].
    pub thrust: Option<f64>,
    /// Aileron δa [rad/s].
    pub aileron: Option<f64>,
    /// Elevator δe [rad/s].
    pub elevator: Option<f64>,
    /// Rudder δr [rad/s].
    pub rudder: Option<f64>,
}

impl RateLimits {
    /// δa, δe, δr.
    pub fn surfaces(&self) -> [Option<f64>; 3] {
        [self.aileron, self.elevator, self.rudder]
    }
    pub fn any(&self) -> bool {
        self.thrust.is_some() || self.surfaces().iter().any(Option::is_some)
    }
}

/// One sliding surface `s = ė + c·e (+ c_i ∫e)` and its reaching law
/// `u = u_eq − k·σ(s)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    pub channel: Channel,
    /// Surface slope c > 0 [1/s].
    pub slope: f64,
    /// Switching gain k (N for positions, rad for angles); sign fixed by `g·k > 0`.
    pub gain: f64,
    pub law: SwitchingLaw,
    /// Integral action `c_i ∫e` in the surface (docs/model.md §3.1), if any.
    pub integral: Option<Integral>,
    /// Low-pass corner ω [rad/s] of the surface's inputs e and ė
    /// (docs/model.md §3.1); `None` = the measurements as they come.
    pub input_filter: Option<f64>,
}

/// The integral term of a surface `s = ė + c e + c_i I`, `İ = e`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Integral {
    /// c_i > 0 [1/s²].
    pub gain: f64,
    /// Bound on the integral's share of s: `|c_i I| ≤ limit` (m/s for
    /// positions, rad/s for angles).
    pub limit: f64,
}

/// The switching function σ of docs/model.md §3.1.
#[derive(Clone, Debug, PartialEq)]
pub enum SwitchingLaw {
    /// σ = sign(s).
    Sign,
    /// σ = sat(s / width), boundary layer `width` > 0.
    Sat { width: f64 },
    /// σ = tanh(s / eps), eps > 0.
    Tanh { eps: f64 },
    /// σ = F(s / scale), F the fuzzy system of `rule_base` (§3.7); with a
    /// two-input rule base σ = F(s / scale, ṡ_f / rate.scale).
    Fuzzy {
        rule_base: Box<RuleBase>,
        scale: f64,
        /// The ṡ input of a two-input rule base; `None` with one input.
        rate: Option<FuzzyRate>,
    },
}

/// How a two-input rule base reads ṡ (docs/fuzzy.md, docs/model.md §3.7):
/// `ṡ_f`, a first-order low-pass of the difference of s over each step,
/// scaled so that `scale` maps to 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyRate {
    /// The ṡ that maps to 1 (m/s² or rad/s², `rate_scale`).
    pub scale: f64,
    /// Corner ω of the low-pass [rad/s] (`rate_filter`, default
    /// [`FuzzyRate::DEFAULT_FILTER`]).
    pub filter: f64,
}

impl FuzzyRate {
    /// The default `rate_filter` [rad/s] (docs/fuzzy.md, "Driving a surface").
    pub const DEFAULT_FILTER: f64 = 40.0;
}

/// A fuzzy rule base with one input (thesis Table 4.1) or two (the surface
/// and its rate, docs/fuzzy.md), and one output.
#[derive(Clone, Debug, PartialEq)]
pub struct RuleBase {
    pub name: String,
    pub input: Universe,
    /// The second input of a two-input rule base (the rate ṡ of the
    /// surface); `None` with one input.
    pub rate: Option<Universe>,
    pub output: Universe,
    /// Consequents, row-major over the inputs' terms: `rules[i * m + j]` is
    /// the index into `output.terms` of the rule for input term i and rate
    /// term j (`m` = [`RuleBase::columns`], 1 with one input). Complete:
    /// exactly one rule per cell.
    pub rules: Vec<usize>,
    /// How a two-input rule's two conditions combine (unused with one input).
    pub and: Conjunction,
    pub defuzzifier: Defuzzifier,
}

impl RuleBase {
    /// Rate terms per row of [`RuleBase::rules`]: 1 with one input.
    pub fn columns(&self) -> usize {
        self.rate.as_ref().map_or(1, |u| u.terms.len())
    }

    /// The consequent (index into `output.terms`) of input term `i` and rate term `j`.
    pub fn rule(&self, i: usize, j: usize) -> usize {
        self.rules[i * self.columns() + j]
    }
}

/// The fuzzy AND of a two-input rule's conditions (`and min|product`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Conjunction {
    /// `min(μ, ν)`: MATLAB's and fuzzylite's default.
    #[default]
    Min,
    /// `μ · ν`.
    Product,
}

/// A linguistic variable: its universe and its triangular terms, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Universe {
    /// Variable name (`input s in -1 .. 1 { … }`).
    pub name: String,
    pub range: Interval,
    /// Terms with non-decreasing peaks; together they cover `range` without gaps.
    pub terms: Vec<Term>,
}

/// A triangular membership function `tri(a, b, c)`, `a ≤ b ≤ c`, peak at b.
#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    pub name: String,
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Defuzzifier {
    /// Wang's centre-average: `Σ c_i μ_i / Σ μ_i` over rule output peaks.
    CenterOfAverage,
    /// Exact centroid of the max of the clipped output triangles (eq. 4.51).
    Centroid,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    pub allocation: Allocation,
    pub compensate: Compensation,
    pub reference_derivatives: ReferenceDerivatives,
    pub roll_reference: RollReference,
    pub flight_path: FlightPath,
    /// Low-pass corner ω [rad/s] of the allocation's outputs (thrust and raw
    /// attitude references), docs/model.md §3.5; `None` = unfiltered.
    pub allocation_filter: Option<f64>,
    /// Low-pass corner ω [rad/s] of the measured airspeed before the
    /// controller uses it (docs/model.md §3.0); `None` = as measured.
    pub airspeed_filter: Option<f64>,
    /// Envelope protection of the lift allocation (docs/model.md §3.4):
    /// the gain k_α [1] of the measured α beyond the α envelope, fed back
    /// into the attitude demand, and the thrust that buys back airspeed;
    /// `None` = off.
    pub alpha_protection: Option<f64>,
    /// Its lead τ [s]: the protected α is `α + τ q`; `None` = no lead.
    pub alpha_protection_lead: Option<f64>,
}

/// Which velocity the lift allocation splits the force demand along
/// (docs/model.md §3.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FlightPath {
    /// The ground velocity `R (u, v, w)`: in wind the body points along the
    /// ground track and flies with sideslip.
    #[default]
    Ground,
    /// The air-relative velocity `R Va (cα cβ, sβ, sα cβ)` from the measured
    /// air data: in a crosswind the aircraft crabs.
    Air,
}

/// How the outer loop's force demand becomes thrust and attitude references.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Allocation {
    /// docs/model.md §3.3: thrust vectoring, lift treated as a disturbance.
    Thesis,
    /// docs/model.md §3.4: lift-based coordinated turns (sets φ_d too).
    Lift,
}

/// Model-based disturbance compensation d̂ (docs/model.md §3.2, §3.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Compensation {
    /// d̂x, d̂y, d̂z from the aerodynamic force in NED (ignored by `allocation lift`).
    pub position: bool,
    /// d̂φ, d̂θ, d̂ψ from eqs. 4.2, 4.3, 4.6 (corrected).
    pub attitude: bool,
}

/// How the inner loop gets the rates and accelerations of φ_d, θ_d, ψ_d.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ReferenceDerivatives {
    /// Raw references, zero derivatives.
    Zero,
    /// Critically damped second-order filters with natural frequencies
    /// `omega` [rad/s] for φ_d, θ_d, ψ_d (`filter(omega 15 rad/s, yaw 3 rad/s)`).
    Filter { omega: [f64; 3] },
}

/// Where φ_d comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RollReference {
    /// φ_d = 0 (the thesis).
    Zero,
    /// φ_d = `Reference::roll` supplied with the trajectory.
    Trajectory,
    /// φ_d from the lift direction (only with `allocation lift`, docs/model.md §3.4).
    CoordinatedTurn,
}
