//! `fsmc-sim`: reference plants, RK4, trajectories, disturbances, metrics and
//! the closed-loop runner.
//!
//! The plants here are the project's yardstick: they depend only on
//! `fsmc-runtime` (for the controller's `State`/`Reference`/`Command`) and
//! `fsmc-world` (the airframe's parameters and its trimmed lift curve, plain
//! data the language shares), and share no code with the controller or the
//! language.
pub mod csv;
pub mod design;
pub mod disturbance;
pub mod env;
pub mod feasibility;
pub mod flight_plant;
pub mod fmt;
pub mod jsbsim;
pub mod metrics;
pub mod plant;
pub mod python;
pub mod replay;
pub mod rk4;
pub mod scenario;
pub mod stall;
pub mod trajectory;

/// The airframe's vocabulary, for the simulator's users.
pub use fsmc_world as world;

pub use design::{DesignGains, DesignPlant};
pub use disturbance::Disturbance;
pub use env::{fly_in, Draw, Environment, FlightSummary, Outcome};
pub use flight_plant::{Plant, Start};
pub use metrics::Metrics;
pub use plant::{Aircraft, FullPlant, Gammas, Inputs, Trim};
pub use scenario::{fly, Flight, PlantKind, Scenario};
pub use trajectory::Trajectory;
