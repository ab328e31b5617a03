//! Two-input rule bases (docs/fuzzy.md): what the checker builds from a
//! table and from if-rules, and what the rule base evaluates to.
use std::path::Path;

use fsmc_dsl::fuzzy::{eval, eval2};
use fsmc_dsl::model::{Conjunction, Defuzzifier, RuleBase};

fn rule_bases() -> Vec<RuleBase> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/ok_two_input.fsmc");
    let loaded = fsmc_dsl::load_file(&path).expect("ok_two_input loads");
    assert!(loaded.warnings.is_empty(), "{}", loaded.warnings);
    loaded.model.rule_bases
}

fn named(name: &str) -> RuleBase {
    rule_bases()
        .into_iter()
        .find(|r| r.name == name)
        .expect("rule base")
}

#[test]
fn a_table_is_read_row_by_row() {
    let pd = named("pd");
    assert_eq!(
        (pd.and, pd.defuzzifier),
        (Conjunction::Min, Defuzzifier::Centroid)
    );
    let rate = pd.rate.as_ref().expect("two inputs");
    assert_eq!((pd.input.name.as_str(), rate.name.as_str()), ("s", "ds"));
    assert_eq!(pd.columns(), 7);
    // Row i (s), column j (ds): the consequent clamp(i + j − 3).
    for i in 0..7 {
        for j in 0..7 {
            assert_eq!(
                pd.rule(i, j),
                (i + j).saturating_sub(3).min(6),
                "({i}, {j})"
            );
        }
    }
}

#[test]
fn if_rules_in_any_order_fill_the_same_table() {
    let rb = named("pd_rules");
    assert_eq!(rb.and, Conjunction::Product);
    assert_eq!(rb.columns(), 3);
    for i in 0..7 {
        for j in 0..3 {
            let want = (i as isize + 2 * (j as isize - 1)).clamp(0, 6) as usize;
            assert_eq!(rb.rule(i, j), want, "({i}, {j})");
        }
    }
}

/// Product AND and centre of average over complementary partitions: F is
/// the bilinear interpolation of the output peaks over the grid of input
/// peaks.
#[test]
fn product_and_center_of_average_interpolate_bilinearly() {
    let rb = named("pd_rules");
    let rate = rb.rate.clone().unwrap();
    let xs: Vec<f64> = rb.input.terms.iter().map(|t| t.b).collect();
    let ys: Vec<f64> = rate.terms.iter().map(|t| t.b).collect();
    let peak = |i: usize, j: usize| rb.output.terms[rb.rule(i, j)].b;
    for k in 0..=40 {
        for l in 0..=40 {
            let (x, y) = (-1.0 + k as f64 / 20.0, -2.0 + l as f64 / 10.0);
            let i = xs.iter().rposition(|&p| p <= x).unwrap().min(xs.len() - 2);
            let j = ys.iter().rposition(|&p| p <= y).unwrap().min(ys.len() - 2);
            let (tx, ty) = (
                (x - xs[i]) / (xs[i + 1] - xs[i]),
                (y - ys[j]) / (ys[j + 1] - ys[j]),
            );
            let want = (1.0 - tx) * (1.0 - ty) * peak(i, j)
                + tx * (1.0 - ty) * peak(i + 1, j)
                + (1.0 - tx) * ty * peak(i, j + 1)
                + tx * ty * peak(i + 1, j + 1);
            let got = eval2(&rb, x, y);
            assert!(
                (got - want).abs() < 1e-12,
                "F({x}, {y}) = {got}, bilinear {want}"
            );
        }
    }
    // Inputs clamp to their universes.
    assert_eq!(eval2(&rb, 5.0, 9.0), eval2(&rb, 1.0, 2.0));
}

/// With ṡ on the peak of one rate term only that column fires, so a min-AND
/// centroid rule base is the one-input rule base of that column, bit for bit.
#[test]
fn on_a_rate_peak_the_centroid_is_the_one_input_centroid_of_that_column() {
    let pd = named("pd");
    let rate = pd.rate.clone().unwrap();
    for (j, term) in rate.terms.iter().enumerate() {
        let column = RuleBase {
            rate: None,
            rules: (0..7).map(|i| pd.rule(i, j)).collect(),
            ..pd.clone()
        };
        for k in 0..=200 {
            let x = -1.0 + k as f64 / 100.0;
            assert_eq!(
                eval2(&pd, x, term.b).to_bits(),
                eval(&column, x).to_bits(),
                "column {j}, s = {x}"
            );
        }
    }
}

/// Odd tables give odd functions, with either AND and defuzzifier. A
/// monotone table gives a monotone F with product AND and centre of average
/// (a bilinear interpolation of monotone values); with min AND and centroid
/// F dips where the clip height of a repeated consequent falls between two
/// peaks (docs/fuzzy.md): measured here, not assumed away.
#[test]
fn odd_tables_are_odd_and_monotone_tables_nearly_monotone() {
    // Measured: 0 for pd_rules, 0.0041 for pd on this grid.
    for (name, dip_bound) in [("pd_rules", 1e-12), ("pd", 0.005)] {
        let rb = named(name);
        let rate = rb.rate.clone().unwrap();
        let (ylo, yhi) = (rate.range.min, rate.range.max);
        let mut dip: f64 = 0.0;
        for k in 0..=100 {
            for l in 0..=100 {
                let (x, y) = (-1.0 + k as f64 / 50.0, ylo + (yhi - ylo) * l as f64 / 100.0);
                let f = eval2(&rb, x, y);
                if name == "pd" {
                    assert!(
                        (f + eval2(&rb, -x, -y)).abs() < 1e-12,
                        "{name} odd at ({x}, {y})"
                    );
                }
                dip = dip
                    .max(f - eval2(&rb, x + 0.005, y))
                    .max(f - eval2(&rb, x, y + 0.005 * (yhi - ylo)));
            }
        }
        assert!(dip <= dip_bound, "{name}: F falls by {dip} somewhere");
        if name == "pd" {
            assert!(dip > 1e-6, "min/centroid dips (measured {dip})");
        }
    }
}
