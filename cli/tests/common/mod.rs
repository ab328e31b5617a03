//! Helpers shared by the CLI's integration tests: run the built `fsmc`
//! binary from the repository root, read its stderr, make scratch folders.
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

/// A command's stderr as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A fresh scratch folder `fsmc-SUITE-NAME-PID` under the system's temp dir.
pub fn temp_dir(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fsmc-{suite}-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
