//! `fsmc eval`: a rule base's output at given points, and rule-base files
//! in `fsmc check` (docs/fuzzy.md).
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use fsmc_dsl::model::{Conjunction, Defuzzifier, RuleBase};

use crate::check::color;

/// `fsmc eval FILE [--rulebase NAME] --at x[,y] …`
#[derive(clap::Args)]
pub struct EvalArgs {
    /// A controller spec or a rule-base file (as `fsmc import` writes).
    pub file: PathBuf,
    /// The rule base to evaluate; may be left out when the file has one.
    #[arg(long)]
    pub rulebase: Option<String>,
    /// A point: `x` for a one-input rule base, `x,y` for two (s, then ṡ, in
    /// the rule base's own universes); repeat for several points.
    #[arg(
        long = "at",
        required = true,
        value_name = "X[,Y]",
        allow_hyphen_values = true
    )]
    pub at: Vec<String>,
}

pub fn run_eval(args: EvalArgs) -> ExitCode {
    let rule_bases = match load_rule_bases(&args.file) {
        Ok(r) => r,
        Err(code) => return code,
    };
    let rb = match pick(&rule_bases, args.rulebase.as_deref()) {
        Ok(rb) => rb,
        Err(msg) => {
            eprintln!("error: {}: {msg}", args.file.display());
            return ExitCode::from(2);
        }
    };
    let mut lines = String::new();
    for at in &args.at {
        match point(rb, at) {
            Ok((x, y)) => {
                let value = fsmc_dsl::fuzzy::eval2(rb, x, y.unwrap_or(0.0));
                let args = match y {
                    None => g17(x),
                    Some(y) => format!("{}, {}", g17(x), g17(y)),
                };
                lines.push_str(&format!("{}({args}) = {}\n", rb.name, g17(value)));
            }
            Err(msg) => {
                eprintln!("error: --at {at}: {msg}");
                return ExitCode::from(2);
            }
        }
    }
    crate::out!("{lines}");
    ExitCode::SUCCESS
}

/// `fsmc import FILE.fis|FILE.fll [-o OUT.fsmc]`
#[derive(clap::Args)]
pub struct ImportArgs {
    /// A MATLAB Fuzzy Logic Toolbox text FIS (`.fis`) or a fuzzylite FLL (`.fll`) file.
    pub file: PathBuf,
    /// Where to write the rule-base file (default: standard output).
    #[arg(short, long)]
    pub out: Option<PathBuf>,
}

/// Reads the file, writes the rule-base file, then checks it as fsmc
/// checks any rule base: a faithful translation that fails fsmc's checks
/// (a gap, no sector condition, …) is still written, and the checks'
/// diagnostics say why it cannot drive a surface (exit 1).
pub fn run_import(args: ImportArgs) -> ExitCode {
    let name = args.file.to_string_lossy().into_owned();
    let text = match std::fs::read_to_string(&args.file) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: cannot read `{name}`: {e}");
            return ExitCode::from(2);
        }
    };
    let (_, fsmc_text) = match fsmc_dsl::import::import(&name, &text) {
        Ok(x) => x,
        Err(report) => {
            eprint!("{}", report.render(color()));
            return ExitCode::from(1);
        }
    };
    let out_name = args
        .out
        .as_ref()
        .map_or("<stdout>".to_string(), |p| p.to_string_lossy().into_owned());
    match &args.out {
        Some(path) => {
            let written = crate::write_whole(path, |partial| std::fs::write(partial, &fsmc_text));
            if let Err(e) = written {
                eprintln!("error: cannot write `{out_name}`: {e}");
                return ExitCode::from(2);
            }
        }
        None => crate::out!("{fsmc_text}"),
    }
    match fsmc_dsl::load_rule_base_str(&out_name, &fsmc_text) {
        Ok(loaded) => {
            if !loaded.warnings.is_empty() {
                eprint!("{}", loaded.warnings.render(color()));
            }
            ExitCode::SUCCESS
        }
        Err(report) => {
            eprint!("{}", report.render(color()));
            eprintln!("error: `{name}` was imported as written, but it does not pass fsmc's rule-base checks (above)");
            ExitCode::from(1)
        }
    }
}

/// The rule bases of a spec or a rule-base file; diagnostics on stderr and
/// the exit code (1 invalid, 2 unreadable) on failure.
pub fn load_rule_bases(path: &Path) -> Result<Vec<RuleBase>, ExitCode> {
    let is_rule_base_file =
        std::fs::read_to_string(path).is_ok_and(|t| fsmc_dsl::is_rule_base_file(&t));
    let loaded = if is_rule_base_file {
        fsmc_dsl::load_rule_base_file(path).map(|l| (l.rule_bases, l.warnings))
    } else {
        fsmc_dsl::load_file(path).map(|l| (l.model.rule_bases, l.warnings))
    };
    match loaded {
        Ok((rule_bases, warnings)) => {
            if !warnings.is_empty() {
                eprint!("{}", warnings.render(color()));
            }
            Ok(rule_bases)
        }
        Err(report) => {
            eprint!("{}", report.render(color()));
            Err(ExitCode::from(if report.is_io() { 2 } else { 1 }))
        }
    }
}

/// The rule base called `name`, or the only one.
fn pick<'a>(rule_bases: &'a [RuleBase], name: Option<&str>) -> Result<&'a RuleBase, String> {
    let names: Vec<&str> = rule_bases.iter().map(|r| r.name.as_str()).collect();
    match name {
        Some(n) => rule_bases
            .iter()
            .find(|r| r.name == n)
            .ok_or_else(|| format!("no rule base `{n}`; the file has {}", names.join(", "))),
        None if rule_bases.len() == 1 => Ok(&rule_bases[0]),
        None if rule_bases.is_empty() => Err("the file declares no rule base".into()),
        None => Err(format!(
            "the file has {} rule bases ({}): say which with --rulebase NAME",
            names.len(),
            names.join(", ")
        )),
    }
}

/// `x` or `x,y`, as many numbers as the rule base has inputs.
fn point(rb: &RuleBase, text: &str) -> Result<(f64, Option<f64>), String> {
    let numbers: Result<Vec<f64>, String> = text
        .split(',')
        .map(|t| {
            let v: f64 = t
                .trim()
                .parse()
                .map_err(|_| format!("`{}` is not a number", t.trim()))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(format!("`{}` is not finite", t.trim()))
            }
        })
        .collect();
    match (numbers?.as_slice(), &rb.rate) {
        (&[x], None) => Ok((x, None)),
        (&[x, y], Some(_)) => Ok((x, Some(y))),
        (n, None) => Err(format!(
            "rule base `{}` has one input: give one number, not {}",
            rb.name,
            n.len()
        )),
        (n, Some(rate)) => Err(format!(
            "rule base `{}` has two inputs ({}, {}): give `x,y`, not {} number(s)",
            rb.name,
            rb.input.name,
            rate.name,
            n.len()
        )),
    }
}

/// C's `%.17g`: 17 significant digits, trailing zeros dropped, fixed
/// notation for exponents −5 … 16, so the value round-trips and reads
/// like MATLAB's `sprintf('%.17g', v)` and fuzzylite's output.
pub fn g17(v: f64) -> String {
    if v == 0.0 {
        return if v.is_sign_negative() { "-0" } else { "0" }.into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let sci = format!("{v:.16e}");
    let (mantissa, exp) = sci.split_once('e').expect("{:e} has an exponent");
    let exp: i32 = exp.parse().expect("{:e} exponent");
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if (-5..17).contains(&exp) {
        trim(format!("{v:.*}", (16 - exp).max(0) as usize))
    } else {
        let m = trim(mantissa.to_string());
        format!("{m}e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs())
    }
}

/// A rule-base file in `fsmc check`: each rule base, its inputs and rules.
pub fn rule_base_file_summary(path: &str, rule_bases: &[RuleBase]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "{path}: {} rule base(s) ✓", rule_bases.len());
    for rb in rule_bases {
        let inputs = match &rb.rate {
            None => format!("{} ({} terms)", rb.input.name, rb.input.terms.len()),
            Some(r) => format!(
                "{} ({} terms) × {} ({} terms), and {}",
                rb.input.name,
                rb.input.terms.len(),
                r.name,
                r.terms.len(),
                match rb.and {
                    Conjunction::Min => "min",
                    Conjunction::Product => "product",
                }
            ),
        };
        let defuzzify = match rb.defuzzifier {
            Defuzzifier::Centroid => "centroid",
            Defuzzifier::CenterOfAverage => "centre of average",
        };
        let _ = writeln!(
            s,
            "  {}: {inputs} → {} ({} terms), {} rules, {defuzzify}",
            rb.name,
            rb.output.name,
            rb.output.terms.len(),
            rb.rules.len()
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::g17;

    #[test]
    fn g17_is_c_percent_17g() {
        assert_eq!(g17(0.375), "0.375");
        assert_eq!(g17(2.0 / 3.0), "0.66666666666666663");
        assert_eq!(g17(-1.0), "-1");
        assert_eq!(g17(1e-7), "9.9999999999999995e-08");
        assert_eq!(g17(123456.0), "123456");
        assert_eq!(g17(1e20), "1e+20");
        assert_eq!(g17(0.0), "0");
    }
}
