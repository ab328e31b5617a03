//! Helpers shared by the CLI's integration tests: run the built `fsmc`
//! binary from the repository root.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Runs `fsmc ARGS…` in the repository root.
pub fn fsmc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fsmc"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap()
}
