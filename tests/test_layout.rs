//! Each crate's integration tests are one binary (`tests/main.rs`, a module
//! per file) with `autotests = false`, so cargo no longer finds a new test
//! file by itself: this test fails when a file in a `tests/` folder is
//! neither a module of its `main.rs` nor a `[[test]]` of its own.
use fsmc_tests::repo_root;
use std::path::Path;

/// The `tests/` folders of the workspace's crates, and this crate's own
/// folder (whose test files sit at its root).
const TEST_FOLDERS: [(&str, &str); 5] = [
    ("dsl", "dsl/tests"),
    ("cli", "cli/tests"),
    ("codegen", "codegen/tests"),
    ("sim", "sim/tests"),
    ("tests", "tests"),
];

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
    for (krate, folder) in TEST_FOLDERS {
        let crate_dir = root.join(krate);
        let folder = root.join(folder);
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
