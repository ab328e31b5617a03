//! The closed form of a rule base against the runtime's exact sweeps, which
//! stay the reference (issue 13): random valid one-input rule bases with
//! triangular terms, both defuzzifiers, error ≤ 1e-12 of the output magnitude
//! (`max |y|` over the output universe / the consequent peaks: F is a
//! weighted mean of such values, and the sweep itself rounds at that scale) —
//! or the sweep's own resolution where a random input edge is so narrow that
//! the sweep is coarser than that (`reference_resolution`).
use crate::common;

use fsmc_codegen::closed_form::{build, output_scale, reference, reference_resolution, Defuzz};
use fsmc_runtime::fuzzy::{closed_form, CLOSED_FORM_HEADER};
use proptest::prelude::*;

/// A valid rule base: input terms whose supports cover [-1, 1] (so some rule
/// fires everywhere), arbitrary consequents inside the output universe.
#[derive(Debug, Clone)]
struct RuleBase {
    input: Vec<[f64; 3]>,
    consequents: Vec<[f64; 3]>,
    lo: f64,
    hi: f64,
}

/// `a ≤ b ≤ c` with `a < c` (the spec checker's E030); possibly a shoulder,
/// possibly reaching past the universe.
fn triangle_in(lo: f64, hi: f64) -> impl Strategy<Value = [f64; 3]> {
    (0.0..=1.0f64, 0.02..1.0f64, 0.02..1.0f64, 0u8..4).prop_map(move |(p, l, r, shoulder)| {
        let b = lo + p * (hi - lo);
        let half = 0.5 * (hi - lo);
        let a = if shoulder == 1 { b } else { b - l * half };
        let c = if shoulder == 2 { b } else { b + r * half };
        [a, b, c]
    })
}

fn rule_base() -> impl Strategy<Value = RuleBase> {
    (2usize..=9, -3.0..-0.1f64, 0.1..3.0f64).prop_flat_map(|(n, lo, hi)| {
        (
            prop::collection::vec((0.0..1.0f64, 0.05..1.0f64, 0.05..1.0f64), n),
            prop::collection::vec(triangle_in(lo, hi), n),
            Just(lo),
            Just(hi),
        )
            .prop_map(|(raw, consequents, lo, hi)| {
                // Sorted peaks from -1 to 1; each term reaches past its
                // neighbours' peaks by a random fraction, so the supports cover.
                let n = raw.len();
                let mut peaks: Vec<f64> = raw.iter().map(|r| -1.0 + 2.0 * r.0).collect();
                peaks.sort_by(|a, b| a.total_cmp(b));
                peaks[0] = -1.0;
                peaks[n - 1] = 1.0;
                let input = (0..n)
                    .map(|i| {
                        let b = peaks[i];
                        let a = if i == 0 {
                            -1.0 - raw[i].1
                        } else {
                            b - (b - peaks[i - 1]) * (1.0 + raw[i].1)
                        };
                        let c = if i == n - 1 {
                            1.0 + raw[i].2
                        } else {
                            b + (peaks[i + 1] - b) * (1.0 + raw[i].2)
                        };
                        [a, b, c]
                    })
                    .collect();
                RuleBase {
                    input,
                    consequents,
                    lo,
                    hi,
                }
            })
    })
}

fn check(rb: &RuleBase, d: Defuzz<'_>, xs: &[f64]) -> Result<(), TestCaseError> {
    let table = build(&rb.input, -1.0, 1.0, d);
    prop_assert!(table.is_some(), "no closed form for {rb:?}");
    let table = table.unwrap();
    // 1e-12 of the output magnitude, or the sweep's own resolution (x64)
    // where an input edge is so narrow that the sweep rounds coarser.
    let tol = output_scale(d) * 1e-12f64.max(64.0 * reference_resolution(&rb.input, -1.0, 1.0));
    let n = table[0] as usize;
    let knots = &table[CLOSED_FORM_HEADER..CLOSED_FORM_HEADER + n + 1];
    for &x in xs.iter().chain(knots) {
        let got = closed_form(x, &table);
        let want = reference(x, &rb.input, d);
        prop_assert!(
            (got - want).abs() <= tol,
            "x = {x}: closed form {got}, sweep {want} ({d:?})"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn center_of_average_closed_form_matches_sweep(
        rb in rule_base(),
        xs in prop::collection::vec(-1.0..=1.0f64, 200),
    ) {
        let peaks: Vec<f64> = rb.consequents.iter().map(|t| t[1]).collect();
        check(&rb, Defuzz::CenterOfAverage { peaks: &peaks }, &xs)?;
    }

    #[test]
    fn centroid_closed_form_matches_sweep(
        rb in rule_base(),
        xs in prop::collection::vec(-1.0..=1.0f64, 200),
    ) {
        check(&rb, Defuzz::Centroid { consequents: &rb.consequents, lo: rb.lo, hi: rb.hi }, &xs)?;
    }
}

/// A centroid rule base lowers to its closed form, and
/// no centroid sweep is left in the step.
#[test]
fn centroid_rule_base_lowers_to_its_closed_form() {
    use fsmc_codegen::ir::{Fuzzy, Op};
    use fsmc_dsl::model::{Allocation, Defuzzifier, RollReference, SwitchingLaw};
    let mut m = common::aerosonde_fsmc();
    let mut rule_base = m.rule_bases[0].clone();
    rule_base.defuzzifier = Defuzzifier::Centroid;
    m.options.allocation = Allocation::Thesis;
    m.options.roll_reference = RollReference::Trajectory;
    for s in &mut m.surfaces {
        s.law = SwitchingLaw::Fuzzy {
            rule_base: Box::new(rule_base.clone()),
            scale: 1.0,
            rate: None,
        };
    }
    let p = fsmc_codegen::lower(&m).expect("lowers");
    let closed = p
        .insts
        .iter()
        .filter(|i| matches!(i.op, Op::Fuzzy(Fuzzy::ClosedForm { .. }, _)))
        .count();
    let sweeps = p
        .insts
        .iter()
        .filter(|i| matches!(i.op, Op::Fuzzy(Fuzzy::Centroid { .. }, _)))
        .count();
    assert!(closed >= 1, "no closed form in the lowered program");
    assert_eq!(sweeps, 0, "a centroid sweep is left in the step");
}

/// Many pieces (fifteen terms under the centroid) and few (seven under the
/// centre of average) both match the sweep: the binary search over the
/// knots finds every piece.
#[test]
fn few_and_many_pieces_match_the_sweep() {
    let terms = |n: usize| -> Vec<[f64; 3]> {
        let w = 2.0 / (n - 1) as f64;
        (0..n)
            .map(|i| {
                let b = -1.0 + i as f64 * w;
                [b - w, b, b + w]
            })
            .collect()
    };
    let (seven, fifteen) = (terms(7), terms(15));
    let peaks: Vec<f64> = seven.iter().map(|t| t[1]).collect();
    let cases = [
        (&seven, Defuzz::CenterOfAverage { peaks: &peaks }, 6),
        (
            &fifteen,
            Defuzz::Centroid {
                consequents: &fifteen,
                lo: -1.0,
                hi: 1.0,
            },
            17,
        ),
    ];
    for (input, d, at_least) in cases {
        let table = build(input, -1.0, 1.0, d).expect("closed form builds");
        let n = table[0] as usize;
        assert!(n >= at_least, "{n} pieces");
        for k in 0..=4000 {
            let x = -1.0 + k as f64 / 2000.0;
            let (got, want) = (closed_form(x, &table), reference(x, input, d));
            assert!(
                (got - want).abs() <= 1e-12,
                "{n} pieces, x = {x}: {got} vs {want}"
            );
        }
    }
}
