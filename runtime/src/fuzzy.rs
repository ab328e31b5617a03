//! Fuzzy-system kernels for the switching term of `docs/model.md` §3.7.
//!
//! One input, triangular terms `[a, b, c]` (`a ≤ b ≤ c`, peak at `b`; `a = b`
//! or `b = c` give shoulders), one rule per input term (AND = min is trivial
//! with one input), implication min, aggregation max. Term data are passed as
//! slices so generated code can hand over `const` tables; the interpreter
//! calls the very same functions, so both agree bit for bit.
//!
//! Callers clamp the input to the input universe first (`docs/model.md` §3.7: end
//! triangles stop firing beyond it). No kernel allocates or panics; a point
//! where no rule fires evaluates to 0.
//!
//! Every kernel is generic over the float type ([`Real`]: `f64` or `f32`)
//! and performs the same IEEE operations, in the order written, in either:
//! `+ − × ÷` and comparisons only (no elementary function, no FMA, no
//! conversion but a table header's `as usize`). The f64 instances are the
//! kernels as they were before f32 existed, bit for bit; the f32 instances
//! compute in f32 alone, and the C backend transliterates them as written.

use crate::Real;

/// Membership of `x` in the triangle `t = [a, b, c]`.
#[inline]
pub fn membership<F: Real>(x: F, t: &[F; 3]) -> F {
    let [a, b, c] = *t;
    if x == b {
        F::ONE
    } else if x > a && x < b {
        (x - a) / (b - a)
    } else if x > b && x < c {
        (c - x) / (c - b)
    } else {
        F::ZERO
    }
}

/// Wang's centre-average defuzzifier `Σ c_i μ_i / Σ μ_i`: `input[i]` is the
/// antecedent of rule i, `peaks[i]` the peak of its consequent. Zero when no
/// rule fires.
#[inline]
pub fn center_of_average<F: Real>(x: F, input: &[[F; 3]], peaks: &[F]) -> F {
    let (num, den) = center_of_average_parts(x, input, peaks);
    if den > F::ZERO {
        num / den
    } else {
        F::ZERO
    }
}

/// Numerator `Σ c_i μ_i` and denominator `Σ μ_i` of [`center_of_average`]
/// (the closed form is fitted to them).
#[inline]
pub fn center_of_average_parts<F: Real>(x: F, input: &[[F; 3]], peaks: &[F]) -> (F, F) {
    let mut num = F::ZERO;
    let mut den = F::ZERO;
    for (t, c) in input.iter().zip(peaks) {
        let mu = membership(x, t);
        if mu > F::ZERO {
            num += *c * mu;
            den += mu;
        }
    }
    (num, den)
}

/// [`center_of_average`] for rule strengths computed by the caller (a
/// two-input rule base's `and` of its two memberships): `Σ c_k w_k / Σ w_k`
/// over the rules with `w_k > 0`, in rule order; zero when none fires.
#[inline]
pub fn center_of_average_of_strengths<F: Real>(strengths: &[F], peaks: &[F]) -> F {
    let mut num = F::ZERO;
    let mut den = F::ZERO;
    for (&w, &c) in strengths.iter().zip(peaks) {
        if w > F::ZERO {
            num += c * w;
            den += w;
        }
    }
    if den > F::ZERO {
        num / den
    } else {
        F::ZERO
    }
}

/// Centre of average of a *complementary* partition (term i spans
/// `[b_(i-1), b_(i+1)]`, so at most two neighbours fire and `μ_i + μ_(i+1) = 1`):
/// it is the piecewise-linear function through `(knots[i], values[i])`,
/// constant beyond the end knots. `slopes[i]` is
/// `(values[i+1] − values[i]) / (knots[i+1] − knots[i])`, folded by the caller.
///
/// Each segment is evaluated from its nearer knot, so with `values == knots`
/// (identity rules) the result is exactly `x` for evenly spaced knots with one
/// at 0 (`x − knot` is then exact by Sterbenz's lemma and the slope is exactly 1).
#[inline]
pub fn piecewise_linear<F: Real>(x: F, knots: &[F], values: &[F], slopes: &[F]) -> F {
    let n = knots.len().min(values.len());
    if n == 0 {
        return F::ZERO;
    }
    if x <= knots[0] {
        return values[0];
    }
    if x >= knots[n - 1] {
        return values[n - 1];
    }
    let mut i = 0;
    while i + 2 < n && x > knots[i + 1] {
        i += 1;
    }
    let slope = match slopes.get(i) {
        Some(s) => *s,
        None => return values[i],
    };
    let (lo, hi) = (knots[i], knots[i + 1]);
    if x - lo <= hi - x {
        values[i] + (x - lo) * slope
    } else {
        values[i + 1] - (hi - x) * slope
    }
}

/// Which linear piece of a clipped triangle `min(h, tri(a, b, c))` holds on an
/// open interval free of its knots.
#[derive(Clone, Copy)]
enum Piece {
    Zero,
    Rise,
    Flat,
    Fall,
}

/// The knots of `min(h, tri(t))`: where it leaves 0, reaches `h`, leaves `h`
/// and returns to 0.
#[inline]
fn clip_knots<F: Real>(t: &[F; 3], h: F) -> [F; 4] {
    let [a, b, c] = *t;
    [a, a + h * (b - a), c - h * (c - b), c]
}

#[inline]
fn piece_at<F: Real>(t: &[F; 3], h: F, mid: F) -> Piece {
    let k = clip_knots(t, h);
    if mid <= k[0] || mid >= k[3] {
        Piece::Zero
    } else if mid < k[1] {
        Piece::Rise
    } else if mid > k[2] {
        Piece::Fall
    } else {
        Piece::Flat
    }
}

/// Value and slope at `y` of one piece.
#[inline]
fn piece_eval<F: Real>(p: Piece, t: &[F; 3], h: F, y: F) -> (F, F) {
    let [a, b, c] = *t;
    match p {
        Piece::Zero => (F::ZERO, F::ZERO),
        Piece::Flat => (h, F::ZERO),
        Piece::Rise => ((y - a) / (b - a), F::ONE / (b - a)),
        Piece::Fall => ((c - y) / (c - b), -F::ONE / (c - b)),
    }
}

/// Exact centroid, over the output universe `[lo, hi]`, of the max of the
/// clipped consequents `min(μ_i(x), consequents[i])` (eq. 4.51): the
/// aggregate is piecewise linear, so it is integrated in closed form between
/// its breakpoints (the knots of every clipped triangle and the crossings of
/// their pieces), with no sampling. Zero when the aggregate has no area.
pub fn centroid<F: Real>(x: F, input: &[[F; 3]], consequents: &[[F; 3]], lo: F, hi: F) -> F {
    let (area, moment) = centroid_parts(x, input, consequents, lo, hi);
    if area > F::ZERO {
        moment / area
    } else {
        F::ZERO
    }
}

/// Area `∫ μ dy` and moment `∫ y μ dy` of the aggregate of [`centroid`] (the
/// closed form is fitted to them).
pub fn centroid_parts<F: Real>(
    x: F,
    input: &[[F; 3]],
    consequents: &[[F; 3]],
    lo: F,
    hi: F,
) -> (F, F) {
    let n = input.len();
    if n.min(consequents.len()) <= STACK_RULES {
        sweep(&mut Held::new(x, input, consequents), n, lo, hi)
    } else {
        sweep(
            &mut Recomputed::new(Lazy {
                x,
                input,
                consequents,
            }),
            n,
            lo,
            hi,
        )
    }
}

/// The rules that fire, as the sweep of [`centroid_parts`] reads them: two
/// ways to hold the same values (on the stack, [`Held`], or recomputed,
/// [`Recomputed`]), so the same sweep gives the same result bit for bit.
trait Fired<F> {
    /// `(strength, consequent)` of every rule that fires, in rule order.
    fn each_rule(&self, f: impl FnMut(F, &[F; 3]));
    /// Moves to `y` on the knot-free interval around `mid`.
    fn move_to(&mut self, mid: F, y: F);
    /// Value and slope at the current point of every fired rule's line.
    fn each_line(&self, f: impl FnMut(F, F));
}

/// Most rules [`Held`] keeps on the stack (the DSL allows 21 terms; about
/// 630 bytes); with more, [`Lazy`] recomputes each value where it is needed.
/// Holding them makes the checks' worst case (21 overlapping terms, every
/// rule firing everywhere) about 2.3 times faster, with the same bits.
const STACK_RULES: usize = 24;

/// The fired rules' strengths, and their lines at the current point, on the
/// stack: each membership and each line is computed once.
struct Held<'a, F> {
    consequents: &'a [[F; 3]],
    strength: [F; STACK_RULES],
    rule: [u8; STACK_RULES],
    lines: [(F, F); STACK_RULES],
    fired: usize,
}

impl<'a, F: Real> Held<'a, F> {
    fn new(x: F, input: &[[F; 3]], consequents: &'a [[F; 3]]) -> Self {
        let mut held = Held {
            consequents,
            strength: [F::ZERO; STACK_RULES],
            rule: [0; STACK_RULES],
            lines: [(F::ZERO, F::ZERO); STACK_RULES],
            fired: 0,
        };
        for (i, t) in input.iter().zip(consequents).enumerate() {
            let h = membership(x, t.0);
            if h > F::ZERO {
                held.strength[held.fired] = h;
                held.rule[held.fired] = i as u8;
                held.fired += 1;
            }
        }
        held
    }
}

impl<F: Real> Fired<F> for Held<'_, F> {
    #[inline(always)]
    fn each_rule(&self, mut f: impl FnMut(F, &[F; 3])) {
        for (&h, &i) in self.strength[..self.fired].iter().zip(&self.rule) {
            f(h, &self.consequents[i as usize]);
        }
    }
    #[inline(always)]
    fn move_to(&mut self, mid: F, y: F) {
        for k in 0..self.fired {
            let (h, t) = (self.strength[k], &self.consequents[self.rule[k] as usize]);
            self.lines[k] = piece_eval(piece_at(t, h, mid), t, h, y);
        }
    }
    #[inline(always)]
    fn each_line(&self, mut f: impl FnMut(F, F)) {
        for &(v, m) in &self.lines[..self.fired] {
            f(v, m);
        }
    }
}

/// The fired rules recomputed at every visit (no buffer, any number of
/// rules), from the input's memberships.
struct Lazy<'a, F> {
    x: F,
    input: &'a [[F; 3]],
    consequents: &'a [[F; 3]],
}

impl<F: Real> Rules<F> for Lazy<'_, F> {
    fn each_rule(&self, mut f: impl FnMut(F, &[F; 3])) {
        for (ti, to) in self.input.iter().zip(self.consequents) {
            let h = membership(self.x, ti);
            if h > F::ZERO {
                f(h, to);
            }
        }
    }
}

/// Rules that can be listed again at any time: [`Lazy`] and [`Given`].
trait Rules<F> {
    /// `(strength, consequent)` of every rule that fires, in rule order.
    fn each_rule(&self, f: impl FnMut(F, &[F; 3]));
}

/// A [`Fired`] over [`Rules`] that recomputes each line where it is read
/// (no buffer): the current point `(mid, y)` is all it keeps.
struct Recomputed<R, F> {
    rules: R,
    at: (F, F),
}

impl<R: Rules<F>, F: Real> Recomputed<R, F> {
    fn new(rules: R) -> Self {
        Recomputed {
            rules,
            at: (F::ZERO, F::ZERO),
        }
    }
}

impl<R: Rules<F>, F: Real> Fired<F> for Recomputed<R, F> {
    fn each_rule(&self, f: impl FnMut(F, &[F; 3])) {
        self.rules.each_rule(f)
    }
    fn move_to(&mut self, mid: F, y: F) {
        self.at = (mid, y);
    }
    fn each_line(&self, mut f: impl FnMut(F, F)) {
        let (mid, y) = self.at;
        self.rules.each_rule(|h, t| {
            let (v, m) = piece_eval(piece_at(t, h, mid), t, h, y);
            f(v, m);
        });
    }
}

/// Exact centroid over `[lo, hi]` of the max of the clipped consequents
/// `min(strengths[k], consequents[k])`, for rule strengths computed by the
/// caller (a two-input rule base's `and` of its two memberships); rules of
/// strength ≤ 0 do not fire. The same sweep as [`centroid`], so for one
/// input's memberships it gives [`centroid`]'s bits.
pub fn centroid_of_strengths<F: Real>(strengths: &[F], consequents: &[[F; 3]], lo: F, hi: F) -> F {
    let mut given = Recomputed::new(Given {
        strengths,
        consequents,
    });
    let (area, moment) = sweep(&mut given, strengths.len().min(consequents.len()), lo, hi);
    if area > F::ZERO {
        moment / area
    } else {
        F::ZERO
    }
}

/// Rules whose strengths the caller gives.
struct Given<'a, F> {
    strengths: &'a [F],
    consequents: &'a [[F; 3]],
}

impl<F: Real> Rules<F> for Given<'_, F> {
    fn each_rule(&self, mut f: impl FnMut(F, &[F; 3])) {
        for (&h, t) in self.strengths.iter().zip(self.consequents) {
            if h > F::ZERO {
                f(h, t);
            }
        }
    }
}

/// The exact integration of [`centroid_parts`] over the `fired` rules of
/// `n` rules.
#[inline(always)]
fn sweep<F: Real>(fired: &mut impl Fired<F>, n: usize, lo: F, hi: F) -> (F, F) {
    let mut area = F::ZERO; // ∫ μ dy
    let mut moment = F::ZERO; // ∫ y μ dy
    let mut pos = lo;
    // Every knot ends one outer interval, so this loop runs at most 4n + 1 times.
    let max_outer = 4 * n + 2;
    let mut outer = 0;
    while pos < hi && outer < max_outer {
        outer += 1;
        // Next knot of any clipped triangle after `pos`.
        let mut next = hi;
        fired.each_rule(|h, t| {
            for k in clip_knots(t, h) {
                if k > pos && k < next {
                    next = k;
                }
            }
        });
        let mid = F::HALF * (pos + next);
        // On (pos, next) every clipped triangle is one line; the max of lines is
        // convex, so sweep its upper envelope: the active line is the highest at
        // y (ties: the steepest), until a steeper line overtakes it.
        let mut y = pos;
        let mut inner = 0;
        while y < next {
            inner += 1;
            fired.move_to(mid, y);
            let mut best = (F::NEG_INFINITY, F::NEG_INFINITY);
            fired.each_line(|v, m| {
                if v > best.0 || (v == best.0 && m > best.1) {
                    best = (v, m);
                }
            });
            if best.0 == F::NEG_INFINITY {
                best = (F::ZERO, F::ZERO);
            }
            // A steeper line that meets the active one at y (up to rounding)
            // is above it just right of y: it takes over now. Slopes only
            // increase, so this settles within n rounds.
            let (mut v0, mut m0) = best;
            for _ in 0..n {
                let mut switched = false;
                fired.each_line(|v, m| {
                    // `!(cross > y)`: also takes over when cross is NaN.
                    if m > m0
                        && (y + (v0 - v) / (m - m0)).partial_cmp(&y)
                            != Some(core::cmp::Ordering::Greater)
                    {
                        (v0, m0) = (v, m);
                        switched = true;
                    }
                });
                if !switched {
                    break;
                }
            }
            let mut z = next;
            if inner <= max_outer {
                fired.each_line(|v, m| {
                    if m > m0 {
                        let cross = y + (v0 - v) / (m - m0);
                        if cross > y && cross < z {
                            z = cross;
                        }
                    }
                });
            }
            let v1 = v0 + m0 * (z - y);
            let w = z - y;
            // Exact for a linear μ: trapezoid for the area, Simpson for y·μ.
            area += F::HALF * w * (v0 + v1);
            moment += w / F::SIX * (y * (F::TWO * v0 + v1) + z * (v0 + F::TWO * v1));
            y = z;
        }
        pos = next;
    }
    (area, moment)
}

/// Header length of a [`closed_form`] table.
pub const CLOSED_FORM_HEADER: usize = 3;
/// Coefficients per piece of a [`closed_form`] table: `P(t) = p0 + p1 t +
/// p2 t² + p3 t³`, `Q(t) = q0 + q1 t + q2 t²`, and one unused slot so a piece
/// is one 64-byte line.
pub const CLOSED_FORM_COEFFS: usize = 8;

/// A one-input rule base in closed form (issue 13): with the rule base fixed,
/// F(x) is piecewise rational between breakpoints `x_0 < … < x_n` —
/// `P/Q` of degree 1/1 for centre of average (`Σ c_i μ_i / Σ μ_i` with every
/// μ_i linear), 3/2 for the centroid of the max of clipped triangles (area
/// quadratic and moment cubic in the firing strengths, which are linear in
/// x). fsmc builds the table when it lowers the spec
/// (`fsmc_codegen::closed_form`) and tests it against [`center_of_average`] /
/// [`centroid`], the exact sweeps, which stay the reference.
///
/// `table` layout (one flat slice so generated code hands over one `const`):
/// `[n, deg P, deg Q]`, the `n + 1` knots, F at each knot (exactly as the
/// reference computes it — F may jump at a shoulder), then `n + 1` pieces of
/// [`CLOSED_FORM_COEFFS`] coefficients in `t = x − x_k` (the last one is the
/// constant F(x_n)).
///
/// The piece is found by a branch-free binary search (⌈log₂(n + 1)⌉
/// compare-and-selects). In generated code the table is a `const`, so the
/// compiler folds the header: the search unrolls and P/Q becomes one
/// fixed-degree polynomial pair.
///
/// Callers clamp `x` to `[x_0, x_n]` first, as for the other kernels. A
/// malformed table returns 0; it never panics.
#[inline(always)]
pub fn closed_form<F: Real>(x: F, table: &[F]) -> F {
    let h = CLOSED_FORM_HEADER;
    if table.len() < h {
        return F::ZERO;
    }
    let n = table[0].to_index();
    let (deg_p, deg_q) = (table[1].to_index(), table[2].to_index());
    let knots_at = h;
    let values_at = knots_at + n + 1;
    let coeffs_at = values_at + n + 1;
    if table.len() != coeffs_at + (n + 1) * CLOSED_FORM_COEFFS {
        return F::ZERO;
    }
    let knots = &table[knots_at..values_at];
    // The largest k ≤ n with x_k ≤ x; 0 below x_0 and for NaN.
    let (mut k, mut len) = (0, n + 1);
    while len > 1 {
        let half = len / 2;
        k = if x >= knots[k + half] { k + half } else { k };
        len -= half;
    }
    let c = &table[coeffs_at + k * CLOSED_FORM_COEFFS..][..CLOSED_FORM_COEFFS];
    let t = x - knots[k];
    let v = closed_form_piece(c, t, deg_p, deg_q);
    if x == knots[k] {
        table[values_at + k]
    } else {
        v
    }
}

/// One piece of a [`closed_form`] table, `P(t)/Q(t)` by Horner's rule: of
/// degree 1/1 when the table says so (its higher coefficients are then 0),
/// else 3/2. The table builder verifies its pieces with this same function.
#[inline(always)]
pub fn closed_form_piece<F: Real>(c: &[F], t: F, deg_p: usize, deg_q: usize) -> F {
    if c.len() < CLOSED_FORM_COEFFS {
        return F::ZERO;
    }
    if deg_p <= 1 && deg_q <= 1 {
        (c[0] + t * c[1]) / (c[4] + t * c[5])
    } else {
        let p = c[0] + t * (c[1] + t * (c[2] + t * c[3]));
        let q = c[4] + t * (c[5] + t * c[6]);
        p / q
    }
}

// ---- Two-input rule bases (docs/fuzzy.md) -------------------------------

/// Header length of a [`bilinear`] table.
pub const BILINEAR_HEADER: usize = 2;

/// A two-input rule base with product AND and centre of average over two
/// complementary partitions (Σμ = Σν = 1, at most two neighbours firing in
/// each input): `F(s, ṡ)` is the bilinear interpolation of the consequent
/// peaks over the grid of input peaks (docs/fuzzy.md, "What a rule base
/// computes"), equal to the reference sweep up to rounding.
///
/// `table` layout (one flat slice, a `const` in generated code): `[n, m]`,
/// the `n` peaks `x_i` of s, the `m` peaks `y_j` of ṡ, the `n − 1` inverse
/// widths `1/(x_(i+1) − x_i)`, the `m − 1` `1/(y_(j+1) − y_j)`, then per cell
/// `(i, j)`, row-major over the `(n − 1)(m − 1)` cells, the coefficients
/// `[v00, v10 − v00, v01 − v00, v11 − v10 − v01 + v00]` of
/// `v00 + p·(v10 − v00) + q·((v01 − v00) + p·twist)`, `v_kl` the consequent
/// peak of the rule at corner `(i + k, j + l)` and `p, q ∈ [0, 1]` the
/// position in the cell.
///
/// The cell is found by a branch-free binary search in each input. Beyond
/// the end peaks (an end term reaching past its universe) `p` or `q` is
/// clamped to the cell's edge: only the end term fires there. A malformed
/// table returns 0; it never panics.
#[inline(always)]
pub fn bilinear<F: Real>(x: F, y: F, table: &[F]) -> F {
    if table.len() < BILINEAR_HEADER {
        return F::ZERO;
    }
    let (n, m) = (table[0].to_index(), table[1].to_index());
    if n < 2 || m < 2 || n > table.len() || m > table.len() {
        return F::ZERO;
    }
    let xs_at = BILINEAR_HEADER;
    let ys_at = xs_at + n;
    let ix_at = ys_at + m;
    let iy_at = ix_at + n - 1;
    let cells_at = iy_at + m - 1;
    if table.len() != cells_at + 4 * (n - 1) * (m - 1) {
        return F::ZERO;
    }
    let i = cell_of(x, &table[xs_at..xs_at + n - 1]);
    let j = cell_of(y, &table[ys_at..ys_at + m - 1]);
    let p = F::clamp((x - table[xs_at + i]) * table[ix_at + i], F::ZERO, F::ONE);
    let q = F::clamp((y - table[ys_at + j]) * table[iy_at + j], F::ZERO, F::ONE);
    let c = &table[cells_at + 4 * (i * (m - 1) + j)..][..4];
    c[0] + p * c[1] + q * (c[2] + p * c[3])
}

/// The largest `k` with `knots[k] ≤ x` (0 below `knots[0]` and for NaN), by
/// a branch-free binary search: ⌈log₂ len⌉ compare-and-selects.
#[inline(always)]
fn cell_of<F: Real>(x: F, knots: &[F]) -> usize {
    let (mut k, mut len) = (0, knots.len());
    while len > 1 {
        let half = len / 2;
        k = if x >= knots[k + half] { k + half } else { k };
        len -= half;
    }
    k
}

/// Header length of a [`rule_cells`] table.
pub const RULE_CELLS_HEADER: usize = 11;
/// Numbers per term slot of a [`rule_cells`] interval: the term's index,
/// then its `[a, b, c]`.
pub const RULE_CELLS_SLOT: usize = 4;
/// Most rules that may fire at once in one cell of a [`rule_cells`] table
/// (4 with complementary partitions). The builder refuses rule bases with
/// more, so the fired rules fit on the stack.
pub const RULE_CELLS_MAX_FIRED: usize = 16;
/// The `defuzz` header entry of a [`rule_cells`] table whose centroid is
/// taken in closed form ([`partition_centroid`]): the output terms are a
/// complementary triangular partition with every peak inside the output
/// universe. (0 is centre of average, 1 the centroid by the reference
/// sweep's operations.)
pub const RULE_CELLS_PARTITION_CENTROID: f64 = 2.0;
/// Most output terms of a closed-form centroid table (their clip heights
/// are held on the stack); the builder keeps the sweep for more.
pub const RULE_CELLS_PARTITION_TERMS: usize = 16;

/// Any two-input rule base (`and` min or product, centre of average or
/// centroid, any triangular partitions) evaluated exactly from a table of
/// cells instead of from all its rules. The knots of each input (its
/// universe's ends and every foot and peak inside) cut it into intervals,
/// and on each interval only the terms listed for it can fire. So in the
/// cell of (s, ṡ) only the listed pairs are evaluated (≤ 4 with
/// complementary partitions): their strengths `and(μ_i(s), ν_j(ṡ))`, in
/// row-major rule order, then the centre of average or the exact centroid
/// sweep over those rules alone. The rules skipped have strength 0 there,
/// and the reference sweeps ([`center_of_average_of_strengths`],
/// [`centroid_of_strengths`]) skip them too: the result is theirs, bit for
/// bit.
///
/// `table` layout: the header `[and, defuzz, n, m, ks, kr, terms_s,
/// terms_r, outputs, lo, hi]` (`and` 0 = min, 1 = product; `defuzz` 0 =
/// centre of average, 1 = centroid; `n`, `m` the knots of s and ṡ; `ks`,
/// `kr` the slots per interval of s and ṡ; `[lo, hi]` the output universe),
/// the `n` knots of s, the `m` knots of ṡ, the `n − 1` intervals of s, each
/// `1 + ks·`[`RULE_CELLS_SLOT`] numbers (how many terms can fire there, then
/// their slots in term order, unused slots 0), the `m − 1` intervals of ṡ
/// alike, the `terms_s · terms_r` consequents (the output term of rule
/// (i, j) at `i·terms_r + j`), and the `outputs` output terms' `[a, b, c]`.
///
/// With `defuzz` 2 ([`RULE_CELLS_PARTITION_CENTROID`], the builder's
/// choice when the output terms are a complementary triangular partition)
/// the fired rules' strengths give each output term's clip height and
/// [`partition_centroid`] integrates the clipped partition in closed form:
/// the same centroid exact to rounding, not the sweep's bits.
///
/// Inputs are clamped to their universes by the caller, as for the other
/// kernels. A malformed table returns 0; it never panics.
#[inline(always)]
pub fn rule_cells<F: Real>(x: F, y: F, table: &[F]) -> F {
    let Some(t) = RuleCells::read(table) else {
        return F::ZERO;
    };
    let s = t.slots(t.cells_s, t.ks, cell_of(x, &t.xs[..t.xs.len() - 1]));
    let r = t.slots(t.cells_r, t.kr, cell_of(y, &t.ys[..t.ys.len() - 1]));
    // ṡ's memberships once (the same values the rule loop would compute
    // for each term of s).
    let mut nus = [F::ZERO; RULE_CELLS_MAX_FIRED];
    for (nu, b) in nus.iter_mut().zip(r.chunks_exact(RULE_CELLS_SLOT)) {
        *nu = membership(y, &[b[1], b[2], b[3]]);
    }
    let mut clips = [Clip::<F>::EMPTY; RULE_CELLS_MAX_FIRED];
    let mut peaks = [F::ZERO; RULE_CELLS_MAX_FIRED];
    if t.partition {
        return rule_cells_partition(x, &t, s, r, &nus);
    }
    let mut strengths = [F::ZERO; RULE_CELLS_MAX_FIRED];
    let mut fired = 0;
    for a in s.chunks_exact(RULE_CELLS_SLOT) {
        let mu = membership(x, &[a[1], a[2], a[3]]);
        for (b, &nu) in r.chunks_exact(RULE_CELLS_SLOT).zip(&nus) {
            // min of two memberships, never NaN: `fmin` and `<` agree.
            let w = if t.product {
                mu * nu
            } else if nu < mu {
                nu
            } else {
                mu
            };
            if w > F::ZERO && fired < RULE_CELLS_MAX_FIRED {
                let rule = (a[0].to_index())
                    .saturating_mul(t.terms_r)
                    .saturating_add(b[0].to_index());
                let o = t.consequents.get(rule).map_or(usize::MAX, |o| o.to_index());
                if let Some(c) = t
                    .outputs
                    .get(o.saturating_mul(3)..)
                    .and_then(|c| c.get(..3))
                {
                    let c = [c[0], c[1], c[2]];
                    if t.centroid {
                        clips[fired] = Clip::new(&c, w);
                    } else {
                        peaks[fired] = c[1];
                        strengths[fired] = w;
                    }
                    fired += 1;
                }
            }
        }
    }
    if t.centroid {
        let (area, moment) = sweep_clips(&clips[..fired], t.rules, t.lo, t.hi);
        if area > F::ZERO {
            moment / area
        } else {
            F::ZERO
        }
    } else {
        center_of_average_of_strengths(&strengths[..fired], &peaks[..fired])
    }
}

/// [`rule_cells`] with `defuzz` 2: the centroid over `[lo, hi]` of the
/// union (max) of the output terms clipped at the strengths of the rules
/// that fire in the cell (`s`, `r` the slots of the cell's terms, `nus`
/// the memberships of ṡ in `r`'s terms), when the output terms' `[a, b, c]`
/// are a complementary triangular partition
/// (peaks ascending, each foot the neighbour's peak) whose peaks lie in
/// `[lo, hi]`: the exact integrals, no sweep, no sampling.
///
/// Each term k gets the clip height `h_k`, the largest strength of its
/// rules (0 if none fired). Between peaks `p_k < p_(k+1)`, with
/// `t = (u − p_k)/(p_(k+1) − p_k)`, only terms k and k + 1 are nonzero and
/// the aggregate is `f(t) = max(min(h_k, 1 − t), min(h_(k+1), t))`; with
/// `m = min(h_k, h_(k+1), ½)` (the height where the two clipped sides
/// cross), max = sum − min gives
///
/// * `∫₀¹ f = (A − A²/2) + (B − B²/2) − m(1 − m)`,
/// * `6 ∫₀¹ t f = 3(A − A²) + A³ + (3B − B³) − 3m(1 − m)`,
///
/// `A = h_k`, `B = h_(k+1)`. The outer halves of the first and last terms
/// (from the universe's end, or the foot, to the peak) are one clipped ramp
/// `min(h, t)`, t from `t_c` (where the universe cuts it, ≥ 0) to 1:
/// `∫ = (h − h²/2) − (c²/2 + h(t_c − c))`, `6 ∫ t = (3h − h³) − (2c³ +
/// 3h(t_c² − c²))`, `c = min(h, t_c)`. Only the pieces touching a nonzero
/// height are added (the intervals from the one left of the least fired
/// term to the one right of the largest), in ascending order of u; the
/// first moment is carried times 6, so the one division is the final
/// `6M / (6A)`.
///
/// The C runtime (`fsmc_runtime.c`) performs the same operations in the
/// same order.
#[inline(always)]
fn rule_cells_partition<F: Real>(
    x: F,
    t: &RuleCells<'_, F>,
    s: &[F],
    r: &[F],
    nus: &[F; RULE_CELLS_MAX_FIRED],
) -> F {
    let n = t.outputs.len() / 3;
    if n > RULE_CELLS_PARTITION_TERMS {
        return F::ZERO;
    }
    // The clip height of each output term (0 if none of its rules fired),
    // rules fired as in the general path (strength > 0, at most
    // RULE_CELLS_MAX_FIRED), and the least and largest term fired.
    let mut hs = [F::ZERO; RULE_CELLS_PARTITION_TERMS];
    let (mut first, mut last, mut fired) = (n, 0, 0);
    for a in s.chunks_exact(RULE_CELLS_SLOT) {
        let mu = membership(x, &[a[1], a[2], a[3]]);
        for (b, &nu) in r.chunks_exact(RULE_CELLS_SLOT).zip(nus) {
            let w = if t.product {
                mu * nu
            } else if nu < mu {
                nu
            } else {
                mu
            };
            if w > F::ZERO && fired < RULE_CELLS_MAX_FIRED {
                let rule = (a[0].to_index())
                    .saturating_mul(t.terms_r)
                    .saturating_add(b[0].to_index());
                let o = t.consequents.get(rule).map_or(usize::MAX, |o| o.to_index());
                if o < n {
                    fired += 1;
                    if w > hs[o] {
                        hs[o] = w;
                    }
                    first = first.min(o);
                    last = last.max(o);
                }
            }
        }
    }
    if fired == 0 {
        return F::ZERO;
    }
    let (terms, lo, hi) = (t.outputs, t.lo, t.hi);
    let mut sums = (F::ZERO, F::ZERO);
    if first == 0 && lo < terms[1] && terms[0] < terms[1] {
        partition_ramp(&mut sums, hs[0], terms[0], terms[1], lo);
    }
    // The intervals between peaks touching a fired term; one between two
    // terms of height 0 (a gap in the fired range) adds exactly +0.
    for k in first.saturating_sub(1)..(last + 1).min(n - 1) {
        partition_between(
            &mut sums,
            terms[3 * k + 1],
            terms[3 * k + 4],
            hs[k],
            hs[k + 1],
        );
    }
    if last + 1 == n {
        let (b, c) = (terms[3 * n - 2], terms[3 * n - 1]);
        if hi > b && c > b {
            partition_ramp(&mut sums, hs[n - 1], c, b, hi);
        }
    }
    let (area, moment6) = sums;
    if area > F::ZERO {
        moment6 / (F::SIX * area)
    } else {
        F::ZERO
    }
}

/// Adds to `(area, 6·moment)` the interval `[p, q]` between two adjacent
/// peaks of a complementary partition, the left term clipped at `a`, the
/// right one at `b` ([`rule_cells_partition`] derives it).
#[inline(always)]
fn partition_between<F: Real>(sums: &mut (F, F), p: F, q: F, a: F, b: F) {
    let three = F::from_f64(3.0);
    let w = q - p;
    let mut m = if b < a { b } else { a };
    if m > F::HALF {
        m = F::HALF;
    }
    let (a2, b2, mm) = (a * a, b * b, m * (F::ONE - m));
    let i0 = (a - F::HALF * a2) + (b - F::HALF * b2) - mm;
    let i1 = three * (a - a2) + a2 * a + (three * b - b2 * b) - three * mm;
    sums.0 += w * i0;
    sums.1 += w * (F::SIX * p * i0 + w * i1);
}

/// Adds to `(area, 6·moment)` an outer half of a term, the ramp from its
/// `foot` (membership 0) to its `peak` (1) clipped at `h`, cut at `cut` (the
/// universe's end) where that lies between them ([`rule_cells_partition`]
/// derives it).
#[inline(always)]
fn partition_ramp<F: Real>(sums: &mut (F, F), h: F, foot: F, peak: F, cut: F) {
    let three = F::from_f64(3.0);
    let d = peak - foot;
    let mut tc = (cut - foot) / d;
    // `!(tc > 0)`: also 0 for a NaN quotient.
    if tc.partial_cmp(&F::ZERO) != Some(core::cmp::Ordering::Greater) {
        tc = F::ZERO;
    }
    let c = if tc < h { tc } else { h };
    let j0 = (h - F::HALF * (h * h)) - (F::HALF * (c * c) + h * (tc - c));
    let j1 = (three * h - h * h * h) - (F::TWO * (c * c * c) + three * h * (tc * tc - c * c));
    let width = if d < F::ZERO { -d } else { d };
    sums.0 += width * j0;
    sums.1 += width * (F::SIX * foot * j0 + d * j1);
}

/// One fired rule of [`sweep_clips`]: its consequent `[a, b, c]` clipped at
/// strength `h`, with the numbers [`sweep`] recomputes at every visit
/// (the clip's knots, the slopes of its rising and falling sides)
/// computed once, by the same operations, so they have the same bits.
#[derive(Clone, Copy)]
struct Clip<F> {
    t: [F; 3],
    h: F,
    knots: [F; 4],
    rise: F,
    fall: F,
}

impl<F: Real> Clip<F> {
    const EMPTY: Clip<F> = Clip {
        t: [F::ZERO; 3],
        h: F::ZERO,
        knots: [F::ZERO; 4],
        rise: F::ZERO,
        fall: F::ZERO,
    };

    #[inline(always)]
    fn new(t: &[F; 3], h: F) -> Self {
        let [a, b, c] = *t;
        Clip {
            t: *t,
            h,
            knots: clip_knots(t, h),
            rise: F::ONE / (b - a),
            fall: -F::ONE / (c - b),
        }
    }

    /// [`piece_at`] from the stored knots.
    #[inline(always)]
    fn piece_at(&self, mid: F) -> Piece {
        let k = &self.knots;
        if mid <= k[0] || mid >= k[3] {
            Piece::Zero
        } else if mid < k[1] {
            Piece::Rise
        } else if mid > k[2] {
            Piece::Fall
        } else {
            Piece::Flat
        }
    }

    /// [`piece_eval`] with the stored slopes.
    #[inline(always)]
    fn line(&self, p: Piece, y: F) -> (F, F) {
        let [a, b, c] = self.t;
        match p {
            Piece::Zero => (F::ZERO, F::ZERO),
            Piece::Flat => (self.h, F::ZERO),
            Piece::Rise => ((y - a) / (b - a), self.rise),
            Piece::Fall => ((c - y) / (c - b), self.fall),
        }
    }
}

/// [`sweep`] over fired rules held as [`Clip`]s (all of strength > 0, in
/// rule order; `n` the bound [`sweep`] is given), the same operations on
/// the same values in the same order, so the same bits, with the work
/// [`sweep`] repeats done once:
///
/// * the knots are sorted once, so each outer interval's end is the next
///   of them, not a scan of every clip;
/// * which piece of each clip holds is decided once per outer interval,
///   each line's value and slope once per point `y`;
/// * the last round of the takeover test, the one in which no line takes
///   over, divides exactly as the crossing search after it does, for the
///   same lines: it finds the next crossing itself;
/// * an outer interval on which every clip is 0 adds exactly 0 (an area
///   `½·w·0` and a moment `w/6·(±0)` for a finite width w, and neither sum
///   is ever −0: both start at +0, and a round-to-nearest sum is −0 only
///   when both terms are), so it is skipped.
fn sweep_clips<F: Real>(clips: &[Clip<F>], n: usize, lo: F, hi: F) -> (F, F) {
    const KNOTS: usize = 4 * RULE_CELLS_MAX_FIRED;
    let clips = &clips[..clips.len().min(RULE_CELLS_MAX_FIRED)];
    // The knots strictly inside (lo, hi), ascending (NaN never is inside).
    let mut knots = [F::ZERO; KNOTS];
    let mut len = 0;
    for c in clips {
        for &k in &c.knots {
            if k > lo && k < hi {
                let mut at = len;
                while at > 0 && knots[at - 1] > k {
                    knots[at] = knots[at - 1];
                    at -= 1;
                }
                knots[at] = k;
                len += 1;
            }
        }
    }
    let knots = &knots[..len];
    let mut area = F::ZERO;
    let mut moment = F::ZERO;
    let mut pos = lo;
    let max_outer = 4 * n + 2;
    let (mut outer, mut next_knot) = (0, 0);
    let mut pieces = [Piece::Zero; RULE_CELLS_MAX_FIRED];
    let mut lines = [(F::ZERO, F::ZERO); RULE_CELLS_MAX_FIRED];
    while pos < hi && outer < max_outer {
        outer += 1;
        // [`sweep`]'s next knot after `pos`: the least knot > pos, or hi
        // (neither is NaN here: the knots are inside (lo, hi), and pos < hi).
        while next_knot < knots.len() && knots[next_knot] <= pos {
            next_knot += 1;
        }
        let next = knots.get(next_knot).copied().unwrap_or(hi);
        let mid = F::HALF * (pos + next);
        let mut any = false;
        for (p, c) in pieces.iter_mut().zip(clips) {
            *p = c.piece_at(mid);
            any |= !matches!(*p, Piece::Zero);
        }
        if !any && (next - pos).is_finite() {
            pos = next;
            continue;
        }
        let (pieces, lines) = (&pieces[..clips.len()], &mut lines[..clips.len()]);
        let mut y = pos;
        let mut inner = 0;
        while y < next {
            inner += 1;
            let mut best = (F::NEG_INFINITY, F::NEG_INFINITY);
            for ((l, c), &p) in lines.iter_mut().zip(clips).zip(pieces) {
                *l = c.line(p, y);
                let (v, m) = *l;
                if v > best.0 || (v == best.0 && m > best.1) {
                    best = (v, m);
                }
            }
            if best.0 == F::NEG_INFINITY {
                best = (F::ZERO, F::ZERO);
            }
            let (mut v0, mut m0) = best;
            // The takeover rounds; the first without a takeover gives the
            // next crossing (None: the rounds ran out first).
            let mut crossing = None;
            for _ in 0..n {
                let mut switched = false;
                let mut z = next;
                for &(v, m) in lines.iter() {
                    if m > m0 {
                        let cross = y + (v0 - v) / (m - m0);
                        // `!(cross > y)`: also takes over when cross is NaN.
                        if cross.partial_cmp(&y) != Some(core::cmp::Ordering::Greater) {
                            (v0, m0) = (v, m);
                            switched = true;
                        } else if cross < z {
                            z = cross;
                        }
                    }
                }
                if !switched {
                    crossing = Some(z);
                    break;
                }
            }
            let z = if inner > max_outer {
                next
            } else if let Some(z) = crossing {
                z
            } else {
                let mut z = next;
                for &(v, m) in lines.iter() {
                    if m > m0 {
                        let cross = y + (v0 - v) / (m - m0);
                        if cross > y && cross < z {
                            z = cross;
                        }
                    }
                }
                z
            };
            let v1 = v0 + m0 * (z - y);
            let w = z - y;
            area += F::HALF * w * (v0 + v1);
            moment += w / F::SIX * (y * (F::TWO * v0 + v1) + z * (v0 + F::TWO * v1));
            y = z;
        }
        pos = next;
    }
    (area, moment)
}

/// A [`rule_cells`] table, its header read and its parts sliced.
struct RuleCells<'a, F> {
    product: bool,
    centroid: bool,
    /// Centroid in closed form over a complementary output partition.
    partition: bool,
    xs: &'a [F],
    ys: &'a [F],
    cells_s: &'a [F],
    cells_r: &'a [F],
    ks: usize,
    kr: usize,
    terms_r: usize,
    /// All the rule base's rules: the bound the reference sweep runs with.
    rules: usize,
    consequents: &'a [F],
    outputs: &'a [F],
    lo: F,
    hi: F,
}

impl<'a, F: Real> RuleCells<'a, F> {
    #[inline(always)]
    fn read(table: &'a [F]) -> Option<Self> {
        let h = table.get(..RULE_CELLS_HEADER)?;
        let count = |v: F| Some(v.to_index()).filter(|&k| k <= table.len());
        let (n, m) = (count(h[2])?, count(h[3])?);
        let (ks, kr) = (count(h[4])?, count(h[5])?);
        let (terms_s, terms_r, outputs) = (count(h[6])?, count(h[7])?, count(h[8])?);
        if n < 2 || m < 2 {
            return None;
        }
        let (row_s, row_r) = (1 + ks * RULE_CELLS_SLOT, 1 + kr * RULE_CELLS_SLOT);
        let rules = terms_s * terms_r;
        let mut at = RULE_CELLS_HEADER;
        let mut take = |len: usize| {
            let part = table.get(at..at + len);
            at += len;
            part
        };
        let t = RuleCells {
            product: h[0] == F::ONE,
            centroid: h[1] == F::ONE,
            partition: h[1] == F::TWO,
            xs: take(n)?,
            ys: take(m)?,
            cells_s: take((n - 1) * row_s)?,
            cells_r: take((m - 1) * row_r)?,
            ks,
            kr,
            terms_r,
            rules,
            consequents: take(rules)?,
            outputs: take(3 * outputs)?,
            lo: h[9],
            hi: h[10],
        };
        (at == table.len()).then_some(t)
    }

    /// The slots of the terms that can fire on interval `k` of `cells`.
    #[inline(always)]
    fn slots(&self, cells: &'a [F], k_slots: usize, k: usize) -> &'a [F] {
        let row = &cells[k * (1 + k_slots * RULE_CELLS_SLOT)..][..1 + k_slots * RULE_CELLS_SLOT];
        let used = row[0].to_index().min(k_slots);
        &row[1..1 + used * RULE_CELLS_SLOT]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seven() -> ([[f64; 3]; 7], [f64; 7]) {
        let mut t = [[0.0; 3]; 7];
        let mut p = [0.0; 7];
        for i in 0..7 {
            let b = -1.0 + i as f64 / 3.0;
            t[i] = [b - 1.0 / 3.0, b, b + 1.0 / 3.0];
            p[i] = b;
        }
        (t, p)
    }

    #[test]
    fn centroid_end_term_is_eight_ninths() {
        let (t, _) = seven();
        let f = centroid(1.0, &t, &t, -1.0, 1.0);
        assert!((f - 8.0 / 9.0).abs() < 1e-15, "{f}");
        let f = centroid(-1.0, &t, &t, -1.0, 1.0);
        assert!((f + 8.0 / 9.0).abs() < 1e-15, "{f}");
        assert!(centroid(0.0, &t, &t, -1.0, 1.0).abs() < 1e-15);
    }

    #[test]
    fn center_of_average_is_identity() {
        let (t, p) = seven();
        for k in -100..=100 {
            let x = k as f64 / 100.0;
            assert!((center_of_average(x, &t, &p) - x).abs() < 1e-15);
        }
    }

    #[test]
    fn no_rule_fires_gives_zero() {
        let t = [[0.0, 0.5, 1.0]];
        assert_eq!(center_of_average(-1.0, &t, &[1.0]), 0.0);
        assert_eq!(centroid(-1.0, &t, &t, -1.0, 1.0), 0.0);
        assert_eq!(piecewise_linear(0.3, &[], &[], &[]), 0.0);
    }
}

/// The f32 instances against the f64 ones on the same (rounded) tables: the
/// error bound `docs/precision.md` derives, a few ulp of the output range.
#[cfg(test)]
mod f32_tests {
    use super::*;

    fn seven<F: Real>() -> ([[F; 3]; 7], [F; 7]) {
        let mut t = [[F::ZERO; 3]; 7];
        let mut p = [F::ZERO; 7];
        for i in 0..7 {
            let b = -1.0 + i as f64 / 3.0;
            t[i] = [b - 1.0 / 3.0, b, b + 1.0 / 3.0].map(F::from_f64);
            p[i] = F::from_f64(b);
        }
        (t, p)
    }

    /// Largest |f32 − f64| over a sweep of [−1, 1], the f64 kernel given the
    /// f32 tables widened (so only the arithmetic differs).
    fn worst(f32k: impl Fn(f32) -> f32, f64k: impl Fn(f64) -> f64) -> f64 {
        let mut w: f64 = 0.0;
        for k in 0..=20_000 {
            let x = -1.0 + k as f32 / 10_000.0;
            w = w.max((f32k(x) as f64 - f64k(x as f64)).abs());
        }
        w
    }

    #[test]
    fn f32_kernels_stay_within_a_few_ulp_of_f64() {
        let (t32, p32) = seven::<f32>();
        let t64 = t32.map(|t| t.map(|v| v as f64));
        let p64 = p32.map(|v| v as f64);
        let ulp = f32::EPSILON as f64; // one ulp at 1, the output range's end
        let coa = worst(
            |x| center_of_average(x, &t32, &p32),
            |x| center_of_average(x, &t64, &p64),
        );
        assert!(coa <= 2.0 * ulp, "center_of_average {coa:e}");
        let cen = worst(
            |x| centroid(x, &t32, &t32, -1.0, 1.0),
            |x| centroid(x, &t64, &t64, -1.0, 1.0),
        );
        assert!(cen <= 8.0 * ulp, "centroid {cen:e}");
        let knots = p32;
        let slopes = [1.0f32; 6];
        let (k64, s64) = (p64, [1.0f64; 6]);
        let pwl = worst(
            |x| piecewise_linear(x, &knots, &knots, &slopes),
            |x| piecewise_linear(x, &k64, &k64, &s64),
        );
        assert!(pwl <= ulp, "piecewise_linear {pwl:e}");
        assert!(centroid(1.0f32, &t32, &t32, -1.0, 1.0) > 0.88);
    }
}
