//! Instruction order for the machine. Lowering writes the law stage by stage
//! in the order of docs/model.md; this pass reorders it without changing a
//! single operation, so both backends still compute exactly the same values.
//!
//! Why: every `libm` call (`sin_cos`, `atan2`, `asin`, `exp`, …) clobbers all
//! floating-point registers, so every value alive across a call is spilled
//! to the stack and reloaded. Lowering order keeps values alive for long:
//! input validation reads all 26 inputs before the first `sin_cos` although
//! only the hold at the end needs the result; the airspeed block runs before
//! the attitude trigonometry it does not feed.
//!
//! The pass works on the law's *blocks* ([`Inst::block`], opened by the
//! stages with `Lw::block`); comments are only carried along with the code
//! they describe and never decide the order. Then:
//! * input reads (`x.phi`, `dt`) are not instructions of any block: each is
//!   placed right before its first use (generated code reads the field
//!   there; a comment one of them carried moves to the next instruction);
//! * a block without a call and without an effect that reads only inputs
//!   and constants (input validation, the airspeed clamp) moves down to just
//!   before the first block using one of its values: that lengthens no live
//!   range;
//! * any other block without a call and without an effect moves down past
//!   the blocks with calls that lie before its first user, to just after the
//!   last of those calls. Blocks that no call separates from their users
//!   keep their place, so the code still reads in the order of the law;
//! * no block moves past a block with a store or an output;
//! * blocks with calls and blocks with effects keep their order.
//!
//! Registers are renumbered afterwards (`super::rebuild`, as after pruning).
use crate::ir::*;

/// Reorders `prog.insts` as described in the module docs.
pub(super) fn schedule(prog: &mut Program) {
    let n = prog.insts.len();
    // Blocks of the non-input instructions, in order; input comments carried.
    let mut blocks: Vec<Vec<usize>> = Vec::new();
    let mut carry: Option<String> = None;
    let mut inputs = Vec::new();
    let mut current: Option<u32> = None;
    for i in 0..n {
        if matches!(prog.insts[i].op, Op::Input(_)) {
            if let Some(c) = prog.insts[i].comment.take() {
                carry = Some(join(carry.take(), c));
            }
            inputs.push(i);
            continue;
        }
        if let Some(c) = carry.take() {
            let own = prog.insts[i].comment.take();
            prog.insts[i].comment = Some(match own {
                Some(o) => join(Some(c), o),
                None => c,
            });
        }
        if current != Some(prog.insts[i].block) {
            current = Some(prog.insts[i].block);
            blocks.push(Vec::new());
        }
        blocks.last_mut().expect("pushed above").push(i);
    }
    let mut block_of = vec![usize::MAX; n];
    for (b, insts) in blocks.iter().enumerate() {
        for &i in insts {
            block_of[i] = b;
        }
    }
    // users[b]: the blocks that read a value of block b.
    let mut users = vec![Vec::new(); blocks.len()];
    for (b, insts) in blocks.iter().enumerate() {
        for &i in insts {
            for o in prog.insts[i].op.operands() {
                if let Operand::Reg(Reg(j)) = o {
                    let d = block_of[j as usize];
                    if d != usize::MAX && d != b && !users[d].contains(&b) {
                        users[d].push(b);
                    }
                }
            }
        }
    }
    let calls: Vec<bool> = blocks
        .iter()
        .map(|insts| insts.iter().any(|&i| is_call(&prog.insts[i].op)))
        .collect();
    let effect: Vec<bool> = blocks.iter().map(|insts| has_effect(prog, insts)).collect();
    // Blocks that read no other block's values (only inputs and constants).
    let mut leaf = vec![true; blocks.len()];
    for &u in users.iter().flatten() {
        leaf[u] = false;
    }
    // Sink, last block first, so each block moves below already placed ones.
    let mut order: Vec<usize> = (0..blocks.len()).collect();
    for b in (0..blocks.len()).rev() {
        if calls[b] || effect[b] {
            continue;
        }
        let at = order
            .iter()
            .position(|&x| x == b)
            .expect("every block is in order");
        let mut to = at + 1;
        while to < order.len() && !users[b].contains(&order[to]) && !effect[order[to]] {
            to += 1;
        }
        // A block that reads only inputs goes right before its first user
        // (moving it lengthens no live range); any other only past calls, and
        // no further than the last of them, so it stays as near its place in
        // the law as the registers allow.
        let dest = if leaf[b] {
            (to > at + 1).then_some(to - 1)
        } else {
            (at + 1..to).rev().find(|&k| calls[order[k]])
        };
        if let Some(k) = dest {
            order.remove(at);
            order.insert(k, b);
        }
    }
    // The new instruction order, each input read right before its first use.
    let mut placed = vec![false; n];
    let mut new_order = Vec::with_capacity(n);
    for &b in &order {
        for &i in &blocks[b] {
            for o in prog.insts[i].op.operands() {
                if let Operand::Reg(Reg(j)) = o {
                    let j = j as usize;
                    if matches!(prog.insts[j].op, Op::Input(_)) && !placed[j] {
                        placed[j] = true;
                        new_order.push(j);
                    }
                }
            }
            placed[i] = true;
            new_order.push(i);
        }
    }
    // Inputs nothing reads (pruned programs have none) keep a place at the end.
    new_order.extend(inputs.into_iter().filter(|&j| !placed[j]));
    super::rebuild(prog, &new_order);
    debug_assert!(is_topological(prog));
}

/// A call into `libm` or a fuzzy kernel (the register-clobbering kind).
fn is_call(op: &Op) -> bool {
    match op {
        Op::Un(u, _) => matches!(
            u,
            UnOp::Sin | UnOp::Cos | UnOp::Asin | UnOp::Tanh | UnOp::Exp
        ),
        Op::Bin(b, ..) => matches!(b, BinOp::Atan2),
        Op::SinCos(_) | Op::CachedExp(..) | Op::Fuzzy(..) | Op::Fuzzy2(..) => true,
        _ => false,
    }
}

fn has_effect(prog: &Program, insts: &[usize]) -> bool {
    insts.iter().any(|&i| prog.insts[i].op.is_effect())
}

fn join(a: Option<String>, b: String) -> String {
    match a {
        Some(a) => format!("{a}\n{b}"),
        None => b,
    }
}

/// Every operand is defined before its use.
fn is_topological(prog: &Program) -> bool {
    prog.insts.iter().enumerate().all(|(i, inst)| {
        inst.op.operands().all(|o| match o {
            Operand::Reg(Reg(j)) => (j as usize) < i,
            _ => true,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::super::{control_law, prune, Lw};
    use super::*;

    /// The lowered, pruned program of `m`, before scheduling.
    fn unscheduled(m: &fsmc_dsl::model::Model) -> Program {
        let mut lw = Lw::new(m);
        control_law(&mut lw).expect("lowers");
        let mut prog = lw.finish().expect("consistent");
        prune(&mut prog);
        prog
    }

    /// Comments are documentation: with every comment removed, or every
    /// comment moved onto another instruction, the order is the same.
    #[test]
    fn the_order_does_not_depend_on_comments() {
        for m in [
            crate::fixture::aerosonde_fsmc(),
            crate::fixture::spec("aerosonde_smc_thesis"),
        ] {
            let mut want = unscheduled(&m);
            let mut bare = want.clone();
            let mut moved = want.clone();
            for inst in &mut bare.insts {
                inst.comment = None;
            }
            for (i, inst) in moved.insts.iter_mut().enumerate() {
                inst.comment = (i % 7 == 3).then(|| format!("note {i}"));
            }
            schedule(&mut want);
            schedule(&mut bare);
            schedule(&mut moved);
            let ops = |p: &Program| p.insts.iter().map(|i| i.op).collect::<Vec<_>>();
            assert_eq!(ops(&want), ops(&bare));
            assert_eq!(ops(&want), ops(&moved));
        }
    }
}
