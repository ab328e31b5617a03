//! Two-input rule bases (s, ṡ) in table-driven exact form (docs/fuzzy.md),
//! built when a spec is lowered, for the kernels
//! [`fsmc_runtime::fuzzy::bilinear`] and [`fsmc_runtime::fuzzy::rule_cells`]
//! (whose docs give the table layouts).
//!
//! * Product AND, centre of average, both partitions complementary: F is
//!   the bilinear interpolation of the consequent peaks over the grid of
//!   input peaks, a table of four coefficients per cell.
//! * Anything else (min AND, centroid, terms that are not complementary):
//!   the cells between consecutive knots of all the terms of each input,
//!   each with the terms that can fire there, so the kernel evaluates only
//!   the rules that fire and gives the reference's bits.
//! * Centroid over output terms that are a complementary triangular
//!   partition (peaks inside the output universe): the same cells, flagged
//!   so that the kernel integrates the clipped partition in closed form
//!   (`fuzzy::rule_cells`, defuzz 2): exact to rounding, not bit for bit.
//!
//! The reference is [`fsmc_dsl::fuzzy::eval2`], the evaluation `fsmc eval`
//! and the checks use (the runtime's exact sweeps over all rules). Every
//! table is verified against it on a grid before it is used.

use fsmc_dsl::fuzzy::eval2;
use fsmc_dsl::model::{Conjunction, Defuzzifier, RuleBase, Term, Universe};
use fsmc_runtime::fuzzy::{self, RULE_CELLS_MAX_FIRED, RULE_CELLS_SLOT};

use crate::lower::switching::complementary;

/// The compiled form of a two-input rule base.
#[derive(Clone, Debug, PartialEq)]
pub enum Table2 {
    /// The table of [`fuzzy::bilinear`].
    Bilinear(Vec<f64>),
    /// The table of [`fuzzy::rule_cells`].
    RuleCells(Vec<f64>),
}

impl Table2 {
    /// F(x, y) from the table, both inputs clamped to their universes first.
    pub fn eval(&self, rb: &RuleBase, x: f64, y: f64) -> f64 {
        let (x, y) = clamp_inputs(rb, x, y);
        match self {
            Table2::Bilinear(t) => fuzzy::bilinear(x, y, t),
            Table2::RuleCells(t) => fuzzy::rule_cells(x, y, t),
        }
    }
}

fn clamp_inputs(rb: &RuleBase, x: f64, y: f64) -> (f64, f64) {
    let x = x.clamp(rb.input.range.min, rb.input.range.max);
    let y = match &rb.rate {
        Some(r) => y.clamp(r.range.min, r.range.max),
        None => y,
    };
    (x, y)
}

/// The bilinear form and the closed-form centroid agree with the reference
/// within this fraction of the output magnitude (rounding only); the cells
/// form with the sweep agrees bit for bit.
pub const TOLERANCE: f64 = 1e-12;

/// The largest |table − reference| [`build`] accepts, in output units:
/// [`TOLERANCE`] of the output scale where the table computes the same
/// exact value by other operations than the reference sweep (the bilinear
/// form; the closed-form centroid of a complementary output partition, a
/// different order of rounding of the same integrals), 0 where it replays
/// the sweep's operations.
pub fn tolerance(rb: &RuleBase, table: &Table2) -> f64 {
    if table.is_exact_to_rounding() {
        TOLERANCE * output_scale(rb)
    } else {
        0.0
    }
}

impl Table2 {
    /// True for the forms that agree with the reference to rounding, not
    /// bit for bit: [`Table2::Bilinear`] and the closed-form centroid.
    pub fn is_exact_to_rounding(&self) -> bool {
        match self {
            Table2::Bilinear(_) => true,
            Table2::RuleCells(t) => t.get(1) == Some(&fuzzy::RULE_CELLS_PARTITION_CENTROID),
        }
    }
}

/// Builds the exact table of a checked two-input rule base; an error says
/// why it cannot (one input, more than [`RULE_CELLS_MAX_FIRED`] rules firing
/// at once, non-finite data, or a table that does not verify).
pub fn build(rb: &RuleBase) -> Result<Table2, String> {
    let Some(rate) = &rb.rate else {
        return Err(format!("rule base `{}` has one input", rb.name));
    };
    let finite = |u: &Universe| {
        u.range.min.is_finite()
            && u.range.max.is_finite()
            && u.terms
                .iter()
                .all(|t| [t.a, t.b, t.c].iter().all(|v| v.is_finite()))
    };
    if !finite(&rb.input) || !finite(rate) || !finite(&rb.output) {
        return Err(format!("rule base `{}` has a non-finite number", rb.name));
    }
    if rb.rules.len() != rb.input.terms.len() * rate.terms.len()
        || rb.rules.iter().any(|&o| o >= rb.output.terms.len())
    {
        return Err(format!(
            "rule base `{}`: one rule per pair of terms needed",
            rb.name
        ));
    }
    let table = if rb.and == Conjunction::Product
        && rb.defuzzifier == Defuzzifier::CenterOfAverage
        && partition_is_complementary(&rb.input)
        && partition_is_complementary(rate)
    {
        Table2::Bilinear(bilinear_table(rb, rate))
    } else {
        Table2::RuleCells(rule_cells_table(rb, rate)?)
    };
    verify(rb, rate, &table)?;
    Ok(table)
}

fn corners(t: &Term) -> [f64; 3] {
    [t.a, t.b, t.c]
}

fn partition_is_complementary(u: &Universe) -> bool {
    let terms: Vec<[f64; 3]> = u.terms.iter().map(corners).collect();
    complementary(&terms, u.range.min, u.range.max)
}

/// The magnitude errors are measured against: the output universe's.
pub fn output_scale(rb: &RuleBase) -> f64 {
    let m = rb.output.range.min.abs().max(rb.output.range.max.abs());
    if m > 0.0 {
        m
    } else {
        1.0
    }
}

/// The table of [`fuzzy::bilinear`]: the peaks of both partitions, their
/// inverse spacings and four coefficients per cell.
fn bilinear_table(rb: &RuleBase, rate: &Universe) -> Vec<f64> {
    let xs: Vec<f64> = rb.input.terms.iter().map(|t| t.b).collect();
    let ys: Vec<f64> = rate.terms.iter().map(|t| t.b).collect();
    let (n, m) = (xs.len(), ys.len());
    let v = |i: usize, j: usize| rb.output.terms[rb.rule(i, j)].b;
    let mut t = vec![n as f64, m as f64];
    t.extend(&xs);
    t.extend(&ys);
    t.extend(xs.windows(2).map(|w| 1.0 / (w[1] - w[0])));
    t.extend(ys.windows(2).map(|w| 1.0 / (w[1] - w[0])));
    for i in 0..n - 1 {
        for j in 0..m - 1 {
            let (v00, v10, v01, v11) = (v(i, j), v(i + 1, j), v(i, j + 1), v(i + 1, j + 1));
            t.extend([v00, v10 - v00, v01 - v00, v11 - v10 - v01 + v00]);
        }
    }
    t
}

/// The knots of a universe (its ends and every foot and peak strictly
/// inside) and, per interval between them, the slots of the terms that can
/// fire somewhere on it (ends included), in term order.
fn intervals(u: &Universe) -> (Vec<f64>, Vec<Vec<[f64; RULE_CELLS_SLOT]>>) {
    let (lo, hi) = (u.range.min, u.range.max);
    let mut knots = vec![lo, hi];
    for t in &u.terms {
        knots.extend(corners(t).into_iter().filter(|&k| k > lo && k < hi));
    }
    knots.sort_by(f64::total_cmp);
    knots.dedup();
    let slots = knots
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            u.terms
                .iter()
                .enumerate()
                .filter(|(_, t)| (t.a < b && t.c > a) || (t.b >= a && t.b <= b))
                .map(|(i, t)| [i as f64, t.a, t.b, t.c])
                .collect()
        })
        .collect();
    (knots, slots)
}

/// The table of [`fuzzy::rule_cells`].
fn rule_cells_table(rb: &RuleBase, rate: &Universe) -> Result<Vec<f64>, String> {
    let (xs, cs) = intervals(&rb.input);
    let (ys, cr) = intervals(rate);
    let ks = cs.iter().map(Vec::len).max().unwrap_or(0);
    let kr = cr.iter().map(Vec::len).max().unwrap_or(0);
    if ks * kr > RULE_CELLS_MAX_FIRED {
        return Err(format!(
            "rule base `{}`: up to {ks} × {kr} rules can fire at once; the compiled form takes at most {RULE_CELLS_MAX_FIRED}",
            rb.name
        ));
    }
    let mut t = vec![
        f64::from(u8::from(rb.and == Conjunction::Product)),
        f64::from(u8::from(rb.defuzzifier == Defuzzifier::Centroid)),
        xs.len() as f64,
        ys.len() as f64,
        ks as f64,
        kr as f64,
        rb.input.terms.len() as f64,
        rate.terms.len() as f64,
        rb.output.terms.len() as f64,
        rb.output.range.min,
        rb.output.range.max,
    ];
    t.extend(&xs);
    t.extend(&ys);
    for (cells, k) in [(&cs, ks), (&cr, kr)] {
        for slots in cells {
            t.push(slots.len() as f64);
            for s in 0..k {
                t.extend(slots.get(s).copied().unwrap_or([0.0; RULE_CELLS_SLOT]));
            }
        }
    }
    t.extend(rb.rules.iter().map(|&o| o as f64));
    t.extend(rb.output.terms.iter().flat_map(corners));
    if rb.defuzzifier == Defuzzifier::Centroid && output_is_partition(&rb.output) {
        t[1] = fuzzy::RULE_CELLS_PARTITION_CENTROID;
    }
    Ok(t)
}

/// True when the closed-form centroid applies: the output terms are a
/// complementary triangular partition of at most
/// [`fuzzy::RULE_CELLS_PARTITION_TERMS`] terms and every peak lies in the
/// universe (the universe may cut the outer halves of the end terms).
fn output_is_partition(u: &Universe) -> bool {
    let (lo, hi) = (u.range.min, u.range.max);
    u.terms.len() <= fuzzy::RULE_CELLS_PARTITION_TERMS
        && partition_is_complementary(u)
        && u.terms.iter().all(|t| t.b >= lo && t.b <= hi)
}

/// Checks the table against [`eval2`] on a grid through every knot and
/// between them, within [`tolerance`]: bit for bit for the cells replaying
/// the sweep, within [`TOLERANCE`] of the output scale for the bilinear
/// form and the closed-form centroid.
fn verify(rb: &RuleBase, rate: &Universe, table: &Table2) -> Result<(), String> {
    let grid = |u: &Universe| {
        let (knots, _) = intervals(u);
        let mut g = Vec::new();
        for w in knots.windows(2) {
            g.extend((0..5).map(|k| w[0] + (w[1] - w[0]) * k as f64 / 5.0));
        }
        g.push(u.range.max);
        g
    };
    let tol = tolerance(rb, table);
    for &x in &grid(&rb.input) {
        for &y in &grid(rate) {
            let (got, want) = (table.eval(rb, x, y), eval2(rb, x, y));
            let err = (got - want).abs();
            if err.is_nan() || err > tol {
                return Err(format!(
                    "rule base `{}`: the compiled form gives {got} at ({x}, {y}), the rules {want}",
                    rb.name
                ));
            }
        }
    }
    Ok(())
}
