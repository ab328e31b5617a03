//! `fsmc gen`: the generated Rust controller of a spec, to stdout or a file.
//!
//! Exit codes: 0 success, 1 invalid spec (diagnostics on stderr), 2 I/O error.
use std::{io::Write, path::PathBuf, process::ExitCode};

use fsmc_codegen::ir::Precision;
use fsmc_codegen::Error;

#[derive(clap::Args)]
pub struct GenArgs {
    /// Spec file.
    pub spec: PathBuf,
    /// Output file (stdout when absent); written only when its content changes.
    #[arg(long, short = 'o', visible_alias = "output", value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Float type of the generated controller: f64, or f32 for a
    /// single-precision FPU (State<f32> in, Command<f32> out; docs/precision.md).
    #[arg(long, value_parser = crate::parse_precision, default_value = "f64", value_name = "f32|f64")]
    pub precision: Precision,
}

pub fn run(args: GenArgs) -> ExitCode {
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
