//! Attitude disturbance estimates d̂φ, d̂θ, d̂ψ (eqs. 4.2, 4.3, 4.6 corrected,
//! docs/model.md §2): what the decoupled model leaves out — gyroscopic
//! coupling, the remaining aerodynamic moments at the previous command, the
//! kinematic parts of the Euler rates, the propeller torque; ḋ neglected.
use super::{EulerRates, Gains};
use crate::lower::builder::{Lw, Vec3, V, ZERO};
use crate::lower::kinematics::Kinematics;
use crate::lower::memory::CommandMemory;

/// A named constant: name, value, doc.
type K = (&'static str, f64, &'static str);

/// What roll and yaw's estimates are made of (they have the same shape).
struct Lateral {
    /// The remaining moment coefficient: constant, ×β, ×(b/2Va)(r or p),
    /// ×(previous δr or δa).
    coef: [K; 4],
    rate_over_va: V,
    prev_surface: V,
    coef_name: &'static str,
    /// Gyroscopic terms `a pq − b qr`.
    gyro: (Option<V>, Option<V>),
    /// g1 times the Euler-rate part beyond the body rate.
    damping: V,
    kinematic: Kinematic,
    prop: K,
    name: &'static str,
}

/// The kinematic part of the Euler rate: already computed (φ) or ψ̇ − r.
enum Kinematic {
    Known(V),
    PsiDotMinusR,
}

/// Values shared by the three estimates, computed on first use.
struct Shared {
    pq: V,
    qr: V,
    /// ½ ρ S b, and q̄Sb = ½ ρ S b Va² once computed.
    half_rho_s_b: V,
    qbar_s_b: Option<V>,
    /// k_Tp k_Ω² ≠ 0: the propeller torque terms are present.
    prop: bool,
    prev_delta_t_sq: Option<V>,
}

pub(super) fn lower(
    lw: &mut Lw,
    kin: &Kinematics,
    rates: &EulerRates,
    gains: &Gains,
    mem: &CommandMemory,
) -> Vec3 {
    lw.block("Attitude disturbance estimates d̂φ, d̂θ, d̂ψ: eqs. 4.2, 4.3, 4.6 corrected, ḋ terms neglected, previous command");
    let p = &lw.m.plant;
    let g = p.gammas();
    let lat = p.lateral();
    let hb = 0.5 * p.span;
    let half_rho_s_b = 0.5 * p.rho * p.wing_area * p.span;
    let prop_torque = p.k_tp * p.k_omega * p.k_omega;
    let k_g1 = lw.knz("GAMMA_1", g.g1, "Γ1 (docs/model.md §1).");
    let k_g2 = lw.knz("GAMMA_2", g.g2, "Γ2.");
    let k_g5 = lw.knz("GAMMA_5", g.g5, "Γ5.");
    let k_g6 = lw.knz("GAMMA_6", g.g6, "Γ6.");
    let k_g7 = lw.knz("GAMMA_7", g.g7, "Γ7 (docs/corrections.md item 8).");
    let k_hrsb = lw.k("HALF_RHO_S_B", half_rho_s_b, "½ ρ S b [kg].");
    let [pr, qr, rr] = kin.rate;
    let pq = lw.mul(pr, qr);
    let pq = lw.name(pq, "pq");
    let qrr = lw.mul(qr, rr);
    let qrr = lw.name(qrr, "qr");
    let mut sh = Shared {
        pq,
        qr: qrr,
        half_rho_s_b: k_hrsb,
        qbar_s_b: None,
        prop: prop_torque != 0.0,
        prev_delta_t_sq: None,
    };
    let [prev_da, _, prev_dr] = mem.surfaces.map(|s| lw.prev(s));
    let prev_dt = lw.prev(mem.throttle);

    let r_over_va = lw.mul(rr, kin.inv_va);
    let roll = Lateral {
        coef: [
            ("C_P_0", lat.c_p_0, "C_p0 = Γ3 C_ℓ0 + Γ4 C_n0."),
            ("C_P_BETA", lat.c_p_beta, "C_pβ."),
            ("C_P_R_HALF_B", lat.c_p_r * hb, "C_pr b/2 [m]."),
            ("C_P_DELTA_R", lat.c_p_delta_r, "C_pδr."),
        ],
        rate_over_va: r_over_va,
        prev_surface: prev_dr,
        coef_name: "c_roll_rest",
        gyro: (k_g1, k_g2),
        damping: gains.rate[0],
        kinematic: Kinematic::Known(rates.d_phi1),
        prop: (
            "PROP_ROLL_TORQUE",
            g.g3 * prop_torque,
            "Γ3 k_Tp k_Ω² (propeller torque into ṗ).",
        ),
        name: "d_hat_phi",
    };
    let dphi = lateral(lw, kin, &mut sh, &roll, prev_dt, rates);
    let dtheta = pitch(lw, kin, rates, gains, (k_g5, k_g6));
    let p_over_va = lw.mul(pr, kin.inv_va);
    let yaw = Lateral {
        coef: [
            ("C_R_0", lat.c_r_0, "C_r0 = Γ4 C_ℓ0 + Γ8 C_n0."),
            ("C_R_BETA", lat.c_r_beta, "C_rβ."),
            ("C_R_P_HALF_B", lat.c_r_p * hb, "C_rp b/2 [m]."),
            ("C_R_DELTA_A", lat.c_r_delta_a, "C_rδa."),
        ],
        rate_over_va: p_over_va,
        prev_surface: prev_da,
        coef_name: "c_yaw_rest",
        gyro: (k_g7, k_g1),
        damping: gains.rate[2],
        kinematic: Kinematic::PsiDotMinusR,
        prop: (
            "PROP_YAW_TORQUE",
            g.g4 * prop_torque,
            "Γ4 k_Tp k_Ω² (propeller torque into ṙ).",
        ),
        name: "d_hat_psi",
    };
    let dpsi = lateral(lw, kin, &mut sh, &yaw, prev_dt, rates);
    [dphi, dtheta, dpsi]
}

/// d̂ = a pq − b qr + q̄Sb C_rest − g1 d1 − Γ k_Tp k_Ω² δt_prev² (roll, yaw).
fn lateral(
    lw: &mut Lw,
    kin: &Kinematics,
    sh: &mut Shared,
    l: &Lateral,
    prev_dt: V,
    rates: &EulerRates,
) -> V {
    let [c0, cb, cr, cd] = l.coef.map(|(n, v, d)| lw.knz(n, v, d));
    let terms: Vec<(Option<V>, V)> = [(cb, kin.beta), (cr, l.rate_over_va), (cd, l.prev_surface)]
        .into_iter()
        .filter(|(c, _)| c.is_some())
        .collect();
    let coef = lw.lin(c0, &terms);
    let coef = lw.name(coef, l.coef_name);
    let qbar_s_b = match sh.qbar_s_b {
        Some(v) => v,
        None => {
            let x = lw.mul(sh.half_rho_s_b, kin.va2);
            *sh.qbar_s_b.insert(lw.name(x, "qbar_s_b"))
        }
    };
    let aero = lw.mul(qbar_s_b, coef);
    let d1 = match l.kinematic {
        Kinematic::Known(v) => v,
        Kinematic::PsiDotMinusR => {
            let x = lw.sub(rates.dot[2], kin.rate[2]);
            lw.name(x, "d_psi1")
        }
    };
    let t1 = lw.kmul(l.gyro.0, sh.pq);
    let t2 = lw.kmul(l.gyro.1, sh.qr);
    let x = lw.sub_opt(t1, t2);
    let x = lw.sum(&[x, aero]);
    let a = lw.mul(l.damping, d1);
    let mut d = lw.sub(x, a);
    if sh.prop {
        let sq = match sh.prev_delta_t_sq {
            Some(v) => v,
            None => {
                let x = lw.mul(prev_dt, prev_dt);
                *sh.prev_delta_t_sq.insert(lw.name(x, "prev_delta_t_sq"))
            }
        };
        let (n, v, doc) = l.prop;
        let k = lw.k(n, v, doc);
        let x = lw.mul(k, sq);
        d = lw.sub(d, x);
    }
    lw.name(d, l.name)
}

/// d̂θ = Γ5 pr − Γ6 (p² − r²) + q̄Sc C_m0/Jy + gθ2 (α − θ) − gθ1 (θ̇ − q).
fn pitch(
    lw: &mut Lw,
    kin: &Kinematics,
    rates: &EulerRates,
    gains: &Gains,
    (k_g5, k_g6): (Option<V>, Option<V>),
) -> V {
    let [pr, qr, rr] = kin.rate;
    let p = &lw.m.plant;
    let m0_v = p.rho * p.chord * p.wing_area * p.aero.c_m_0 / (2.0 * p.jy);
    let pp = lw.mul(pr, pr);
    let rr2 = lw.mul(rr, rr);
    let prr = lw.mul(pr, rr);
    let prr = lw.name(prr, "pr");
    let diff = lw.sub(pp, rr2);
    let m0 = lw.knz("PITCH_MOMENT_0_OVER_VA2", m0_v, "ρ c S C_m0/(2 Jy).");
    let m0t = match m0 {
        Some(k) => lw.mul(k, kin.va2),
        None => ZERO,
    };
    let aoa_off = lw.sub(kin.alpha, kin.angle[1]);
    let d_theta1 = lw.sub(rates.dot[1], qr);
    let d_theta1 = lw.name(d_theta1, "d_theta1");
    let t1 = lw.kmul(k_g5, prr);
    let t2 = lw.kmul(k_g6, diff);
    let x = lw.sub_opt(t1, t2);
    let ga = lw.mul(gains.stiffness[1], aoa_off);
    let x = lw.sum(&[x, m0t, ga]);
    let a = lw.mul(gains.rate[1], d_theta1);
    let d = lw.sub(x, a);
    lw.name(d, "d_hat_theta")
}
