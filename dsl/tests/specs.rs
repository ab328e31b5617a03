//! The shipped specs load, pass every check, and mean what they say.
use std::path::Path;

use fsmc_dsl::model::*;
use fsmc_runtime::Channel;

fn load(name: &str) -> fsmc_dsl::Loaded {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../specs")
        .join(name);
    match fsmc_dsl::load_file(&path) {
        Ok(l) => l,
        Err(r) => panic!("{name} failed:\n{}", r.render(false)),
    }
}

/// Every shipped controller spec in `specs/` (files declaring a `controller`).
fn shipped_controller_specs() -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".fsmc") && !n.starts_with('.'))
        .filter(|n| {
            std::fs::read_to_string(dir.join(n))
                .unwrap()
                .lines()
                .any(|l| l.trim_start().starts_with("controller "))
        })
        .collect();
    names.sort();
    names
}

/// Every shipped controller spec checks without a warning left over (those a
/// spec keeps on purpose it allows by code), reads its plant file and hashes
/// both; and each `allow Wnnn` is needed: without it the checker reports
/// exactly that warning, so a checker that stopped warning fails here.
#[test]
fn shipped_specs_check_clean_and_every_allow_is_needed() {
    let names = shipped_controller_specs();
    assert!(names.len() >= 7, "{names:?}");
    let mut allows = 0;
    for name in &names {
        let l = load(name);
        assert_eq!(l.warnings.codes(), Vec::<&str>::new(), "{name}");
        assert_eq!(l.model.source.files.len(), 2, "{name}: spec and plant file");
        let hash = &l.model.source.hash;
        assert!(
            hash.len() == 64 && hash.bytes().all(|b| b.is_ascii_hexdigit()),
            "{name}: {hash}"
        );
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../specs")
            .join(name);
        let text = std::fs::read_to_string(&path).unwrap();
        for line in text
            .lines()
            .filter(|l| l.trim_start().starts_with("allow "))
        {
            let code = line.trim_start().trim_start_matches("allow ").trim();
            let without = text.replacen(line, "", 1);
            let l = fsmc_dsl::load_str(&path.to_string_lossy(), &without, &fsmc_dsl::FsLoader)
                .unwrap_or_else(|r| panic!("{name} without `{line}`:\n{}", r.render(false)));
            assert_eq!(
                l.warnings.codes(),
                [code],
                "{name} without `{}`",
                line.trim()
            );
            allows += 1;
        }
    }
    assert!(
        allows >= 3,
        "the FSMC specs allow W002: {allows} allows seen"
    );
}

#[test]
fn fsmc_spec_means_what_it_says() {
    let m = load("aerosonde_fsmc.fsmc").model;
    assert_eq!(m.name, "AerosondeFsmc");
    assert_eq!(m.plant.mass, 13.5);
    assert_eq!(m.plant.envelope.airspeed, Interval::new(12.0, 30.0));
    assert_eq!(
        m.plant.envelope.alpha.max,
        16.0 * std::f64::consts::PI / 180.0
    );
    // Down to −40 N: the propeller's drag at zero throttle brakes the glide.
    assert_eq!(m.limits.thrust, Interval::new(-40.0, 270.0));
    assert_eq!(
        m.rate_limits,
        RateLimits {
            thrust: None,
            aileron: Some(5.0),
            elevator: Some(5.0),
            rudder: Some(5.0)
        }
    );
    assert_eq!(m.options.flight_path, FlightPath::Air);
    assert_eq!(m.options.allocation_filter, Some(7.801));
    assert_eq!(m.options.airspeed_filter, Some(49.69));
    assert_eq!(m.limits.aileron, Interval::new(-0.92, 0.92));
    assert_eq!(m.options.allocation, Allocation::Lift);
    assert_eq!(m.options.roll_reference, RollReference::CoordinatedTurn);
    assert_eq!(
        m.options.compensate,
        Compensation {
            position: false,
            attitude: false
        }
    );
    assert_eq!(
        m.options.reference_derivatives,
        ReferenceDerivatives::Filter {
            omega: [6.581, 5.812, 1.294]
        }
    );
    let roll = m.surface(Channel::Roll);
    assert_eq!((roll.slope, roll.gain), (14.36, 0.3173));
    assert_eq!((roll.integral, roll.input_filter), (None, Some(8.499)));
    match &roll.law {
        SwitchingLaw::Fuzzy {
            rule_base, scale, ..
        } => {
            assert_eq!(*scale, 2.085);
            assert_eq!(rule_base.input.terms.len(), 7);
            assert_eq!(rule_base.rules, (0..7).collect::<Vec<_>>());
            assert_eq!(rule_base.input.terms[3].b, 0.0);
            assert_eq!(rule_base.input.terms[6].b, 1.0);
        }
        other => panic!("{other:?}"),
    }
    let pitch = m.surface(Channel::Pitch);
    assert_eq!(pitch.gain, -0.6287);
    assert_eq!(
        pitch.integral,
        Some(Integral {
            gain: 8.0,
            limit: 1.845
        })
    );
    assert_eq!(m.surface(Channel::X).gain, 38.94);
    assert_eq!(m.surface(Channel::X).slope, 0.7794);
}

#[test]
fn the_three_specs_differ_only_in_the_switching_law() {
    let f = load("aerosonde_fsmc.fsmc").model;
    // The sign law, or tanh with eps = the FSMC's fuzzy scale, per surface.
    let scale = |ch: Channel| match &f.surfaces[ch as usize].law {
        SwitchingLaw::Fuzzy { scale, .. } => *scale,
        other => panic!("the FSMC's {ch:?} law is {other:?}"),
    };
    for (name, tanh) in [
        ("aerosonde_smc.fsmc", false),
        ("aerosonde_smc_tanh.fsmc", true),
    ] {
        let mut m = load(name).model;
        for ch in Channel::ALL {
            let s = &mut m.surfaces[ch as usize];
            let want = if tanh {
                SwitchingLaw::Tanh { eps: scale(ch) }
            } else {
                SwitchingLaw::Sign
            };
            assert_eq!(s.law, want, "{name} {ch:?}");
            s.law = f.surfaces[ch as usize].law.clone();
        }
        m.name = f.name.clone();
        m.source = f.source.clone();
        assert_eq!(m, f, "{name}");
    }
}

#[test]
fn plant_file_checks_on_its_own() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/aerosonde_plant.fsmc");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(fsmc_dsl::is_plant_file(&text));
    let p = fsmc_dsl::load_plant_file(&path).unwrap();
    assert!(p.warnings.is_empty());
    assert_eq!(p.plant, load("aerosonde_fsmc.fsmc").model.plant);
    let bad = text.replace("mass 13.5 kg", "mass -1 kg");
    assert_eq!(
        fsmc_dsl::load_plant_str("p.fsmc", &bad)
            .unwrap_err()
            .codes(),
        ["E051"]
    );
    let spec = std::fs::read_to_string(path.with_file_name("aerosonde_smc.fsmc")).unwrap();
    assert!(!fsmc_dsl::is_plant_file(&spec));
    assert_eq!(
        fsmc_dsl::load_plant_str("s.fsmc", &spec)
            .unwrap_err()
            .codes(),
        ["E003"]
    );
}
