//! `fsmc check` and `fsmc fmt`.
use std::{path::PathBuf, process::ExitCode};

#[derive(clap::Args)]
pub struct CheckArgs {
    /// Spec files to check.
    #[arg(required = true)]
    pub specs: Vec<PathBuf>,
}

#[derive(clap::Args)]
pub struct FmtArgs {
    /// Spec file to format.
    pub spec: PathBuf,
}

pub fn run_check(_args: CheckArgs) -> ExitCode {
    eprintln!("fsmc check: not implemented yet");
    ExitCode::from(2)
}

pub fn run_fmt(_args: FmtArgs) -> ExitCode {
    eprintln!("fsmc fmt: not implemented yet");
    ExitCode::from(2)
}
