//! The plain meaning of a [`Program`]: one instruction after another, each
//! register a value of its type, memory written in place by the stores.
//! Written to be read, not to be fast; it is the oracle the interpreter and
//! every backend are tested against (`tests::*` here, `codegen/tests/eval.rs`
//! on every shipped and feature spec).
//!
//! It evaluates in either precision ([`Float`] for `f32` and `f64`): the
//! program's numbers are read through [`Program::value`] and
//! [`Program::rounded`] (rounded once, to the program's precision) and
//! converted to the evaluation type. In f64 every operation is the
//! `fsmc_runtime` kernel generated code calls, so the evaluator agrees with
//! it bit for bit; in f32 the elementary functions are `libm`'s f32 ones and
//! the fuzzy kernels the f64 ones on the widened input, rounded once, until
//! f32 kernels of their own exist.
use fsmc_runtime::{fuzzy, math, Command, Controller, Reference, State};

use super::*;

/// A float type the IR can be evaluated in: the operations of [`Op`] on it.
pub trait Float:
    Copy
    + PartialOrd
    + std::fmt::Debug
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::Neg<Output = Self>
{
    /// The precision this type is.
    const PRECISION: Precision;
    /// `x` rounded to this type (exact for the program's own numbers, which
    /// [`Precision::round`] has rounded already; the rounding of an input).
    fn from_f64(x: f64) -> Self;
    /// The value, widened exactly.
    fn to_f64(self) -> f64;
    fn un(op: UnOp, a: Self) -> Self;
    fn bin(op: BinOp, a: Self, b: Self) -> Self;
    fn clamp(x: Self, lo: Self, hi: Self) -> Self;
    fn sin_cos(x: Self) -> (Self, Self);
    fn fuzzy(call: &Kernel, x: Self) -> Self;
}

/// A fuzzy kernel call with its tables read (rounded to the program's
/// precision, held as f64).
#[derive(Clone, Debug, PartialEq)]
pub enum Kernel {
    Table {
        knots: Vec<f64>,
        values: Vec<f64>,
        slopes: Vec<f64>,
    },
    CenterOfAverage {
        input: Vec<[f64; 3]>,
        peaks: Vec<f64>,
    },
    ClosedForm(Vec<f64>),
    Centroid {
        input: Vec<[f64; 3]>,
        consequents: Vec<[f64; 3]>,
        lo: f64,
        hi: f64,
    },
}

impl Kernel {
    /// The kernel of `call` in `prog`.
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

    /// The f64 kernel (`fsmc_runtime::fuzzy`).
    #[inline]
    pub fn eval_f64(&self, x: f64) -> f64 {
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

/// The comparisons and arithmetic every precision shares; `None` for the
/// transcendental operations each precision defines itself.
fn common<T: Float>(op: BinOp, a: T, b: T) -> Option<T> {
    Some(match op {
        BinOp::Add => a + b,
        BinOp::Sub => a - b,
        BinOp::Mul => a * b,
        BinOp::Div => a / b,
        _ => return None,
    })
}

impl Float for f64 {
    const PRECISION: Precision = Precision::F64;
    fn from_f64(x: f64) -> Self {
        x
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn un(op: UnOp, a: f64) -> f64 {
        match op {
            UnOp::Neg => -a,
            UnOp::Abs => math::abs(a),
            UnOp::Sqrt => math::sqrt(a),
            UnOp::Sin => math::sin(a),
            UnOp::Cos => math::cos(a),
            UnOp::Asin => math::asin(a),
            UnOp::Tanh => math::tanh(a),
            UnOp::Exp => math::exp(a),
            UnOp::Sign => math::sign(a),
            UnOp::WrapPi => math::wrap_pi(a),
            UnOp::IsFinite | UnOp::Not => unreachable!("boolean results: see Evaluator::un"),
        }
    }
    fn bin(op: BinOp, a: f64, b: f64) -> f64 {
        common(op, a, b).unwrap_or_else(|| match op {
            BinOp::Atan2 => math::atan2(a, b),
            BinOp::Min => math::min(a, b),
            BinOp::Max => math::max(a, b),
            _ => unreachable!("boolean results: see Evaluator::bin"),
        })
    }
    fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
        math::clamp(x, lo, hi)
    }
    fn sin_cos(x: f64) -> (f64, f64) {
        math::sin_cos(x)
    }
    fn fuzzy(call: &Kernel, x: f64) -> f64 {
        call.eval_f64(x)
    }
}

impl Float for f32 {
    const PRECISION: Precision = Precision::F32;
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    fn to_f64(self) -> f64 {
        self as f64
    }
    fn un(op: UnOp, a: f32) -> f32 {
        use std::f32::consts::PI;
        match op {
            UnOp::Neg => -a,
            UnOp::Abs => libm::fabsf(a),
            UnOp::Sqrt => libm::sqrtf(a),
            UnOp::Sin => libm::sinf(a),
            UnOp::Cos => libm::cosf(a),
            UnOp::Asin => libm::asinf(a),
            UnOp::Tanh => libm::tanhf(a),
            UnOp::Exp => libm::expf(a),
            UnOp::Sign => {
                if a > 0.0 {
                    1.0
                } else if a < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            // Into (−π, π], as `fsmc_runtime::math::wrap_pi`.
            UnOp::WrapPi => {
                if a > -PI && a <= PI {
                    return a;
                }
                let two_pi = 2.0 * PI;
                let y = a - two_pi * libm::floorf((a + PI) / two_pi);
                if y <= -PI {
                    y + two_pi
                } else {
                    y
                }
            }
            UnOp::IsFinite | UnOp::Not => unreachable!("boolean results: see Evaluator::un"),
        }
    }
    fn bin(op: BinOp, a: f32, b: f32) -> f32 {
        common(op, a, b).unwrap_or_else(|| match op {
            BinOp::Atan2 => libm::atan2f(a, b),
            BinOp::Min => libm::fminf(a, b),
            BinOp::Max => libm::fmaxf(a, b),
            _ => unreachable!("boolean results: see Evaluator::bin"),
        })
    }
    fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
        if x >= hi {
            hi
        } else if x >= lo {
            x
        } else {
            lo
        }
    }
    fn sin_cos(x: f32) -> (f32, f32) {
        (libm::sinf(x), libm::cosf(x))
    }
    fn fuzzy(call: &Kernel, x: f32) -> f32 {
        call.eval_f64(x as f64) as f32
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
            UnOp::IsFinite => Val::Bool(a.float().to_f64().is_finite()),
            UnOp::Not => Val::Bool(!a.bool()),
            _ => Val::Float(T::un(op, a.float())),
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
            _ => Val::Float(T::bin(op, a.float(), b.float())),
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
                        Val::Float(T::un(UnOp::Exp, o(a).float()))
                    }
                }
                Op::Fuzzy(call, a) => {
                    let kernel = Kernel::of(&self.program, call);
                    Val::Float(T::fuzzy(&kernel, o(a).float()))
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
        let mut f32_prog = p.clone();
        f32_prog.precision = Precision::F32;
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
        let mut p32 = p;
        p32.precision = Precision::F32;
        let b = Evaluator::<f32>::new(p32).step(&x, &r, 0.01);
        assert!(!a.held && !b.held);
        assert!((a.thrust - b.thrust).abs() <= 1e-3 * a.thrust.abs().max(1.0));
    }
}
