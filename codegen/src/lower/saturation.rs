//! Saturation after the law, the commanded-rate limits, and the throttle
//! (docs/model.md §3.6, Table 4.2).
use super::allocation::Allocated;
use super::builder::{Lw, Vec3, ONE, V, ZERO};
use super::inner::{InnerLoop, ACTUATOR_NAMES, CHANNELS};
use super::kinematics::Kinematics;
use super::memory::CommandMemory;
use crate::ir::*;

/// The command before the hold logic.
pub struct Saturated {
    /// δa, δe, δr as the laws asked for them.
    pub surfaces_raw: Vec3,
    pub thrust_raw: V,
    pub thrust: V,
    /// δa, δe, δr within their limits and rate limits.
    pub surfaces: Vec3,
    pub throttle_raw: V,
    pub throttle: V,
}

pub fn lower(
    lw: &mut Lw,
    kin: &Kinematics,
    alloc: &Allocated,
    inner: &InnerLoop,
    mem: &CommandMemory,
) -> Saturated {
    lw.block("Saturation after the law (docs/model.md §3.6, Table 4.2)");
    let thrust = if alloc.saturated {
        alloc.thrust_raw
    } else {
        let (tmin, tmax) = lw.thrust_limits();
        let x = lw.clamp(alloc.thrust_raw, tmin, tmax);
        lw.name(x, "thrust")
    };
    let rates = lw.m.rate_limits;
    let thrust = match rates.thrust {
        Some(r) => rate_limited(
            lw, kin, mem, mem.thrust, thrust, r, "THRUST", "thrust", "N/s",
        ),
        None => thrust,
    };
    let mut surfaces = [ZERO; 3];
    for (i, ch) in CHANNELS.iter().enumerate() {
        let lim = (ch.limits)(&lw.m.limits);
        let lo = lw.limit(
            &format!("{}_MIN", ch.limit),
            lim.min,
            false,
            "Deflection limit, lower [rad].",
        );
        let hi = lw.limit(
            &format!("{}_MAX", ch.limit),
            lim.max,
            true,
            "Deflection limit, upper [rad].",
        );
        let x = lw.clamp(inner.raw[i], lo, hi);
        let x = lw.name(x, ACTUATOR_NAMES[i]);
        surfaces[i] = match rates.surfaces()[i] {
            Some(r) => {
                let n = ACTUATOR_NAMES[i];
                rate_limited(lw, kin, mem, mem.surfaces[i], x, r, ch.limit, n, "rad/s")
            }
            None => x,
        };
    }
    lw.block("Throttle from thrust, inverse propeller law δt = √(2 U1/(ρ S_prop C_prop) + Va²)/k_motor, clamped to [0, 1]");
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
        surfaces_raw: inner.raw,
        thrust_raw: alloc.thrust_raw,
        thrust,
        surfaces,
        throttle_raw,
        throttle,
    }
}

/// `x` moved from the last good command by at most `rate · dt`:
/// `clamp(x, prev − rate dt, prev + rate dt)` (docs/model.md §3.6). The first
/// good step is not limited: the actuator starts where it is first sent.
/// Both ends lie within the position limits, so the result does too.
#[allow(clippy::too_many_arguments)]
fn rate_limited(
    lw: &mut Lw,
    kin: &Kinematics,
    mem: &CommandMemory,
    slot: crate::ir::SlotId,
    x: V,
    rate: f64,
    stem: &str,
    name: &str,
    unit: &str,
) -> V {
    lw.block(&format!(
        "Rate limit: {name} moves at most {rate} {unit} from the last good command (docs/model.md §3.6)"
    ));
    let k = lw.k(
        &format!("{stem}_RATE_LIMIT"),
        rate,
        &format!("Largest commanded rate of change [{unit}]."),
    );
    let step = lw.mul(k, kin.dt);
    let prev = lw.prev(slot);
    let lo = lw.sub(prev, step);
    let hi = lw.add(prev, step);
    let y = lw.clamp(x, lo, hi);
    let started = lw.prev(mem.started);
    let y = lw.select(started, y, x);
    lw.name(y, &format!("{name}_rate_limited"))
}
