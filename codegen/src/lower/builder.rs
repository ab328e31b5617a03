//! The instruction builder every stage writes through: registers with domain
//! names, named constants (declared once), tables, memory slots, and small
//! vector helpers.
use std::collections::HashSet;

use fsmc_dsl::model::Model;

use super::LowerError;
use crate::ir::*;

pub(super) type V = Operand;

pub(super) const ZERO: V = Operand::Lit(0.0);
pub(super) const ONE: V = Operand::Lit(1.0);

/// A 3-vector of operands (NED or body axes).
pub(super) type Vec3 = [V; 3];

/// One declared memory slot: its value at the start of the step and the value
/// the step wants to remember (see [`super::memory`]).
#[derive(Clone, Debug)]
pub(super) struct Cell {
    pub slot: SlotId,
    pub prev: Option<V>,
    pub next: Option<V>,
    /// Also returned in the command, as this field.
    pub output: Option<OutputField>,
}

/// Instruction builder with name bookkeeping.
pub(super) struct Lw<'m> {
    pub m: &'m Model,
    pub prog: Program,
    names: HashSet<String>,
    pending_comment: Option<String>,
    /// The block new instructions join ([`Lw::block`]).
    block: u32,
    /// Declared memory, in declaration order (index = `SlotId`).
    pub cells: Vec<Cell>,
    /// The first internal inconsistency found (e.g. one constant name
    /// declared with two values); reported by [`Lw::finish`].
    error: Option<LowerError>,
    /// `dt == last_dt`, once a filter decay needs it ([`Lw::decay`]).
    same_dt: Option<V>,
}

impl<'m> Lw<'m> {
    pub fn new(m: &'m Model) -> Self {
        Lw {
            m,
            prog: Program {
                name: m.name.clone(),
                source: m.source.clone(),
                precision: Precision::F64,
                options_text: fsmc_dsl::describe::options(&m.options),
                consts: Vec::new(),
                tables: Vec::new(),
                memory: Vec::new(),
                held: Vec::new(),
                insts: Vec::new(),
            },
            names: HashSet::new(),
            pending_comment: None,
            block: 0,
            cells: Vec::new(),
            error: None,
            same_dt: None,
        }
    }

    pub fn finish(self) -> Result<Program, LowerError> {
        match self.error {
            Some(e) => Err(e),
            None => Ok(self.prog),
        }
    }

    /// Records an internal error (the first one wins).
    pub fn internal(&mut self, msg: String) {
        self.error
            .get_or_insert(LowerError(format!("internal error: {msg}")));
    }

    // ---- constants, tables, memory -------------------------------------

    /// A named constant. A second declaration of the same name must carry the
    /// same value (else an internal error): a name means one number.
    pub fn k(&mut self, name: &str, value: f64, doc: &str) -> V {
        if let Some(i) = self.prog.consts.iter().position(|c| c.name == name) {
            let old = self.prog.consts[i].value;
            if old.to_bits() != value.to_bits() {
                self.internal(format!(
                    "constant {name} declared twice, as {old:e} and as {value:e}"
                ));
            }
            return Operand::Const(ConstId(i as u32));
        }
        self.prog.consts.push(Const {
            name: name.to_string(),
            value,
            doc: doc.to_string(),
        });
        Operand::Const(ConstId(self.prog.consts.len() as u32 - 1))
    }

    pub fn const_id(&mut self, name: &str, value: f64, doc: &str) -> ConstId {
        match self.k(name, value, doc) {
            Operand::Const(id) => id,
            _ => unreachable!("k always returns a constant"),
        }
    }

    /// A plant constant that may be zero: `None` when it is exactly 0.
    pub fn knz(&mut self, name: &str, value: f64, doc: &str) -> Option<V> {
        if value == 0.0 {
            None
        } else {
            Some(self.k(name, value, doc))
        }
    }

    pub fn table(&mut self, name: &str, doc: &str, data: TableData) -> TableId {
        if let Some(i) = self.prog.tables.iter().position(|t| t.name == name) {
            if self.prog.tables[i].data != data {
                self.internal(format!("table {name} declared twice with different data"));
            }
            return TableId(i as u32);
        }
        self.prog.tables.push(Table {
            name: name.to_string(),
            doc: doc.to_string(),
            data,
        });
        TableId(self.prog.tables.len() as u32 - 1)
    }

    /// Declares a float memory slot (a field of the generated struct). The
    /// stage that declares it reads it with [`Lw::prev`] and must give it its
    /// next value with [`Lw::remember`]; [`super::memory::hold`] stores it.
    pub fn declare(&mut self, name: &str, init: f64, doc: &str) -> SlotId {
        self.declare_slot(name, Value::Float(init), doc)
    }

    /// [`Lw::declare`] for a slot of any type, given by its initial value.
    pub fn declare_slot(&mut self, name: &str, init: Value, doc: &str) -> SlotId {
        self.prog.memory.push(Slot {
            name: name.to_string(),
            init,
            doc: doc.to_string(),
        });
        let slot = SlotId(self.prog.memory.len() as u32 - 1);
        self.cells.push(Cell {
            slot,
            prev: None,
            next: None,
            output: None,
        });
        slot
    }

    /// The slot's value at the start of the step. The first call reads the
    /// slot (a load where the law first needs it, which keeps the value out
    /// of registers until then); later calls reuse that read.
    pub fn prev(&mut self, s: SlotId) -> V {
        if let Some(v) = self.cells[s.0 as usize].prev {
            return v;
        }
        let v = self.load(s);
        self.cells[s.0 as usize].prev = Some(v);
        v
    }

    /// The value to keep in slot `s` if the step is good.
    pub fn remember(&mut self, s: SlotId, v: V) {
        let cell = &mut self.cells[s.0 as usize];
        if cell.next.replace(v).is_some() {
            let name = self.prog.memory[s.0 as usize].name.clone();
            self.internal(format!("memory slot {name} remembered twice"));
        }
    }

    /// [`Lw::remember`], and also return the kept value in the command as
    /// `field` (and, when the step holds, the slot's old value).
    pub fn remember_output(&mut self, s: SlotId, v: V, field: OutputField) {
        self.remember(s, v);
        self.cells[s.0 as usize].output = Some(field);
    }

    // ---- instructions -----------------------------------------------------

    /// Starts a new block of the law (the unit the scheduler moves whole,
    /// [`Inst::block`]) at the next instruction pushed, documented by `doc`.
    pub fn block(&mut self, doc: &str) {
        self.block += 1;
        self.pending_comment = Some(doc.to_string());
    }

    pub fn push(&mut self, op: Op, ty: Ty) -> V {
        let comment = self.pending_comment.take();
        self.prog.insts.push(Inst {
            op,
            ty,
            name: None,
            block: self.block,
            comment,
        });
        Operand::Reg(Reg(self.prog.insts.len() as u32 - 1))
    }

    /// Gives `v` a domain name (unique: `_2`, `_3` appended when taken).
    pub fn name(&mut self, v: V, name: &str) -> V {
        if let Operand::Reg(Reg(i)) = v {
            let inst = &self.prog.insts[i as usize];
            if inst.name.is_none() && !matches!(inst.op, Op::Input(_)) {
                let mut n = name.to_string();
                let mut k = 2;
                while self.names.contains(&n) {
                    n = format!("{name}_{k}");
                    k += 1;
                }
                self.names.insert(n.clone());
                self.prog.insts[i as usize].name = Some(n);
            }
        }
        v
    }

    pub fn input(&mut self, i: Input) -> V {
        // Reuse an earlier read of the same field.
        if let Some(pos) = self
            .prog
            .insts
            .iter()
            .position(|inst| inst.op == Op::Input(i))
        {
            return Operand::Reg(Reg(pos as u32));
        }
        self.push(Op::Input(i), Ty::Float)
    }
    pub fn st(&mut self, f: StateField) -> V {
        self.input(Input::State(f))
    }
    pub fn reference(&mut self, f: RefField) -> V {
        self.input(Input::Reference(f))
    }
    pub fn load(&mut self, s: SlotId) -> V {
        let ty = self.prog.memory[s.0 as usize].ty();
        let v = self.push(Op::Load(s), ty);
        let n = format!("prev_{}", self.prog.memory[s.0 as usize].name);
        let n = n.replace("prev_prev_", "prev_");
        self.name(v, &n)
    }
    /// Ends the step with [`Program::held`] unless `good` is true.
    pub fn hold_unless(&mut self, good: V) {
        self.push(Op::HoldUnless(good), Ty::Unit);
    }
    pub fn store(&mut self, s: SlotId, v: V) {
        self.push(Op::Store(s, v), Ty::Unit);
    }
    pub fn output(&mut self, f: OutputField, v: V) {
        self.push(Op::Output(f, v), Ty::Unit);
    }

    pub fn un(&mut self, op: UnOp, a: V) -> V {
        let ty = match op {
            UnOp::IsFinite | UnOp::Not => Ty::Bool,
            _ => Ty::Float,
        };
        self.push(Op::Un(op, a), ty)
    }
    pub fn bin(&mut self, op: BinOp, a: V, b: V) -> V {
        let ty = match op {
            BinOp::Lt | BinOp::Le | BinOp::Ge | BinOp::Eq | BinOp::And | BinOp::Or => Ty::Bool,
            _ => Ty::Float,
        };
        self.push(Op::Bin(op, a, b), ty)
    }
    pub fn add(&mut self, a: V, b: V) -> V {
        self.bin(BinOp::Add, a, b)
    }
    /// `a − b`; `a − (+0)` is `a` for every `a` (−0 and NaN included), so
    /// it is folded. (`+0 + a` is not: it turns −0 into +0.)
    pub fn sub(&mut self, a: V, b: V) -> V {
        match b {
            Operand::Lit(z) if z.to_bits() == 0 => a,
            _ => self.bin(BinOp::Sub, a, b),
        }
    }
    pub fn mul(&mut self, a: V, b: V) -> V {
        self.bin(BinOp::Mul, a, b)
    }
    pub fn div(&mut self, a: V, b: V) -> V {
        self.bin(BinOp::Div, a, b)
    }
    pub fn neg(&mut self, a: V) -> V {
        self.un(UnOp::Neg, a)
    }
    pub fn sqrt(&mut self, a: V) -> V {
        self.un(UnOp::Sqrt, a)
    }
    /// `e^(−ω dt)`, the decay over this step of a filter with corner ω: the
    /// constant `const_name` = −ω (documented by `doc`), the register `reg`.
    ///
    /// dt is nearly always the same from step to step, so the decay is
    /// remembered (slot `reg`) with the dt it was computed for (slot
    /// `last_dt`, shared by every decay) and `exp` runs only when dt differs
    /// from the last good step's. The remembered decay is `exp(−ω·last_dt)`
    /// bit for bit (both start at `exp(−ω·0) = 1` and are stored together),
    /// so the result is exactly the uncached one.
    pub fn decay(&mut self, const_name: &str, omega: f64, doc: &str, dt: V, reg: &str) -> V {
        let k = self.k(const_name, -omega, doc);
        let same_dt = self.same_dt(dt);
        let slot = self.declare(
            reg,
            1.0,
            "e^(−ω dt) of the last good step's dt (recomputed when dt changes).",
        );
        let prev = self.prev(slot);
        let x = self.mul(k, dt);
        let e = self.push(Op::CachedExp(same_dt, prev, x), Ty::Float);
        let e = self.name(e, reg);
        self.remember(slot, e);
        e
    }

    /// `dt == last_dt`: this step's dt is the last good step's (slot
    /// `last_dt`, declared on first use).
    fn same_dt(&mut self, dt: V) -> V {
        if let Some(v) = self.same_dt {
            return v;
        }
        let slot = self.declare(
            "last_dt",
            0.0,
            "dt of the last good step [s], the one the remembered filter decays belong to.",
        );
        let prev = self.prev(slot);
        let same = self.bin(BinOp::Eq, dt, prev);
        let same = self.name(same, "same_dt");
        self.remember(slot, dt);
        self.same_dt = Some(same);
        same
    }

    /// One step of a first-order low-pass, exact for an input held over the
    /// step: `x₁ = x + (x₀ − x)·decay`, x₀ the slot's last value, or x itself
    /// before the first good step (`started` false); with `wrap` the
    /// difference is taken into (−π, π] so an angle never averages across
    /// ±π. Remembers x₁ in the slot and returns it, named `name`.
    pub fn low_pass(
        &mut self,
        slot: SlotId,
        x: V,
        decay: V,
        started: V,
        wrap: bool,
        name: &str,
    ) -> V {
        let prev = self.prev(slot);
        let x0 = self.select(started, prev, x);
        let d = self.sub(x0, x);
        let d = if wrap { self.un(UnOp::WrapPi, d) } else { d };
        let d = self.mul(d, decay);
        let x1 = self.add(x, d);
        let x1 = self.name(x1, name);
        self.remember(slot, x1);
        x1
    }

    /// (sin a, cos a) through one `sin_cos` call, named `s_<n>` / `c_<n>`.
    pub fn sincos(&mut self, a: V, n: &str) -> (V, V) {
        let s = self.push(Op::SinCos(a), Ty::Float);
        let s = self.name(s, &format!("s_{n}"));
        let Operand::Reg(r) = s else {
            unreachable!("push returns a register")
        };
        let c = self.push(Op::CosOf(r), Ty::Float);
        let c = self.name(c, &format!("c_{n}"));
        (s, c)
    }
    pub fn atan2(&mut self, y: V, x: V) -> V {
        self.bin(BinOp::Atan2, y, x)
    }
    pub fn clamp(&mut self, x: V, lo: V, hi: V) -> V {
        self.push(Op::Clamp(x, lo, hi), Ty::Float)
    }
    pub fn select(&mut self, c: V, a: V, b: V) -> V {
        let ty = self.ty(a);
        self.push(Op::Select(c, a, b), ty)
    }
    pub fn and(&mut self, a: V, b: V) -> V {
        self.bin(BinOp::And, a, b)
    }
    fn ty(&self, v: V) -> Ty {
        match v {
            Operand::Reg(Reg(i)) => self.prog.insts[i as usize].ty,
            Operand::Bool(_) => Ty::Bool,
            Operand::Const(_) | Operand::Lit(_) => Ty::Float,
        }
    }

    /// `c0 + Σ coef_i · x_i`, left to right; a term whose coefficient is
    /// `None` (an exactly-zero plant constant, see [`Lw::knz`]) or whose value
    /// is the literal 0 is dropped.
    pub fn lin(&mut self, c0: Option<V>, terms: &[(Option<V>, V)]) -> V {
        let mut acc = c0;
        for &(coef, x) in terms {
            let Some(c) = coef else { continue };
            if x == ZERO {
                continue;
            }
            let t = self.mul(c, x);
            acc = Some(match acc {
                Some(a) => self.add(a, t),
                None => t,
            });
        }
        acc.unwrap_or(ZERO)
    }

    /// `Σ x_i`, left to right, dropping literal zeros.
    pub fn sum(&mut self, terms: &[V]) -> V {
        let mut acc: Option<V> = None;
        for &x in terms {
            if x == ZERO {
                continue;
            }
            acc = Some(match acc {
                Some(a) => self.add(a, x),
                None => x,
            });
        }
        acc.unwrap_or(ZERO)
    }

    /// `c · x`, or 0 when the coefficient is `None` (exactly zero).
    pub fn kmul(&mut self, c: Option<V>, x: V) -> V {
        match c {
            Some(c) if x != ZERO => self.mul(c, x),
            _ => ZERO,
        }
    }

    /// `a − b`, dropping literal zeros (`−b` when `a` is 0).
    pub fn sub_opt(&mut self, a: V, b: V) -> V {
        match (a == ZERO, b == ZERO) {
            (_, true) => a,
            (true, false) => self.neg(b),
            (false, false) => self.sub(a, b),
        }
    }

    // ---- 3-vectors ------------------------------------------------------------

    /// `a · b = a₁b₁ + a₂b₂ + a₃b₃`, left to right.
    pub fn dot3(&mut self, a: Vec3, b: Vec3) -> V {
        self.lin(
            None,
            &[(Some(a[0]), b[0]), (Some(a[1]), b[1]), (Some(a[2]), b[2])],
        )
    }

    /// `|a| = √(a₁² + a₂² + a₃²)` (squares first, then the sum).
    pub fn norm3(&mut self, a: Vec3) -> V {
        let x = self.mul(a[0], a[0]);
        let y = self.mul(a[1], a[1]);
        let z = self.mul(a[2], a[2]);
        let s = self.add(x, y);
        let s = self.add(s, z);
        self.sqrt(s)
    }

    /// `M a`, row by row, the rows named `names`.
    pub fn mat_vec3(&mut self, m: &[Vec3; 3], a: Vec3, names: [&str; 3]) -> Vec3 {
        let mut out = [ZERO; 3];
        for (i, row) in m.iter().enumerate() {
            let x = self.dot3(*row, a);
            out[i] = self.name(x, names[i]);
        }
        out
    }

    /// `v s` componentwise, named `names`.
    pub fn scale3(&mut self, v: Vec3, s: V, names: [&str; 3]) -> Vec3 {
        let mut out = [ZERO; 3];
        for i in 0..3 {
            let x = self.mul(v[i], s);
            out[i] = self.name(x, names[i]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_name_one_value() {
        let m = crate::fixture::aerosonde_fsmc();
        let mut lw = Lw::new(&m);
        let a = lw.k("HALF", 0.5, "½.");
        assert_eq!(
            lw.k("HALF", 0.5, "½."),
            a,
            "same name and value: one constant"
        );
        assert!(lw.error.is_none());
        lw.k("HALF", 0.25, "¼.");
        let e = lw.finish().unwrap_err();
        assert!(e.0.contains("HALF declared twice"), "{e}");
    }

    #[test]
    fn a_slot_remembered_twice_is_an_internal_error() {
        let m = crate::fixture::aerosonde_fsmc();
        let mut lw = Lw::new(&m);
        let s = lw.declare("orphan", 0.0, "Never remembered.");
        assert!(lw.cells[s.0 as usize].next.is_none());
        lw.remember(s, ONE);
        lw.remember(s, ZERO);
        assert!(lw.finish().unwrap_err().0.contains("remembered twice"));
    }
}
