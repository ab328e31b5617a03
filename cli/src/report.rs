//! What `fsmc sim` and `fsmc compare` print and write: the side-by-side
//! metrics table, the JSON object (keys documented in the README and kept
//! stable), the 100 Hz trace CSV and the plots.
use std::{fmt::Write as _, path::Path};

use fsmc_runtime::Actuator;
use fsmc_sim::{
    metrics::{tip, Metrics},
    scenario::PlantKind,
};
use serde_json::{json, Value};

use fsmc_sim::fmt::num as num_sig;

use crate::{plot, sim::Run};

pub(crate) fn plant_name(p: PlantKind) -> &'static str {
    match p {
        PlantKind::Full => "full",
        PlantKind::Design => "design",
    }
}

/// One line saying whether the flight is good, and if not why.
pub fn verdict(run: &Run) -> String {
    let f = &run.flight;
    if let Some(d) = &f.diverged {
        return format!(
            "{} at t = {:.3} s: {}",
            d.reason.verdict(),
            d.time,
            d.reason
        );
    }
    if let Some((t, what)) = f.defects.first_limit_violation {
        return format!(
            "{} command(s) beyond a limit, first at t = {t:.3} s ({what})",
            f.defects.limit_violations
        );
    }
    if let Some(t) = f.defects.first_non_finite {
        return format!("non-finite command at t = {t:.3} s");
    }
    if run.held_steps > 0 {
        let first = f
            .samples
            .iter()
            .find(|s| s.command.held)
            .map_or(0.0, |s| s.t);
        return format!(
            "the controller held its command on {} step(s), first at t = {first:.3} s \
             (input non-finite or beyond its bounds)",
            run.held_steps
        );
    }
    let window = if f.step.is_some() {
        " once settled"
    } else {
        ""
    };
    match run.tracking_rms() {
        None => format!(
            "not tracked: the step never settled (2 %; RMS e_tr {} m)",
            num_sig(run.metrics.rms)
        ),
        Some(rms) if rms <= run.max_rms => format!(
            "tracked: RMS e_tr{window} {} m ≤ {} m",
            num_sig(rms),
            num_sig(run.max_rms)
        ),
        Some(rms) => format!(
            "not tracked: RMS e_tr{window} {} m > {} m (--max-rms)",
            num_sig(rms),
            num_sig(run.max_rms)
        ),
    }
}

/// The one-word status of the table: tracked, NOT TRACKED, DIVERGED,
/// CRASHED, STALLED, DEFECT.
pub fn status(run: &Run) -> &'static str {
    if let Some(d) = &run.flight.diverged {
        match d.reason {
            fsmc_sim::scenario::Stop::Crashed { .. } => "CRASHED",
            fsmc_sim::scenario::Stop::Stalled { .. } => "STALLED",
            _ => "DIVERGED",
        }
    } else if !run.flew_clean() {
        "DEFECT"
    } else if run.tracked() {
        "tracked"
    } else {
        "NOT TRACKED"
    }
}

fn settling(m: &Metrics) -> Value {
    match (m.has_step, m.settling_time) {
        (false, _) => Value::Null,
        (true, Some(t)) => json!(t),
        (true, None) => json!("not settled"),
    }
}

/// The JSON object of one run. With `first` (compare), `tip_of_first_percent`
/// is eq. 5.6 with this run as the baseline: how much the first spec's MSTE
/// improves on this run's (the thesis's TIP of FSMC over SMC).
pub fn run_json(run: &Run, first: Option<&Run>) -> Value {
    let m = &run.metrics;
    let f = &run.flight;
    let mut actuators = serde_json::Map::new();
    for (act, a) in Actuator::ALL.iter().zip(&m.actuators) {
        actuators.insert(
            act.name().into(),
            json!({
                "chattering_index": a.chattering_index,
                "sign_changes_per_s": a.sign_changes_per_s,
                "saturation_fraction": a.saturation_fraction,
                "rms": a.rms,
                "peak_abs": a.max_abs,
                "limit_abs": a.limit_abs,
            }),
        );
    }
    json!({
        "spec": run.spec.display().to_string(),
        "controller": run.model.name,
        "scenario": f.scenario,
        "plant": run.external_plant.as_deref().unwrap_or(plant_name(f.plant)),
        "duration_s": f.duration,
        "flown_s": m.flown,
        "samples": m.samples,
        "completed": m.completed,
        "ok": run.ok(),
        "tracked": run.tracked(),
        "max_rms_m": run.max_rms,
        "verdict": verdict(run),
        "mste_m2": m.mste,
        "rms_m": m.rms,
        "max_e_tr_m": m.max_e_tr,
        "tip_of_first_percent": first.map(|f| tip(m.mste, f.metrics.mste)),
        "settling_time_s": settling(m),
        "steady_state_error_m": m.steady_state_error,
        "limit_violations": m.limit_violations,
        "non_finite": m.non_finite,
        "held_steps": run.held_steps,
        "actuators": Value::Object(actuators),
    })
}

/// `{"runs": [...]}`, each with the first run's TIP over it.
pub fn compare_json(runs: &[Run]) -> Value {
    let first = runs.first();
    json!({
        "runs": runs.iter().map(|r| run_json(r, first)).collect::<Vec<_>>(),
    })
}

fn num(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "—".into()
    }
}

/// The side-by-side table (thesis §5.4–5.6), one column per run (owned or
/// borrowed runs alike).
pub fn table<R: std::borrow::Borrow<Run>>(runs: &[R]) -> String {
    let runs: Vec<&Run> = runs.iter().map(|r| r.borrow()).collect();
    let mut out = String::new();
    let Some(&first) = runs.first() else {
        return out;
    };
    let f = &first.flight;
    let _ = writeln!(
        out,
        "scenario {} on the {} plant, {:.1} s at {:.0} Hz{}",
        f.scenario,
        first
            .external_plant
            .as_deref()
            .unwrap_or(plant_name(f.plant)),
        f.duration,
        1.0 / f.dt,
        if runs.iter().any(|r| r.flight.samples.len() > 1) {
            ""
        } else {
            " (no samples)"
        }
    );
    let width = runs
        .iter()
        .map(|r| r.label().len())
        .max()
        .unwrap_or(0)
        .max(12)
        + 2;
    let mut row = |name: &str, cells: Vec<String>| {
        let _ = write!(out, "{name:<34}");
        for c in cells {
            let _ = write!(out, "{c:>width$}");
        }
        out.push('\n');
    };
    let each = |g: &dyn Fn(&Run) -> String| runs.iter().copied().map(g).collect::<Vec<_>>();
    row("", each(&|r| r.label()));
    row("status", each(&|r| status(r).into()));
    row("flown [s]", each(&|r| num(r.metrics.flown, 2)));
    row("RMS e_tr [m]", each(&|r| num(r.metrics.rms, 4)));
    row("MSTE [m²]", each(&|r| num(r.metrics.mste, 5)));
    row(
        &format!("TIP of {} [%]", first.label()),
        each(&|r| num(tip(r.metrics.mste, first.metrics.mste), 1)),
    );
    row("max e_tr [m]", each(&|r| num(r.metrics.max_e_tr, 3)));
    if first.metrics.has_step {
        row(
            "settling time (2 %) [s]",
            each(&|r| {
                r.metrics
                    .settling_time
                    .map_or("not settled".into(), |t| num(t, 3))
            }),
        );
    }
    row(
        "steady-state error [m]",
        each(&|r| num(r.metrics.steady_state_error, 4)),
    );
    for (i, act) in Actuator::ALL.iter().enumerate() {
        let (name, unit) = (act.name(), act.unit());
        row(
            &format!("{name}: chattering index [1/s]"),
            each(&|r| num(r.metrics.actuators[i].chattering_index, 4)),
        );
        row(
            &format!("{name}: sign changes [1/s]"),
            each(&|r| num(r.metrics.actuators[i].sign_changes_per_s, 1)),
        );
        row(
            &format!("{name}: saturated [%]"),
            each(&|r| num(100.0 * r.metrics.actuators[i].saturation_fraction, 2)),
        );
        row(
            &format!("{name}: RMS [{unit}]"),
            each(&|r| num(r.metrics.actuators[i].rms, 3)),
        );
        row(
            &format!("{name}: peak / limit [{unit}]"),
            each(&|r| {
                let a = &r.metrics.actuators[i];
                format!("{} / {}", num(a.max_abs, 2), num(a.limit_abs, 2))
            }),
        );
    }
    row(
        "limit violations",
        each(&|r| r.metrics.limit_violations.to_string()),
    );
    row(
        "held (bad input) steps",
        each(&|r| r.held_steps.to_string()),
    );
    out
}

/// Header of the trace CSV.
pub const TRACE_HEADER: &str = "t,pn,pe,pd,u,v,w,phi,theta,psi,p,q,r,Va,alpha,beta,\
ref_n,ref_e,ref_d,ref_vn,ref_ve,ref_vd,phi_d,theta_d,psi_d,\
thrust,delta_a,delta_e,delta_r,delta_t,s_x,s_y,s_z,s_roll,s_pitch,s_yaw,e_tr,held";

/// The 100 Hz trace as CSV text.
pub fn trace_csv(run: &Run) -> String {
    let mut out = String::with_capacity(run.flight.samples.len() / 10 * 400);
    out.push_str(TRACE_HEADER);
    out.push('\n');
    for s in run.flight.trace_100hz() {
        let st = &s.state;
        let r = &s.reference;
        let c = &s.command;
        let e = fsmc_sim::metrics::e_tr(&[s.x[0], s.x[1], s.x[2]], &r.position);
        let air = [st.va, st.alpha, st.beta];
        let actuators = [c.thrust, c.delta_a, c.delta_e, c.delta_r, c.delta_t];
        let values =
            s.x.iter()
                .chain(&air)
                .chain(&r.position)
                .chain(&r.velocity)
                .chain(&c.attitude_reference)
                .chain(&actuators)
                .chain(&c.surfaces)
                .chain(std::iter::once(&e));
        let _ = write!(out, "{}", s.t);
        for v in values {
            let _ = write!(out, ",{v}");
        }
        let _ = writeln!(out, ",{}", u8::from(c.held));
    }
    out
}

/// Writes trace.csv, metrics.json and the figures of one run into `dir`.
pub fn write_run(dir: &Path, run: &Run) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::write(dir.join("trace.csv"), trace_csv(run))?;
    std::fs::write(
        dir.join("metrics.json"),
        serde_json::to_string_pretty(&run_json(run, None))? + "\n",
    )?;
    plot::flight::write(dir, &[run], &[run.label()])
}

/// Writes the figures of every run overlaid into `dir` (`compare --out`).
pub fn write_overlay(
    dir: &Path,
    runs: &[Run],
    labels: &[String],
) -> Result<(), Box<dyn std::error::Error>> {
    let runs: Vec<&Run> = runs.iter().collect();
    plot::flight::write(dir, &runs, labels)
}

/// The environment of a flight, for titles.
pub fn environment(run: &Run) -> String {
    run.environment.clone()
}
