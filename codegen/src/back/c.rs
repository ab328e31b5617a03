//! C backend: a [`Program`], laid out by the shared [`Plan`], becomes a C99
//! header and source file (`fsmc gen --lang c`, docs/c-backend.md): the
//! controller's memory as a struct, `<snake name>_init` and
//! `<snake name>_step`, over the C runtime shipped beside it
//! ([`RUNTIME_H`], [`RUNTIME_C`]). No allocation, no global mutable state,
//! no platform libm.
//!
//! The step is the plan's statements in the plan's order, each operation
//! the IEEE operation or the runtime kernel the Rust backend uses, so the
//! two agree bit for bit (tested in `tests/codegen_c.rs`). The files turn
//! off contraction into fused multiply-adds themselves, so no build flag
//! changes a result. Numbers are written exactly: small dyadic values as
//! decimals, every other one as a C99 hexadecimal float (with its shortest
//! decimal in a comment), so no compiler's decimal conversion is relied on.
//!
//! Both precisions come from this one emitter: an f32 program is spelled
//! with `float`, `f`-suffixed literals, the `_f32` runtime types and
//! kernels, and `F32`/`_f32` on the controller's names and files, so f32
//! and f64 controllers link into one program.

use std::collections::HashSet;
use std::fmt::Write as _;

use super::plan::{Plan, Statement};
use super::rust::{Header, FSMC_VERSION};
use crate::ir::{listing, *};

/// The C runtime header every generated file includes.
pub const RUNTIME_H: &str = include_str!("../../c/fsmc_runtime.h");
/// The C runtime's kernels (compile and link it once per program).
pub const RUNTIME_C: &str = include_str!("../../c/fsmc_runtime.c");

/// Names the step's C code uses itself (parameters, locals, helpers); a
/// value named so, or a C keyword ([`fsmc_dsl::check::C_KEYWORDS`]), is
/// renamed.
const RESERVED: [&str; 6] = ["c", "x", "r", "dt", "cmd", "held_command"];

/// The files of one controller.
#[derive(Clone, Debug, PartialEq)]
pub struct CFiles {
    /// `<stem>.h` (`<stem>_f32.h` in f32).
    pub header_name: String,
    pub header: String,
    /// `<stem>.c` (`<stem>_f32.c` in f32).
    pub source_name: String,
    pub source: String,
}

/// The C names of a program's controller: its type and the prefix of its
/// functions.
#[derive(Clone, Debug, PartialEq)]
pub struct CNames {
    /// The struct's name: the controller's, `F32` appended in f32.
    pub type_name: String,
    /// snake_case of the controller's name, `_f32` appended in f32
    /// (`aerosonde_fsmc_init`, `aerosonde_fsmc_step`).
    pub prefix: String,
}

impl CNames {
    pub fn new(prog: &Program) -> Self {
        let f32 = prog.precision == Precision::F32;
        CNames {
            type_name: format!("{}{}", prog.name, if f32 { "F32" } else { "" }),
            prefix: format!(
                "{}{}",
                snake_case(&prog.name),
                if f32 { "_f32" } else { "" }
            ),
        }
    }
}

/// The controller of `prog` as C99 files named after `stem` (the spec's
/// file stem), their header naming the spec as [`Header`] says.
pub fn files(prog: &Program, header: &Header, stem: &str) -> CFiles {
    let e = Emitter::new(prog);
    let base = match prog.precision {
        Precision::F64 => stem.to_string(),
        Precision::F32 => format!("{stem}_f32"),
    };
    let header_name = format!("{base}.h");
    CFiles {
        header: e.header_file(header, &header_name),
        source: e.source_file(header, &header_name),
        source_name: format!("{base}.c"),
        header_name,
    }
}

/// `AerosondeFsmc` → `aerosonde_fsmc`.
pub fn snake_case(name: &str) -> String {
    let mut out = String::new();
    for (i, ch) in name.chars().enumerate() {
        if ch.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(ch.to_ascii_lowercase());
        } else {
            out.push(ch);
        }
    }
    out
}

/// The spellings that differ between the precisions.
#[derive(Clone, Copy)]
struct Spelling {
    float: &'static str,
    /// Literal suffix (`f` for float).
    suffix: &'static str,
    /// Suffix of the runtime's types and kernels.
    runtime: &'static str,
}

impl Spelling {
    fn of(p: Precision) -> Self {
        match p {
            Precision::F64 => Spelling {
                float: "double",
                suffix: "",
                runtime: "",
            },
            Precision::F32 => Spelling {
                float: "float",
                suffix: "f",
                runtime: "_f32",
            },
        }
    }
}

/// An exact C literal of `v` (a value of the program's precision): a
/// decimal when `v` is an integer or a short dyadic fraction (then the
/// decimal is exact), else a hexadecimal float.
fn literal(v: f64, sp: Spelling) -> String {
    if !v.is_finite() {
        // Never produced by lowering (every spec number is finite); spelled
        // as a constant expression all the same.
        let body = if v.is_nan() {
            "(0.0 / 0.0)".to_string()
        } else if v > 0.0 {
            "(1.0 / 0.0)".to_string()
        } else {
            "(-1.0 / 0.0)".to_string()
        };
        return if sp.suffix.is_empty() {
            body
        } else {
            format!("(float){body}")
        };
    }
    let scaled = v * 1048576.0; // 2^20
    if v.abs() < 4294967296.0 && scaled == scaled.trunc() {
        let mut s = format!("{v:.20}");
        while s.ends_with('0') && !s.ends_with(".0") {
            s.pop();
        }
        if s == "-0.0" && !v.is_sign_negative() {
            s = "0.0".into();
        }
        return format!("{s}{}", sp.suffix);
    }
    format!("{}{}", hex_float(v), sp.suffix)
}

/// `v` as a C99 hexadecimal floating constant (exact; finite `v`).
fn hex_float(v: f64) -> String {
    let bits = v.to_bits();
    let sign = if v.is_sign_negative() { "-" } else { "" };
    let exp = ((bits >> 52) & 0x7ff) as i64;
    let mant = bits & ((1u64 << 52) - 1);
    let (lead, e) = if exp == 0 {
        (0, -1022)
    } else {
        (1, exp - 1023)
    };
    let mut digits = format!("{mant:013x}");
    while digits.ends_with('0') {
        digits.pop();
    }
    if digits.is_empty() {
        format!("{sign}0x{lead}p{e:+}")
    } else {
        format!("{sign}0x{lead}.{digits}p{e:+}")
    }
}

/// The shortest decimal that reads back to `v` in the program's precision
/// (for comments).
fn decimal(v: f64, p: Precision) -> String {
    match p {
        Precision::F64 => format!("{v:?}"),
        Precision::F32 => format!("{:?}", v as f32),
    }
}

/// Text safe inside a `/* */` comment, on one line.
fn comment_text(s: &str) -> String {
    s.replace("*/", "* /").replace(['\n', '\r'], " ")
}

/// Lines longer than this are broken before their top-level `&&`, `||`,
/// `?` and `:`.
const LINE_WIDTH: usize = 100;

/// `line` and a newline; a long line broken before each `&&`, `||`, `?` and
/// `:` outside parentheses (the input validation's 26 checks, one a line).
fn wrap_line(line: String) -> String {
    if line.len() <= LINE_WIDTH {
        return line + "\n";
    }
    let bytes = line.as_bytes();
    let (mut out, mut start, mut depth) = (String::new(), 0, 0i32);
    for i in 0..bytes.len() {
        match bytes[i] {
            b'(' => depth += 1,
            b')' => depth -= 1,
            b' ' if depth == 0
                && [" && ", " || ", " ? ", " : "]
                    .iter()
                    .any(|t| line[i..].starts_with(t)) =>
            {
                out.push_str(&line[start..i]);
                out.push_str("\n       ");
                start = i;
            }
            _ => {}
        }
    }
    out.push_str(&line[start..]);
    out.push('\n');
    out
}

/// Operator precedence of an emitted C expression (higher binds tighter).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Select = 0,
    /// `||`; its operands parenthesized unless comparisons or tighter
    /// (`-Wparentheses` asks for `&&` within `||` to be).
    Or = 2,
    And = 3,
    Cmp = 5,
    Sum = 7,
    Product = 8,
    Unary = 9,
    Atom = 10,
}

struct Emitter<'p> {
    prog: &'p Program,
    plan: Plan<'p>,
    sp: Spelling,
    names: CNames,
}

impl<'p> Emitter<'p> {
    fn new(prog: &'p Program) -> Self {
        Emitter {
            prog,
            plan: Plan::new(prog, &[&RESERVED[..], fsmc_dsl::check::C_KEYWORDS].concat()),
            sp: Spelling::of(prog.precision),
            names: CNames::new(prog),
        }
    }

    fn banner(&self, header: &Header, what: &str) -> String {
        format!(
            "/* @generated by fsmc {FSMC_VERSION} from `{}`. Do not edit by hand.\n \
             * spec: {}\n * sha256: {}\n * fsmc: {FSMC_VERSION}\n * options: {}\n \
             * precision: {}\n * {what}\n */\n",
            comment_text(&header.spec_path),
            comment_text(&header.spec_path),
            header.hash,
            comment_text(&self.prog.options_text),
            self.prog.precision.name(),
        )
    }

    fn signatures(&self) -> (String, String) {
        let (t, p, rt) = (&self.names.type_name, &self.names.prefix, self.sp.runtime);
        (
            format!("void {p}_init({t} *c)"),
            format!(
                "fsmc_command{rt} {p}_step({t} *c, const fsmc_state{rt} *x, \
                 const fsmc_reference{rt} *r, {} dt)",
                self.sp.float
            ),
        )
    }

    fn header_file(&self, header: &Header, name: &str) -> String {
        let guard: String = format!("FSMC_{}", name.replace('.', "_")).to_ascii_uppercase();
        let mut out = self.banner(
            header,
            "C99, no allocation, no global state; link with fsmc_runtime.c (docs/c-backend.md).",
        );
        let (init, step) = self.signatures();
        let t = &self.names.type_name;
        let _ = write!(
            out,
            "#ifndef {guard}\n#define {guard}\n\n#include \"fsmc_runtime.h\"\n\n\
             #ifdef __cplusplus\nextern \"C\" {{\n#endif\n\n\
             /* Controller `{}`, generated by fsmc from `{}`: the control law of\n \
             * docs/model.md §3. Its memory: set it up with {}_init. */\n\
             typedef struct {t} {{\n",
            self.prog.name,
            comment_text(&self.prog.source.path),
            self.names.prefix,
        );
        for s in &self.prog.memory {
            let ty = match s.ty() {
                Ty::Bool => "bool",
                _ => self.sp.float,
            };
            let _ = writeln!(
                out,
                "    /* {} */\n    {ty} {};",
                comment_text(&s.doc),
                s.name
            );
        }
        let _ = write!(
            out,
            "}} {t};\n\n\
             /* A controller at rest: no filter state, the initial hold command\n \
             * (also the reset). */\n{init};\n\n\
             /* One control step: measured state and reference in, saturated\n \
             * actuator command out. Allocation-free; finite for every input. */\n{step};\n\n\
             #ifdef __cplusplus\n}}\n#endif\n\n#endif /* {guard} */\n"
        );
        out
    }

    fn source_file(&self, header: &Header, header_name: &str) -> String {
        let mut out = self.banner(header, "C99; the step of the header of the same name.");
        out.push_str(
            "\n/* Contraction into fused multiply-adds would change results: off,\n \
             * whatever the build flags (GCC ignores the standard pragma). */\n\
             #if defined(__clang__) || !defined(__GNUC__)\n#pragma STDC FP_CONTRACT OFF\n\
             #else\n#pragma GCC optimize(\"fp-contract=off\")\n#endif\n\n",
        );
        let _ = writeln!(out, "#include \"{header_name}\"\n");
        out.push_str(&self.constants());
        out.push_str(&self.init());
        if self
            .plan
            .statements
            .iter()
            .any(|(_, s)| matches!(s, Statement::Hold(_)))
        {
            out.push_str(&self.held_command());
        }
        out.push_str(&self.step());
        out
    }

    /// The constants and tables the step reads, as file-scope `static const`.
    fn constants(&self) -> String {
        let (mut consts, mut tables) = (HashSet::new(), HashSet::new());
        for inst in &self.prog.insts {
            inst.op.map_operands(|o| {
                if let Operand::Const(ConstId(c)) = o {
                    consts.insert(c);
                }
                o
            });
            if let Op::Fuzzy(f, _) = inst.op {
                match f {
                    Fuzzy::Table {
                        knots,
                        values,
                        slopes,
                    } => tables.extend([knots.0, values.0, slopes.0]),
                    Fuzzy::CenterOfAverage { input, peaks } => tables.extend([input.0, peaks.0]),
                    Fuzzy::ClosedForm { table } => {
                        tables.insert(table.0);
                    }
                    Fuzzy::Centroid {
                        input, consequents, ..
                    } => tables.extend([input.0, consequents.0]),
                }
            }
            if let Op::Fuzzy2(f, _, _) = inst.op {
                tables.insert(f.table().0);
            }
        }
        let fl = self.sp.float;
        let mut out = String::new();
        for (k, c) in self.prog.consts.iter().enumerate() {
            if !consts.contains(&(k as u32)) {
                continue;
            }
            let v = self.prog.value(ConstId(k as u32));
            let lit = literal(v, self.sp);
            let _ = write!(
                out,
                "/* {} */\nstatic const {fl} {} = {lit};",
                comment_text(&c.doc),
                c.name,
            );
            if lit.contains("0x") {
                let _ = write!(out, " /* {} */", decimal(v, self.prog.precision));
            }
            out.push('\n');
        }
        for (k, t) in self.prog.tables.iter().enumerate() {
            if !tables.contains(&(k as u32)) {
                continue;
            }
            let id = TableId(k as u32);
            let _ = writeln!(out, "/* {} */", comment_text(&t.doc));
            match &t.data {
                TableData::Numbers(_) => {
                    let v = self.prog.numbers(id);
                    let _ = writeln!(out, "static const {fl} {}[{}] = {{", t.name, v.len());
                    for row in v.chunks(4) {
                        let items: Vec<String> = row.iter().map(|&x| literal(x, self.sp)).collect();
                        let _ = writeln!(out, "    {},", items.join(", "));
                    }
                }
                TableData::Triangles(_) => {
                    let v = self.prog.triangles(id);
                    let _ = writeln!(out, "static const {fl} {}[{}][3] = {{", t.name, v.len());
                    for tri in v {
                        let [a, b, c] = tri.map(|x| literal(x, self.sp));
                        let _ = writeln!(out, "    {{ {a}, {b}, {c} }},");
                    }
                }
            }
            out.push_str("};\n");
        }
        if !out.is_empty() {
            out.push('\n');
        }
        out
    }

    fn init(&self) -> String {
        let (init, _) = self.signatures();
        let mut out = format!("{init}\n{{\n");
        for (k, s) in self.prog.memory.iter().enumerate() {
            let v = match self.prog.init(SlotId(k as u32)) {
                Value::Bool(b) => b.to_string(),
                Value::Float(x) => literal(x, self.sp),
            };
            let _ = writeln!(out, "    c->{} = {v};", s.name);
        }
        out.push_str("}\n\n");
        out
    }

    fn held_command(&self) -> String {
        let fields: Vec<(OutputField, String)> = self
            .plan
            .held()
            .iter()
            .map(|&(f, SlotId(s))| (f, format!("c->{}", self.prog.memory[s as usize].name)))
            .chain([(OutputField::Held, "true".to_string())])
            .collect();
        format!(
            "/* The last good command, returned while the input is unusable. */\n\
             static fsmc_command{rt} held_command(const {t} *c)\n{{\n\
             {}    return cmd;\n}}\n\n",
            self.command(&fields),
            rt = self.sp.runtime,
            t = self.names.type_name,
        )
    }

    /// `fsmc_command cmd = { … };` from its fields' expressions (the others 0).
    fn command(&self, fields: &[(OutputField, String)]) -> String {
        let zero = literal(0.0, self.sp);
        let mut scalars: [Option<&str>; 6] = [None; 6];
        let mut surfaces = vec![zero.clone(); 6];
        let mut att = vec![zero.clone(); 3];
        for (f, e) in fields {
            match f {
                OutputField::Thrust => scalars[0] = Some(e),
                OutputField::DeltaA => scalars[1] = Some(e),
                OutputField::DeltaE => scalars[2] = Some(e),
                OutputField::DeltaR => scalars[3] = Some(e),
                OutputField::DeltaT => scalars[4] = Some(e),
                OutputField::Held => scalars[5] = Some(e),
                OutputField::Surface(c) => surfaces[*c as usize] = e.clone(),
                OutputField::AttitudeReference(k) => att[*k as usize % 3] = e.clone(),
            }
        }
        let names = ["thrust", "delta_a", "delta_e", "delta_r", "delta_t"];
        let mut out = format!("    fsmc_command{} cmd = {{\n", self.sp.runtime);
        for (n, e) in names.iter().zip(scalars) {
            let _ = writeln!(out, "        .{n} = {},", e.unwrap_or(&zero));
        }
        let _ = writeln!(out, "        .surfaces = {{ {} }},", surfaces.join(", "));
        let _ = writeln!(
            out,
            "        .attitude_reference = {{ {} }},",
            att.join(", ")
        );
        let _ = writeln!(out, "        .held = {},", scalars[5].unwrap_or("false"));
        out.push_str("    };\n");
        out
    }

    fn step(&self) -> String {
        let (_, step) = self.signatures();
        let mut out = format!("{step}\n{{\n");
        let mut exprs: Vec<Option<(String, Prec)>> = vec![None; self.prog.insts.len()];
        for i in 0..self.prog.insts.len() {
            if self.plan.inline[i] {
                exprs[i] = Some(self.expr_of(i, &exprs));
            }
        }
        let comment = |out: &mut String, c: &str| {
            let _ = writeln!(out, "    /* {} */", comment_text(c));
        };
        for (c, statement) in &self.plan.statements {
            if let Some(c) = c {
                comment(&mut out, c);
            }
            out.push_str(&self.statement(statement, &exprs));
        }
        if let Some(c) = &self.plan.trailing_comment {
            comment(&mut out, c);
        }
        let outputs: Vec<(OutputField, String)> = self
            .plan
            .outputs
            .iter()
            .map(|&(f, a)| (f, self.operand(a, &exprs).0))
            .collect();
        out.push_str(&self.command(&outputs));
        out.push_str("    return cmd;\n}\n");
        out
    }

    fn statement(&self, statement: &Statement, exprs: &[Option<(String, Prec)>]) -> String {
        let fl = self.sp.float;
        match *statement {
            Statement::SinCos { sin, cos } => {
                let Op::SinCos(a) = self.prog.insts[sin].op else {
                    unreachable!("the plan names a sin_cos")
                };
                let s = &self.plan.names[sin];
                let c = match cos {
                    Some(j) => self.plan.names[j].clone(),
                    None => format!("{s}_cos_unused"),
                };
                format!(
                    "    {fl} {s}, {c};\n    fsmc_sin_cos{}({}, &{s}, &{c});\n",
                    self.sp.runtime,
                    self.operand(a, exprs).0
                )
            }
            Statement::Hold(i) => {
                let Op::HoldUnless(a) = self.prog.insts[i].op else {
                    unreachable!("the plan names a hold")
                };
                let good = self.sub(a, Prec::Unary, exprs);
                format!("    if (!{good}) {{\n        return held_command(c);\n    }}\n")
            }
            Statement::Store(i) => {
                let Op::Store(SlotId(s), a) = self.prog.insts[i].op else {
                    unreachable!("the plan names a store")
                };
                format!(
                    "    c->{} = {};\n",
                    self.prog.memory[s as usize].name,
                    self.operand(a, exprs).0
                )
            }
            Statement::Let(i) => {
                let ty = match self.prog.insts[i].ty {
                    Ty::Bool => "bool",
                    _ => fl,
                };
                let (e, _) = self.expr_of(i, exprs);
                wrap_line(format!("    const {ty} {} = {e};", self.plan.names[i]))
            }
        }
    }

    fn operand(&self, o: Operand, exprs: &[Option<(String, Prec)>]) -> (String, Prec) {
        match o {
            Operand::Reg(Reg(j)) => match &exprs[j as usize] {
                Some(e) => e.clone(),
                None => (self.plan.names[j as usize].clone(), Prec::Atom),
            },
            Operand::Const(id) => (self.prog.constant(id).name.clone(), Prec::Atom),
            Operand::Lit(v) => {
                let v = self.plan.literal(v);
                let p = if v.is_sign_negative() {
                    Prec::Unary
                } else {
                    Prec::Atom
                };
                (literal(v, self.sp), p)
            }
            Operand::Bool(b) => (b.to_string(), Prec::Atom),
        }
    }

    /// Operand as a sub-expression needing at least precedence `min`.
    fn sub(&self, o: Operand, min: Prec, exprs: &[Option<(String, Prec)>]) -> String {
        let (e, p) = self.operand(o, exprs);
        if p < min {
            format!("({e})")
        } else {
            e
        }
    }

    fn call(&self, f: &str, args: &[Operand], exprs: &[Option<(String, Prec)>]) -> (String, Prec) {
        let args: Vec<String> = args.iter().map(|&a| self.operand(a, exprs).0).collect();
        (
            format!("fsmc_{f}{}({})", self.sp.runtime, args.join(", ")),
            Prec::Atom,
        )
    }

    fn expr_of(&self, i: usize, exprs: &[Option<(String, Prec)>]) -> (String, Prec) {
        match self.prog.insts[i].op {
            Op::Input(Input::Dt) => ("dt".into(), Prec::Atom),
            Op::Input(Input::State(f)) => (format!("x->{}", f.name()), Prec::Atom),
            Op::Input(Input::Reference(f)) => (
                match f {
                    RefField::Position(k) => format!("r->position[{k}]"),
                    RefField::Velocity(k) => format!("r->velocity[{k}]"),
                    RefField::Acceleration(k) => format!("r->acceleration[{k}]"),
                    RefField::Roll => "r->roll".into(),
                },
                Prec::Atom,
            ),
            Op::Load(SlotId(s)) => (
                format!("c->{}", self.prog.memory[s as usize].name),
                Prec::Atom,
            ),
            Op::Un(u, a) => self.unary(u, a, exprs),
            Op::Bin(op, a, b) => self.binary(op, a, b, exprs),
            Op::Clamp(a, lo, hi) => self.call("clamp", &[a, lo, hi], exprs),
            Op::Select(c, a, b) => {
                // The condition parenthesized unless an atom (clang's
                // -Wbitwise-conditional-parentheses on `a & b ? …`).
                let c = self.sub(c, Prec::Unary, exprs);
                let [a, b] = [a, b].map(|o| self.sub(o, Prec::Or, exprs));
                (format!("{c} ? {a} : {b}"), Prec::Select)
            }
            Op::CachedExp(keep, prev, a) => {
                let keep = self.sub(keep, Prec::Unary, exprs);
                let prev = self.sub(prev, Prec::Or, exprs);
                let (e, _) = self.call("exp", &[a], exprs);
                (format!("{keep} ? {prev} : {e}"), Prec::Select)
            }
            Op::Fuzzy(f, a) => (self.fuzzy(f, a, exprs), Prec::Atom),
            Op::Fuzzy2(f, x, y) => {
                let (x, y) = (self.operand(x, exprs).0, self.operand(y, exprs).0);
                let t = self.prog.table(f.table());
                let n = match &t.data {
                    TableData::Numbers(v) => v.len(),
                    TableData::Triangles(v) => v.len(),
                };
                let (kernel, rt) = (f.kernel_name(), self.sp.runtime);
                (
                    format!("fsmc_{kernel}{rt}({x}, {y}, {}, {n})", t.name),
                    Prec::Atom,
                )
            }
            Op::HoldUnless(_) | Op::Store(..) | Op::Output(..) | Op::SinCos(_) | Op::CosOf(_) => {
                (String::new(), Prec::Atom)
            }
        }
    }

    fn unary(&self, u: UnOp, a: Operand, exprs: &[Option<(String, Prec)>]) -> (String, Prec) {
        let f = match u {
            UnOp::Neg | UnOp::Not => {
                let (e, p) = self.operand(a, exprs);
                // `- -x` would read as a decrement without the parentheses.
                let e = if p < Prec::Unary || e.starts_with('-') {
                    format!("({e})")
                } else {
                    e
                };
                let op = if u == UnOp::Neg { "-" } else { "!" };
                return (format!("{op}{e}"), Prec::Unary);
            }
            // The runtime's kernels are named as the listing names the
            // operation: `fsmc_abs`, `fsmc_wrap_pi`, `fsmc_is_finite`.
            _ => listing::un_name(u),
        };
        self.call(f, &[a], exprs)
    }

    fn binary(
        &self,
        op: BinOp,
        a: Operand,
        b: Operand,
        exprs: &[Option<(String, Prec)>],
    ) -> (String, Prec) {
        let infix = |tok: &str, p: Prec| {
            let min = if p == Prec::Or { Prec::Cmp } else { p };
            let l = self.sub(a, min, exprs);
            // A right operand of equal precedence keeps its parentheses:
            // a − (b − c) ≠ a − b − c.
            let (re, rp) = self.operand(b, exprs);
            let r = if rp <= p || rp < min {
                format!("({re})")
            } else {
                re
            };
            (format!("{l} {tok} {r}"), p)
        };
        match op {
            BinOp::Add => infix("+", Prec::Sum),
            BinOp::Sub => infix("-", Prec::Sum),
            BinOp::Mul => infix("*", Prec::Product),
            BinOp::Div => infix("/", Prec::Product),
            BinOp::Lt => infix("<", Prec::Cmp),
            BinOp::Le => infix("<=", Prec::Cmp),
            BinOp::Ge => infix(">=", Prec::Cmp),
            BinOp::Eq => infix("==", Prec::Cmp),
            // Rust writes the non-short-circuit `&`, `|`; every operand is
            // pure, so C's `&&`, `||` give the same value (and clang warns
            // on `&` between booleans).
            BinOp::And => infix("&&", Prec::And),
            BinOp::Or => infix("||", Prec::Or),
            BinOp::Atan2 | BinOp::Min | BinOp::Max => {
                self.call(listing::bin_name(op), &[a, b], exprs)
            }
        }
    }

    fn fuzzy(&self, f: Fuzzy, a: Operand, exprs: &[Option<(String, Prec)>]) -> String {
        let x = self.operand(a, exprs).0;
        let rt = self.sp.runtime;
        let table = |id: TableId| {
            let t = self.prog.table(id);
            let n = match &t.data {
                TableData::Numbers(v) => v.len(),
                TableData::Triangles(v) => v.len(),
            };
            format!("{}, {n}", t.name)
        };
        match f {
            Fuzzy::Table {
                knots,
                values,
                slopes,
            } => format!(
                "fsmc_piecewise_linear{rt}({x}, {}, {}, {})",
                table(knots),
                table(values),
                table(slopes)
            ),
            Fuzzy::CenterOfAverage { input, peaks } => format!(
                "fsmc_center_of_average{rt}({x}, {}, {})",
                table(input),
                table(peaks)
            ),
            Fuzzy::ClosedForm { table: t } => format!("fsmc_closed_form{rt}({x}, {})", table(t)),
            Fuzzy::Centroid {
                input,
                consequents,
                lo,
                hi,
            } => format!(
                "fsmc_centroid{rt}({x}, {}, {}, {}, {})",
                table(input),
                table(consequents),
                self.prog.constant(lo).name,
                self.prog.constant(hi).name
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_are_exact() {
        let sp = Spelling::of(Precision::F64);
        assert_eq!(literal(0.5, sp), "0.5");
        assert_eq!(literal(-2.0, sp), "-2.0");
        assert_eq!(literal(0.0, sp), "0.0");
        assert_eq!(literal(-0.0, sp), "-0.0");
        assert_eq!(literal(0.1, sp), "0x1.999999999999ap-4");
        assert_eq!(literal(f64::MIN_POSITIVE / 4.0, sp), "0x0.4p-1022");
        assert_eq!(literal(1e300, sp), hex_float(1e300));
        assert_eq!(
            literal(0.1f32 as f64, Spelling::of(Precision::F32)),
            "0x1.99999ap-4f"
        );
        assert_eq!(snake_case("AerosondeFsmcThesis"), "aerosonde_fsmc_thesis");
    }

    #[test]
    fn values_named_as_c_keywords_or_parameters_are_renamed() {
        let mut p = crate::lower::lower(&crate::fixture::aerosonde_fsmc()).expect("lowers");
        let named: Vec<usize> = (0..p.insts.len())
            .filter(|&i| p.insts[i].name.is_some() && matches!(p.insts[i].op, Op::Bin(..)))
            .take(2)
            .collect();
        p.insts[named[0]].name = Some("int".into());
        p.insts[named[1]].name = Some("dt".into());
        let f = files(
            &p,
            &Header::new(&p, "specs/aerosonde_fsmc.fsmc"),
            "aerosonde_fsmc",
        );
        assert!(f.source.contains(" int_2 = "), "a keyword is renamed");
        assert!(f.source.contains(" dt_2 = "), "a parameter is renamed");
        assert!(f
            .header
            .contains("fsmc_command aerosonde_fsmc_step(AerosondeFsmc *c,"));
    }
}
