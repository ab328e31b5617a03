//! `fsmc check` and `fsmc fmt`.
//!
//! Exit codes: 0 all specs valid, 1 some spec invalid (diagnostics on
//! stderr), 2 usage or I/O error (a spec could not be read).
use std::io::IsTerminal;
use std::{path::PathBuf, process::ExitCode};

use fsmc_dsl::model::{Model, Plant, SwitchingLaw};
use fsmc_runtime::Channel;

#[derive(clap::Args)]
pub struct CheckArgs {
    /// Spec files to check (controller specs, plant files or environment files).
    #[arg(required = true)]
    pub specs: Vec<PathBuf>,
    /// Print only diagnostics, no summary.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(clap::Args)]
pub struct FmtArgs {
    /// Spec file to format.
    pub spec: PathBuf,
    /// Rewrite the file in place instead of printing it.
    #[arg(long)]
    pub write: bool,
    /// Exit 1 if the file is not in canonical form (prints nothing).
    #[arg(long, conflicts_with = "write")]
    pub check: bool,
}

pub(crate) fn color() -> bool {
    std::io::stderr().is_terminal()
}

pub fn run_check(args: CheckArgs) -> ExitCode {
    let mut code = 0u8;
    for path in &args.specs {
        // Environment, rule-base and plant files are checked on their own;
        // the file is read once here to tell which it is.
        let text = std::fs::read_to_string(path).ok();
        let is = |kind: fn(&str) -> bool| text.as_deref().is_some_and(kind);
        let name = path.to_string_lossy();
        let mut lowering = None;
        let checked = if is(fsmc_dsl::is_environment_file) {
            fsmc_dsl::load_environment_file(path).map(|l| (l.environment.summary(), l.warnings))
        } else if is(fsmc_dsl::is_rule_base_file) {
            fsmc_dsl::load_rule_base_file(path).map(|l| {
                let summary = crate::fuzzy::rule_base_file_summary(&name, &l.rule_bases);
                (summary, l.warnings)
            })
        } else if is(fsmc_dsl::is_plant_file) {
            fsmc_dsl::load_plant_file(path).map(|l| (plant_summary(&name, &l.plant), l.warnings))
        } else {
            fsmc_dsl::load_file(path).map(|loaded| {
                // Valid means it compiles too: a spec whose numbers overflow
                // when folded is refused here rather than by `gen` or `sim`.
                lowering = fsmc_codegen::lower(&loaded.model).err();
                (summary(&loaded.model), loaded.warnings)
            })
        };
        code = code.max(report(checked, args.quiet));
        if let Some(e) = lowering {
            eprintln!("error: {}: {e}", path.display());
            code = code.max(1);
        }
    }
    ExitCode::from(code)
}

/// Prints a checked file's summary (unless `quiet`) and its warnings, or
/// its diagnostics; returns the exit code they ask for (1 invalid, 2 I/O).
fn report(checked: Result<(String, fsmc_dsl::Report), fsmc_dsl::Report>, quiet: bool) -> u8 {
    match checked {
        Ok((summary, warnings)) => {
            if !quiet {
                crate::out!("{summary}");
            }
            if !warnings.is_empty() {
                eprint!("{}", warnings.render(color()));
            }
            0
        }
        Err(report) => {
            eprint!("{}", report.render(color()));
            if report.is_io() {
                2
            } else {
                1
            }
        }
    }
}

pub fn run_fmt(args: FmtArgs) -> ExitCode {
    let text = match fsmc_dsl::format_file(&args.spec) {
        Ok(t) => t,
        Err(report) => {
            eprint!("{}", report.render(color()));
            return ExitCode::from(if report.is_io() { 2 } else { 1 });
        }
    };
    if args.check {
        let same = std::fs::read_to_string(&args.spec).is_ok_and(|old| old == text);
        return ExitCode::from(if same { 0 } else { 1 });
    }
    if args.write {
        if let Err(e) = std::fs::write(&args.spec, text) {
            eprintln!("error: cannot write `{}`: {e}", args.spec.display());
            return ExitCode::from(2);
        }
        return ExitCode::SUCCESS;
    }
    crate::out!("{text}");
    ExitCode::SUCCESS
}

/// A plant file: its envelope and the input gain of each channel at the envelope's ends.
pub fn plant_summary(path: &str, p: &Plant) -> String {
    use std::fmt::Write;
    let (va0, va1) = (p.envelope.airspeed.min, p.envelope.airspeed.max);
    let mut s = String::new();
    let _ = writeln!(s, "{path}: plant {} ✓", p.name);
    let _ = writeln!(
        s,
        "  m = {} kg, airspeed {va0} … {va1} m/s, alpha {:.1} … {:.1} deg",
        p.mass,
        p.envelope.alpha.min.to_degrees(),
        p.envelope.alpha.max.to_degrees()
    );
    for ch in Channel::ALL {
        let (g0, g1) = (p.input_gain(ch, va0), p.input_gain(ch, va1));
        let unit = if ch.is_position() { "1/kg" } else { "1/s²" };
        let sign = if g0 > 0.0 { "k > 0" } else { "k < 0" };
        let _ = writeln!(
            s,
            "  {:<7}  g = {g0:+.4} … {g1:+.4} {unit} ⇒ {sign}",
            ch.name()
        );
    }
    s
}

fn law(l: &SwitchingLaw, ch: Channel) -> String {
    let rate = if ch.is_position() { "m/s" } else { "rad/s" };
    match l {
        SwitchingLaw::Sign => "sign".to_string(),
        SwitchingLaw::Sat { width } => format!("sat(width {width} {rate})"),
        SwitchingLaw::Tanh { eps } => format!("tanh(eps {eps} {rate})"),
        SwitchingLaw::Fuzzy {
            rule_base,
            scale,
            rate: None,
        } => {
            format!("fuzzy({}, scale {scale} {rate})", rule_base.name)
        }
        SwitchingLaw::Fuzzy {
            rule_base,
            scale,
            rate: Some(r),
        } => {
            let accel = if ch.is_position() { "m/s2" } else { "rad/s2" };
            format!(
                "fuzzy({}, scale {scale} {rate}, rate_scale {} {accel}, rate_filter {} rad/s)",
                rule_base.name, r.scale, r.filter
            )
        }
    }
}

/// One screen per spec: plant, options, and per channel its law, slope,
/// gain and the reachability sign rule g·k > 0 at the envelope's ends.
pub fn summary(m: &Model) -> String {
    use std::fmt::Write;
    let p = &m.plant;
    let (va0, va1) = (p.envelope.airspeed.min, p.envelope.airspeed.max);
    let mut s = String::new();
    let _ = writeln!(s, "{}: controller {} ✓", m.source.path, m.name);
    let _ = writeln!(
        s,
        "  plant {}: m = {} kg, airspeed {va0} … {va1} m/s, alpha {:.1} … {:.1} deg",
        p.name,
        p.mass,
        p.envelope.alpha.min.to_degrees(),
        p.envelope.alpha.max.to_degrees()
    );
    let _ = writeln!(s, "  options: {}", fsmc_dsl::describe::options(&m.options));
    let l = &m.limits;
    let _ = writeln!(
        s,
        "  limits: thrust {} … {} N, aileron ±{}, elevator ±{}, rudder ±{} rad",
        num(l.thrust.min),
        num(l.thrust.max),
        num(l.aileron.max),
        num(l.elevator.max),
        num(l.rudder.max)
    );
    let r = &m.rate_limits;
    if r.any() {
        let parts: Vec<String> = [
            ("thrust", r.thrust, "N/s"),
            ("aileron", r.aileron, "rad/s"),
            ("elevator", r.elevator, "rad/s"),
            ("rudder", r.rudder, "rad/s"),
        ]
        .iter()
        .filter_map(|(n, v, u)| v.map(|v| format!("{n} {} {u}", num(v))))
        .collect();
        let _ = writeln!(s, "  rate limits: {}", parts.join(", "));
    }
    let _ = writeln!(s, "  channel  law                              slope  reachability (g at {va0} … {va1} m/s) and gain");
    for ch in Channel::ALL {
        let surf = m.surface(ch);
        let (g0, g1) = (p.input_gain(ch, va0), p.input_gain(ch, va1));
        let (unit, gain_unit) = if ch.is_position() {
            ("1/kg", "N")
        } else {
            ("1/s²", "rad")
        };
        let sign = if g0 > 0.0 { "k > 0" } else { "k < 0" };
        let ok = if g0 * surf.gain > 0.0 && g1 * surf.gain > 0.0 {
            "✓"
        } else {
            "✗"
        };
        let _ = writeln!(
            s,
            "  {:<7}  {:<31}  {:<5}  g = {g0:+.4} … {g1:+.4} {unit} ⇒ {sign}  {ok} k = {} {gain_unit}",
            ch.name(),
            law(&surf.law, ch),
            surf.slope,
            surf.gain
        );
        let unit = if ch.is_position() { "m/s" } else { "rad/s" };
        if let Some(i) = surf.integral {
            let _ = writeln!(
                s,
                "           integral c_i = {} 1/s², |c_i ∫e| ≤ {} {unit}",
                num(i.gain),
                num(i.limit)
            );
        }
        if let Some(w) = surf.input_filter {
            let _ = writeln!(s, "           input filter ω = {} rad/s", num(w));
        }
    }
    let _ = writeln!(
        s,
        "  source: {} (sha256 {})",
        m.source.files.join(", "),
        &m.source.hash[..16]
    );
    s
}

/// A limit as written in the summary: 6 significant digits (limits written in
/// degrees would otherwise print with 16).
fn num(v: f64) -> String {
    fsmc_sim::fmt::num_sig(v, 6)
}
