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
//! * a multiply whose only use is the add or subtract right after it is
//!   fused into one operation (still two roundings, as in generated code).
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
    And(V, V, V),
    Or(V, V, V),
    /// `d = a * b + c`.
    MulAdd(V, V, V, V),
    /// `d = a * b - c`.
    MulSub(V, V, V, V),
    /// `d = c + a * b`.
    AddMul(V, V, V, V),
    /// `d = c - a * b`.
    SubMul(V, V, V, V),
    Clamp(V, V, V, V),
    /// `d = if c != 0 { a } else { b }`.
    Select(V, V, V, V),
    /// `(d_sin, d_cos) = sin_cos(a)`.
    SinCos(V, V, V),
    /// `d = kernel(a)`, the kernel by index into [`Interpreted::kernels`].
    Fuzzy(V, V, u32),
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
        // The multiply defined by the previous instruction, if it is still
        // the last code emitted and has exactly one use.
        let mut last_mul: Option<(usize, V, V, V)> = None;
        for (i, inst) in program.insts.iter().enumerate() {
            let d = reg[i];
            let mut fused = false;
            if let (Op::Bin(op @ (BinOp::Add | BinOp::Sub), a, b), Some((m, md, ma, mb))) =
                (inst.op, last_mul)
            {
                let (va, vb) = (val(a), val(b));
                let fuse = match op {
                    BinOp::Add if va == md && vb != md => Some(Code::MulAdd(d, ma, mb, vb)),
                    BinOp::Add if vb == md && va != md => Some(Code::AddMul(d, ma, mb, va)),
                    BinOp::Sub if va == md && vb != md => Some(Code::MulSub(d, ma, mb, vb)),
                    BinOp::Sub if vb == md && va != md => Some(Code::SubMul(d, ma, mb, va)),
                    _ => None,
                };
                if let Some(f) = fuse {
                    code[m] = f;
                    fused = true;
                }
            }
            last_mul = None;
            if fused {
                continue;
            }
            let c = match inst.op {
                Op::Input(_) | Op::CosOf(_) => continue,
                Op::Load(SlotId(s)) => {
                    loads.push((d, s));
                    continue;
                }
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
                        BinOp::Mul => {
                            if uses[i] == 1 {
                                last_mul = Some((code.len(), d, a, b));
                            }
                            Code::Mul(d, a, b)
                        }
                        BinOp::Div => Code::Div(d, a, b),
                        BinOp::Atan2 => Code::Atan2(d, a, b),
                        BinOp::Min => Code::Min(d, a, b),
                        BinOp::Max => Code::Max(d, a, b),
                        BinOp::Lt => Code::Lt(d, a, b),
                        BinOp::Le => Code::Le(d, a, b),
                        BinOp::Ge => Code::Ge(d, a, b),
                        BinOp::And => Code::And(d, a, b),
                        BinOp::Or => Code::Or(d, a, b),
                    }
                }
                Op::Clamp(a, lo, hi) => Code::Clamp(d, val(a), val(lo), val(hi)),
                Op::Select(c, a, b) => Code::Select(d, val(c), val(a), val(b)),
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
            code.push(c);
        }
        let memory = program.memory.iter().map(|s| s.init).collect();
        Interpreted {
            program,
            vals,
            inputs_at,
            code,
            kernels,
            loads,
            stores,
            outputs,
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
        let b = |t: bool| if t { 1.0 } else { 0.0 };
        for &c in &self.code {
            match c {
                Code::Neg(d, a) => v[d as usize] = -v[a as usize],
                Code::Abs(d, a) => v[d as usize] = math::abs(v[a as usize]),
                Code::Sqrt(d, a) => v[d as usize] = math::sqrt(v[a as usize]),
                Code::Sin(d, a) => v[d as usize] = math::sin(v[a as usize]),
                Code::Cos(d, a) => v[d as usize] = math::cos(v[a as usize]),
                Code::Asin(d, a) => v[d as usize] = math::asin(v[a as usize]),
                Code::Tanh(d, a) => v[d as usize] = math::tanh(v[a as usize]),
                Code::Exp(d, a) => v[d as usize] = math::exp(v[a as usize]),
                Code::Sign(d, a) => v[d as usize] = math::sign(v[a as usize]),
                Code::WrapPi(d, a) => v[d as usize] = math::wrap_pi(v[a as usize]),
                Code::IsFinite(d, a) => v[d as usize] = b(v[a as usize].is_finite()),
                Code::Not(d, a) => v[d as usize] = b(v[a as usize] == 0.0),
                Code::Add(d, a, c) => v[d as usize] = v[a as usize] + v[c as usize],
                Code::Sub(d, a, c) => v[d as usize] = v[a as usize] - v[c as usize],
                Code::Mul(d, a, c) => v[d as usize] = v[a as usize] * v[c as usize],
                Code::Div(d, a, c) => v[d as usize] = v[a as usize] / v[c as usize],
                Code::Atan2(d, a, c) => v[d as usize] = math::atan2(v[a as usize], v[c as usize]),
                Code::Min(d, a, c) => v[d as usize] = math::min(v[a as usize], v[c as usize]),
                Code::Max(d, a, c) => v[d as usize] = math::max(v[a as usize], v[c as usize]),
                Code::Lt(d, a, c) => v[d as usize] = b(v[a as usize] < v[c as usize]),
                Code::Le(d, a, c) => v[d as usize] = b(v[a as usize] <= v[c as usize]),
                Code::Ge(d, a, c) => v[d as usize] = b(v[a as usize] >= v[c as usize]),
                Code::And(d, a, c) => {
                    v[d as usize] = b(v[a as usize] != 0.0 && v[c as usize] != 0.0)
                }
                Code::Or(d, a, c) => {
                    v[d as usize] = b(v[a as usize] != 0.0 || v[c as usize] != 0.0)
                }
                Code::MulAdd(d, a, m, c) => {
                    v[d as usize] = v[a as usize] * v[m as usize] + v[c as usize]
                }
                Code::MulSub(d, a, m, c) => {
                    v[d as usize] = v[a as usize] * v[m as usize] - v[c as usize]
                }
                Code::AddMul(d, a, m, c) => {
                    v[d as usize] = v[c as usize] + v[a as usize] * v[m as usize]
                }
                Code::SubMul(d, a, m, c) => {
                    v[d as usize] = v[c as usize] - v[a as usize] * v[m as usize]
                }
                Code::Clamp(d, a, lo, hi) => {
                    v[d as usize] = math::clamp(v[a as usize], v[lo as usize], v[hi as usize])
                }
                Code::Select(d, c, a, e) => {
                    v[d as usize] = if v[c as usize] != 0.0 {
                        v[a as usize]
                    } else {
                        v[e as usize]
                    }
                }
                Code::SinCos(d, dc, a) => {
                    let (s, c) = math::sin_cos(v[a as usize]);
                    v[d as usize] = s;
                    v[dc as usize] = c;
                }
                Code::Fuzzy(d, a, k) => {
                    let a = v[a as usize];
                    v[d as usize] = match &self.kernels[k as usize] {
                        Kernel::Table {
                            knots,
                            values,
                            slopes,
                        } => fuzzy::piecewise_linear(a, knots, values, slopes),
                        Kernel::CenterOfAverage { input, peaks } => {
                            fuzzy::center_of_average(a, input, peaks)
                        }
                        Kernel::Centroid {
                            input,
                            consequents,
                            lo,
                            hi,
                        } => fuzzy::centroid(a, input, consequents, *lo, *hi),
                    };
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
