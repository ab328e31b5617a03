//! `fsmc-codegen`: lowering, control-law IR, interpreter, Rust emitter, build-script `Builder`.
//!
//! ```text
//! Model ──lower──▶ Program ──┬── Interpreted (fsmc_runtime::Controller)
//!                            └── emit ──▶ Rust tokens / formatted file
//! ```
//! The control law (`model.md` §3) lives in [`lower`] only; both backends
//! execute its [`Program`] operation for operation, so generated code and the
//! interpreter agree bit for bit.
use std::fmt;
use std::path::{Path, PathBuf};

pub mod builder;
pub mod emit;
#[doc(hidden)]
pub mod fixture;
pub mod interp;
pub mod ir;
pub mod lower;

pub use builder::Builder;
pub use interp::Interpreted;
pub use ir::Program;
pub use lower::{lower, LowerError};

use fsmc_dsl::model::Model;

/// Why a spec could not be turned into code.
#[derive(Debug)]
pub enum Error {
    /// The spec is invalid (or unreadable, `io`); `rendered` is the plain-text
    /// diagnostic report.
    Spec { rendered: String, io: bool },
    /// The checked model could not be lowered.
    Lower(LowerError),
    /// Writing output failed.
    Io { path: PathBuf, source: std::io::Error },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Spec { rendered, .. } => write!(f, "{}", rendered.trim_end()),
            Error::Lower(e) => write!(f, "{e}"),
            Error::Io { path, source } => write!(f, "{}: {source}", path.display()),
        }
    }
}

impl std::error::Error for Error {}

impl From<LowerError> for Error {
    fn from(e: LowerError) -> Self {
        Error::Lower(e)
    }
}

/// Loads and checks a spec (diagnostics rendered without colour on error).
pub fn load_spec(path: &Path) -> Result<Model, Error> {
    fsmc_dsl::load_file(path)
        .map(|l| l.model)
        .map_err(|r| Error::Spec {
            rendered: r.render(false),
            io: r.is_io(),
        })
}

/// A spec turned into code.
#[derive(Clone, Debug)]
pub struct Generated {
    pub model: Model,
    pub program: Program,
    /// The formatted file (`@generated` header, comments, prettyplease).
    pub code: String,
}

/// Loads, lowers and emits `spec` as a formatted source file whose header
/// names the spec as `header_path` (keep it relative for reproducible files).
pub fn generate_file(spec: &Path, header_path: &str) -> Result<Generated, Error> {
    let model = load_spec(spec)?;
    let program = lower(&model)?;
    let code = emit::file(&program, &emit::Header::new(&program, header_path));
    Ok(Generated {
        model,
        program,
        code,
    })
}

/// The controller of a model as tokens (what `controller!` expands to).
pub fn generate_tokens(model: &Model) -> Result<proc_macro2::TokenStream, Error> {
    Ok(emit::tokens(&lower(model)?))
}
