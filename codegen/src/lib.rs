//! `fsmc-codegen`: lowering, control-law IR and its plain evaluator,
//! interpreter, source backends, build-script `Builder`.
//!
//! ```text
//! Model ──lower──▶ Program ──┬── ir::eval (the plain meaning, the oracle)
//!                            ├── Interpreted (fsmc_runtime::Controller)
//!                            └── back::plan ──▶ back::rust ──▶ Rust tokens / file
//! ```
//! The control law (`docs/model.md` §3) lives in [`lower`] only; every
//! backend executes its [`Program`] operation for operation, so generated
//! code, the interpreter and [`ir::eval`] agree bit for bit, in f64 and in
//! f32 ([`ir::Precision`], [`lower::lower_in`]; [`ir::error`] bounds how far
//! the f32 controller is from the f64 one, docs/precision.md). [`snapshot`] pins a controller's code and
//! behaviour for snapshot tests of users' own specs.
use std::fmt;
use std::path::{Path, PathBuf};

pub mod back;
pub mod builder;
pub mod closed_form;
pub mod closed_form2;
#[cfg(test)]
mod fixture;
pub mod interp;
pub mod ir;
pub mod lower;
pub mod snapshot;

/// The Rust backend under its historical name (`fsmc_codegen::emit::file`).
pub use back::rust as emit;
pub use builder::Builder;
pub use interp::{AnyPrecision, Interpreted};
pub use ir::Program;
pub use lower::{lower, LowerError};

use fsmc_dsl::model::Model;

/// Why a spec could not be turned into code.
///
/// `Debug` prints the same text as `Display` (the rendered diagnostic), so a
/// build script's `fn main() -> Result<(), Box<dyn std::error::Error>>` that
/// returns it with `?` shows the report as the compiler would, not an
/// escaped struct.
pub enum Error {
    /// The spec is invalid (or unreadable, `io`); `rendered` is the plain-text
    /// diagnostic report.
    Spec { rendered: String, io: bool },
    /// The checked model could not be lowered.
    Lower(LowerError),
    /// Writing output failed.
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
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

impl fmt::Debug for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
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

/// Loads `rel` (a spec path relative to `base`, e.g. a crate's manifest
/// directory): files are read under `base`, but diagnostics and the model's
/// [`SourceInfo`](fsmc_dsl::model::SourceInfo) name them relative to it, so
/// messages and `@generated` headers do not depend on where the checkout is.
pub fn load_spec_at(base: &Path, rel: &str) -> Result<Model, Error> {
    let full = base.join(rel);
    let text = std::fs::read_to_string(&full).map_err(|e| Error::Spec {
        rendered: format!("error[E000]: cannot read `{rel}`: {e}\n"),
        io: true,
    })?;
    fsmc_dsl::load_str(rel, &text, &BaseLoader(base))
        .map(|l| l.model)
        .map_err(|r| Error::Spec {
            rendered: r.render(false),
            io: r.is_io(),
        })
}

/// Resolves included plant files under a base directory.
struct BaseLoader<'a>(&'a Path);

impl fsmc_dsl::SourceLoader for BaseLoader<'_> {
    fn load(&self, path: &str) -> Option<String> {
        std::fs::read_to_string(self.0.join(path)).ok()
    }
}

/// What `fsmc_macros::controller!(rel)` expands to, for a crate whose
/// manifest directory is `manifest_dir`: the controller, plus
/// `const _: &str = include_str!(..)` for every file read so cargo rebuilds
/// when one changes; or `compile_error!` with the plain-text diagnostic.
pub fn macro_expansion(manifest_dir: &Path, rel: &str) -> proc_macro2::TokenStream {
    macro_expansion_with_runtime(manifest_dir, rel, quote::quote!(::fsmc_runtime))
}

/// [`macro_expansion`] with the generated code naming the runtime crate
/// through `runtime` (`fsmc_macros::controller!` passes `$crate::runtime`,
/// so a crate depending only on `fsmc-macros` compiles the expansion).
pub fn macro_expansion_with_runtime(
    manifest_dir: &Path,
    rel: &str,
    runtime: proc_macro2::TokenStream,
) -> proc_macro2::TokenStream {
    macro_expansion_in(manifest_dir, rel, runtime, ir::Precision::F64)
}

/// [`macro_expansion_with_runtime`] in `precision`
/// (`controller!("spec.fsmc", precision = f32)`).
pub fn macro_expansion_in(
    manifest_dir: &Path,
    rel: &str,
    runtime: proc_macro2::TokenStream,
    precision: ir::Precision,
) -> proc_macro2::TokenStream {
    let track = |files: &[String]| {
        let items = files.iter().filter_map(|f| {
            let p = manifest_dir.join(f);
            let p = p.canonicalize().unwrap_or(p);
            p.exists().then(|| {
                let s = p.to_string_lossy().into_owned();
                quote::quote!(
                    const _: &str = include_str!(#s);
                )
            })
        });
        quote::quote!(#(#items)*)
    };
    let result = load_spec_at(manifest_dir, rel).and_then(|model| {
        let program = lower::lower_in(&model, precision)?;
        Ok((model, program))
    });
    match result {
        Ok((model, program)) => {
            let code = back::rust::tokens_with_runtime(&program, runtime);
            let deps = track(&model.source.files);
            quote::quote!(#deps #code)
        }
        Err(e) => {
            let msg = format!("invalid fsmc spec `{rel}`:\n{}", e.to_string().trim_end());
            let deps = track(&[rel.to_string()]);
            quote::quote!(#deps ::core::compile_error!(#msg);)
        }
    }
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
    generate_file_in(spec, header_path, ir::Precision::F64)
}

/// [`generate_file`] in `precision`.
pub fn generate_file_in(
    spec: &Path,
    header_path: &str,
    precision: ir::Precision,
) -> Result<Generated, Error> {
    let model = load_spec(spec)?;
    let program = lower::lower_in(&model, precision)?;
    let code = back::rust::file(&program, &back::rust::Header::new(&program, header_path));
    Ok(Generated {
        model,
        program,
        code,
    })
}

/// A spec turned into C99 files (docs/c-backend.md).
#[derive(Clone, Debug)]
pub struct GeneratedC {
    pub program: Program,
    /// The controller's header and source.
    pub files: back::c::CFiles,
}

/// Loads and lowers `spec` and emits it as C99 in `precision`
/// (`fsmc gen --lang c`), the header naming the spec as `header_path`. The
/// law is lowered once and read in `precision`: every constant, table entry
/// and literal rounded once to it ([`ir::Precision::round`]).
pub fn generate_c(
    spec: &Path,
    header_path: &str,
    precision: ir::Precision,
) -> Result<GeneratedC, Error> {
    let program = lower::lower_in(&load_spec(spec)?, precision)?;
    let stem = spec
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| back::c::snake_case(&program.name));
    let files = back::c::files(
        &program,
        &back::rust::Header::new(&program, header_path),
        &stem,
    );
    Ok(GeneratedC { program, files })
}

/// The controller of a model as tokens (what `controller!` expands to).
pub fn generate_tokens(model: &Model) -> Result<proc_macro2::TokenStream, Error> {
    Ok(back::rust::tokens(&lower(model)?))
}
