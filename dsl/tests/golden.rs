//! Golden diagnostics: every `tests/golden/<name>.fsmc` is loaded and its
//! full rendered report (plain text) compared with `<name>.stderr`.
//! `UPDATE_GOLDEN=1 cargo test -p fsmc-dsl --test integration golden` rewrites them.
//!
//! Names say what they test: `E020_…` must report E020, `W002_…` W002,
//! `ok_…` nothing at all. So removing a check fails its golden twice over.
//! Files whose stem contains `_env_` or ends in `_env` are environment files, loaded with
//! `load_environment_bytes`; `.fis` / `.fll` files are `fsmc import`'s inputs;
//! the others are controller specs.
use std::path::{Path, PathBuf};

use fsmc_dsl::SourceLoader;

struct DirLoader(PathBuf);

impl SourceLoader for DirLoader {
    fn load(&self, path: &str) -> Option<String> {
        std::fs::read_to_string(self.0.join(path)).ok()
    }
}

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

fn cases() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(golden_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.extension()
                .is_some_and(|e| e == "fsmc" || e == "fis" || e == "fll")
        })
        .collect();
    v.sort();
    v
}

/// (rendered report, codes, is error)
fn run(path: &Path) -> (String, Vec<&'static str>, bool) {
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let bytes = std::fs::read(path).unwrap();
    let stem = name.trim_end_matches(".fsmc");
    // `fsmc import`'s inputs: the rendered import errors.
    if fsmc_dsl::import::format_of(&name).is_some() {
        let text = String::from_utf8(bytes).unwrap();
        return match fsmc_dsl::import::import(&name, &text) {
            Ok(_) => (String::new(), Vec::new(), false),
            Err(r) => (r.render(false), r.codes(), true),
        };
    }
    if stem.contains("_env_") || stem.ends_with("_env") {
        return match fsmc_dsl::load_environment_bytes(&name, &bytes) {
            Ok(l) => (l.warnings.render(false), l.warnings.codes(), false),
            Err(r) => (r.render(false), r.codes(), true),
        };
    }
    match fsmc_dsl::load_bytes(&name, &bytes, &DirLoader(golden_dir())) {
        Ok(l) => (l.warnings.render(false), l.warnings.codes(), false),
        Err(r) => (r.render(false), r.codes(), true),
    }
}

#[test]
fn golden_diagnostics() {
    let update = std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v == "1");
    let mut failures = Vec::new();
    for path in cases() {
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let (text, codes, is_err) = run(&path);
        let expected_code = stem.split('_').next().unwrap();
        if stem.starts_with("ok_") {
            if !codes.is_empty() {
                failures.push(format!(
                    "{stem}: expected no diagnostics, got {codes:?}\n{text}"
                ));
            }
        } else if stem.starts_with('E') || stem.starts_with('W') {
            if !codes.contains(&expected_code) {
                failures.push(format!(
                    "{stem}: expected {expected_code}, got {codes:?}\n{text}"
                ));
            }
            if stem.starts_with('E') && !is_err {
                failures.push(format!("{stem}: expected the spec to be rejected"));
            }
        } else if stem.starts_with("many_errors") && codes.len() < 4 {
            failures.push(format!(
                "{stem}: expected several errors at once, got {codes:?}"
            ));
        }
        let golden = path.with_extension("stderr");
        if update {
            std::fs::write(&golden, &text).unwrap();
            continue;
        }
        match std::fs::read_to_string(&golden) {
            Ok(want) if want == text => {}
            Ok(want) => failures.push(format!(
                "{stem}: rendered diagnostics differ from {}\n--- expected\n{want}\n--- got\n{text}",
                golden.display()
            )),
            Err(_) => failures.push(format!("{stem}: missing {} (run with UPDATE_GOLDEN=1)", golden.display())),
        }
    }
    assert!(
        failures.is_empty(),
        "{} golden failures:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

#[test]
fn every_code_has_a_golden_test() {
    let names: Vec<String> = cases()
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    for (code, _) in fsmc_dsl::diagnostics::CODES {
        if *code == "E000" || *code == "E007" {
            // E000 needs a missing file (`unreadable_spec_is_an_io_error`
            // below), E007 a file over 1 MiB (`bad_input.rs`).
            continue;
        }
        assert!(
            names.iter().any(|n| n.starts_with(code)),
            "no golden test for {code}"
        );
    }
}

#[test]
fn unreadable_spec_is_an_io_error() {
    let r = fsmc_dsl::load_file(Path::new("tests/golden/does_not_exist.fsmc")).unwrap_err();
    assert_eq!(r.codes(), ["E000"]);
    assert!(r.is_io());
    assert!(r
        .render(false)
        .starts_with("error[E000]: cannot read `tests/golden/does_not_exist.fsmc`"));
    let r = fsmc_dsl::load_file(&golden_dir().join("E006_not_utf8.fsmc")).unwrap_err();
    assert_eq!(r.codes(), ["E006"]);
    assert!(
        !r.is_io(),
        "invalid UTF-8 is an invalid spec, not an I/O error"
    );
}

#[test]
fn color_only_when_asked() {
    let (plain, _, _) = run(&golden_dir().join("E020_wrong_unit.fsmc"));
    assert!(!plain.contains('\u{1b}'));
    let r = fsmc_dsl::load_bytes(
        "E020_wrong_unit.fsmc",
        &std::fs::read(golden_dir().join("E020_wrong_unit.fsmc")).unwrap(),
        &DirLoader(golden_dir()),
    )
    .unwrap_err();
    assert!(r.render(true).contains('\u{1b}'));
}

#[test]
fn readme_lists_every_code() {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    for (code, meaning) in fsmc_dsl::diagnostics::CODES {
        assert!(
            readme.contains(&format!("| {code} | {} |", meaning.replace('|', "\\|"))),
            "README lacks {code}"
        );
    }
}
