//! Saturation after the law and the throttle (docs/model.md §3.6, Table 4.2).
use super::allocation::Allocated;
use super::builder::{Lw, Vec3, ONE, V, ZERO};
use super::inner::{InnerLoop, ACTUATOR_NAMES, CHANNELS};
use super::kinematics::Kinematics;
use crate::ir::*;

/// The command before the hold logic.
pub struct Saturated {
    pub thrust_raw: V,
    pub thrust: V,
    /// δa, δe, δr within their limits.
    pub surfaces: Vec3,
    pub throttle_raw: V,
    pub throttle: V,
}

pub fn lower(lw: &mut Lw, kin: &Kinematics, alloc: &Allocated, inner: &InnerLoop) -> Saturated {
    lw.comment("Saturation after the law (docs/model.md §3.6, Table 4.2)");
    let thrust = if alloc.saturated {
        alloc.thrust_raw
    } else {
        let (tmin, tmax) = lw.thrust_limits();
        let x = lw.clamp(alloc.thrust_raw, tmin, tmax);
        lw.name(x, "thrust")
    };
    let mut surfaces = [ZERO; 3];
    for (i, ch) in CHANNELS.iter().enumerate() {
        let lim = (ch.limits)(&lw.m.limits);
        let lo = lw.k(
            &format!("{}_MIN", ch.limit),
            lim.min,
            "Deflection limit, lower [rad].",
        );
        let hi = lw.k(
            &format!("{}_MAX", ch.limit),
            lim.max,
            "Deflection limit, upper [rad].",
        );
        let x = lw.clamp(inner.raw[i], lo, hi);
        surfaces[i] = lw.name(x, ACTUATOR_NAMES[i]);
    }
    lw.comment("Throttle from thrust, inverse propeller law δt = √(2 U1/(ρ S_prop C_prop) + Va²)/k_motor, clamped to [0, 1]");
    let p = &lw.m.plant;
    let (two_over, inv_km) = (2.0 / (p.rho * p.s_prop * p.c_prop), 1.0 / p.k_motor);
    let k = lw.k(
        "TWO_OVER_RHO_SPROP_CPROP",
        two_over,
        "2/(ρ S_prop C_prop) [m²/(N s²)·m²].",
    );
    let x = lw.mul(k, thrust);
    let x = lw.add(x, kin.va2);
    let x = lw.bin(BinOp::Max, x, ZERO);
    let x = lw.sqrt(x);
    let km = lw.k("INV_K_MOTOR", inv_km, "1/k_motor [s/m].");
    let dtr = lw.mul(x, km);
    let throttle_raw = lw.name(dtr, "delta_t_raw");
    let dtc = lw.clamp(throttle_raw, ZERO, ONE);
    let throttle = lw.name(dtc, "delta_t");
    Saturated {
        thrust_raw: alloc.thrust_raw,
        thrust,
        surfaces,
        throttle_raw,
        throttle,
    }
}
