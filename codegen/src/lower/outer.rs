//! The outer (position) loop, docs/model.md §3.1–§3.2: NED position surfaces,
//! the aerodynamic disturbance estimate d̂ and the force demand
//! `U_i = m (a_d,i − c_i ė_i) − d̂_i − k_i σ(s_i)`.
use fsmc_dsl::model::Allocation;

use super::builder::{Lw, Vec3, V, ZERO};
use super::kinematics::{Kinematics, POSITION_CHANNELS};
use super::memory::CommandMemory;
use super::surface::SurfaceState;
use super::switching::axis_word;
use super::LowerError;
use crate::ir::*;

/// What the outer loop hands on.
pub struct OuterLoop {
    /// Position surfaces s_x, s_y, s_z.
    pub s: Vec3,
    /// Force demand U (NED) [N].
    pub force: Vec3,
}

pub fn lower(
    lw: &mut Lw,
    kin: &Kinematics,
    mem: &CommandMemory,
    surf: &mut SurfaceState,
) -> Result<OuterLoop, LowerError> {
    let pos_fields = [StateField::Pn, StateField::Pe, StateField::Pd];
    let mut s = [ZERO; 3];
    let mut edot = [ZERO; 3];
    for (i, c) in POSITION_CHANNELS.into_iter().enumerate() {
        let n = c.name();
        lw.block(&format!(
            "{} position surface s = ė + c e (NED), docs/model.md §3.1",
            axis_word(c)
        ));
        let p = lw.st(pos_fields[i]);
        let pd = lw.reference(RefField::Position(i as u8));
        let e = lw.sub(p, pd);
        let e = lw.name(e, &format!("e_{n}"));
        let vd = lw.reference(RefField::Velocity(i as u8));
        let ed = lw.sub(kin.vel[i], vd);
        let ed = lw.name(ed, &format!("e_{n}_dot"));
        let started = lw.prev(mem.started);
        let (e, ed) = surf.inputs(lw, c, (e, ed), false, kin.dt, started);
        s[i] = surf.value(lw, c, e, ed);
        edot[i] = ed;
    }

    let opts = lw.m.options;
    // Allocation lift inverts the aerodynamics itself: d̂ would count them twice.
    let dhat = if opts.compensate.position && opts.allocation != Allocation::Lift {
        Some(disturbance(lw, kin, mem))
    } else {
        None
    };

    let mut force = [ZERO; 3];
    for (i, c) in POSITION_CHANNELS.into_iter().enumerate() {
        let n = c.name();
        lw.block(&format!(
            "{} force U_{n} = m (a_d − c ė) − d̂ − k σ(s), docs/model.md §3.2 (eqs. 4.31–4.34 corrected)",
            axis_word(c)
        ));
        let ad = lw.reference(RefField::Acceleration(i as u8));
        let slope = lw.slope(c);
        let ce = lw.mul(slope, edot[i]);
        let acc = lw.sub(ad, ce);
        let acc = match surf.feedforward(lw, c) {
            Some(x) => lw.sub(acc, x),
            None => acc,
        };
        let mass = lw.mass();
        let ueq = lw.mul(mass, acc);
        let ueq = match dhat {
            Some(d) => lw.sub(ueq, d[i]),
            None => ueq,
        };
        let ueq = lw.name(ueq, &format!("u_{n}_eq"));
        let started = lw.prev(mem.started);
        let sw = surf.switching(lw, c, s[i], kin.dt, started)?;
        let k = lw.gain(c);
        let ks = lw.mul(k, sw);
        let ui = lw.sub(ueq, ks);
        force[i] = lw.name(ui, &format!("u_{n}"));
    }
    Ok(OuterLoop { s, force })
}

/// d̂ = R f_aero: the aerodynamic force in NED with the previous surfaces
/// (docs/model.md §2, eq. 4.14 corrected).
fn disturbance(lw: &mut Lw, kin: &Kinematics, mem: &CommandMemory) -> Vec3 {
    lw.block("Position disturbance estimate d̂: aerodynamic force in NED with the previous surfaces (docs/model.md §2, eq. 4.14 corrected)");
    let k = lw.half_rho_s();
    let x = lw.mul(k, kin.va2);
    let qbar_s = lw.name(x, "qbar_s");
    let p = &lw.m.plant;
    let (aero, hc, hb) = (p.aero, 0.5 * p.chord, 0.5 * p.span);
    let [prev_da, prev_de, prev_dr] = mem.surfaces.map(|s| lw.prev(s));
    let [pr, qr, rr] = kin.rate;
    let (alpha, beta) = (kin.alpha, kin.beta);
    let (sa, ca) = lw.sincos(alpha, "alpha");
    // c/(2 Va) q and b/(2 Va) p, r
    let clq = lw.knz("C_L_Q_HALF_C", aero.c_l_q * hc, "C_Lq c/2 [m].");
    let cdq = lw.knz("C_D_Q_HALF_C", aero.c_d_q * hc, "C_Dq c/2 [m].");
    let cyp = lw.knz("C_Y_P_HALF_B", aero.c_y_p * hb, "C_Yp b/2 [m].");
    let cyr = lw.knz("C_Y_R_HALF_B", aero.c_y_r * hb, "C_Yr b/2 [m].");
    let q_over_va = if clq.is_some() || cdq.is_some() {
        let x = lw.mul(qr, kin.inv_va);
        Some(lw.name(x, "q_over_va"))
    } else {
        None
    };
    let cl0 = lw.knz("C_L_0", aero.c_l_0, "Lift coefficient C_L0.");
    let cla = lw.knz("C_L_ALPHA", aero.c_l_alpha, "C_Lα [1/rad].");
    let clde = lw.knz("C_L_DELTA_E", aero.c_l_delta_e, "C_Lδe [1/rad].");
    let c_l = longitudinal(lw, cl0, [cla, clq, clde], alpha, q_over_va, prev_de);
    let c_l = lw.name(c_l, "c_lift");
    let cd0 = lw.knz("C_D_0", aero.c_d_0, "Drag coefficient C_D0.");
    let cda = lw.knz("C_D_ALPHA", aero.c_d_alpha, "C_Dα [1/rad].");
    let cdde = lw.knz("C_D_DELTA_E", aero.c_d_delta_e, "C_Dδe [1/rad].");
    let c_d = longitudinal(lw, cd0, [cda, cdq, cdde], alpha, q_over_va, prev_de);
    let c_d = lw.name(c_d, "c_drag");
    let cy0 = lw.knz("C_Y_0", aero.c_y_0, "Side-force coefficient C_Y0.");
    let cyb = lw.knz("C_Y_BETA", aero.c_y_beta, "C_Yβ [1/rad].");
    let cyda = lw.knz("C_Y_DELTA_A", aero.c_y_delta_a, "C_Yδa [1/rad].");
    let cydr = lw.knz("C_Y_DELTA_R", aero.c_y_delta_r, "C_Yδr [1/rad].");
    let rate_part = if cyp.is_some() || cyr.is_some() {
        let x = lw.lin(None, &[(cyp, pr), (cyr, rr)]);
        lw.mul(x, kin.inv_va)
    } else {
        ZERO
    };
    let c_y = lw.lin(cy0, &[(cyb, beta), (cyda, prev_da), (cydr, prev_dr)]);
    let c_y = lw.sum(&[c_y, rate_part]);
    let c_y = lw.name(c_y, "c_side");
    // body force / q̄S: [−cα C_D + sα C_L, C_Y, −sα C_D − cα C_L]
    let a1 = lw.mul(ca, c_d);
    let a1 = lw.neg(a1);
    let a2 = lw.mul(sa, c_l);
    let fxb = lw.add(a1, a2);
    let fxb = lw.mul(qbar_s, fxb);
    let fxb = lw.name(fxb, "f_aero_x");
    let fyb = lw.mul(qbar_s, c_y);
    let fyb = lw.name(fyb, "f_aero_y");
    let a1 = lw.mul(sa, c_d);
    let a1 = lw.neg(a1);
    let a2 = lw.mul(ca, c_l);
    let fzb = lw.sub(a1, a2);
    let fzb = lw.mul(qbar_s, fzb);
    let fzb = lw.name(fzb, "f_aero_z");
    lw.mat_vec3(&kin.rot, [fxb, fyb, fzb], ["d_hat_x", "d_hat_y", "d_hat_z"])
}

/// `C_0 + C_α α + C_q (c/2Va) q + C_δe δe` (lift or drag), dropping zero terms.
fn longitudinal(
    lw: &mut Lw,
    c0: Option<V>,
    [ca, cq, cde]: [Option<V>; 3],
    alpha: V,
    q_over_va: Option<V>,
    de: V,
) -> V {
    let mut terms = vec![(ca, alpha), (cde, de)];
    if let Some(qv) = q_over_va {
        terms.insert(1, (cq, qv));
    }
    terms.retain(|(c, _)| c.is_some());
    lw.lin(c0, &terms)
}
