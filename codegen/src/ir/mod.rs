//! The control-law IR: a straight-line [`Program`] of scalar operations in
//! SSA form (instruction `i` defines register `i`), with named constants,
//! constant tables for the fuzzy kernels, and controller memory slots.
//!
//! The IR names no target language: its float type is stated per program
//! ([`Precision`]), booleans are a type of their own ([`Ty::Bool`],
//! [`Operand::Bool`], [`Value::Bool`]), constants keep their exact values
//! (rounded once, by [`Precision::round`], when a backend reads them through
//! [`Program::value`]), and blocks for the scheduler are explicit
//! ([`Inst::block`]), not inferred from comments. [`eval`] is its plain
//! meaning; the interpreter and every backend are tested against it.
//!
//! The backends (the interpreter and [`crate::back`]) execute exactly these
//! operations in this order and call the same `fsmc_runtime` kernels, so they
//! agree bit for bit.

use fsmc_dsl::model::SourceInfo;
use fsmc_runtime::Channel;

pub mod error;
pub mod eval;
pub(crate) mod listing;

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

/// The float type a program computes in: every [`Ty::Float`] value, constant,
/// table entry and literal of the program is of this type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Precision {
    F32,
    F64,
}

impl Precision {
    /// Both, in the order help texts list them.
    pub const ALL: [Precision; 2] = [Precision::F32, Precision::F64];

    /// The precision named `f32` or `f64` (as `fsmc gen --precision`,
    /// `controller!(…, precision = f32)` and `Builder::precision` spell it).
    pub fn from_name(name: &str) -> Option<Precision> {
        Precision::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The type's name (`f32`, `f64`), as listings print it.
    pub const fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }

    /// The one rounding of an exact value (a constant, a table entry, a
    /// literal, an initial value) to this precision, to nearest, ties to
    /// even; the result is returned as the f64 holding it exactly. Every
    /// backend and evaluator reads numbers of a program through this (via
    /// [`Program::value`] and [`Program::rounded`]), so each is rounded once.
    pub fn round(self, exact: f64) -> f64 {
        match self {
            Precision::F64 => exact,
            Precision::F32 => exact as f32 as f64,
        }
    }

    /// `exact` rounded to this precision toward the inside of a limit: down
    /// for an upper bound, up for a lower one, so a value clamped to the
    /// rounded limit never lies outside the exact one (`0.92` is
    /// 0.9200000166 to nearest in f32, 0.9199999571 inward;
    /// docs/precision.md). Exact in f64.
    pub fn round_inward(self, exact: f64, upper: bool) -> f64 {
        let r = self.round(exact);
        if r == exact || !r.is_finite() {
            return r;
        }
        let outside = if upper { r > exact } else { r < exact };
        if !outside {
            return r;
        }
        // The neighbouring f32 toward the inside (r is a nonzero f32 here:
        // zero is exact).
        let f = r as f32;
        let away_from_zero = (f > 0.0) != upper;
        let bits = if away_from_zero {
            f.to_bits() + 1
        } else {
            f.to_bits() - 1
        };
        f32::from_bits(bits) as f64
    }
}

/// The type of a register or memory slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    /// The program's float type ([`Program::precision`]).
    Float,
    Bool,
    /// Instructions that define nothing (stores, outputs).
    Unit,
}

/// An operand: a register, a named constant, a float literal (small exact
/// numbers such as 0, 1, 0.5) or a boolean literal (the hold's
/// `store started, true` and `output held, false`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Operand {
    Reg(Reg),
    Const(ConstId),
    /// A float literal, its exact value (rounded by [`Program::rounded`]).
    Lit(f64),
    Bool(bool),
}

/// A value a memory slot starts from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// A float, its exact value (rounded by [`Program::rounded`]).
    Float(f64),
    Bool(bool),
}

impl Value {
    pub fn ty(self) -> Ty {
        match self {
            Value::Float(_) => Ty::Float,
            Value::Bool(_) => Ty::Bool,
        }
    }
}

/// A folded constant.
#[derive(Clone, Debug, PartialEq)]
pub struct Const {
    /// SCREAMING_SNAKE_CASE name, e.g. `G_PHI2_OVER_VA2`.
    pub name: String,
    /// The exact value (as the spec's numbers give it, folded in f64);
    /// backends read it rounded, through [`Program::value`].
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

/// A table's entries, exact (rounded by [`Program::rounded`] when read).
#[derive(Clone, Debug, PartialEq)]
pub enum TableData {
    Numbers(Vec<f64>),
    /// Triangles `[a, b, c]`.
    Triangles(Vec<[f64; 3]>),
}

/// One memory slot of the controller (a field of the generated struct).
#[derive(Clone, Debug, PartialEq)]
pub struct Slot {
    /// snake_case name.
    pub name: String,
    /// Value after `new()`/`reset()`; its type is the slot's.
    pub init: Value,
    pub doc: String,
}

impl Slot {
    pub fn ty(&self) -> Ty {
        self.init.ty()
    }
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

    /// The field's name (in `fsmc_runtime::State` and in the listing).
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
    /// float → bool.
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
    /// Comparisons, float × float → bool.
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

/// A two-input fuzzy-kernel call (`fsmc_runtime::fuzzy`) on (s, ṡ), both
/// already clamped to their universes: a table built when the spec is
/// lowered ([`crate::closed_form2`]), exact against the sweeps over every rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fuzzy2 {
    /// `bilinear(x, y, table)`: product AND and centre of average over
    /// complementary partitions.
    Bilinear { table: TableId },
    /// `rule_cells(x, y, table)`: any other two-input rule base.
    RuleCells { table: TableId },
}

impl Fuzzy2 {
    /// The kernel's table.
    pub fn table(self) -> TableId {
        match self {
            Fuzzy2::Bilinear { table } | Fuzzy2::RuleCells { table } => table,
        }
    }

    /// The runtime kernel's name (`fsmc_runtime::fuzzy::…`, `fsmc_…` in C).
    pub fn kernel_name(self) -> &'static str {
        match self {
            Fuzzy2::Bilinear { .. } => "bilinear",
            Fuzzy2::RuleCells { .. } => "rule_cells",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    Input(Input),
    Load(SlotId),
    Un(UnOp, Operand),
    Bin(BinOp, Operand, Operand),
    /// `clamp(x, lo, hi)` (`fsmc_runtime::math::clamp`).
    Clamp(Operand, Operand, Operand),
    /// `if c { a } else { b }`, c a bool.
    Select(Operand, Operand, Operand),
    /// `if keep { prev } else { exp(arg) }`: the `exp` runs only when `keep`
    /// is false. A filter decay `e^(−ω dt)` remembered from the last good
    /// step while dt is unchanged. Operands `(keep, prev, arg)`.
    CachedExp(Operand, Operand, Operand),
    Fuzzy(Fuzzy, Operand),
    /// A two-input rule base at `(s, ṡ)`, operands `(x, y)`.
    Fuzzy2(Fuzzy2, Operand, Operand),
    /// `sin_cos(x)`: defines sin(x); its cos is read by [`Op::CosOf`].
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
            Op::Bin(_, a, b) | Op::Fuzzy2(_, a, b) => [Some(a), Some(b), None],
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
            Op::Fuzzy2(call, x, y) => {
                let x = f(x);
                Op::Fuzzy2(call, x, f(y))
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
    /// inlined by a backend ([`crate::back::plan`]).
    pub name: Option<String>,
    /// The block of the law this instruction belongs to: the unit the
    /// scheduler moves whole. Blocks are numbered in the order lowering
    /// opened them; comments play no part.
    pub block: u32,
    /// Documentation shown before this instruction (`Roll surface, eq.
    /// 4.38`); text only, never read by a pass.
    pub comment: Option<String>,
}

/// A lowered controller: the whole control law as straight-line code.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// The controller's name (a type name, UpperCamelCase).
    pub name: String,
    pub source: SourceInfo,
    /// The float type the program computes in (`lower::lower_in`).
    pub precision: Precision,
    /// The spec's options that shaped the law, in spec syntax
    /// ([`fsmc_dsl::describe::options`]), named in headers and listings.
    pub options_text: String,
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
    /// Looks a constant up by name (its exact value).
    pub fn const_named(&self, name: &str) -> Option<f64> {
        self.consts.iter().find(|c| c.name == name).map(|c| c.value)
    }
    /// An exact number of this program (literal, table entry, initial
    /// value) rounded to its precision: [`Precision::round`].
    pub fn rounded(&self, exact: f64) -> f64 {
        self.precision.round(exact)
    }
    /// A constant's value in the program's precision.
    pub fn value(&self, id: ConstId) -> f64 {
        self.rounded(self.constant(id).value)
    }
    /// A slot's initial value in the program's precision.
    pub fn init(&self, id: SlotId) -> Value {
        match self.slot(id).init {
            Value::Float(x) => Value::Float(self.rounded(x)),
            b => b,
        }
    }
    /// A table of numbers in the program's precision (empty for a table of
    /// triangles).
    pub fn numbers(&self, id: TableId) -> Vec<f64> {
        match &self.table(id).data {
            TableData::Numbers(v) => v.iter().map(|&x| self.rounded(x)).collect(),
            TableData::Triangles(_) => Vec::new(),
        }
    }
    /// A table of triangles in the program's precision (empty for a table
    /// of numbers).
    pub fn triangles(&self, id: TableId) -> Vec<[f64; 3]> {
        match &self.table(id).data {
            TableData::Triangles(v) => v.iter().map(|t| t.map(|x| self.rounded(x))).collect(),
            TableData::Numbers(_) => Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_round_inward() {
        let p = Precision::F32;
        for &(v, upper) in &[
            (0.92, true),
            (-0.92, false),
            (270.0, true),
            (-40.0, false),
            (0.1, true),
            (-0.1, true),
            (0.1, false),
            (-0.3, false),
        ] {
            let r = p.round_inward(v, upper);
            assert_eq!(r as f32 as f64, r, "{v} rounds to an f32");
            assert!(
                if upper { r <= v } else { r >= v },
                "{v} upper {upper}: {r}"
            );
            // The nearest such f32: one ulp from the nearest f32 at most.
            assert!(
                (r - v).abs() <= 2.0 * (v.abs() * f32::EPSILON as f64),
                "{v}: {r}"
            );
        }
        assert_eq!(Precision::F64.round_inward(0.92, true), 0.92);
        assert_eq!(p.round_inward(0.0, true), 0.0);
        assert_eq!(p.round_inward(0.5, false), 0.5);
        assert_eq!(Precision::from_name("f32"), Some(Precision::F32));
        assert_eq!(Precision::from_name("f16"), None);
    }
}
