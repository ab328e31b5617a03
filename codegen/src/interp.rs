//! Interpreter of a lowered [`Program`]: flies any spec without compiling
//! Rust, and is the oracle the generated code is tested against.
//!
//! It executes the instructions in order on a preallocated register file and
//! calls the same `fsmc_runtime` kernels as generated code, so the two agree
//! bit for bit. A step allocates nothing.

use fsmc_dsl::model::Model;
use fsmc_runtime::{fuzzy, math, Command, Controller, Reference, State};

use crate::ir::*;
use crate::lower::{lower, LowerError};

/// A controller that runs a [`Program`] directly.
#[derive(Clone, Debug)]
pub struct Interpreted {
    program: Program,
    /// Constant values by [`ConstId`].
    consts: Vec<f64>,
    /// Numeric tables and triangle tables by [`TableId`] (one is empty).
    numbers: Vec<Vec<f64>>,
    triangles: Vec<Vec<[f64; 3]>>,
    /// One register per instruction (booleans as 0/1).
    regs: Vec<f64>,
    /// The cos half of each `SinCos` instruction.
    aux: Vec<f64>,
    memory: Vec<f64>,
}

impl Interpreted {
    /// Lowers `model` and prepares the interpreter.
    pub fn new(model: &Model) -> Result<Self, LowerError> {
        Ok(Self::from_program(lower(model)?))
    }

    /// Prepares the interpreter for an already lowered program.
    pub fn from_program(program: Program) -> Self {
        let consts = program.consts.iter().map(|c| c.value).collect();
        let mut numbers = Vec::new();
        let mut triangles = Vec::new();
        for t in &program.tables {
            match &t.data {
                TableData::Numbers(v) => {
                    numbers.push(v.clone());
                    triangles.push(Vec::new());
                }
                TableData::Triangles(v) => {
                    numbers.push(Vec::new());
                    triangles.push(v.clone());
                }
            }
        }
        let regs = vec![0.0; program.insts.len()];
        let aux = vec![0.0; program.insts.len()];
        let memory = program.memory.iter().map(|s| s.init).collect();
        Interpreted {
            program,
            consts,
            numbers,
            triangles,
            regs,
            aux,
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

    #[inline]
    fn val(&self, o: Operand) -> f64 {
        match o {
            Operand::Reg(Reg(i)) => self.regs[i as usize],
            Operand::Const(ConstId(i)) => self.consts[i as usize],
            Operand::Lit(v) => v,
        }
    }

    #[inline]
    fn truth(&self, o: Operand) -> bool {
        self.val(o) != 0.0
    }

    /// One control step.
    pub fn run(&mut self, x: &State, r: &Reference, dt: f64) -> Command {
        let mut out = Command::default();
        let b = |v: bool| if v { 1.0 } else { 0.0 };
        for i in 0..self.program.insts.len() {
            let op = self.program.insts[i].op;
            let v = match op {
                Op::Input(Input::State(f)) => f.get(x),
                Op::Input(Input::Reference(f)) => f.get(r),
                Op::Input(Input::Dt) => dt,
                Op::Load(SlotId(s)) => self.memory[s as usize],
                Op::Un(u, a) => {
                    let a = self.val(a);
                    match u {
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
                        UnOp::IsFinite => b(a.is_finite()),
                        UnOp::Not => b(a == 0.0),
                    }
                }
                Op::Bin(op, a, c) => {
                    let (a, c) = (self.val(a), self.val(c));
                    match op {
                        BinOp::Add => a + c,
                        BinOp::Sub => a - c,
                        BinOp::Mul => a * c,
                        BinOp::Div => a / c,
                        BinOp::Atan2 => math::atan2(a, c),
                        BinOp::Min => math::min(a, c),
                        BinOp::Max => math::max(a, c),
                        BinOp::Lt => b(a < c),
                        BinOp::Le => b(a <= c),
                        BinOp::Ge => b(a >= c),
                        BinOp::And => b(a != 0.0 && c != 0.0),
                        BinOp::Or => b(a != 0.0 || c != 0.0),
                    }
                }
                Op::SinCos(a) => {
                    let (s, c) = math::sin_cos(self.val(a));
                    self.aux[i] = c;
                    s
                }
                Op::CosOf(Reg(j)) => self.aux[j as usize],
                Op::Clamp(a, lo, hi) => math::clamp(self.val(a), self.val(lo), self.val(hi)),
                Op::Select(c, a, e) => {
                    if self.truth(c) {
                        self.val(a)
                    } else {
                        self.val(e)
                    }
                }
                Op::Fuzzy(f, a) => {
                    let a = self.val(a);
                    match f {
                        Fuzzy::Table {
                            knots,
                            values,
                            slopes,
                        } => fuzzy::piecewise_linear(
                            a,
                            &self.numbers[knots.0 as usize],
                            &self.numbers[values.0 as usize],
                            &self.numbers[slopes.0 as usize],
                        ),
                        Fuzzy::CenterOfAverage { input, peaks } => fuzzy::center_of_average(
                            a,
                            &self.triangles[input.0 as usize],
                            &self.numbers[peaks.0 as usize],
                        ),
                        Fuzzy::Centroid {
                            input,
                            consequents,
                            lo,
                            hi,
                        } => fuzzy::centroid(
                            a,
                            &self.triangles[input.0 as usize],
                            &self.triangles[consequents.0 as usize],
                            self.consts[lo.0 as usize],
                            self.consts[hi.0 as usize],
                        ),
                    }
                }
                Op::Store(SlotId(s), a) => {
                    self.memory[s as usize] = self.val(a);
                    0.0
                }
                Op::Output(f, a) => {
                    let v = self.val(a);
                    match f {
                        OutputField::Thrust => out.thrust = v,
                        OutputField::DeltaA => out.delta_a = v,
                        OutputField::DeltaE => out.delta_e = v,
                        OutputField::DeltaR => out.delta_r = v,
                        OutputField::DeltaT => out.delta_t = v,
                        OutputField::Surface(c) => out.surfaces[c as usize] = v,
                        OutputField::AttitudeReference(k) => {
                            out.attitude_reference[k as usize % 3] = v
                        }
                        OutputField::Held => out.held = v != 0.0,
                    }
                    0.0
                }
            };
            self.regs[i] = v;
        }
        out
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
