//! `derived.rs` on the shipped plant file against independently computed
//! reference values (copied here), relative tolerance 1e-9.
use std::path::Path;

use fsmc_dsl::model::Plant;
use fsmc_runtime::Channel;

const GAMMAS: [(&str, f64); 9] = [
    ("Gamma", 1.43562344),
    ("Gamma1", 0.12147151902172897),
    ("Gamma2", 0.7746545013224356),
    ("Gamma3", 1.2252516579138606),
    ("Gamma4", 0.0838660031909203),
    ("Gamma5", 0.8234361233480175),
    ("Gamma6", 0.10607929515418502),
    ("Gamma7", -0.16826312058543708),
    ("Gamma8", 0.5742452909517832),
];
const LATERAL: [(&str, f64); 12] = [
    ("C_p_0", 0.0),
    ("C_p_beta", -0.1260636981519332),
    ("C_p_p", -0.3167203789874035),
    ("C_p_r", 0.1421821309911184),
    ("C_p_delta_a", 0.10305209282456407),
    ("C_p_delta_r", 0.12596771197884593),
    ("C_r_0", 0.0),
    ("C_r_beta", 0.13349740235503538),
    ("C_r_p", -0.009171764428700048),
    ("C_r_r", -0.18924461138639528),
    ("C_r_delta_a", 0.04116399771238062),
    ("C_r_delta_r", -0.009569918975410431),
];
/// (Va, [g_phi1, g_phi2, g_theta1, g_theta2, g_theta3, g_psi1, g_psi2])
const GAINS: [(f64, [f64; 7]); 3] = [
    (
        10.0,
        [
            -4.630667428310105,
            10.40676689322041,
            -0.19953999343376566,
            -2.217811399647577,
            -2.9181728942731278,
            -2.766884975106187,
            -0.9664230316374884,
        ],
    ),
    (
        15.0,
        [
            -6.946001142465156,
            23.415225509745923,
            -0.2993099901506484,
            -4.990075649207048,
            -6.565889012114537,
            -4.1503274626592805,
            -2.174451821184349,
        ],
    ),
    (
        20.0,
        [
            -9.26133485662021,
            41.62706757288164,
            -0.3990799868675313,
            -8.871245598590308,
            -11.672691577092511,
            -5.533769950212374,
            -3.8656921265499538,
        ],
    ),
];

/// The shipped Aerosonde plant file (thesis Table 3.2, g = 9.81): the one
/// place the table is typed. That it is the simulator's own aircraft is checked
/// by the CLI (`aircraft_of`); here its derived values against the reference.
fn table_3_2() -> Plant {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/aerosonde_plant.fsmc");
    match fsmc_dsl::load_plant_file(&path) {
        Ok(p) => p.plant,
        Err(r) => panic!("{}:\n{}", path.display(), r.render(false)),
    }
}

fn close(name: &str, got: f64, want: f64) {
    let tol = 1e-9 * want.abs().max(1e-300);
    assert!(
        (got - want).abs() <= tol || got == want,
        "{name}: got {got:e}, want {want:e}"
    );
}

#[test]
fn gammas_match_constants_json() {
    let g = table_3_2().gammas();
    let got = [g.gamma, g.g1, g.g2, g.g3, g.g4, g.g5, g.g6, g.g7, g.g8];
    for ((name, want), got) in GAMMAS.iter().zip(got) {
        close(name, got, *want);
    }
}

#[test]
fn lateral_coefficients_match_constants_json() {
    let l = table_3_2().lateral();
    let got = [
        l.c_p_0,
        l.c_p_beta,
        l.c_p_p,
        l.c_p_r,
        l.c_p_delta_a,
        l.c_p_delta_r,
        l.c_r_0,
        l.c_r_beta,
        l.c_r_p,
        l.c_r_r,
        l.c_r_delta_a,
        l.c_r_delta_r,
    ];
    for ((name, want), got) in LATERAL.iter().zip(got) {
        close(name, got, *want);
    }
}

#[test]
fn design_gains_match_constants_json() {
    let p = table_3_2();
    for (va, want) in GAINS {
        let g = p.design_gains(va);
        let got = [
            g.g_phi1, g.g_phi2, g.g_theta1, g.g_theta2, g.g_theta3, g.g_psi1, g.g_psi2,
        ];
        let names = [
            "g_phi1", "g_phi2", "g_theta1", "g_theta2", "g_theta3", "g_psi1", "g_psi2",
        ];
        for i in 0..7 {
            close(&format!("{} at {va} m/s", names[i]), got[i], want[i]);
        }
        // Input gains and the reachability signs (docs/corrections.md item 18: roll is positive).
        close("roll input gain", p.input_gain(Channel::Roll, va), want[1]);
        close(
            "pitch input gain",
            p.input_gain(Channel::Pitch, va),
            want[4],
        );
        close("yaw input gain", p.input_gain(Channel::Yaw, va), want[6]);
        assert!(p.input_gain(Channel::Roll, va) > 0.0);
        assert!(p.input_gain(Channel::Pitch, va) < 0.0);
        assert!(p.input_gain(Channel::Yaw, va) < 0.0);
        close("x input gain", p.input_gain(Channel::X, va), 1.0 / 13.5);
    }
}
