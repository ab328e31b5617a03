//! Reference filters (docs/model.md §3.5): critically damped,
//! `ẍ = ω²(u − x) − 2ω ẋ`, advanced over dt by the exact solution with the
//! raw reference held over the step. Without filters the raw references are
//! tracked with zero derivatives.
use fsmc_dsl::model::ReferenceDerivatives;

use super::allocation::Allocated;
use super::builder::{Lw, V, ZERO};
use super::inner::ANGLE_NAMES;
use super::kinematics::Kinematics;
use super::memory::CommandMemory;
use crate::ir::*;

/// The filter memory: the rate of each filter, φ θ ψ. Its angle is the
/// attitude reference the hold logic keeps anyway
/// ([`CommandMemory::attitude`]), so it is not stored twice.
pub struct FilterMemory {
    rate: Option<[SlotId; 3]>,
}

/// One attitude reference and its derivatives (0 without filters).
#[derive(Clone, Copy)]
pub struct Tracked {
    pub value: V,
    pub rate: V,
    pub accel: V,
}

/// φ_d, θ_d, ψ_d as the inner loop tracks them.
pub struct AttitudeReference {
    pub angle: [Tracked; 3],
}

pub fn declare(lw: &mut Lw) -> FilterMemory {
    let rate = match lw.m.options.reference_derivatives {
        ReferenceDerivatives::Zero => None,
        ReferenceDerivatives::Filter { .. } => Some(ANGLE_NAMES.map(|a| {
            lw.declare(
                &format!("filter_{a}_rate"),
                0.0,
                "Reference filter state: rate [rad/s] (docs/model.md §3.5); the angle is the attitude reference.",
            )
        })),
    };
    FilterMemory { rate }
}

pub fn lower(
    lw: &mut Lw,
    mem: &FilterMemory,
    kin: &Kinematics,
    alloc: &Allocated,
    cmd: &CommandMemory,
) -> AttitudeReference {
    let raw = alloc.raw;
    let (ReferenceDerivatives::Filter { omega }, Some(rate)) =
        (lw.m.options.reference_derivatives, mem.rate)
    else {
        return AttitudeReference {
            angle: raw.map(|value| Tracked {
                value,
                rate: ZERO,
                accel: ZERO,
            }),
        };
    };
    lw.block("Critically damped reference filters, exact over dt (docs/model.md §3.5): x1 = u + (e0 + k dt) E, v1 = (v0 − ω k dt) E");
    let dt = kin.dt;
    // Constants and exp(−ω dt) once per distinct ω; an angle whose ω differs
    // from φ's gets its own, suffixed with its name.
    let mut per_omega: Vec<(u64, [V; 3], V)> = Vec::new();
    let mut params = [[ZERO; 3]; 3];
    let mut decay = [ZERO; 3];
    for i in 0..3 {
        let w = omega[i];
        if let Some((_, k, e)) = per_omega.iter().find(|(b, _, _)| *b == w.to_bits()) {
            (params[i], decay[i]) = (*k, *e);
            continue;
        }
        let (sfx, reg) = if per_omega.is_empty() {
            (String::new(), "filter_decay".to_string())
        } else {
            let a = ANGLE_NAMES[i];
            (
                format!("_{}", a.to_uppercase()),
                format!("filter_decay_{a}"),
            )
        };
        let k_om = lw.k(
            &format!("OMEGA{sfx}"),
            w,
            "Reference-filter natural frequency ω [rad/s].",
        );
        let k_om2 = lw.k(&format!("OMEGA_SQ{sfx}"), w * w, "ω² [1/s²].");
        let k_2om = lw.k(&format!("TWO_OMEGA{sfx}"), 2.0 * w, "2ω [1/s].");
        let e = lw.decay(&format!("NEG_OMEGA{sfx}"), w, "−ω [rad/s].", dt, &reg);
        let k = [k_om, k_om2, k_2om];
        per_omega.push((w.to_bits(), k, e));
        (params[i], decay[i]) = (k, e);
    }
    let started = lw.prev(cmd.started);
    let mut angle = [Tracked {
        value: ZERO,
        rate: ZERO,
        accel: ZERO,
    }; 3];
    for i in 0..3 {
        let [k_om, k_om2, k_2om] = params[i];
        let e = decay[i];
        let an = ANGLE_NAMES[i];
        let u = raw[i];
        let (px, pv) = (lw.prev(cmd.attitude[i]), lw.prev(rate[i]));
        let x0 = lw.select(started, px, u);
        let x0 = lw.name(x0, &format!("{an}_f0"));
        let v0 = lw.select(started, pv, ZERO);
        let v0 = lw.name(v0, &format!("{an}_f0_rate"));
        let e0 = lw.sub(x0, u);
        let e0 = lw.name(e0, &format!("{an}_f0_err"));
        let oe = lw.mul(k_om, e0);
        let kk = lw.add(v0, oe);
        let kdt = lw.mul(kk, dt);
        let kdt = lw.name(kdt, &format!("{an}_k_dt"));
        let s = lw.add(e0, kdt);
        let s = lw.mul(s, e);
        let x1 = lw.add(u, s);
        let x1 = lw.name(x1, &format!("{an}_d"));
        let okd = lw.mul(k_om, kdt);
        let vv = lw.sub(v0, okd);
        let v1 = lw.mul(vv, e);
        let v1 = lw.name(v1, &format!("{an}_d_dot"));
        let d = lw.sub(u, x1);
        let a1 = lw.mul(k_om2, d);
        let a2 = lw.mul(k_2om, v1);
        let acc = lw.sub(a1, a2);
        let acc = lw.name(acc, &format!("{an}_d_ddot"));
        lw.remember(rate[i], v1);
        angle[i] = Tracked {
            value: x1,
            rate: v1,
            accel: acc,
        };
    }
    AttitudeReference { angle }
}
