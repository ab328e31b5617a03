//! Rule bases in closed form (issue 13), built when a spec is lowered.
//!
//! A one-input rule base with triangular terms is a fixed function F(x). On
//! every interval where no "event" happens, F = P/Q with P, Q polynomials in
//! `t = x − x_k`:
//! * centre of average: `Σ c_i μ_i / Σ μ_i`, each μ_i linear between input
//!   knots — degree 1/1;
//! * centroid of `max_i min(h_i, tri_i)`: for a fixed shape of the aggregate
//!   (which clipped trapezoid is on top where), the area is quadratic and the
//!   moment cubic in the firing strengths h_i, and those are linear in x —
//!   degree 3/2. The shape changes only where some `h_i = h_j`, or `h_i`
//!   equals a fixed height of the consequents (0, 1, an edge–edge crossing,
//!   an edge at another term's knot or at the universe ends) — all linear
//!   equations in x, solved here for the breakpoints.
//!
//! On each piece, P and Q are interpolated from the exact sweeps
//! (`fsmc_runtime::fuzzy::{center_of_average_parts, centroid_parts}`, which
//! stay the reference) at Chebyshev nodes, then verified at other points; a
//! piece that does not verify is split. The result is the flat table that
//! [`fsmc_runtime::fuzzy::closed_form`] evaluates.

use fsmc_runtime::fuzzy::{self, closed_form_piece, CLOSED_FORM_COEFFS, CLOSED_FORM_HEADER};

/// The defuzzifier and consequents of the rule base.
#[derive(Clone, Copy, Debug)]
pub enum Defuzz<'a> {
    /// Centre of average with the consequent peak of each rule.
    CenterOfAverage { peaks: &'a [f64] },
    /// Centroid over `[lo, hi]` with the consequent term of each rule.
    Centroid {
        consequents: &'a [[f64; 3]],
        lo: f64,
        hi: f64,
    },
}

/// Largest number of pieces a table may have (the builder gives up beyond,
/// and the lowering keeps the exact sweep).
const MAX_PIECES: usize = 4096;
/// A piece is accepted when P/Q matches the reference within this fraction
/// of the output magnitude at every check point.
const FIT_TOLERANCE: f64 = 1e-13;

/// The reference F(x), exactly as the runtime computes it.
pub fn reference(x: f64, input: &[[f64; 3]], d: Defuzz<'_>) -> f64 {
    match d {
        Defuzz::CenterOfAverage { peaks } => fuzzy::center_of_average(x, input, peaks),
        Defuzz::Centroid {
            consequents,
            lo,
            hi,
        } => fuzzy::centroid(x, input, consequents, lo, hi),
    }
}

/// (numerator, denominator) of F at x.
fn parts(x: f64, input: &[[f64; 3]], d: Defuzz<'_>) -> (f64, f64) {
    match d {
        Defuzz::CenterOfAverage { peaks } => fuzzy::center_of_average_parts(x, input, peaks),
        Defuzz::Centroid {
            consequents,
            lo,
            hi,
        } => {
            let (area, moment) = fuzzy::centroid_parts(x, input, consequents, lo, hi);
            (moment, area)
        }
    }
}

/// The magnitude of the output, which errors are measured against.
pub fn output_scale(d: Defuzz<'_>) -> f64 {
    let m = match d {
        Defuzz::CenterOfAverage { peaks } => peaks.iter().fold(0.0f64, |m, p| m.max(p.abs())),
        Defuzz::Centroid { lo, hi, .. } => lo.abs().max(hi.abs()),
    };
    if m > 0.0 {
        m
    } else {
        1.0
    }
}

/// How finely the reference itself resolves F, relative to the output
/// magnitude: a membership `(x − a)/(b − a)` rounds `x − a` at `ε·|x|`, so on
/// an edge of width `w` the sweep is only good to about `ε·|x|/w`. The closed
/// form is held to 1e-13 of the output (1e-12 in the tests), or to this
/// resolution (×16) where an input edge is so narrow that it is coarser.
pub fn reference_resolution(input: &[[f64; 3]], x0: f64, xn: f64) -> f64 {
    let reach = x0.abs().max(xn.abs()).max(xn - x0);
    let narrowest = input
        .iter()
        .flat_map(|&[a, b, c]| [b - a, c - b])
        .filter(|&w| w > 0.0)
        .fold(f64::INFINITY, f64::min);
    f64::EPSILON * reach / narrowest
}

/// Builds the closed-form table of the rule base with input terms `input`
/// on the input universe `[x0, xn]`; `None` when the rule base is outside
/// what the closed form covers (non-finite data, too many pieces, a piece
/// that does not verify) — the caller then keeps the exact sweep.
pub fn build(input: &[[f64; 3]], x0: f64, xn: f64, d: Defuzz<'_>) -> Option<Vec<f64>> {
    if input.is_empty() || x0 >= xn || !x0.is_finite() || !xn.is_finite() {
        return None;
    }
    let all_finite = |v: &[[f64; 3]]| v.iter().flatten().all(|x| x.is_finite());
    if !all_finite(input) {
        return None;
    }
    let (deg_p, deg_q) = match d {
        Defuzz::CenterOfAverage { peaks } => {
            if peaks.len() != input.len() || !peaks.iter().all(|p| p.is_finite()) {
                return None;
            }
            (1, 1)
        }
        Defuzz::Centroid {
            consequents,
            lo,
            hi,
        } => {
            if consequents.len() != input.len()
                || !all_finite(consequents)
                || lo >= hi
                || !lo.is_finite()
                || !hi.is_finite()
            {
                return None;
            }
            (3, 2)
        }
    };
    let span = xn - x0;
    let mut knots = vec![x0, xn];
    for t in input {
        knots.extend(t.iter().copied().filter(|&k| k > x0 && k < xn));
    }
    sort_dedup(&mut knots, span);
    if let Defuzz::Centroid {
        consequents,
        lo,
        hi,
    } = d
    {
        let heights = critical_heights(consequents, lo, hi);
        let mut extra = Vec::new();
        for w in knots.windows(2) {
            let (u, v) = (w[0], w[1]);
            let mid = 0.5 * (u + v);
            // The firing strengths on (u, v) as lines α x + β.
            let lines: Vec<(f64, f64)> =
                input.iter().filter_map(|t| strength_line(t, mid)).collect();
            let mut here = Vec::new();
            for &(a, b) in &lines {
                if a != 0.0 {
                    here.extend(heights.iter().map(|h| (h - b) / a));
                }
            }
            for (i, &(a1, b1)) in lines.iter().enumerate() {
                for &(a2, b2) in &lines[i + 1..] {
                    if a1 != a2 {
                        here.push((b2 - b1) / (a1 - a2));
                    }
                }
            }
            extra.extend(here.into_iter().filter(|&x| x > u && x < v));
        }
        knots.extend(extra);
        sort_dedup(&mut knots, span);
    }
    let tol = output_scale(d) * (FIT_TOLERANCE).max(16.0 * reference_resolution(input, x0, xn));
    let mut pieces: Vec<(f64, [f64; CLOSED_FORM_COEFFS])> = Vec::new();
    for w in knots.windows(2) {
        fit_split(input, d, w[0], w[1], deg_p, deg_q, tol, 0, &mut pieces)?;
        if pieces.len() > MAX_PIECES {
            return None;
        }
    }
    Some(encode(input, d, xn, (deg_p, deg_q), &pieces))
}

/// Sorts, and drops knots closer than 1e-12 of the span to their predecessor.
fn sort_dedup(v: &mut Vec<f64>, span: f64) {
    v.retain(|x| x.is_finite());
    v.sort_by(|a, b| a.total_cmp(b));
    let mut out: Vec<f64> = Vec::with_capacity(v.len());
    let last = *v.last().expect("x0 and xn are present");
    for &x in v.iter() {
        if !matches!(out.last(), Some(&p) if x - p <= 1e-12 * span) {
            out.push(x);
        }
    }
    // Keep the exact upper end.
    if let Some(l) = out.last_mut() {
        *l = last;
    }
    *v = out;
}

/// The membership of `t` as a line `α x + β` on the open interval around
/// `mid` that holds no knot of `t`, or `None` where it does not fire.
fn strength_line(t: &[f64; 3], mid: f64) -> Option<(f64, f64)> {
    let [a, b, c] = *t;
    if mid > a && mid < b {
        Some((1.0 / (b - a), -a / (b - a)))
    } else if mid > b && mid < c {
        Some((-1.0 / (c - b), c / (c - b)))
    } else {
        None
    }
}

/// Heights in [0, 1] at which the shape of the clipped aggregate can change.
fn critical_heights(cons: &[[f64; 3]], lo: f64, hi: f64) -> Vec<f64> {
    // Edges as (y_from, y_to, slope, intercept) of μ = slope·y + intercept.
    let mut edges = Vec::new();
    let mut ys = vec![lo, hi];
    for &[a, b, c] in cons {
        ys.extend([a, b, c]);
        if b > a {
            edges.push((a, b, 1.0 / (b - a), -a / (b - a)));
        }
        if c > b {
            edges.push((b, c, -1.0 / (c - b), c / (c - b)));
        }
    }
    let mut h = vec![0.0, 1.0];
    for (i, e) in edges.iter().enumerate() {
        for &y in &ys {
            if y > e.0 && y < e.1 {
                h.push(e.2 * y + e.3);
            }
        }
        for f in &edges[i + 1..] {
            if e.2 != f.2 {
                let y = (f.3 - e.3) / (e.2 - f.2);
                if y > e.0.max(f.0) && y < e.1.min(f.1) {
                    h.push(e.2 * y + e.3);
                }
            }
        }
    }
    h.retain(|&v| (0.0..=1.0).contains(&v));
    h.sort_by(|a, b| a.total_cmp(b));
    h.dedup();
    h
}

/// Fits P/Q on [u, v]; splits the interval in two when the fit does not
/// verify (at most 12 levels deep).
#[allow(clippy::too_many_arguments)]
fn fit_split(
    input: &[[f64; 3]],
    d: Defuzz<'_>,
    u: f64,
    v: f64,
    deg_p: usize,
    deg_q: usize,
    tol: f64,
    depth: u32,
    out: &mut Vec<(f64, [f64; CLOSED_FORM_COEFFS])>,
) -> Option<()> {
    if let Some(c) = fit(input, d, u, v, deg_p, deg_q, tol) {
        out.push((u, c));
        return Some(());
    }
    if depth >= 12 || out.len() > MAX_PIECES {
        return None;
    }
    let m = 0.5 * (u + v);
    fit_split(input, d, u, m, deg_p, deg_q, tol, depth + 1, out)?;
    fit_split(input, d, m, v, deg_p, deg_q, tol, depth + 1, out)
}

/// Interpolates numerator and denominator on [u, v] at Chebyshev nodes, in
/// `t = x − u`, and checks P/Q against the reference at other points.
fn fit(
    input: &[[f64; 3]],
    d: Defuzz<'_>,
    u: f64,
    v: f64,
    deg_p: usize,
    deg_q: usize,
    tol: f64,
) -> Option<[f64; CLOSED_FORM_COEFFS]> {
    let w = v - u;
    let nodes = |n: usize| -> Vec<f64> {
        (0..n)
            .map(|i| {
                0.5 - 0.5 * (core::f64::consts::PI * (2 * i + 1) as f64 / (2 * n) as f64).cos()
            })
            .collect()
    };
    let at = |s: f64| parts(u + s * w, input, d);
    let sp = nodes(deg_p + 1);
    let sq = nodes(deg_q + 1);
    let p = interpolate(&sp, &sp.iter().map(|&s| at(s).0).collect::<Vec<_>>())?;
    let q = interpolate(&sq, &sq.iter().map(|&s| at(s).1).collect::<Vec<_>>())?;
    let mut c = [0.0; CLOSED_FORM_COEFFS];
    if q.iter().all(|&x| x == 0.0) {
        // No rule fires here: F = 0 (0 / 1).
        c[4] = 1.0;
    } else {
        let mut wk = 1.0;
        for k in 0..4 {
            if k < p.len() {
                c[k] = p[k] / wk;
            }
            if k < q.len() {
                c[4 + k] = q[k] / wk;
            }
            wk *= w;
        }
    }
    for i in 0..=16 {
        let s = if i == 0 {
            1e-6
        } else if i == 16 {
            1.0 - 1e-6
        } else {
            i as f64 / 16.0 + 0.013
        };
        let x = u + s.min(1.0 - 1e-6) * w;
        let got = closed_form_piece(&c, x - u, deg_p, deg_q);
        let want = reference(x, input, d);
        let close = (got - want).abs() <= tol;
        if !close {
            return None;
        }
    }
    Some(c)
}

/// Monomial coefficients (in s) of the polynomial through `(s_i, y_i)`:
/// Gaussian elimination with partial pivoting on the Vandermonde system.
fn interpolate(s: &[f64], y: &[f64]) -> Option<Vec<f64>> {
    let n = s.len();
    let mut a: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let mut row: Vec<f64> = (0..n).map(|k| s[i].powi(k as i32)).collect();
            row.push(y[i]);
            row
        })
        .collect();
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        a.swap(col, piv);
        if a[col][col] == 0.0 {
            return None;
        }
        let pivot_row = a[col].clone();
        for row in a.iter_mut().skip(col + 1) {
            let f = row[col] / pivot_row[col];
            for (x, p) in row.iter_mut().zip(&pivot_row).skip(col) {
                *x -= f * p;
            }
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let mut acc = a[r][n];
        for k in r + 1..n {
            acc -= a[r][k] * x[k];
        }
        x[r] = acc / a[r][r];
    }
    Some(x)
}

/// The flat table of [`fsmc_runtime::fuzzy::closed_form`].
fn encode(
    input: &[[f64; 3]],
    d: Defuzz<'_>,
    xn: f64,
    (deg_p, deg_q): (usize, usize),
    pieces: &[(f64, [f64; CLOSED_FORM_COEFFS])],
) -> Vec<f64> {
    let n = pieces.len();
    let mut knots: Vec<f64> = pieces.iter().map(|p| p.0).collect();
    knots.push(xn);
    let mut t = Vec::with_capacity(CLOSED_FORM_HEADER + 2 * (n + 1) + (n + 1) * 8);
    t.extend([n as f64, deg_p as f64, deg_q as f64]);
    t.extend(&knots);
    t.extend(knots.iter().map(|&x| reference(x, input, d)));
    for p in pieces {
        t.extend(p.1);
    }
    let mut last = [0.0; CLOSED_FORM_COEFFS];
    last[0] = reference(xn, input, d);
    last[4] = 1.0;
    t.extend(last);
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seven() -> [[f64; 3]; 7] {
        let mut t = [[0.0; 3]; 7];
        for (i, ti) in t.iter_mut().enumerate() {
            let b = -1.0 + i as f64 / 3.0;
            *ti = [b - 1.0 / 3.0, b, b + 1.0 / 3.0];
        }
        t
    }

    #[test]
    fn seven_terms_match_the_sweeps() {
        let t = seven();
        let peaks: Vec<f64> = t.iter().map(|t| t[1]).collect();
        for d in [
            Defuzz::CenterOfAverage { peaks: &peaks },
            Defuzz::Centroid {
                consequents: &t,
                lo: -1.0,
                hi: 1.0,
            },
        ] {
            let table = build(&t, -1.0, 1.0, d).expect("closed form builds");
            for k in 0..=2000 {
                let x = -1.0 + k as f64 / 1000.0;
                let got = fuzzy::closed_form(x, &table);
                let want = reference(x, &t, d);
                assert!((got - want).abs() <= 1e-12, "{d:?} x={x}: {got} vs {want}");
            }
        }
    }
}
