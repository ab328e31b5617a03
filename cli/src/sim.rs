//! `fsmc sim` and `fsmc compare`.
use std::{path::PathBuf, process::ExitCode};

#[derive(clap::Args)]
pub struct SimArgs {
    pub spec: PathBuf,
}

#[derive(clap::Args)]
pub struct CompareArgs {
    pub specs: Vec<PathBuf>,
}

pub fn run_sim(_args: SimArgs) -> ExitCode {
    eprintln!("fsmc sim: not implemented yet");
    ExitCode::from(2)
}

pub fn run_compare(_args: CompareArgs) -> ExitCode {
    eprintln!("fsmc compare: not implemented yet");
    ExitCode::from(2)
}
