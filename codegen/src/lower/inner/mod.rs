//! The inner (attitude) loop, docs/model.md §3.5: Euler rates, design gains
//! at the clamped airspeed, the disturbance estimates d̂φ, d̂θ, d̂ψ, and the
//! three attitude laws, all driven by one table ([`CHANNELS`]).
use fsmc_dsl::derived::DesignGains;
use fsmc_dsl::model::{Interval, Limits};
use fsmc_runtime::Channel;

use super::builder::{Lw, Vec3, V, ZERO};
use super::filters::AttitudeReference;
use super::kinematics::Kinematics;
use super::memory::CommandMemory;
use super::surface::SurfaceState;
use super::LowerError;
use crate::ir::*;

mod disturbance;

/// φ, θ, ψ: register-name stems of the three attitude angles.
pub const ANGLE_NAMES: [&str; 3] = ["phi", "theta", "psi"];
/// δa, δe, δr: register-name stems of the three surfaces.
pub const ACTUATOR_NAMES: [&str; 3] = ["delta_a", "delta_e", "delta_r"];

/// A design gain g of docs/model.md §2 as folded: `NAME = g/Va^power`.
pub struct Gain {
    pub name: &'static str,
    pub reg: &'static str,
    pub doc: &'static str,
    pub value: fn(&DesignGains) -> f64,
}

/// One attitude channel: everything that differs between roll, pitch, yaw.
pub struct AttitudeChannel {
    pub channel: Channel,
    pub title: &'static str,
    /// The error is wrapped to (−π, π] (yaw).
    pub wrap: bool,
    /// Rate-damping gain g1 (∝ Va), times the Euler rate.
    pub rate_gain: Gain,
    /// Stiffness gain (∝ Va²) times the measured angle (pitch: gθ2 θ).
    pub stiffness: Option<Gain>,
    /// The input gain g2 (∝ Va²); the law divides by it.
    pub input_gain: Gain,
    /// The law, with its equation tag (a block comment in generated code).
    pub law: &'static str,
    /// The actuator's limit constant stem and its interval in the spec.
    pub limit: &'static str,
    pub limits: fn(&Limits) -> Interval,
}

/// Roll, pitch, yaw.
pub const CHANNELS: [AttitudeChannel; 3] = [
    AttitudeChannel {
        channel: Channel::Roll,
        title: "Roll",
        wrap: false,
        rate_gain: Gain {
            name: "G_PHI1_OVER_VA",
            reg: "g_phi1",
            doc: "gφ1/Va = ¼ ρ S b² C_pp.",
            value: |g| g.g_phi1,
        },
        stiffness: None,
        input_gain: Gain {
            name: "INV_G_PHI2_OVER_VA2",
            reg: "inv_g_phi2",
            doc: "Va²/gφ2 = 1/(½ ρ S b C_pδa), the roll input gain inverted.",
            value: |g| g.g_phi2,
        },
        law: "Roll law (aileron): δa = (φ̈_d − cφ ėφ − gφ1 φ̇ − d̂φ) / gφ2 − kφ σ(sφ), docs/model.md §3.5, eq. 4.38",
        limit: "AILERON",
        limits: |l| l.aileron,
    },
    AttitudeChannel {
        channel: Channel::Pitch,
        title: "Pitch",
        wrap: false,
        rate_gain: Gain {
            name: "G_THETA1_OVER_VA",
            reg: "g_theta1",
            doc: "gθ1/Va = ρ c² S C_mq/(4 Jy).",
            value: |g| g.g_theta1,
        },
        stiffness: Some(Gain {
            name: "G_THETA2_OVER_VA2",
            reg: "g_theta2",
            doc: "gθ2/Va² = ρ c S C_mα/(2 Jy).",
            value: |g| g.g_theta2,
        }),
        input_gain: Gain {
            name: "INV_G_THETA3_OVER_VA2",
            reg: "inv_g_theta3",
            doc: "Va²/gθ3 = 2 Jy/(ρ c S C_mδe), the pitch input gain inverted.",
            value: |g| g.g_theta3,
        },
        law: "Pitch law (elevator): δe = (θ̈_d − cθ ėθ − gθ1 θ̇ − gθ2 θ − d̂θ) / gθ3 − kθ σ(sθ), docs/model.md §3.5, eq. 4.42",
        limit: "ELEVATOR",
        limits: |l| l.elevator,
    },
    AttitudeChannel {
        channel: Channel::Yaw,
        title: "Yaw",
        wrap: true,
        rate_gain: Gain {
            name: "G_PSI1_OVER_VA",
            reg: "g_psi1",
            doc: "gψ1/Va = ¼ ρ S b² C_rr (docs/corrections.md item 13).",
            value: |g| g.g_psi1,
        },
        stiffness: None,
        input_gain: Gain {
            name: "INV_G_PSI2_OVER_VA2",
            reg: "inv_g_psi2",
            doc: "Va²/gψ2 = 1/(½ ρ S b C_rδr), the yaw input gain inverted.",
            value: |g| g.g_psi2,
        },
        law: "Yaw law (rudder): δr = (ψ̈_d − cψ ėψ − gψ1 ψ̇ − d̂ψ) / gψ2 − kψ σ(sψ), docs/model.md §3.5, eq. 4.46",
        limit: "RUDDER",
        limits: |l| l.rudder,
    },
];

/// Euler rates and their kinematic parts (docs/model.md §1).
pub struct EulerRates {
    /// φ̇, θ̇, ψ̇.
    pub dot: Vec3,
    /// dφ1 = (q sφ + r cφ) tθ, the part of φ̇ beyond p.
    pub d_phi1: V,
}

/// Gains at the clamped airspeed, per channel.
pub struct Gains {
    pub rate: Vec3,
    /// Stiffness gain (pitch only; 0 elsewhere).
    pub stiffness: Vec3,
    /// 1/g2.
    pub inv_input: Vec3,
}

/// What the inner loop hands on.
pub struct InnerLoop {
    /// Attitude surfaces s_φ, s_θ, s_ψ.
    pub s: Vec3,
    /// δa, δe, δr before saturation [rad].
    pub raw: Vec3,
}

pub fn lower(
    lw: &mut Lw,
    kin: &Kinematics,
    refs: &AttitudeReference,
    mem: &CommandMemory,
    surf: &mut SurfaceState,
) -> Result<InnerLoop, LowerError> {
    let rates = euler_rates(lw, kin);
    let gains = gains(lw, kin);
    let dhat = if lw.m.options.compensate.attitude {
        disturbance::lower(lw, kin, &rates, &gains, mem)
    } else {
        [ZERO; 3]
    };
    let mut s = [ZERO; 3];
    let mut raw = [ZERO; 3];
    let started = lw.prev(mem.started);
    for (i, ch) in CHANNELS.iter().enumerate() {
        let cx = LawContext {
            kin,
            refs,
            rates: &rates,
            gains: &gains,
            started,
        };
        (s[i], raw[i]) = law(lw, i, ch, &cx, dhat[i], surf)?;
    }
    Ok(InnerLoop { s, raw })
}

fn euler_rates(lw: &mut Lw, kin: &Kinematics) -> EulerRates {
    lw.block("Euler rates from the body rates (docs/model.md §1)");
    let [pr, qr, rr] = kin.rate;
    let [sphi, sth, _] = kin.sin;
    let [cphi, cth, _] = kin.cos;
    let a = lw.mul(qr, sphi);
    let b = lw.mul(rr, cphi);
    let qs_rc = lw.add(a, b);
    let qs_rc = lw.name(qs_rc, "q_s_phi_r_c_phi");
    let inv_cth = lw.div(super::builder::ONE, cth);
    let inv_cth = lw.name(inv_cth, "inv_c_theta");
    let tth = lw.mul(sth, inv_cth);
    let tth = lw.name(tth, "t_theta");
    let d_phi1 = lw.mul(qs_rc, tth);
    let d_phi1 = lw.name(d_phi1, "d_phi1");
    let phi_dot = lw.add(pr, d_phi1);
    let phi_dot = lw.name(phi_dot, "phi_dot");
    let a = lw.mul(qr, cphi);
    let b = lw.mul(rr, sphi);
    let theta_dot = lw.sub(a, b);
    let theta_dot = lw.name(theta_dot, "theta_dot");
    let psi_dot = lw.mul(qs_rc, inv_cth);
    let psi_dot = lw.name(psi_dot, "psi_dot");
    EulerRates {
        dot: [phi_dot, theta_dot, psi_dot],
        d_phi1,
    }
}

/// g(Va) from the design-gain coefficients of `fsmc_dsl::derived`.
fn gains(lw: &mut Lw, kin: &Kinematics) -> Gains {
    lw.block(
        "Design gains at the clamped airspeed, g(Va) (docs/model.md §2, eqs. 4.1–4.7 corrected)",
    );
    let coef = lw.m.plant.design_gain_coefficients();
    let mut g = Gains {
        rate: [ZERO; 3],
        stiffness: [ZERO; 3],
        inv_input: [ZERO; 3],
    };
    let scaled = |lw: &mut Lw, gain: &Gain, value: f64, by: V| {
        let k = lw.k(gain.name, value, gain.doc);
        let x = lw.mul(k, by);
        lw.name(x, gain.reg)
    };
    for (i, ch) in CHANNELS.iter().enumerate() {
        g.rate[i] = scaled(lw, &ch.rate_gain, (ch.rate_gain.value)(&coef), kin.va);
        if let Some(st) = &ch.stiffness {
            g.stiffness[i] = scaled(lw, st, (st.value)(&coef), kin.va2);
        }
    }
    for (i, ch) in CHANNELS.iter().enumerate() {
        let ig = &ch.input_gain;
        g.inv_input[i] = scaled(lw, ig, 1.0 / (ig.value)(&coef), kin.inv_va2);
    }
    g
}

/// What every attitude law reads.
struct LawContext<'a> {
    kin: &'a Kinematics,
    refs: &'a AttitudeReference,
    rates: &'a EulerRates,
    gains: &'a Gains,
    started: V,
}

/// One attitude law: surface s = ė + c e (+ c_i ∫e) and
/// u = (ẍ_d − c ė − c_i e − g1 ẋ − g_s x − d̂) / g2 − k σ(s).
fn law(
    lw: &mut Lw,
    i: usize,
    ch: &AttitudeChannel,
    cx: &LawContext,
    dhat: V,
    surf: &mut SurfaceState,
) -> Result<(V, V), LowerError> {
    let (kin, refs, rates, gains) = (cx.kin, cx.refs, cx.rates, cx.gains);
    let c = ch.channel;
    let an = ANGLE_NAMES[i];
    let r = refs.angle[i];
    let wrap = if ch.wrap {
        " (yaw error wrapped to (−π, π])"
    } else {
        ""
    };
    lw.block(&format!(
        "{} surface s = ė + c e, docs/model.md §3.5{wrap}",
        ch.title
    ));
    let e = lw.sub(kin.angle[i], r.value);
    let e = if ch.wrap { lw.un(UnOp::WrapPi, e) } else { e };
    let e = lw.name(e, &format!("e_{an}"));
    let ed = if r.rate == ZERO {
        rates.dot[i]
    } else {
        let x = lw.sub(rates.dot[i], r.rate);
        lw.name(x, &format!("e_{an}_dot"))
    };
    let (e, ed) = surf.inputs(lw, c, (e, ed), ch.wrap, kin.dt, cx.started);
    // The law's Euler rate and angle are the filtered ones when filtered.
    let (rate, angle) = if lw.m.surface(c).input_filter.is_some() {
        let rate = if r.rate == ZERO {
            ed
        } else {
            lw.add(ed, r.rate)
        };
        let angle = if ch.stiffness.is_some() {
            lw.add(e, r.value)
        } else {
            ZERO
        };
        (rate, angle)
    } else {
        (rates.dot[i], kin.angle[i])
    };
    let s = surf.value(lw, c, e, ed);

    lw.block(ch.law);
    let slope = lw.slope(c);
    let ced = lw.mul(slope, ed);
    let mut num = if r.accel == ZERO {
        lw.neg(ced)
    } else {
        lw.sub(r.accel, ced)
    };
    if let Some(x) = surf.feedforward(lw, c) {
        num = lw.sub(num, x);
    }
    let x = lw.mul(gains.rate[i], rate);
    num = lw.sub(num, x);
    if ch.stiffness.is_some() {
        let x = lw.mul(gains.stiffness[i], angle);
        num = lw.sub(num, x);
    }
    if dhat != ZERO {
        num = lw.sub(num, dhat);
    }
    let ueq = lw.mul(num, gains.inv_input[i]);
    let ueq = lw.name(ueq, &format!("{}_eq", ACTUATOR_NAMES[i]));
    let sw = surf.switching(lw, c, s, cx.kin.dt, cx.started)?;
    let k = lw.gain(c);
    let ks = lw.mul(k, sw);
    let u = lw.sub(ueq, ks);
    let u = lw.name(u, &format!("{}_raw", ACTUATOR_NAMES[i]));
    Ok((s, u))
}
