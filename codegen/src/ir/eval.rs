//! The plain meaning of a [`Program`]: one instruction after another, each
//! register a value of its type, memory written in place by the stores.
//! Written to be read, not to be fast; it is the oracle the interpreter and
//! every backend are tested against (`tests::*` here, `codegen/tests/eval.rs`
//! on every shipped and feature spec).
//!
//! It evaluates in either precision ([`Float`] for `f32` and `f64`): the
//! program's numbers are read through [`Program::value`] and
//! [`Program::rounded`] (rounded once, to the program's precision) and
//! converted to the evaluation type. Every operation is the `fsmc_runtime`
//! kernel generated code of that precision calls ([`Real`]: `math` for f64,
//! `math32` for f32; the generic `fuzzy` kernels), so the evaluator agrees
//! with it bit for bit in either precision.
use fsmc_runtime::{fuzzy, Command, Controller, Real, Reference, State};

use super::*;

/// A float type the IR can be evaluated in: a [`Real`] (its kernels are
/// the ones generated code of that precision calls) of a known precision.
pub trait Float: Real {
    /// The precision this type is.
    const PRECISION: Precision;
}

impl Float for f64 {
    const PRECISION: Precision = Precision::F64;
}

impl Float for f32 {
    const PRECISION: Precision = Precision::F32;
}

/// A fuzzy kernel call with its tables read (rounded to the program's
/// precision, held as f64).
#[derive(Clone, Debug, PartialEq)]
pub enum Kernel<T = f64> {
    Table {
        knots: Vec<T>,
        values: Vec<T>,
        slopes: Vec<T>,
    },
    CenterOfAverage {
        input: Vec<[T; 3]>,
        peaks: Vec<T>,
    },
    ClosedForm(Vec<T>),
    Centroid {
        input: Vec<[T; 3]>,
        consequents: Vec<[T; 3]>,
        lo: T,
        hi: T,
    },
}

impl Kernel {
    /// The kernel of `call` in `prog` (its tables rounded to the program's
    /// precision, held as f64; [`Kernel::cast`] gives them in that type).
    pub fn of(prog: &Program, call: Fuzzy) -> Kernel {
        match call {
            Fuzzy::Table {
                knots,
                values,
                slopes,
            } => Kernel::Table {
                knots: prog.numbers(knots),
                values: prog.numbers(values),
                slopes: prog.numbers(slopes),
            },
            Fuzzy::CenterOfAverage { input, peaks } => Kernel::CenterOfAverage {
                input: prog.triangles(input),
                peaks: prog.numbers(peaks),
            },
            Fuzzy::ClosedForm { table } => Kernel::ClosedForm(prog.numbers(table)),
            Fuzzy::Centroid {
                input,
                consequents,
                lo,
                hi,
            } => Kernel::Centroid {
                input: prog.triangles(input),
                consequents: prog.triangles(consequents),
                lo: prog.value(lo),
                hi: prog.value(hi),
            },
        }
    }

    /// The kernel with its tables in `T` (exact when `T` is the program's
    /// precision: they are rounded to it already).
    pub fn cast<T: Real>(&self) -> Kernel<T> {
        let v = |t: &[f64]| t.iter().map(|&x| T::from_f64(x)).collect::<Vec<T>>();
        let tri = |t: &[[f64; 3]]| t.iter().map(|t| t.map(T::from_f64)).collect::<Vec<_>>();
        match self {
            Kernel::Table {
                knots,
                values,
                slopes,
            } => Kernel::Table {
                knots: v(knots),
                values: v(values),
                slopes: v(slopes),
            },
            Kernel::CenterOfAverage { input, peaks } => Kernel::CenterOfAverage {
                input: tri(input),
                peaks: v(peaks),
            },
            Kernel::ClosedForm(table) => Kernel::ClosedForm(v(table)),
            Kernel::Centroid {
                input,
                consequents,
                lo,
                hi,
            } => Kernel::Centroid {
                input: tri(input),
                consequents: tri(consequents),
                lo: T::from_f64(*lo),
                hi: T::from_f64(*hi),
            },
        }
    }

    /// The f64 kernel (`fsmc_runtime::fuzzy`), on the tables as they are.
    #[inline]
    pub fn eval_f64(&self, x: f64) -> f64 {
        self.eval(x)
    }
}

/// A two-input fuzzy kernel call with its table read (rounded to the
/// program's precision, held as f64).
#[derive(Clone, Debug, PartialEq)]
pub enum Kernel2<T = f64> {
    Bilinear(Vec<T>),
    RuleCells(Vec<T>),
}

impl Kernel2 {
    /// The kernel of `call` in `prog`, as [`Kernel::of`].
    pub fn of(prog: &Program, call: Fuzzy2) -> Kernel2 {
        let table = prog.numbers(call.table());
        match call {
            Fuzzy2::Bilinear { .. } => Kernel2::Bilinear(table),
            Fuzzy2::RuleCells { .. } => Kernel2::RuleCells(table),
        }
    }

    /// The kernel with its table in `T`, as [`Kernel::cast`].
    pub fn cast<T: Real>(&self) -> Kernel2<T> {
        let v = |t: &[f64]| t.iter().map(|&x| T::from_f64(x)).collect::<Vec<T>>();
        match self {
            Kernel2::Bilinear(t) => Kernel2::Bilinear(v(t)),
            Kernel2::RuleCells(t) => Kernel2::RuleCells(v(t)),
        }
    }

    /// The f64 kernel on the table as it is.
    #[inline]
    pub fn eval_f64(&self, x: f64, y: f64) -> f64 {
        self.eval(x, y)
    }
}

impl<T: Real> Kernel2<T> {
    /// The kernel (`fsmc_runtime::fuzzy`) in precision `T`.
    #[inline]
    pub fn eval(&self, x: T, y: T) -> T {
        match self {
            Kernel2::Bilinear(t) => fuzzy::bilinear(x, y, t),
            Kernel2::RuleCells(t) => fuzzy::rule_cells(x, y, t),
        }
    }

    /// The table.
    pub fn table(&self) -> &[T] {
        match self {
            Kernel2::Bilinear(t) | Kernel2::RuleCells(t) => t,
        }
    }
}

impl<T: Real> Kernel<T> {
    /// The kernel (`fsmc_runtime::fuzzy`) in precision `T`.
    #[inline]
    pub fn eval(&self, x: T) -> T {
        match self {
            Kernel::Table {
                knots,
                values,
                slopes,
            } => fuzzy::piecewise_linear(x, knots, values, slopes),
            Kernel::CenterOfAverage { input, peaks } => fuzzy::center_of_average(x, input, peaks),
            Kernel::ClosedForm(table) => fuzzy::closed_form(x, table),
            Kernel::Centroid {
                input,
                consequents,
                lo,
                hi,
            } => fuzzy::centroid(x, input, consequents, *lo, *hi),
        }
    }
}

/// A float-valued unary operation, by the kernel of `T`.
fn un<T: Float>(op: UnOp, a: T) -> T {
    match op {
        UnOp::Neg => -a,
        UnOp::Abs => T::abs(a),
        UnOp::Sqrt => T::sqrt(a),
        UnOp::Sin => T::sin(a),
        UnOp::Cos => T::cos(a),
        UnOp::Asin => T::asin(a),
        UnOp::Tanh => T::tanh(a),
        UnOp::Exp => T::exp(a),
        UnOp::Sign => T::sign(a),
        UnOp::WrapPi => T::wrap_pi(a),
        UnOp::IsFinite | UnOp::Not => unreachable!("boolean results: see Evaluator::un"),
    }
}

/// A float-valued binary operation, by the kernel of `T`.
fn bin<T: Float>(op: BinOp, a: T, b: T) -> T {
    match op {
        BinOp::Add => a + b,
        BinOp::Sub => a - b,
        BinOp::Mul => a * b,
        BinOp::Div => a / b,
        BinOp::Atan2 => T::atan2(a, b),
        BinOp::Min => T::min(a, b),
        BinOp::Max => T::max(a, b),
        _ => unreachable!("boolean results: see Evaluator::bin"),
    }
}

/// A register's or slot's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Val<T> {
    Float(T),
    Bool(bool),
    /// What a store, output or hold defines.
    Unit,
}

impl<T: Float> Val<T> {
    fn float(self) -> T {
        match self {
            Val::Float(x) => x,
            other => panic!("ir::eval: a float was expected, found {other:?}"),
        }
    }
    fn bool(self) -> bool {
        match self {
            Val::Bool(b) => b,
            other => panic!("ir::eval: a bool was expected, found {other:?}"),
        }
    }
}

/// A program evaluated step by step in precision `T`, with its memory.
#[derive(Clone, Debug)]
pub struct Evaluator<T> {
    program: Program,
    memory: Vec<Val<T>>,
}

impl<T: Float> Evaluator<T> {
    /// A controller at rest (every slot at its initial value). The program
    /// is evaluated in its own precision: `T` must be it.
    pub fn new(program: Program) -> Self {
        assert_eq!(
            program.precision,
            T::PRECISION,
            "ir::eval: a program is evaluated in its own precision"
        );
        let mut e = Evaluator {
            program,
            memory: Vec::new(),
        };
        e.reset_memory();
        e
    }

    pub fn program(&self) -> &Program {
        &self.program
    }

    /// The memory, in [`Program::memory`] order.
    pub fn memory(&self) -> &[Val<T>] {
        &self.memory
    }

    fn reset_memory(&mut self) {
        let p = &self.program;
        self.memory = (0..p.memory.len())
            .map(|s| match p.init(SlotId(s as u32)) {
                Value::Float(x) => Val::Float(T::from_f64(x)),
                Value::Bool(b) => Val::Bool(b),
            })
            .collect();
    }

    fn operand(&self, regs: &[Val<T>], o: Operand) -> Val<T> {
        match o {
            Operand::Reg(Reg(r)) => regs[r as usize],
            Operand::Const(c) => Val::Float(T::from_f64(self.program.value(c))),
            Operand::Lit(x) => Val::Float(T::from_f64(self.program.rounded(x))),
            Operand::Bool(b) => Val::Bool(b),
        }
    }

    fn input(i: Input, x: &State, r: &Reference, dt: f64) -> T {
        T::from_f64(match i {
            Input::State(f) => f.get(x),
            Input::Reference(f) => f.get(r),
            Input::Dt => dt,
        })
    }

    fn un(op: UnOp, a: Val<T>) -> Val<T> {
        match op {
            UnOp::IsFinite => Val::Bool(a.float().is_finite()),
            UnOp::Not => Val::Bool(!a.bool()),
            _ => Val::Float(un(op, a.float())),
        }
    }

    fn bin(op: BinOp, a: Val<T>, b: Val<T>) -> Val<T> {
        match op {
            BinOp::Lt => Val::Bool(a.float() < b.float()),
            BinOp::Le => Val::Bool(a.float() <= b.float()),
            BinOp::Ge => Val::Bool(a.float() >= b.float()),
            BinOp::Eq => Val::Bool(a.float() == b.float()),
            BinOp::And => Val::Bool(a.bool() && b.bool()),
            BinOp::Or => Val::Bool(a.bool() || b.bool()),
            _ => Val::Float(bin(op, a.float(), b.float())),
        }
    }

    /// The command a holding step returns: the last good command's fields
    /// from memory, `held` true, every other field 0.
    fn held(&self) -> Command {
        let mut c = Command {
            held: true,
            ..Command::default()
        };
        for &(field, SlotId(s)) in &self.program.held {
            set_output(&mut c, field, self.memory[s as usize]);
        }
        c
    }

    /// One control step.
    pub fn step(&mut self, x: &State, r: &Reference, dt: f64) -> Command {
        let n = self.program.insts.len();
        let mut regs: Vec<Val<T>> = vec![Val::Unit; n];
        // The cos of each `sin_cos`, by the sin's register.
        let mut cos: Vec<Option<T>> = vec![None; n];
        let mut command = Command::default();
        for i in 0..n {
            let op = self.program.insts[i].op;
            let o = |k: Operand| self.operand(&regs, k);
            regs[i] = match op {
                Op::Input(f) => Val::Float(Self::input(f, x, r, dt)),
                Op::Load(SlotId(s)) => self.memory[s as usize],
                Op::Un(u, a) => Self::un(u, o(a)),
                Op::Bin(b, a, c) => Self::bin(b, o(a), o(c)),
                Op::Clamp(a, lo, hi) => {
                    Val::Float(T::clamp(o(a).float(), o(lo).float(), o(hi).float()))
                }
                Op::Select(c, a, b) => {
                    if o(c).bool() {
                        o(a)
                    } else {
                        o(b)
                    }
                }
                Op::CachedExp(keep, prev, a) => {
                    if o(keep).bool() {
                        o(prev)
                    } else {
                        Val::Float(T::exp(o(a).float()))
                    }
                }
                Op::Fuzzy(call, a) => {
                    let kernel = Kernel::of(&self.program, call);
                    Val::Float(kernel.cast::<T>().eval(o(a).float()))
                }
                Op::Fuzzy2(call, x, y) => {
                    let kernel = Kernel2::of(&self.program, call);
                    Val::Float(kernel.cast::<T>().eval(o(x).float(), o(y).float()))
                }
                Op::SinCos(a) => {
                    let (s, c) = T::sin_cos(o(a).float());
                    cos[i] = Some(c);
                    Val::Float(s)
                }
                Op::CosOf(Reg(j)) => {
                    Val::Float(cos[j as usize].expect("cos_of reads an earlier sin_cos"))
                }
                Op::HoldUnless(good) => {
                    if !o(good).bool() {
                        return self.held();
                    }
                    Val::Unit
                }
                Op::Store(SlotId(s), a) => {
                    self.memory[s as usize] = o(a);
                    Val::Unit
                }
                Op::Output(field, a) => {
                    set_output(&mut command, field, o(a));
                    Val::Unit
                }
            };
        }
        command
    }
}

/// Sets one field of a command (floats widened exactly).
fn set_output<T: Float>(c: &mut Command, field: OutputField, v: Val<T>) {
    if field == OutputField::Held {
        c.held = v.bool();
        return;
    }
    let x = v.float().to_f64();
    match field {
        OutputField::Thrust => c.thrust = x,
        OutputField::DeltaA => c.delta_a = x,
        OutputField::DeltaE => c.delta_e = x,
        OutputField::DeltaR => c.delta_r = x,
        OutputField::DeltaT => c.delta_t = x,
        OutputField::Surface(ch) => c.surfaces[ch as usize] = x,
        OutputField::AttitudeReference(k) => c.attitude_reference[k as usize % 3] = x,
        OutputField::Held => unreachable!("handled above"),
    }
}

impl<T: Float> Controller for Evaluator<T> {
    fn step(&mut self, state: &State, reference: &Reference, dt: f64) -> Command {
        Evaluator::step(self, state, reference, dt)
    }

    fn reset(&mut self) {
        self.reset_memory();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f32_evaluation_rounds_constants_once() {
        let p = crate::lower::lower(&crate::fixture::aerosonde_fsmc()).expect("lowers");
        let f32_prog = crate::lower::lower_in(&crate::fixture::aerosonde_fsmc(), Precision::F32)
            .expect("lowers");
        let c = ConstId(0);
        assert_eq!(f32_prog.value(c), p.value(c) as f32 as f64);
        let e = Evaluator::<f32>::new(f32_prog.clone());
        let x = e.operand(&[], Operand::Const(c)).float();
        assert_eq!(x as f64, f32_prog.value(c));
    }

    #[test]
    fn both_precisions_fly_a_step() {
        let p = crate::lower::lower(&crate::fixture::aerosonde_fsmc()).expect("lowers");
        let x = State {
            pd: -100.0,
            u: 20.0,
            va: 20.0,
            ..State::default()
        };
        let r = Reference {
            position: [0.0, 0.0, -100.0],
            velocity: [20.0, 0.0, 0.0],
            ..Reference::default()
        };
        let a = Evaluator::<f64>::new(p.clone()).step(&x, &r, 0.01);
        let p32 = crate::lower::lower_in(&crate::fixture::aerosonde_fsmc(), Precision::F32)
            .expect("lowers");
        let b = Evaluator::<f32>::new(p32).step(&x, &r, 0.01);
        assert!(!a.held && !b.held);
        assert!((a.thrust - b.thrust).abs() <= 1e-3 * a.thrust.abs().max(1.0));
    }
}
