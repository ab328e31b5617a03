//! How far the f32 program can be from the f64 one: a running error
//! analysis (Wilkinson's) of a [`Program`], evaluated beside it.
//!
//! [`ErrorBound`] evaluates the f64 program and carries, for every register
//! and memory slot, a bound `e` on |f32 value − f64 value| when both
//! programs get the same f64 inputs (the f32 one rounded to f32 once, as
//! [`fsmc_runtime::Widened`] does). Each rule is the exact propagation of a
//! perturbation through the operation plus the roundings of both results
//! (`docs/precision.md` §"The bound" gives them with their derivation):
//!
//! * inputs, constants, literals, initial values: |f32(x) − x| (and for
//!   the actuator limits the inward rounding);
//! * `a ± b`: `e_a + e_b`; `a·b`: `|b| e_a + |a| e_b + e_a e_b`; `a/b`:
//!   `(e_a + |a/b| e_b) / (|b| − e_b)`; then the f32 rounding
//!   `u (|y| + e)` and the f64 one `u₆₄ |y|` (u = 2⁻²⁴, u₆₄ = 2⁻⁵³);
//! * an elementary function: the largest |f′| over `[x − e, x + e]` times
//!   `e`, plus its kernel's stated accuracy (`fsmc_runtime::math32`, in
//!   ulp, plus ½ ulp to the exact value);
//! * `clamp`, `min`, `max`, `abs`: 1-Lipschitz, the largest operand bound;
//! * a comparison whose operands are within their bounds of each other is
//!   *undecided*: a `select` on it takes `max(e_a, e_b) + |a − b|` (either
//!   branch may be the f32 one), a hold on it makes the step's bound
//!   infinite (counted apart). Equality (`dt == last_dt`) compares two
//!   values rounded identically in both programs and is decided;
//! * a fuzzy kernel: its Lipschitz constant L times `e_x`, plus twice the
//!   largest f32-vs-f64 difference of the kernel itself; both measured when
//!   the bound is built, on 4097 points of the input universe and at every
//!   knot (the one measured, not derived, ingredient). A two-input kernel
//!   takes `L_x e_x + L_y e_y` plus twice its deviation, both Lipschitz
//!   constants and the deviation measured on a grid of its two universes
//!   through every knot.
//!
//! A bound is valid to first order in the perturbations, and every
//! linearisation above takes the worst derivative over the interval, so
//! it is an upper bound, not an estimate; it is loose where rounding
//! errors cancel (which it cannot see).

use fsmc_runtime::{Command, Reference, State};

use super::eval::{Kernel, Kernel2};
use super::*;

/// Unit roundoff of f32 (half an ulp of 1).
const U32: f64 = 1.0 / 16_777_216.0;
/// Unit roundoff of f64.
const U64: f64 = 1.0 / 9_007_199_254_740_992.0;
/// The smallest positive normal f32: an absolute floor for every rounding
/// (below it f32 results are subnormal, rounded absolutely).
const TINY: f64 = f32::MIN_POSITIVE as f64;

/// A value of the f64 program and the bound on its f32 twin's distance.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Bounded {
    Float {
        v: f64,
        e: f64,
    },
    /// `undecided`: the f32 program may have the other truth value.
    Bool {
        b: bool,
        undecided: bool,
    },
    Unit,
}

impl Bounded {
    fn float(self) -> (f64, f64) {
        match self {
            Bounded::Float { v, e } => (v, e),
            other => panic!("ir::error: a float was expected, found {other:?}"),
        }
    }
    fn bool(self) -> (bool, bool) {
        match self {
            Bounded::Bool { b, undecided } => (b, undecided),
            other => panic!("ir::error: a bool was expected, found {other:?}"),
        }
    }
}

fn float(v: f64, e: f64) -> Bounded {
    // An unbounded operand times 0 (∞·0) or ∞ − ∞ gives NaN: that is no
    // bound at all, ∞, and must stay so (`max` would drop a NaN).
    let e = if e.is_nan() { f64::INFINITY } else { e };
    Bounded::Float { v, e }
}

/// The bound after a basic operation's rounding in both precisions.
fn rounded(v: f64, e: f64) -> Bounded {
    float(v, e + U32 * (v.abs() + e) + U64 * v.abs() + TINY)
}

/// The rounding of an input to f32. A non-finite input is the same in f32;
/// one beyond f32's range becomes ±∞ there, which fails every input
/// bound (`docs/model.md` §3) as the f64 value does: no distance counted.
fn input_rounding(v: f64) -> f64 {
    let r = v as f32 as f64;
    if v.is_finite() && r.is_finite() {
        (v - r).abs()
    } else {
        0.0
    }
}

/// A kernel with the two measured constants of its bound.
#[derive(Clone, Debug)]
struct BoundedKernel {
    kernel: Kernel,
    /// Largest |Δf/Δx| over the input universe.
    lipschitz: f64,
    /// Largest |f32 kernel − f64 kernel| at f32 inputs of the universe.
    deviation: f64,
}

impl BoundedKernel {
    fn new(p64: &Program, p32: &Program, call: Fuzzy) -> Self {
        let kernel = Kernel::of(p64, call);
        let k32 = Kernel::of(p32, call).cast::<f32>();
        let (lo, hi, knots) = universe(&kernel);
        let n = 4096;
        let mut xs: Vec<f64> = (0..=n)
            .map(|k| lo + (hi - lo) * k as f64 / n as f64)
            .collect();
        xs.extend(knots.iter().filter(|k| (lo..=hi).contains(*k)));
        xs.sort_by(f64::total_cmp);
        let (mut lipschitz, mut deviation) = (0.0f64, 0.0f64);
        for w in xs.windows(2) {
            let dx = w[1] - w[0];
            if dx > 0.0 {
                let df = kernel.eval_f64(w[1]) - kernel.eval_f64(w[0]);
                lipschitz = lipschitz.max(df.abs() / dx);
            }
        }
        for &x in &xs {
            let x32 = x as f32;
            let d = (k32.eval(x32) as f64 - kernel.eval_f64(x32 as f64)).abs();
            deviation = deviation.max(d);
        }
        BoundedKernel {
            kernel,
            lipschitz,
            deviation,
        }
    }
}

/// A two-input kernel with the measured constants of its bound. Every form
/// of [`Kernel2`] is measured alike (the bilinear patch, the rule cells
/// replaying the sweep, the rule cells' closed-form centroid, `defuzz` 2):
/// the bound assumes nothing of a kernel but that its f32 instance runs the
/// same table through the same generic code as the f64 one, so the grid
/// measures the closed form's own roundings (polynomials in the clip
/// heights and one final division), not the sweep's.
#[derive(Clone, Debug)]
struct BoundedKernel2 {
    kernel: Kernel2,
    /// Largest |Δf/Δx| and |Δf/Δy| over the two universes.
    lipschitz: (f64, f64),
    /// Largest |f32 kernel − f64 kernel| at f32 inputs of the grid.
    deviation: f64,
}

impl BoundedKernel2 {
    fn new(p64: &Program, p32: &Program, call: Fuzzy2) -> Self {
        let kernel = Kernel2::of(p64, call);
        let k32 = Kernel2::of(p32, call).cast::<f32>();
        let (xk, yk) = knots2(&kernel);
        let grid = |knots: &[f64]| {
            let (lo, hi) = (knots[0], knots[knots.len() - 1]);
            let n = 256;
            let mut g: Vec<f64> = (0..=n)
                .map(|k| lo + (hi - lo) * k as f64 / n as f64)
                .collect();
            g.extend(knots);
            g.sort_by(f64::total_cmp);
            g.dedup();
            g
        };
        let (xs, ys) = (grid(&xk), grid(&yk));
        let f = |x: f64, y: f64| kernel.eval_f64(x, y);
        let (mut lx, mut ly, mut deviation) = (0.0f64, 0.0f64, 0.0f64);
        for (i, &x) in xs.iter().enumerate() {
            for (j, &y) in ys.iter().enumerate() {
                let v = f(x, y);
                if i > 0 && x > xs[i - 1] {
                    lx = lx.max((v - f(xs[i - 1], y)).abs() / (x - xs[i - 1]));
                }
                if j > 0 && y > ys[j - 1] {
                    ly = ly.max((v - f(x, ys[j - 1])).abs() / (y - ys[j - 1]));
                }
                let (x32, y32) = (x as f32, y as f32);
                let d = (k32.eval(x32, y32) as f64 - f(x32 as f64, y32 as f64)).abs();
                deviation = deviation.max(d);
            }
        }
        BoundedKernel2 {
            kernel,
            lipschitz: (lx, ly),
            deviation,
        }
    }
}

/// The knots of both inputs of a two-input kernel (from its table header;
/// empty tables give `[0]`).
fn knots2(k: &Kernel2) -> (Vec<f64>, Vec<f64>) {
    let t = k.table();
    let at = |i: usize| t.get(i).map_or(0, |&v| v as usize);
    let (h, n, m) = match k {
        Kernel2::Bilinear(_) => (fsmc_runtime::fuzzy::BILINEAR_HEADER, at(0), at(1)),
        Kernel2::RuleCells(_) => (fsmc_runtime::fuzzy::RULE_CELLS_HEADER, at(2), at(3)),
    };
    let part = |from: usize, len: usize| match t.get(from..from + len) {
        Some(v) if len > 0 => v.to_vec(),
        _ => vec![0.0],
    };
    (part(h, n), part(h + n, m))
}

/// The input universe `[lo, hi]` of a kernel and its knots.
fn universe(k: &Kernel) -> (f64, f64, Vec<f64>) {
    let span = |xs: &[f64]| {
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi, xs.to_vec())
    };
    match k {
        Kernel::Table { knots, .. } => span(knots),
        Kernel::CenterOfAverage { input, .. } | Kernel::Centroid { input, .. } => {
            span(&input.iter().flatten().copied().collect::<Vec<_>>())
        }
        Kernel::ClosedForm(t) => {
            let n = t.first().map_or(0, |&n| n as usize);
            let h = fsmc_runtime::fuzzy::CLOSED_FORM_HEADER;
            span(t.get(h..h + n + 1).unwrap_or(&[]))
        }
    }
}

/// One step's command and the bound on each field's f32-vs-f64 distance
/// (`f64::INFINITY` for every field when the step's hold was undecided).
#[derive(Clone, Debug, PartialEq)]
pub struct BoundedCommand {
    pub command: Command,
    /// In the order of [`Command`]'s fields: thrust, δa, δe, δr, δt, the six
    /// surfaces, the three attitude references.
    pub bound: [f64; 14],
    /// True when the hold test was undecided (the bound is infinite).
    pub undecided_hold: bool,
}

/// The f64 program evaluated with the bound of its f32 twin (module docs).
#[derive(Clone, Debug)]
pub struct ErrorBound {
    p64: Program,
    /// The f32 program's constants, literals' roundings and initial values.
    p32: Program,
    kernels: Vec<(Fuzzy, BoundedKernel)>,
    kernels2: Vec<(Fuzzy2, BoundedKernel2)>,
    memory: Vec<Bounded>,
}

impl ErrorBound {
    /// The bound of `p32` (the same law lowered in f32) against `p64`.
    ///
    /// # Panics
    /// When the two are not the same instructions in the two precisions.
    pub fn new(p64: Program, p32: Program) -> Self {
        assert!(
            p64.precision == Precision::F64 && p32.precision == Precision::F32,
            "ir::error: an f64 and an f32 program"
        );
        assert_eq!(p64.insts, p32.insts, "ir::error: one law in two precisions");
        let mut kernels: Vec<(Fuzzy, BoundedKernel)> = Vec::new();
        let mut kernels2: Vec<(Fuzzy2, BoundedKernel2)> = Vec::new();
        for inst in &p64.insts {
            if let Op::Fuzzy(call, _) = inst.op {
                if !kernels.iter().any(|(c, _)| *c == call) {
                    kernels.push((call, BoundedKernel::new(&p64, &p32, call)));
                }
            }
            if let Op::Fuzzy2(call, _, _) = inst.op {
                if !kernels2.iter().any(|(c, _)| *c == call) {
                    kernels2.push((call, BoundedKernel2::new(&p64, &p32, call)));
                }
            }
        }
        let mut b = ErrorBound {
            p64,
            p32,
            kernels,
            kernels2,
            memory: Vec::new(),
        };
        b.reset();
        b
    }

    /// Back to the initial memory.
    pub fn reset(&mut self) {
        let (p64, p32) = (&self.p64, &self.p32);
        self.memory = (0..p64.memory.len())
            .map(
                |s| match (p64.init(SlotId(s as u32)), p32.init(SlotId(s as u32))) {
                    (Value::Float(a), Value::Float(b)) => float(a, (a - b).abs()),
                    (Value::Bool(b), _) => Bounded::Bool {
                        b,
                        undecided: false,
                    },
                    (Value::Float(a), Value::Bool(_)) => float(a, f64::INFINITY),
                },
            )
            .collect();
    }

    /// Sets the memory to the f64 controller's (`m64`, in [`Program::memory`]
    /// order, booleans as 0/1) with, as each slot's bound, its measured
    /// distance to the f32 controller's (`m32`): the next [`ErrorBound::step`]
    /// then bounds that step given the two memories as they are. Flights use
    /// this every step — carried along instead, the bounds of the filters'
    /// and integrators' recurrences grow geometrically (their Jacobians in
    /// absolute value have spectral radius above 1), which bounds nothing.
    pub fn sync_memory(&mut self, m64: &[f64], m32: &[f64]) {
        for (k, slot) in self.memory.iter_mut().enumerate() {
            let (a, b) = (m64[k], m32[k]);
            *slot = match slot {
                Bounded::Bool { .. } => Bounded::Bool {
                    b: a != 0.0,
                    undecided: (a != 0.0) != (b != 0.0),
                },
                _ => float(a, (a - b).abs()),
            };
        }
    }

    /// The Lipschitz constant and self-deviation measured for each fuzzy
    /// kernel, in program order.
    pub fn kernel_constants(&self) -> Vec<(f64, f64)> {
        self.kernels
            .iter()
            .map(|(_, k)| (k.lipschitz, k.deviation))
            .collect()
    }

    fn operand(&self, regs: &[Bounded], o: Operand) -> Bounded {
        match o {
            Operand::Reg(Reg(r)) => regs[r as usize],
            Operand::Const(c) => {
                let (a, b) = (self.p64.value(c), self.p32.value(c));
                float(a, (a - b).abs())
            }
            Operand::Lit(x) => {
                let (a, b) = (self.p64.rounded(x), self.p32.rounded(x));
                float(a, (a - b).abs())
            }
            Operand::Bool(b) => Bounded::Bool {
                b,
                undecided: false,
            },
        }
    }

    /// One step: the f64 command and the bound of the f32 one.
    pub fn step(&mut self, x: &State, r: &Reference, dt: f64) -> BoundedCommand {
        let n = self.p64.insts.len();
        let mut regs = vec![Bounded::Unit; n];
        let mut cos = vec![None; n];
        let mut command = Command::default();
        let mut bound = [0.0; 14];
        for i in 0..n {
            let op = self.p64.insts[i].op;
            let o = |k: Operand| self.operand(&regs, k);
            regs[i] = match op {
                Op::Input(f) => {
                    let v = match f {
                        Input::State(f) => f.get(x),
                        Input::Reference(f) => f.get(r),
                        Input::Dt => dt,
                    };
                    float(v, input_rounding(v))
                }
                Op::Load(SlotId(s)) => self.memory[s as usize],
                Op::Un(u, a) => un(u, o(a)),
                Op::Bin(b, a, c) => bin(b, o(a), o(c)),
                Op::Clamp(a, lo, hi) => {
                    let ((a, ea), (lo, elo), (hi, ehi)) =
                        (o(a).float(), o(lo).float(), o(hi).float());
                    float(fsmc_runtime::math::clamp(a, lo, hi), ea.max(elo).max(ehi))
                }
                Op::Select(c, a, b) => select(o(c), o(a), o(b)),
                Op::CachedExp(keep, prev, a) => select(o(keep), o(prev), un(UnOp::Exp, o(a))),
                Op::Fuzzy(call, a) => {
                    let (xv, ex) = o(a).float();
                    let k = &self
                        .kernels
                        .iter()
                        .find(|(c, _)| *c == call)
                        .expect("every call measured")
                        .1;
                    let y = k.kernel.eval_f64(xv);
                    float(y, k.lipschitz * ex + 2.0 * k.deviation + U64 * y.abs())
                }
                Op::Fuzzy2(call, a, b) => {
                    let ((xv, ex), (yv, ey)) = (o(a).float(), o(b).float());
                    let k = &self
                        .kernels2
                        .iter()
                        .find(|(c, _)| *c == call)
                        .expect("every call measured")
                        .1;
                    let v = k.kernel.eval_f64(xv, yv);
                    let (lx, ly) = k.lipschitz;
                    float(v, lx * ex + ly * ey + 2.0 * k.deviation + U64 * v.abs())
                }
                Op::SinCos(a) => {
                    let (x, e) = o(a).float();
                    let (sv, cv) = fsmc_runtime::math::sin_cos(x);
                    cos[i] = Some(sine_like(cv, x, e));
                    sine_like(sv, x, e)
                }
                Op::CosOf(Reg(j)) => cos[j as usize].expect("cos_of reads an earlier sin_cos"),
                Op::HoldUnless(good) => {
                    let (b, undecided) = o(good).bool();
                    if undecided {
                        return BoundedCommand {
                            command: self.held(),
                            bound: [f64::INFINITY; 14],
                            undecided_hold: true,
                        };
                    }
                    if !b {
                        return self.held_bounded();
                    }
                    Bounded::Unit
                }
                Op::Store(SlotId(s), a) => {
                    self.memory[s as usize] = o(a);
                    Bounded::Unit
                }
                Op::Output(field, a) => {
                    set(&mut command, &mut bound, field, o(a));
                    Bounded::Unit
                }
            };
        }
        BoundedCommand {
            command,
            bound,
            undecided_hold: false,
        }
    }

    fn held(&self) -> Command {
        self.held_bounded().command
    }

    fn held_bounded(&self) -> BoundedCommand {
        let mut command = Command {
            held: true,
            ..Command::default()
        };
        let mut bound = [0.0; 14];
        for &(field, SlotId(s)) in &self.p64.held {
            set(&mut command, &mut bound, field, self.memory[s as usize]);
        }
        BoundedCommand {
            command,
            bound,
            undecided_hold: false,
        }
    }
}

/// Sets a command field and its bound.
fn set(c: &mut Command, bound: &mut [f64; 14], field: OutputField, v: Bounded) {
    if field == OutputField::Held {
        c.held = v.bool().0;
        return;
    }
    let (x, e) = v.float();
    let k = match field {
        OutputField::Thrust => {
            c.thrust = x;
            0
        }
        OutputField::DeltaA => {
            c.delta_a = x;
            1
        }
        OutputField::DeltaE => {
            c.delta_e = x;
            2
        }
        OutputField::DeltaR => {
            c.delta_r = x;
            3
        }
        OutputField::DeltaT => {
            c.delta_t = x;
            4
        }
        OutputField::Surface(ch) => {
            c.surfaces[ch as usize] = x;
            5 + ch as usize
        }
        OutputField::AttitudeReference(k) => {
            c.attitude_reference[k as usize % 3] = x;
            11 + k as usize % 3
        }
        OutputField::Held => unreachable!("handled above"),
    };
    bound[k] = e;
}

/// `if c { a } else { b }`: an undecided condition may pick either branch.
fn select(c: Bounded, a: Bounded, b: Bounded) -> Bounded {
    let (cv, undecided) = c.bool();
    let pick = if cv { a } else { b };
    if !undecided {
        return pick;
    }
    match (a, b) {
        (Bounded::Float { v: va, e: ea }, Bounded::Float { v: vb, e: eb }) => {
            let (v, _) = pick.float();
            float(v, ea.max(eb) + (va - vb).abs())
        }
        (Bounded::Bool { .. }, Bounded::Bool { .. }) => Bounded::Bool {
            b: pick.bool().0,
            undecided: true,
        },
        _ => pick,
    }
}

/// The elementary kernels' accuracy in ulp against the correctly rounded
/// result (`fsmc_runtime::math32`), plus ½ ulp to the exact value, as a
/// multiple of u|y| (one ulp ≤ 2u|y| for a normal f32).
fn kernel_rounding(ulp: f64, y: f64) -> f64 {
    (2.0 * ulp + 1.0) * U32 * y.abs() + U64 * y.abs() + TINY
}

/// sin or cos (`y`) of `x ± e`: 1-Lipschitz (and never more than 2 apart),
/// plus the kernel's 1 ulp; the stated accuracy holds for |x| ≤ 100 only.
fn sine_like(y: f64, x: f64, e: f64) -> Bounded {
    let beyond = if x.abs() > 100.0 { f64::INFINITY } else { 0.0 };
    float(y, e.min(2.0) + kernel_rounding(1.0, y) + beyond)
}

fn un(op: UnOp, a: Bounded) -> Bounded {
    use fsmc_runtime::math;
    if matches!(op, UnOp::Not) {
        let (b, undecided) = a.bool();
        return Bounded::Bool { b: !b, undecided };
    }
    let (x, e) = a.float();
    if op == UnOp::IsFinite {
        // Finite in f32 too when the value plus its bound is below f32's
        // overflow; a non-finite f64 value is taken to be non-finite in f32.
        let f32_finite = (x.abs() + e) < f32::MAX as f64;
        return Bounded::Bool {
            b: x.is_finite(),
            undecided: x.is_finite() && !f32_finite,
        };
    }
    // The largest |f'| over [x − e, x + e] for the smooth functions.
    let (lo, hi) = (x - e, x + e);
    let mag = x.abs() + e;
    match op {
        UnOp::Neg => float(-x, e),
        UnOp::Abs => float(math::abs(x), e),
        UnOp::Sign => {
            let y = math::sign(x);
            // A sign within its bound of 0 may be any of −1, 0, 1.
            float(y, if x.abs() <= e { 2.0 } else { 0.0 })
        }
        UnOp::Sqrt => {
            let y = math::sqrt(x);
            let d = if lo > 0.0 {
                e / (math::sqrt(lo) + y)
            } else {
                math::sqrt(2.0 * e) + e
            };
            float(y, d + kernel_rounding(0.0, y))
        }
        UnOp::Sin => sine_like(math::sin(x), x, e),
        UnOp::Cos => sine_like(math::cos(x), x, e),
        UnOp::Asin => {
            let y = math::asin(x);
            let d = if mag < 1.0 {
                e / math::sqrt(1.0 - mag * mag)
            } else {
                f64::INFINITY
            };
            float(y, d + kernel_rounding(1.0, y))
        }
        UnOp::Tanh => {
            let y = math::tanh(x);
            float(y, e + kernel_rounding(1.0, y))
        }
        UnOp::Exp => {
            let y = math::exp(x);
            float(y, math::exp(hi) - y + kernel_rounding(1.0, y))
        }
        UnOp::WrapPi => {
            let y = math::wrap_pi(x);
            // Near ±π the f32 result may land on the other side: 2π apart.
            let jump = if core::f64::consts::PI - y.abs() <= e + 1e-6 {
                2.0 * core::f64::consts::PI
            } else {
                0.0
            };
            // x − 2π k: the f32 2π and product round too (|k| ≤ |x|/2π + 1).
            let reduced = if x.abs() > core::f64::consts::PI {
                4.0 * U32 * (x.abs() + core::f64::consts::PI)
            } else {
                0.0
            };
            float(y, e + jump + reduced + TINY)
        }
        UnOp::IsFinite | UnOp::Not => unreachable!("handled above"),
    }
}

fn bin(op: BinOp, a: Bounded, b: Bounded) -> Bounded {
    use fsmc_runtime::math;
    match op {
        BinOp::And | BinOp::Or => {
            let ((x, ux), (y, uy)) = (a.bool(), b.bool());
            let v = if op == BinOp::And { x && y } else { x || y };
            // A decided false (true) settles an `and` (`or`) on its own.
            let settles = |b: bool, u: bool| !u && b == (op == BinOp::Or);
            return Bounded::Bool {
                b: v,
                undecided: (ux || uy) && !settles(x, ux) && !settles(y, uy),
            };
        }
        _ => {}
    }
    let ((x, ex), (y, ey)) = (a.float(), b.float());
    // NaN operands compare alike in both programs (f32(NaN) is NaN).
    let decided = |margin: f64| margin.is_nan() || margin > ex + ey || (ex + ey).is_nan();
    match op {
        BinOp::Add => rounded(x + y, ex + ey),
        BinOp::Sub => rounded(x - y, ex + ey),
        BinOp::Mul => rounded(x * y, y.abs() * ex + x.abs() * ey + ex * ey),
        BinOp::Div => {
            let q = x / y;
            let e = if y.abs() > ey {
                (ex + q.abs() * ey) / (y.abs() - ey)
            } else {
                f64::INFINITY
            };
            rounded(q, e)
        }
        BinOp::Min => float(math::min(x, y), ex.max(ey)),
        BinOp::Max => float(math::max(x, y), ex.max(ey)),
        BinOp::Atan2 => {
            let v = math::atan2(x, y);
            // The point moves by at most ex + ey; seen from the origin that
            // turns it by at most (ex + ey) / (r − ex − ey).
            let r = (x.abs().max(y.abs()) - (ex + ey)).max(0.0);
            let d = if r > 0.0 {
                (ex + ey) / r
            } else {
                2.0 * core::f64::consts::PI
            };
            // Across the negative x axis atan2 jumps by 2π.
            let jump = if y < 0.0 && x.abs() <= ex {
                2.0 * core::f64::consts::PI
            } else {
                0.0
            };
            float(
                v,
                d.min(2.0 * core::f64::consts::PI) + jump + kernel_rounding(2.0, v),
            )
        }
        BinOp::Lt | BinOp::Le | BinOp::Ge => {
            let v = match op {
                BinOp::Lt => x < y,
                BinOp::Le => x <= y,
                _ => x >= y,
            };
            Bounded::Bool {
                b: v,
                undecided: !decided((x - y).abs()),
            }
        }
        BinOp::Eq => Bounded::Bool {
            b: x == y,
            undecided: false,
        },
        BinOp::And | BinOp::Or => unreachable!("handled above"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An unbounded operand stays unbounded through `∞·0` and `∞ − ∞`
    /// (NaN), and through the `max` of a clamp, which would drop a NaN.
    #[test]
    fn no_bound_stays_no_bound() {
        let unbounded = float(0.0, f64::INFINITY);
        let product = bin(BinOp::Mul, unbounded, float(0.0, 0.0));
        let (_, e) = product.float();
        assert_eq!(e, f64::INFINITY);
        let diff = bin(BinOp::Sub, product, float(1.0, f64::INFINITY));
        assert_eq!(diff.float().1, f64::INFINITY);
    }
}
