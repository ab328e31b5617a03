//! Example firmware: the thesis FSMC as generated code, `no_std`, no
//! allocator, depending only on `fsmc-runtime` (and through it `libm`).
//!
//! The controller is `generated/aerosonde_fsmc.rs`, checked in and kept fresh
//! by `tests/codegen_fresh.rs`, included verbatim (a build without the
//! proc-macro toolchain; `fsmc_macros::controller!` would do the same).
//! Cross-build: `examples/firmware/build-thumb.sh`.
#![no_std]
#![forbid(unsafe_code)]

pub use fsmc_runtime::{Command, Reference, State};

include!("../../../generated/aerosonde_fsmc.rs");

/// One control step of the flight computer's loop.
pub fn control_step(
    controller: &mut AerosondeFsmc,
    state: &State,
    reference: &Reference,
    dt: f64,
) -> Command {
    controller.step(state, reference, dt)
}

/// A controller at rest, usable in a `static` initialiser.
pub const fn new_controller() -> AerosondeFsmc {
    AerosondeFsmc::new()
}
