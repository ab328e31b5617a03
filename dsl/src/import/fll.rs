//! The fuzzylite language (`.fll`): `Engine:`, `InputVariable:`,
//! `OutputVariable:` and `RuleBlock:` blocks of `key: value` lines
//! (docs/fuzzy.md).

use super::{
    constants_as_triangles, name_or_error, refusal, Imported, ImportedRule, Problem, Variable,
};
use crate::model::{Conjunction, Defuzzifier};

/// One block: its kind, name, line and `(key, value, line)` entries.
struct Block<'a> {
    kind: &'a str,
    name: &'a str,
    line: usize,
    entries: Vec<(&'a str, &'a str, usize)>,
}

impl<'a> Block<'a> {
    fn get(&self, key: &str) -> Option<(&'a str, usize)> {
        self.entries
            .iter()
            .find(|(k, _, _)| *k == key)
            .map(|&(_, v, l)| (v, l))
    }
    fn all(&self, key: &'a str) -> impl Iterator<Item = (&'a str, usize)> + '_ {
        self.entries
            .iter()
            .filter(move |(k, _, _)| *k == key)
            .map(|&(_, v, l)| (v, l))
    }
}

const BLOCKS: &[&str] = &["Engine", "InputVariable", "OutputVariable", "RuleBlock"];

fn blocks(text: &str) -> Result<Vec<Block<'_>>, Problem> {
    let mut out: Vec<Block> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let t = raw.split('#').next().unwrap_or("").trim();
        if t.is_empty() {
            continue;
        }
        let Some((key, value)) = t.split_once(':') else {
            return Err(Problem::malformed(line, "expected `key: value`".into()));
        };
        let (key, value) = (key.trim(), value.trim());
        if BLOCKS.contains(&key) {
            out.push(Block {
                kind: key,
                name: value,
                line,
                entries: Vec::new(),
            });
            continue;
        }
        match out.last_mut() {
            Some(b) => b.entries.push((key, value, line)),
            None => {
                return Err(Problem::malformed(
                    line,
                    "text before `Engine:`: not an FLL file".into(),
                ))
            }
        }
    }
    if out.is_empty() {
        return Err(Problem::malformed(
            1,
            "no `Engine:` or variables: not an FLL file".into(),
        ));
    }
    Ok(out)
}

/// Reads a `.fll` file.
pub(super) fn read(text: &str) -> Result<Imported, Problem> {
    let blocks = blocks(text)?;
    let engine = blocks.iter().find(|b| b.kind == "Engine");
    let name = match engine {
        Some(e) if !e.name.is_empty() => name_or_error(e.name, e.line, "engine")?,
        _ => "imported".to_string(),
    };
    let ins: Vec<&Block> = blocks
        .iter()
        .filter(|b| b.kind == "InputVariable")
        .collect();
    let outs: Vec<&Block> = blocks
        .iter()
        .filter(|b| b.kind == "OutputVariable")
        .collect();
    let rule_blocks: Vec<&Block> = blocks.iter().filter(|b| b.kind == "RuleBlock").collect();
    if !(1..=2).contains(&ins.len()) {
        let line = ins.get(2).map_or(1, |b| b.line);
        return Err(Problem::unsupported(
            line,
            "InputVariable",
            format!("{} input variables", ins.len()),
            refusal::INPUTS,
        ));
    }
    let [out] = outs.as_slice() else {
        let line = outs.get(1).map_or(1, |b| b.line);
        return Err(Problem::unsupported(
            line,
            "OutputVariable",
            format!("{} output variables", outs.len()),
            refusal::OUTPUTS,
        ));
    };
    let [rules_block] = rule_blocks.as_slice() else {
        let line = rule_blocks.get(1).map_or(1, |b| b.line);
        return Err(Problem::unsupported(
            line,
            "RuleBlock",
            format!("{} rule blocks", rule_blocks.len()),
            "fsmc reads one rule block",
        ));
    };
    let mut notes = Vec::new();
    let mut inputs = Vec::new();
    for b in &ins {
        if b.get("lock-range").map_or(true, |(v, _)| v != "true") {
            notes.push(format!("Input `{}`: fuzzylite (lock-range false) evaluates terms at values outside the range; fsmc evaluates them at the nearest end.", b.name));
        }
        inputs.push(variable(b, false)?.0);
    }
    let (mut output, constants) = variable(out, true)?;
    let (defuzz, defuzz_line) = out.get("defuzzifier").unwrap_or(("Centroid", out.line));
    let kind = defuzz.split_whitespace().next().unwrap_or("");
    let defuzzifier = match (kind, output.terms.is_empty()) {
        ("Centroid", false) => Defuzzifier::Centroid,
        ("WeightedAverage", true) => Defuzzifier::CenterOfAverage,
        ("Centroid", true) | ("WeightedAverage", false) => {
            return Err(Problem::unsupported(defuzz_line, kind, format!("`{kind}` over {} terms", if output.terms.is_empty() { "Constant" } else { "Triangle" }), "fsmc defuzzifies Triangle outputs by Centroid and Constant outputs (TSK) by WeightedAverage"))
        }
        (other, _) => return Err(Problem::unsupported(defuzz_line, other, format!("defuzzifier `{other}`"), "fsmc's defuzzifiers are Centroid (Mamdani) and WeightedAverage (TSK, constant outputs)")),
    };
    if defuzzifier == Defuzzifier::Centroid {
        let resolution = defuzz.split_whitespace().nth(1).unwrap_or("100");
        notes.push(format!("Centroid: fsmc integrates the aggregate exactly; fuzzylite samples it ({resolution} points), so the two differ by that sampling error."));
        if let Some((agg, l)) = out.get("aggregation") {
            if agg != "Maximum" {
                return Err(Problem::unsupported(
                    l,
                    agg,
                    format!("aggregation `{agg}`"),
                    "fsmc aggregates the clipped consequents by their maximum",
                ));
            }
        }
    } else {
        constants_as_triangles(&mut output, &constants);
        notes.push("TSK constants: each is the peak of a triangle (centre of average reads only the peaks; the feet change nothing).".into());
    }
    let and = match rules_block.get("conjunction") {
        None | Some(("Minimum", _)) | Some(("none", _)) => Conjunction::Min,
        Some(("AlgebraicProduct", _)) => Conjunction::Product,
        Some((other, l)) => {
            return Err(Problem::unsupported(
                l,
                other,
                format!("conjunction `{other}`"),
                "fsmc's AND is Minimum or AlgebraicProduct",
            ))
        }
    };
    if defuzzifier == Defuzzifier::Centroid {
        if let Some((imp, l)) = rules_block.get("implication") {
            if imp != "Minimum" {
                return Err(Problem::unsupported(
                    l,
                    imp,
                    format!("implication `{imp}`"),
                    "fsmc's centroid clips each consequent: the implication must be Minimum",
                ));
            }
        }
    }
    if let Some((act, l)) = rules_block.get("activation") {
        if act != "General" {
            return Err(Problem::unsupported(
                l,
                act,
                format!("activation `{act}`"),
                "fsmc fires every rule (fuzzylite's General activation)",
            ));
        }
    }
    let rules: Result<Vec<ImportedRule>, Problem> = rules_block
        .all("rule")
        .map(|(t, line)| rule(t, line, &inputs, &output))
        .collect();
    Ok(Imported {
        name,
        inputs,
        output,
        rules: rules?,
        and,
        defuzzifier,
        notes,
        format: "fuzzylite FLL",
    })
}

/// A variable's name, range and terms; with `constants` allowed, an
/// output's `Constant` terms are returned apart (and no triangles).
fn variable(b: &Block, constants: bool) -> Result<(Variable, Vec<(String, f64)>), Problem> {
    let name = name_or_error(b.name, b.line, "variable")?;
    let (range, range_line) = b
        .get("range")
        .ok_or_else(|| Problem::malformed(b.line, format!("`{}` has no `range:`", b.name)))?;
    let r: Vec<f64> = range
        .split_whitespace()
        .filter_map(|t| t.parse().ok())
        .collect();
    let range = match r.as_slice() {
        &[lo, hi] if lo < hi && lo.is_finite() && hi.is_finite() => (lo, hi),
        _ => {
            return Err(Problem::malformed(
                range_line,
                format!("`range: {range}` is not `min max` with min < max"),
            ))
        }
    };
    let mut terms = Vec::new();
    let mut consts = Vec::new();
    for (t, line) in b.all("term") {
        let words: Vec<&str> = t.split_whitespace().collect();
        let [term, kind, params @ ..] = words.as_slice() else {
            return Err(Problem::malformed(
                line,
                "expected `term: NAME Type parameters`".into(),
            ));
        };
        let term = name_or_error(term, line, "term")?;
        let p: Result<Vec<f64>, Problem> = params
            .iter()
            .map(|x| {
                x.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        Problem::malformed(line, format!("`{x}` is not a finite number"))
                    })
            })
            .collect();
        match (*kind, p?.as_slice()) {
            ("Triangle", &[a, b, c]) => terms.push((term, [a, b, c])),
            ("Constant", &[c]) if constants => consts.push((term, c)),
            (k @ ("Triangle" | "Constant"), p) => {
                return Err(Problem::malformed(
                    line,
                    format!("`{k}` with {} parameter(s)", p.len()),
                ))
            }
            (k, _) => {
                return Err(Problem::unsupported(
                    line,
                    k,
                    format!("term type `{k}`"),
                    "fsmc terms are triangles (`Triangle`), and TSK outputs `Constant`",
                ))
            }
        }
    }
    if !terms.is_empty() && !consts.is_empty() {
        return Err(Problem::unsupported(
            b.line,
            b.name,
            "an output mixing Triangle and Constant terms".into(),
            "use one kind of term per output",
        ));
    }
    if terms.is_empty() && consts.is_empty() {
        return Err(Problem::malformed(
            b.line,
            format!("`{}` has no terms", b.name),
        ));
    }
    Ok((
        Variable {
            name,
            range,
            terms,
            line: b.line,
        },
        consts,
    ))
}

/// `if s is NB and ds is PS then u is ZE`.
fn rule(
    t: &str,
    line: usize,
    inputs: &[Variable],
    output: &Variable,
) -> Result<ImportedRule, Problem> {
    let bad = |why: &str| {
        Problem::malformed(
            line,
            format!("{why}: expected `if A is X [and B is Y] then U is Z`"),
        )
    };
    let words: Vec<&str> = t.split_whitespace().collect();
    let Some(then) = words.iter().position(|w| *w == "then") else {
        return Err(bad("no `then`"));
    };
    if words.first() != Some(&"if") {
        return Err(bad("no `if`"));
    }
    if let Some(w) = words.iter().position(|w| *w == "with") {
        if words.get(w + 1).and_then(|x| x.parse::<f64>().ok()) != Some(1.0) {
            return Err(Problem::unsupported(
                line,
                "with",
                "a rule weight other than 1".into(),
                refusal::WEIGHT,
            ));
        }
    }
    let mut cell = vec![None; inputs.len()];
    for cond in words[1..then].split(|w| *w == "and" || *w == "or") {
        if words[1..then].contains(&"or") && inputs.len() > 1 {
            return Err(Problem::unsupported(
                line,
                "or",
                "an `or` rule".into(),
                refusal::OR,
            ));
        }
        let [var, "is", term] = cond else {
            let hedge = cond
                .iter()
                .find(|w| ["not", "very", "somewhat", "seldom", "extremely", "any"].contains(w));
            return match hedge {
                Some(h) => Err(Problem::unsupported(
                    line,
                    h,
                    format!("the hedge `{h}`"),
                    "fsmc conditions are `variable is term`, without hedges",
                )),
                None => Err(bad("a condition is not `variable is term`")),
            };
        };
        let k = inputs
            .iter()
            .position(|v| v.name == *var)
            .ok_or_else(|| Problem::malformed(line, format!("`{var}` is not an input variable")))?;
        let i = inputs[k]
            .terms
            .iter()
            .position(|(n, _)| n == term)
            .ok_or_else(|| {
                Problem::malformed(line, format!("`{term}` is not a term of `{var}`"))
            })?;
        if cell[k].replace(i).is_some() {
            return Err(Problem::unsupported(
                line,
                var,
                format!("`{var}` named twice in one rule"),
                "each condition names a different input",
            ));
        }
    }
    if let Some(k) = cell.iter().position(Option::is_none) {
        return Err(Problem::unsupported(
            line,
            "then",
            format!("a rule that says nothing of `{}`", inputs[k].name),
            refusal::EVERY_INPUT,
        ));
    }
    let consequent: Vec<&str> = words[then + 1..]
        .iter()
        .take_while(|w| **w != "with")
        .copied()
        .collect();
    let [var, "is", term] = consequent.as_slice() else {
        return Err(bad("the consequent is not `variable is term`"));
    };
    if *var != output.name {
        return Err(Problem::malformed(
            line,
            format!("`{var}` is not the output variable"),
        ));
    }
    let o = output
        .terms
        .iter()
        .position(|(n, _)| n == term)
        .ok_or_else(|| Problem::malformed(line, format!("`{term}` is not a term of `{var}`")))?;
    Ok(ImportedRule {
        inputs: cell.into_iter().map(|c| c.unwrap_or(0)).collect(),
        output: o,
        line,
    })
}
