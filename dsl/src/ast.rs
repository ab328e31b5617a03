//! Syntax tree of a `.fsmc` file, every node with its source span.
//!
//! The tree mirrors the grammar (`fsmc.pest`): names of sections,
//! coefficients and settings are kept as written; the checker gives them
//! meaning. Numbers keep their source text so `fsmc fmt` prints them as
//! written (`1/3` stays `1/3`).

// Syntax trees are small and short-lived; boxing variants would only add noise.
#![allow(clippy::large_enum_variant)]

/// A byte range in one source file (`file` indexes [`crate::Report`]'s files).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Span {
    pub file: usize,
    pub start: usize,
    pub end: usize,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// A number as written: decimal with optional sign and exponent, or an exact
/// fraction `p/q`. `value` may be non-finite (`1e400`); the checker rejects it.
#[derive(Clone, Debug, PartialEq)]
pub struct Number {
    pub text: String,
    pub value: f64,
    pub span: Span,
}

/// A unit as written (`kg m2`, `m/s2`, `deg`), whitespace normalised.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitText {
    pub text: String,
    pub span: Span,
}

/// `number [unit]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Quantity {
    pub number: Number,
    pub unit: Option<UnitText>,
    pub span: Span,
}

/// `a [unit] .. b [unit]` or `±a [unit]` (also written `+-a`).
#[derive(Clone, Debug, PartialEq)]
pub enum RangeAst {
    Dots {
        lo: Quantity,
        hi: Quantity,
        span: Span,
    },
    PlusMinus {
        half: Quantity,
        span: Span,
    },
}

impl RangeAst {
    pub fn span(&self) -> Span {
        match self {
            RangeAst::Dots { span, .. } | RangeAst::PlusMinus { span, .. } => *span,
        }
    }
}

/// One argument of a call: `seven`, `0.5`, `scale 1 m/s`.
#[derive(Clone, Debug, PartialEq)]
pub struct Arg {
    pub key: Option<Ident>,
    pub value: Option<Quantity>,
    pub span: Span,
}

/// `name` or `name(arg, …)`: switching laws and option values.
#[derive(Clone, Debug, PartialEq)]
pub struct Call {
    pub name: Ident,
    /// `None` when written without parentheses.
    pub args: Option<Vec<Arg>>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Quantity(Quantity),
    Range(RangeAst),
    Call(Call),
}

impl Value {
    pub fn span(&self) -> Span {
        match self {
            Value::Quantity(q) => q.span,
            Value::Range(r) => r.span(),
            Value::Call(c) => c.span,
        }
    }
}

/// `key value`.
#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    pub key: Ident,
    pub value: Value,
    pub span: Span,
}

/// `name { setting* }` inside a plant (inertia, geometry, …).
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub name: Ident,
    pub settings: Vec<Setting>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum PlantItem {
    Setting(Setting),
    Group(Group),
}

/// `plant name { … }`.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantDef {
    pub name: Ident,
    pub items: Vec<PlantItem>,
    pub span: Span,
}

/// `kind [name] { setting* }`: `limits`, `surface x`, `options`.
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    pub kind: Ident,
    pub name: Option<Ident>,
    pub settings: Vec<Setting>,
    pub span: Span,
}

/// A term: generated evenly (`NB`) or explicit (`NB tri(-1.5, -1, -0.5)`).
#[derive(Clone, Debug, PartialEq)]
pub struct TermAst {
    pub name: Ident,
    pub tri: Option<[Number; 3]>,
    pub span: Span,
}

/// `input s in -1 .. 1 { … }` / `output u in …`.
#[derive(Clone, Debug, PartialEq)]
pub struct UniverseAst {
    pub is_input: bool,
    pub keyword: Span,
    pub name: Ident,
    pub range: RangeAst,
    pub terms: Vec<TermAst>,
    pub span: Span,
}

/// One entry of a `rules { … }` block.
#[derive(Clone, Debug, PartialEq)]
pub enum RuleAst {
    /// `NB -> NB`: the one input's term, then the output's.
    Arrow {
        input: Ident,
        output: Ident,
        span: Span,
    },
    /// `if s is PS and ds is NM then u is ZE`: `(variable, term)` conditions,
    /// then the output's `(variable, term)`.
    If {
        conditions: Vec<(Ident, Ident)>,
        output: (Ident, Ident),
        span: Span,
    },
    /// A cell of `rules table { … }`: an output term.
    Cell(Ident),
}

impl RuleAst {
    pub fn span(&self) -> Span {
        match self {
            RuleAst::Arrow { span, .. } | RuleAst::If { span, .. } => *span,
            RuleAst::Cell(term) => term.span,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct RulesAst {
    /// `Some(span of "table")` for `rules table { … }`.
    pub table: Option<Span>,
    pub rules: Vec<RuleAst>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum RuleBaseItem {
    Universe(UniverseAst),
    Rules(RulesAst),
    Setting(Setting),
}

#[derive(Clone, Debug, PartialEq)]
pub struct RuleBaseAst {
    pub name: Ident,
    pub items: Vec<RuleBaseItem>,
    pub span: Span,
}

/// `plant "file.fsmc"`.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantInclude {
    pub path: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Section {
    PlantInclude(PlantInclude),
    Plant(PlantDef),
    RuleBase(RuleBaseAst),
    Block(Block),
}

/// `controller Name { section* }`.
#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    pub name: Ident,
    pub sections: Vec<Section>,
    pub span: Span,
}

/// `name { (setting | group)* }` inside an environment (wind, sensors, …).
#[derive(Clone, Debug, PartialEq)]
pub struct EnvBlock {
    pub name: Ident,
    /// Settings and groups in source order (groups reuse [`PlantItem::Group`]).
    pub items: Vec<PlantItem>,
    pub span: Span,
}

/// `environment Name { block* }`: the world a controller flies in.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentAst {
    pub name: Ident,
    pub blocks: Vec<EnvBlock>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Controller(Controller),
    Plant(PlantDef),
    Environment(EnvironmentAst),
    /// A rule base on its own, in a rule-base file.
    RuleBase(RuleBaseAst),
}

/// A comment as written, for the formatter.
#[derive(Clone, Debug, PartialEq)]
pub struct Comment {
    pub text: String,
    pub span: Span,
}

/// A parsed file.
#[derive(Clone, Debug, PartialEq)]
pub struct File {
    pub items: Vec<Item>,
    pub comments: Vec<Comment>,
}
