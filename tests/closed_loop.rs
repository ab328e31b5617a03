//! Closed-loop verification: every shipped spec flown (interpreted, exactly
//! as `fsmc sim` flies it) on its scenarios, with bounds that catch a
//! regression. Bounds are the targets where there is one, otherwise
//! about 1.3× the value measured when the gains were tuned (quoted beside
//! each bound). A lower number is fine; a higher one is a regression.
use fsmc::sim::{fly_spec, FlightOptions, PlantArg, Run};
use fsmc_tests::repo_root;

fn fly(spec: &str, scenario: &str, plant: PlantArg, disturbance: bool) -> Run {
    let options = FlightOptions {
        disturbance,
        ..FlightOptions::new(scenario, plant)
    };
    let path = repo_root().join("specs").join(format!("{spec}.fsmc"));
    match fly_spec(&path, &options) {
        Ok(run) => run,
        Err(_) => panic!("{spec} could not be flown on {scenario}"),
    }
}

/// A flight that completed with every command finite and within its limits.
fn assert_clean(run: &Run) {
    let what = format!("{} on {}", run.label(), run.flight.scenario);
    assert!(run.flight.completed(), "{what}: {:?}", run.flight.diverged);
    assert_eq!(run.metrics.limit_violations, 0, "{what}: limit violated");
    assert_eq!(run.metrics.non_finite, 0, "{what}: non-finite command");
    assert_eq!(run.held_steps, 0, "{what}: controller held its command");
    assert!(run.metrics.rms.is_finite(), "{what}: RMS not finite");
}

fn assert_rms_at_most(run: &Run, bound: f64) {
    assert!(
        run.metrics.rms <= bound,
        "{} on {}: RMS e_tr {:.4} m > {bound} m",
        run.label(),
        run.flight.scenario,
        run.metrics.rms
    );
}

/// Chattering index of every actuator of `smooth` at most 1/10 of `sign`'s.
fn assert_chatters_far_less(smooth: &Run, sign: &Run) {
    for (i, (a, b)) in smooth
        .metrics
        .actuators
        .iter()
        .zip(&sign.metrics.actuators)
        .enumerate()
    {
        assert!(
            a.chattering_index <= b.chattering_index / 10.0,
            "actuator {i}: {} CI {:.4} vs {} CI {:.4}",
            smooth.label(),
            a.chattering_index,
            sign.label(),
            b.chattering_index
        );
    }
}

// ---- lift-based specs on the full 6-DoF plant --------------------------------

#[test]
fn tnl_full_plant() {
    let fsmc = fly("aerosonde_fsmc", "tnl", PlantArg::Full, false);
    let smc = fly("aerosonde_smc", "tnl", PlantArg::Full, false);
    let tanh = fly("aerosonde_smc_tanh", "tnl", PlantArg::Full, false);
    for r in [&fsmc, &smc, &tanh] {
        assert_clean(r);
    }
    assert_rms_at_most(&fsmc, 0.5); // issue target; measured 0.446
    assert_rms_at_most(&tanh, 0.5); // measured 0.446
    assert_rms_at_most(&smc, 7.5); // measured 5.84: chattering through the thrust ≥ 0 clamp
    assert!(
        fsmc.metrics.mste < smc.metrics.mste,
        "FSMC must track better than sign-SMC"
    );
    assert_chatters_far_less(&fsmc, &smc);
    assert_chatters_far_less(&tanh, &smc);
}

#[test]
fn helix_wide_full_plant() {
    let fsmc = fly("aerosonde_fsmc", "helix-wide", PlantArg::Full, false);
    let smc = fly("aerosonde_smc", "helix-wide", PlantArg::Full, false);
    let tanh = fly("aerosonde_smc_tanh", "helix-wide", PlantArg::Full, false);
    for r in [&fsmc, &smc, &tanh] {
        assert_clean(r);
    }
    assert_rms_at_most(&fsmc, 0.08); // issue target 0.5; measured 0.055
    assert_rms_at_most(&tanh, 0.08); // measured 0.058
    assert_rms_at_most(&smc, 0.15); // measured 0.113
    assert_chatters_far_less(&fsmc, &smc);
}

#[test]
fn step_full_plant_with_and_without_disturbance() {
    for disturbance in [false, true] {
        let fsmc = fly("aerosonde_fsmc", "step", PlantArg::Full, disturbance);
        let smc = fly("aerosonde_smc", "step", PlantArg::Full, disturbance);
        assert_clean(&fsmc);
        assert_clean(&smc);
        let settle = fsmc
            .metrics
            .settling_time
            .expect("FSMC settles on the full-plant step");
        assert!(settle <= 10.0, "settling {settle} s (measured 6.7 / 7.7 s)");
        assert!(
            fsmc.metrics.steady_state_error <= 0.1,
            "{}",
            fsmc.metrics.steady_state_error
        );
        assert_chatters_far_less(&fsmc, &smc);
    }
}

// ---- the second airframe ----------------------------------------------------

/// The Ultra Stick 25e spec (tuned by `fsmc tune` from the Aerosonde's gains):
/// issue target ≤ 1 m on both full-plant scenarios, no limit violated.
#[test]
fn ultrastick_full_plant() {
    for (scenario, measured) in [("tnl", 0.0063), ("helix-wide", 0.0072)] {
        let run = fly("ultrastick_fsmc", scenario, PlantArg::Full, false);
        assert_clean(&run);
        assert_rms_at_most(&run, 1.0);
        // Regression bound: about 1.3x what the tuner left.
        assert_rms_at_most(&run, 1.3 * measured + 1e-3);
    }
}

// ---- thesis-architecture specs ----------------------------------------------

/// The design plant cannot hold θ > 69° nor yaw faster than 0.64 rad/s within
/// Table 4.2, so these flights track poorly by construction (README,
/// "Results"); the bounds guard that they stay flyable and do not get worse.
#[test]
fn thesis_specs_on_the_design_plant() {
    let cases = [
        ("helix", false, 800.0), // measured FSMC 624 m: yaw rate 1 rad/s needed, 0.64 possible
        ("step", false, 55.0),   // measured FSMC 40.5 m
        ("step", true, 55.0),    // measured FSMC 41.0 m
        ("tnl", false, 50.0),    // measured FSMC 37.1 m
    ];
    for (scenario, disturbance, bound) in cases {
        let fsmc = fly(
            "aerosonde_fsmc_thesis",
            scenario,
            PlantArg::Design,
            disturbance,
        );
        let smc = fly(
            "aerosonde_smc_thesis",
            scenario,
            PlantArg::Design,
            disturbance,
        );
        assert_clean(&fsmc);
        assert_clean(&smc);
        assert_rms_at_most(&fsmc, bound);
        assert_chatters_far_less(&fsmc, &smc);
    }
}

/// docs/model.md §3.3: the thesis's allocation treats lift as a disturbance and
/// cannot fly the full plant. The comparison in the README shows this; the
/// test keeps the claim true and the divergence detection working.
#[test]
fn thesis_allocation_diverges_on_the_full_plant() {
    let run = fly("aerosonde_fsmc_thesis", "tnl", PlantArg::Full, false);
    assert!(
        run.flight.diverged.is_some(),
        "expected divergence, RMS {}",
        run.metrics.rms
    );
    assert!(!run.ok());
}
