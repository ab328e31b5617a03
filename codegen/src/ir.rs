//! The control-law IR: a straight-line [`Program`] of scalar operations in
//! SSA form (instruction `i` defines register `i`), with named constants,
//! constant tables for the fuzzy kernels, and controller memory slots.
//!
//! Both backends (the interpreter and the Rust emitter) execute exactly these
//! operations in this order and call the same `fsmc_runtime` kernels, so they
//! agree bit for bit.

use fsmc_dsl::model::{Options, SourceInfo};
use fsmc_runtime::Channel;

/// A register: the value defined by instruction `Reg.0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Reg(pub u32);
/// Index into [`Program::consts`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ConstId(pub u32);
/// Index into [`Program::tables`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TableId(pub u32);
/// Index into [`Program::memory`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SlotId(pub u32);

/// The type of a register or memory slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    F64,
    Bool,
    /// Instructions that define nothing (stores, outputs).
    Unit,
}

/// An operand: a register, a named constant, or a literal (small exact
/// numbers such as 0, 1, 0.5). A boolean literal is `Lit(0.0)`/`Lit(1.0)`
/// and appears only as the value of a store into a bool slot or of the
/// `held` output (the hold's `store started, 1.0` and `output held, 0.0`),
/// which the emitter writes as `true`/`false`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Operand {
    Reg(Reg),
    Const(ConstId),
    Lit(f64),
}

/// A folded constant, emitted as `const NAME: f64 = <exact literal>;`.
#[derive(Clone, Debug, PartialEq)]
pub struct Const {
    /// SCREAMING_SNAKE_CASE name, e.g. `G_PHI2_OVER_VA2`.
    pub name: String,
    pub value: f64,
    /// What it is and where it comes from (`½ ρ S b C_pδa, docs/model.md §2`).
    pub doc: String,
}

/// A constant table for a fuzzy kernel.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub name: String,
    pub doc: String,
    pub data: TableData,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TableData {
    Numbers(Vec<f64>),
    /// Triangles `[a, b, c]`.
    Triangles(Vec<[f64; 3]>),
}

/// One memory slot of the controller (a field of the generated struct).
#[derive(Clone, Debug, PartialEq)]
pub struct Slot {
    /// snake_case field name.
    pub name: String,
    pub ty: Ty,
    /// Value after `new()`/`reset()` (`0.0`/`1.0` for booleans).
    pub init: f64,
    pub doc: String,
}

/// Fields of [`fsmc_runtime::State`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateField {
    Pn,
    Pe,
    Pd,
    U,
    V,
    W,
    Phi,
    Theta,
    Psi,
    P,
    Q,
    R,
    Va,
    Alpha,
    Beta,
}

impl StateField {
    pub const ALL: [StateField; 15] = [
        StateField::Pn,
        StateField::Pe,
        StateField::Pd,
        StateField::U,
        StateField::V,
        StateField::W,
        StateField::Phi,
        StateField::Theta,
        StateField::Psi,
        StateField::P,
        StateField::Q,
        StateField::R,
        StateField::Va,
        StateField::Alpha,
        StateField::Beta,
    ];

    /// The Rust field name.
    pub const fn name(self) -> &'static str {
        match self {
            StateField::Pn => "pn",
            StateField::Pe => "pe",
            StateField::Pd => "pd",
            StateField::U => "u",
            StateField::V => "v",
            StateField::W => "w",
            StateField::Phi => "phi",
            StateField::Theta => "theta",
            StateField::Psi => "psi",
            StateField::P => "p",
            StateField::Q => "q",
            StateField::R => "r",
            StateField::Va => "va",
            StateField::Alpha => "alpha",
            StateField::Beta => "beta",
        }
    }

    pub fn get(self, x: &fsmc_runtime::State) -> f64 {
        match self {
            StateField::Pn => x.pn,
            StateField::Pe => x.pe,
            StateField::Pd => x.pd,
            StateField::U => x.u,
            StateField::V => x.v,
            StateField::W => x.w,
            StateField::Phi => x.phi,
            StateField::Theta => x.theta,
            StateField::Psi => x.psi,
            StateField::P => x.p,
            StateField::Q => x.q,
            StateField::R => x.r,
            StateField::Va => x.va,
            StateField::Alpha => x.alpha,
            StateField::Beta => x.beta,
        }
    }
}

/// Fields of [`fsmc_runtime::Reference`]; the index is the NED axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RefField {
    Position(u8),
    Velocity(u8),
    Acceleration(u8),
    Roll,
}

impl RefField {
    pub fn get(self, r: &fsmc_runtime::Reference) -> f64 {
        match self {
            RefField::Position(i) => r.position[i as usize % 3],
            RefField::Velocity(i) => r.velocity[i as usize % 3],
            RefField::Acceleration(i) => r.acceleration[i as usize % 3],
            RefField::Roll => r.roll,
        }
    }
}

/// What a step reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    State(StateField),
    Reference(RefField),
    Dt,
}

/// Fields of [`fsmc_runtime::Command`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputField {
    Thrust,
    DeltaA,
    DeltaE,
    DeltaR,
    DeltaT,
    Surface(Channel),
    /// `attitude_reference[i]`: 0 φ_d, 1 θ_d, 2 ψ_d.
    AttitudeReference(u8),
    Held,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnOp {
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
    /// f64 → bool.
    IsFinite,
    /// bool → bool.
    Not,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Atan2,
    Min,
    Max,
    /// Comparisons, f64 × f64 → bool.
    Lt,
    Le,
    Ge,
    Eq,
    /// bool × bool → bool.
    And,
    Or,
}

impl BinOp {
    pub fn is_comparison(self) -> bool {
        matches!(self, BinOp::Lt | BinOp::Le | BinOp::Ge | BinOp::Eq)
    }
}

/// A fuzzy-kernel call (`fsmc_runtime::fuzzy`), on an input already clamped
/// to the input universe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fuzzy {
    /// `piecewise_linear(x, knots, values, slopes)`: centre of average of a
    /// complementary partition.
    Table {
        knots: TableId,
        values: TableId,
        slopes: TableId,
    },
    /// `center_of_average(x, input, peaks)`.
    CenterOfAverage { input: TableId, peaks: TableId },
    /// `closed_form(x, table)`: the rule base as the exact piecewise-rational
    /// function of its input, built when the spec is lowered
    /// ([`crate::closed_form`]); the sweeps below stay its reference.
    ClosedForm { table: TableId },
    /// `centroid(x, input, consequents, lo, hi)`.
    Centroid {
        input: TableId,
        consequents: TableId,
        lo: ConstId,
        hi: ConstId,
    },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    Input(Input),
    Load(SlotId),
    Un(UnOp, Operand),
    Bin(BinOp, Operand, Operand),
    /// `math::clamp(x, lo, hi)`.
    Clamp(Operand, Operand, Operand),
    /// `if c { a } else { b }`, c a bool.
    Select(Operand, Operand, Operand),
    /// `if keep { prev } else { exp(arg) }`: the `exp` runs only when `keep`
    /// is false. A filter decay `e^(−ω dt)` remembered from the last good
    /// step while dt is unchanged. Operands `(keep, prev, arg)`.
    CachedExp(Operand, Operand, Operand),
    Fuzzy(Fuzzy, Operand),
    /// `math::sin_cos(x)`: defines sin(x); its cos is read by [`Op::CosOf`].
    SinCos(Operand),
    /// The cos half of the [`Op::SinCos`] in the given register.
    CosOf(Reg),
    /// The hold: if the operand (a bool, "this step is good") is false, the
    /// step ends here and returns [`Program::held`], the last good command,
    /// with memory untouched. Every store and output comes after it, so they
    /// run only when it is true.
    HoldUnless(Operand),
    /// Write a memory slot (all stores come after every load).
    Store(SlotId, Operand),
    /// Set a field of the returned command.
    Output(OutputField, Operand),
}

impl Op {
    /// The operands read, in order.
    pub fn operands(&self) -> impl Iterator<Item = Operand> {
        let v: [Option<Operand>; 3] = match *self {
            Op::Input(_) | Op::Load(_) => [None, None, None],
            Op::CosOf(r) => [Some(Operand::Reg(r)), None, None],
            Op::Un(_, a)
            | Op::Fuzzy(_, a)
            | Op::SinCos(a)
            | Op::HoldUnless(a)
            | Op::Store(_, a)
            | Op::Output(_, a) => [Some(a), None, None],
            Op::Bin(_, a, b) => [Some(a), Some(b), None],
            Op::Clamp(a, b, c) | Op::Select(a, b, c) | Op::CachedExp(a, b, c) => {
                [Some(a), Some(b), Some(c)]
            }
        };
        v.into_iter().flatten()
    }

    /// The same operation with every register and constant it names passed
    /// through `f`: its operands, the register of a [`Op::CosOf`] (as
    /// `Operand::Reg`, and `f` must return a register for it) and the
    /// universe constants of a [`Fuzzy::Centroid`] (as `Operand::Const`, and
    /// `f` must return a constant). Renumbering passes use this, so a new
    /// operand kind is handled in one place.
    pub fn map_operands(self, mut f: impl FnMut(Operand) -> Operand) -> Op {
        let reg = |r: Reg, f: &mut dyn FnMut(Operand) -> Operand| match f(Operand::Reg(r)) {
            Operand::Reg(r) => r,
            o => panic!("map_operands: register {r:?} mapped to {o:?}"),
        };
        let konst = |c: ConstId, f: &mut dyn FnMut(Operand) -> Operand| match f(Operand::Const(c)) {
            Operand::Const(c) => c,
            o => panic!("map_operands: constant {c:?} mapped to {o:?}"),
        };
        match self {
            Op::Input(_) | Op::Load(_) => self,
            Op::Un(u, a) => Op::Un(u, f(a)),
            Op::Bin(b, x, y) => {
                let x = f(x);
                Op::Bin(b, x, f(y))
            }
            Op::Clamp(a, b, c) => {
                let (a, b) = (f(a), f(b));
                Op::Clamp(a, b, f(c))
            }
            Op::Select(a, b, c) => {
                let (a, b) = (f(a), f(b));
                Op::Select(a, b, f(c))
            }
            Op::CachedExp(a, b, c) => {
                let (a, b) = (f(a), f(b));
                Op::CachedExp(a, b, f(c))
            }
            Op::Fuzzy(call, a) => {
                let call = match call {
                    Fuzzy::Centroid {
                        input,
                        consequents,
                        lo,
                        hi,
                    } => Fuzzy::Centroid {
                        input,
                        consequents,
                        lo: konst(lo, &mut f),
                        hi: konst(hi, &mut f),
                    },
                    other => other,
                };
                Op::Fuzzy(call, f(a))
            }
            Op::SinCos(a) => Op::SinCos(f(a)),
            Op::CosOf(r) => Op::CosOf(reg(r, &mut f)),
            Op::HoldUnless(a) => Op::HoldUnless(f(a)),
            Op::Store(s, a) => Op::Store(s, f(a)),
            Op::Output(o, a) => Op::Output(o, f(a)),
        }
    }

    /// The hold, stores and outputs: kept even though nothing reads them.
    pub fn is_effect(&self) -> bool {
        matches!(self, Op::HoldUnless(_) | Op::Store(..) | Op::Output(..))
    }
}

/// One instruction; it defines register `Reg(index)` unless its type is `Unit`.
#[derive(Clone, Debug, PartialEq)]
pub struct Inst {
    pub op: Op,
    pub ty: Ty,
    /// A domain name for the value (`s_roll`, `theta_d`); unnamed values may be
    /// inlined by the emitter.
    pub name: Option<String>,
    /// A block comment shown before this instruction (`Roll surface, eq. 4.38`).
    pub comment: Option<String>,
}

/// A lowered controller: the whole control law as straight-line code.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// Rust type name of the controller.
    pub name: String,
    pub source: SourceInfo,
    /// The spec's options that shaped the law (named in the file header).
    pub options: Options,
    pub consts: Vec<Const>,
    pub tables: Vec<Table>,
    pub memory: Vec<Slot>,
    /// The command a step returns when its [`Op::HoldUnless`] holds: each
    /// field read from a memory slot (the last good command), and
    /// `held = true`. A field not listed is 0.
    pub held: Vec<(OutputField, SlotId)>,
    pub insts: Vec<Inst>,
}

impl Program {
    pub fn constant(&self, id: ConstId) -> &Const {
        &self.consts[id.0 as usize]
    }
    pub fn table(&self, id: TableId) -> &Table {
        &self.tables[id.0 as usize]
    }
    pub fn slot(&self, id: SlotId) -> &Slot {
        &self.memory[id.0 as usize]
    }
    /// Looks a constant up by name.
    pub fn const_named(&self, name: &str) -> Option<f64> {
        self.consts.iter().find(|c| c.name == name).map(|c| c.value)
    }
}

/// A readable listing of the program, for review and snapshot tests: the
/// options, then constants, tables, memory slots and the instructions in
/// order (`%N` is register N; constants and slots by name; literals and
/// constant values in Rust's shortest round-trip form, so the listing is
/// exact). An instruction's name, if any, follows it after `;`.
impl std::fmt::Display for Program {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "program {}", self.name)?;
        writeln!(
            f,
            "options: {}",
            crate::emit::describe_options(&self.options)
        )?;
        writeln!(f, "\nconsts ({}):", self.consts.len())?;
        for c in &self.consts {
            writeln!(f, "  {} = {:?}  // {}", c.name, c.value, one_line(&c.doc))?;
        }
        writeln!(f, "\ntables ({}):", self.tables.len())?;
        for t in &self.tables {
            let data = match &t.data {
                TableData::Numbers(v) => list(v.iter().map(|x| format!("{x:?}"))),
                TableData::Triangles(v) => {
                    list(v.iter().map(|[a, b, c]| format!("({a:?}, {b:?}, {c:?})")))
                }
            };
            writeln!(f, "  {} = {data}  // {}", t.name, one_line(&t.doc))?;
        }
        writeln!(f, "\nmemory ({}):", self.memory.len())?;
        for s in &self.memory {
            writeln!(
                f,
                "  {}: {} = {:?}  // {}",
                s.name,
                ty(s.ty),
                s.init,
                one_line(&s.doc)
            )?;
        }
        if !self.held.is_empty() {
            let fields: Vec<String> = self
                .held
                .iter()
                .map(|&(field, s)| format!("{} = {}", output_name(field), self.slot(s).name))
                .collect();
            writeln!(f, "\nheld command: {}", fields.join(", "))?;
        }
        writeln!(f, "\nstep ({} instructions):", self.insts.len())?;
        for (i, inst) in self.insts.iter().enumerate() {
            if let Some(c) = &inst.comment {
                for line in c.lines() {
                    writeln!(f, "  // {line}")?;
                }
            }
            let def = match inst.ty {
                Ty::Unit => String::new(),
                Ty::F64 => format!("%{i} = "),
                Ty::Bool => format!("%{i}: bool = "),
            };
            let text = format!("{def}{}", self.op_text(&inst.op));
            match &inst.name {
                Some(n) => writeln!(f, "  {text:<40} ; {n}")?,
                None => writeln!(f, "  {text}")?,
            }
        }
        Ok(())
    }
}

impl Program {
    fn operand_text(&self, o: Operand) -> String {
        match o {
            Operand::Reg(r) => format!("%{}", r.0),
            Operand::Const(c) => self.constant(c).name.clone(),
            Operand::Lit(x) => format!("{x:?}"),
        }
    }

    fn op_text(&self, op: &Op) -> String {
        let o = |x: Operand| self.operand_text(x);
        let t = |id: TableId| self.table(id).name.clone();
        match *op {
            Op::Input(Input::State(s)) => format!("state.{}", s.name()),
            Op::Input(Input::Reference(r)) => match r {
                RefField::Position(i) => format!("reference.position[{i}]"),
                RefField::Velocity(i) => format!("reference.velocity[{i}]"),
                RefField::Acceleration(i) => format!("reference.acceleration[{i}]"),
                RefField::Roll => "reference.roll".into(),
            },
            Op::Input(Input::Dt) => "dt".into(),
            Op::Load(s) => format!("load {}", self.slot(s).name),
            Op::Un(u, a) => format!("{} {}", un_name(u), o(a)),
            Op::Bin(b, x, y) => format!("{} {}, {}", bin_name(b), o(x), o(y)),
            Op::Clamp(a, lo, hi) => format!("clamp {}, {}, {}", o(a), o(lo), o(hi)),
            Op::Select(c, a, b) => format!("select {}, {}, {}", o(c), o(a), o(b)),
            Op::CachedExp(keep, prev, arg) => {
                format!("cached_exp {}, {}, {}", o(keep), o(prev), o(arg))
            }
            Op::Fuzzy(call, a) => match call {
                Fuzzy::Table {
                    knots,
                    values,
                    slopes,
                } => format!(
                    "piecewise_linear {}, {}, {}, {}",
                    o(a),
                    t(knots),
                    t(values),
                    t(slopes)
                ),
                Fuzzy::CenterOfAverage { input, peaks } => {
                    format!("center_of_average {}, {}, {}", o(a), t(input), t(peaks))
                }
                Fuzzy::ClosedForm { table } => format!("closed_form {}, {}", o(a), t(table)),
                Fuzzy::Centroid {
                    input,
                    consequents,
                    lo,
                    hi,
                } => format!(
                    "centroid {}, {}, {}, {}, {}",
                    o(a),
                    t(input),
                    t(consequents),
                    self.constant(lo).name,
                    self.constant(hi).name
                ),
            },
            Op::SinCos(a) => format!("sin_cos {}", o(a)),
            Op::CosOf(r) => format!("cos_of %{}", r.0),
            Op::HoldUnless(a) => format!("hold_unless {}", o(a)),
            Op::Store(s, a) => format!("store {}, {}", self.slot(s).name, o(a)),
            Op::Output(field, a) => format!("output {}, {}", output_name(field), o(a)),
        }
    }
}

/// A command field as the listing names it.
fn output_name(field: OutputField) -> String {
    match field {
        OutputField::Thrust => "thrust".to_string(),
        OutputField::DeltaA => "delta_a".into(),
        OutputField::DeltaE => "delta_e".into(),
        OutputField::DeltaR => "delta_r".into(),
        OutputField::DeltaT => "delta_t".into(),
        OutputField::Surface(c) => format!("surfaces[{}]", c.name()),
        OutputField::AttitudeReference(i) => format!("attitude_reference[{i}]"),
        OutputField::Held => "held".into(),
    }
}

fn un_name(u: UnOp) -> &'static str {
    match u {
        UnOp::Neg => "neg",
        UnOp::Abs => "abs",
        UnOp::Sqrt => "sqrt",
        UnOp::Sin => "sin",
        UnOp::Cos => "cos",
        UnOp::Asin => "asin",
        UnOp::Tanh => "tanh",
        UnOp::Exp => "exp",
        UnOp::Sign => "sign",
        UnOp::WrapPi => "wrap_pi",
        UnOp::IsFinite => "is_finite",
        UnOp::Not => "not",
    }
}

fn bin_name(b: BinOp) -> &'static str {
    match b {
        BinOp::Add => "add",
        BinOp::Sub => "sub",
        BinOp::Mul => "mul",
        BinOp::Div => "div",
        BinOp::Atan2 => "atan2",
        BinOp::Min => "min",
        BinOp::Max => "max",
        BinOp::Lt => "lt",
        BinOp::Le => "le",
        BinOp::Ge => "ge",
        BinOp::Eq => "eq",
        BinOp::And => "and",
        BinOp::Or => "or",
    }
}

fn ty(t: Ty) -> &'static str {
    match t {
        Ty::F64 => "f64",
        Ty::Bool => "bool",
        Ty::Unit => "()",
    }
}

fn one_line(doc: &str) -> String {
    doc.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn list(items: impl Iterator<Item = String>) -> String {
    format!("[{}]", items.collect::<Vec<_>>().join(", "))
}
