//! Evaluation of a checked rule base (docs/model.md §3.7), used by the checks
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
/// Each clipped triangle is a trapezoid, i.e. a few linear pieces; their
/// upper envelope is built by merging one trapezoid at a time, then every
/// linear piece integrates exactly. Values at single points (vertical edges)
/// do not matter to the integrals, so pieces are open intervals.
fn centroid(rb: &RuleBase, w: &[f64]) -> f64 {
    let (lo, hi) = (rb.output.range.min, rb.output.range.max);
    // Strength of each output term (aggregation max over its rules).
    let mut strength = vec![0.0f64; rb.output.terms.len()];
    for (i, &o) in rb.rules.iter().enumerate() {
        strength[o] = strength[o].max(w[i]);
    }
    let mut envelope = vec![Piece {
        y0: lo,
        y1: hi,
        p: 0.0,
        q: 0.0,
    }];
    for (t, &s) in rb.output.terms.iter().zip(&strength) {
        if s > 0.0 {
            envelope = upper_envelope(&envelope, &trapezoid(t, s.min(1.0), lo, hi));
        }
    }
    let (mut area, mut moment) = (0.0, 0.0);
    for pc in &envelope {
        let h = pc.y1 - pc.y0;
        if h <= 0.0 {
            continue;
        }
        let (f0, f1) = (pc.p * pc.y0 + pc.q, pc.p * pc.y1 + pc.q);
        area += 0.5 * (f0 + f1) * h;
        moment += h * (pc.y0 * (2.0 * f0 + f1) + pc.y1 * (f0 + 2.0 * f1)) / 6.0;
    }
    if area > 0.0 {
        moment / area
    } else {
        0.0
    }
}

/// `p·y + q` on the open interval `(y0, y1)`.
#[derive(Clone, Copy, Debug)]
struct Piece {
    y0: f64,
    y1: f64,
    p: f64,
    q: f64,
}

impl Piece {
    fn at(&self, y: f64) -> f64 {
        self.p * y + self.q
    }
}

/// `min(s, tri(a, b, c))` over `[lo, hi]` as contiguous linear pieces.
fn trapezoid(t: &Term, s: f64, lo: f64, hi: f64) -> Vec<Piece> {
    let ya = t.a + s * (t.b - t.a);
    let yc = t.c - s * (t.c - t.b);
    let rise = if t.b > t.a {
        (1.0 / (t.b - t.a), -t.a / (t.b - t.a))
    } else {
        (0.0, s)
    };
    let fall = if t.c > t.b {
        (-1.0 / (t.c - t.b), t.c / (t.c - t.b))
    } else {
        (0.0, s)
    };
    let parts = [
        (f64::NEG_INFINITY, t.a, (0.0, 0.0)),
        (t.a, ya, rise),
        (ya, yc, (0.0, s)),
        (yc, t.c, fall),
        (t.c, f64::INFINITY, (0.0, 0.0)),
    ];
    let mut out = Vec::with_capacity(5);
    for (y0, y1, (p, q)) in parts {
        let (y0, y1) = (y0.max(lo), y1.min(hi));
        if y1 > y0 {
            out.push(Piece { y0, y1, p, q });
        }
    }
    // Rounding in ya/yc must not leave holes: make the pieces contiguous.
    for i in 1..out.len() {
        out[i].y0 = out[i - 1].y1;
    }
    if let Some(l) = out.last_mut() {
        l.y1 = hi;
    }
    if let Some(f) = out.first_mut() {
        f.y0 = lo;
    }
    out
}

/// Pointwise max of two piecewise-linear functions covering the same interval.
fn upper_envelope(e: &[Piece], t: &[Piece]) -> Vec<Piece> {
    let mut out = Vec::with_capacity(e.len() + t.len() + 4);
    let (mut i, mut j) = (0, 0);
    let mut cur = e.first().map(|p| p.y0).unwrap_or(0.0);
    while i < e.len() && j < t.len() {
        let (a, b) = (e[i], t[j]);
        let end = a.y1.min(b.y1);
        if end > cur {
            let (d0, d1) = (a.at(cur) - b.at(cur), a.at(end) - b.at(end));
            let line = |x: Piece, y0: f64, y1: f64| Piece {
                y0,
                y1,
                p: x.p,
                q: x.q,
            };
            if d0 >= 0.0 && d1 >= 0.0 {
                out.push(line(a, cur, end));
            } else if d0 <= 0.0 && d1 <= 0.0 {
                out.push(line(b, cur, end));
            } else {
                let y = (cur + (end - cur) * d0 / (d0 - d1)).clamp(cur, end);
                let (first, second) = if d0 > 0.0 { (a, b) } else { (b, a) };
                out.push(line(first, cur, y));
                out.push(line(second, y, end));
            }
            cur = end;
        }
        if a.y1 <= end {
            i += 1;
        }
        if b.y1 <= end {
            j += 1;
        }
    }
    out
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

    /// The exact centroid against a fine midpoint-rule integration, on
    /// pseudo-random explicit triangles and firing strengths.
    #[test]
    fn centroid_matches_numerical_integration() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200 {
            let n = 1 + (rnd() * 6.0) as usize;
            let mut rb = seven(Defuzzifier::Centroid);
            rb.output.terms = (0..n)
                .map(|i| {
                    let b = -1.5 + 3.0 * rnd();
                    let a = b - if rnd() < 0.2 { 0.0 } else { rnd() };
                    let c = b + if rnd() < 0.2 { 0.0 } else { rnd() } + 1e-3;
                    Term {
                        name: format!("T{i}"),
                        a,
                        b,
                        c,
                    }
                })
                .collect();
            let w: Vec<f64> = (0..n)
                .map(|_| if rnd() < 0.2 { 0.0 } else { rnd() })
                .collect();
            rb.rules = (0..n).collect();
            let got = centroid(&rb, &w);
            let m = 200_000;
            let (mut area, mut moment) = (0.0, 0.0);
            for k in 0..m {
                let y = -1.0 + 2.0 * (k as f64 + 0.5) / m as f64;
                let mu = rb
                    .output
                    .terms
                    .iter()
                    .zip(&w)
                    .map(|(t, s)| membership(t, y).min(*s))
                    .fold(0.0, f64::max);
                area += mu;
                moment += mu * y;
            }
            let want = if area > 0.0 { moment / area } else { 0.0 };
            assert!(
                (got - want).abs() < 1e-4,
                "got {got}, want {want} for {:?} {w:?}",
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
