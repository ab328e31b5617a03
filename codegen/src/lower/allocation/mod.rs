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
}

/// Declares the heading memory and the chosen law's.
pub fn declare(lw: &mut Lw) -> AllocationMemory {
    let psi_d_raw = lw.declare(
        "psi_d_raw",
        Ty::F64,
        0.0,
        "Last unfiltered, unwrapped heading reference ψ_d [rad] (docs/model.md §3.3).",
    );
    let law: Box<dyn AllocationLaw> = match lw.m.options.allocation {
        Allocation::Thesis => Box::new(thesis::Thesis),
        Allocation::Lift => Box::new(lift::Lift::declare(lw)),
    };
    AllocationMemory { psi_d_raw, law }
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
    let out = mem.law.lower(lw, &cx)?;
    lw.remember(mem.psi_d_raw, out.raw[2]);
    Ok(out)
}

/// ψ_d made continuous: `ψ_prev + wrap_pi(ψ_raw − ψ_prev)` (no float→int
/// conversion).
pub fn continuous_heading(lw: &mut Lw, cx: &Context, raw: V) -> V {
    let d = lw.sub(raw, cx.psi_prev);
    let d = lw.un(UnOp::WrapPi, d);
    lw.add(cx.psi_prev, d)
}
