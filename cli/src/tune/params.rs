//! The tunable numbers of a spec and how a tuned value is written back.
//!
//! A spec's tunable parameters are the numbers a control engineer tunes by
//! hand: in every `surface` block, each numeric setting (`slope`, `gain`, and
//! any later one such as an integral slope) and each numeric argument of its
//! switching law (`scale`, `eps`, `width`); in `options`, each numeric
//! argument of a setting's call (`filter(omega …)`) and each plain numeric
//! setting (`allocation_filter 10 rad/s` → `options.allocation_filter`). The plant, limits and
//! rule bases are the problem, not the design, and are never touched.
//!
//! The search runs on magnitudes: a parameter's value is `sign · |v₀| · eᶻ`
//! with the sign of the spec's own value, so every reachability sign the
//! checker proved (g·k > 0) stays true by construction. A zero cannot be
//! scaled and is not tunable.
//!
//! Writing back replaces the source text of each tuned number in place, so
//! the layout, units and comments of the input survive unchanged.
use fsmc_dsl::ast::{Block, Item, Section, Value};

/// One tunable number of a spec.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// `x.slope`, `roll.gain`, `pitch.scale`, `reference_derivatives.omega`.
    pub name: String,
    /// The block (`x`, `roll`, `options`) and the key (`slope`, `scale`).
    pub block: String,
    pub key: String,
    /// Byte range of the number's text in the spec.
    pub start: usize,
    pub end: usize,
    /// The value as written (in the written unit).
    pub value: f64,
}

impl Param {
    /// True when `selector` names this parameter: its full name, its key
    /// (`slope`), its block (`roll`), or a channel group (`position` = x y z,
    /// `attitude` = roll pitch yaw).
    pub fn matches(&self, selector: &str) -> bool {
        let group = match self.block.as_str() {
            "x" | "y" | "z" => "position",
            "roll" | "pitch" | "yaw" => "attitude",
            _ => "",
        };
        selector == self.name || selector == self.key || selector == self.block || selector == group
    }
}

/// The tunable numbers of spec text, in source order. Syntax errors come
/// back as the rendered diagnostic.
pub fn tunable(name: &str, text: &str) -> Result<Vec<Param>, String> {
    let file = fsmc_dsl::parser::parse(0, text).map_err(|d| {
        let mut r = fsmc_dsl::Report::new();
        r.add_file(name, text);
        r.push(d);
        r.render(false)
    })?;
    let mut out = Vec::new();
    for item in &file.items {
        let Item::Controller(c) = item else { continue };
        for section in &c.sections {
            let Section::Block(b) = section else { continue };
            match b.kind.name.as_str() {
                "surface" => surface_params(b, &mut out),
                "options" => option_params(b, &mut out),
                _ => {}
            }
        }
    }
    out.retain(|p| p.value != 0.0 && p.value.is_finite());
    Ok(out)
}

fn surface_params(b: &Block, out: &mut Vec<Param>) {
    let Some(block) = b.name.as_ref().map(|n| n.name.clone()) else {
        return;
    };
    for s in &b.settings {
        match &s.value {
            Value::Quantity(q) => out.push(param(&block, &s.key.name, &q.number)),
            Value::Call(call) => call_params(&block, &call.name.name, call, out),
            Value::Range(_) => {}
        }
    }
}

fn option_params(b: &Block, out: &mut Vec<Param>) {
    for s in &b.settings {
        match &s.value {
            Value::Call(call) => call_params(&s.key.name, &s.key.name, call, out),
            // A plain number (`allocation_filter 10 rad/s`) is tuned as `options.<key>`.
            Value::Quantity(q) => out.push(param("options", &s.key.name, &q.number)),
            Value::Range(_) => {}
        }
    }
}

/// Numeric arguments of a call: keyed ones by their key, a lone unkeyed one
/// by the call's name (`sat(0.5)` → `x.sat`).
fn call_params(block: &str, call_name: &str, call: &fsmc_dsl::ast::Call, out: &mut Vec<Param>) {
    let Some(args) = &call.args else { return };
    let unkeyed = args
        .iter()
        .filter(|a| a.key.is_none() && a.value.is_some())
        .count();
    for a in args {
        let Some(q) = &a.value else { continue };
        let key = match &a.key {
            Some(k) => k.name.clone(),
            None if unkeyed == 1 => call_name.to_string(),
            None => continue,
        };
        out.push(param(block, &key, &q.number));
    }
}

fn param(block: &str, key: &str, n: &fsmc_dsl::ast::Number) -> Param {
    Param {
        name: format!("{block}.{key}"),
        block: block.to_string(),
        key: key.to_string(),
        start: n.span.start,
        end: n.span.end,
        value: n.value,
    }
}

/// The parameters `--params` selects (comma-separated selectors, see
/// [`Param::matches`]); `None` selects all. An unknown selector is an error
/// listing what exists.
pub fn select(all: &[Param], list: Option<&str>) -> Result<Vec<Param>, String> {
    let Some(list) = list else {
        return Ok(all.to_vec());
    };
    let selectors: Vec<&str> = list
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    if selectors.is_empty() {
        return Err("--params is empty".into());
    }
    for s in &selectors {
        if !all.iter().any(|p| p.matches(s)) {
            let names: Vec<&str> = all.iter().map(|p| p.name.as_str()).collect();
            return Err(format!(
                "--params: `{s}` names no tunable parameter of this spec; it has {} \
                 (or a key such as `slope`, a block such as `roll`, or `position` / `attitude`)",
                names.join(", ")
            ));
        }
    }
    Ok(all
        .iter()
        .filter(|p| selectors.iter().any(|s| p.matches(s)))
        .cloned()
        .collect())
}

/// A number written for a spec: 4 significant digits (finer than any gain
/// matters), no exponent for ordinary magnitudes, and never `-0`.
pub fn format_number(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let mag = v.abs().log10().floor() as i32;
    if !(-4..=8).contains(&mag) {
        return format!("{v:.3e}");
    }
    let decimals = (3 - mag).max(0) as usize;
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    s
}

/// `text` with each parameter's number replaced by its new value.
pub fn rewrite(text: &str, params: &[Param], values: &[f64]) -> String {
    let mut edits: Vec<(usize, usize, String)> = params
        .iter()
        .zip(values)
        .map(|(p, v)| (p.start, p.end, format_number(*v)))
        .collect();
    edits.sort_by_key(|e| e.0);
    let mut out = String::with_capacity(text.len() + 16);
    let mut at = 0;
    for (start, end, new) in edits {
        out.push_str(&text[at..start]);
        out.push_str(&new);
        at = end;
    }
    out.push_str(&text[at..]);
    out
}

/// The comment that opens a tuned number's rewritten comment.
pub const TUNED_MARK: &str = "tuned from";

/// `tuned` (the output of [`rewrite`] for `original`) with the comment of
/// every line whose numbers changed rewritten, so that it no longer claims a
/// rule the numbers stopped following (docs/init.md "Tuning"): a trailing
/// `// RULE` becomes `// tuned from OLD; init rule: RULE` (`init` true: the
/// spec was written by `fsmc init`, its comments are rules) or `// tuned
/// from OLD; was: COMMENT`; several changed numbers on a line list
/// `key OLD` each. A comment that already starts with [`TUNED_MARK`] keeps
/// the first tuning's record of the init value. Lines without a trailing
/// comment, and numbers whose text did not change, are left alone.
pub fn annotate(
    original: &str,
    tuned: &str,
    params: &[Param],
    values: &[f64],
    init: bool,
) -> String {
    let mut line_starts = vec![0];
    line_starts.extend(original.match_indices('\n').map(|(i, _)| i + 1));
    let line_of = |at: usize| line_starts.partition_point(|&s| s <= at) - 1;
    // Changed numbers per line of the original: (key, old text).
    let mut changed: Vec<Vec<(String, String)>> = vec![Vec::new(); line_starts.len()];
    for (p, v) in params.iter().zip(values) {
        let old = &original[p.start..p.end];
        if format_number(*v) != old && old.parse::<f64>().ok() != Some(*v) {
            changed[line_of(p.start)].push((p.key.clone(), old.to_string()));
        }
    }
    let mut out = String::with_capacity(tuned.len() + 256);
    for (i, line) in tuned.split_inclusive('\n').enumerate() {
        let olds = changed.get(i).map(Vec::as_slice).unwrap_or(&[]);
        let comment_at = line.find("//");
        match comment_at {
            Some(at) if !olds.is_empty() && !line[..at].trim().is_empty() => {
                let (code, comment) = line.split_at(at);
                let (body, eol) = match comment.strip_suffix('\n') {
                    Some(b) => (b, "\n"),
                    None => (comment, ""),
                };
                let body = body.trim_start_matches('/').trim();
                if body.starts_with(TUNED_MARK) {
                    out.push_str(line);
                    continue;
                }
                let from = if olds.len() == 1 {
                    olds[0].1.clone()
                } else {
                    olds.iter()
                        .map(|(k, v)| format!("{k} {v}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                let what = if init { "init rule" } else { "was" };
                out.push_str(&format!(
                    "{code}// {TUNED_MARK} {from}; {what}: {body}{eol}"
                ));
            }
            _ => out.push_str(line),
        }
    }
    out
}

/// The value of `p` for search coordinate `z` (magnitude scaled by eᶻ, sign kept).
pub fn value_at(p: &Param, z: f64) -> f64 {
    // Rounded as it will be written, so the spec flown is the spec written.
    format_number(p.value * z.exp()).parse().unwrap_or(p.value)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: &str = "controller C {
    plant \"p.fsmc\"
    // position loop
    surface x { slope 0.8  gain 40 N  switch fuzzy(seven, scale 1 m/s) }
    surface roll { slope 10  gain -2 rad  switch sat(0.5) }
    surface yaw { slope 0  gain -2 rad  switch tanh(eps 0.5 rad/s)  integral 0.5  integral_limit 1 rad/s  input_filter 40 rad/s }
    options { allocation lift  reference_derivatives filter(omega 30 rad/s)  allocation_filter 10 rad/s }
}
";

    #[test]
    fn finds_slopes_gains_switch_widths_and_filter_omega() {
        let p = tunable("t.fsmc", SPEC).unwrap();
        let names: Vec<&str> = p.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "x.slope",
                "x.gain",
                "x.scale",
                "roll.slope",
                "roll.gain",
                "roll.sat",
                "yaw.gain",
                "yaw.eps",
                "yaw.integral",
                "yaw.integral_limit",
                "yaw.input_filter",
                "reference_derivatives.omega",
                "options.allocation_filter"
            ]
        );
        assert_eq!(p[4].value, -2.0);
    }

    #[test]
    fn rewrite_changes_only_the_numbers() {
        let p = tunable("t.fsmc", SPEC).unwrap();
        let mut v: Vec<f64> = p.iter().map(|p| p.value).collect();
        v[0] = 1.25;
        v[4] = -3.5;
        let out = rewrite(SPEC, &p, &v);
        assert!(out.contains("surface x { slope 1.25  gain 40 N"));
        assert!(out.contains("surface roll { slope 10  gain -3.5 rad"));
        assert!(out.contains("// position loop"));
        assert_eq!(out.lines().count(), SPEC.lines().count());
        // Unchanged values are rewritten to the same text.
        let same = rewrite(SPEC, &p, &p.iter().map(|p| p.value).collect::<Vec<_>>());
        assert_eq!(same, SPEC);
    }

    #[test]
    fn selectors() {
        let p = tunable("t.fsmc", SPEC).unwrap();
        let s = select(&p, Some("slope, attitude")).unwrap();
        let names: Vec<&str> = s.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "x.slope",
                "roll.slope",
                "roll.gain",
                "roll.sat",
                "yaw.gain",
                "yaw.eps",
                "yaw.integral",
                "yaw.integral_limit",
                "yaw.input_filter"
            ]
        );
        let e = select(&p, Some("slope,bogus")).unwrap_err();
        assert!(e.contains("`bogus`") && e.contains("x.slope"), "{e}");
        assert!(select(&p, Some(" , ")).is_err());
    }

    #[test]
    fn numbers_are_written_readably() {
        assert_eq!(format_number(40.0), "40");
        assert_eq!(format_number(0.8), "0.8");
        assert_eq!(format_number(-2.3456789), "-2.346");
        assert_eq!(format_number(123456.789), "123457");
        assert_eq!(format_number(0.012345), "0.01235");
        assert_eq!(format_number(1.5e-7), "1.500e-7");
        assert_eq!(format_number(-0.0), "0");
    }

    #[test]
    fn a_changed_number_says_it_was_tuned_and_keeps_its_rule() {
        let spec = "controller C {
    plant \"p.fsmc\"
    surface x {
        slope 0.6542  // ω_p = 2 g/V
        gain 1292 N  // 0.3 m g
        switch fuzzy(seven, scale 1.5 m/s)
    }
    options { reference_derivatives filter(omega 5.888 rad/s, pitch 5.888 rad/s)  // ω_ref = 3 λ_p
    }
}
";
        let p = tunable("t.fsmc", spec).unwrap();
        let names: Vec<&str> = p.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "x.slope",
                "x.gain",
                "x.scale",
                "reference_derivatives.omega",
                "reference_derivatives.pitch"
            ]
        );
        // slope and both filter ω change; the gain is written unchanged.
        let v = [1.234, 1292.0, 0.411, 10.72, 28.52];
        let tuned = rewrite(spec, &p, &v);
        let out = annotate(spec, &tuned, &p, &v, true);
        assert!(
            out.contains("slope 1.234  // tuned from 0.6542; init rule: ω_p = 2 g/V\n"),
            "{out}"
        );
        assert!(out.contains("gain 1292 N  // 0.3 m g\n"), "{out}");
        // A line without a comment has nothing to correct.
        assert!(
            out.contains("switch fuzzy(seven, scale 0.411 m/s)\n"),
            "{out}"
        );
        assert!(
            out.contains(
                "pitch 28.52 rad/s)  // tuned from omega 5.888, pitch 5.888; init rule: ω_ref = 3 λ_p\n"
            ),
            "{out}"
        );
        // Tuning again keeps the first record of the init value.
        let p2 = tunable("t.fsmc", &out).unwrap();
        let v2 = [2.0, 1292.0, 0.411, 10.72, 28.52];
        let again = annotate(&out, &rewrite(&out, &p2, &v2), &p2, &v2, true);
        assert!(
            again.contains("slope 2  // tuned from 0.6542; init rule: ω_p = 2 g/V\n"),
            "{again}"
        );
        // A spec not written by `fsmc init`: its comment is kept as what it was.
        let hand = annotate(spec, &tuned, &p, &v, false);
        assert!(
            hand.contains("slope 1.234  // tuned from 0.6542; was: ω_p = 2 g/V\n"),
            "{hand}"
        );
        assert_eq!(out.lines().count(), spec.lines().count());
    }

    #[test]
    fn the_sign_is_kept() {
        let p = tunable("t.fsmc", SPEC).unwrap();
        assert_eq!(value_at(&p[4], 0.5).signum(), -1.0);
        assert_eq!(value_at(&p[0], -1.0).signum(), 1.0);
    }
}
