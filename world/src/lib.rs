//! `fsmc-world`: the airframe and the world it flies in, the one vocabulary
//! that the language (`fsmc-dsl`, which checks a spec's plant block) and the
//! simulator (`fsmc-sim`, which flies it) share without knowing each other.
//!
//! * [`Airframe`], [`Aero`], [`Envelope`] — the parameters of a fixed-wing
//!   aircraft (docs/model.md §1, thesis Table 3.2), SI.
//! * [`coefficients`] — the one table of those parameters: the name a spec
//!   writes, its unit and meaning, the campaign's column name, and where it
//!   lives in an [`Airframe`].
//! * [`design`] — the design model's gains g(Va) (docs/model.md §2).
//! * [`trimmed`] — the trimmed lift curve (docs/model.md §3.4), the one
//!   formula the checker, the code generator and the simulator all use.
//! * [`environment`] — the plant rate, the tracking threshold, the Dryden
//!   presets and the bounds an environment's values must keep, shared by the
//!   checker of environment files and the simulator's validation.
//!
//! Data and closed-form relations only: the equations of motion stay the
//! simulator's, the control law the generator's.
pub mod airframe;
pub mod coefficients;
pub mod design;
pub mod environment;
pub mod trimmed;

pub use airframe::{Aero, Airframe, Envelope, Gammas, Stall};
pub use coefficients::{Coefficient, Slot, Unit, UnknownCoefficient, COEFFICIENTS};
pub use design::{DesignGains, Lateral};
pub use trimmed::{Trimmed, TrimmedCurve};
