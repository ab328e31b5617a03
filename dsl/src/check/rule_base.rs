//! The rules of a rule base, one input or two (docs/fuzzy.md): one complete
//! table of consequents, however the rules are written (`NB -> NB`,
//! `if s is NB and ds is PS then u is ZE`, `rules table { … }`), and the
//! checks that judge the function it defines: no gap in a universe (E032),
//! the sector condition (E039), a two-input table monotone in each input
//! (E083), and the lints W002 (one input that is exactly `sat`), W010 (a
//! two-input table that is not odd-symmetric) and W011 (a two-input rule
//! base that is exactly a function of `s + λ·ṡ`).

use super::*;

/// The checked rules of a rule base: `cells[i * columns + j]` is the output
/// term of input term i and rate term j (`columns` = 1 with one input), and
/// `spans[k]` where cell k was written.
pub(super) struct RuleCells {
    pub cells: Vec<usize>,
    pub spans: Vec<Span>,
    pub columns: usize,
}

/// One rule as written: its cell `(i, j)`, its output term, its span.
type Written = ((usize, usize), usize, Span);

impl Checker<'_> {
    /// E013 (unknown term), E037 (missing rule), E038 (two rules for a
    /// cell), E080 (a rule of the wrong form), E081 (a table of the wrong
    /// shape): exactly one rule per cell, naming known terms.
    pub(super) fn check_rules(
        &mut self,
        rb: &RuleBaseAst,
        inputs: &[(&UniverseAst, &model::Universe)],
        output: (&UniverseAst, &model::Universe),
        rules: &RulesAst,
    ) -> Option<RuleCells> {
        let rows = inputs[0].1.terms.len();
        let columns = inputs.get(1).map_or(1, |u| u.1.terms.len());
        let written = match rules.table {
            Some(table) => self.table_rules(rb, inputs, output, rules, table)?,
            None => {
                let mut ok = true;
                let mut written = Vec::new();
                // With two inputs, one E080 for the first `->` rule says it all.
                let first_arrow = rules
                    .rules
                    .iter()
                    .position(|r| matches!(r, RuleAst::Arrow { .. }));
                for (k, r) in rules.rules.iter().enumerate() {
                    if inputs.len() == 2
                        && matches!(r, RuleAst::Arrow { .. })
                        && Some(k) != first_arrow
                    {
                        ok = false;
                        continue;
                    }
                    match self.written_rule(rb, inputs, output, r) {
                        Some(w) => written.push(w),
                        None => ok = false,
                    }
                }
                if !ok {
                    return None;
                }
                written
            }
        };
        let mut grid: Vec<Option<(usize, Span)>> = vec![None; rows * columns];
        let mut ok = true;
        for ((i, j), o, span) in written {
            match grid[i * columns + j] {
                Some((_, first)) => {
                    ok = false;
                    let what = if columns == 1 {
                        format!("input term `{}`", inputs[0].1.terms[i].name)
                    } else {
                        cell_name(inputs, i, j)
                    };
                    self.emit(
                        Diag::error("E038", format!("two rules for {what}"))
                            .at(span, "second rule")
                            .also(first, "first rule")
                            .help(if columns == 1 {
                                "each input term has exactly one rule"
                            } else {
                                "each pair of input terms has exactly one rule"
                            }),
                    );
                }
                None => grid[i * columns + j] = Some((o, span)),
            }
        }
        let missing: Vec<usize> = (0..grid.len()).filter(|&k| grid[k].is_none()).collect();
        if ok && !missing.is_empty() {
            ok = false;
            self.missing_rules(rb, inputs, rules, &missing, columns);
        }
        if !ok {
            return None;
        }
        let (cells, spans) = grid
            .into_iter()
            .map(|c| c.unwrap_or((0, rules.span)))
            .unzip();
        Some(RuleCells {
            cells,
            spans,
            columns,
        })
    }

    /// E037: the cells no rule covers, named.
    fn missing_rules(
        &mut self,
        rb: &RuleBaseAst,
        inputs: &[(&UniverseAst, &model::Universe)],
        rules: &RulesAst,
        missing: &[usize],
        columns: usize,
    ) {
        let names: Vec<String> = missing
            .iter()
            .map(|&k| {
                if columns == 1 {
                    inputs[0].1.terms[k].name.clone()
                } else {
                    format!(
                        "({}, {})",
                        inputs[0].1.terms[k / columns].name,
                        inputs[1].1.terms[k % columns].name
                    )
                }
            })
            .collect();
        // One input lists every missing term; a 7×7 table, the first six.
        let limit = if columns == 1 { names.len() } else { 6 };
        let shown: Vec<&str> = names.iter().take(limit).map(String::as_str).collect();
        let more = match names.len().saturating_sub(shown.len()) {
            0 => String::new(),
            n => format!(" and {n} more"),
        };
        let (label, help) = if columns == 1 {
            (
                format!("{} input term(s) without a rule", missing.len()),
                format!("add `{} -> …`", names[0]),
            )
        } else {
            let (i, j) = (missing[0] / columns, missing[0] % columns);
            (
                format!(
                    "{} of {} cells without a rule",
                    missing.len(),
                    inputs[0].1.terms.len() * columns
                ),
                format!(
                    "add `if {} is {} and {} is {} then … is …`",
                    inputs[0].1.name,
                    inputs[0].1.terms[i].name,
                    inputs[1].1.name,
                    inputs[1].1.terms[j].name
                ),
            )
        };
        self.emit(
            Diag::error(
                "E037",
                format!(
                    "rule base `{}` has no rule for {}{more}",
                    rb.name.name,
                    list(&shown)
                ),
            )
            .at(rules.span, label)
            .help(help),
        );
    }

    /// The cell and output term of one rule of a `rules { … }` block.
    fn written_rule(
        &mut self,
        rb: &RuleBaseAst,
        inputs: &[(&UniverseAst, &model::Universe)],
        output: (&UniverseAst, &model::Universe),
        r: &RuleAst,
    ) -> Option<Written> {
        let out_names = term_names(output.1);
        match r {
            RuleAst::Arrow {
                input,
                output: o,
                span,
            } => {
                if inputs.len() == 2 {
                    self.emit(
                        Diag::error(
                            "E080",
                            format!("`->` rules take one input; rule base `{}` has two", rb.name.name),
                        )
                        .at(*span, "a one-input rule")
                        .help(format!(
                            "write `if {} is {} and {} is … then {} is {}`, or the whole table as `rules table {{ … }}`",
                            inputs[0].1.name, input.name, inputs[1].1.name, output.1.name, o.name
                        )),
                    );
                    return None;
                }
                let i = self.check_rule_term(input, &term_names(inputs[0].1), inputs[0].0);
                let o = self.check_rule_term(o, &out_names, output.0);
                Some(((i?, 0), o?, *span))
            }
            RuleAst::If {
                conditions,
                output: (var, term),
                span,
            } => {
                let cell = self.if_conditions(rb, inputs, conditions, *span);
                let out_var = self.check_rule_variable(var, &[output.1], "the output");
                let o = self.check_rule_term(term, &out_names, output.0);
                out_var?;
                Some((cell?, o?, *span))
            }
            RuleAst::Cell(term) => {
                self.emit(
                    Diag::error("E080", format!("a bare term `{}` among the rules", term.name))
                        .at(term.span, "neither `a -> b` nor `if … then …`")
                        .help("write `NB -> NB` (one input), `if s is NB and ds is NB then u is NB`, or `rules table { … }` for a table"),
                );
                None
            }
        }
    }

    /// The cell of `if a is X [and b is Y] then …`: each input named once.
    fn if_conditions(
        &mut self,
        rb: &RuleBaseAst,
        inputs: &[(&UniverseAst, &model::Universe)],
        conditions: &[(Ident, Ident)],
        span: Span,
    ) -> Option<(usize, usize)> {
        let universes: Vec<&model::Universe> = inputs.iter().map(|u| u.1).collect();
        let mut cell = [None::<usize>; 2];
        let mut ok = true;
        for (var, term) in conditions {
            let Some(k) = self.check_rule_variable(var, &universes, "an input") else {
                ok = false;
                continue;
            };
            if cell[k].is_some() {
                ok = false;
                self.emit(
                    Diag::error(
                        "E080",
                        format!("input `{}` named twice in one rule", var.name),
                    )
                    .at(var.span, "again here")
                    .help("each condition names a different input"),
                );
                continue;
            }
            match self.check_rule_term(term, &term_names(inputs[k].1), inputs[k].0) {
                Some(t) => cell[k] = Some(t),
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        let absent: Vec<&str> = (0..inputs.len())
            .filter(|&k| cell[k].is_none())
            .map(|k| inputs[k].1.name.as_str())
            .collect();
        if !absent.is_empty() {
            self.emit(
                Diag::error(
                    "E080",
                    format!(
                        "a rule of `{}` says nothing of {}",
                        rb.name.name,
                        list(&absent)
                    ),
                )
                .at(span, "every rule names every input")
                .help(format!("add `and {} is …`", absent[0])),
            );
            return None;
        }
        Some((cell[0]?, cell[1].unwrap_or(0)))
    }

    /// E080: a rule's variable is one of `universes`; returns its index.
    fn check_rule_variable(
        &mut self,
        var: &Ident,
        universes: &[&model::Universe],
        what: &str,
    ) -> Option<usize> {
        if let Some(k) = universes.iter().position(|u| u.name == var.name) {
            return Some(k);
        }
        let names: Vec<&str> = universes.iter().map(|u| u.name.as_str()).collect();
        self.emit(
            Diag::error(
                "E080",
                format!("`{}` is not {what} of this rule base", var.name),
            )
            .at(var.span, format!("expected {}", list(&names)))
            .help(help_known(&var.name, &names, "the names")),
        );
        None
    }

    /// `rules table { … }`: one row per line, one row per term of the first
    /// input, one cell per term of the second (E080, E081).
    fn table_rules(
        &mut self,
        rb: &RuleBaseAst,
        inputs: &[(&UniverseAst, &model::Universe)],
        output: (&UniverseAst, &model::Universe),
        rules: &RulesAst,
        table: Span,
    ) -> Option<Vec<Written>> {
        if inputs.len() != 2 {
            self.emit(
                Diag::error(
                    "E080",
                    format!(
                        "a rule table needs two inputs; rule base `{}` has one",
                        rb.name.name
                    ),
                )
                .at(table, "a table of two inputs")
                .help("write the rules as `rules { NB -> NB … }`"),
            );
            return None;
        }
        let mut rows: Vec<(usize, Vec<&Ident>)> = Vec::new();
        for r in &rules.rules {
            let RuleAst::Cell(term) = r else {
                self.emit(
                    Diag::error("E080", "a rule table holds output terms only")
                        .at(r.span(), "a rule inside `rules table`")
                        .help("write either the table or `if … then …` rules, in `rules { … }`"),
                );
                return None;
            };
            let line = self.r.line_of(term.span);
            match rows.last_mut() {
                Some((l, cells)) if *l == line => cells.push(term),
                _ => rows.push((line, vec![term])),
            }
        }
        let (s, ds) = (inputs[0].1, inputs[1].1);
        if rows.len() != s.terms.len() {
            self.emit(
                Diag::error(
                    "E081",
                    format!("the rule table of `{}` has {} rows; expected {}", rb.name.name, rows.len(), s.terms.len()),
                )
                .at(rules.span, format!("one row per term of `{}`", s.name))
                .help(format!(
                    "write one line per term of `{}` ({}), each with one output term per term of `{}`",
                    s.name,
                    list(&term_names(s)),
                    ds.name
                )),
            );
            return None;
        }
        let out_names = term_names(output.1);
        let mut written = Vec::new();
        let mut ok = true;
        for (i, (_, cells)) in rows.iter().enumerate() {
            if cells.len() != ds.terms.len() {
                ok = false;
                self.emit(
                    Diag::error(
                        "E081",
                        format!(
                            "row {} (`{} is {}`) of the rule table has {} cells; expected {}",
                            i + 1,
                            s.name,
                            s.terms[i].name,
                            cells.len(),
                            ds.terms.len()
                        ),
                    )
                    .at(cells[0].span, "this row")
                    .help(format!(
                        "one output term per term of `{}`: {}",
                        ds.name,
                        list(&term_names(ds))
                    )),
                );
                continue;
            }
            for (j, term) in cells.iter().enumerate() {
                match self.check_rule_term(term, &out_names, output.0) {
                    Some(o) => written.push(((i, j), o, term.span)),
                    None => ok = false,
                }
            }
        }
        ok.then_some(written)
    }

    /// E013: a rule names a term of its universe.
    fn check_rule_term(&mut self, name: &Ident, names: &[&str], u: &UniverseAst) -> Option<usize> {
        if let Some(i) = names.iter().position(|n| *n == name.name) {
            return Some(i);
        }
        let kind = if u.is_input { "input" } else { "output" };
        self.emit(
            Diag::error("E013", format!("unknown {kind} term `{}`", name.name))
                .at(name.span, format!("not a term of `{}`", u.name.name))
                .also(
                    u.name.span,
                    format!("{kind} `{}` declared here", u.name.name),
                )
                .help(help_known(&name.name, names, "its terms")),
        );
        None
    }

    /// E032: every point of each input universe has Σμ > 0 (else centre of
    /// average divides by zero). Σμ changes shape only at term corners, so
    /// the corners and the midpoints between them decide it exactly.
    pub(super) fn check_gaps(&mut self, rb: &model::RuleBase, inputs: &[&UniverseAst]) -> bool {
        let universes = std::iter::once(&rb.input).chain(rb.rate.as_ref());
        for (u, ast) in universes.zip(inputs) {
            let pts = fuzzy::breakpoints_of(u);
            let mut candidates = pts.clone();
            candidates.extend(pts.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            candidates.sort_by(f64::total_cmp);
            if let Some(x) = candidates
                .into_iter()
                .find(|&x| fuzzy::total_membership(&u.terms, x) <= 0.0)
            {
                self.emit(
                    Diag::error(
                        "E032",
                        format!("gap in universe `{}`: no term covers {x}", ast.name.name),
                    )
                    .at(ast.name.span, format!("every membership is 0 at {x}"))
                    .help(
                        "make neighbouring triangles overlap: each foot at or beyond the next peak",
                    ),
                );
                return false;
            }
        }
        true
    }

    /// E039: the sector condition x·F(x) > 0 for x ≠ 0 (docs/model.md §3.7),
    /// for two inputs along ṡ = 0: x·F(x, 0) > 0 (at rest the rule base
    /// pushes s towards 0), on a fine grid plus every breakpoint and points
    /// next to 0.
    pub(super) fn check_sector(
        &mut self,
        rb: &model::RuleBase,
        ast: &RuleBaseAst,
        cells: &RuleCells,
    ) -> bool {
        let (lo, hi) = (rb.input.range.min, rb.input.range.max);
        let rate = rb.rate.as_ref().map(|u| (u.range.min, u.range.max));
        let bad = if !(lo < 0.0 && hi > 0.0) {
            Some(("input", lo, hi))
        } else {
            rate.filter(|(a, b)| !(*a < 0.0 && *b > 0.0))
                .map(|(a, b)| ("rate", a, b))
        };
        if let Some((which, lo, hi)) = bad {
            self.emit(
                Diag::error("E039", format!("rule base `{}` is not sector-bounded: its {which} universe {lo} .. {hi} does not contain 0 inside", rb.name))
                    .at(ast.name.span, "F cannot change sign with s")
                    .help("use a universe symmetric about 0, e.g. `-1 .. 1`"),
            );
            return false;
        }
        const N: usize = 2000;
        let mut xs: Vec<f64> = (0..=N)
            .map(|i| lo + (hi - lo) * i as f64 / N as f64)
            .collect();
        for b in fuzzy::breakpoints(rb) {
            let eps = (hi - lo) * 1e-9;
            xs.extend([b, b - eps, b + eps]);
        }
        for k in 1..=9 {
            let d = (hi - lo) * 10f64.powi(-k);
            xs.extend([d, -d]);
        }
        xs.retain(|x| *x != 0.0 && *x >= lo && *x <= hi);
        xs.sort_by(f64::total_cmp);
        let Some(&x) = xs.iter().find(|&&x| x * fuzzy::eval2(rb, x, 0.0) <= 0.0) else {
            return true;
        };
        let f = fuzzy::eval2(rb, x, 0.0);
        let (at, both) = match rb.rate {
            None => (format!("F({x}) = {f}"), "x·F(x) must be > 0 for x ≠ 0"),
            Some(_) => (
                format!("F({x}, 0) = {f}"),
                "x·F(x, 0) must be > 0 for x ≠ 0",
            ),
        };
        let mut d = Diag::error(
            "E039",
            format!("rule base `{}` is not sector-bounded: {at}", rb.name),
        );
        d = match offending_rule(rb, cells, x) {
            Some((span, peak)) => d
                .at(
                    span,
                    format!(
                        "fires at s = {x} with output peak {peak}, not of the sign of s: {both}"
                    ),
                )
                .also(ast.name.span, "in this rule base"),
            None => d.at(ast.name.span, both),
        };
        self.emit(d.help("negative inputs must map to negative outputs and positive to positive (e.g. NB -> NB … PB -> PB); otherwise the fuzzy term breaks the Lyapunov argument"));
        false
    }

    /// E083: a two-input table is monotone non-decreasing in each input
    /// (the output terms are in peak order, E031): along every row and
    /// every column the consequent never falls. A table that falls cannot
    /// guarantee the reaching condition (docs/fuzzy.md).
    pub(super) fn check_monotone(&mut self, rb: &model::RuleBase, cells: &RuleCells) -> bool {
        let Some(rate) = &rb.rate else { return true };
        let (rows, columns) = (rb.input.terms.len(), cells.columns);
        let at = |i: usize, j: usize| i * columns + j;
        let mut falls: Vec<(usize, usize)> = Vec::new();
        for i in 0..rows {
            for j in 0..columns {
                if j + 1 < columns && cells.cells[at(i, j + 1)] < cells.cells[at(i, j)] {
                    falls.push((at(i, j), at(i, j + 1)));
                }
                if i + 1 < rows && cells.cells[at(i + 1, j)] < cells.cells[at(i, j)] {
                    falls.push((at(i, j), at(i + 1, j)));
                }
            }
        }
        let Some(&(a, b)) = falls.first() else {
            return true;
        };
        let name = |k: usize| {
            format!(
                "({}, {}) → {}",
                rb.input.terms[k / columns].name,
                rate.terms[k % columns].name,
                rb.output.terms[cells.cells[k]].name
            )
        };
        let along = if b == a + 1 {
            &rate.name
        } else {
            &rb.input.name
        };
        let mut d = Diag::error(
            "E083",
            format!(
                "rule base `{}` is not monotone: the output falls from {} to {} as `{along}` rises",
                rb.name,
                name(a),
                name(b)
            ),
        )
        .at(cells.spans[b], format!("below its neighbour {}", name(a)))
        .also(cells.spans[a], "this cell");
        for &(a, b) in falls.iter().skip(1).take(4) {
            d = d.also(cells.spans[b], format!("falls too, after {}", name(a)));
        }
        if falls.len() > 5 {
            d = d.note(format!("{} falling pairs in all", falls.len()));
        }
        self.emit(d.help("the output must be non-decreasing in each input: along each row and each column, consequents keep their order (NB … PB) or stay"));
        false
    }

    /// W010 (odd symmetry) and W011 (a function of `s + λ·ṡ`) for a
    /// two-input rule base; `allow W010` / `allow W011` acknowledge them.
    pub(super) fn lint_two_input(
        &mut self,
        rb: &model::RuleBase,
        ast: &RuleBaseAst,
        cells: &RuleCells,
    ) {
        let allowed = |code: &str| {
            self.allowed_lints
                .iter()
                .any(|(n, c)| *n == rb.name && *c == code)
        };
        let (w010, w011) = (!allowed("W010"), !allowed("W011"));
        if w010 {
            if let Some((a, b)) = asymmetric_cells(rb) {
                let rate = rb.rate.as_ref().expect("two inputs");
                let name = |k: usize| {
                    format!(
                        "({}, {}) → {}",
                        rb.input.terms[k / cells.columns].name,
                        rate.terms[k % cells.columns].name,
                        rb.output.terms[rb.rules[k]].name
                    )
                };
                self.emit(
                    Diag::warning("W010", format!("rule base `{}` is not odd-symmetric: {} but {}", rb.name, name(a), name(b)))
                        .at(cells.spans[b], "not the mirror of")
                        .also(cells.spans[a], "this cell")
                        .note("F(−s, −ṡ) = −F(s, ṡ) makes the surface reach 0 alike from both sides (docs/fuzzy.md); symmetric terms and a table whose mirrored cells have mirrored outputs give it")
                        .help("mirror the table through its centre, or write `allow W010` in the rule base to keep it knowingly"),
                );
            }
        }
        if w011 {
            if let Some(lambda) = fuzzy::reduces_to_sum(rb) {
                let rate = rb.rate.as_ref().expect("two inputs");
                self.emit(
                    Diag::warning(
                        "W011",
                        format!(
                            "rule base `{}` is exactly a function of {} + {}·{}",
                            rb.name,
                            rb.input.name,
                            plain(lambda),
                            rate.name
                        ),
                    )
                    .at(ast.name.span, "product AND, centre of average, a table constant along its anti-diagonals")
                    .note("on every cell of the table the output is linear in s + λ·ṡ, so the two inputs act as one (docs/fuzzy.md)")
                    .help(format!(
                        "a one-input rule base on s + {}·ṡ is the same controller; change the table or write `allow W011` to keep it knowingly",
                        plain(lambda)
                    )),
                );
            }
        }
    }
}

/// The names of a universe's terms, in order.
fn term_names(u: &model::Universe) -> Vec<&str> {
    u.terms.iter().map(|t| t.name.as_str()).collect()
}

/// `s is NB and ds is PS`.
fn cell_name(inputs: &[(&UniverseAst, &model::Universe)], i: usize, j: usize) -> String {
    format!(
        "`{} is {} and {} is {}`",
        inputs[0].1.name, inputs[0].1.terms[i].name, inputs[1].1.name, inputs[1].1.terms[j].name
    )
}

/// The first pair of cells `(k, mirror of k)` whose outputs are not mirrored,
/// when every universe is symmetric; `None` when the rule base is odd
/// (or its universes are not symmetric: then the table cannot be).
fn asymmetric_cells(rb: &model::RuleBase) -> Option<(usize, usize)> {
    let rate = rb.rate.as_ref()?;
    let symmetric = |u: &model::Universe| {
        let n = u.terms.len();
        u.range.min == -u.range.max
            && (0..n).all(|k| {
                let (t, m) = (&u.terms[k], &u.terms[n - 1 - k]);
                t.a == -m.c && t.b == -m.b && t.c == -m.a
            })
    };
    if !(symmetric(&rb.input) && symmetric(rate) && symmetric(&rb.output)) {
        return None;
    }
    let (rows, columns, outs) = (
        rb.input.terms.len(),
        rate.terms.len(),
        rb.output.terms.len(),
    );
    (0..rows * columns).find_map(|k| {
        let (i, j) = (k / columns, k % columns);
        let m = (rows - 1 - i) * columns + (columns - 1 - j);
        (rb.rules[m] != outs - 1 - rb.rules[k]).then_some((m.min(k), m.max(k)))
    })
}

/// The span of the cell that fires most at `(x, 0)` with an output peak
/// not of the sign of `x`, and that peak.
fn offending_rule(rb: &model::RuleBase, cells: &RuleCells, x: f64) -> Option<(Span, f64)> {
    let rate_mu = |j: usize| match &rb.rate {
        None => 1.0,
        Some(u) => fuzzy::membership(&u.terms[j], 0.0),
    };
    let (k, _, peak) = (0..rb.rules.len())
        .filter_map(|k| {
            let (i, j) = (k / cells.columns, k % cells.columns);
            let mu = fuzzy::membership(&rb.input.terms[i], x).min(rate_mu(j));
            let peak = rb.output.terms.get(rb.rules[k])?.b;
            (mu > 0.0 && peak * x <= 0.0).then_some((k, mu, peak))
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    Some((cells.spans[k], peak))
}

/// W002: centre of average with F(x) = x on a symmetric universe [-L, L]
/// is exactly the boundary layer `sat`. For centre of average F is a ratio
/// of linear functions between breakpoints, so agreement at both ends and
/// the midpoint of every piece proves it everywhere. `allow W002` in the
/// rule base acknowledges it (the warning is then not reported).
impl Checker<'_> {
    pub(super) fn lint_equivalent_sat(&mut self, rb: &model::RuleBase, name_span: Span) {
        let (lo, hi) = (rb.input.range.min, rb.input.range.max);
        if self
            .allowed_lints
            .iter()
            .any(|(n, c)| *n == rb.name && *c == "W002")
        {
            return;
        }
        if rb.rate.is_some() || rb.defuzzifier != model::Defuzzifier::CenterOfAverage || lo != -hi {
            return;
        }
        let pts = fuzzy::breakpoints(rb);
        let mut xs = pts.clone();
        xs.extend(pts.windows(2).map(|w| 0.5 * (w[0] + w[1])));
        let tol = 1e-12 * hi;
        if !xs.iter().all(|&x| (fuzzy::eval(rb, x) - x).abs() <= tol) {
            return;
        }
        let (what, suggestion) = if hi == 1.0 {
            (
                "exactly the boundary layer `sat(s/scale)`".to_string(),
                "write `switch sat(S)` where the surfaces say `fuzzy(…, scale S)`; keep the fuzzy rule base only if you change its terms, rules or defuzzifier, or write `allow W002` in it to keep it knowingly".to_string(),
            )
        } else {
            (
                format!("exactly {hi}·sat(s/({hi}·scale))"),
                format!("write `switch sat({hi}·S)` with the gain multiplied by {hi}, where the surfaces say `fuzzy(…, scale S)`, or write `allow W002` in the rule base to keep it knowingly"),
            )
        };
        self.emit(
            Diag::warning("W002", format!("rule base `{}` is {what}", rb.name))
                .at(name_span, "evenly spaced complementary triangles, identity rules, centre of average")
                .note("F(x) = x on the universe (docs/model.md §3.7), so the fuzzy term adds nothing over `sat`")
                .help(suggestion),
        );
    }
}
