//! The readable listing of a [`Program`] (its `Display`), for review and the
//! IR snapshot tests.
use super::*;

/// A readable listing of the program, for review and snapshot tests: the
/// options, then constants, tables, memory slots and the instructions in
/// order (`%N` is register N; constants and slots by name; literals and
/// exact constant values in shortest round-trip form, so the listing is
/// exact; booleans as `0.0`/`1.0`, the form the pinned listings keep). An
/// instruction's name, if any, follows it after `;`.
impl std::fmt::Display for Program {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "program {}", self.name)?;
        writeln!(f, "options: {}", self.options_text)?;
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
                self.ty_name(s.ty()),
                value_number(s.init),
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
                Ty::Float => format!("%{i} = "),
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
            Operand::Bool(b) => format!("{:?}", value_number(Value::Bool(b))),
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
            Op::Fuzzy2(call, x, y) => {
                format!(
                    "{} {}, {}, {}",
                    call.kernel_name(),
                    o(x),
                    o(y),
                    t(call.table())
                )
            }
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

/// The operation's name, as the listing prints it (and the C runtime's
/// kernel of that name, `fsmc_abs`).
pub(crate) fn un_name(u: UnOp) -> &'static str {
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

/// The operation's name, as the listing prints it (`fsmc_atan2` in C).
pub(crate) fn bin_name(b: BinOp) -> &'static str {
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

impl Program {
    fn ty_name(&self, t: Ty) -> &'static str {
        match t {
            Ty::Float => self.precision.name(),
            Ty::Bool => "bool",
            Ty::Unit => "()",
        }
    }
}

/// A value as the listing prints it: a float exactly, a boolean as 0/1.
fn value_number(v: Value) -> f64 {
    match v {
        Value::Float(x) => x,
        Value::Bool(b) => f64::from(u8::from(b)),
    }
}

fn one_line(doc: &str) -> String {
    doc.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn list(items: impl Iterator<Item = String>) -> String {
    format!("[{}]", items.collect::<Vec<_>>().join(", "))
}
