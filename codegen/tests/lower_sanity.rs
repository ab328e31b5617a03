use crate::common;

use fsmc_codegen::Interpreted;
use fsmc_runtime::{Controller, Reference, State};

fn trim20() -> State {
    State {
        u: 19.706771915626184,
        w: 3.4122046634818144,
        theta: 0.17144894914161504,
        va: 20.0,
        alpha: 0.17144894914161504,
        pd: -100.0,
        ..State::default()
    }
}

/// Wings level on a straight, level line at the trim: the lateral channels
/// have nothing to correct, so aileron and rudder are zero; thrust is
/// positive and within its limits, the throttle in [0, 1], the elevator
/// within its limits; nothing is held. A longitudinal term leaking into the
/// lateral channels fails it (the signs of every law are checked against
/// docs/model.md by `tests/law_reference.rs`).
#[test]
fn trim_gives_sane_command() {
    let model = common::aerosonde_fsmc();
    let mut c = Interpreted::new(&model).unwrap();
    let x = trim20();
    let r = Reference {
        position: [0.0, 0.0, -100.0],
        velocity: [20.0, 0.0, 0.0],
        ..Reference::default()
    };
    let l = &model.limits;
    for k in 0..3 {
        let cmd = c.step(&x, &r, 0.01);
        assert!(!cmd.held, "step {k}: held");
        assert!(
            cmd.delta_a.abs() < 1e-9,
            "step {k}: aileron {}",
            cmd.delta_a
        );
        assert!(cmd.delta_r.abs() < 1e-9, "step {k}: rudder {}", cmd.delta_r);
        assert!(
            cmd.thrust > 0.0 && cmd.thrust <= l.thrust.max,
            "step {k}: thrust {}",
            cmd.thrust
        );
        assert!(
            (0.0..=1.0).contains(&cmd.delta_t),
            "step {k}: throttle {}",
            cmd.delta_t
        );
        assert!(
            (l.elevator.min..=l.elevator.max).contains(&cmd.delta_e),
            "step {k}: elevator {}",
            cmd.delta_e
        );
    }
}

/// A spec that checks but folds to an overflow is refused by name, not
/// compiled into a controller that can only hold its command.
#[test]
fn overflowing_constants_are_refused() {
    let refused = |m: &fsmc_dsl::model::Model| match fsmc_codegen::lower(m) {
        Ok(_) => panic!("lowered a model whose constants overflow"),
        Err(e) => e.to_string(),
    };
    let mut m = common::aerosonde_fsmc();
    m.options.reference_derivatives =
        fsmc_dsl::model::ReferenceDerivatives::Filter { omega: [1e300; 3] };
    let e = refused(&m);
    assert!(e.contains("OMEGA_SQ") && e.contains("is not finite"), "{e}");
    let mut m = common::aerosonde_fsmc();
    m.plant.aero.c_ell_delta_a = 1e-320; // g_φ2 > 0 but 1/g_φ2 overflows
    m.plant.aero.c_n_delta_a = 0.0;
    let e = refused(&m);
    assert!(e.contains("INV_G_PHI2"), "{e}");
    assert!(fsmc_codegen::lower(&common::aerosonde_fsmc()).is_ok());
}
