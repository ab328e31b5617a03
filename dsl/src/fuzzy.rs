//! Evaluation of a checked rule base (model.md §3.7), used by the checks
//! (sector condition, gaps, the `sat` lint). Codegen has its own kernels.

use crate::model::{Defuzzifier, RuleBase, Term};

/// Membership of `x` in `tri(a, b, c)`; a vertical edge (`a == b`) counts as 1.
pub fn membership(t: &Term, x: f64) -> f64 {
    if x < t.a || x > t.c {
        0.0
    } else if x <= t.b {
        if t.b == t.a {
            1.0
        } else {
            (x - t.a) / (t.b - t.a)
        }
    } else if t.c == t.b {
        1.0
    } else {
        (t.c - x) / (t.c - t.b)
    }
}

/// Σ μ_i(x) over the input terms.
pub fn total_membership(terms: &[Term], x: f64) -> f64 {
    terms.iter().map(|t| membership(t, x)).sum()
}

/// F(x): the defuzzified output for input `x`, clamped to the input universe.
/// Returns 0 when no rule fires (the checks reject such rule bases).
pub fn eval(rb: &RuleBase, x: f64) -> f64 {
    let x = x.clamp(rb.input.range.min, rb.input.range.max);
    let w: Vec<f64> = rb.input.terms.iter().map(|t| membership(t, x)).collect();
    match rb.defuzzifier {
        Defuzzifier::CenterOfAverage => {
            let (mut num, mut den) = (0.0, 0.0);
            for (i, wi) in w.iter().enumerate() {
                num += rb.output.terms[rb.rules[i]].b * wi;
                den += wi;
            }
            if den > 0.0 {
                num / den
            } else {
                0.0
            }
        }
        Defuzzifier::Centroid => centroid(rb, &w),
    }
}

/// Exact centroid over the output universe of `max_i min(w_i, μ_out(i)(y))`.
/// Between consecutive breakpoints (term corners, clip points and pairwise
/// crossings of the edges) the aggregate is linear, so each piece integrates
/// exactly.
fn centroid(rb: &RuleBase, w: &[f64]) -> f64 {
    let (lo, hi) = (rb.output.range.min, rb.output.range.max);
    // Strength of each output term (aggregation max over its rules).
    let mut strength = vec![0.0f64; rb.output.terms.len()];
    for (i, &o) in rb.rules.iter().enumerate() {
        strength[o] = strength[o].max(w[i]);
    }
    let active: Vec<(&Term, f64)> = rb
        .output
        .terms
        .iter()
        .zip(strength.iter().copied())
        .filter(|(_, s)| *s > 0.0)
        .collect();
    if active.is_empty() {
        return 0.0;
    }
    // Lines y ↦ p y + q that make up every clipped triangle.
    let mut lines: Vec<(f64, f64)> = Vec::new();
    let mut points = vec![lo, hi];
    for &(t, s) in &active {
        points.extend([t.a, t.b, t.c]);
        lines.push((0.0, s));
        if t.b > t.a {
            let p = 1.0 / (t.b - t.a);
            lines.push((p, -t.a * p));
        }
        if t.c > t.b {
            let p = -1.0 / (t.c - t.b);
            lines.push((p, -t.c * p));
        }
    }
    for i in 0..lines.len() {
        for j in i + 1..lines.len() {
            let (p1, q1) = lines[i];
            let (p2, q2) = lines[j];
            if p1 != p2 {
                points.push((q2 - q1) / (p1 - p2));
            }
        }
    }
    points.retain(|y| y.is_finite() && *y >= lo && *y <= hi);
    points.sort_by(f64::total_cmp);
    points.dedup();
    let mu = |y: f64| {
        active
            .iter()
            .map(|&(t, s)| membership(t, y).min(s))
            .fold(0.0, f64::max)
    };
    let (mut area, mut moment) = (0.0, 0.0);
    for pair in points.windows(2) {
        let (y0, y1) = (pair[0], pair[1]);
        let h = y1 - y0;
        if h <= 0.0 {
            continue;
        }
        // Linear on the open piece: extrapolate its end values from two
        // interior samples (vertical edges sit exactly on breakpoints).
        let (m1, m3) = (mu(y0 + 0.25 * h), mu(y0 + 0.75 * h));
        let slope = (m3 - m1) / (0.5 * h);
        let (f0, f1) = (m1 - 0.25 * h * slope, m3 + 0.25 * h * slope);
        area += 0.5 * (f0 + f1) * h;
        moment += h * (y0 * (2.0 * f0 + f1) + y1 * (f0 + 2.0 * f1)) / 6.0;
    }
    if area > 0.0 {
        moment / area
    } else {
        0.0
    }
}

/// Points where F and Σμ change shape: every input breakpoint inside the
/// universe, the universe ends, and 0.
pub fn breakpoints(rb: &RuleBase) -> Vec<f64> {
    let (lo, hi) = (rb.input.range.min, rb.input.range.max);
    let mut pts = vec![lo, hi, 0.0];
    for t in &rb.input.terms {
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
            output: u("u"),
            rules: (0..7).collect(),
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
        // model.md §3.7: with end triangles, centroid gives F(±1) = ±8/9.
        let rb = seven(Defuzzifier::Centroid);
        assert!(
            (eval(&rb, 1.0) - 8.0 / 9.0).abs() < 1e-12,
            "{}",
            eval(&rb, 1.0)
        );
        assert!((eval(&rb, -1.0) + 8.0 / 9.0).abs() < 1e-12);
        assert!(eval(&rb, 0.0).abs() < 1e-12);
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
