//! Lowering: the control law of `docs/model.md` §3, written once, from a checked
//! [`Model`] to a straight-line [`Program`].
//!
//! Design choices (documented here because every backend inherits them):
//! * Every plant-derived coefficient is folded at lowering time into a named
//!   constant (folded in f64 from the spec's numbers, kept exact in the IR
//!   and rounded once to the program's precision when a backend reads it);
//!   terms whose coefficient is exactly 0 are dropped.
//! * The program names no target language: values get domain names (a
//!   backend renames any its language reserves), blocks are explicit
//!   (`Lw::block`), booleans are typed.
//! * `Va` is clamped into the airspeed envelope before anything uses it
//!   (§3.0), also for the throttle law.
//! * Reference filters (§3.5) are critically damped, `ẍ = ω²(u − x) − 2ω ẋ`,
//!   advanced over `dt` by the *exact* solution with the newest raw reference
//!   held over the step: `x₁ = u + (e₀ + k dt) E`, `ẋ₁ = (ẋ₀ − ω k dt) E` with
//!   `e₀ = x₀ − u`, `k = ẋ₀ + ω e₀`, `E = exp(−ω dt)`. Stable and exact for
//!   any `dt > 0`; one `exp` per step shared by the three filters.
//! * Input validation: every state and reference field and `dt` must satisfy
//!   `|v| ≤ bound` (false for NaN/±∞), `dt > 0`, with the bounds of
//!   [`InputBounds`]. If that fails, or any raw command or surface value is
//!   non-finite, the step returns the last good command with `held = true`
//!   and leaves all memory untouched. Before the first good step the "last
//!   good command" is: thrust `clamp(0, thrust limits)`, surfaces
//!   `clamp(0, limits)`, throttle 0 (motor off), surfaces and attitude
//!   reference 0.
//! * ψ_d is made continuous as `ψ_prev + wrap_pi(ψ_raw − ψ_prev)` (no
//!   float→int conversion); before the first good step ψ_prev is the
//!
//! # Stages
//! The law is lowered in the order it runs, one module per stage; each stage
//! takes the typed results of the ones before it and returns its own:
//!
//! | stage | module | returns |
//! |---|---|---|
//! | input validation, air data, attitude, R, NED velocity | `kinematics` | `kinematics::Kinematics` |
//! | position surfaces, d̂, force demand (§3.1, §3.2) | `outer` | `outer::OuterLoop` |
//! | force → thrust and attitude references (§3.3, §3.4) | `allocation` | `allocation::Allocated` |
//! | reference filters (§3.5) | `filters` | `filters::AttitudeReference` |
//! | Euler rates, design gains, d̂φθψ, attitude laws (§3.5) | `inner` | `inner::InnerLoop` |
//! | saturation, rate limits and throttle (§3.6) | `saturation` | `saturation::Saturated` |
//! | integral and switch-filter memory of the surfaces (§3.1) | `surface` | — (memory) |
//! | hold logic and memory (the step's effects) | `memory` | — |
//!
//! Memory is declared by the stage that owns it (`builder::Lw::declare`),
//! read where the law first needs it (`builder::Lw::prev`), given its next
//! value by its stage (`builder::Lw::remember`), and stored by
//! `memory::hold`, which keeps every declared slot unchanged when the step
//! holds and reports a slot that no stage remembered as an internal error.
//! Constants that several stages use are declared once, in `constants`;
//! a second declaration of a name with another value is an internal error.
//!
//! After lowering, `prune` drops what nothing uses and `schedule` reorders
//! the blocks for the machine (input validation next to the hold that reads
//! it, cheap blocks after the calls they do not feed); no operation changes.
//!
//! # Adding an allocation
//! One new file and one match arm: write `allocation/<name>.rs` with a type
//! that implements `allocation::AllocationLaw` (its `declare` adds any memory
//! it needs, its `lower` turns the force demand into thrust and raw attitude
//! references), add the variant to `fsmc_dsl::model::Allocation`, and add its
//! arm to `allocation::declare`:
//! ```text
//!      match lw.m.options.allocation {
//!          Allocation::Thesis => Box::new(thesis::Thesis),
//!          Allocation::Lift => Box::new(lift::Lift::declare(lw)),
//! +        Allocation::Vectored => Box::new(vectored::Vectored::declare(lw)),
//!      }
//! ```
use std::fmt;

use fsmc_dsl::model::{Allocation, Model, RollReference, SwitchingLaw};

use crate::ir::*;
use builder::Lw;

mod allocation;
mod builder;
mod constants;
mod filters;
mod inner;
mod kinematics;
mod memory;
mod outer;
mod saturation;
mod schedule;
mod surface;
pub(crate) mod switching;

pub use switching::complementary;

/// Bounds beyond which an input is "absurd" and the step holds its command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputBounds {
    /// State and reference positions [m].
    pub position: f64,
    /// Velocities [m/s], reference accelerations [m/s²], airspeed [m/s].
    pub velocity: f64,
    /// φ, θ, ψ, α, β and the roll reference [rad] (ψ may wind up).
    pub angle: f64,
    /// Body rates [rad/s].
    pub rate: f64,
    /// Largest step [s].
    pub dt: f64,
}

/// The bounds every lowered controller uses.
pub const INPUT_BOUNDS: InputBounds = InputBounds {
    position: 1.0e7,
    velocity: 1.0e4,
    angle: 1.0e6,
    rate: 1.0e4,
    dt: 1.0e3,
};

/// Why a model cannot be lowered (the checker should have caught these).
#[derive(Clone, Debug, PartialEq)]
pub struct LowerError(pub String);

impl fmt::Display for LowerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot lower the model: {}", self.0)
    }
}

impl std::error::Error for LowerError {}

/// Lowers a checked model to its control-law program, in f64.
pub fn lower(model: &Model) -> Result<Program, LowerError> {
    lower_in(model, Precision::F64)
}

/// Lowers a checked model to its control-law program in `precision`. The
/// law is the same instruction for instruction; only the numbers differ,
/// each rounded once from its exact (f64-folded) value when a backend
/// reads it (`docs/precision.md`).
pub fn lower_in(model: &Model, precision: Precision) -> Result<Program, LowerError> {
    check(model)?;
    let mut lw = Lw::new(model);
    lw.prog.precision = precision;
    control_law(&mut lw)?;
    let mut prog = lw.finish()?;
    prune(&mut prog);
    schedule::schedule(&mut prog);
    // A valid spec can still fold to an overflow (e.g. `Jx 1e300` makes Γ
    // infinite, `omega 1e300` makes ω² infinite): such a controller could only
    // ever hold its command, so refuse it here, with the constant's name. The
    // test is on the number as the program's precision holds it: f32
    // overflows above 3.4e38, so `Jx 1e20` is refused in f32 only.
    let prec = precision.name();
    let finite = |x: f64| precision.round(x).is_finite();
    if let Some(c) = prog.consts.iter().find(|c| !finite(c.value)) {
        return Err(LowerError(format!(
            "constant {} = {} is not finite in {prec}: the spec's numbers overflow ({})",
            c.name, c.value, c.doc
        )));
    }
    let finite_table = |t: &Table| match &t.data {
        TableData::Numbers(v) => v.iter().all(|&x| finite(x)),
        TableData::Triangles(v) => v.iter().flatten().all(|&x| finite(x)),
    };
    if let Some(t) = prog.tables.iter().find(|t| !finite_table(t)) {
        return Err(LowerError(format!(
            "table {} has an entry not finite in {prec}: the spec's numbers overflow",
            t.name
        )));
    }
    Ok(prog)
}

/// What the checker guarantees but lowering relies on.
fn check(m: &Model) -> Result<(), LowerError> {
    if m.options.allocation == Allocation::Thesis
        && m.options.roll_reference == RollReference::CoordinatedTurn
    {
        return Err(LowerError(
            "roll_reference coordinated_turn needs allocation lift".into(),
        ));
    }
    for s in &m.surfaces {
        if let SwitchingLaw::Fuzzy { rule_base, .. } = &s.law {
            switching::validate_rule_base(rule_base)?;
        }
    }
    Ok(())
}

/// The whole step, stage by stage (docs/model.md §3).
fn control_law(lw: &mut Lw) -> Result<(), LowerError> {
    let mem = memory::declare(lw);
    let alloc = allocation::declare(lw);
    let filter = filters::declare(lw);
    let mut surf = surface::declare(lw);
    let airspeed = kinematics::declare(lw);
    lw.declare_shared();
    let input_ok = kinematics::input_ok(lw);
    let kin = kinematics::lower(lw, input_ok, &airspeed, mem.started);
    let outer = outer::lower(lw, &kin, &mem, &mut surf)?;
    let allocated = allocation::lower(lw, &alloc, &kin, &outer, &mem)?;
    let refs = filters::lower(lw, &filter, &kin, &allocated, &mem);
    let inner = inner::lower(lw, &kin, &refs, &mem, &mut surf)?;
    let sat = saturation::lower(lw, &kin, &allocated, &inner, &mem);
    let mut clipped = [None; 6];
    for i in 0..3 {
        clipped[3 + i] = Some((sat.surfaces_raw[i], sat.surfaces[i]));
    }
    surf.advance(lw, kin.dt, &clipped);
    memory::hold(lw, &mem, &kin, &outer, &refs, &inner, &sat);
    Ok(())
}

/// Makes the program the instructions at `order` (old indices, each at most
/// once, every definition before its uses) and renumbers the registers, so
/// instruction `i` defines `%i` again. Pruning and scheduling both end here.
fn rebuild(prog: &mut Program, order: &[usize]) {
    let mut map = vec![u32::MAX; prog.insts.len()];
    for (new, &old) in order.iter().enumerate() {
        map[old] = new as u32;
    }
    let mut old: Vec<Option<Inst>> = prog.insts.drain(..).map(Some).collect();
    prog.insts = order
        .iter()
        .map(|&i| {
            let mut inst = old[i].take().expect("each instruction placed once");
            inst.op = inst.op.map_operands(|o| match o {
                Operand::Reg(Reg(j)) => Operand::Reg(Reg(map[j as usize])),
                x => x,
            });
            inst
        })
        .collect();
}

/// Dead-code elimination: drops instructions and constants nothing uses,
/// renumbering registers.
fn prune(prog: &mut Program) {
    let n = prog.insts.len();
    let mut live = vec![false; n];
    for i in (0..n).rev() {
        if prog.insts[i].op.is_effect() {
            live[i] = true;
        }
        if live[i] {
            prog.insts[i].op.map_operands(|o| {
                if let Operand::Reg(Reg(j)) = o {
                    live[j as usize] = true;
                }
                o
            });
        }
    }
    // A dropped instruction's comment goes to the next kept one without one.
    let mut carry: Option<String> = None;
    for (i, inst) in prog.insts.iter_mut().enumerate() {
        if live[i] {
            if inst.comment.is_none() {
                inst.comment = carry.take();
            } else {
                carry = None;
            }
        } else if inst.comment.is_some() {
            carry = inst.comment.take();
        }
    }
    let kept: Vec<usize> = (0..n).filter(|&i| live[i]).collect();
    rebuild(prog, &kept);
    // Constants: keep only the used ones (also those a fuzzy call names).
    let mut used = vec![false; prog.consts.len()];
    for inst in &prog.insts {
        inst.op.map_operands(|o| {
            if let Operand::Const(ConstId(c)) = o {
                used[c as usize] = true;
            }
            o
        });
    }
    let mut cmap = vec![u32::MAX; prog.consts.len()];
    let mut consts = Vec::new();
    for (i, c) in prog.consts.drain(..).enumerate() {
        if used[i] {
            cmap[i] = consts.len() as u32;
            consts.push(c);
        }
    }
    prog.consts = consts;
    for inst in &mut prog.insts {
        inst.op = inst.op.map_operands(|o| match o {
            Operand::Const(ConstId(j)) => Operand::Const(ConstId(cmap[j as usize])),
            x => x,
        });
    }
}
