//! The MATLAB Fuzzy Logic Toolbox text format (`.fis`): `[System]`,
//! `[Input1]`, `[Input2]`, `[Output1]` and `[Rules]` sections of
//! `Key=Value` lines (docs/fuzzy.md).

use super::{
    constants_as_triangles, name_or_error, refusal, Imported, ImportedRule, Problem, Variable,
};
use crate::model::{Conjunction, Defuzzifier};

/// One `[Section]`: its name, line and `(key, value, line)` entries.
struct Section<'a> {
    name: &'a str,
    line: usize,
    entries: Vec<(&'a str, &'a str, usize)>,
    /// For `[Rules]`: the raw lines.
    lines: Vec<(&'a str, usize)>,
}

impl<'a> Section<'a> {
    fn get(&self, key: &str) -> Option<(&'a str, usize)> {
        self.entries
            .iter()
            .find(|(k, _, _)| k.eq_ignore_ascii_case(key))
            .map(|&(_, v, l)| (v, l))
    }

    fn need(&self, key: &str) -> Result<(&'a str, usize), Problem> {
        self.get(key).ok_or_else(|| {
            Problem::malformed(self.line, format!("[{}] has no `{key}=`", self.name))
        })
    }
}

fn sections(text: &str) -> Result<Vec<Section<'_>>, Problem> {
    let mut out: Vec<Section> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let t = raw.trim();
        if t.is_empty() || t.starts_with('%') || t.starts_with('#') {
            continue;
        }
        if let Some(name) = t.strip_prefix('[').and_then(|t| t.strip_suffix(']')) {
            out.push(Section {
                name,
                line,
                entries: Vec::new(),
                lines: Vec::new(),
            });
            continue;
        }
        let Some(section) = out.last_mut() else {
            return Err(Problem::malformed(
                line,
                "text before the first `[Section]`: not a FIS file".into(),
            ));
        };
        if section.name.eq_ignore_ascii_case("Rules") {
            section.lines.push((t, line));
        } else if let Some((key, value)) = t.split_once('=') {
            section.entries.push((key.trim(), value.trim(), line));
        } else {
            return Err(Problem::malformed(
                line,
                format!("expected `Key=Value` in [{}]", section.name),
            ));
        }
    }
    Ok(out)
}

/// `'text'` → `text`.
fn unquote(v: &str) -> &str {
    v.trim().trim_start_matches('\'').trim_end_matches('\'')
}

fn numbers(v: &str, line: usize) -> Result<Vec<f64>, Problem> {
    let inner = v.trim().trim_start_matches('[').trim_end_matches(']');
    inner
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| Problem::malformed(line, format!("`{t}` is not a finite number")))
        })
        .collect()
}

/// Reads a `.fis` file.
pub(super) fn read(text: &str) -> Result<Imported, Problem> {
    let sections = sections(text)?;
    let find = |name: &str| sections.iter().find(|s| s.name.eq_ignore_ascii_case(name));
    let system = find("System")
        .ok_or_else(|| Problem::malformed(1, "no [System] section: not a FIS file".into()))?;
    let (name, name_line) = system.need("Name")?;
    let name = name_or_error(unquote(name), name_line, "system")?;
    let (kind, kind_line) = system.need("Type")?;
    let sugeno = match unquote(kind).to_ascii_lowercase().as_str() {
        "mamdani" => false,
        "sugeno" => true,
        other => {
            return Err(Problem::unsupported(
                kind_line,
                unquote(kind),
                format!("FIS type `{other}`"),
                "fsmc imports Mamdani and zero-order Sugeno systems",
            ))
        }
    };
    let count = |key: &str| -> Result<(usize, usize), Problem> {
        let (v, l) = system.need(key)?;
        v.parse::<usize>()
            .map(|n| (n, l))
            .map_err(|_| Problem::malformed(l, format!("`{key}={v}` is not a count")))
    };
    let (n_in, in_line) = count("NumInputs")?;
    let (n_out, out_line) = count("NumOutputs")?;
    if !(1..=2).contains(&n_in) {
        return Err(Problem::unsupported(
            in_line,
            "NumInputs",
            format!("{n_in} inputs"),
            refusal::INPUTS,
        ));
    }
    if n_out != 1 {
        return Err(Problem::unsupported(
            out_line,
            "NumOutputs",
            format!("{n_out} outputs"),
            refusal::OUTPUTS,
        ));
    }
    let method = |key: &str, default: &str| -> (String, usize) {
        system
            .get(key)
            .map_or((default.to_string(), system.line), |(v, l)| {
                (unquote(v).to_ascii_lowercase(), l)
            })
    };
    let (and, and_line) = method("AndMethod", "min");
    let and = match and.as_str() {
        "min" => Conjunction::Min,
        "prod" => Conjunction::Product,
        other => {
            return Err(Problem::unsupported(
                and_line,
                other,
                format!("AndMethod `{other}`"),
                "fsmc's AND is `min` or `prod`",
            ))
        }
    };
    let (defuzz, defuzz_line) = method("DefuzzMethod", if sugeno { "wtaver" } else { "centroid" });
    let defuzzifier = match (sugeno, defuzz.as_str()) {
        (false, "centroid") => Defuzzifier::Centroid,
        (true, "wtaver") => Defuzzifier::CenterOfAverage,
        (_, other) => {
            return Err(Problem::unsupported(defuzz_line, other, format!("DefuzzMethod `{other}` of a {} system", if sugeno { "Sugeno" } else { "Mamdani" }), "fsmc defuzzifies Mamdani systems by centroid and zero-order Sugeno systems by weighted average (its centre of average)"))
        }
    };
    if !sugeno {
        for (key, want) in [("ImpMethod", "min"), ("AggMethod", "max")] {
            let (v, l) = method(key, want);
            if v != want {
                return Err(Problem::unsupported(l, &v, format!("{key} `{v}`"), &format!("fsmc's centroid clips each consequent (implication min) and takes their max (aggregation max): {key} must be `{want}`")));
            }
        }
    }
    let or_max = method("OrMethod", "max").0 == "max";
    let mut inputs = Vec::new();
    for k in 1..=n_in {
        let s = find(&format!("Input{k}")).ok_or_else(|| {
            Problem::malformed(system.line, format!("NumInputs={n_in} but no [Input{k}]"))
        })?;
        inputs.push(variable(s, false)?.0);
    }
    let out_section =
        find("Output1").ok_or_else(|| Problem::malformed(system.line, "no [Output1]".into()))?;
    let (mut output, constants) = variable(out_section, sugeno)?;
    if sugeno {
        constants_as_triangles(&mut output, &constants);
    }
    let rules_section =
        find("Rules").ok_or_else(|| Problem::malformed(system.line, "no [Rules]".into()))?;
    let mut rules = Vec::new();
    for &(t, line) in &rules_section.lines {
        rules.push(rule(t, line, &inputs, &output, or_max)?);
    }
    let mut notes = Vec::new();
    if defuzzifier == Defuzzifier::Centroid {
        notes.push("Centroid: fsmc integrates the aggregate exactly; MATLAB samples the output Range (101 points by default), so the two differ by that sampling error.".to_string());
    } else {
        notes.push("Sugeno constants: each is the peak of a triangle (centre of average reads only the peaks; the feet change nothing).".to_string());
    }
    notes.push(
        "Inputs outside their Range: fsmc evaluates them at the nearest end of the range."
            .to_string(),
    );
    Ok(Imported {
        name,
        inputs,
        output,
        rules,
        and,
        defuzzifier,
        notes,
        format: "MATLAB Fuzzy Logic Toolbox FIS",
    })
}

/// `[InputK]` / `[Output1]`: name, range and terms; with `constants`, the
/// output's `constant` terms instead of triangles.
fn variable(s: &Section, constants: bool) -> Result<(Variable, Vec<(String, f64)>), Problem> {
    let (name, name_line) = s.need("Name")?;
    let name = name_or_error(unquote(name), name_line, "variable")?;
    let (range, range_line) = s.need("Range")?;
    let range = match numbers(range, range_line)?.as_slice() {
        &[lo, hi] if lo < hi => (lo, hi),
        _ => {
            return Err(Problem::malformed(
                range_line,
                format!("`Range={range}` is not `[min max]` with min < max"),
            ))
        }
    };
    let mut terms = Vec::new();
    let mut consts = Vec::new();
    let mut mfs: Vec<&(&str, &str, usize)> = s
        .entries
        .iter()
        .filter(|(k, _, _)| k.to_ascii_uppercase().starts_with("MF"))
        .collect();
    mfs.sort_by_key(|(k, _, _)| k[2..].parse::<usize>().unwrap_or(usize::MAX));
    for &&(_, v, line) in &mfs {
        // 'NB':'trimf',[-1 -0.5 0]
        let mut parts = v.splitn(2, ':');
        let term = unquote(parts.next().unwrap_or(""));
        let rest = parts
            .next()
            .ok_or_else(|| Problem::malformed(line, "expected `'name':'type',[params]`".into()))?;
        let (kind, params) = rest
            .split_once(',')
            .ok_or_else(|| Problem::malformed(line, "expected `'type',[params]`".into()))?;
        let kind = unquote(kind).to_ascii_lowercase();
        let term = name_or_error(term, line, "term")?;
        let p = numbers(params, line)?;
        match (kind.as_str(), p.as_slice(), constants) {
            ("trimf", &[a, b, c], false) => terms.push((term, [a, b, c])),
            ("constant", &[c], true) => consts.push((term, c)),
            (k, _, _) if k == "trimf" || k == "constant" => {
                return Err(Problem::malformed(
                    line,
                    format!("`{k}` with {} parameter(s)", p.len()),
                ))
            }
            (k, _, _) => {
                return Err(Problem::unsupported(
                    line,
                    k,
                    format!("membership function `{k}`"),
                    if constants {
                        "a zero-order Sugeno output's terms are `constant`"
                    } else {
                        "fsmc terms are triangles (`trimf`)"
                    },
                ))
            }
        }
    }
    if terms.is_empty() && consts.is_empty() {
        return Err(Problem::malformed(
            s.line,
            format!("[{}] has no MF", s.name),
        ));
    }
    Ok((
        Variable {
            name,
            range,
            terms,
            line: s.line,
        },
        consts,
    ))
}

/// `1 2, 3 (1) : 1`: input term numbers (1-based), output term number,
/// weight, connection (1 AND, 2 OR).
fn rule(
    t: &str,
    line: usize,
    inputs: &[Variable],
    output: &Variable,
    or_max: bool,
) -> Result<ImportedRule, Problem> {
    let bad = || Problem::malformed(line, "expected a rule `i j, k (w) : c`".into());
    let (body, connection) = t.split_once(':').ok_or_else(bad)?;
    let (antecedent, rest) = body.split_once(',').ok_or_else(bad)?;
    let (consequent, weight) = rest.split_once('(').ok_or_else(bad)?;
    let weight: f64 = weight
        .trim()
        .trim_end_matches(')')
        .trim()
        .parse()
        .map_err(|_| bad())?;
    if weight != 1.0 {
        return Err(Problem::unsupported(
            line,
            "(",
            format!("rule weight {weight}"),
            refusal::WEIGHT,
        ));
    }
    let connection = connection.trim();
    if connection == "2" && inputs.len() > 1 {
        let what = if or_max {
            "an OR rule"
        } else {
            "an OR rule with an OrMethod other than max"
        };
        return Err(Problem::unsupported(
            line,
            connection,
            what.into(),
            refusal::OR,
        ));
    }
    let index = |t: &str, n: usize, what: &str| -> Result<usize, Problem> {
        let i: i64 = t.parse().map_err(|_| bad())?;
        match i {
            0 => Err(Problem::unsupported(
                line,
                t,
                format!("a rule that does not name {what} (0)"),
                refusal::EVERY_INPUT,
            )),
            i if i < 0 => Err(Problem::unsupported(
                line,
                t,
                format!("a negated term (NOT, {i})"),
                "fsmc rules name terms without NOT",
            )),
            i if i as usize > n => Err(Problem::malformed(
                line,
                format!("term {i} of {what}, which has {n}"),
            )),
            i => Ok(i as usize - 1),
        }
    };
    let ins: Vec<&str> = antecedent.split_whitespace().collect();
    if ins.len() != inputs.len() {
        return Err(Problem::malformed(
            line,
            format!("{} antecedent(s) for {} input(s)", ins.len(), inputs.len()),
        ));
    }
    let inputs: Result<Vec<usize>, Problem> = ins
        .iter()
        .zip(inputs)
        .map(|(t, v)| index(t, v.terms.len(), &format!("input `{}`", v.name)))
        .collect();
    let outs: Vec<&str> = consequent.split_whitespace().collect();
    let [o] = outs.as_slice() else {
        return Err(bad());
    };
    Ok(ImportedRule {
        inputs: inputs?,
        output: index(o, output.terms.len(), &format!("output `{}`", output.name))?,
        line,
    })
}
