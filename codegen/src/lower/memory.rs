//! Controller memory and the hold logic: the last good command (the step's
//! effects). A stage declares the slots it needs ([`Lw::declare`]) and reads
//! one where it first needs it ([`Lw::prev`]); [`hold`] decides
//! whether this step is good: if so it stores every declared slot's new
//! value and returns the new command, else the step ends with the last good
//! command ([`Op::HoldUnless`]) and memory untouched.
use fsmc_runtime::Channel;

use super::builder::{Lw, V, ZERO};
use super::filters::AttitudeReference;
use super::inner::InnerLoop;
use super::kinematics::Kinematics;
use super::outer::OuterLoop;
use super::saturation::Saturated;
use crate::ir::*;

/// The memory [`hold`] owns: the "started" flag and the last good command.
pub struct CommandMemory {
    pub started: SlotId,
    pub thrust: SlotId,
    /// δa, δe, δr.
    pub surfaces: [SlotId; 3],
    pub throttle: SlotId,
    /// The six sliding-surface values, in [`Channel`] order.
    pub s: [SlotId; 6],
    /// φ_d, θ_d, ψ_d.
    pub attitude: [SlotId; 3],
}

/// Declares the command memory. Before the first good step the last good
/// command is thrust and surfaces clamped from 0 into their limits, throttle
/// 0 (motor off), surfaces and attitude reference 0.
pub fn declare(lw: &mut Lw) -> CommandMemory {
    let lim = lw.m.limits;
    let zero_in = |i: fsmc_dsl::model::Interval| fsmc_runtime::math::clamp(0.0, i.min, i.max);
    let started = lw.declare_slot(
        "started",
        Value::Bool(false),
        "True after the first good step.",
    );
    let thrust = lw.declare("thrust", zero_in(lim.thrust), "Last good thrust U1 [N].");
    let da = lw.declare(
        "delta_a",
        zero_in(lim.aileron),
        "Last good aileron δa [rad].",
    );
    let de = lw.declare(
        "delta_e",
        zero_in(lim.elevator),
        "Last good elevator δe [rad].",
    );
    let dr = lw.declare("delta_r", zero_in(lim.rudder), "Last good rudder δr [rad].");
    let throttle = lw.declare("delta_t", 0.0, "Last good throttle δt.");
    let s = Channel::ALL.map(|c| {
        lw.declare(
            &format!("s_{}", c.name()),
            0.0,
            "Last good sliding-surface value (logging).",
        )
    });
    let attitude = ["phi_d", "theta_d", "psi_d"].map(|n| {
        lw.declare(
            n,
            0.0,
            "Last good attitude reference tracked by the inner loop [rad].",
        )
    });
    CommandMemory {
        started,
        thrust,
        surfaces: [da, de, dr],
        throttle,
        s,
        attitude,
    }
}

/// Hold logic: the step is good when its input was and every raw result is
/// finite; then every declared slot takes its new value, else its old one.
/// Emits the stores and the command.
pub fn hold(
    lw: &mut Lw,
    mem: &CommandMemory,
    kin: &Kinematics,
    outer: &OuterLoop,
    refs: &AttitudeReference,
    inner: &InnerLoop,
    sat: &Saturated,
) {
    lw.block(
        "Hold the last good command when the input or any raw result is unusable \
         (x − x is 0 for finite x, NaN for ±∞ and NaN)",
    );
    let mut checks = vec![
        sat.thrust_raw,
        inner.raw[0],
        inner.raw[1],
        inner.raw[2],
        sat.throttle_raw,
    ];
    checks.extend_from_slice(&outer.s);
    checks.extend_from_slice(&inner.s);
    checks.extend(refs.angle.iter().map(|r| r.value));
    // x − x is +0 for every finite x and NaN for ±∞ and NaN, so a sum of
    // them is 0 exactly when every check is finite: one comparison instead
    // of one per value. Summed as a balanced tree (a shorter chain).
    let mut zeros: Vec<V> = checks.into_iter().map(|x| lw.sub(x, x)).collect();
    while zeros.len() > 1 {
        zeros = zeros
            .chunks(2)
            .map(|p| {
                if p.len() == 2 {
                    lw.add(p[0], p[1])
                } else {
                    p[0]
                }
            })
            .collect();
    }
    let finite = lw.bin(BinOp::Eq, zeros[0], ZERO);
    let finite = lw.name(finite, "finite");
    let ok = lw.and(kin.input_ok, finite);
    let ok = lw.name(ok, "good");

    lw.remember_output(mem.thrust, sat.thrust, OutputField::Thrust);
    let fields = [
        OutputField::DeltaA,
        OutputField::DeltaE,
        OutputField::DeltaR,
    ];
    for (i, field) in fields.into_iter().enumerate() {
        lw.remember_output(mem.surfaces[i], sat.surfaces[i], field);
    }
    lw.remember_output(mem.throttle, sat.throttle, OutputField::DeltaT);
    let s_all = [
        outer.s[0], outer.s[1], outer.s[2], inner.s[0], inner.s[1], inner.s[2],
    ];
    for (i, c) in Channel::ALL.iter().enumerate() {
        lw.remember_output(mem.s[i], s_all[i], OutputField::Surface(*c));
    }
    for i in 0..3 {
        let field = OutputField::AttitudeReference(i as u8);
        lw.remember_output(mem.attitude[i], refs.angle[i].value, field);
    }

    // Held: the step ends here, memory untouched, and returns each output
    // from the slot that remembers it.
    let mut held = Vec::new();
    let mut stores: Vec<(SlotId, V)> = Vec::new();
    let mut outputs: Vec<(OutputField, V)> = Vec::new();
    let cells = lw.cells.clone();
    for cell in cells.iter().filter(|c| c.slot != mem.started) {
        let Some(next) = cell.next else {
            let name = lw.prog.slot(cell.slot).name.clone();
            lw.internal(format!("memory slot {name} declared but never remembered"));
            continue;
        };
        if let Some(field) = cell.output {
            held.push((field, cell.slot));
            outputs.push((field, next));
        }
        stores.push((cell.slot, next));
    }
    stores.push((mem.started, Operand::Bool(true)));
    outputs.push((OutputField::Held, Operand::Bool(false)));
    lw.prog.held = held;
    lw.hold_unless(ok);

    lw.block("Remember this step");
    for (s, v) in stores {
        lw.store(s, v);
    }
    for (f, v) in outputs {
        lw.output(f, v);
    }
}
