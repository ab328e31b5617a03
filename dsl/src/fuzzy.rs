//! Evaluation of a checked rule base (docs/model.md §3.7), used by the checks
//! (sector condition, gaps, the `sat` lint). It hands the rule base to the
//! kernels of [`fsmc_runtime::fuzzy`], the ones generated code and the
//! interpreter call, so the checks judge the very function that flies: one
//! membership, one centre of average, one centroid algorithm.

use fsmc_runtime::fuzzy as kernel;

use crate::model::{Conjunction, Defuzzifier, RuleBase, Term, Universe};

/// `[a, b, c]` of a term, the kernels' layout.
fn corners(t: &Term) -> [f64; 3] {
    [t.a, t.b, t.c]
}

/// Membership of `x` in `tri(a, b, c)`; a vertical edge (`a == b`) counts as 1.
pub fn membership(t: &Term, x: f64) -> f64 {
    kernel::membership(x, &corners(t))
}

/// Σ μ_i(x) over the input terms.
pub fn total_membership(terms: &[Term], x: f64) -> f64 {
    terms.iter().map(|t| membership(t, x)).sum()
}

/// F(x): the defuzzified output for input `x`, clamped to the input universe.
/// Returns 0 when no rule fires (the checks reject such rule bases).
pub fn eval(rb: &RuleBase, x: f64) -> f64 {
    let x = x.clamp(rb.input.range.min, rb.input.range.max);
    let input: Vec<[f64; 3]> = rb.input.terms.iter().map(corners).collect();
    // Rule i maps input term i to output term rules[i].
    let consequent = |&o: &usize| &rb.output.terms[o];
    match rb.defuzzifier {
        Defuzzifier::CenterOfAverage => {
            let peaks: Vec<f64> = rb.rules.iter().map(|o| consequent(o).b).collect();
            kernel::center_of_average(x, &input, &peaks)
        }
        Defuzzifier::Centroid => {
            let cons: Vec<[f64; 3]> = rb.rules.iter().map(|o| corners(consequent(o))).collect();
            kernel::centroid(x, &input, &cons, rb.output.range.min, rb.output.range.max)
        }
    }
}

/// F(x, y) of a rule base, each input clamped to its universe: a two-input
/// rule base's rule (i, j) fires with `and(μ_i(x), ν_j(y))`, then the
/// defuzzifier of one input runs over all fired rules (docs/fuzzy.md). With
/// one input, `y` is ignored and this is [`eval`].
pub fn eval2(rb: &RuleBase, x: f64, y: f64) -> f64 {
    let Some(rate) = &rb.rate else {
        return eval(rb, x);
    };
    let x = x.clamp(rb.input.range.min, rb.input.range.max);
    let y = y.clamp(rate.range.min, rate.range.max);
    let mut strengths = Vec::with_capacity(rb.rules.len());
    for s in &rb.input.terms {
        let mu = membership(s, x);
        for r in &rate.terms {
            let nu = membership(r, y);
            strengths.push(match rb.and {
                Conjunction::Min => mu.min(nu),
                Conjunction::Product => mu * nu,
            });
        }
    }
    let consequent = |&o: &usize| &rb.output.terms[o];
    match rb.defuzzifier {
        Defuzzifier::CenterOfAverage => {
            let peaks: Vec<f64> = rb.rules.iter().map(|o| consequent(o).b).collect();
            kernel::center_of_average_of_strengths(&strengths, &peaks)
        }
        Defuzzifier::Centroid => {
            let cons: Vec<[f64; 3]> = rb.rules.iter().map(|o| corners(consequent(o))).collect();
            let (lo, hi) = (rb.output.range.min, rb.output.range.max);
            kernel::centroid_of_strengths(&strengths, &cons, lo, hi)
        }
    }
}

/// True when the terms of `u` form a complementary partition of its range:
/// each peak is its neighbours' feet and the end peaks sit on the range's
/// ends, so Σμ = 1 everywhere and at most two neighbours fire.
pub fn complementary(u: &Universe) -> bool {
    let t = &u.terms;
    !t.is_empty()
        && t[0].b == u.range.min
        && t[t.len() - 1].b == u.range.max
        && t.windows(2).all(|w| w[0].c == w[1].b && w[1].a == w[0].b)
}

/// `Some(λ)` when a two-input rule base is exactly `g(s + λ·ṡ)`: with
/// product AND, centre of average and complementary partitions, F is the
/// bilinear interpolation of the output peaks over the grid of input peaks
/// (Σμ = Σν = 1), and a bilinear patch is a function of `s + λ·ṡ` exactly
/// when its twist is 0 and its gradient is parallel to `(1, λ)`; one λ for
/// every cell makes F constant along every line `s + λ·ṡ = const` of the
/// (convex) domain. `None` otherwise, also for min AND or centroid (not
/// decided) and for a constant table.
pub fn reduces_to_sum(rb: &RuleBase) -> Option<f64> {
    let rate = rb.rate.as_ref()?;
    if rb.and != Conjunction::Product
        || rb.defuzzifier != Defuzzifier::CenterOfAverage
        || !complementary(&rb.input)
        || !complementary(rate)
    {
        return None;
    }
    let xs: Vec<f64> = rb.input.terms.iter().map(|t| t.b).collect();
    let ys: Vec<f64> = rate.terms.iter().map(|t| t.b).collect();
    let v = |i: usize, j: usize| rb.output.terms[rb.rule(i, j)].b;
    let span = rb.output.range.max - rb.output.range.min;
    let tol = 1e-12 * span;
    let mut lambda: Option<f64> = None;
    let mut gradients = Vec::new();
    for i in 0..xs.len() - 1 {
        for j in 0..ys.len() - 1 {
            let twist = v(i, j) - v(i + 1, j) - v(i, j + 1) + v(i + 1, j + 1);
            if twist.abs() > tol {
                return None;
            }
            let bx = (v(i + 1, j) - v(i, j)) / (xs[i + 1] - xs[i]);
            let cy = (v(i, j + 1) - v(i, j)) / (ys[j + 1] - ys[j]);
            if lambda.is_none() && bx.abs() > tol {
                lambda = Some(cy / bx);
            }
            gradients.push((bx, cy));
        }
    }
    let lambda = lambda?;
    let scale = span / (xs[xs.len() - 1] - xs[0]).min(ys[ys.len() - 1] - ys[0]);
    gradients
        .iter()
        .all(|&(bx, cy)| (cy - lambda * bx).abs() <= 1e-12 * scale.max(1.0) * (1.0 + lambda.abs()))
        .then_some(lambda)
}

/// Points where F and Σμ change shape: every input breakpoint inside the
/// universe, the universe ends, and 0.
pub fn breakpoints(rb: &RuleBase) -> Vec<f64> {
    breakpoints_of(&rb.input)
}

/// [`breakpoints`] of one universe.
pub fn breakpoints_of(u: &Universe) -> Vec<f64> {
    let (lo, hi) = (u.range.min, u.range.max);
    let mut pts = vec![lo, hi, 0.0];
    for t in &u.terms {
        pts.extend([t.a, t.b, t.c]);
    }
    pts.retain(|x| *x >= lo && *x <= hi);
    pts.sort_by(f64::total_cmp);
    pts.dedup();
    pts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Interval, Universe};

    fn even(n: usize) -> Vec<Term> {
        let h = 2.0 / (n - 1) as f64;
        (0..n)
            .map(|i| {
                let b = -1.0 + h * i as f64;
                Term {
                    name: format!("T{i}"),
                    a: b - h,
                    b,
                    c: b + h,
                }
            })
            .collect()
    }

    fn seven(defuzzifier: Defuzzifier) -> RuleBase {
        let u = |name: &str| Universe {
            name: name.into(),
            range: Interval::new(-1.0, 1.0),
            terms: even(7),
        };
        RuleBase {
            name: "seven".into(),
            input: u("s"),
            rate: None,
            output: u("u"),
            rules: (0..7).collect(),
            and: Conjunction::Min,
            defuzzifier,
        }
    }

    #[test]
    fn center_of_average_is_identity_for_even_identity_rules() {
        let rb = seven(Defuzzifier::CenterOfAverage);
        for i in -100..=100 {
            let x = i as f64 / 100.0;
            assert!(
                (eval(&rb, x) - x).abs() < 1e-12,
                "F({x}) = {}",
                eval(&rb, x)
            );
        }
        assert_eq!(eval(&rb, 5.0), 1.0);
    }

    #[test]
    fn centroid_at_the_universe_end_is_eight_ninths() {
        // docs/model.md §3.7: with end triangles, centroid gives F(±1) = ±8/9.
        let rb = seven(Defuzzifier::Centroid);
        assert!(
            (eval(&rb, 1.0) - 8.0 / 9.0).abs() < 1e-12,
            "{}",
            eval(&rb, 1.0)
        );
        assert!((eval(&rb, -1.0) + 8.0 / 9.0).abs() < 1e-12);
        assert!(eval(&rb, 0.0).abs() < 1e-12);
    }

    /// F through the runtime's centroid against a fine midpoint-rule
    /// integration of the definition, on pseudo-random explicit triangles,
    /// inputs and a reversed rule order (so the rule mapping is exercised).
    #[test]
    fn centroid_matches_numerical_integration() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut triangle = |i: usize, spread: f64| {
            let b = -spread + 2.0 * spread * rnd();
            let a = b - if rnd() < 0.2 { 0.0 } else { rnd() };
            let c = b + if rnd() < 0.2 { 0.0 } else { rnd() } + 1e-3;
            (
                Term {
                    name: format!("T{i}"),
                    a,
                    b,
                    c,
                },
                -1.0 + 2.0 * rnd(),
            )
        };
        for _ in 0..200 {
            let n = 1 + (3.0 * (1.0 + triangle(0, 1.0).1)) as usize;
            let mut rb = seven(Defuzzifier::Centroid);
            rb.output.terms = (0..n).map(|i| triangle(i, 1.5).0).collect();
            rb.input.terms = (0..n).map(|i| triangle(i, 1.0).0).collect();
            rb.rules = (0..n).rev().collect();
            let x = triangle(0, 1.0).1;
            let w: Vec<f64> = rb.input.terms.iter().map(|t| membership(t, x)).collect();
            let got = eval(&rb, x);
            // Midpoint cells between the term corners, so every vertical
            // edge falls on a cell boundary (only the kinks cost accuracy).
            let mut corners = vec![-1.0, 1.0];
            for t in &rb.output.terms {
                corners.extend([t.a, t.b, t.c].into_iter().filter(|v| v.abs() < 1.0));
            }
            corners.sort_by(f64::total_cmp);
            let (mut area, mut moment) = (0.0, 0.0);
            for span in corners.windows(2) {
                let m = 2_000;
                let h = (span[1] - span[0]) / m as f64;
                for k in 0..m {
                    let y = span[0] + h * (k as f64 + 0.5);
                    let mu = rb
                        .rules
                        .iter()
                        .zip(&w)
                        .map(|(&o, s)| membership(&rb.output.terms[o], y).min(*s))
                        .fold(0.0, f64::max);
                    area += mu * h;
                    moment += mu * y * h;
                }
            }
            let want = if area > 0.0 { moment / area } else { 0.0 };
            assert!(
                (got - want).abs() < 1e-6,
                "got {got}, want {want} at x = {x} for {:?} {w:?}",
                rb.output.terms
            );
        }
    }

    #[test]
    fn centroid_of_a_single_clipped_triangle_is_its_peak_when_symmetric() {
        let mut rb = seven(Defuzzifier::Centroid);
        rb.input.terms = vec![Term {
            name: "A".into(),
            a: -2.0,
            b: 0.0,
            c: 2.0,
        }];
        rb.output.terms = vec![Term {
            name: "A".into(),
            a: -0.5,
            b: 0.25,
            c: 1.0,
        }];
        rb.rules = vec![0];
        for x in [-0.9, -0.3, 0.0, 0.5] {
            assert!((eval(&rb, x) - 0.25).abs() < 1e-12);
        }
    }
}
