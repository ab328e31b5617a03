//! The emission plan every source backend shares: which instructions become
//! statements and which are inlined into their one use, what each value is
//! called, which comment goes before which statement, and the program's
//! numbers (constants, tables, initial values) rounded to its precision. A
//! backend only spells the plan in its language ([`super::rust`] today, a C
//! backend next), so two backends cannot disagree on what a step computes.
use crate::ir::*;

/// One statement of the step, in program order.
#[derive(Clone, Debug, PartialEq)]
pub enum Statement {
    /// `let name = expr` of instruction `i` (its operands inlined where the
    /// plan says so).
    Let(usize),
    /// `(sin, cos) = sin_cos(a)`: the [`Op::SinCos`] at `sin` and the
    /// [`Op::CosOf`] reading its cos, if any.
    SinCos { sin: usize, cos: Option<usize> },
    /// The hold at `i`: return the held command unless its operand is true.
    Hold(usize),
    /// The store at `i`.
    Store(usize),
}

/// A step laid out for emission.
#[derive(Clone, Debug)]
pub struct Plan<'p> {
    pub prog: &'p Program,
    /// Per instruction: written into its one use, with no statement of its
    /// own (inputs always; loads, effects and `sin_cos` never).
    pub inline: Vec<bool>,
    /// Per instruction: the name of its value (its domain name, else `t<i>`;
    /// a name the backend reserves gets `_2`, `_3`, … appended).
    pub names: Vec<String>,
    /// The statements, each with the comment to write before it.
    pub statements: Vec<(Option<String>, Statement)>,
    /// A comment after the last statement (its code all inlined or outputs).
    pub trailing_comment: Option<String>,
    /// The outputs: each command field and the value it returns.
    pub outputs: Vec<(OutputField, Operand)>,
    /// Whether the step calls a fuzzy kernel.
    pub calls_fuzzy: bool,
}

impl<'p> Plan<'p> {
    /// The plan of `prog` for a language whose step already uses the names
    /// in `reserved` (its parameters, module paths, keywords).
    pub fn new(prog: &'p Program, reserved: &[&str]) -> Self {
        let n = prog.insts.len();
        let mut uses = vec![0u32; n];
        for inst in &prog.insts {
            for o in inst.op.operands() {
                if let Operand::Reg(Reg(j)) = o {
                    uses[j as usize] += 1;
                }
            }
        }
        let inline: Vec<bool> = prog
            .insts
            .iter()
            .enumerate()
            .map(|(i, inst)| match inst.op {
                Op::Input(_) => true,
                Op::Load(_)
                | Op::HoldUnless(_)
                | Op::Store(..)
                | Op::Output(..)
                | Op::SinCos(_)
                | Op::CosOf(_) => false,
                _ => inst.name.is_none() && uses[i] == 1,
            })
            .collect();
        let mut plan = Plan {
            prog,
            inline,
            names: names(prog, reserved),
            statements: Vec::new(),
            trailing_comment: None,
            outputs: Vec::new(),
            calls_fuzzy: prog
                .insts
                .iter()
                .any(|i| matches!(i.op, Op::Fuzzy(..) | Op::Fuzzy2(..))),
        };
        plan.lay_out();
        plan
    }

    /// The statements in program order; a comment waits for the next
    /// instruction that is a statement.
    fn lay_out(&mut self) {
        let prog = self.prog;
        let mut pending: Option<String> = None;
        for (i, inst) in prog.insts.iter().enumerate() {
            if let Some(c) = &inst.comment {
                pending = Some(c.clone());
            }
            if self.inline[i] {
                continue;
            }
            let statement = match inst.op {
                Op::CosOf(_) => continue,
                Op::Output(f, a) => {
                    self.outputs.push((f, a));
                    continue;
                }
                Op::SinCos(_) => Statement::SinCos {
                    sin: i,
                    cos: prog
                        .insts
                        .iter()
                        .position(|x| x.op == Op::CosOf(Reg(i as u32))),
                },
                Op::HoldUnless(_) => Statement::Hold(i),
                Op::Store(..) => Statement::Store(i),
                _ => Statement::Let(i),
            };
            self.statements.push((pending.take(), statement));
        }
        self.trailing_comment = pending;
    }

    /// A constant's value, rounded to the program's precision.
    pub fn value(&self, id: ConstId) -> f64 {
        self.prog.value(id)
    }

    /// A float literal, rounded to the program's precision.
    pub fn literal(&self, exact: f64) -> f64 {
        self.prog.rounded(exact)
    }

    /// The held command: each field and the slot it returns (the fields not
    /// listed are 0, and `held` is true).
    pub fn held(&self) -> &[(OutputField, SlotId)] {
        &self.prog.held
    }
}

/// Each instruction's name, unique, none of them in `reserved`.
fn names(prog: &Program, reserved: &[&str]) -> Vec<String> {
    let wanted: Vec<String> = prog
        .insts
        .iter()
        .enumerate()
        .map(|(i, inst)| inst.name.clone().unwrap_or_else(|| format!("t{i}")))
        .collect();
    let mut taken: std::collections::HashSet<String> = wanted
        .iter()
        .filter(|n| !reserved.contains(&n.as_str()))
        .cloned()
        .collect();
    wanted
        .into_iter()
        .map(|n| {
            if !reserved.contains(&n.as_str()) {
                return n;
            }
            let mut k = 2;
            while taken.contains(&format!("{n}_{k}")) || reserved.contains(&&*format!("{n}_{k}")) {
                k += 1;
            }
            let fresh = format!("{n}_{k}");
            taken.insert(fresh.clone());
            fresh
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reserved_names_are_renamed_uniquely() {
        let mut p = crate::lower::lower(&crate::fixture::aerosonde_fsmc()).expect("lowers");
        let named: Vec<usize> = (0..p.insts.len())
            .filter(|&i| p.insts[i].name.is_some())
            .take(3)
            .collect();
        p.insts[named[0]].name = Some("x".into());
        p.insts[named[1]].name = Some("x_2".into());
        let plan = Plan::new(&p, &["x"]);
        assert_eq!(plan.names[named[0]], "x_3");
        assert_eq!(plan.names[named[1]], "x_2");
    }
}
