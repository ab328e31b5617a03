//! generated/<stem>.rs must be exactly what fsmc generates today from
//! specs/<stem>.fsmc, and generated/<stem>_f32.rs its f32 controller for the
//! specs of [`F32`] (the firmware example's). Refresh all of them with
//! `UPDATE_GENERATED=1 cargo test -p fsmc-tests --test integration codegen_fresh`.
use fsmc_codegen::ir::Precision;
use fsmc_tests::{controller_specs, repo_root};

/// Specs whose f32 controller is checked in too (generated/<stem>_f32.rs,
/// flown by examples/firmware and checked for double-precision work there).
const F32: [&str; 1] = ["aerosonde_fsmc"];

const REFRESH: &str =
    "UPDATE_GENERATED=1 cargo test -p fsmc-tests --test integration codegen_fresh";

#[test]
fn generated_files_are_fresh() {
    let root = repo_root();
    let update = std::env::var_os("UPDATE_GENERATED").is_some_and(|v| v != "0");
    let specs = controller_specs();
    assert!(!specs.is_empty(), "no controller specs found in specs/");
    let mut stale = Vec::new();
    for (stem, rel) in &specs {
        let out = format!("generated/{stem}.rs");
        if !fresh(&root, rel, &out, Precision::F64, update) {
            stale.push(format!("{out} (from {rel})"));
        }
        if F32.contains(&stem.as_str()) {
            let out = format!("generated/{stem}_f32.rs");
            if !fresh(&root, rel, &out, Precision::F32, update) {
                stale.push(format!("{out} (from {rel}, in f32)"));
            }
        }
    }
    // Generated files of specs that no longer exist are stale too.
    if let Ok(dir) = std::fs::read_dir(root.join("generated")) {
        for e in dir.flatten() {
            let p = e.path();
            let stem = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let f32_of = |s: &str| F32.contains(&s) && stem == format!("{s}_f32");
            if p.extension().is_some_and(|x| x == "rs")
                && !specs.iter().any(|(s, _)| *s == stem || f32_of(s))
            {
                stale.push(format!("generated/{stem}.rs (no spec specs/{stem}.fsmc)"));
            }
        }
    }
    assert!(
        stale.is_empty(),
        "stale generated code:\n  {}\nrefresh with:\n  {REFRESH}\n(or one file: cargo run -p fsmc -- gen specs/<stem>.fsmc -o generated/<stem>.rs \
         [--precision f32 -o generated/<stem>_f32.rs]; \
         delete files whose spec is gone)",
        stale.join("\n  ")
    );
}

/// The step bench (issue 13) measures today's code generator on frozen copies of
/// the two FSMC specs as they were before that work
/// (codegen/benches/baseline/specs/), so later spec features do not blur the
/// before/after comparison. codegen/benches/current/<stem>.rs must be what fsmc
/// generates from them today; the same `UPDATE_GENERATED=1` refreshes them.
#[test]
fn bench_copies_are_fresh() {
    let root = repo_root();
    let update = std::env::var_os("UPDATE_GENERATED").is_some_and(|v| v != "0");
    let mut stale = Vec::new();
    for stem in ["aerosonde_fsmc", "aerosonde_fsmc_thesis"] {
        let rel = format!("codegen/benches/baseline/specs/{stem}.fsmc");
        let out = format!("codegen/benches/current/{stem}.rs");
        if !fresh(&root, &rel, &out, Precision::F64, update) {
            stale.push(format!("{out} (from {rel})"));
        }
    }
    assert!(
        stale.is_empty(),
        "stale bench copies:\n  {}\nrefresh with:\n  {REFRESH}",
        stale.join("\n  ")
    );
}

/// Whether `out` (relative to the repository root) is what fsmc generates
/// today from the spec `rel` in `precision`; with `update`, rewrites it when
/// it is not (and reports it fresh).
fn fresh(root: &std::path::Path, rel: &str, out: &str, precision: Precision, update: bool) -> bool {
    let model = fsmc_codegen::load_spec_at(root, rel).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let program =
        fsmc_codegen::lower::lower_in(&model, precision).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let code = fsmc_codegen::emit::file(&program, &fsmc_codegen::emit::Header::new(&program, rel));
    let path = root.join(out);
    if std::fs::read_to_string(&path).unwrap_or_default() == code {
        return true;
    }
    if update {
        fsmc_codegen::builder::write_if_changed(&path, &code).unwrap();
        eprintln!("updated {out}");
    }
    update
}
