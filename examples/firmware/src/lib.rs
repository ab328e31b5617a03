//! Example firmware: the thesis FSMC as generated code, `no_std`, no
//! allocator, depending only on `fsmc-runtime` (and through it `libm`).
//!
//! The controller is `generated/aerosonde_fsmc.rs`, checked in and kept fresh
//! by `tests/codegen_fresh.rs`, included verbatim (a build without the
//! proc-macro toolchain; `fsmc_macros::controller!` would do the same).
//! Cross-build: `examples/firmware/build-thumb.sh`.
//!
//! [`single`] is the same controller generated in f32
//! (`generated/aerosonde_fsmc_f32.rs`, `fsmc gen --precision f32`), for a
//! single-precision FPU: `examples/firmware/check-f32.sh` checks that its
//! step, in the `thumbv7em-none-eabihf` build, does no double-precision work
//! at all (docs/precision.md).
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

/// The f32 controller: `State<f32>` in, `Command<f32>` out.
pub mod single {
    use fsmc_runtime::{Command, Reference, State};

    include!("../../../generated/aerosonde_fsmc_f32.rs");

    /// One control step in f32 (the symbol `check-f32.sh` inspects).
    #[inline(never)]
    pub fn control_step_f32(
        controller: &mut AerosondeFsmc,
        state: &State<f32>,
        reference: &Reference<f32>,
        dt: f32,
    ) -> Command<f32> {
        controller.step(state, reference, dt)
    }

    /// A controller at rest, usable in a `static` initialiser.
    pub const fn new_controller() -> AerosondeFsmc {
        AerosondeFsmc::new()
    }
}
