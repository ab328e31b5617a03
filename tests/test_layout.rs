//! Each crate's integration tests are one binary (`tests/main.rs`, a module
//! per file) with `autotests = false`, so cargo no longer finds a new test
//! file by itself: this test fails when a file in a `tests/` folder is
//! neither a module of its `main.rs` nor a `[[test]]` of its own.
use fsmc_tests::repo_root;
use std::path::{Path, PathBuf};

/// The workspace's crates whose integration tests are not auto-discovered
/// (`autotests = false`), with the folder their test files sit in: `tests/`,
/// or the crate's own folder when that holds its `main.rs` (this crate).
fn test_folders(root: &Path) -> Vec<(PathBuf, PathBuf)> {
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let members = manifest
        .lines()
        .find_map(|l| l.trim().strip_prefix("members = "))
        .expect("the workspace lists its members");
    members
        .split('"')
        .skip(1)
        .step_by(2)
        .map(|m| root.join(m))
        .filter(|dir| {
            std::fs::read_to_string(dir.join("Cargo.toml"))
                .is_ok_and(|t| t.lines().any(|l| l.trim() == "autotests = false"))
        })
        .map(|dir| {
            let folder = if dir.join("main.rs").exists() {
                dir.clone()
            } else {
                dir.join("tests")
            };
            (dir, folder)
        })
        .collect()
}

fn declared(crate_dir: &Path, folder: &Path, file: &str) -> bool {
    let stem = file.trim_end_matches(".rs");
    let main = std::fs::read_to_string(folder.join("main.rs")).unwrap_or_default();
    let manifest = std::fs::read_to_string(crate_dir.join("Cargo.toml")).unwrap();
    let rel = folder.strip_prefix(crate_dir).unwrap().join(file);
    let rel = rel.to_string_lossy();
    let as_path = format!("path = \"{}\"", rel.trim_start_matches('/'));
    main.lines().any(|l| l.trim() == format!("mod {stem};"))
        || manifest.contains(&as_path)
        || file == "main.rs"
        || file == "lib.rs"
}

#[test]
fn every_test_file_is_compiled() {
    let root = repo_root();
    let mut missing = Vec::new();
    let folders = test_folders(&root);
    assert!(folders.len() >= 5, "crates without autotests: {folders:?}");
    for (crate_dir, folder) in folders {
        for e in std::fs::read_dir(&folder).unwrap().flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.ends_with(".rs") && !declared(&crate_dir, &folder, &name) {
                missing.push(format!("{}/{name}", folder.display()));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "test files no target compiles (add `mod NAME;` to their tests/main.rs): {missing:?}"
    );
}
