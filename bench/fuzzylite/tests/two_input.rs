//! fsmc's two-input rule bases against fuzzylite on the same rule base (the
//! 7 × 7 PD table, `pd`): min AND and the exact centroid (the compiled
//! `fuzzy::rule_cells` table, its closed form within rounding of the sweep
//! over all 49 rules and its cells replaying the sweep bit for bit) against
//! fuzzylite's Mamdani min/max centroid sampled at 20 000 points, within
//! that sampling error; product AND and centre of average (the compiled
//! `fuzzy::bilinear` table) against fuzzylite's Takagi–Sugeno weighted
//! average, within rounding. On a grid through every peak and between
//! them. Without libfuzzylite-dev it says so and passes locally; in CI
//! (`CI=true`) it must run.
use fsmc_dsl::model::{Conjunction, Defuzzifier};
use fsmc_fuzzylite_bench::{pd, pd_tables, Fuzzylite, Kind};
use fsmc_runtime::fuzzy;

const RESOLUTION: i32 = 20_000;

fn skipped() -> bool {
    if Fuzzylite::AVAILABLE {
        return false;
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "CI must install libfuzzylite-dev (.ci/run)"
    );
    eprintln!("skipped: fuzzylite is not installed (apt-get install libfuzzylite-dev)");
    true
}

/// 61 × 61 points on [-1, 1]²: every peak (a multiple of 1/3) and the
/// points a ninth of a cell apart between them.
fn grid() -> Vec<(f64, f64)> {
    let g: Vec<f64> = (0..=60).map(|k| -1.0 + k as f64 / 30.0).collect();
    g.iter()
        .flat_map(|&x| g.iter().map(move |&y| (x, y)))
        .collect()
}

/// fuzzylite's centroid is the midpoint rule with `RESOLUTION` samples over
/// the output range [-1, 1], step `d = 2 / RESOLUTION`, on an aggregate
/// that is piecewise linear: exact on each sample interval free of kinks,
/// and off by at most `Δm·d²/8` on one with a kink where the slope changes
/// by Δm. Here at most 4 rules fire (complementary partitions), so the
/// aggregate has at most 16 clip knots and 16 crossings, each a slope change
/// of at most 1/(1/3) + 1/(1/3) = 6: the area is off by at most
/// `32·6·d²/8 = 24 d²`, the moment (|y| ≤ 1) as much, the centroid by at
/// most `(24 + 24) d² / A`. With min AND one rule fires at ≥ 1/2 (a term of
/// each input has μ ≥ 1/2), whose consequent clipped at 1/2 (half of it, at
/// an end of the range) has area ≥ 1/8: `A ≥ 1/8`.
fn sampling_error() -> f64 {
    let d = 2.0 / RESOLUTION as f64;
    48.0 * d * d / 0.125
}

#[test]
fn centroid_agrees_with_fuzzylite_within_its_sampling_error() {
    if skipped() {
        return;
    }
    let rb = pd(Conjunction::Min, Defuzzifier::Centroid);
    let (_, cells) = pd_tables();
    assert_eq!(
        cells[1],
        fuzzy::RULE_CELLS_PARTITION_CENTROID,
        "the closed form"
    );
    // The same cells with the sweep's centroid (defuzz 1): its bits.
    let mut sweep_cells = cells.clone();
    sweep_cells[1] = 1.0;
    // The closed form is exact to rounding, by other operations than the
    // sweep's (closed_form2::TOLERANCE of the output scale, 1 here).
    let tol = fsmc_codegen::closed_form2::TOLERANCE;
    let mut fl = Fuzzylite::from_rule_base(
        Kind::Centroid {
            resolution: RESOLUTION,
        },
        &rb,
    )
    .expect("fuzzylite builds the PD engine");
    let mut worst: f64 = 0.0;
    for (x, y) in grid() {
        let ours = fuzzy::rule_cells(x, y, &cells);
        let sweep = fsmc_dsl::fuzzy::eval2(&rb, x, y);
        let replayed = fuzzy::rule_cells(x, y, &sweep_cells);
        assert_eq!(
            replayed.to_bits(),
            sweep.to_bits(),
            "({x}, {y}): {replayed} != {sweep}"
        );
        assert!(
            (ours - sweep).abs() <= tol,
            "({x}, {y}): closed form {ours}, sweep {sweep}"
        );
        let theirs = fl.eval2(x, y);
        worst = worst.max((ours - theirs).abs());
        assert!(
            (ours - theirs).abs() <= sampling_error(),
            "({x}, {y}): fsmc {ours}, fuzzylite {theirs} (bound {:.1e})",
            sampling_error()
        );
    }
    eprintln!(
        "min / centroid: largest difference to fuzzylite at {RESOLUTION} samples {worst:.2e} (bound {:.1e})",
        sampling_error()
    );
}

#[test]
fn centre_of_average_agrees_with_fuzzylite_weighted_average() {
    if skipped() {
        return;
    }
    let rb = pd(Conjunction::Product, Defuzzifier::CenterOfAverage);
    let (bilinear, _) = pd_tables();
    let mut fl =
        Fuzzylite::from_rule_base(Kind::WeightedAverage, &rb).expect("fuzzylite builds it");
    let mut worst: f64 = 0.0;
    for (x, y) in grid() {
        let (ours, theirs) = (fuzzy::bilinear(x, y, &bilinear), fl.eval2(x, y));
        worst = worst.max((ours - theirs).abs());
    }
    // The same Σ w·c / Σ w, summed in another order: rounding only.
    assert!(worst <= 1e-14, "largest difference {worst:e}");
    eprintln!("product / centre of average: largest difference to fuzzylite {worst:.2e}");
}
