//! Interpreter of a lowered [`Program`]: flies any spec without compiling
//! Rust, and is the oracle the generated code is tested against.
//!
//! [`Interpreted::from_program`] compiles the program once into a compact
//! form, so a step dispatches only on arithmetic:
//! * one value file holds constants, literals, the step's inputs and every
//!   register, so every operand is a plain index (no per-operand dispatch);
//! * inputs are copied into the file in one straight block, memory loads in
//!   a prologue, stores and outputs in an epilogue (the IR puts every store
//!   after every load, and registers are SSA, so deferring them is exact);
//! * an operation whose only use is the instruction right after it is fused
//!   with it where that pays (two arithmetic operations, still rounded one
//!   by one as in generated code; `|x| <= bound` and `&&` of the input
//!   validation; `is_finite` and `&&` of the hold).
//!
//! It calls the same `fsmc_runtime` kernels, in the same order, with the
//! same operands as generated code, so the two agree bit for bit. A step
//! allocates nothing.

use fsmc_dsl::model::Model;
use fsmc_runtime::{fuzzy, math, Command, Controller, Reference, State};

use crate::ir::*;
use crate::lower::{lower, LowerError};

/// Index into the value file.
type V = u32;

/// Number of input values: 15 state fields, 3 × 3 reference vectors, the
/// roll reference, dt.
const INPUTS: usize = 15 + 9 + 1 + 1;

/// Fields of the returned [`Command`], in [`Interpreted::command`] order.
const OUTPUTS: usize = 5 + 6 + 3 + 1;

/// One compiled operation: `d` is the destination, the rest are operands.
#[derive(Clone, Copy, Debug)]
enum Code {
    Neg(V, V),
    Abs(V, V),
    Sqrt(V, V),
    Sin(V, V),
    Cos(V, V),
    Asin(V, V),
    Tanh(V, V),
    Exp(V, V),
    Sign(V, V),
    WrapPi(V, V),
    IsFinite(V, V),
    Not(V, V),
    Add(V, V, V),
    Sub(V, V, V),
    Mul(V, V, V),
    Div(V, V, V),
    Atan2(V, V, V),
    Min(V, V, V),
    Max(V, V, V),
    Lt(V, V, V),
    Le(V, V, V),
    Ge(V, V, V),
    Eq(V, V, V),
    And(V, V, V),
    Or(V, V, V),
    // Two arithmetic operations, the first used only by the second:
    // `XyL`: d = (a x b) y c, `XyR`: d = c y (a x b), both rounded as written.
    AddaddL(V, V, V, V),
    AddaddR(V, V, V, V),
    AddsubL(V, V, V, V),
    AddsubR(V, V, V, V),
    AddmulL(V, V, V, V),
    AddmulR(V, V, V, V),
    SubaddL(V, V, V, V),
    SubaddR(V, V, V, V),
    SubsubL(V, V, V, V),
    SubsubR(V, V, V, V),
    SubmulL(V, V, V, V),
    SubmulR(V, V, V, V),
    MuladdL(V, V, V, V),
    MuladdR(V, V, V, V),
    MulsubL(V, V, V, V),
    MulsubR(V, V, V, V),
    MulmulL(V, V, V, V),
    MulmulR(V, V, V, V),
    /// `d = |a| <= c`.
    AbsLe(V, V, V),
    /// `d = e && |a| <= c`.
    AbsLeAnd(V, V, V, V),
    /// `d = e && a.is_finite()`.
    FiniteAnd(V, V, V),
    Clamp(V, V, V, V),
    /// `d = if c != 0 { a } else { b }`.
    Select(V, V, V, V),
    /// `d = if keep != 0 { prev } else { exp(a) }`.
    CachedExp(V, V, V, V),
    /// `(d_sin, d_cos) = sin_cos(a)`.
    SinCos(V, V, V),
    /// `d = kernel(a)`, the kernel by index into [`Interpreted::kernels`].
    Fuzzy(V, V, u32),
    /// End the step with the held command unless `a != 0`.
    HoldUnless(V),
}

/// A fuzzy kernel with its tables resolved.
#[derive(Clone, Debug)]
enum Kernel {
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

/// A controller that runs a [`Program`] directly.
#[derive(Clone, Debug)]
pub struct Interpreted {
    program: Program,
    /// Constants, literals, inputs, registers (booleans as 0/1).
    vals: Vec<f64>,
    /// Where the inputs start in `vals`.
    inputs_at: usize,
    code: Vec<Code>,
    kernels: Vec<Kernel>,
    /// `(register, slot)`: loads, run before the body.
    loads: Vec<(V, u32)>,
    /// `(slot, value)`: stores, run after the body, in program order.
    stores: Vec<(u32, V)>,
    /// `(command field, value)`: outputs, in program order.
    outputs: Vec<(u8, V)>,
    /// `(command field, slot)`: the command of a step that holds.
    held: Vec<(u8, u32)>,
    memory: Vec<f64>,
}

fn input_index(i: Input) -> usize {
    match i {
        Input::State(f) => f as usize,
        Input::Reference(RefField::Position(k)) => 15 + (k as usize % 3),
        Input::Reference(RefField::Velocity(k)) => 18 + (k as usize % 3),
        Input::Reference(RefField::Acceleration(k)) => 21 + (k as usize % 3),
        Input::Reference(RefField::Roll) => 24,
        Input::Dt => 25,
    }
}

fn output_index(f: OutputField) -> u8 {
    match f {
        OutputField::Thrust => 0,
        OutputField::DeltaA => 1,
        OutputField::DeltaE => 2,
        OutputField::DeltaR => 3,
        OutputField::DeltaT => 4,
        OutputField::Surface(c) => 5 + c as u8,
        OutputField::AttitudeReference(k) => 11 + (k % 3),
        OutputField::Held => 14,
    }
}

/// The fused code for instruction `op` (defining `d`) that consumes `prev`,
/// whose destination `md` has no other use; `None` when there is none.
fn fuse(prev: Code, md: V, d: V, op: &Op, val: &impl Fn(Operand) -> V) -> Option<Code> {
    use Code as C;
    match *op {
        Op::Bin(op2 @ (BinOp::Add | BinOp::Sub | BinOp::Mul), x, y) => {
            let (x, y) = (val(x), val(y));
            let (a, b, o1) = match prev {
                C::Add(_, a, b) => (a, b, 0),
                C::Sub(_, a, b) => (a, b, 1),
                C::Mul(_, a, b) => (a, b, 2),
                _ => return None,
            };
            let o2 = match op2 {
                BinOp::Add => 0,
                BinOp::Sub => 1,
                _ => 2,
            };
            let (left, c) = if x == md && y != md {
                (true, y)
            } else if y == md && x != md {
                (false, x)
            } else {
                return None;
            };
            Some(match (o1, o2, left) {
                (0, 0, true) => C::AddaddL(d, a, b, c),
                (0, 0, false) => C::AddaddR(d, a, b, c),
                (0, 1, true) => C::AddsubL(d, a, b, c),
                (0, 1, false) => C::AddsubR(d, a, b, c),
                (0, 2, true) => C::AddmulL(d, a, b, c),
                (0, 2, false) => C::AddmulR(d, a, b, c),
                (1, 0, true) => C::SubaddL(d, a, b, c),
                (1, 0, false) => C::SubaddR(d, a, b, c),
                (1, 1, true) => C::SubsubL(d, a, b, c),
                (1, 1, false) => C::SubsubR(d, a, b, c),
                (1, 2, true) => C::SubmulL(d, a, b, c),
                (1, 2, false) => C::SubmulR(d, a, b, c),
                (2, 0, true) => C::MuladdL(d, a, b, c),
                (2, 0, false) => C::MuladdR(d, a, b, c),
                (2, 1, true) => C::MulsubL(d, a, b, c),
                (2, 1, false) => C::MulsubR(d, a, b, c),
                (2, 2, true) => C::MulmulL(d, a, b, c),
                (2, 2, false) => C::MulmulR(d, a, b, c),
                _ => return None,
            })
        }
        Op::Bin(BinOp::Le, x, y) => match prev {
            C::Abs(_, a) if val(x) == md && val(y) != md => Some(C::AbsLe(d, a, val(y))),
            _ => None,
        },
        Op::Bin(BinOp::And, x, y) => {
            let (x, y) = (val(x), val(y));
            let e = if x == md && y != md {
                y
            } else if y == md && x != md {
                x
            } else {
                return None;
            };
            match prev {
                C::AbsLe(_, a, c) => Some(C::AbsLeAnd(d, a, c, e)),
                C::IsFinite(_, a) => Some(C::FiniteAnd(d, a, e)),
                _ => None,
            }
        }
        _ => None,
    }
}

impl Code {
    /// Every value-file index the code reads or writes.
    fn indices(&self) -> Vec<V> {
        use Code as C;
        match *self {
            C::Neg(d, a)
            | C::Abs(d, a)
            | C::Sqrt(d, a)
            | C::Sin(d, a)
            | C::Cos(d, a)
            | C::Asin(d, a)
            | C::Tanh(d, a)
            | C::Exp(d, a)
            | C::Sign(d, a)
            | C::WrapPi(d, a)
            | C::IsFinite(d, a)
            | C::Not(d, a)
            | C::Fuzzy(d, a, _) => vec![d, a],
            C::HoldUnless(a) => vec![a],
            C::Add(d, a, b)
            | C::Sub(d, a, b)
            | C::Mul(d, a, b)
            | C::Div(d, a, b)
            | C::Atan2(d, a, b)
            | C::Min(d, a, b)
            | C::Max(d, a, b)
            | C::Lt(d, a, b)
            | C::Le(d, a, b)
            | C::Ge(d, a, b)
            | C::Eq(d, a, b)
            | C::And(d, a, b)
            | C::Or(d, a, b)
            | C::AbsLe(d, a, b)
            | C::FiniteAnd(d, a, b)
            | C::SinCos(d, a, b) => vec![d, a, b],
            C::AddaddL(d, a, b, c)
            | C::AddaddR(d, a, b, c)
            | C::AddsubL(d, a, b, c)
            | C::AddsubR(d, a, b, c)
            | C::AddmulL(d, a, b, c)
            | C::AddmulR(d, a, b, c)
            | C::SubaddL(d, a, b, c)
            | C::SubaddR(d, a, b, c)
            | C::SubsubL(d, a, b, c)
            | C::SubsubR(d, a, b, c)
            | C::SubmulL(d, a, b, c)
            | C::SubmulR(d, a, b, c)
            | C::MuladdL(d, a, b, c)
            | C::MuladdR(d, a, b, c)
            | C::MulsubL(d, a, b, c)
            | C::MulsubR(d, a, b, c)
            | C::MulmulL(d, a, b, c)
            | C::MulmulR(d, a, b, c)
            | C::AbsLeAnd(d, a, b, c)
            | C::Clamp(d, a, b, c)
            | C::Select(d, a, b, c)
            | C::CachedExp(d, a, b, c) => vec![d, a, b, c],
        }
    }
}

/// Every fuzzy code names an existing kernel.
fn kernel_indices_ok(code: &[Code], n: usize) -> bool {
    code.iter()
        .all(|c| !matches!(*c, Code::Fuzzy(_, _, k) if k as usize >= n))
}

impl Interpreted {
    /// Lowers `model` and prepares the interpreter.
    pub fn new(model: &Model) -> Result<Self, LowerError> {
        Ok(Self::from_program(lower(model)?))
    }

    /// Prepares the interpreter for an already lowered program.
    pub fn from_program(program: Program) -> Self {
        let mut vals: Vec<f64> = program.consts.iter().map(|c| c.value).collect();
        // Literals, one slot per distinct bit pattern.
        let mut lits: Vec<(u64, V)> = Vec::new();
        for inst in &program.insts {
            for o in inst.op.operands() {
                if let Operand::Lit(v) = o {
                    if !lits.iter().any(|&(b, _)| b == v.to_bits()) {
                        lits.push((v.to_bits(), vals.len() as V));
                        vals.push(v);
                    }
                }
            }
        }
        let inputs_at = vals.len();
        vals.extend([0.0; INPUTS]);
        // Register i's value index; CosOf registers share their SinCos's
        // second destination.
        let n = program.insts.len();
        let mut reg = vec![0 as V; n];
        let mut cos_of = vec![None::<V>; n];
        for (i, inst) in program.insts.iter().enumerate() {
            reg[i] = match inst.op {
                Op::Input(f) => (inputs_at + input_index(f)) as V,
                Op::CosOf(Reg(j)) => match cos_of[j as usize] {
                    Some(v) => v,
                    None => {
                        vals.push(0.0);
                        (vals.len() - 1) as V
                    }
                },
                _ => {
                    vals.push(0.0);
                    (vals.len() - 1) as V
                }
            };
            if let Op::SinCos(_) = inst.op {
                vals.push(0.0);
                cos_of[i] = Some((vals.len() - 1) as V);
            }
        }
        let val = |o: Operand| -> V {
            match o {
                Operand::Reg(Reg(i)) => reg[i as usize],
                Operand::Const(ConstId(i)) => i,
                Operand::Lit(v) => lits
                    .iter()
                    .find(|&&(b, _)| b == v.to_bits())
                    .map(|&(_, k)| k)
                    .expect("every literal has a slot"),
            }
        };
        // Uses of each register, to fuse a multiply into its only user.
        let mut uses = vec![0u32; n];
        for inst in &program.insts {
            for o in inst.op.operands() {
                if let Operand::Reg(Reg(i)) = o {
                    uses[i as usize] += 1;
                }
            }
        }
        let tables = &program.tables;
        let numbers = |t: TableId| match &tables[t.0 as usize].data {
            TableData::Numbers(v) => v.clone(),
            TableData::Triangles(_) => Vec::new(),
        };
        let triangles = |t: TableId| match &tables[t.0 as usize].data {
            TableData::Triangles(v) => v.clone(),
            TableData::Numbers(_) => Vec::new(),
        };
        let mut code: Vec<Code> = Vec::with_capacity(n);
        let mut kernels = Vec::new();
        let (mut loads, mut stores, mut outputs) = (Vec::new(), Vec::new(), Vec::new());
        // The code emitted for the previous instruction, when its register
        // has exactly one use: the current instruction may absorb it.
        let mut last: Option<(usize, V)> = None;
        for (i, inst) in program.insts.iter().enumerate() {
            let d = reg[i];
            // Reads emit no code (inputs sit in the file, loads run in the
            // prologue), so they do not separate a producer from its user.
            let read = matches!(inst.op, Op::Input(_) | Op::CosOf(_) | Op::Load(_));
            if let Some((m, md)) = if read { None } else { last.take() } {
                if let Some(f) = fuse(code[m], md, d, &inst.op, &val) {
                    code[m] = f;
                    if uses[i] == 1 {
                        last = Some((m, d));
                    }
                    continue;
                }
            }
            let single = uses[i] == 1;
            let c = match inst.op {
                Op::Input(_) | Op::CosOf(_) => continue,
                Op::Load(SlotId(s)) => {
                    loads.push((d, s));
                    continue;
                }
                Op::HoldUnless(a) => Code::HoldUnless(val(a)),
                Op::Store(SlotId(s), a) => {
                    stores.push((s, val(a)));
                    continue;
                }
                Op::Output(f, a) => {
                    outputs.push((output_index(f), val(a)));
                    continue;
                }
                Op::Un(u, a) => {
                    let a = val(a);
                    match u {
                        UnOp::Neg => Code::Neg(d, a),
                        UnOp::Abs => Code::Abs(d, a),
                        UnOp::Sqrt => Code::Sqrt(d, a),
                        UnOp::Sin => Code::Sin(d, a),
                        UnOp::Cos => Code::Cos(d, a),
                        UnOp::Asin => Code::Asin(d, a),
                        UnOp::Tanh => Code::Tanh(d, a),
                        UnOp::Exp => Code::Exp(d, a),
                        UnOp::Sign => Code::Sign(d, a),
                        UnOp::WrapPi => Code::WrapPi(d, a),
                        UnOp::IsFinite => Code::IsFinite(d, a),
                        UnOp::Not => Code::Not(d, a),
                    }
                }
                Op::Bin(op, a, b) => {
                    let (a, b) = (val(a), val(b));
                    match op {
                        BinOp::Add => Code::Add(d, a, b),
                        BinOp::Sub => Code::Sub(d, a, b),
                        BinOp::Mul => Code::Mul(d, a, b),
                        BinOp::Div => Code::Div(d, a, b),
                        BinOp::Atan2 => Code::Atan2(d, a, b),
                        BinOp::Min => Code::Min(d, a, b),
                        BinOp::Max => Code::Max(d, a, b),
                        BinOp::Lt => Code::Lt(d, a, b),
                        BinOp::Le => Code::Le(d, a, b),
                        BinOp::Ge => Code::Ge(d, a, b),
                        BinOp::Eq => Code::Eq(d, a, b),
                        BinOp::And => Code::And(d, a, b),
                        BinOp::Or => Code::Or(d, a, b),
                    }
                }
                Op::Clamp(a, lo, hi) => Code::Clamp(d, val(a), val(lo), val(hi)),
                Op::Select(c, a, b) => Code::Select(d, val(c), val(a), val(b)),
                Op::CachedExp(keep, prev, a) => Code::CachedExp(d, val(keep), val(prev), val(a)),
                Op::SinCos(a) => Code::SinCos(d, cos_of[i].expect("allocated above"), val(a)),
                Op::Fuzzy(f, a) => {
                    let k = match f {
                        Fuzzy::Table {
                            knots,
                            values,
                            slopes,
                        } => Kernel::Table {
                            knots: numbers(knots),
                            values: numbers(values),
                            slopes: numbers(slopes),
                        },
                        Fuzzy::CenterOfAverage { input, peaks } => Kernel::CenterOfAverage {
                            input: triangles(input),
                            peaks: numbers(peaks),
                        },
                        Fuzzy::ClosedForm { table } => Kernel::ClosedForm(numbers(table)),
                        Fuzzy::Centroid {
                            input,
                            consequents,
                            lo,
                            hi,
                        } => Kernel::Centroid {
                            input: triangles(input),
                            consequents: triangles(consequents),
                            lo: program.consts[lo.0 as usize].value,
                            hi: program.consts[hi.0 as usize].value,
                        },
                    };
                    kernels.push(k);
                    Code::Fuzzy(d, val(a), (kernels.len() - 1) as u32)
                }
            };
            if single {
                last = Some((code.len(), d));
            }
            code.push(c);
        }
        let memory: Vec<f64> = program.memory.iter().map(|s| s.init).collect();
        // The invariant `run` relies on to index without checks: every
        // index is inside the value file (which never changes length),
        // memory, or the command.
        let n_vals = vals.len() as V;
        assert!(code.iter().all(|c| c.indices().iter().all(|&i| i < n_vals)));
        assert!(kernel_indices_ok(&code, kernels.len()));
        assert!(loads
            .iter()
            .all(|&(d, s)| d < n_vals && (s as usize) < memory.len()));
        assert!(stores
            .iter()
            .all(|&(s, a)| a < n_vals && (s as usize) < memory.len()));
        assert!(outputs
            .iter()
            .all(|&(f, a)| a < n_vals && (f as usize) < OUTPUTS));
        let held: Vec<(u8, u32)> = program
            .held
            .iter()
            .map(|&(f, SlotId(s))| (output_index(f), s))
            .collect();
        assert!(held
            .iter()
            .all(|&(f, s)| (f as usize) < OUTPUTS && (s as usize) < memory.len()));
        assert!(inputs_at + INPUTS <= vals.len());
        Interpreted {
            program,
            vals,
            inputs_at,
            code,
            kernels,
            loads,
            stores,
            outputs,
            held,
            memory,
        }
    }

    /// The program being interpreted.
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// The current memory, in [`Program::memory`] order (booleans as 0/1).
    pub fn memory(&self) -> &[f64] {
        &self.memory
    }

    /// One control step.
    pub fn run(&mut self, x: &State, r: &Reference, dt: f64) -> Command {
        let v = &mut self.vals;
        let inputs = [
            x.pn,
            x.pe,
            x.pd,
            x.u,
            x.v,
            x.w,
            x.phi,
            x.theta,
            x.psi,
            x.p,
            x.q,
            x.r,
            x.va,
            x.alpha,
            x.beta,
            r.position[0],
            r.position[1],
            r.position[2],
            r.velocity[0],
            r.velocity[1],
            r.velocity[2],
            r.acceleration[0],
            r.acceleration[1],
            r.acceleration[2],
            r.roll,
            dt,
        ];
        v[self.inputs_at..self.inputs_at + INPUTS].copy_from_slice(&inputs);
        for &(d, s) in &self.loads {
            v[d as usize] = self.memory[s as usize];
        }
        let p = v.as_mut_ptr();
        // SAFETY: `from_program` asserted that every index in `code` is
        // below `vals.len()`, and `vals` never changes length afterwards.
        macro_rules! r {
            ($i:expr) => {
                unsafe { *p.add($i as usize) }
            };
        }
        macro_rules! w {
            ($d:expr, $x:expr) => {{
                let x = $x;
                unsafe { *p.add($d as usize) = x }
            }};
        }
        let b = |t: bool| if t { 1.0 } else { 0.0 };
        for &c in &self.code {
            match c {
                Code::Neg(d, a) => w!(d, -r!(a)),
                Code::Abs(d, a) => w!(d, math::abs(r!(a))),
                Code::Sqrt(d, a) => w!(d, math::sqrt(r!(a))),
                Code::Sin(d, a) => w!(d, math::sin(r!(a))),
                Code::Cos(d, a) => w!(d, math::cos(r!(a))),
                Code::Asin(d, a) => w!(d, math::asin(r!(a))),
                Code::Tanh(d, a) => w!(d, math::tanh(r!(a))),
                Code::Exp(d, a) => w!(d, math::exp(r!(a))),
                Code::Sign(d, a) => w!(d, math::sign(r!(a))),
                Code::WrapPi(d, a) => w!(d, math::wrap_pi(r!(a))),
                Code::IsFinite(d, a) => w!(d, b(r!(a).is_finite())),
                Code::Not(d, a) => w!(d, b(r!(a) == 0.0)),
                Code::Add(d, a, c) => w!(d, r!(a) + r!(c)),
                Code::Sub(d, a, c) => w!(d, r!(a) - r!(c)),
                Code::Mul(d, a, c) => w!(d, r!(a) * r!(c)),
                Code::Div(d, a, c) => w!(d, r!(a) / r!(c)),
                Code::Atan2(d, a, c) => w!(d, math::atan2(r!(a), r!(c))),
                Code::Min(d, a, c) => w!(d, math::min(r!(a), r!(c))),
                Code::Max(d, a, c) => w!(d, math::max(r!(a), r!(c))),
                Code::Lt(d, a, c) => w!(d, b(r!(a) < r!(c))),
                Code::Le(d, a, c) => w!(d, b(r!(a) <= r!(c))),
                Code::Ge(d, a, c) => w!(d, b(r!(a) >= r!(c))),
                Code::Eq(d, a, c) => w!(d, b(r!(a) == r!(c))),
                Code::And(d, a, c) => w!(d, b((r!(a) != 0.0) & (r!(c) != 0.0))),
                Code::Or(d, a, c) => w!(d, b((r!(a) != 0.0) | (r!(c) != 0.0))),
                Code::AddaddL(d, a, m, c) => w!(d, (r!(a) + r!(m)) + r!(c)),
                Code::AddaddR(d, a, m, c) => w!(d, r!(c) + (r!(a) + r!(m))),
                Code::AddsubL(d, a, m, c) => w!(d, (r!(a) + r!(m)) - r!(c)),
                Code::AddsubR(d, a, m, c) => w!(d, r!(c) - (r!(a) + r!(m))),
                Code::AddmulL(d, a, m, c) => w!(d, (r!(a) + r!(m)) * r!(c)),
                Code::AddmulR(d, a, m, c) => w!(d, r!(c) * (r!(a) + r!(m))),
                Code::SubaddL(d, a, m, c) => w!(d, (r!(a) - r!(m)) + r!(c)),
                Code::SubaddR(d, a, m, c) => w!(d, r!(c) + (r!(a) - r!(m))),
                Code::SubsubL(d, a, m, c) => w!(d, (r!(a) - r!(m)) - r!(c)),
                Code::SubsubR(d, a, m, c) => w!(d, r!(c) - (r!(a) - r!(m))),
                Code::SubmulL(d, a, m, c) => w!(d, (r!(a) - r!(m)) * r!(c)),
                Code::SubmulR(d, a, m, c) => w!(d, r!(c) * (r!(a) - r!(m))),
                Code::MuladdL(d, a, m, c) => w!(d, (r!(a) * r!(m)) + r!(c)),
                Code::MuladdR(d, a, m, c) => w!(d, r!(c) + (r!(a) * r!(m))),
                Code::MulsubL(d, a, m, c) => w!(d, (r!(a) * r!(m)) - r!(c)),
                Code::MulsubR(d, a, m, c) => w!(d, r!(c) - (r!(a) * r!(m))),
                Code::MulmulL(d, a, m, c) => w!(d, (r!(a) * r!(m)) * r!(c)),
                Code::MulmulR(d, a, m, c) => w!(d, r!(c) * (r!(a) * r!(m))),
                Code::AbsLe(d, a, c) => w!(d, b(math::abs(r!(a)) <= r!(c))),
                Code::AbsLeAnd(d, a, c, e) => {
                    w!(d, b((r!(e) != 0.0) & (math::abs(r!(a)) <= r!(c))))
                }
                Code::FiniteAnd(d, a, e) => w!(d, b((r!(e) != 0.0) & r!(a).is_finite())),
                Code::Clamp(d, a, lo, hi) => w!(d, math::clamp(r!(a), r!(lo), r!(hi))),
                Code::Select(d, c, a, e) => w!(d, if r!(c) != 0.0 { r!(a) } else { r!(e) }),
                Code::CachedExp(d, keep, prev, a) => w!(
                    d,
                    if r!(keep) != 0.0 {
                        r!(prev)
                    } else {
                        math::exp(r!(a))
                    }
                ),
                Code::SinCos(d, dc, a) => {
                    let (s, c) = math::sin_cos(r!(a));
                    w!(d, s);
                    w!(dc, c);
                }
                Code::Fuzzy(d, a, k) => {
                    let a = r!(a);
                    let f = match &self.kernels[k as usize] {
                        Kernel::Table {
                            knots,
                            values,
                            slopes,
                        } => fuzzy::piecewise_linear(a, knots, values, slopes),
                        Kernel::CenterOfAverage { input, peaks } => {
                            fuzzy::center_of_average(a, input, peaks)
                        }
                        Kernel::ClosedForm(table) => fuzzy::closed_form(a, table),
                        Kernel::Centroid {
                            input,
                            consequents,
                            lo,
                            hi,
                        } => fuzzy::centroid(a, input, consequents, *lo, *hi),
                    };
                    w!(d, f);
                }
                Code::HoldUnless(a) => {
                    if r!(a) == 0.0 {
                        let mut out = [0.0; OUTPUTS];
                        for &(f, s) in &self.held {
                            out[f as usize] = self.memory[s as usize];
                        }
                        out[output_index(OutputField::Held) as usize] = 1.0;
                        return command(&out);
                    }
                }
            }
        }
        for &(s, a) in &self.stores {
            self.memory[s as usize] = v[a as usize];
        }
        let mut out = [0.0; OUTPUTS];
        for &(f, a) in &self.outputs {
            out[f as usize] = v[a as usize];
        }
        command(&out)
    }
}

/// The command of the fields in [`output_index`] order (booleans as 0/1).
fn command(out: &[f64; OUTPUTS]) -> Command {
    Command {
        thrust: out[0],
        delta_a: out[1],
        delta_e: out[2],
        delta_r: out[3],
        delta_t: out[4],
        surfaces: [out[5], out[6], out[7], out[8], out[9], out[10]],
        attitude_reference: [out[11], out[12], out[13]],
        held: out[14] != 0.0,
    }
}

impl Controller for Interpreted {
    fn step(&mut self, state: &State, reference: &Reference, dt: f64) -> Command {
        self.run(state, reference, dt)
    }

    fn reset(&mut self) {
        for (m, s) in self.memory.iter_mut().zip(&self.program.memory) {
            *m = s.init;
        }
    }
}
