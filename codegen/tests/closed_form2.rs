//! The compiled two-input rule bases against the reference
//! (`fsmc_dsl::fuzzy::eval2`, the exact sweeps over every rule): random
//! valid rule bases, both conjunctions and both defuzzifiers, terms
//! complementary or overlapping, the end peaks at the universe's ends or
//! inside it (the outer halves cut); the cell tables that replay the sweep
//! agree bit for bit, the bilinear one and the closed-form centroid (output
//! terms a complementary partition) within 1e-12 of the output magnitude:
//! they compute the same exact value with other roundings than the sweep.
use fsmc_codegen::closed_form2::{build, output_scale, Table2};
use fsmc_dsl::fuzzy::eval2;
use fsmc_dsl::model::{Conjunction, Defuzzifier, Interval, RuleBase, Term, Universe};
use proptest::prelude::*;

fn universe(name: &str, lo: f64, hi: f64, terms: Vec<[f64; 3]>) -> Universe {
    Universe {
        name: name.into(),
        range: Interval { min: lo, max: hi },
        terms: terms
            .into_iter()
            .enumerate()
            .map(|(i, [a, b, c])| Term {
                name: format!("T{i}"),
                a,
                b,
                c,
            })
            .collect(),
    }
}

/// Terms over `[lo, hi]` with sorted peaks from `lo` to `hi`: complementary
/// (feet at the neighbours' peaks) or each reaching past its neighbours by
/// a random fraction, so the supports cover and up to three overlap.
fn partition(lo: f64, hi: f64) -> impl Strategy<Value = Vec<[f64; 3]>> {
    (2usize..=7).prop_flat_map(move |n| {
        (
            prop::collection::vec((0.0..1.0f64, 0.0..0.6f64, 0.0..0.6f64), n),
            any::<bool>(),
            prop_oneof![Just((0.0, 0.0)), (0.0..0.4f64, 0.0..0.4f64)],
        )
            .prop_map(move |(raw, complementary, (cut_lo, cut_hi))| {
                let mut peaks: Vec<f64> = raw.iter().map(|r| lo + (hi - lo) * r.0).collect();
                peaks.sort_by(f64::total_cmp);
                // The end peaks at the universe's ends, or inside it with
                // the universe cutting the outer halves (feet 0.5 out).
                peaks[0] = lo + cut_lo;
                peaks[n - 1] = hi - cut_hi;
                peaks.retain(|&p| p >= lo + cut_lo && p <= hi - cut_hi);
                peaks.dedup();
                if peaks.len() < 2 {
                    peaks = vec![lo, hi];
                }
                let n = peaks.len();
                let reach = |k: f64| if complementary { 1.0 } else { 1.0 + k };
                (0..n)
                    .map(|i| {
                        let b = peaks[i];
                        let a = if i == 0 {
                            b - 0.5
                        } else {
                            b - (b - peaks[i - 1]) * reach(raw[i].1)
                        };
                        let c = if i == n - 1 {
                            b + 0.5
                        } else {
                            b + (peaks[i + 1] - b) * reach(raw[i].2)
                        };
                        [a, b, c]
                    })
                    .collect()
            })
    })
}

fn rule_base() -> impl Strategy<Value = RuleBase> {
    (
        partition(-1.0, 1.0),
        partition(-2.0, 0.5),
        partition(-1.0, 1.0),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_flat_map(|(s, r, out, product, centroid)| {
            let cells = s.len() * r.len();
            let outputs = out.len();
            (
                Just((s, r, out, product, centroid)),
                prop::collection::vec(0..outputs, cells),
            )
        })
        .prop_map(|((s, r, out, product, centroid), rules)| RuleBase {
            name: "pd".into(),
            input: universe("s", -1.0, 1.0, s),
            rate: Some(universe("ds", -2.0, 0.5, r)),
            output: universe("u", -1.0, 1.0, out),
            rules,
            and: if product {
                Conjunction::Product
            } else {
                Conjunction::Min
            },
            defuzzifier: if centroid {
                Defuzzifier::Centroid
            } else {
                Defuzzifier::CenterOfAverage
            },
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn compiled_two_input_rule_bases_match_the_rules(
        rb in rule_base(),
        at in prop::collection::vec((-1.2..=1.2f64, -2.2..=0.7f64), 100),
    ) {
        let table = build(&rb);
        // Terms overlapping so much that more rules fire at once than the
        // kernel holds are refused, not compiled wrong.
        prop_assume!(!matches!(&table, Err(e) if e.contains("at once")));
        let table = table.map_err(TestCaseError::fail)?;
        // The closed-form centroid: output terms a complementary partition
        // (feet at the neighbours' peaks; the generator's peaks are inside
        // the universe). Exact to rounding like the bilinear form, by other
        // operations than the sweep's; every other table replays the sweep.
        let out = &rb.output.terms;
        let partition = rb.defuzzifier == Defuzzifier::Centroid
            && (1..out.len()).all(|i| out[i].a == out[i - 1].b && out[i - 1].c == out[i].b);
        let tol = match &table {
            Table2::Bilinear(_) => 1e-12 * output_scale(&rb),
            Table2::RuleCells(t) => {
                prop_assert_eq!(t[1] == 2.0, partition, "closed-form centroid flag");
                if partition { 1e-12 * output_scale(&rb) } else { 0.0 }
            }
        };
        for (x, y) in at {
            let (got, want) = (table.eval(&rb, x, y), eval2(&rb, x, y));
            prop_assert!((got - want).abs() <= tol, "({x}, {y}): {got} vs {want}, {table:?}");
        }
    }
}

/// The forms chosen: bilinear only for product, centre of average and
/// complementary partitions.
#[test]
fn bilinear_only_for_product_center_of_average() {
    let even = |lo: f64, hi: f64| {
        let peak = |i: i32| lo + (hi - lo) * f64::from(i) / 6.0;
        (0..7)
            .map(|i| [peak(i - 1), peak(i), peak(i + 1)])
            .collect::<Vec<_>>()
    };
    let mut rb = RuleBase {
        name: "pd".into(),
        input: universe("s", -1.0, 1.0, even(-1.0, 1.0)),
        rate: Some(universe("ds", -1.0, 1.0, even(-1.0, 1.0))),
        output: universe("u", -1.0, 1.0, even(-1.0, 1.0)),
        rules: (0..49usize)
            .map(|k| (k / 7 + k % 7).saturating_sub(3).min(6))
            .collect(),
        and: Conjunction::Product,
        defuzzifier: Defuzzifier::CenterOfAverage,
    };
    assert!(matches!(build(&rb), Ok(Table2::Bilinear(_))));
    rb.and = Conjunction::Min;
    assert!(matches!(build(&rb), Ok(Table2::RuleCells(_))));
    rb.defuzzifier = Defuzzifier::Centroid;
    assert!(matches!(build(&rb), Ok(Table2::RuleCells(_))));
}
