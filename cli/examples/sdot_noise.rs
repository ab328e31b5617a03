//! The noise of the ṡ estimate of two-input rule bases (docs/fuzzy.md,
//! "Driving a surface"), per surface, in an environment's draws.
//!
//! ```sh
//! cargo run --profile test -p fsmc --example sdot_noise -- \
//!     specs/aerosonde_fsmc_pd.fsmc specs/env/realistic.fsmc helix-wide 20 15
//! ```
//!
//! Arguments: spec, environment, scenario, number of draws (0..N, seed 1),
//! and the start of the steady part [s]. Every draw is flown twice: in the
//! environment as written, and with its `sensors` block removed (noise-free
//! measurements; the aircraft, wind and turbulence of the draw are the same,
//! each comes from its own random stream). From each flight's surface values
//! at the controller's steps the estimate is rebuilt exactly as the
//! controller computes it, `d = (s − s_last)/dt`, `ṡ_f1 = d + (ṡ_f0 − d)
//! exp(−ω dt)`, with each surface's `rate_filter` (the default 40 rad/s for
//! one-input surfaces). Printed per surface, over the steady part: the
//! standard deviation of ṡ_f with and without sensor noise, the RMS of their
//! difference (the same controller steps), and that RMS over the surface's
//! `rate_scale` (the fraction of the ṡ universe's half-width the noise
//! spans); and, over the whole noisy flight, the share of controller steps
//! with |ṡ_f| beyond a third of `rate_scale` (one term of seven: where the
//! second input moves the output off the ṡ = 0 column by a term or more).
//! Medians over the draws; only flights that complete count.
use fsmc::sim::{fly_spec, FlightOptions, PlantArg};
use fsmc_dsl::model::{FuzzyRate, SwitchingLaw};
use std::path::{Path, PathBuf};

const NAMES: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];

/// (t, s[6]) at each controller step: the samples where the held surface
/// values change (the plant runs at 1 kHz, the controller slower).
fn controller_steps(samples: &[fsmc_sim::scenario::Sample]) -> Vec<(f64, [f64; 6])> {
    let mut out: Vec<(f64, [f64; 6])> = Vec::new();
    for s in samples {
        let v = s.command.surfaces;
        match out.last() {
            Some((_, last)) if *last == v => {}
            _ => out.push((s.t, v)),
        }
    }
    out
}

/// ṡ_f per step and surface, as the controller computes it.
fn estimate(steps: &[(f64, [f64; 6])], omega: &[f64; 6]) -> Vec<[f64; 6]> {
    let mut f = [0.0; 6];
    let mut out = Vec::with_capacity(steps.len());
    for (k, (t, s)) in steps.iter().enumerate() {
        if k > 0 {
            let (t0, s0) = steps[k - 1];
            let dt = t - t0;
            for c in 0..6 {
                let d = (s[c] - s0[c]) / dt;
                f[c] = d + (f[c] - d) * (-omega[c] * dt).exp();
            }
        }
        out.push(f);
    }
    out
}

fn std(v: &[f64]) -> f64 {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[v.len() / 2]
}

/// The environment without its `sensors { … }` block.
fn without_sensors(env: &Path) -> PathBuf {
    let text = std::fs::read_to_string(env).expect("environment file");
    let start = text.find("sensors {").expect("a sensors block");
    let end = start + text[start..].find('}').expect("its end") + 1;
    let out = std::env::temp_dir().join(format!("sdot-noise-{}.fsmc", std::process::id()));
    std::fs::write(&out, format!("{}{}", &text[..start], &text[end..])).unwrap();
    out
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let [spec, env, scenario, draws, t0] = a.as_slice() else {
        eprintln!("usage: sdot_noise SPEC ENV SCENARIO DRAWS T_STEADY");
        std::process::exit(2);
    };
    let (spec, env) = (PathBuf::from(spec), PathBuf::from(env));
    let draws: u64 = draws.parse().expect("draws");
    let t0: f64 = t0.parse().expect("t_steady");
    let model = fsmc_dsl::load_file(&spec).expect("a valid spec").model;
    let rate: Vec<Option<FuzzyRate>> = model
        .surfaces
        .iter()
        .map(|s| match s.law {
            SwitchingLaw::Fuzzy { rate, .. } => rate,
            _ => None,
        })
        .collect();
    let omega: [f64; 6] =
        std::array::from_fn(|c| rate[c].map_or(FuzzyRate::DEFAULT_FILTER, |r| r.filter));
    let clean_env = without_sensors(&env);
    let mut noisy_std = vec![Vec::new(); 6];
    let mut clean_std = vec![Vec::new(); 6];
    let mut diff_rms = vec![Vec::new(); 6];
    let mut beyond = vec![Vec::new(); 6];
    for draw in 0..draws {
        let fly = |e: &Path| {
            let o = FlightOptions {
                env: Some(e.to_path_buf()),
                draw: Some(draw),
                seed: 1,
                ..FlightOptions::new(scenario, PlantArg::Full)
            };
            fly_spec(&spec, &o).ok().filter(|r| r.flight.completed())
        };
        let (Some(noisy), Some(clean)) = (fly(&env), fly(&clean_env)) else {
            eprintln!("draw {draw}: not completed, left out");
            continue;
        };
        let (sn, sc) = (
            controller_steps(&noisy.flight.samples),
            controller_steps(&clean.flight.samples),
        );
        let (fn_, fc) = (estimate(&sn, &omega), estimate(&sc, &omega));
        for c in 0..6 {
            let n: Vec<f64> = sn
                .iter()
                .zip(&fn_)
                .filter(|((t, _), _)| *t >= t0)
                .map(|(_, f)| f[c])
                .collect();
            let k: Vec<f64> = sc
                .iter()
                .zip(&fc)
                .filter(|((t, _), _)| *t >= t0)
                .map(|(_, f)| f[c])
                .collect();
            let len = n.len().min(k.len());
            let d2 = (0..len).map(|i| (n[i] - k[i]).powi(2)).sum::<f64>() / len as f64;
            if let Some(r) = rate[c] {
                let far = fn_.iter().filter(|f| f[c].abs() >= r.scale / 3.0).count();
                beyond[c].push(far as f64 / fn_.len() as f64);
            }
            noisy_std[c].push(std(&n));
            clean_std[c].push(std(&k));
            diff_rms[c].push(d2.sqrt());
        }
    }
    let _ = std::fs::remove_file(&clean_env);
    println!(
        "{} in {} ({scenario}, draws 0..{draws}, seed 1, t >= {t0} s; medians over {} completed pairs)",
        spec.display(),
        env.display(),
        diff_rms[0].len()
    );
    println!("surface  rate_filter  std ṡ_f noisy  std ṡ_f noise-free  RMS(noisy − noise-free)  / rate_scale  |ṡ_f| ≥ rate_scale/3");
    for c in 0..6 {
        let unit = if c < 3 { "m/s²" } else { "rad/s²" };
        let ratio = rate[c].map_or("—".to_string(), |r| {
            format!(
                "{:.3}        {:.1} %",
                median(diff_rms[c].clone()) / r.scale,
                100.0 * median(beyond[c].clone())
            )
        });
        println!(
            "{:<8} {:>6.1} rad/s  {:>10.4} {unit}  {:>10.4} {unit}  {:>12.4} {unit}  {ratio}",
            NAMES[c],
            omega[c],
            median(noisy_std[c].clone()),
            median(clean_std[c].clone()),
            median(diff_rms[c].clone()),
        );
    }
}
