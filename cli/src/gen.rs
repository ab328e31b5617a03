//! `fsmc gen`: the generated Rust controller of a spec, to stdout or a file;
//! with `--lang c`, its C99 header and source and the C runtime, into a
//! directory (docs/c-backend.md).
//!
//! Exit codes: 0 success, 1 invalid spec (diagnostics on stderr), 2 I/O error.
use std::{io::Write, path::PathBuf, process::ExitCode};

use fsmc_codegen::{back::c, ir::Precision, Error};

#[derive(clap::Args)]
pub struct GenArgs {
    /// Spec file.
    pub spec: PathBuf,
    /// Output file for Rust (stdout when absent); the output directory for
    /// C. Files are written only when their content changes.
    #[arg(long, short = 'o', visible_alias = "output", value_name = "FILE|DIR")]
    pub out: Option<PathBuf>,
    /// Target language: Rust, or C99 (`DIR/<stem>.h`, `DIR/<stem>.c`,
    /// `DIR/fsmc_runtime.{h,c}`; docs/c-backend.md).
    #[arg(long, value_enum, default_value_t = Lang::Rust)]
    pub lang: Lang,
    /// Float type of the generated controller: f64, or f32 for a
    /// single-precision FPU (State<f32> in, Command<f32> out; C files
    /// `<stem>_f32.{h,c}`; docs/precision.md).
    #[arg(long, value_parser = crate::parse_precision, default_value = "f64", value_name = "f32|f64")]
    pub precision: Precision,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Lang {
    Rust,
    C,
}

pub fn run(args: GenArgs) -> ExitCode {
    if args.lang == Lang::C {
        return run_c(&args);
    }
    let header = args.spec.to_string_lossy();
    let generated = match fsmc_codegen::generate_file_in(&args.spec, &header, args.precision) {
        Ok(g) => g,
        Err(e) => return fail(&e),
    };
    match &args.out {
        Some(path) => match fsmc_codegen::builder::write_if_changed(path, &generated.code) {
            Ok(_) => ExitCode::SUCCESS,
            Err(e) => fail(&e),
        },
        None => {
            let mut out = std::io::stdout().lock();
            match out
                .write_all(generated.code.as_bytes())
                .and_then(|_| out.flush())
            {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: cannot write to stdout: {e}");
                    ExitCode::from(2)
                }
            }
        }
    }
}

/// `--lang c`: the controller's two files and the runtime's into `-o DIR`.
fn run_c(args: &GenArgs) -> ExitCode {
    let Some(dir) = &args.out else {
        eprintln!("error: `--lang c` writes several files: name their directory with `-o DIR`");
        return ExitCode::from(2);
    };
    let precision = args.precision;
    let generated =
        match fsmc_codegen::generate_c(&args.spec, &args.spec.to_string_lossy(), precision) {
            Ok(g) => g,
            Err(e) => return fail(&e),
        };
    let f = &generated.files;
    let outputs = [
        (f.header_name.as_str(), f.header.as_str()),
        (f.source_name.as_str(), f.source.as_str()),
        ("fsmc_runtime.h", c::RUNTIME_H),
        ("fsmc_runtime.c", c::RUNTIME_C),
    ];
    for (name, text) in outputs {
        if let Err(e) = fsmc_codegen::builder::write_if_changed(&dir.join(name), text) {
            return fail(&e);
        }
    }
    ExitCode::SUCCESS
}

fn fail(e: &Error) -> ExitCode {
    match e {
        // Rendered diagnostics carry their own `error[E…]` headers.
        Error::Spec { .. } => eprint!("{}", with_newline(&e.to_string())),
        _ => eprintln!("error: {e}"),
    }
    match e {
        Error::Spec { io: true, .. } | Error::Io { .. } => ExitCode::from(2),
        Error::Spec { .. } | Error::Lower(_) => ExitCode::from(1),
    }
}

fn with_newline(s: &str) -> String {
    if s.ends_with('\n') {
        s.to_string()
    } else {
        format!("{s}\n")
    }
}
