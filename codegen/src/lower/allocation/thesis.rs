//! Allocation A, the thesis's (docs/model.md §3.3, eq. 4.19 corrected):
//! thrust vectoring, lift treated as a disturbance.
use fsmc_dsl::model::RollReference;

use super::{continuous_heading, Allocated, AllocationLaw, Context};
use crate::ir::*;
use crate::lower::builder::{Lw, ZERO};
use crate::lower::LowerError;

pub struct Thesis;

impl AllocationLaw for Thesis {
    fn lower(&self, lw: &mut Lw, cx: &Context) -> Result<Allocated, LowerError> {
        lw.block("Allocation, thesis (docs/model.md §3.3, eq. 4.19 corrected): thrust magnitude and attitude references");
        let [ux, uy, uz] = cx.outer.force;
        let a = lw.mul(ux, ux);
        let b = lw.mul(uy, uy);
        let h2 = lw.add(a, b);
        let h2 = lw.name(h2, "u_horizontal_sq");
        let h = lw.sqrt(h2);
        let h = lw.name(h, "u_horizontal");
        let weight = lw.weight();
        let vz = lw.sub(weight, uz);
        let vz = lw.name(vz, "u_vertical");
        let vz2 = lw.mul(vz, vz);
        let s = lw.add(h2, vz2);
        let u1 = lw.sqrt(s);
        let u1 = lw.name(u1, "u1");
        lw.block("ψ_d = atan2(Uy, Ux), continuous, held while √(Ux² + Uy²) < 0.01 m g");
        let raw = lw.atan2(uy, ux);
        let raw = lw.name(raw, "psi_d_atan2");
        let unwrapped = continuous_heading(lw, cx, raw);
        let unwrapped = lw.name(unwrapped, "psi_d_unwrapped");
        let p = &lw.m.plant;
        let hold_force = 0.01 * p.mass * p.gravity;
        let hold = lw.k(
            "HEADING_HOLD_FORCE",
            hold_force,
            "Below this horizontal force ψ_d is held: 0.01 m g [N].",
        );
        let small = lw.bin(BinOp::Lt, h, hold);
        let psi_d = lw.select(small, cx.psi_prev, unwrapped);
        let psi_d = lw.name(psi_d, "psi_d_raw");
        let th = lw.atan2(vz, h);
        let th = lw.name(th, "theta_d_raw");
        let phi_d = match lw.m.options.roll_reference {
            RollReference::Trajectory => lw.reference(RefField::Roll),
            _ => ZERO,
        };
        Ok(Allocated {
            thrust_raw: u1,
            raw: [phi_d, th, psi_d],
            saturated: false,
        })
    }
}
