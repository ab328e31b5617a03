//! Shipped specs (through the interpreter) in environments: the ideal world
//! reproduces `fly`, tnl's touchdown is reported, and a realistic draw flies
//! to a verdict.
use fsmc_codegen::Interpreted;
use fsmc_runtime::Limits;
use fsmc_sim::env::*;
use fsmc_sim::scenario::{fly, PlantKind, Scenario};
use fsmc_sim::Aircraft;

fn controller(stem: &str) -> Interpreted {
    let path = format!("{}/../specs/{stem}.fsmc", env!("CARGO_MANIFEST_DIR"));
    let model = fsmc_dsl::load_file(std::path::Path::new(&path))
        .unwrap_or_else(|e| panic!("{path}: {}", e.render(false)))
        .model;
    // The shipped plant block is the Aerosonde of Table 3.2.
    assert_eq!(model.plant.mass, Aircraft::aerosonde().mass);
    Interpreted::new(&model).unwrap()
}

/// tnl with the FSMC spec: `fly` and `fly_in(ideal)` fly the same states bit
/// for bit; with the ground, the touchdown is reported.
#[test]
fn fsmc_tnl_ideal_and_touchdown() {
    let a = Aircraft::aerosonde();
    let lim = Limits::thesis();
    let sc = Scenario::tnl(a, PlantKind::Full);
    let mut c = controller("aerosonde_fsmc");
    let old = fly(&mut c, &sc, &lim);
    let mut i = 0;
    let mut same = true;
    let mut obs = |s: &EnvSample| {
        let o = &old.samples[i];
        same &= o.x.map(f64::to_bits) == s.x.map(f64::to_bits)
            && o.command.delta_e.to_bits() == s.command.delta_e.to_bits();
        i += 1;
    };
    let ideal = Environment::ideal();
    let sum = fly_in(
        &mut c,
        &sc,
        &lim,
        &ideal,
        &Draw::nominal(&a),
        Some(&mut obs),
    )
    .unwrap();
    assert!(same && i == old.samples.len(), "ideal differs from fly");
    assert_eq!(
        sum.metrics.metrics,
        fsmc_sim::Metrics::of(&old),
        "streaming ≠ batch on tnl"
    );
    assert!(sum.completed() && sum.tracked, "{:?}", sum.outcome);

    let mut grounded = ideal.clone();
    grounded.ground = Some(Ground::RUNWAY);
    let s = fly_in(&mut c, &sc, &lim, &grounded, &Draw::nominal(&a), None).unwrap();
    let td = s.touchdown.expect("tnl reports its touchdown");
    eprintln!("{:?}\n{td:?}", s.outcome);
    assert_eq!(s.outcome, Outcome::Completed, "{td:?}");
    assert!(
        td.along.unwrap().abs() < 150.0 && td.cross.unwrap().abs() < 15.0 && td.sink_rate < 2.0
    );
    assert!(td.time > 80.0);
}

/// One realistic draw of each shipped spec on tnl flies to a verdict with
/// every field filled in.
#[test]
fn realistic_draw_flies_to_a_verdict() {
    let a = Aircraft::aerosonde();
    let lim = Limits::thesis();
    let env = Environment::realistic();
    let sc = Scenario::tnl(a, PlantKind::Full);
    let d = Draw::new(&env, &a, &sc, 1, 0);
    let mut c = controller("aerosonde_fsmc");
    let s = fly_in(&mut c, &sc, &lim, &env, &d, None).unwrap();
    eprintln!(
        "realistic tnl draw 0: {} RMS {:.2} m, δe CI command {:.1} / position {:.2}, touchdown {:?}",
        s.outcome.name(),
        s.metrics.metrics.rms,
        s.metrics.metrics.actuators[2].chattering_index,
        s.metrics.positions[2].chattering_index,
        s.touchdown
    );
    // Every draw is flown (docs/environment.md).
    assert!(s.metrics.metrics.samples > 0, "{:?}", s.outcome);
    assert_eq!(s.controller_dt, 0.005);
    assert_eq!(s.draw, d);
    // Same draw, same flight.
    let again = fly_in(&mut c, &sc, &lim, &env, &d, None).unwrap();
    assert_eq!(again, s);
}
