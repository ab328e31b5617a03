//! f32 against f64 (docs/precision.md): on every shipped spec the canonical
//! cases' commands are within their derived bound; on the FSMC's tnl flight
//! (full plant, the f32 controller shadowing the f64 one) every step is, and
//! its own closed-loop f32 flight's RMS e_tr is within 2 % of the f64 one.
//! The routes: `fsmc gen --precision f32` writes f32 code, bad values are
//! refused with the accepted ones named.
use crate::common;
use common::{fsmc, root};

use fsmc::precision::{self, FIELDS, RMS_TOLERANCE};
use fsmc_codegen::ir::Precision;

fn model(stem: &str) -> fsmc_dsl::model::Model {
    fsmc_codegen::load_spec_at(&root(), &format!("specs/{stem}.fsmc")).unwrap()
}

fn assert_within(c: &precision::Comparison, stem: &str) {
    assert_eq!(c.held_apart, 0, "{stem} {}: held apart", c.label);
    for (name, f) in FIELDS.iter().zip(&c.fields) {
        assert_eq!(
            f.violations, 0,
            "{stem} {}: {name} beyond its bound ({f:?})",
            c.label
        );
        assert!(f.max_diff.is_finite(), "{stem} {}: {name}", c.label);
    }
}

#[test]
fn canonical_cases_are_within_the_bound_on_every_shipped_spec() {
    for (stem, _) in fsmc_tests_specs() {
        let c = precision::canonical(&model(&stem)).unwrap();
        assert!(c.steps > 20, "{stem}: {} cases", c.steps);
        assert_eq!(c.undecided, 0, "{stem}: undecided holds");
        assert_within(&c, &stem);
    }
}

/// The shipped controller specs (`specs/*.fsmc` but the plant files).
fn fsmc_tests_specs() -> Vec<(String, ())> {
    let mut v: Vec<(String, ())> = std::fs::read_dir(root().join("specs"))
        .unwrap()
        .flatten()
        .filter_map(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            let stem = n.strip_suffix(".fsmc")?;
            (!stem.ends_with("_plant")).then(|| (stem.to_string(), ()))
        })
        .collect();
    v.sort();
    assert!(v.len() >= 7, "{v:?}");
    v
}

#[test]
fn tnl_flight_is_within_the_bound_and_its_rms_within_two_percent() {
    let m = model("aerosonde_fsmc");
    let c = precision::flight(&m, "tnl").unwrap();
    assert!(c.steps > 80_000 && c.undecided == 0, "{c:?}");
    assert_within(&c, "aerosonde_fsmc");
    // The f32 controller differs, but not by much: thrust within 0.5 N,
    // surfaces within 1e-4 rad over the whole flight.
    assert!(c.fields[0].max_diff < 0.5, "{:?}", c.fields[0]);
    for f in &c.fields[1..4] {
        assert!(f.max_diff < 1e-4, "{f:?}");
    }
    let a = precision::rms_e_tr(&m, "tnl", Precision::F64).unwrap();
    let b = precision::rms_e_tr(&m, "tnl", Precision::F32).unwrap();
    assert!(
        ((b - a) / a).abs() <= RMS_TOLERANCE,
        "RMS e_tr f64 {a} m, f32 {b} m"
    );
}

#[test]
fn gen_writes_f32_code_and_refuses_other_precisions() {
    let out = fsmc(&["gen", "specs/aerosonde_fsmc.fsmc", "--precision", "f32"]);
    assert_eq!(out.status.code(), Some(0));
    let code = String::from_utf8_lossy(&out.stdout);
    assert!(code.contains("dt: f32") && code.contains("math32::sin_cos"));
    assert!(!code.contains("f64"), "no f64 in f32 code");
    let bad = fsmc(&["gen", "specs/aerosonde_fsmc.fsmc", "--precision", "f16"]);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("unknown precision 'f16': expected f32 or f64"),
        "{err}"
    );
    let bad = fsmc(&["sim", "specs/aerosonde_fsmc.fsmc", "--precision", "double"]);
    assert_eq!(bad.status.code(), Some(2));
}

/// An f32 campaign is another campaign: its spec is labelled `spec@f32`, so
/// its shards never merge with f64 ones.
#[test]
fn f32_and_f64_campaign_shards_do_not_merge() {
    let dir = std::env::temp_dir().join(format!("fsmc-precision-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for (k, precision) in [(1, "f32"), (2, "f64")] {
        let out = dir.join(precision);
        let run = fsmc(&[
            "campaign",
            "specs/aerosonde_fsmc.fsmc",
            "--env",
            "specs/env/realistic.fsmc",
            "--flights",
            "2",
            "--scenario",
            "tnl",
            "--duration",
            "0.5",
            "--precision",
            precision,
            "--shard",
            &format!("{k}/2"),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(
            run.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
    let merge = fsmc(&[
        "campaign",
        "merge",
        dir.join("f32").to_str().unwrap(),
        dir.join("f64").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&merge.stderr);
    assert_ne!(merge.status.code(), Some(0));
    assert!(
        err.contains("aerosonde_fsmc@f32 vs aerosonde_fsmc"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
