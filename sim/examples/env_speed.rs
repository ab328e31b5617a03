//! Flights per second and memory of the streaming flight loop (`fly_in`, no
//! samples kept) on tnl and helix-wide with a shipped spec through the
//! interpreter, in the ideal and a realistic environment, on one thread.
//!
//! ```text
//! cargo run --release -p fsmc-sim --example env_speed [-- SPEC.fsmc [FLIGHTS]]
//! ```
//!
//! Prints flights/s, simulated-seconds per wall-second, the outcome counts,
//! and the process's peak resident memory (VmHWM, Linux) before and after.
use std::time::Instant;

use fsmc_codegen::Interpreted;
use fsmc_runtime::Limits;
use fsmc_sim::env::*;
use fsmc_sim::scenario::{PlantKind, Scenario};
use fsmc_sim::Aircraft;

fn peak_rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The issue's "realistic" environment (docs/environment.md).
fn realistic() -> Environment {
    Environment::realistic()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let spec = args.next().unwrap_or_else(|| {
        format!(
            "{}/../specs/aerosonde_fsmc.fsmc",
            env!("CARGO_MANIFEST_DIR")
        )
    });
    let flights: u64 = match args.next().map(|s| s.parse()) {
        None => 20,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("FLIGHTS must be a positive integer");
            std::process::exit(2);
        }
    };
    let model = match fsmc_dsl::load_file(std::path::Path::new(&spec)) {
        Ok(l) => l.model,
        Err(e) => {
            eprint!("{}", e.render(false));
            std::process::exit(1);
        }
    };
    let mut c = match Interpreted::new(&model) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{spec}: {e}");
            std::process::exit(1);
        }
    };
    let a = Aircraft::aerosonde();
    let lim = Limits::thesis();
    println!("spec {spec}, {flights} flights per cell, one thread");
    println!("peak RSS at start: {:?} kB", peak_rss_kb());
    for (env_name, env) in [("ideal", Environment::ideal()), ("realistic", realistic())] {
        for sc in [
            Scenario::tnl(a, PlantKind::Full),
            Scenario::helix_wide(a).expect("helix-wide trims"),
        ] {
            let started = Instant::now();
            let (mut simulated, mut counts) = (0.0, [0usize; 4]);
            let mut tracked = 0;
            for i in 0..flights {
                let d = Draw::new(&env, &a, &sc, 1, i);
                let s = match fly_in(&mut c, &sc, &lim, &env, &d, None) {
                    Ok(s) => s,
                    Err(e) => {
                        eprintln!("{e}");
                        std::process::exit(1);
                    }
                };
                simulated += s.metrics.metrics.flown;
                tracked += s.tracked as usize;
                if let Some(why) = &s.wing_alone {
                    println!("  draw {i} infeasible on the wing alone: {}", why.reason);
                }
                counts[match s.outcome {
                    Outcome::Completed => 0,
                    Outcome::Crashed { .. } => 1,
                    Outcome::Diverged { .. } => 2,
                    Outcome::Stalled { .. } => 3,
                }] += 1;
            }
            let wall = started.elapsed().as_secs_f64();
            println!(
                "{env_name:9} {:10}: {:6.2} flights/s, {:6.0} simulated s per s; \
                 tracked {tracked}, completed {}, crashed {}, diverged {}, stalled {}",
                sc.name,
                flights as f64 / wall,
                simulated / wall,
                counts[0],
                counts[1],
                counts[2],
                counts[3],
            );
        }
    }
    // The loop's own cost: a controller that holds the trim (and costs nothing).
    let trim = fsmc_sim::FullPlant::new(a).trim(20.0).expect("trims");
    let mut hold = fsmc_runtime::HoldCommand(fsmc_runtime::Command {
        thrust: trim.thrust,
        delta_e: trim.delta_e,
        delta_t: trim.delta_t,
        ..Default::default()
    });
    let sc = {
        let mut s = Scenario::helix_wide(a).expect("helix-wide trims");
        s.duration = 20.0;
        s
    };
    let mut no_ground = realistic();
    no_ground.ground = None;
    no_ground.feasibility = None;
    for (env_name, env) in [("ideal", Environment::ideal()), ("realistic", no_ground)] {
        let started = Instant::now();
        let mut simulated = 0.0;
        for i in 0..flights {
            let d = Draw::new(&env, &a, &sc, 1, i);
            simulated += fly_in(&mut hold, &sc, &lim, &env, &d, None)
                .map(|s| s.metrics.metrics.flown)
                .unwrap_or(0.0);
        }
        let wall = started.elapsed().as_secs_f64();
        println!(
            "{env_name:9} trim hold, 20 s straight: {:6.0} simulated s per s ({:.2} µs per plant step)",
            simulated / wall,
            1e3 / (simulated / wall)
        );
    }
    println!("peak RSS at end: {:?} kB", peak_rss_kb());
}
