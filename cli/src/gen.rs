//! `fsmc gen`.
use std::{path::PathBuf, process::ExitCode};

#[derive(clap::Args)]
pub struct GenArgs {
    /// Spec file.
    pub spec: PathBuf,
    /// Output file (stdout when absent).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

pub fn run(_args: GenArgs) -> ExitCode {
    eprintln!("fsmc gen: not implemented yet");
    ExitCode::from(2)
}
