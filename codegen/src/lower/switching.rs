//! The switching function σ of a surface (docs/model.md §3.1) and the fuzzy
//! switching term (§3.7): sign, sat, tanh, or a rule base lowered to the
//! cheapest exact kernel (identity, piecewise-linear table, centre of
//! average, centroid; for two inputs, the tables of [`crate::closed_form2`]).
use fsmc_dsl::model::{Defuzzifier, RuleBase, Surface, SwitchingLaw, Universe};
use fsmc_runtime::Channel;

use super::builder::{Lw, ONE, V};
use super::LowerError;
use crate::closed_form::{self, Defuzz};
use crate::closed_form2::{self, Table2};
use crate::ir::*;

impl Lw<'_> {
    /// σ(s) of a surface's switching law (docs/model.md §3.1, §3.7); `sdot`
    /// the ṡ estimate when its rule base has two inputs.
    pub fn switching(&mut self, surf: &Surface, s: V, sdot: Option<V>) -> Result<V, LowerError> {
        let n = surf.channel.name();
        let up = n.to_uppercase();
        Ok(match &surf.law {
            SwitchingLaw::Sign => {
                let x = self.un(UnOp::Sign, s);
                self.name(x, &format!("sigma_{n}"))
            }
            SwitchingLaw::Sat { width } => {
                let w = self.k(
                    &format!("INV_SAT_WIDTH_{up}"),
                    1.0 / *width,
                    "1/Φ, Φ the boundary-layer width of sat(s/Φ).",
                );
                let x = self.mul(s, w);
                let x = self.clamp(x, Operand::Lit(-1.0), ONE);
                self.name(x, &format!("sigma_{n}"))
            }
            SwitchingLaw::Tanh { eps } => {
                let e = self.k(
                    &format!("INV_TANH_EPS_{up}"),
                    1.0 / *eps,
                    "1/ε of tanh(s/ε).",
                );
                let x = self.mul(s, e);
                let x = self.un(UnOp::Tanh, x);
                self.name(x, &format!("sigma_{n}"))
            }
            SwitchingLaw::Fuzzy {
                rule_base,
                scale,
                rate,
            } => {
                let sc = self.k(
                    &format!("INV_FUZZY_SCALE_{up}"),
                    1.0 / *scale,
                    "1/s_max, the fuzzy input scale (x = s/s_max).",
                );
                let rb = rule_base;
                let rbn = rb.name.to_uppercase();
                let lo = self.k(
                    &format!("{rbn}_INPUT_MIN"),
                    rb.input.range.min,
                    "Fuzzy input universe, lower end.",
                );
                let hi = self.k(
                    &format!("{rbn}_INPUT_MAX"),
                    rb.input.range.max,
                    "Fuzzy input universe, upper end.",
                );
                let x = self.mul(s, sc);
                let x = self.clamp(x, lo, hi);
                let x = self.name(x, &format!("x_{n}"));
                if let (Some(r), Some(u), Some(sdot)) = (rate, &rb.rate, sdot) {
                    let y = self.fuzzy_rate(rb, u, r.scale, sdot, &up)?;
                    let y = self.name(y, &format!("y_{n}"));
                    let f = self.fuzzy2(rb, x, y)?;
                    return Ok(self.name(f, &format!("sigma_{n}")));
                }
                if rb.rate.is_some() {
                    return Err(LowerError(format!(
                        "rule base {} has two inputs but the {n} surface has no ṡ",
                        rb.name
                    )));
                }
                if is_identity(rb) {
                    // F(x) = x exactly on the universe (docs/model.md §3.7; lint W002):
                    // the clamped input is the defuzzified output, no table needed.
                    self.block(&format!(
                        "Rule base `{}` is the identity on its universe: σ = F(x) = x",
                        rb.name
                    ));
                    return Ok(self.name(x, &format!("sigma_{n}")));
                }
                let call = self.fuzzy_call(rb)?;
                let f = self.push(Op::Fuzzy(call, x), Ty::Float);
                self.name(f, &format!("sigma_{n}"))
            }
        })
    }

    /// `y = clamp(ṡ_f / rate_scale)` to the rate universe.
    fn fuzzy_rate(
        &mut self,
        rb: &RuleBase,
        u: &Universe,
        rate_scale: f64,
        sdot: V,
        up: &str,
    ) -> Result<V, LowerError> {
        let rbn = rb.name.to_uppercase();
        let sc = self.k(
            &format!("INV_FUZZY_RATE_SCALE_{up}"),
            1.0 / rate_scale,
            "1/ṡ_max, the fuzzy rate scale (y = ṡ_f/ṡ_max).",
        );
        let lo = self.k(
            &format!("{rbn}_RATE_MIN"),
            u.range.min,
            "Fuzzy rate universe, lower end.",
        );
        let hi = self.k(
            &format!("{rbn}_RATE_MAX"),
            u.range.max,
            "Fuzzy rate universe, upper end.",
        );
        let y = self.mul(sdot, sc);
        Ok(self.clamp(y, lo, hi))
    }

    /// F(x, y) of a two-input rule base from its exact table
    /// ([`crate::closed_form2`]); one table per rule base.
    fn fuzzy2(&mut self, rb: &RuleBase, x: V, y: V) -> Result<V, LowerError> {
        let rbn = rb.name.to_uppercase();
        let built = closed_form2::build(rb).map_err(LowerError)?;
        let (call, data) = match built {
            Table2::Bilinear(t) => ("bilinear", t),
            Table2::RuleCells(t) => ("rule_cells", t),
        };
        let name = format!("{rbn}_{}", call.to_uppercase());
        let doc = format!(
            "Rule base `{}` (two inputs) for fsmc_runtime::fuzzy::{call} (layout in its docs), built and verified against the rules at lowering.",
            rb.name
        );
        let table = self.table(&name, &doc, TableData::Numbers(data));
        let op = if call == "bilinear" {
            Fuzzy2::Bilinear { table }
        } else {
            Fuzzy2::RuleCells { table }
        };
        Ok(self.push(Op::Fuzzy2(op, x, y), Ty::Float))
    }

    fn fuzzy_call(&mut self, rb: &RuleBase) -> Result<Fuzzy, LowerError> {
        let rbn = rb.name.to_uppercase();
        let input: Vec<[f64; 3]> = rb.input.terms.iter().map(|t| [t.a, t.b, t.c]).collect();
        let cons: Vec<[f64; 3]> = rb
            .rules
            .iter()
            .map(|&o| {
                let t = &rb.output.terms[o];
                [t.a, t.b, t.c]
            })
            .collect();
        let (in_lo, in_hi) = (rb.input.range.min, rb.input.range.max);
        let peaks: Vec<f64> = cons.iter().map(|t| t[1]).collect();
        // Any rule base but the complementary centre of average (already
        // piecewise linear) is lowered to its closed form when it has one.
        let closed = match rb.defuzzifier {
            Defuzzifier::CenterOfAverage if !complementary(&input, in_lo, in_hi) => {
                closed_form::build(
                    &input,
                    in_lo,
                    in_hi,
                    Defuzz::CenterOfAverage { peaks: &peaks },
                )
            }
            Defuzzifier::Centroid => closed_form::build(
                &input,
                in_lo,
                in_hi,
                Defuzz::Centroid {
                    consequents: &cons,
                    lo: rb.output.range.min,
                    hi: rb.output.range.max,
                },
            ),
            Defuzzifier::CenterOfAverage => None,
        };
        if let Some(data) = closed {
            let what = match rb.defuzzifier {
                Defuzzifier::CenterOfAverage => "centre of average, P/Q of degree 1/1",
                Defuzzifier::Centroid => "centroid, P/Q of degree 3/2",
            };
            let table = self.table(
                &format!("{rbn}_CLOSED_FORM"),
                &format!(
                    "Rule base `{}` in closed form ({what} between breakpoints; layout in \
                     fsmc_runtime::fuzzy::closed_form), built from the exact sweep at lowering.",
                    rb.name
                ),
                TableData::Numbers(data),
            );
            return Ok(Fuzzy::ClosedForm { table });
        }
        Ok(match rb.defuzzifier {
            Defuzzifier::CenterOfAverage => {
                if complementary(&input, rb.input.range.min, rb.input.range.max) {
                    let knots: Vec<f64> = input.iter().map(|t| t[1]).collect();
                    let slopes: Vec<f64> = (0..knots.len() - 1)
                        .map(|i| (peaks[i + 1] - peaks[i]) / (knots[i + 1] - knots[i]))
                        .collect();
                    let kn = self.table(&format!("{rbn}_KNOTS"), "Input term peaks (complementary partition: centre of average is piecewise linear through them).", TableData::Numbers(knots));
                    let va = self.table(
                        &format!("{rbn}_VALUES"),
                        "Consequent peaks of the rule of each input term.",
                        TableData::Numbers(peaks),
                    );
                    let sl = self.table(
                        &format!("{rbn}_SLOPES"),
                        "Slopes between consecutive knots.",
                        TableData::Numbers(slopes),
                    );
                    Fuzzy::Table {
                        knots: kn,
                        values: va,
                        slopes: sl,
                    }
                } else {
                    let it = self.table(
                        &format!("{rbn}_INPUT"),
                        "Input terms [a, b, c].",
                        TableData::Triangles(input),
                    );
                    let pk = self.table(
                        &format!("{rbn}_PEAKS"),
                        "Consequent peak of each rule.",
                        TableData::Numbers(peaks),
                    );
                    Fuzzy::CenterOfAverage {
                        input: it,
                        peaks: pk,
                    }
                }
            }
            Defuzzifier::Centroid => {
                let it = self.table(
                    &format!("{rbn}_INPUT"),
                    "Input terms [a, b, c].",
                    TableData::Triangles(input),
                );
                let ct = self.table(
                    &format!("{rbn}_CONSEQUENTS"),
                    "Consequent term [a, b, c] of each rule.",
                    TableData::Triangles(cons),
                );
                let lo = self.const_id(
                    &format!("{rbn}_OUTPUT_MIN"),
                    rb.output.range.min,
                    "Fuzzy output universe, lower end.",
                );
                let hi = self.const_id(
                    &format!("{rbn}_OUTPUT_MAX"),
                    rb.output.range.max,
                    "Fuzzy output universe, upper end.",
                );
                Fuzzy::Centroid {
                    input: it,
                    consequents: ct,
                    lo,
                    hi,
                }
            }
        })
    }
}

/// True when centre of average over a complementary input partition maps
/// every input term's peak to itself and the universe ends at the end peaks:
/// then F is piecewise linear through (b_i, b_i), i.e. F(x) = x on the
/// (clamped) universe.
fn is_identity(rb: &RuleBase) -> bool {
    let input: Vec<[f64; 3]> = rb.input.terms.iter().map(|t| [t.a, t.b, t.c]).collect();
    let (lo, hi) = (rb.input.range.min, rb.input.range.max);
    rb.defuzzifier == Defuzzifier::CenterOfAverage
        && complementary(&input, lo, hi)
        && input.first().is_some_and(|t| t[1] == lo)
        && input.last().is_some_and(|t| t[1] == hi)
        && rb.rules.len() == input.len()
        && rb
            .rules
            .iter()
            .zip(&input)
            .all(|(&o, t)| rb.output.terms.get(o).is_some_and(|c| c.b == t[1]))
}

pub(super) fn axis_word(c: Channel) -> &'static str {
    match c {
        Channel::X => "North (x)",
        Channel::Y => "East (y)",
        Channel::Z => "Down (z)",
        Channel::Roll => "Roll",
        Channel::Pitch => "Pitch",
        Channel::Yaw => "Yaw",
    }
}

pub(super) fn validate_rule_base(rb: &RuleBase) -> Result<(), LowerError> {
    if rb.input.terms.is_empty() || rb.rules.len() != rb.input.terms.len() * rb.columns() {
        return Err(LowerError(format!(
            "rule base {}: one rule per input term (per pair of terms with two inputs) needed",
            rb.name
        )));
    }
    if rb.rules.iter().any(|&o| o >= rb.output.terms.len()) {
        return Err(LowerError(format!(
            "rule base {}: a rule names a missing output term",
            rb.name
        )));
    }
    Ok(())
}

/// True when the input terms form a complementary (Ruspini) partition of
/// `[lo, hi]`: strictly increasing peaks, term i spanning exactly
/// `[b_(i−1), b_(i+1)]`, and the end terms covering the universe ends.
pub fn complementary(terms: &[[f64; 3]], lo: f64, hi: f64) -> bool {
    let n = terms.len();
    if n < 2 {
        return false;
    }
    for i in 0..n {
        let [a, b, c] = terms[i];
        if i > 0 && !(terms[i - 1][1] < b && a == terms[i - 1][1]) {
            return false;
        }
        if i + 1 < n && c != terms[i + 1][1] {
            return false;
        }
    }
    let [a0, b0, _] = terms[0];
    let [_, bn, cn] = terms[n - 1];
    let left = b0 <= lo || a0 < lo || a0 == b0;
    let right = bn >= hi || cn > hi || cn == bn;
    left && right
}
