//! Environment files: the shipped ones load and mean what issue 8 says,
//! the README example is valid, `fsmc fmt` keeps their meaning, and file
//! kinds do not mix.
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use fsmc_dsl::environment::*;
use fsmc_dsl::model::Interval;

fn env_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/env")
}

fn load(name: &str) -> Environment {
    let path = env_dir().join(name);
    let loaded = fsmc_dsl::load_environment_file(&path).unwrap_or_else(|r| panic!("{name}:\n{r}"));
    assert!(loaded.warnings.is_empty(), "{name}: {}", loaded.warnings);
    loaded.environment
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

fn sym(iv: Interval, half: f64) -> bool {
    close(iv.min, -half) && close(iv.max, half)
}

#[test]
fn ideal_is_todays_world() {
    let e = load("ideal.fsmc");
    assert_eq!(e.name, "ideal");
    assert!(e.is_ideal());
    assert_eq!(e.tracking.max_rms, 2.0);
    let mut want = Environment::ideal();
    want.source = e.source.clone();
    assert_eq!(e, want);
    assert_eq!(e.controller.steps_per_sample, 1);
    assert_eq!(e.controller.period(), 0.001);
    assert_eq!(e.ground, None);
}

/// Issue 8 item 2: sensors σ 0.5 m / 0.2 m/s / 0.5° / 1°/s / 0.2 m/s Va / 0.5° α,β.
fn assert_issue_sensors(e: &Environment) {
    let n = e.sensors.noise;
    assert!(close(n.position, 0.5));
    assert!(close(n.velocity, 0.2));
    assert!(close(n.attitude, 0.5 * PI / 180.0));
    assert!(close(n.rates, PI / 180.0));
    assert!(close(n.airspeed, 0.2));
    assert!(close(n.alpha_beta, 0.5 * PI / 180.0));
    assert_eq!(e.sensors.bias, PerSensor::default());
    assert_eq!(e.sensors.drift, PerSensor::default());
}

fn assert_issue_plant(e: &Environment) {
    assert!(sym(e.plant.aero, 0.2), "{:?}", e.plant.aero);
    assert!(sym(e.plant.mass, 0.1));
    assert!(sym(e.plant.inertia, 0.1));
    assert!(e.plant.additive.is_empty());
}

#[test]
fn realistic_holds_issue_8s_values() {
    let e = load("realistic.fsmc");
    assert_eq!(e.name, "realistic");
    assert!(!e.is_ideal());
    assert_eq!(e.tracking.max_rms, 2.0);
    assert_issue_plant(&e);
    assert_eq!(e.wind.steady, Interval::new(0.0, 3.0));
    assert_eq!(
        e.wind.direction,
        WindDirection::Headwind {
            half_width: 45.0 * PI / 180.0
        }
    );
    assert_eq!(e.wind.turbulence, Turbulence::Dryden(Dryden::LIGHT));
    assert_eq!(
        (
            Dryden::LIGHT.sigma_u,
            Dryden::LIGHT.sigma_v,
            Dryden::LIGHT.sigma_w
        ),
        (1.06, 1.06, 0.7)
    );
    assert_eq!(
        (Dryden::LIGHT.l_u, Dryden::LIGHT.l_v, Dryden::LIGHT.l_w),
        (200.0, 200.0, 50.0)
    );
    assert!(e.wind.gusts.is_empty());
    assert_issue_sensors(&e);
    let surface = SurfaceActuator {
        lag: 0.02,
        rate: Some(5.0),
        limit: None,
    };
    let a = e.actuators;
    assert_eq!(
        (a.aileron, a.elevator, a.rudder),
        (surface, surface, surface)
    );
    assert_eq!(
        a.thrust,
        ThrustActuator {
            lag: 0.1,
            rate: None
        }
    );
    assert_eq!(
        e.controller,
        ControllerTiming {
            rate_hz: 200.0,
            steps_per_sample: 5,
            delay_samples: 0
        }
    );
    assert_eq!(e.controller.period(), 0.005);
    assert_eq!(e.ground, Some(Ground { altitude: 0.0 }));
}

#[test]
fn severe_is_realistic_with_issue_8s_changes() {
    let e = load("severe.fsmc");
    let r = load("realistic.fsmc");
    assert_eq!(e.name, "severe");
    assert_issue_plant(&e);
    assert_issue_sensors(&e);
    assert_eq!(e.wind.steady, Interval::new(0.0, 5.0));
    assert_eq!(e.wind.direction, r.wind.direction);
    assert_eq!(e.wind.turbulence, Turbulence::Dryden(Dryden::MODERATE));
    assert_eq!(
        (
            Dryden::MODERATE.sigma_u,
            Dryden::MODERATE.sigma_v,
            Dryden::MODERATE.sigma_w
        ),
        (2.12, 2.12, 1.4)
    );
    let surface = SurfaceActuator {
        lag: 0.05,
        rate: Some(3.0),
        limit: None,
    };
    let a = e.actuators;
    assert_eq!(
        (a.aileron, a.elevator, a.rudder),
        (surface, surface, surface)
    );
    assert_eq!(a.thrust, r.actuators.thrust);
    assert_eq!(
        e.controller,
        ControllerTiming {
            rate_hz: 100.0,
            steps_per_sample: 10,
            delay_samples: 1
        }
    );
    assert_eq!(e.ground, r.ground);
    assert_eq!(e.tracking, r.tracking);
}

#[test]
fn every_form_is_read_in_si() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/ok_env_all_forms.fsmc");
    let e = fsmc_dsl::load_environment_file(&path).unwrap().environment;
    assert_eq!(e.tracking.max_rms, 1.5);
    assert!(sym(e.plant.aero, 0.2));
    assert!(sym(e.plant.mass, 0.1));
    assert!(e.plant.additive.is_empty());
    assert_eq!(e.wind.steady, Interval::new(2.0, 2.0));
    assert_eq!(
        e.wind.direction,
        WindDirection::From {
            azimuth: 270.0 * PI / 180.0
        }
    );
    let Turbulence::Dryden(d) = e.wind.turbulence else {
        panic!()
    };
    assert_eq!(d.preset, None);
    assert_eq!((d.sigma_w, d.l_u, d.l_w), (0.5, 300.0, 50.0));
    assert_eq!(
        e.wind.gusts,
        [
            Gust {
                start: 30.0,
                length: 2.0,
                amplitude: [0.0, 3.0, 0.0]
            },
            Gust {
                start: 60.0,
                length: 3.0,
                amplitude: [-2.0, 0.0, 1.0]
            },
        ]
    );
    let s = e.sensors;
    assert_eq!(
        (s.noise.position, s.noise.rates, s.noise.velocity),
        (0.5, 0.02, 0.0)
    );
    assert!(sym(s.bias.position, 1.0));
    assert!(
        close(s.bias.attitude.min, 0.2 * PI / 180.0) && s.bias.attitude.min == s.bias.attitude.max
    );
    assert_eq!(
        s.drift.position,
        Some(GaussMarkov {
            sigma: 2.0,
            tau: 60.0
        })
    );
    assert_eq!(s.drift.velocity, None);
    assert_eq!(s.drift.attitude, None);
    let a = e.actuators;
    assert!(close(a.aileron.lag, 0.03) && close(a.aileron.rate.unwrap(), 300.0 * PI / 180.0));
    // Per-surface groups override `surfaces` field by field.
    assert!(close(a.elevator.lag, 0.03));
    assert_eq!(a.elevator.rate, Some(2.0));
    assert!(close(a.elevator.limit.unwrap(), 20.0 * PI / 180.0));
    assert_eq!(a.rudder.lag, 0.0);
    assert_eq!(a.rudder.rate, a.aileron.rate);
    assert_eq!(
        a.thrust,
        ThrustActuator {
            lag: 0.1,
            rate: None
        }
    );
    assert_eq!(
        (e.controller.steps_per_sample, e.controller.delay_samples),
        (4, 1)
    );
    assert_eq!(e.ground, Some(Ground { altitude: -1.5 }));
}

#[test]
fn readme_example_is_valid() {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let section = &readme[readme.find("## Environment files").expect("section")..];
    let start = section.find("```\n").unwrap() + 4;
    let end = start + section[start..].find("```").unwrap();
    let e = fsmc_dsl::load_environment_str("README.md", &section[start..end])
        .unwrap_or_else(|r| panic!("{r}"))
        .environment;
    assert_eq!(e.name, "realistic");
    assert_eq!(e.wind.gusts.len(), 1);
}

#[test]
fn shipped_environments_are_canonical_and_format_keeps_their_meaning() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let mut files: Vec<PathBuf> = ["ideal.fsmc", "realistic.fsmc", "severe.fsmc"]
        .iter()
        .map(|n| env_dir().join(n))
        .collect();
    files.push(golden.join("ok_env_all_forms.fsmc"));
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let formatted = fsmc_dsl::format_file(&path).unwrap();
        if path.starts_with(env_dir()) {
            assert_eq!(
                formatted,
                text,
                "{} is not in canonical form",
                path.display()
            );
        }
        assert_eq!(fsmc_dsl::format_str("x", &formatted).unwrap(), formatted);
        let a = fsmc_dsl::load_environment_str("x", &text)
            .unwrap()
            .environment;
        let mut b = fsmc_dsl::load_environment_str("x", &formatted)
            .unwrap_or_else(|r| panic!("{r}\n{formatted}"))
            .environment;
        b.source = a.source.clone();
        assert_eq!(a, b, "{}", path.display());
    }
}

#[test]
fn file_kinds_do_not_mix() {
    let specs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let r = fsmc_dsl::load_environment_file(&specs.join("aerosonde_fsmc.fsmc")).unwrap_err();
    assert_eq!(r.codes(), ["E003"]);
    let r = fsmc_dsl::load_environment_file(&specs.join("aerosonde_plant.fsmc")).unwrap_err();
    assert_eq!(r.codes(), ["E003"]);
    let r = fsmc_dsl::load_file(&env_dir().join("realistic.fsmc")).unwrap_err();
    assert!(r.codes().contains(&"E003"), "{r}");
    let r = fsmc_dsl::load_plant_file(&env_dir().join("realistic.fsmc")).unwrap_err();
    assert_eq!(r.codes(), ["E003"]);
    let text = std::fs::read_to_string(env_dir().join("severe.fsmc")).unwrap();
    assert!(fsmc_dsl::is_environment_file(&text));
    assert!(!fsmc_dsl::is_plant_file(&text));
    let spec = std::fs::read_to_string(specs.join("aerosonde_fsmc.fsmc")).unwrap();
    assert!(!fsmc_dsl::is_environment_file(&spec));
    assert!(fsmc_dsl::load_environment_str("e", "").unwrap_err().codes() == ["E003"]);
    let r = fsmc_dsl::load_environment_file(&env_dir().join("missing.fsmc")).unwrap_err();
    assert!(r.is_io());
}

#[test]
fn source_hash_identifies_the_text() {
    let a = load("realistic.fsmc");
    let b = load("severe.fsmc");
    assert_eq!(a.source.hash.len(), 64);
    assert_ne!(a.source.hash, b.source.hash);
    let text = std::fs::read_to_string(env_dir().join("realistic.fsmc")).unwrap();
    let c = fsmc_dsl::load_environment_str("elsewhere.fsmc", &text)
        .unwrap()
        .environment;
    assert_eq!(c.source.hash, a.source.hash);
}

#[test]
fn summary_fits_one_screen() {
    for name in ["ideal.fsmc", "realistic.fsmc", "severe.fsmc"] {
        let s = load(name).summary();
        assert!(s.lines().count() <= 24, "{s}");
        assert!(s.contains("✓"));
    }
    let s = load("severe.fsmc").summary();
    assert!(s.contains("100 Hz (every 10 plant steps), delay 1"), "{s}");
    assert!(s.contains("Dryden moderate"), "{s}");
}

#[test]
fn controller_rates_divide_the_plant_rate_exactly() {
    let timing = |rate: &str| {
        fsmc_dsl::load_environment_str(
            "e",
            &format!("environment e {{ controller {{ rate {rate} }} }}"),
        )
        .map(|l| l.environment.controller)
        .map_err(|r| r.codes())
    };
    for (rate, steps) in [
        ("1000 Hz", 1),
        ("250", 4),
        ("8 Hz", 125),
        ("1000/3 Hz", 3),
        ("1 Hz", 1000),
    ] {
        let t = timing(rate).unwrap();
        assert_eq!(t.steps_per_sample, steps, "{rate}");
        assert_eq!(
            t.rate_hz * t.steps_per_sample as f64,
            PLANT_RATE_HZ,
            "{rate}"
        );
        assert_eq!(t.period(), steps as f64 / 1000.0);
    }
    for rate in [
        "300 Hz", "3 Hz", "0.5 Hz", "1001 Hz", "0 Hz", "-200 Hz", "1e300 Hz",
    ] {
        assert_eq!(timing(rate).unwrap_err(), ["E064"], "{rate}");
    }
    assert_eq!(timing("200 rad/s").unwrap_err(), ["E020"]);
}
