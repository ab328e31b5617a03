//! pest parser: source text → [`ast::File`], or an `E001` syntax error
//! listing the expected tokens.

use pest::iterators::Pair;
use pest::Parser as _;

use crate::ast::*;
use crate::diagnostics::Diag;

#[derive(pest_derive::Parser)]
#[grammar = "fsmc.pest"]
struct FsmcParser;

// Makes cargo rebuild when the grammar changes (pest_derive reads it itself).
const _GRAMMAR: &str = include_str!("fsmc.pest");

/// Parses one file; `file` is its index in the report (for spans).
pub fn parse(file: usize, text: &str) -> Result<File, Diag> {
    let mut pairs = FsmcParser::parse(Rule::file, text).map_err(|e| syntax_error(file, text, e))?;
    let root = pairs
        .next()
        .expect("pest returns the `file` pair on success");
    let b = Builder { file };
    let mut comments = Vec::new();
    for p in root.clone().into_inner().flatten() {
        if p.as_rule() == Rule::COMMENT {
            comments.push(Comment {
                text: p.as_str().trim_end().to_string(),
                span: b.span(&p),
            });
        }
    }
    let mut items = Vec::new();
    for p in inner(root) {
        match p.as_rule() {
            Rule::controller => items.push(Item::Controller(b.controller(p))),
            Rule::plant_def => items.push(Item::Plant(b.plant_def(p))),
            Rule::environment => items.push(Item::Environment(b.environment(p))),
            Rule::rulebase => items.push(Item::RuleBase(b.rulebase(p))),
            _ => {}
        }
    }
    Ok(File { items, comments })
}

/// Children of a pair without comments and punctuation.
fn inner(p: Pair<'_, Rule>) -> impl Iterator<Item = Pair<'_, Rule>> {
    p.into_inner().filter(|c| {
        !matches!(
            c.as_rule(),
            Rule::COMMENT
                | Rule::EOI
                | Rule::lbrace
                | Rule::rbrace
                | Rule::lparen
                | Rule::rparen
                | Rule::comma
                | Rule::arrow
                | Rule::dots
                | Rule::kw_controller
                | Rule::kw_plant
                | Rule::kw_environment
                | Rule::kw_rulebase
                | Rule::kw_rules
                | Rule::kw_in
                | Rule::kw_tri
                | Rule::kw_if
                | Rule::kw_and
                | Rule::kw_then
                | Rule::kw_is
        )
    })
}

struct Builder {
    file: usize,
}

impl Builder {
    /// The pair's span without the whitespace and comments pest's implicit
    /// skipping leaves at its end (before an optional part that did not match).
    fn span(&self, p: &Pair<'_, Rule>) -> Span {
        let s = p.as_span();
        let start = s.start();
        let mut end = start + s.as_str().trim_end().len();
        let comments: Vec<(usize, usize)> = p
            .clone()
            .into_inner()
            .filter(|c| c.as_rule() == Rule::COMMENT)
            .map(|c| (c.as_span().start(), c.as_span().end()))
            .collect();
        for &(cs, ce) in comments.iter().rev() {
            if ce >= end && cs >= start {
                end = start + s.as_str()[..cs - start].trim_end().len();
            }
        }
        Span {
            file: self.file,
            start,
            end,
        }
    }

    fn ident(&self, p: Pair<'_, Rule>) -> Ident {
        Ident {
            name: p.as_str().to_string(),
            span: self.span(&p),
        }
    }

    fn controller(&self, p: Pair<'_, Rule>) -> Controller {
        let span = self.span(&p);
        let mut it = inner(p);
        let name = self.ident(it.next().expect("grammar: controller name"));
        let sections = it
            .filter_map(|s| match s.as_rule() {
                Rule::plant_include => Some(Section::PlantInclude(self.plant_include(s))),
                Rule::plant_def => Some(Section::Plant(self.plant_def(s))),
                Rule::rulebase => Some(Section::RuleBase(self.rulebase(s))),
                Rule::block => Some(Section::Block(self.block(s))),
                _ => None,
            })
            .collect();
        Controller {
            name,
            sections,
            span,
        }
    }

    fn plant_include(&self, p: Pair<'_, Rule>) -> PlantInclude {
        let span = self.span(&p);
        let string = inner(p).next().expect("grammar: include path");
        let path = string
            .into_inner()
            .next()
            .map(|s| s.as_str().to_string())
            .unwrap_or_default();
        PlantInclude { path, span }
    }

    fn plant_def(&self, p: Pair<'_, Rule>) -> PlantDef {
        let span = self.span(&p);
        let mut it = inner(p);
        let name = self.ident(it.next().expect("grammar: plant name"));
        let items = it
            .filter_map(|s| match s.as_rule() {
                Rule::group => Some(PlantItem::Group(self.group(s))),
                Rule::setting => Some(PlantItem::Setting(self.setting(s))),
                _ => None,
            })
            .collect();
        PlantDef { name, items, span }
    }

    fn environment(&self, p: Pair<'_, Rule>) -> EnvironmentAst {
        let span = self.span(&p);
        let mut it = inner(p);
        let name = self.ident(it.next().expect("grammar: environment name"));
        let blocks = it
            .filter(|b| b.as_rule() == Rule::env_block)
            .map(|b| {
                let span = self.span(&b);
                let mut it = inner(b);
                let name = self.ident(it.next().expect("grammar: block name"));
                let items = it
                    .filter_map(|s| match s.as_rule() {
                        Rule::group => Some(PlantItem::Group(self.group(s))),
                        Rule::setting => Some(PlantItem::Setting(self.setting(s))),
                        _ => None,
                    })
                    .collect();
                EnvBlock { name, items, span }
            })
            .collect();
        EnvironmentAst { name, blocks, span }
    }

    fn group(&self, p: Pair<'_, Rule>) -> Group {
        let span = self.span(&p);
        let mut it = inner(p);
        let name = self.ident(it.next().expect("grammar: group name"));
        let settings = it.map(|s| self.setting(s)).collect();
        Group {
            name,
            settings,
            span,
        }
    }

    fn block(&self, p: Pair<'_, Rule>) -> Block {
        let span = self.span(&p);
        let mut kind = None;
        let mut name = None;
        let mut settings = Vec::new();
        for c in inner(p) {
            match c.as_rule() {
                Rule::ident if kind.is_none() => kind = Some(self.ident(c)),
                Rule::ident => name = Some(self.ident(c)),
                Rule::setting => settings.push(self.setting(c)),
                _ => {}
            }
        }
        Block {
            kind: kind.expect("grammar: block kind"),
            name,
            settings,
            span,
        }
    }

    fn rulebase(&self, p: Pair<'_, Rule>) -> RuleBaseAst {
        let span = self.span(&p);
        let mut it = inner(p);
        let name = self.ident(it.next().expect("grammar: rule base name"));
        let items = it
            .filter_map(|c| match c.as_rule() {
                Rule::universe => Some(RuleBaseItem::Universe(self.universe(c))),
                Rule::rules => Some(RuleBaseItem::Rules(self.rules(c))),
                Rule::setting => Some(RuleBaseItem::Setting(self.setting(c))),
                _ => None,
            })
            .collect();
        RuleBaseAst { name, items, span }
    }

    fn universe(&self, p: Pair<'_, Rule>) -> UniverseAst {
        let span = self.span(&p);
        let mut it = inner(p);
        let kind = it.next().expect("grammar: universe kind");
        let is_input = kind.as_str() == "input";
        let keyword = self.span(&kind);
        let name = self.ident(it.next().expect("grammar: universe name"));
        let range = self.range(it.next().expect("grammar: universe range"));
        let terms = it.map(|t| self.term(t)).collect();
        UniverseAst {
            is_input,
            keyword,
            name,
            range,
            terms,
            span,
        }
    }

    fn term(&self, p: Pair<'_, Rule>) -> TermAst {
        let span = self.span(&p);
        let mut it = inner(p);
        let name = self.ident(it.next().expect("grammar: term name"));
        let tri = it.next().map(|t| {
            let mut n = inner(t).map(|s| self.scalar(s));
            let a = n.next().expect("grammar: tri a");
            let b = n.next().expect("grammar: tri b");
            let c = n.next().expect("grammar: tri c");
            [a, b, c]
        });
        TermAst { name, tri, span }
    }

    fn rules(&self, p: Pair<'_, Rule>) -> RulesAst {
        let span = self.span(&p);
        let mut table = None;
        let mut rules = Vec::new();
        for r in inner(p) {
            let span = self.span(&r);
            match r.as_rule() {
                Rule::kw_table => table = Some(span),
                Rule::rule => {
                    let mut it = inner(r);
                    let input = self.ident(it.next().expect("grammar: rule input"));
                    let output = self.ident(it.next().expect("grammar: rule output"));
                    rules.push(RuleAst::Arrow {
                        input,
                        output,
                        span,
                    });
                }
                Rule::if_rule => {
                    let mut conditions: Vec<(Ident, Ident)> = inner(r)
                        .map(|c| {
                            let mut it = inner(c);
                            let var = self.ident(it.next().expect("grammar: condition variable"));
                            let term = self.ident(it.next().expect("grammar: condition term"));
                            (var, term)
                        })
                        .collect();
                    let output = conditions.pop().expect("grammar: if rule output");
                    rules.push(RuleAst::If {
                        conditions,
                        output,
                        span,
                    });
                }
                _ => {
                    let cell = inner(r).next().expect("grammar: table cell");
                    rules.push(RuleAst::Cell(self.ident(cell)));
                }
            }
        }
        RulesAst { table, rules, span }
    }

    fn setting(&self, p: Pair<'_, Rule>) -> Setting {
        let span = self.span(&p);
        let mut it = inner(p);
        let key = self.ident(it.next().expect("grammar: setting key"));
        let v = it.next().expect("grammar: setting value");
        let value = match v.as_rule() {
            Rule::range => Value::Range(self.range(v)),
            Rule::quantity => Value::Quantity(self.quantity(v)),
            _ => Value::Call(self.call(v)),
        };
        Setting { key, value, span }
    }

    fn call(&self, p: Pair<'_, Rule>) -> Call {
        let span = self.span(&p);
        let has_parens = p.clone().into_inner().any(|c| c.as_rule() == Rule::lparen);
        let mut it = inner(p);
        let name = self.ident(it.next().expect("grammar: call name"));
        let args: Vec<Arg> = it
            .map(|a| {
                let span = self.span(&a);
                let mut key = None;
                let mut value = None;
                for c in inner(a) {
                    match c.as_rule() {
                        Rule::ident => key = Some(self.ident(c)),
                        _ => value = Some(self.quantity(c)),
                    }
                }
                Arg { key, value, span }
            })
            .collect();
        Call {
            name,
            args: has_parens.then_some(args),
            span,
        }
    }

    fn range(&self, p: Pair<'_, Rule>) -> RangeAst {
        let span = self.span(&p);
        let children: Vec<Pair<'_, Rule>> = p
            .into_inner()
            .filter(|c| c.as_rule() != Rule::COMMENT)
            .collect();
        if children.first().map(|c| c.as_rule()) == Some(Rule::plus_minus) {
            let number = self.scalar(children[1].clone());
            let unit = children.get(2).map(|u| self.unit(u.clone()));
            let end = unit.as_ref().map(|u| u.span.end).unwrap_or(number.span.end);
            let qspan = Span {
                file: self.file,
                start: number.span.start,
                end,
            };
            return RangeAst::PlusMinus {
                half: Quantity {
                    number,
                    unit,
                    span: qspan,
                },
                span,
            };
        }
        // scalar unit? dots scalar unit?
        let mut parts: Vec<Quantity> = Vec::new();
        for c in children {
            match c.as_rule() {
                Rule::scalar => {
                    let number = self.scalar(c);
                    parts.push(Quantity {
                        span: number.span,
                        number,
                        unit: None,
                    });
                }
                Rule::unit => {
                    let u = self.unit(c);
                    if let Some(q) = parts.last_mut() {
                        q.span.end = u.span.end;
                        q.unit = Some(u);
                    }
                }
                _ => {}
            }
        }
        let hi = parts.pop().expect("grammar: range hi");
        let lo = parts.pop().expect("grammar: range lo");
        RangeAst::Dots { lo, hi, span }
    }

    fn quantity(&self, p: Pair<'_, Rule>) -> Quantity {
        let span = self.span(&p);
        let mut it = inner(p);
        let number = self.scalar(it.next().expect("grammar: quantity number"));
        let unit = it.next().map(|u| self.unit(u));
        Quantity { number, unit, span }
    }

    fn unit(&self, p: Pair<'_, Rule>) -> UnitText {
        let text = p.as_str().split_whitespace().collect::<Vec<_>>().join(" ");
        UnitText {
            text,
            span: self.span(&p),
        }
    }

    fn scalar(&self, p: Pair<'_, Rule>) -> Number {
        let text = p.as_str().to_string();
        Number {
            value: scalar_value(&text),
            text,
            span: self.span(&p),
        }
    }
}

/// Value of `number` or `number/unsigned`; may be non-finite (checked later).
pub fn scalar_value(text: &str) -> f64 {
    let parse = |s: &str| s.parse::<f64>().unwrap_or(f64::NAN);
    match text.split_once('/') {
        Some((p, q)) => parse(p) / parse(q),
        None => parse(text),
    }
}

fn syntax_error(file: usize, text: &str, e: pest::error::Error<Rule>) -> Diag {
    use pest::error::{ErrorVariant, InputLocation};
    let pos = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    if let Some(d) = unclosed_block(file, text, pos) {
        return d;
    }
    // Label the offending token (or the end of input).
    let rest = &text[pos..];
    let len = match rest.chars().next() {
        None => 0,
        Some(c) if c.is_alphanumeric() || c == '_' => rest
            .char_indices()
            .find(|&(_, c)| !(c.is_alphanumeric() || c == '_' || c == '.'))
            .map(|(i, _)| i)
            .unwrap_or(rest.len()),
        Some(c) => c.len_utf8(),
    };
    // Keep labels short on pathological input (a 10 MB identifier).
    let mut len = len.min(40);
    while !rest.is_char_boundary(len) {
        len -= 1;
    }
    let span = Span {
        file,
        start: pos,
        end: pos + len,
    };
    let found = if rest.is_empty() {
        "end of file".to_string()
    } else {
        format!("`{}`", &rest[..len])
    };
    let expected = match &e.variant {
        ErrorVariant::ParsingError { positives, .. } => {
            let mut names: Vec<&str> = positives
                .iter()
                .map(|r| rule_name(*r))
                .filter(|n| !n.is_empty())
                .collect();
            names.sort_unstable();
            names.dedup();
            names
        }
        ErrorVariant::CustomError { .. } => vec![],
    };
    let list = match expected.len() {
        0 => "something else".to_string(),
        1 => expected[0].to_string(),
        n => format!("{} or {}", expected[..n - 1].join(", "), expected[n - 1]),
    };
    let mut d = Diag::error(
        "E001",
        format!("syntax error: expected {list}, found {found}"),
    )
    .at(span, format!("expected {list}"));
    if let Some(h) = syntax_hint(rest, &expected) {
        d = d.help(h);
    }
    d
}

/// An opening brace seen by [`unclosed_block`].
struct Open {
    pos: usize,
    line: usize,
    /// Indentation of the line the `{` is on.
    indent: usize,
    /// Whether the block's content shows where it ends: it continues on the
    /// `{`'s line, or its next line is indented deeper. (A block whose
    /// content sits at its own indentation gives no such evidence.)
    indented: Option<bool>,
}

/// A missing `}` makes pest fail at the *next* block (`surface y {` read as a
/// setting of the unclosed one) or at the end of the file. When the file has
/// more `{` than `}`, find the block that was left open — by indentation: a
/// line that starts, no deeper than the block's own line, with something
/// other than `}` — and report E001 at its `{` instead, if the parse failed
/// at or after that line.
fn unclosed_block(file: usize, text: &str, err: usize) -> Option<Diag> {
    let b = text.as_bytes();
    let (mut i, mut line) = (0, 0);
    let mut stack: Vec<Open> = Vec::new();
    let mut suspect: Option<(usize, usize)> = None; // (open pos, next item pos)
    let (mut opens, mut closes) = (0usize, 0usize);
    let mut line_start = true;
    let mut indent = 0;
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            line += 1;
            line_start = true;
            indent = 0;
            i += 1;
            continue;
        }
        if line_start && (c == b' ' || c == b'\t') {
            indent += 1;
            i += 1;
            continue;
        }
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        let first = std::mem::replace(&mut line_start, false);
        if first && suspect.is_none() {
            if let Some(top) = stack.last_mut() {
                if top.line < line {
                    let deeper = *top.indented.get_or_insert(indent > top.indent);
                    if c != b'}' && indent <= top.indent && deeper {
                        suspect = Some((top.pos, i));
                    }
                }
            }
        }
        match c {
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i < b.len() && !b[i..].starts_with(b"*/") {
                    line += usize::from(b[i] == b'\n');
                    i += 1;
                }
                i += 2;
                continue;
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                    i += 1;
                }
                if i < b.len() && b[i] == b'"' {
                    i += 1;
                }
                continue;
            }
            b'{' => {
                opens += 1;
                if let Some(top) = stack.last_mut() {
                    if top.line == line {
                        top.indented.get_or_insert(true);
                    }
                }
                stack.push(Open {
                    pos: i,
                    line,
                    indent,
                    indented: None,
                });
            }
            b'}' => {
                closes += 1;
                stack.pop();
            }
            _ if c.is_ascii_whitespace() => {}
            _ => {
                if let Some(top) = stack.last_mut() {
                    if top.line == line && top.indented.is_none() {
                        top.indented = Some(true);
                    }
                }
            }
        }
        i += 1;
    }
    if opens <= closes {
        return None;
    }
    let at_eof = text[err.min(text.len())..].trim().is_empty();
    let (open, next) = match suspect {
        Some((open, next)) if next <= err => (open, Some(next)),
        _ if at_eof => (stack.last()?.pos, None),
        _ => return None,
    };
    let head_start = text[..open].rfind('\n').map_or(0, |n| n + 1);
    let head = text[head_start..open].trim();
    let what = if head.is_empty() {
        "this block".to_string()
    } else {
        format!("`{head}`")
    };
    let span = |start: usize, len: usize| Span {
        file,
        start,
        end: start + len,
    };
    let mut d = Diag::error("E001", format!("syntax error: {what} is never closed"))
        .at(span(open, 1), "this `{` has no matching `}`");
    d = match next {
        Some(n) => {
            let len = text[n..]
                .find(|c: char| c.is_whitespace())
                .unwrap_or(text.len() - n)
                .min(40);
            let mut len = len;
            while !text.is_char_boundary(n + len) {
                len -= 1;
            }
            d.also(span(n, len), "the next item starts here, still inside it")
        }
        None => d.also(span(text.len(), 0), "the file ends here"),
    };
    Some(d.help(format!("add `}}` to close {what} before what follows it")))
}

fn syntax_hint(rest: &str, expected: &[&str]) -> Option<String> {
    let word: String = rest.chars().take_while(|c| c.is_alphanumeric()).collect();
    let lower = word.to_ascii_lowercase();
    if expected.contains(&"a number") && (lower == "nan" || lower.starts_with("inf")) {
        return Some("NaN and infinity are not numbers in .fsmc; write a finite value".into());
    }
    if rest.starts_with('{') {
        return Some("blocks nest at most three deep: controller { plant { group { … } } }".into());
    }
    if rest.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '+')
        && expected.contains(&"a name")
    {
        return Some(
            "a setting is `name value`; did the setting before this number lose its value?".into(),
        );
    }
    if rest.starts_with('.') {
        return Some("write numbers with a leading digit and digits after the point: `0.5`".into());
    }
    None
}

/// Friendly name of a rule for "expected …" lists.
fn rule_name(r: Rule) -> &'static str {
    match r {
        Rule::controller | Rule::kw_controller => "`controller`",
        Rule::plant_def | Rule::plant_include | Rule::kw_plant => "`plant`",
        Rule::environment | Rule::kw_environment => "`environment`",
        Rule::rulebase | Rule::kw_rulebase => "`rulebase`",
        Rule::kw_rules | Rule::rules => "`rules`",
        Rule::kw_in => "`in`",
        Rule::kw_tri | Rule::tri => "`tri(a, b, c)`",
        Rule::kw_table => "`table`",
        Rule::kw_if | Rule::if_rule => "`if`",
        Rule::kw_and => "`and`",
        Rule::kw_then => "`then`",
        Rule::kw_is => "`is`",
        Rule::universe | Rule::universe_kind => "`input`/`output`",
        Rule::lbrace => "`{`",
        Rule::rbrace => "`}`",
        Rule::lparen => "`(`",
        Rule::rparen => "`)`",
        Rule::comma => "`,`",
        Rule::arrow => "`->`",
        Rule::dots => "`..`",
        Rule::plus_minus => "`±`",
        Rule::string | Rule::string_inner => "a quoted file name",
        Rule::scalar | Rule::number | Rule::unsigned | Rule::quantity | Rule::range => "a number",
        Rule::unit | Rule::unit_prod | Rule::unit_power | Rule::unit_atom => "a unit",
        Rule::ident
        | Rule::block
        | Rule::env_block
        | Rule::group
        | Rule::setting
        | Rule::term
        | Rule::rule
        | Rule::condition
        | Rule::table_cell => "a name",
        Rule::call | Rule::arg => "a value",
        Rule::EOI => "end of file",
        // Comments may appear anywhere; listing them helps no one.
        Rule::COMMENT | Rule::line_comment | Rule::block_comment | Rule::WHITESPACE => "",
        Rule::file | Rule::item | Rule::section | Rule::setting_value => "a token",
    }
}
