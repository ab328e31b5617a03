//! Allocation: the outer loop's force demand U (NED) becomes the thrust U1
//! and the raw attitude references φ_d, θ_d, ψ_d the inner loop tracks.
//! One file per allocation; see "Adding an allocation" in [`super`].
use fsmc_dsl::model::Allocation;

use super::builder::{Lw, Vec3, V};
use super::kinematics::Kinematics;
use super::memory::CommandMemory;
use super::outer::OuterLoop;
use super::LowerError;
use crate::ir::*;

pub mod lift;
pub mod thesis;

/// What every allocation reads.
pub struct Context<'a> {
    pub kin: &'a Kinematics,
    pub outer: &'a OuterLoop,
    /// The previous continuous heading reference (ψ before the first good step).
    pub psi_prev: V,
}

/// What every allocation returns.
pub struct Allocated {
    /// U1 before saturation [N].
    pub thrust_raw: V,
    /// φ_d, θ_d, ψ_d before the reference filters [rad]; ψ_d continuous.
    pub raw: Vec3,
    /// U1 is already within the thrust limits (saturation need not clamp it again).
    pub saturated: bool,
}

/// One allocation law.
pub trait AllocationLaw {
    fn lower(&self, lw: &mut Lw, cx: &Context) -> Result<Allocated, LowerError>;
}

/// The allocation's memory: the continuous heading reference, shared by all
/// allocations, and the law's own.
pub struct AllocationMemory {
    psi_d_raw: SlotId,
    law: Box<dyn AllocationLaw>,
    /// `allocation_filter`: the smoothed U1, φ_d, θ_d, ψ_d.
    smoothed: Option<[SlotId; 4]>,
}

/// Declares the heading memory and the chosen law's.
pub fn declare(lw: &mut Lw) -> AllocationMemory {
    let psi_d_raw = lw.declare(
        "psi_d_raw",
        0.0,
        "Last unfiltered, unwrapped heading reference ψ_d [rad] (docs/model.md §3.3).",
    );
    let law: Box<dyn AllocationLaw> = match lw.m.options.allocation {
        Allocation::Thesis => Box::new(thesis::Thesis),
        Allocation::Lift => Box::new(lift::Lift::declare(lw)),
    };
    let smoothed = lw.m.options.allocation_filter.map(|_| {
        ["thrust", "phi_d", "theta_d", "psi_d"].map(|n| {
            lw.declare(
                &format!("allocation_filter_{n}"),
                0.0,
                "Allocation filter state: the low-passed allocation output (docs/model.md §3.5).",
            )
        })
    });
    AllocationMemory {
        psi_d_raw,
        law,
        smoothed,
    }
}

pub fn lower(
    lw: &mut Lw,
    mem: &AllocationMemory,
    kin: &Kinematics,
    outer: &OuterLoop,
    cmd: &CommandMemory,
) -> Result<Allocated, LowerError> {
    let started = lw.prev(cmd.started);
    let prev = lw.prev(mem.psi_d_raw);
    let psi_prev = lw.select(started, prev, kin.angle[2]);
    let psi_prev = lw.name(psi_prev, "psi_d_prev");
    let cx = Context {
        kin,
        outer,
        psi_prev,
    };
    let mut out = mem.law.lower(lw, &cx)?;
    lw.remember(mem.psi_d_raw, out.raw[2]);
    if let (Some(slots), Some(omega)) = (mem.smoothed, lw.m.options.allocation_filter) {
        smooth(lw, &mut out, slots, omega, kin.dt, started);
    }
    Ok(out)
}

/// `allocation_filter ω`: U1 and the raw φ_d, θ_d, ψ_d through a first-order
/// low-pass, `x₁ = x + (x₀ − x) e^(−ω dt)`, starting at the first good step's
/// values (docs/model.md §3.5). Noise that reaches the allocation through the
/// attitude, the air data or the force demand then reaches the thrust and the
/// reference filters' acceleration rolled off. A convex combination of values
/// within the thrust limits stays within them.
fn smooth(lw: &mut Lw, out: &mut Allocated, slots: [SlotId; 4], omega: f64, dt: V, started: V) {
    lw.block("Allocation filter: U1, φ_d, θ_d, ψ_d low-passed, x1 = x + (x0 − x) exp(−ω dt) (docs/model.md §3.5)");
    let decay = lw.decay(
        "NEG_ALLOCATION_FILTER_OMEGA",
        omega,
        "−ω of the allocation filter [rad/s].",
        dt,
        "allocation_filter_decay",
    );
    let values = [out.thrust_raw, out.raw[0], out.raw[1], out.raw[2]];
    let names = [
        "thrust_smoothed",
        "phi_d_smoothed",
        "theta_d_smoothed",
        "psi_d_smoothed",
    ];
    let smoothed: [V; 4] =
        std::array::from_fn(|j| lw.low_pass(slots[j], values[j], decay, started, false, names[j]));
    out.thrust_raw = smoothed[0];
    out.raw = [smoothed[1], smoothed[2], smoothed[3]];
}

/// ψ_d made continuous: `ψ_prev + wrap_pi(ψ_raw − ψ_prev)` (no float→int
/// conversion).
pub fn continuous_heading(lw: &mut Lw, cx: &Context, raw: V) -> V {
    let d = lw.sub(raw, cx.psi_prev);
    let d = lw.un(UnOp::WrapPi, d);
    lw.add(cx.psi_prev, d)
}
