//! `fsmc fmt`: the canonical text of a parsed file. Four-space indent, one
//! item per line; a block or group goes on one line when it fits in
//! [`WIDTH`] columns and holds no comment. Numbers and units are printed as
//! written (`1/3` stays `1/3`), `+-` becomes `±`. Comments are kept: each
//! is printed before the item that follows it, or after the item it trails
//! on the same source line.

use crate::ast::*;

pub const WIDTH: usize = 100;

pub fn format(file: &File, src: &str) -> String {
    let mut f = Fmt {
        src,
        comments: &file.comments,
        next: 0,
        out: Vec::new(),
        last_end: None,
        indent: 0,
    };
    for (i, item) in file.items.iter().enumerate() {
        if i > 0 {
            f.blank();
        }
        match item {
            Item::Controller(c) => f.controller(c),
            Item::Plant(p) => f.plant(p),
            Item::Environment(e) => f.environment(e),
            Item::RuleBase(rb) => f.rulebase(rb),
        }
    }
    f.flush_before(usize::MAX);
    let mut s = f.out.join("\n");
    s.push('\n');
    s
}

struct Fmt<'a> {
    src: &'a str,
    comments: &'a [Comment],
    next: usize,
    out: Vec<String>,
    /// Source end of the last item printed (for trailing comments).
    last_end: Option<usize>,
    indent: usize,
}

impl Fmt<'_> {
    fn same_line(&self, a: usize, b: usize) -> bool {
        let (a, b) = (a.min(b), a.max(b).min(self.src.len()));
        !self.src.get(a..b).unwrap_or("\n").contains('\n')
    }

    /// Prints every comment that starts before `pos`.
    fn flush_before(&mut self, pos: usize) {
        while let Some(c) = self.comments.get(self.next) {
            if c.span.start >= pos {
                break;
            }
            self.next += 1;
            let trailing = match self.last_end {
                Some(e) => {
                    e <= c.span.start && self.same_line(e, c.span.start) && !c.text.contains('\n')
                }
                None => false,
            };
            match self.out.last_mut() {
                Some(last) if trailing => {
                    last.push_str("  ");
                    last.push_str(&c.text);
                }
                _ => {
                    let pad = "    ".repeat(self.indent);
                    for (i, l) in c.text.lines().enumerate() {
                        // Continuation lines of a block comment keep their own indentation.
                        self.out.push(if i == 0 {
                            format!("{pad}{l}")
                        } else {
                            l.to_string()
                        });
                    }
                }
            }
            self.last_end = Some(c.span.end);
        }
    }

    fn line(&mut self, start: usize, end: usize, text: String) {
        self.flush_before(start);
        self.out
            .push(format!("{}{}", "    ".repeat(self.indent), text));
        self.last_end = Some(end);
    }

    /// Appends comments that trail the last printed item on its source line.
    fn flush_trailing(&mut self) {
        while let (Some(c), Some(e)) = (self.comments.get(self.next), self.last_end) {
            if !(e <= c.span.start && self.same_line(e, c.span.start) && !c.text.contains('\n')) {
                break;
            }
            self.flush_before(c.span.start + 1);
        }
    }

    fn blank(&mut self) {
        self.flush_trailing();
        if self.out.last().is_some_and(|l| !l.is_empty()) {
            self.out.push(String::new());
        }
    }

    fn has_comment_within(&self, span: Span) -> bool {
        self.comments
            .iter()
            .any(|c| c.span.start > span.start && c.span.start < span.end)
    }

    /// A `rules { … }` block; a `rules table { … }` keeps one row per line,
    /// its cells in aligned columns.
    fn rules(&mut self, r: &RulesAst) {
        if r.table.is_none() {
            let rules = r.rules.iter().map(|x| (x.span(), rule_text(x))).collect();
            self.block(r.span, "rules", rules);
            return;
        }
        let mut rows: Vec<Vec<&Ident>> = Vec::new();
        for x in &r.rules {
            let RuleAst::Cell(cell) = x else { continue };
            match rows.last_mut() {
                Some(row) if self.same_line(row[0].span.start, cell.span.start) => row.push(cell),
                _ => rows.push(vec![cell]),
            }
        }
        let width = rows
            .iter()
            .flatten()
            .map(|c| c.name.chars().count())
            .max()
            .unwrap_or(0);
        let start = rows.first().map_or(r.span.end, |row| row[0].span.start);
        self.line(
            r.span.start,
            start.min(r.span.start + 13),
            "rules table {".to_string(),
        );
        self.indent += 1;
        for row in &rows {
            let text: Vec<String> = row.iter().map(|c| format!("{:width$}", c.name)).collect();
            let end = row.last().map_or(row[0].span.end, |c| c.span.end);
            self.line(
                row[0].span.start,
                end,
                text.join(" ").trim_end().to_string(),
            );
        }
        self.flush_before(r.span.end.saturating_sub(1));
        self.indent -= 1;
        self.line(r.span.end.saturating_sub(1), r.span.end, "}".to_string());
    }

    /// `head { items }` on one line when short and comment-free, else one item per line.
    fn block(&mut self, span: Span, head: &str, items: Vec<(Span, String)>) {
        self.block_sep(span, head, items, "  ")
    }

    fn block_sep(&mut self, span: Span, head: &str, items: Vec<(Span, String)>, sep: &str) {
        let one = if items.is_empty() {
            format!("{head} {{ }}")
        } else {
            format!(
                "{head} {{ {} }}",
                items
                    .iter()
                    .map(|(_, t)| t.as_str())
                    .collect::<Vec<_>>()
                    .join(sep)
            )
        };
        if !self.has_comment_within(span) && one.len() + 4 * self.indent <= WIDTH {
            self.line(span.start, span.end, one);
            return;
        }
        let head_end = items.first().map(|(s, _)| s.start).unwrap_or(span.end);
        self.line(
            span.start,
            head_end.min(span.start + head.len() + 2),
            format!("{head} {{"),
        );
        self.indent += 1;
        for (s, t) in items {
            self.line(s.start, s.end, t);
        }
        self.flush_before(span.end.saturating_sub(1));
        self.indent -= 1;
        self.line(span.end.saturating_sub(1), span.end, "}".to_string());
    }

    fn controller(&mut self, c: &Controller) {
        self.line(
            c.span.start,
            c.name.span.end,
            format!("controller {} {{", c.name.name),
        );
        self.indent += 1;
        let mut prev_surface = false;
        for (i, s) in c.sections.iter().enumerate() {
            let is_surface = matches!(s, Section::Block(b) if b.kind.name == "surface");
            if i > 0 && !(is_surface && prev_surface) {
                self.blank();
            }
            prev_surface = is_surface;
            match s {
                Section::PlantInclude(inc) => self.line(
                    inc.span.start,
                    inc.span.end,
                    format!("plant \"{}\"", inc.path),
                ),
                Section::Plant(p) => self.plant(p),
                Section::RuleBase(rb) => self.rulebase(rb),
                Section::Block(b) => {
                    let head = match &b.name {
                        Some(n) => format!("{} {}", b.kind.name, n.name),
                        None => b.kind.name.clone(),
                    };
                    let items = b.settings.iter().map(|s| (s.span, setting(s))).collect();
                    self.block(b.span, &head, items);
                }
            }
        }
        self.flush_before(c.span.end.saturating_sub(1));
        self.indent -= 1;
        self.line(c.span.end.saturating_sub(1), c.span.end, "}".to_string());
    }

    fn plant(&mut self, p: &PlantDef) {
        self.line(
            p.span.start,
            p.name.span.end,
            format!("plant {} {{", p.name.name),
        );
        self.indent += 1;
        for item in &p.items {
            match item {
                PlantItem::Setting(s) => self.line(s.span.start, s.span.end, setting(s)),
                PlantItem::Group(g) => {
                    let items = g.settings.iter().map(|s| (s.span, setting(s))).collect();
                    self.block(g.span, &g.name.name, items);
                }
            }
        }
        self.flush_before(p.span.end.saturating_sub(1));
        self.indent -= 1;
        self.line(p.span.end.saturating_sub(1), p.span.end, "}".to_string());
    }

    /// An environment: each block on one line when it holds only settings
    /// and fits; otherwise one setting per line and its groups as blocks.
    fn environment(&mut self, e: &EnvironmentAst) {
        self.line(
            e.span.start,
            e.name.span.end,
            format!("environment {} {{", e.name.name),
        );
        self.indent += 1;
        for (i, b) in e.blocks.iter().enumerate() {
            if i > 0 {
                self.blank();
            }
            let has_group = b.items.iter().any(|i| matches!(i, PlantItem::Group(_)));
            if !has_group {
                let items = b
                    .items
                    .iter()
                    .filter_map(|i| match i {
                        PlantItem::Setting(s) => Some((s.span, setting(s))),
                        PlantItem::Group(_) => None,
                    })
                    .collect();
                self.block(b.span, &b.name.name, items);
                continue;
            }
            self.line(b.span.start, b.name.span.end, format!("{} {{", b.name.name));
            self.indent += 1;
            for item in &b.items {
                match item {
                    PlantItem::Setting(s) => self.line(s.span.start, s.span.end, setting(s)),
                    PlantItem::Group(g) => {
                        let items = g.settings.iter().map(|s| (s.span, setting(s))).collect();
                        self.block(g.span, &g.name.name, items);
                    }
                }
            }
            self.flush_before(b.span.end.saturating_sub(1));
            self.indent -= 1;
            self.line(b.span.end.saturating_sub(1), b.span.end, "}".to_string());
        }
        self.flush_before(e.span.end.saturating_sub(1));
        self.indent -= 1;
        self.line(e.span.end.saturating_sub(1), e.span.end, "}".to_string());
    }

    fn rulebase(&mut self, rb: &RuleBaseAst) {
        self.line(
            rb.span.start,
            rb.name.span.end,
            format!("rulebase {} {{", rb.name.name),
        );
        self.indent += 1;
        for item in &rb.items {
            match item {
                RuleBaseItem::Universe(u) => {
                    let head = format!(
                        "{} {} in {}",
                        if u.is_input { "input" } else { "output" },
                        u.name.name,
                        range(&u.range)
                    );
                    let terms = u
                        .terms
                        .iter()
                        .map(|t| {
                            let text = match &t.tri {
                                None => t.name.name.clone(),
                                Some([a, b, c]) => {
                                    format!(
                                        "{} tri({}, {}, {})",
                                        t.name.name, a.text, b.text, c.text
                                    )
                                }
                            };
                            (t.span, text)
                        })
                        .collect();
                    let sep = if u.terms.iter().all(|t| t.tri.is_none()) {
                        " "
                    } else {
                        "  "
                    };
                    self.block_sep(u.span, &head, terms, sep);
                }
                RuleBaseItem::Rules(r) => self.rules(r),
                RuleBaseItem::Setting(s) => self.line(s.span.start, s.span.end, setting(s)),
            }
        }
        self.flush_before(rb.span.end.saturating_sub(1));
        self.indent -= 1;
        self.line(rb.span.end.saturating_sub(1), rb.span.end, "}".to_string());
    }
}

/// `NB -> NB` or `if s is NB and ds is PS then u is ZE`.
fn rule_text(r: &RuleAst) -> String {
    match r {
        RuleAst::Arrow { input, output, .. } => format!("{} -> {}", input.name, output.name),
        RuleAst::If {
            conditions, output, ..
        } => {
            let conds: Vec<String> = conditions
                .iter()
                .map(|(v, t)| format!("{} is {}", v.name, t.name))
                .collect();
            format!(
                "if {} then {} is {}",
                conds.join(" and "),
                output.0.name,
                output.1.name
            )
        }
        RuleAst::Cell(t) => t.name.clone(),
    }
}

fn setting(s: &Setting) -> String {
    format!("{} {}", s.key.name, value(&s.value))
}

pub(crate) fn value(v: &Value) -> String {
    match v {
        Value::Quantity(q) => quantity(q),
        Value::Range(r) => range(r),
        Value::Call(c) => match &c.args {
            None => c.name.name.clone(),
            Some(args) => {
                let args: Vec<String> = args
                    .iter()
                    .map(|a| match (&a.key, &a.value) {
                        (Some(k), Some(q)) => format!("{} {}", k.name, quantity(q)),
                        (Some(k), None) => k.name.clone(),
                        (None, Some(q)) => quantity(q),
                        (None, None) => String::new(),
                    })
                    .collect();
                format!("{}({})", c.name.name, args.join(", "))
            }
        },
    }
}

pub(crate) fn quantity(q: &Quantity) -> String {
    match &q.unit {
        Some(u) => format!("{} {}", q.number.text, u.text),
        None => q.number.text.clone(),
    }
}

fn range(r: &RangeAst) -> String {
    match r {
        RangeAst::Dots { lo, hi, .. } => format!("{} .. {}", quantity(lo), quantity(hi)),
        RangeAst::PlusMinus { half, .. } => format!("±{}", quantity(half)),
    }
}
