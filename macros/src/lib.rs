//! `fsmc-macros`: `controller!("spec.fsmc")` compiles an fsmc spec into a
//! `no_std` controller struct at build time. This crate is the macro route's
//! only dependency:
//!
//! ```toml
//! [dependencies]
//! fsmc-macros = "0.1"
//! ```
//! ```ignore
//! fsmc_macros::controller!("specs/aerosonde_fsmc.fsmc");
//!
//! let mut c = AerosondeFsmc::new();
//! let cmd = c.step(&state, &reference, 0.001); // fsmc_macros::{State, Reference, Command}
//! ```
//! `controller!("specs/aerosonde_fsmc.fsmc", precision = f32)` generates
//! the f32 controller (`State<f32>` in, `Command<f32>` out, the `math32`
//! kernels; `docs/precision.md`); the default is f64.
//!
//! The path is relative to the calling crate's `CARGO_MANIFEST_DIR`. The
//! expansion `include_str!`s every file read, so cargo rebuilds when the spec
//! or its plant file changes; an invalid spec becomes `compile_error!`
//! carrying the rendered diagnostic.
//!
//! # Why a facade
//! Generated code needs `fsmc-runtime` (its types and kernels) and the
//! proc-macro needs `fsmc-codegen`, which itself depends on `fsmc-runtime`.
//! So the runtime cannot re-export the macro behind a feature (serde's
//! `derive` layout): `fsmc-runtime → fsmc-macros-impl → fsmc-codegen →
//! fsmc-runtime` is a dependency cycle, which cargo refuses even through an
//! optional dependency. Instead this small `no_std` crate depends on both
//! the runtime and the proc-macro (`fsmc-macros-impl`), re-exports the
//! runtime, and its `controller!` passes `$crate` to the proc-macro, which
//! makes the generated code name the runtime as `$crate::runtime::…` — a path
//! the user's single dependency provides, wherever the macro is invoked.
#![no_std]
#![forbid(unsafe_code)]

/// The runtime the generated controllers use (`fsmc-runtime`), re-exported
/// so the macro route needs no second dependency.
pub use fsmc_runtime as runtime;
pub use fsmc_runtime::{Channel, Command, Controller, Reference, State};

#[doc(hidden)]
pub mod __private {
    pub use fsmc_macros_impl::controller_with_runtime;
}

/// Expands to the controller struct generated from a `.fsmc` spec (path
/// relative to the calling crate's `CARGO_MANIFEST_DIR`), in f64 or, with
/// `precision = f32`, in f32.
///
/// ```ignore
/// fsmc_macros::controller!("specs/aerosonde_fsmc.fsmc");
/// fsmc_macros::controller!("specs/aerosonde_smc.fsmc", precision = f32);
/// ```
#[macro_export]
macro_rules! controller {
    ($($spec:tt)*) => {
        $crate::__private::controller_with_runtime!($crate::runtime; $($spec)*);
    };
}
