//! Interpreter of a lowered [`Program`]: flies any spec without compiling
//! Rust, fast. It is tested against the plain evaluator
//! [`crate::ir::eval`] (random programs using every operation, and every
//! spec: `codegen/tests/eval.rs`), and generated code against it.
//!
//! [`Interpreted::from_program`] compiles the program once into a short
//! list of codes, so a step does little but arithmetic:
//! * one value file holds constants, literals, the step's inputs, the
//!   controller memory and every register, so every operand is a plain
//!   index (no per-operand dispatch). A load is no code at all: its
//!   register *is* the memory slot, which only the epilogue's stores
//!   overwrite, after the body has run and the command has been read (the
//!   IR puts every store after every load; a store of a slot that an
//!   earlier store overwrites reads a copy taken at the end of the body);
//! * a code whose result has one use is fused into its user wherever the
//!   two sit in the program, when a kind for the pair exists: up to four
//!   arithmetic operations (`c - a * b`, `a * b + c * e`,
//!   `x + k * (a - b)`, …), still rounded one by one in the program's
//!   order, and a comparison into its `select`. Fusing is exact because
//!   registers are SSA: the producer's operands still hold their values
//!   when the user runs;
//! * a tree of `&&` (the input validation with the hold's finiteness test)
//!   is one code over lists of `|x| <= bound`, `x` finite and plain
//!   booleans, and `Σ (x - x) == 0` is "every `x` finite" (`x - x` is 0
//!   for finite `x` and NaN otherwise, in any order of the sum). Both are
//!   booleans, identical to the program's.
//!
//! The benchmark's lift spec (`codegen/benches/baseline/specs/`) lowers to
//! 510 instructions and compiles to 169 codes, which `run` executes in
//! program order with one `match` each; each arm reads only its own
//! operand slots. (Grouping codes of one kind into runs, each run one
//! loop, was measured too: with this many kinds a run averages fewer than
//! three codes and costs more to enter than the `match` it saves.)
//!
//! It calls the same `fsmc_runtime` kernels, with the same operands, as
//! generated code, so the two agree bit for bit. A step allocates nothing.
//!
//! It runs in the program's precision: `Interpreted` (f64) or
//! `Interpreted<f32>`, whose value file is f32 and whose kernels are
//! `math32` and the f32 fuzzy kernels, bit for bit the generated f32 code;
//! [`AnyPrecision`] holds either and flies it as an f64 controller
//! (docs/precision.md).

use fsmc_dsl::model::Model;
use fsmc_runtime::{Command, Controller, Real, Reference, State, Widened};

use crate::ir::eval::{Float, Kernel, Kernel2};
use crate::ir::*;
use crate::lower::{lower, lower_in, LowerError};

/// Index into the value file.
type V = u32;

/// Number of input values: 15 state fields, 3 × 3 reference vectors, the
/// roll reference, dt.
const INPUTS: usize = 15 + 9 + 1 + 1;

/// Fields of the returned [`Command`], in [`output_index`] order.
const OUTPUTS: usize = 5 + 6 + 3 + 1;

/// Operand slots of one code: destinations, then the values read.
const W: usize = 7;

/// What a code computes. Its slots are its destinations, then the values
/// it reads ([`Kind::shape`]), in the order the formulas below name them
/// (`d` first).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Neg,
    Abs,
    Sqrt,
    Sin,
    Cos,
    Asin,
    Tanh,
    Exp,
    Sign,
    WrapPi,
    IsFinite,
    Not,
    /// `d = a` (a store's value, read before the stores overwrite memory).
    Copy,
    Add,
    Sub,
    Mul,
    Div,
    Atan2,
    Min,
    Max,
    Lt,
    Le,
    Ge,
    Eq,
    And,
    Or,
    // Two arithmetic operations, the first used only by the second:
    // `XyL`: d = (a x b) y c, `XyR`: d = c y (a x b), both rounded as written.
    AddaddL,
    AddaddR,
    AddsubL,
    AddsubR,
    AddmulL,
    AddmulR,
    SubaddL,
    SubaddR,
    SubsubL,
    SubsubR,
    SubmulL,
    SubmulR,
    MuladdL,
    MuladdR,
    MulsubL,
    MulsubR,
    MulmulL,
    MulmulR,
    /// `d = a * b + c * e`.
    Mul2add,
    /// `d = a * b - c * e`.
    Mul2sub,
    /// `d = clamp(a * b, lo, hi)`.
    MulClamp,
    // Three or four operations, each result used only by the next:
    /// `d = (a * b + c * e) + f * g`.
    Mul3add,
    /// `d = (c - a * b) - e * f`.
    MulsubRsub,
    /// `d = k * (a - b) - e * f`.
    DiffmulSub,
    /// `d = e * (c - a * b) - f * g`.
    MulsubRmulSub,
    /// `d = x + k * (a - b)`.
    AddDiffmul,
    /// `d = x + (a + b) * c`.
    AddSummul,
    /// `d = (c - a * b) * e`.
    MulsubRmul,
    /// `d = (c + a * b) * e`.
    MuladdRmul,
    /// `d = (a * b - c) * e`.
    MulsubLmul,
    /// `d = (c + a * b) / e`.
    MuladdRdiv,
    /// `d = clamp(c - a * b, lo, hi)`.
    MulsubRclamp,
    /// `d = c - k * clamp(a * b, lo, hi)`.
    MulClampSub,
    /// `d = if c != 0 { a } else { b } - e`.
    SelectSub,
    /// `d = if a >= b { x } else { y }`.
    GeSelect,
    /// `d = if a < b { x } else { y }`.
    LtSelect,
    Clamp,
    /// `d = if c != 0 { a } else { b }`.
    Select,
    /// `d = if keep != 0 { prev } else { exp(a) }`.
    CachedExp,
    /// `(d_sin, d_cos) = sin_cos(a)`.
    SinCos,
    /// `d = kernel(a)`, the kernel by index into [`Interpreted::kernels`]
    /// (the code's third slot, not a value).
    Fuzzy,
    /// `d = kernel(x, y)`, a two-input kernel by index into
    /// [`Interpreted::kernels2`] (the code's fourth slot, not a value).
    Fuzzy2,
    /// `d = ` every `|x| <= bound`, every `x` finite and every `e != 0`:
    /// slots `[d, start, n_abs, n_finite, n_bool]` name the lists in
    /// [`Interpreted::lists`] (`(x, bound)` pairs, then the `x`s, then the
    /// `e`s), not values.
    All,
    /// End the step with the held command unless `a != 0`.
    HoldUnless,
}

/// `PAIRS[x][y][right]`: the fused kind of `x` then `y` (0 add, 1 sub,
/// 2 mul), the first result on the left of the second (`right` 0) or on
/// its right (1).
const PAIRS: [[[Kind; 2]; 3]; 3] = {
    use Kind as K;
    [
        [
            [K::AddaddL, K::AddaddR],
            [K::AddsubL, K::AddsubR],
            [K::AddmulL, K::AddmulR],
        ],
        [
            [K::SubaddL, K::SubaddR],
            [K::SubsubL, K::SubsubR],
            [K::SubmulL, K::SubmulR],
        ],
        [
            [K::MuladdL, K::MuladdR],
            [K::MulsubL, K::MulsubR],
            [K::MulmulL, K::MulmulR],
        ],
    ]
};

impl Kind {
    /// (destinations, values read): the code's first slots, in this order.
    fn shape(self) -> (usize, usize) {
        use Kind as K;
        match self {
            K::HoldUnless => (0, 1),
            K::SinCos => (2, 1),
            K::All => (1, 0),
            K::Neg
            | K::Abs
            | K::Sqrt
            | K::Sin
            | K::Cos
            | K::Asin
            | K::Tanh
            | K::Exp
            | K::Sign
            | K::WrapPi
            | K::IsFinite
            | K::Not
            | K::Copy
            | K::Fuzzy => (1, 1),
            K::Add
            | K::Sub
            | K::Mul
            | K::Div
            | K::Atan2
            | K::Min
            | K::Max
            | K::Lt
            | K::Le
            | K::Ge
            | K::Eq
            | K::And
            | K::Or
            | K::Fuzzy2 => (1, 2),
            K::Mul2add
            | K::Mul2sub
            | K::MulClamp
            | K::AddDiffmul
            | K::AddSummul
            | K::MulsubRmul
            | K::MuladdRmul
            | K::MulsubLmul
            | K::MuladdRdiv
            | K::SelectSub
            | K::GeSelect
            | K::LtSelect => (1, 4),
            K::MulsubRsub | K::DiffmulSub | K::MulsubRclamp => (1, 5),
            K::Mul3add | K::MulsubRmulSub | K::MulClampSub => (1, 6),
            _ => (1, 3),
        }
    }

    /// 0, 1, 2 for add, sub, mul: the kinds [`PAIRS`] fuses.
    fn arith(self) -> Option<usize> {
        match self {
            Kind::Add => Some(0),
            Kind::Sub => Some(1),
            Kind::Mul => Some(2),
            _ => None,
        }
    }
}

/// One compiled operation.
#[derive(Clone, Copy, Debug)]
struct Code {
    kind: Kind,
    v: [V; W],
}

impl Code {
    fn new(kind: Kind, ops: &[V]) -> Code {
        let mut v = [0; W];
        v[..ops.len()].copy_from_slice(ops);
        Code { kind, v }
    }

    fn dests(&self) -> &[V] {
        &self.v[..self.kind.shape().0]
    }

    fn reads(&self) -> &[V] {
        let (d, r) = self.kind.shape();
        &self.v[d..d + r]
    }
}

/// A code being compiled, with the lists of a [`Kind::All`].
#[derive(Clone, Debug, Default)]
struct Lists {
    abs: Vec<[V; 2]>,
    finite: Vec<V>,
    bools: Vec<V>,
}

/// The code of `c` with `p`, whose result `c` reads exactly once and
/// nothing else reads, fused into it; `None` when there is no such kind.
fn fuse(p: Code, c: Code) -> Option<Code> {
    use Kind as K;
    let (m, d) = (p.v[0], c.v[0]);
    let (q, r) = (p.reads(), c.reads());
    // Where `c` reads `m`, and its other operands in order.
    let at = r.iter().position(|&x| x == m)?;
    let o: Vec<V> = r.iter().copied().filter(|&x| x != m).collect();
    if o.len() + 1 != r.len() {
        return None;
    }
    let (kind, ops): (Kind, Vec<V>) = match (p.kind, c.kind, at) {
        (K::Add | K::Sub | K::Mul, K::Add | K::Sub | K::Mul, _) => {
            let (o1, o2) = (p.kind.arith()?, c.kind.arith()?);
            (PAIRS[o1][o2][at], vec![q[0], q[1], o[0]])
        }
        // A second product: `(x * y) ± (a * b)` or `(a * b) ± (x * y)`.
        (K::Mul, K::MuladdL, 2) => (K::Mul2add, vec![r[0], r[1], q[0], q[1]]),
        (K::Mul, K::MulsubL, 2) => (K::Mul2sub, vec![r[0], r[1], q[0], q[1]]),
        (K::Mul, K::MuladdR, 2) => (K::Mul2add, vec![q[0], q[1], r[0], r[1]]),
        (K::Mul, K::MulsubR, 2) => (K::Mul2sub, vec![q[0], q[1], r[0], r[1]]),
        (K::Mul2add, K::MuladdR, 2) => (K::Mul3add, [q, &r[..2]].concat()),
        (K::MulsubR, K::MulsubR, 2) => (K::MulsubRsub, [q, &r[..2]].concat()),
        (K::SubmulR, K::MulsubR, 2) => (K::DiffmulSub, [q, &r[..2]].concat()),
        (K::MulsubR, K::Mul2sub, 1) => (K::MulsubRmulSub, [q, &o].concat()),
        // A pair, then one more operation with a plain operand.
        (K::SubmulR, K::Add, 1) => (K::AddDiffmul, [q, &o].concat()),
        (K::AddmulL, K::Add, 1) => (K::AddSummul, [q, &o].concat()),
        (K::MulsubR, K::Mul, 0) => (K::MulsubRmul, [q, &o].concat()),
        (K::MuladdR, K::Mul, 0) => (K::MuladdRmul, [q, &o].concat()),
        (K::MulsubL, K::Mul, 0) => (K::MulsubLmul, [q, &o].concat()),
        (K::MuladdR, K::Div, 0) => (K::MuladdRdiv, [q, &o].concat()),
        (K::Mul, K::Clamp, 0) => (K::MulClamp, [q, &o].concat()),
        (K::MulsubR, K::Clamp, 0) => (K::MulsubRclamp, [q, &o].concat()),
        (K::MulClamp, K::MulsubR, 1) => (K::MulClampSub, [q, &o].concat()),
        (K::Select, K::Sub, 0) => (K::SelectSub, [q, &o].concat()),
        (K::Ge, K::Select, 0) => (K::GeSelect, [q, &o].concat()),
        (K::Lt, K::Select, 0) => (K::LtSelect, [q, &o].concat()),
        _ => return None,
    };
    Some(Code::new(kind, &[&[d][..], &ops].concat()))
}

/// The code defining each value index (`usize::MAX` for none).
fn definitions(codes: &[Option<Code>], n_vals: usize) -> Vec<usize> {
    let mut def = vec![usize::MAX; n_vals];
    for (i, c) in codes.iter().enumerate() {
        for &d in c.as_ref().map_or(&[][..], |c| c.dests()) {
            def[d as usize] = i;
        }
    }
    def
}

/// Rewrites every `x == 0` of a sum of `y - y` terms as one [`Kind::All`]
/// over the `y`s being finite: `y - y` is 0 for finite `y` and NaN for ±∞
/// and NaN, so the sum is 0 exactly when every `y` is finite, whatever the
/// order of the additions. Every term and partial sum must have no other
/// use; they are removed.
fn finite_sums(
    codes: &mut [Option<Code>],
    lists: &mut [Lists],
    uses: &[u32],
    zero: impl Fn(V) -> bool,
) {
    let def = definitions(codes, uses.len());
    for i in 0..codes.len() {
        let Some(c) = codes[i] else { continue };
        if c.kind != Kind::Eq {
            continue;
        }
        let [d, x, y, ..] = c.v;
        let sum = if zero(y) { x } else { y };
        if !zero(if sum == x { y } else { x }) {
            continue;
        }
        let (mut terms, mut removed, mut stack) = (Vec::new(), Vec::new(), vec![sum]);
        while let Some(s) = stack.pop() {
            let p = def[s as usize];
            let Some(pc) = codes
                .get(p)
                .copied()
                .flatten()
                .filter(|_| uses[s as usize] == 1)
            else {
                terms.clear();
                break;
            };
            match pc.kind {
                Kind::Sub if pc.v[1] == pc.v[2] => terms.push(pc.v[1]),
                Kind::Add => stack.extend([pc.v[1], pc.v[2]]),
                _ => {
                    terms.clear();
                    break;
                }
            }
            removed.push(p);
        }
        if terms.is_empty() {
            continue;
        }
        for p in removed {
            codes[p] = None;
        }
        codes[i] = Some(Code::new(Kind::All, &[d]));
        lists[i].finite = terms;
    }
}

/// Rewrites every tree of `&&` (of two or more tests, not all of them
/// plain booleans) as one [`Kind::All`]: `|x| <= bound` leaves, `is_finite`
/// leaves and earlier `All`s join its lists, any other leaf is a boolean.
/// `&&` of booleans does not depend on their order. Inner nodes and the
/// absorbed tests must have no other use; they are removed.
fn and_trees(codes: &mut [Option<Code>], lists: &mut [Lists], uses: &[u32]) {
    let def = definitions(codes, uses.len());
    // The single-use producer of value `x` of one of `kinds`.
    let single = |codes: &[Option<Code>], x: V, kinds: &[Kind]| {
        let p = def[x as usize];
        match codes.get(p).copied().flatten() {
            Some(c) if uses[x as usize] == 1 && kinds.contains(&c.kind) => Some(p),
            _ => None,
        }
    };
    // An inner `&&` (whose only use is another `&&`) joins its root's code,
    // so only roots start a tree.
    let mut inner = vec![false; codes.len()];
    for c in codes.iter().flatten() {
        if c.kind == Kind::And {
            for &x in c.reads() {
                if let Some(p) = single(codes, x, &[Kind::And]) {
                    inner[p] = true;
                }
            }
        }
    }
    for i in 0..codes.len() {
        let Some(c) = codes[i] else { continue };
        if c.kind != Kind::And || inner[i] {
            continue;
        }
        let (mut l, mut removed, mut stack) = (Lists::default(), Vec::new(), c.reads().to_vec());
        while let Some(x) = stack.pop() {
            if let Some(p) = single(codes, x, &[Kind::And]) {
                stack.extend_from_slice(codes[p].expect("live").reads());
                removed.push(p);
            } else if let Some(p) = single(codes, x, &[Kind::Le]) {
                let [_, a, bound, ..] = codes[p].expect("live").v;
                match single(codes, a, &[Kind::Abs]).filter(|_| a != bound) {
                    Some(q) => {
                        l.abs.push([codes[q].expect("live").v[1], bound]);
                        removed.extend([p, q]);
                    }
                    None => l.bools.push(x),
                }
            } else if let Some(p) = single(codes, x, &[Kind::IsFinite]) {
                l.finite.push(codes[p].expect("live").v[1]);
                removed.push(p);
            } else if let Some(p) = single(codes, x, &[Kind::All]) {
                let inner = std::mem::take(&mut lists[p]);
                l.abs.extend(inner.abs);
                l.finite.extend(inner.finite);
                l.bools.extend(inner.bools);
                removed.push(p);
            } else {
                l.bools.push(x);
            }
        }
        if l.abs.is_empty() && l.finite.is_empty() && removed.is_empty() {
            // A plain `a && b` of two booleans stays an `And`.
            continue;
        }
        for p in removed {
            codes[p] = None;
        }
        codes[i] = Some(Code::new(Kind::All, &[c.v[0]]));
        lists[i] = l;
    }
}

/// Fuses, in program order, every code whose result has one use into that
/// use where [`fuse`] knows how; the fused producers are removed. Exact
/// wherever the two codes sit: the producer's operands are SSA values,
/// still the same when the user runs.
fn fuse_all(codes: &mut [Option<Code>], uses: &[u32]) {
    let def = definitions(codes, uses.len());
    for i in 0..codes.len() {
        'again: while let Some(c) = codes[i] {
            for &x in c.reads() {
                let p = def[x as usize];
                if uses[x as usize] != 1 || p == usize::MAX || p == i {
                    continue;
                }
                let Some(pc) = codes[p] else { continue };
                if let Some(f) = fuse(pc, c) {
                    codes[i] = Some(f);
                    codes[p] = None;
                    continue 'again;
                }
            }
            break;
        }
    }
}

/// A controller that runs a [`Program`] directly, in the program's
/// precision `F` (f64 by default; `Interpreted<f32>` runs an f32 program
/// with the f32 kernels, bit for bit the generated f32 code).
#[derive(Clone, Debug)]
pub struct Interpreted<F = f64> {
    program: Program,
    /// Constants, literals, inputs, memory, registers (booleans as 0/1).
    vals: Vec<F>,
    /// Where the inputs start in `vals`.
    inputs_at: usize,
    /// Where the memory starts in `vals` ([`Program::memory`] order).
    memory_at: usize,
    /// The body, in execution order.
    code: Vec<Code>,
    /// The lists of the [`Kind::All`] codes.
    lists: Vec<V>,
    kernels: Vec<Kernel<F>>,
    kernels2: Vec<Kernel2<F>>,
    /// `(memory value, value)`: stores, run after the body, in program order.
    stores: Vec<(V, V)>,
    /// The value of each command field, in [`output_index`] order.
    outputs: [V; OUTPUTS],
    /// The same for a step that holds: the last good command.
    held: [V; OUTPUTS],
}

/// The step's inputs in value-file order ([`input_index`]).
#[inline]
fn inputs<F: Real>(x: &State<F>, r: &Reference<F>, dt: F) -> [F; INPUTS] {
    [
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
    ]
}

/// A value as the value file holds it (booleans as 0/1).
fn number(v: Value) -> f64 {
    match v {
        Value::Float(x) => x,
        Value::Bool(b) => f64::from(u8::from(b)),
    }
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

fn output_index(f: OutputField) -> usize {
    match f {
        OutputField::Thrust => 0,
        OutputField::DeltaA => 1,
        OutputField::DeltaE => 2,
        OutputField::DeltaR => 3,
        OutputField::DeltaT => 4,
        OutputField::Surface(c) => 5 + c as usize,
        OutputField::AttitudeReference(k) => 11 + (k as usize % 3),
        OutputField::Held => 14,
    }
}

/// The value file being laid out: constants, literals, inputs, memory,
/// then one value per register.
struct ValueFile {
    vals: Vec<f64>,
    /// `(bits, index)` of each literal.
    lits: Vec<(u64, V)>,
    /// Constants and literals end here.
    fixed: usize,
    inputs_at: usize,
    memory_at: usize,
    /// Register i's value index; a load's is its memory slot, a CosOf's
    /// its SinCos's second destination.
    reg: Vec<V>,
    /// The cos destination of each SinCos.
    cos_of: Vec<Option<V>>,
}

impl ValueFile {
    fn new(program: &Program) -> Self {
        let mut vals: Vec<f64> = (0..program.consts.len())
            .map(|c| program.value(ConstId(c as u32)))
            .collect();
        // Literals, one slot per distinct bit pattern; 0 and 1 always (the
        // fields no output sets, `held`, booleans).
        let mut lits: Vec<(u64, V)> = Vec::new();
        let literals = program
            .insts
            .iter()
            .flat_map(|inst| inst.op.operands())
            .filter_map(|o| match o {
                Operand::Lit(v) => Some(program.rounded(v)),
                _ => None,
            });
        for v in [0.0, 1.0].into_iter().chain(literals) {
            if !lits.iter().any(|&(b, _)| b == v.to_bits()) {
                lits.push((v.to_bits(), vals.len() as V));
                vals.push(v);
            }
        }
        let fixed = vals.len();
        let inputs_at = vals.len();
        vals.extend([0.0; INPUTS]);
        let memory_at = vals.len();
        vals.extend((0..program.memory.len()).map(|s| number(program.init(SlotId(s as u32)))));
        let n = program.insts.len();
        let mut file = ValueFile {
            vals,
            lits,
            fixed,
            inputs_at,
            memory_at,
            reg: vec![0; n],
            cos_of: vec![None; n],
        };
        for (i, inst) in program.insts.iter().enumerate() {
            file.reg[i] = match inst.op {
                Op::Input(f) => (inputs_at + input_index(f)) as V,
                Op::Load(SlotId(s)) => (memory_at + s as usize) as V,
                Op::CosOf(Reg(j)) => match file.cos_of[j as usize] {
                    Some(v) => v,
                    None => file.push(),
                },
                _ => file.push(),
            };
            if let Op::SinCos(_) = inst.op {
                file.cos_of[i] = Some(file.push());
            }
        }
        file
    }

    /// A new value, 0 until written.
    fn push(&mut self) -> V {
        self.vals.push(0.0);
        (self.vals.len() - 1) as V
    }

    /// The index of a literal (every literal of the program has one).
    fn lit(&self, v: f64) -> V {
        self.lits
            .iter()
            .find(|&&(b, _)| b == v.to_bits())
            .map(|&(_, k)| k)
            .expect("every literal has a slot")
    }

    /// The value index an operand reads.
    fn val(&self, program: &Program, o: Operand) -> V {
        match o {
            Operand::Reg(Reg(i)) => self.reg[i as usize],
            Operand::Const(ConstId(i)) => i,
            Operand::Lit(v) => self.lit(program.rounded(v)),
            Operand::Bool(b) => self.lit(number(Value::Bool(b))),
        }
    }

    /// Uses of each value index (stores, outputs and the hold count), to
    /// fuse a code into its only user.
    fn uses(&self, program: &Program) -> Vec<u32> {
        let mut uses = vec![0u32; self.vals.len()];
        for inst in &program.insts {
            for o in inst.op.operands() {
                uses[self.val(program, o) as usize] += 1;
            }
        }
        uses
    }
}

/// The program compiled one instruction at a time, before any rewriting.
struct Compiled {
    /// The body's codes (`None` once a rewrite has absorbed one).
    code: Vec<Option<Code>>,
    kernels: Vec<Kernel>,
    kernels2: Vec<Kernel2>,
    /// `(memory value, value)`, in program order.
    stores: Vec<(V, V)>,
    outputs: [V; OUTPUTS],
}

/// The kind of a unary operation's code.
fn un_kind(u: UnOp) -> Kind {
    match u {
        UnOp::Neg => Kind::Neg,
        UnOp::Abs => Kind::Abs,
        UnOp::Sqrt => Kind::Sqrt,
        UnOp::Sin => Kind::Sin,
        UnOp::Cos => Kind::Cos,
        UnOp::Asin => Kind::Asin,
        UnOp::Tanh => Kind::Tanh,
        UnOp::Exp => Kind::Exp,
        UnOp::Sign => Kind::Sign,
        UnOp::WrapPi => Kind::WrapPi,
        UnOp::IsFinite => Kind::IsFinite,
        UnOp::Not => Kind::Not,
    }
}

/// The kind of a binary operation's code.
fn bin_kind(op: BinOp) -> Kind {
    match op {
        BinOp::Add => Kind::Add,
        BinOp::Sub => Kind::Sub,
        BinOp::Mul => Kind::Mul,
        BinOp::Div => Kind::Div,
        BinOp::Atan2 => Kind::Atan2,
        BinOp::Min => Kind::Min,
        BinOp::Max => Kind::Max,
        BinOp::Lt => Kind::Lt,
        BinOp::Le => Kind::Le,
        BinOp::Ge => Kind::Ge,
        BinOp::Eq => Kind::Eq,
        BinOp::And => Kind::And,
        BinOp::Or => Kind::Or,
    }
}

/// One code per instruction that computes (inputs, loads and cos halves
/// are values already; stores and outputs are collected apart).
fn compile(program: &Program, file: &ValueFile) -> Compiled {
    let val = |o: Operand| file.val(program, o);
    let mut c = Compiled {
        code: Vec::with_capacity(program.insts.len()),
        kernels: Vec::new(),
        kernels2: Vec::new(),
        stores: Vec::new(),
        outputs: [file.lit(0.0); OUTPUTS],
    };
    for (i, inst) in program.insts.iter().enumerate() {
        let d = file.reg[i];
        let (kind, ops): (Kind, Vec<V>) = match inst.op {
            Op::Input(_) | Op::CosOf(_) | Op::Load(_) => continue,
            Op::Store(SlotId(s), a) => {
                c.stores.push(((file.memory_at + s as usize) as V, val(a)));
                continue;
            }
            Op::Output(f, a) => {
                c.outputs[output_index(f)] = val(a);
                continue;
            }
            Op::HoldUnless(a) => (Kind::HoldUnless, vec![val(a)]),
            Op::Un(u, a) => (un_kind(u), vec![d, val(a)]),
            Op::Bin(op, a, b) => (bin_kind(op), vec![d, val(a), val(b)]),
            Op::Clamp(a, lo, hi) => (Kind::Clamp, vec![d, val(a), val(lo), val(hi)]),
            Op::Select(k, a, b) => (Kind::Select, vec![d, val(k), val(a), val(b)]),
            Op::CachedExp(keep, prev, a) => {
                (Kind::CachedExp, vec![d, val(keep), val(prev), val(a)])
            }
            Op::SinCos(a) => (
                Kind::SinCos,
                vec![d, file.cos_of[i].expect("allocated with the file"), val(a)],
            ),
            Op::Fuzzy(f, a) => {
                c.kernels.push(Kernel::of(program, f));
                (Kind::Fuzzy, vec![d, val(a), (c.kernels.len() - 1) as V])
            }
            Op::Fuzzy2(f, x, y) => {
                c.kernels2.push(Kernel2::of(program, f));
                let k = (c.kernels2.len() - 1) as V;
                (Kind::Fuzzy2, vec![d, val(x), val(y), k])
            }
        };
        c.code.push(Some(Code::new(kind, &ops)));
    }
    c
}

/// A store whose value is a memory slot that an earlier store overwrites
/// reads a copy, taken at the end of the body.
fn copy_overwritten_loads(
    program: &Program,
    file: &mut ValueFile,
    c: &mut Compiled,
    lists: &mut Vec<Lists>,
) {
    let memory = file.memory_at as V..(file.memory_at + program.memory.len()) as V;
    for k in 0..c.stores.len() {
        let a = c.stores[k].1;
        if memory.contains(&a) && c.stores[..k].iter().any(|&(s, _)| s == a) {
            let copy = file.push();
            c.code.push(Some(Code::new(Kind::Copy, &[copy, a])));
            lists.push(Lists::default());
            c.stores[k].1 = copy;
        }
    }
}

/// The body without the absorbed codes, and the lists flattened: an `All`
/// code names its own.
fn flatten(code: Vec<Option<Code>>, lists: Vec<Lists>) -> (Vec<Code>, Vec<V>) {
    let mut flat: Vec<V> = Vec::new();
    let mut body = Vec::new();
    for (c, l) in code.into_iter().zip(lists) {
        let Some(mut c) = c else { continue };
        if c.kind == Kind::All {
            c.v[1..5].copy_from_slice(&[
                flat.len() as V,
                l.abs.len() as V,
                l.finite.len() as V,
                l.bools.len() as V,
            ]);
            flat.extend(l.abs.iter().flatten());
            flat.extend(&l.finite);
            flat.extend(&l.bools);
        }
        body.push(c);
    }
    (body, flat)
}

impl Interpreted {
    /// Lowers `model` (in f64) and prepares the interpreter.
    pub fn new(model: &Model) -> Result<Self, LowerError> {
        Ok(Self::from_program(lower(model)?))
    }

    /// Prepares the interpreter for an already lowered f64 program
    /// ([`Interpreted::compile`]).
    pub fn from_program(program: Program) -> Self {
        Self::compile(program)
    }
}

impl<F: Float> Interpreted<F> {
    /// Lowers `model` in `F`'s precision and prepares the interpreter.
    pub fn new_in(model: &Model) -> Result<Self, LowerError> {
        Ok(Self::compile(lower_in(model, F::PRECISION)?))
    }

    /// Prepares the interpreter for an already lowered program, whose
    /// precision must be `F`'s: lays out the value file, compiles each
    /// instruction to a code, rewrites `&&` trees and finiteness sums,
    /// fuses single-use chains, and checks every index once, so `run` can
    /// index without checks.
    pub fn compile(program: Program) -> Self {
        assert_eq!(
            program.precision,
            F::PRECISION,
            "the interpreter runs a program in its own precision"
        );
        let mut file = ValueFile::new(&program);
        let uses = file.uses(&program);
        let mut c = compile(&program, &file);
        let mut lists = vec![Lists::default(); c.code.len()];
        let zero = |x: V| (x as usize) < file.fixed && file.vals[x as usize] == 0.0;
        finite_sums(&mut c.code, &mut lists, &uses, zero);
        and_trees(&mut c.code, &mut lists, &uses);
        fuse_all(&mut c.code, &uses);
        copy_overwritten_loads(&program, &mut file, &mut c, &mut lists);
        let (body, flat) = flatten(c.code, lists);
        let mut held = [file.lit(0.0); OUTPUTS];
        for &(f, SlotId(s)) in &program.held {
            held[output_index(f)] = (file.memory_at + s as usize) as V;
        }
        held[output_index(OutputField::Held)] = file.lit(1.0);
        let interp = Interpreted {
            // Exact: every number of the file is rounded to F already.
            vals: file.vals.iter().map(|&x| F::from_f64(x)).collect(),
            inputs_at: file.inputs_at,
            memory_at: file.memory_at,
            code: body,
            lists: flat,
            kernels: c.kernels.iter().map(Kernel::cast).collect(),
            kernels2: c.kernels2.iter().map(Kernel2::cast).collect(),
            stores: c.stores,
            outputs: c.outputs,
            held,
            program,
        };
        interp.check_indices();
        interp
    }

    /// The invariant `run` relies on to index without checks: every value
    /// index is inside the value file (which never changes length).
    fn check_indices(&self) {
        let n_vals = self.vals.len() as V;
        let all_in = |xs: &[V]| xs.iter().all(|&i| i < n_vals);
        let body = &self.code;
        assert!(body.iter().all(|c| all_in(c.dests()) && all_in(c.reads())));
        assert!(all_in(&self.lists));
        assert!(body.iter().all(|c| match c.kind {
            Kind::Fuzzy => (c.v[2] as usize) < self.kernels.len(),
            Kind::Fuzzy2 => (c.v[3] as usize) < self.kernels2.len(),
            Kind::All => {
                let [_, s, a, f, b, ..] = c.v.map(|x| x as usize);
                s + 2 * a + f + b <= self.lists.len()
            }
            _ => true,
        }));
        let memory = self.memory_at as V..(self.memory_at + self.program.memory.len()) as V;
        assert!(self
            .stores
            .iter()
            .all(|&(s, a)| memory.contains(&s) && a < n_vals));
        assert!(all_in(&self.outputs) && all_in(&self.held));
        assert!(self.inputs_at + INPUTS <= self.vals.len());
    }

    /// The program being interpreted.
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// The current memory, in [`Program::memory`] order (booleans as 0/1).
    pub fn memory(&self) -> &[F] {
        &self.vals[self.memory_at..self.memory_at + self.program.memory.len()]
    }
}

impl Interpreted {
    /// One control step.
    ///
    /// The dispatch loop stays one function, over the ~60 kinds: each arm
    /// is a few loads and stores through the raw pointer, inlined into the
    /// one loop; splitting it into functions puts calls (or at best the
    /// same code under more names) on the benchmarked hot path, so it is
    /// the one function over ~150 lines the workspace keeps.
    pub fn run(&mut self, x: &State, r: &Reference, dt: f64) -> Command {
        use fsmc_runtime::math as m;
        include!("run.rs")
    }
}

impl Interpreted<f32> {
    /// One control step in f32: the same text as the f64 step
    /// (`interp/run.rs`), over `math32`. One text included per precision,
    /// not a generic function: the literals take the precision's type by
    /// inference, so the f64 step is token for token the f64-only one; a
    /// generic body (`F::` kernels) ran 4 334 instructions per f64 step
    /// against 4 214 (README's callgrind commands, docs/precision.md).
    pub fn run(&mut self, x: &State<f32>, r: &Reference<f32>, dt: f32) -> Command<f32> {
        use fsmc_runtime::math32 as m;
        include!("run.rs")
    }
}

/// The `Controller` impl of each precision (over its `run`).
macro_rules! controller_in {
    ($t:ty) => {
        impl Controller<$t> for Interpreted<$t> {
            fn step(
                &mut self,
                state: &State<$t>,
                reference: &Reference<$t>,
                dt: $t,
            ) -> Command<$t> {
                self.run(state, reference, dt)
            }

            fn reset(&mut self) {
                let at = self.memory_at;
                for s in 0..self.program.memory.len() {
                    self.vals[at + s] = <$t>::from_f64(number(self.program.init(SlotId(s as u32))));
                }
            }
        }
    };
}

controller_in!(f64);
controller_in!(f32);

/// An interpreted controller in either precision, flown as an f64 one:
/// what `fsmc sim|compare|campaign --precision` fly. The f32 one goes
/// through [`Widened`] (each step's inputs rounded to f32 once, the command
/// widened exactly), so it is bit for bit the generated f32 code flown the
/// same way.
#[derive(Clone, Debug)]
pub enum AnyPrecision {
    F64(Interpreted),
    F32(Widened<Interpreted<f32>>),
}

impl AnyPrecision {
    /// Lowers `model` in `precision` and prepares the interpreter.
    pub fn new(model: &Model, precision: Precision) -> Result<Self, LowerError> {
        Ok(match precision {
            Precision::F64 => AnyPrecision::F64(Interpreted::new(model)?),
            Precision::F32 => AnyPrecision::F32(Widened(Interpreted::<f32>::new_in(model)?)),
        })
    }

    /// The current memory, widened exactly ([`Interpreted::memory`]).
    pub fn memory_f64(&self) -> Vec<f64> {
        match self {
            AnyPrecision::F64(c) => c.memory().to_vec(),
            AnyPrecision::F32(c) => c.0.memory().iter().map(|&x| x as f64).collect(),
        }
    }

    /// The program being interpreted.
    pub fn program(&self) -> &Program {
        match self {
            AnyPrecision::F64(c) => c.program(),
            AnyPrecision::F32(c) => c.0.program(),
        }
    }
}

impl Controller for AnyPrecision {
    #[inline]
    fn step(&mut self, state: &State, reference: &Reference, dt: f64) -> Command {
        match self {
            AnyPrecision::F64(c) => c.run(state, reference, dt),
            AnyPrecision::F32(c) => c.step(state, reference, dt),
        }
    }

    fn reset(&mut self) {
        match self {
            AnyPrecision::F64(c) => c.reset(),
            AnyPrecision::F32(c) => c.reset(),
        }
    }
}

#[cfg(test)]
mod tests;
