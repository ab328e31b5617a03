//! Shared helpers for the workspace integration tests (the `[[test]]` targets
//! listed in this crate's `Cargo.toml`).
use std::path::PathBuf;

/// The repository root (parent of this crate's folder).
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}
