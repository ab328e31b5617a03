//! `fsmc fmt`: canonical form is a fixed point, keeps comments, and means
//! the same model as the original (format → parse → same Model).
use std::path::{Path, PathBuf};

use fsmc_dsl::SourceLoader;

struct DirLoader(PathBuf);

impl SourceLoader for DirLoader {
    fn load(&self, path: &str) -> Option<String> {
        std::fs::read_to_string(self.0.join(path)).ok()
    }
}

fn specs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs")
}

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Every valid spec we ship or test: (directory, file name).
fn valid_specs() -> Vec<(PathBuf, String)> {
    let mut v = Vec::new();
    for name in [
        "aerosonde_fsmc.fsmc",
        "aerosonde_smc.fsmc",
        "aerosonde_smc_tanh.fsmc",
    ] {
        v.push((specs_dir(), name.to_string()));
    }
    for name in [
        "ok_base.fsmc",
        "ok_units_and_forms.fsmc",
        "W001_thrust_below_weight.fsmc",
        "W002_fuzzy_is_sat.fsmc",
        "ok_two_input.fsmc",
        "W011_sum_of_inputs.fsmc",
    ] {
        v.push((golden_dir(), name.to_string()));
    }
    v
}

#[test]
fn shipped_specs_are_in_canonical_form() {
    for name in [
        "aerosonde_plant.fsmc",
        "aerosonde_fsmc.fsmc",
        "aerosonde_smc.fsmc",
        "aerosonde_smc_tanh.fsmc",
    ] {
        let path = specs_dir().join(name);
        let text = std::fs::read_to_string(&path).unwrap();
        let formatted = fsmc_dsl::format_file(&path).unwrap();
        assert_eq!(
            formatted, text,
            "{name} is not in canonical form (run `fsmc fmt --write`)"
        );
    }
}

#[test]
fn format_round_trips_to_the_same_model() {
    for (dir, name) in valid_specs() {
        let text = std::fs::read_to_string(dir.join(&name)).unwrap();
        let loader = DirLoader(dir.clone());
        let original = fsmc_dsl::load_str(&name, &text, &loader).unwrap().model;
        let formatted = fsmc_dsl::format_str(&name, &text).unwrap();
        let reparsed = fsmc_dsl::load_str(&name, &formatted, &loader)
            .unwrap_or_else(|r| panic!("{name}: formatted text fails:\n{r}\n{formatted}"));
        let mut m = reparsed.model;
        m.source = original.source.clone();
        assert_eq!(m, original, "{name}: formatting changed the model");
        // A fixed point.
        assert_eq!(
            fsmc_dsl::format_str(&name, &formatted).unwrap(),
            formatted,
            "{name}"
        );
    }
}

#[test]
fn comments_survive_and_layout_is_canonical() {
    let messy = "// header\ncontroller   C{plant \"p.fsmc\" // trailing\n/* block */ limits{thrust 0..270 N aileron +-0.92 rad elevator ±0.92   rad rudder ±0.92 rad}\nsurface x{slope 1 gain 60 N switch sign}}\n";
    let out = fsmc_dsl::format_str("m.fsmc", messy).unwrap();
    let want = "// header
controller C {
    plant \"p.fsmc\"  // trailing

    /* block */
    limits { thrust 0 .. 270 N  aileron ±0.92 rad  elevator ±0.92 rad  rudder ±0.92 rad }

    surface x { slope 1  gain 60 N  switch sign }
}
";
    assert_eq!(out, want);
    assert_eq!(fsmc_dsl::format_str("m.fsmc", &out).unwrap(), out);
}

#[test]
fn format_reports_syntax_errors() {
    let r = fsmc_dsl::format_str("bad.fsmc", "controller {").unwrap_err();
    assert_eq!(r.codes(), ["E001"]);
}
