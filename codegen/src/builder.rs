//! Build-script front end (prost-build style):
//!
//! ```no_run
//! // build.rs
//! fsmc_codegen::Builder::new()
//!     .spec("specs/aerosonde_fsmc.fsmc")
//!     .compile()
//!     .unwrap_or_else(|e| panic!("{e}"));
//! // src/lib.rs: include!(concat!(env!("OUT_DIR"), "/aerosonde_fsmc.rs"));
//! ```
//! Prints `cargo:rerun-if-changed=` for every file a spec reads, writes
//! `<spec stem>.rs` only when its content changed, and never leaves a partial
//! file: everything is generated first, then each file is written to a
//! temporary name and renamed.
use std::path::{Path, PathBuf};

use crate::back::rust as emit;
use crate::ir::Precision;
use crate::lower::lower_in;
use crate::{load_spec, Error};

/// Compiles `.fsmc` specs into Rust files for `include!`.
#[derive(Clone, Debug, Default)]
pub struct Builder {
    specs: Vec<PathBuf>,
    out_dir: Option<PathBuf>,
    cargo_directives: bool,
    precision: Option<Precision>,
}

impl Builder {
    pub fn new() -> Self {
        Builder {
            specs: Vec::new(),
            out_dir: None,
            cargo_directives: true,
            precision: None,
        }
    }

    /// The float type of the generated controllers (default f64; `F32`
    /// writes f32 controllers over `fsmc_runtime::math32`, docs/precision.md).
    pub fn precision(&mut self, precision: Precision) -> &mut Self {
        self.precision = Some(precision);
        self
    }

    /// Adds a spec; relative paths resolve against `CARGO_MANIFEST_DIR` when
    /// it is set (as in build scripts), else the working directory.
    pub fn spec(&mut self, path: impl AsRef<Path>) -> &mut Self {
        self.specs.push(path.as_ref().to_path_buf());
        self
    }

    /// Output directory (default: `OUT_DIR`).
    pub fn out_dir(&mut self, dir: impl AsRef<Path>) -> &mut Self {
        self.out_dir = Some(dir.as_ref().to_path_buf());
        self
    }

    /// Whether to print `cargo:rerun-if-changed=` lines (default: yes).
    pub fn emit_rerun_if_changed(&mut self, yes: bool) -> &mut Self {
        self.cargo_directives = yes;
        self
    }

    /// Generates every spec; returns the paths of the files (written or
    /// already up to date).
    pub fn compile(&self) -> Result<Vec<PathBuf>, Error> {
        let out_dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or_else(|| Error::Io {
                    path: PathBuf::from("OUT_DIR"),
                    source: std::io::Error::new(
                        std::io::ErrorKind::NotFound,
                        "OUT_DIR is not set: call out_dir() outside build scripts",
                    ),
                })?,
        };
        let base = std::env::var_os("CARGO_MANIFEST_DIR").map(PathBuf::from);
        // Generate everything first: an invalid spec writes nothing.
        let mut files = Vec::new();
        for spec in &self.specs {
            let full = match (&base, spec.is_relative()) {
                (Some(b), true) => b.join(spec),
                _ => spec.clone(),
            };
            if self.cargo_directives {
                println!("cargo:rerun-if-changed={}", full.display());
            }
            let model = load_spec(&full)?;
            if self.cargo_directives {
                for f in &model.source.files {
                    println!("cargo:rerun-if-changed={f}");
                }
            }
            let program = lower_in(&model, self.precision.unwrap_or(Precision::F64))?;
            let code = emit::file(
                &program,
                &emit::Header::new(&program, &spec.to_string_lossy()),
            );
            let stem = spec
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "controller".into());
            files.push((out_dir.join(format!("{stem}.rs")), code));
        }
        let mut written = Vec::new();
        for (path, code) in files {
            write_if_changed(&path, &code)?;
            written.push(path);
        }
        Ok(written)
    }
}

/// Writes `content` to `path` unless it already holds exactly that, via a
/// temporary file and a rename (no partial file on error).
pub fn write_if_changed(path: &Path, content: &str) -> Result<bool, Error> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == content) {
        return Ok(false);
    }
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
    }
    let tmp = path.with_extension("rs.tmp");
    std::fs::write(&tmp, content).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })?;
    Ok(true)
}
