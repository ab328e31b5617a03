//! `fsmc import`: a MATLAB Fuzzy Logic Toolbox text FIS (`.fis`) or a
//! fuzzylite FLL file (`.fll`) as an fsmc rule-base file (docs/fuzzy.md).
//!
//! Both readers build one [`Imported`] rule base, which [`Imported::render`]
//! writes in the language. Only what fsmc means exactly is accepted: Mamdani
//! systems with triangular terms, AND min or product, OR max (only where it
//! is the AND of one input), implication min, aggregation max and centroid
//! defuzzification; zero-order Sugeno/TSK systems (constant outputs,
//! weighted average) as centre of average; one or two inputs, one output,
//! one rule per cell. Everything else is an error naming the construct and
//! its line (E090), never an approximation; a file that is not a FIS or FLL
//! at all is E091.

mod fis;
mod fll;

use crate::ast::Span;
use crate::diagnostics::{Diag, Report};
use crate::model::{Conjunction, Defuzzifier};

/// A linguistic variable as read: name, range and triangles `[a, b, c]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub range: (f64, f64),
    pub terms: Vec<(String, [f64; 3])>,
    /// Where it was declared (for errors).
    pub line: usize,
}

/// One rule: the term index of each input, the output's term index, and
/// the line it was written on.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedRule {
    pub inputs: Vec<usize>,
    pub output: usize,
    pub line: usize,
}

/// A rule base read from another tool, in fsmc's terms.
#[derive(Clone, Debug, PartialEq)]
pub struct Imported {
    pub name: String,
    pub inputs: Vec<Variable>,
    pub output: Variable,
    pub rules: Vec<ImportedRule>,
    pub and: Conjunction,
    pub defuzzifier: Defuzzifier,
    /// What the source tool does differently (sampling, input clamping),
    /// written as comments at the head of the file.
    pub notes: Vec<String>,
    /// `MATLAB Fuzzy Logic Toolbox FIS` or `fuzzylite FLL`.
    pub format: &'static str,
}

/// Which reader a file name asks for.
pub fn format_of(name: &str) -> Option<&'static str> {
    let lower = name.to_ascii_lowercase();
    if lower.ends_with(".fis") {
        Some("fis")
    } else if lower.ends_with(".fll") {
        Some("fll")
    } else {
        None
    }
}

/// Reads `text` (a `.fis` or `.fll` file called `name`) and returns the
/// rule-base file fsmc writes for it, or the diagnostics (with line and
/// column in `name`).
pub fn import(name: &str, text: &str) -> Result<(Imported, String), Report> {
    let mut report = Report::new();
    let file = report.add_file(name, text);
    let read = match format_of(name) {
        Some("fis") => fis::read(text),
        Some(_) => fll::read(text),
        None => Err(Problem::malformed(
            1,
            "not a `.fis` or `.fll` file name".to_string(),
        )),
    };
    let imported = read.and_then(|i| i.complete().map(|()| i));
    match imported {
        Ok(mut imported) => {
            imported.sort_terms();
            let source = std::path::Path::new(name)
                .file_name()
                .map_or(name.to_string(), |n| n.to_string_lossy().into_owned());
            let text = imported.render(&source);
            // In canonical form, as `fsmc fmt` would print it.
            let text = crate::format_str(&source, &text).unwrap_or(text);
            Ok((imported, text))
        }
        Err(p) => {
            report.push(p.diag(file, text));
            Err(report)
        }
    }
}

/// Why fsmc refuses what both formats can say: one wording for either.
pub(crate) mod refusal {
    pub const INPUTS: &str = "fsmc rule bases have one input (s) or two (s and ṡ)";
    pub const OUTPUTS: &str = "fsmc rule bases have one output: split the system, one output each";
    pub const WEIGHT: &str = "fsmc rules have weight 1";
    pub const OR: &str = "fsmc rules AND their conditions: write one rule per cell";
    pub const EVERY_INPUT: &str = "fsmc rules name a term of every input: write one rule per term";
}

/// An import error: what, and the 1-based line (and the text on it to
/// underline, when known).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Problem {
    code: &'static str,
    line: usize,
    token: Option<String>,
    message: String,
    help: Option<String>,
}

impl Problem {
    /// E090: a construct fsmc cannot represent exactly.
    pub(crate) fn unsupported(line: usize, token: &str, message: String, help: &str) -> Problem {
        Problem {
            code: "E090",
            line,
            token: Some(token.to_string()),
            message,
            help: Some(help.to_string()),
        }
    }

    /// E091: the file is not a well-formed FIS / FLL.
    pub(crate) fn malformed(line: usize, message: String) -> Problem {
        Problem {
            code: "E091",
            line,
            token: None,
            message,
            help: None,
        }
    }

    fn diag(&self, file: usize, text: &str) -> Diag {
        let start_of_line: usize = text
            .split_inclusive('\n')
            .take(self.line.saturating_sub(1))
            .map(str::len)
            .sum();
        let line_text = text[start_of_line.min(text.len())..]
            .lines()
            .next()
            .unwrap_or("");
        let (start, len) = match self
            .token
            .as_deref()
            .and_then(|t| line_text.find(t).map(|i| (i, t.len())))
        {
            Some((i, n)) => (start_of_line + i, n),
            None => {
                let indent = line_text.len() - line_text.trim_start().len();
                (start_of_line + indent, line_text.trim().len())
            }
        };
        let span = Span {
            file,
            start: start.min(text.len()),
            end: (start + len).min(text.len()),
        };
        let d = Diag::error(self.code, self.message.clone()).at(span, "here");
        match &self.help {
            Some(h) => d.help(h.clone()),
            None => d,
        }
    }
}

impl Imported {
    /// E090: one rule per cell of the inputs' terms, as fsmc tables are.
    fn complete(&self) -> Result<(), Problem> {
        let sizes: Vec<usize> = self.inputs.iter().map(|v| v.terms.len()).collect();
        let cells: usize = sizes.iter().product();
        let mut seen: Vec<Option<usize>> = vec![None; cells];
        let index = |r: &ImportedRule| r.inputs.iter().zip(&sizes).fold(0, |k, (i, n)| k * n + i);
        for r in &self.rules {
            let k = index(r);
            if let Some(first) = seen[k] {
                return Err(Problem::unsupported(
                    r.line,
                    "",
                    format!("a second rule for the cell of the rule on line {first}"),
                    "fsmc rule bases have exactly one rule per combination of input terms; merge the two",
                ));
            }
            seen[k] = Some(r.line);
        }
        if let Some(k) = seen.iter().position(Option::is_none) {
            let mut names = Vec::new();
            let mut rest = k;
            for (v, n) in self.inputs.iter().zip(&sizes).rev() {
                names.push(format!("{} is {}", v.name, v.terms[rest % n].0));
                rest /= n;
            }
            names.reverse();
            let missing = seen.iter().filter(|s| s.is_none()).count();
            let line = self.rules.last().map_or(1, |r| r.line);
            return Err(Problem::unsupported(
                line,
                "",
                format!(
                    "the rules cover {} of {cells} combinations of input terms; none says what to do when {}",
                    cells - missing,
                    names.join(" and ")
                ),
                "fsmc rule bases are complete tables (one rule per combination): add the missing rules",
            ));
        }
        Ok(())
    }

    /// fsmc lists terms in peak order (E031): sort each variable's terms
    /// and renumber the rules.
    fn sort_terms(&mut self) {
        let order = |v: &mut Variable| -> Vec<usize> {
            let mut idx: Vec<usize> = (0..v.terms.len()).collect();
            idx.sort_by(|&a, &b| v.terms[a].1[1].total_cmp(&v.terms[b].1[1]));
            let mut new_of_old = vec![0; idx.len()];
            for (new, &old) in idx.iter().enumerate() {
                new_of_old[old] = new;
            }
            v.terms = idx.iter().map(|&i| v.terms[i].clone()).collect();
            new_of_old
        };
        let maps: Vec<Vec<usize>> = self.inputs.iter_mut().map(order).collect();
        let out_map = order(&mut self.output);
        for r in &mut self.rules {
            for (i, m) in r.inputs.iter_mut().zip(&maps) {
                *i = m[*i];
            }
            r.output = out_map[r.output];
        }
    }

    /// The rule-base file: a header naming the source and its semantics,
    /// then the rule base (a table for two inputs).
    pub fn render(&self, source: &str) -> String {
        let mut s = format!(
            "// Imported by fsmc {} from `{source}` ({}).\n",
            env!("CARGO_PKG_VERSION"),
            self.format
        );
        for n in &self.notes {
            s.push_str(&format!("// {n}\n"));
        }
        s.push_str(&format!("rulebase {} {{\n", self.name));
        for v in &self.inputs {
            s.push_str(&format!("    input {}\n", variable(v)));
        }
        s.push_str(&format!("    output {}\n", variable(&self.output)));
        s.push_str(&self.render_rules());
        if self.inputs.len() == 2 {
            let and = match self.and {
                Conjunction::Min => "min",
                Conjunction::Product => "product",
            };
            s.push_str(&format!("    and {and}\n"));
        }
        let defuzzify = match self.defuzzifier {
            Defuzzifier::Centroid => "centroid",
            Defuzzifier::CenterOfAverage => "center_of_average",
        };
        s.push_str(&format!("    defuzzify {defuzzify}\n}}\n"));
        s
    }

    fn render_rules(&self) -> String {
        let out = |r: &ImportedRule| self.output.terms[r.output].0.as_str();
        let mut rules: Vec<&ImportedRule> = self.rules.iter().collect();
        rules.sort_by_key(|r| r.inputs.clone());
        if self.inputs.len() == 1 {
            let body: Vec<String> = rules
                .iter()
                .map(|r| {
                    format!(
                        "        {} -> {}\n",
                        self.inputs[0].terms[r.inputs[0]].0,
                        out(r)
                    )
                })
                .collect();
            return format!("    rules {{\n{}    }}\n", body.concat());
        }
        let columns = self.inputs[1].terms.len();
        let width = self
            .output
            .terms
            .iter()
            .map(|t| t.0.chars().count())
            .max()
            .unwrap_or(1);
        let mut s = format!(
            "    rules table {{    // rows: {}, columns: {}\n",
            self.inputs[0].name, self.inputs[1].name
        );
        for row in rules.chunks(columns) {
            let cells: Vec<String> = row.iter().map(|r| format!("{:width$}", out(r))).collect();
            s.push_str(&format!("        {}\n", cells.join(" ").trim_end()));
        }
        s.push_str("    }\n");
        s
    }
}

/// `s in -1 .. 1 { NB tri(-1.33, -1, -0.67)  … }`.
fn variable(v: &Variable) -> String {
    let terms: Vec<String> = v
        .terms
        .iter()
        .map(|(n, [a, b, c])| format!("{n} tri({a}, {b}, {c})"))
        .collect();
    format!(
        "{} in {} .. {} {{ {} }}",
        v.name,
        v.range.0,
        v.range.1,
        terms.join("  ")
    )
}

/// An fsmc name for a name from another tool: letters, digits and `_`,
/// not starting with a digit (`NB`, `neg_big`); `None` when it is not one.
pub(crate) fn fsmc_name(name: &str) -> Option<String> {
    let ok = !name.is_empty()
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !name.starts_with(|c: char| c.is_ascii_digit());
    const KEYWORDS: &[&str] = &[
        "controller",
        "plant",
        "environment",
        "rulebase",
        "rules",
        "in",
        "tri",
        "table",
        "if",
        "and",
        "then",
        "is",
        "input",
        "output",
    ];
    (ok && !KEYWORDS.contains(&name)).then(|| name.to_string())
}

/// E090 for a name fsmc cannot write.
pub(crate) fn name_or_error(name: &str, line: usize, what: &str) -> Result<String, Problem> {
    fsmc_name(name).ok_or_else(|| {
        Problem::unsupported(
            line,
            name,
            format!("the {what} name `{name}` is not an fsmc name"),
            "fsmc names are letters, digits and `_`, not starting with a digit, and not a keyword: rename it in the source file",
        )
    })
}

/// A zero-order Sugeno/TSK output term `c` as a triangle whose peak is `c`
/// (centre of average reads only the peaks, so its feet change nothing):
/// the feet at the neighbouring constants, or the range's ends.
pub(crate) fn constants_as_triangles(output: &mut Variable, constants: &[(String, f64)]) {
    let mut sorted: Vec<f64> = constants.iter().map(|c| c.1).collect();
    sorted.sort_by(f64::total_cmp);
    let (lo, hi) = output.range;
    output.terms = constants
        .iter()
        .map(|(n, c)| {
            let below = sorted
                .iter()
                .rev()
                .find(|&&v| v < *c)
                .copied()
                .unwrap_or(lo.min(*c - 1.0));
            let above = sorted
                .iter()
                .find(|&&v| v > *c)
                .copied()
                .unwrap_or(hi.max(*c + 1.0));
            (n.clone(), [below.min(*c), *c, above.max(*c)])
        })
        .collect();
    for t in &mut output.terms {
        if t.1[0] == t.1[1] {
            t.1[0] = t.1[1] - 1.0;
        }
        if t.1[2] == t.1[1] {
            t.1[2] = t.1[1] + 1.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_fsmc_can_write() {
        assert_eq!(fsmc_name("NB").as_deref(), Some("NB"));
        assert_eq!(fsmc_name("neg_big2").as_deref(), Some("neg_big2"));
        assert_eq!(fsmc_name("2x"), None);
        assert_eq!(fsmc_name("very big"), None);
        assert_eq!(fsmc_name("rules"), None);
    }
}
