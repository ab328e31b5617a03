//! A hand-built [`Model`] of the thesis FSMC on the Table 3.2 Aerosonde, for
//! tests and benchmarks that must not depend on the `.fsmc` front end.
use fsmc_dsl::model::*;
use fsmc_runtime::Channel;

/// Thesis Table 3.2 plant with the envelope 12..30 m/s, α −10..16 deg.
pub fn aerosonde_plant() -> Plant {
    Plant {
        name: "aerosonde".into(),
        mass: 13.5,
        gravity: 9.81,
        jx: 0.8244,
        jy: 1.135,
        jz: 1.759,
        jxz: 0.1204,
        wing_area: 0.55,
        span: 2.8956,
        chord: 0.18994,
        rho: 1.2682,
        s_prop: 0.2027,
        c_prop: 1.0,
        k_motor: 80.0,
        k_tp: 0.0,
        k_omega: 0.0,
        aero: Aero {
            c_l_0: 0.28,
            c_l_alpha: 3.45,
            c_l_q: 0.0,
            c_l_delta_e: -0.36,
            c_d_0: 0.03,
            c_d_alpha: 0.30,
            c_d_q: 0.0,
            c_d_delta_e: 0.0,
            c_m_0: -0.02338,
            c_m_alpha: -0.38,
            c_m_q: -3.6,
            c_m_delta_e: -0.5,
            c_y_0: 0.0,
            c_y_beta: -0.98,
            c_y_p: 0.0,
            c_y_r: 0.0,
            c_y_delta_a: 0.0,
            c_y_delta_r: -0.17,
            c_ell_0: 0.0,
            c_ell_beta: -0.12,
            c_ell_p: -0.26,
            c_ell_r: 0.14,
            c_ell_delta_a: 0.08,
            c_ell_delta_r: 0.105,
            c_n_0: 0.0,
            c_n_beta: 0.25,
            c_n_p: 0.022,
            c_n_r: -0.35,
            c_n_delta_a: 0.06,
            c_n_delta_r: -0.032,
        },
        envelope: Envelope {
            airspeed: Interval::new(12.0, 30.0),
            alpha: Interval::new(-10f64.to_radians(), 16f64.to_radians()),
        },
    }
}

/// `n` evenly spaced triangles on `[lo, hi]` (end triangles centred on the ends).
pub fn evenly(name: &str, lo: f64, hi: f64, n: usize) -> Universe {
    let names = ["NB", "NM", "NS", "ZE", "PS", "PM", "PB"];
    let step = (hi - lo) / (n as f64 - 1.0);
    let peak = |i: usize| if i + 1 == n { hi } else { lo + i as f64 * step };
    let terms = (0..n)
        .map(|i| Term {
            name: names
                .get(i)
                .map_or_else(|| format!("T{i}"), |s| s.to_string()),
            a: if i == 0 { lo - step } else { peak(i - 1) },
            b: peak(i),
            c: if i + 1 == n { hi + step } else { peak(i + 1) },
        })
        .collect();
    Universe {
        name: name.into(),
        range: Interval::new(lo, hi),
        terms,
    }
}

/// The seven-term identity rule base on [−1, 1].
pub fn seven(defuzzifier: Defuzzifier) -> RuleBase {
    RuleBase {
        name: "seven".into(),
        input: evenly("s", -1.0, 1.0, 7),
        output: evenly("u", -1.0, 1.0, 7),
        rules: (0..7).collect(),
        defuzzifier,
    }
}

/// The fixture controller: allocation lift, compensate none, filter ω 30,
/// fuzzy switching everywhere.
pub fn aerosonde_fsmc() -> Model {
    let rb = seven(Defuzzifier::CenterOfAverage);
    let surface = |channel: Channel, slope: f64, gain: f64, scale: f64| Surface {
        channel,
        slope,
        gain,
        law: SwitchingLaw::Fuzzy {
            rule_base: rb.clone(),
            scale,
        },
        integral: None,
        input_filter: None,
    };
    Model {
        name: "AerosondeFsmc".into(),
        source: SourceInfo {
            path: "fixture".into(),
            files: vec![],
            hash: String::new(),
        },
        plant: aerosonde_plant(),
        limits: Limits {
            thrust: Interval::new(0.0, 270.0),
            aileron: Interval::new(-0.92, 0.92),
            elevator: Interval::new(-0.92, 0.92),
            rudder: Interval::new(-0.92, 0.92),
        },
        rule_bases: vec![rb.clone()],
        surfaces: [
            surface(Channel::X, 1.0, 60.0, 1.0),
            surface(Channel::Y, 1.0, 60.0, 1.0),
            surface(Channel::Z, 1.0, 60.0, 1.0),
            surface(Channel::Roll, 10.0, 0.5, 0.5),
            surface(Channel::Pitch, 10.0, -0.5, 0.5),
            surface(Channel::Yaw, 10.0, -0.5, 0.5),
        ],
        options: Options {
            allocation: Allocation::Lift,
            compensate: Compensation {
                position: false,
                attitude: false,
            },
            reference_derivatives: ReferenceDerivatives::Filter { omega: [30.0; 3] },
            roll_reference: RollReference::CoordinatedTurn,
            flight_path: Default::default(),
            allocation_filter: None,
            airspeed_filter: None,
        },
        rate_limits: Default::default(),
    }
}

/// Variants exercising the other code paths: the thesis allocation with
/// model compensation and the given switching law on every channel.
pub fn variant(allocation: Allocation, compensate: bool, law: SwitchingLaw) -> Model {
    let mut m = aerosonde_fsmc();
    m.name = "Variant".into();
    m.options.allocation = allocation;
    m.options.compensate = Compensation {
        position: compensate,
        attitude: compensate,
    };
    if allocation == Allocation::Thesis {
        m.options.roll_reference = RollReference::Trajectory;
    }
    for s in &mut m.surfaces {
        s.law = law.clone();
    }
    m
}
