//! `fsmc import` against fuzzylite itself: every `.fll` file of
//! `dsl/tests/import/` is read by fsmc (into a rule-base file, then checked)
//! and by fuzzylite's own FLL importer, and the two rule bases agree on a
//! grid of points within fuzzylite's sampling error (its centroid sampled
//! at 20 000 points here). Without libfuzzylite-dev it says so and passes
//! locally; in CI (`CI=true`) it must run.
use std::path::Path;

use fsmc_fuzzylite_bench::FllEngine;

#[test]
fn imported_fll_rule_bases_agree_with_fuzzylite() {
    if FllEngine::new("Engine: probe\n", 0).is_none() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must install libfuzzylite-dev (.ci/run)"
        );
        eprintln!("skipped: fuzzylite is not installed (apt-get install libfuzzylite-dev)");
        return;
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../dsl/tests/import");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "fll"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no .fll files in {}", dir.display());
    for path in files {
        let fll = std::fs::read_to_string(&path).unwrap();
        let name = path.to_string_lossy();
        let (_, text) = fsmc_dsl::import::import(&name, &fll).expect("imports");
        let loaded = fsmc_dsl::load_rule_base_str("imported", &text).expect("checks");
        let rb = &loaded.rule_bases[0];
        let mut engine = FllEngine::new(&fll, 20_000).expect("fuzzylite reads it");
        let (lo, hi) = (rb.input.range.min, rb.input.range.max);
        let rate = rb.rate.as_ref().map(|u| (u.range.min, u.range.max));
        let mut worst: f64 = 0.0;
        for k in 0..=20 {
            for l in 0..=if rate.is_some() { 20 } else { 0 } {
                let x = lo + (hi - lo) * k as f64 / 20.0;
                let (ours, theirs) = match rate {
                    None => (fsmc_dsl::fuzzy::eval(rb, x), engine.eval(&[x])),
                    Some((a, b)) => {
                        let y = a + (b - a) * l as f64 / 20.0;
                        (fsmc_dsl::fuzzy::eval2(rb, x, y), engine.eval(&[x, y]))
                    }
                };
                worst = worst.max((ours - theirs).abs());
            }
        }
        // Midpoint sampling of a piecewise-linear aggregate at 100 000
        // points: errors of order (range / 2e4)² per kink, far below 1e-6.
        assert!(worst < 1e-6, "{name}: fsmc and fuzzylite differ by {worst}");
        eprintln!("{name}: largest difference {worst:.2e}");
    }
}
