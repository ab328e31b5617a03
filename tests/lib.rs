//! Shared helpers for the workspace integration tests (the modules of
//! `main.rs`, and `outside_crate.rs`).
use std::path::PathBuf;

/// The repository root (parent of this crate's folder).
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// The shipped controller specs: `specs/*.fsmc` files that declare a
/// `controller` (plant files are shared includes), as `(stem, "specs/<stem>.fsmc")`,
/// sorted by name. Hidden files (scratch variants, e.g. `fsmc tune`'s candidates)
/// are not shipped specs.
pub fn controller_specs() -> Vec<(String, String)> {
    let dir = repo_root().join("specs");
    let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
        .expect("specs/ exists")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "fsmc"))
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| !n.to_string_lossy().starts_with('.'))
        })
        .filter(|p| {
            std::fs::read_to_string(p)
                .map(|t| t.lines().any(|l| l.trim_start().starts_with("controller ")))
                .unwrap_or(false)
        })
        .map(|p| {
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            let rel = format!("specs/{stem}.fsmc");
            (stem, rel)
        })
        .collect();
    out.sort();
    out
}
