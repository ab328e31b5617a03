//! `fsmc-codegen`: lowering, control-law IR, interpreter, Rust emitter, build-script `Builder`.
//!
//! ```text
//! Model ──lower──▶ Program ──┬── Interpreted (fsmc_runtime::Controller)
//!                            └── emit ──▶ Rust tokens / formatted file
//! ```
pub mod fixture;
pub mod interp;
pub mod ir;
pub mod lower;

pub use interp::Interpreted;
pub use ir::Program;
pub use lower::{lower, LowerError};
