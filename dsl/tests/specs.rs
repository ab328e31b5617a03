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

#[test]
fn shipped_specs_pass_every_check() {
    for name in [
        "aerosonde_fsmc.fsmc",
        "aerosonde_smc.fsmc",
        "aerosonde_smc_tanh.fsmc",
    ] {
        let l = load(name);
        assert!(
            !l.warnings.codes().iter().any(|c| c.starts_with('E')),
            "{name}"
        );
        assert_eq!(l.model.source.files.len(), 2, "{name}: spec and plant file");
        assert_eq!(l.model.source.hash.len(), 64);
    }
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
    assert_eq!(m.limits.thrust, Interval::new(0.0, 270.0));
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
        ReferenceDerivatives::Filter { omega: 30.0 }
    );
    let roll = m.surface(Channel::Roll);
    assert_eq!((roll.slope, roll.gain), (10.0, 2.0));
    match &roll.law {
        SwitchingLaw::Fuzzy { rule_base, scale } => {
            assert_eq!(*scale, 0.5);
            assert_eq!(rule_base.input.terms.len(), 7);
            assert_eq!(rule_base.rules, (0..7).collect::<Vec<_>>());
            assert_eq!(rule_base.input.terms[3].b, 0.0);
            assert_eq!(rule_base.input.terms[6].b, 1.0);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(m.surface(Channel::Pitch).gain, -2.0);
    assert_eq!(m.surface(Channel::X).gain, 40.0);
    assert_eq!(m.surface(Channel::X).slope, 0.8);
}

#[test]
fn the_three_specs_differ_only_in_the_switching_law() {
    let f = load("aerosonde_fsmc.fsmc").model;
    for (name, x_law, att_law) in [
        ("aerosonde_smc.fsmc", SwitchingLaw::Sign, SwitchingLaw::Sign),
        (
            "aerosonde_smc_tanh.fsmc",
            SwitchingLaw::Tanh { eps: 1.0 },
            SwitchingLaw::Tanh { eps: 0.5 },
        ),
    ] {
        let mut m = load(name).model;
        for ch in Channel::ALL {
            let s = &mut m.surfaces[ch as usize];
            let want = if ch.is_position() { &x_law } else { &att_law };
            assert_eq!(&s.law, want, "{name} {ch:?}");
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
