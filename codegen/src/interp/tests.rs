//! Random straight-line programs, rich in every operation of the IR and in
//! the shapes the compilation fuses (single-use chains, `&&` trees, sums of
//! `x - x`, stores of loaded values), run by the interpreter and by the
//! plain evaluator [`crate::ir::eval`] over stateful step sequences with
//! resets and bad inputs (the hold path): both must agree bit for bit, in
//! f64 and in f32.
use super::*;
use crate::closed_form::{self, Defuzz};
use crate::closed_form2::{self, Table2};
use crate::ir::eval::{Evaluator, Val};
use fsmc_dsl::model::{Conjunction, Defuzzifier, Interval, RuleBase, Term, Universe};

/// xorshift64*: deterministic, no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }
}

const SLOTS: u32 = 4;
/// The float slots; slot `SLOTS` is a boolean.
const FLAG: SlotId = SlotId(SLOTS);

/// Constants of every random program; 6 and 7 are the fuzzy universe.
const CONSTS: [f64; 8] = [0.0, 1.0, -2.5, 0.5, 3.0, 1e300, -1.0, 1.0];

/// The shapes each fused kind comes from, in prefix notation: `.` a
/// random leaf, `+ - * /` arithmetic, `c(x, hi)` = clamp(x, -1, hi),
/// `s(x, y)` = select(a comparison made here, x, y), `S(x, y)` =
/// select(an earlier boolean, x, y).
const SHAPES: [&str; 16] = [
    "+(*(.,.),*(.,.))",
    "-(*(.,.),*(.,.))",
    "+(+(*(.,.),*(.,.)),*(.,.))",
    "-(-(.,*(.,.)),*(.,.))",
    "-(*(.,-(.,.)),*(.,.))",
    "-(*(.,-(.,*(.,.))),*(.,.))",
    "-(.,*(.,c(*(.,.),.)))",
    "+(.,*(.,-(.,.)))",
    "+(.,*(+(.,.),.))",
    "*(-(.,*(.,.)),.)",
    "*(+(.,*(.,.)),.)",
    "*(-(*(.,.),.),.)",
    "/(+(.,*(.,.)),.)",
    "c(-(.,*(.,.)),.)",
    "-(S(.,.),.)",
    "s(*(.,.),-(.,.))",
];

/// A random program being built: its instructions, its float and boolean
/// registers, its tables and fuzzy calls.
struct Gen<'r> {
    rng: &'r mut Rng,
    insts: Vec<Inst>,
    floats: Vec<u32>,
    bools: Vec<u32>,
    loads: Vec<u32>,
    tables: Vec<Table>,
    calls: Vec<Fuzzy>,
    calls2: Vec<Fuzzy2>,
}

fn reg(r: u32) -> Operand {
    Operand::Reg(Reg(r))
}

impl Gen<'_> {
    /// Appends an instruction; its register.
    fn push(&mut self, op: Op, ty: Ty) -> u32 {
        self.insts.push(Inst {
            op,
            ty,
            name: None,
            block: 0,
            comment: None,
        });
        (self.insts.len() - 1) as u32
    }

    fn float(&mut self, op: Op) -> u32 {
        let r = self.push(op, Ty::Float);
        self.floats.push(r);
        r
    }

    fn boolean(&mut self, op: Op) -> u32 {
        let r = self.push(op, Ty::Bool);
        self.bools.push(r);
        r
    }

    fn any_float(&mut self) -> Operand {
        reg(self.floats[self.rng.below(self.floats.len())])
    }

    fn any_bool(&mut self) -> Operand {
        match self.bools.len() {
            0 => Operand::Bool(self.rng.chance(50)),
            n => reg(self.bools[self.rng.below(n)]),
        }
    }

    /// An operand: the latest value (a chain), another value, a constant
    /// or a literal.
    fn pick(&mut self) -> Operand {
        let pool = &self.floats;
        match self.rng.below(10) {
            0..=3 => reg(pool[pool.len() - 1]),
            4 | 5 => reg(pool[pool.len() - 2]),
            6 | 7 => reg(pool[self.rng.below(pool.len())]),
            8 => Operand::Const(ConstId(self.rng.below(6) as u32)),
            _ => Operand::Lit([0.0, 1.0, -1.0, 0.25][self.rng.below(4)]),
        }
    }

    /// Six state fields, dt, a reference field, and the loads.
    fn inputs_and_loads(&mut self) {
        for f in StateField::ALL.iter().take(6) {
            self.float(Op::Input(Input::State(*f)));
        }
        self.float(Op::Input(Input::Dt));
        self.float(Op::Input(Input::Reference(RefField::Roll)));
        for s in 0..SLOTS {
            let r = self.float(Op::Load(SlotId(s)));
            self.loads.push(r);
        }
        self.boolean(Op::Load(FLAG));
    }

    /// Arithmetic that mostly feeds the latest unused value forward.
    fn arithmetic(&mut self, n: usize) {
        for _ in 0..n {
            let (a, b, c) = (self.pick(), self.pick(), self.pick());
            let op = match self.rng.below(16) {
                0..=2 => Op::Bin(BinOp::Mul, a, b),
                3 if self.rng.chance(50) => Op::Bin(BinOp::Mul, b, Operand::Const(ConstId(3))),
                3 | 4 => Op::Bin(BinOp::Add, a, b),
                5 | 6 => Op::Bin(BinOp::Sub, a, b),
                7 => Op::Bin(BinOp::Div, a, b),
                8 => Op::Clamp(a, Operand::Lit(-1.0), Operand::Const(ConstId(4))),
                9 => Op::Un(UnOp::Neg, a),
                10 => Op::Bin(BinOp::Max, a, b),
                11 if !self.bools.is_empty() => Op::Select(self.any_bool(), a, b),
                12 => {
                    let cmp = [BinOp::Lt, BinOp::Le, BinOp::Ge, BinOp::Eq][self.rng.below(4)];
                    let r = self.boolean(Op::Bin(cmp, a, b));
                    Op::Select(reg(r), b, c)
                }
                13 => Op::Un(UnOp::Sqrt, a),
                _ => Op::Bin(BinOp::Mul, a, Operand::Const(ConstId(2))),
            };
            self.float(op);
        }
    }

    /// Every other operation: the transcendental ones, the boolean ones,
    /// `sin_cos` with and without its cos, the cached `exp` and each fuzzy
    /// kernel of one and two inputs (on inputs clamped to their universes,
    /// as lowering does).
    fn every_op(&mut self, n: usize) {
        for _ in 0..n {
            let (a, b) = (self.pick(), self.pick());
            match self.rng.below(12) {
                0 => {
                    let u = [
                        UnOp::Sin,
                        UnOp::Cos,
                        UnOp::Asin,
                        UnOp::Tanh,
                        UnOp::Exp,
                        UnOp::Sign,
                        UnOp::WrapPi,
                        UnOp::Abs,
                    ][self.rng.below(8)];
                    self.float(Op::Un(u, a));
                }
                1 => {
                    let op = [BinOp::Atan2, BinOp::Min, BinOp::Max][self.rng.below(3)];
                    self.float(Op::Bin(op, a, b));
                }
                2 => {
                    let s = self.float(Op::SinCos(a));
                    if self.rng.chance(70) {
                        self.float(Op::CosOf(Reg(s)));
                    }
                }
                3 => {
                    let (x, y) = (self.any_bool(), self.any_bool());
                    let op = [BinOp::And, BinOp::Or][self.rng.below(2)];
                    self.boolean(Op::Bin(op, x, y));
                }
                4 => {
                    let x = self.any_bool();
                    self.boolean(Op::Un(UnOp::Not, x));
                }
                5 => {
                    let keep = self.any_bool();
                    self.float(Op::CachedExp(keep, b, a));
                }
                6 => {
                    let (x, y) = (self.any_bool(), self.any_bool());
                    let c = self.any_bool();
                    self.boolean(Op::Select(c, x, y));
                }
                7 => {
                    let k = self.rng.below(self.calls.len());
                    let (lo, hi) = (Operand::Const(ConstId(6)), Operand::Const(ConstId(7)));
                    let x = self.float(Op::Clamp(a, lo, hi));
                    self.float(Op::Fuzzy(self.calls[k], reg(x)));
                }
                8 => {
                    let k = self.rng.below(self.calls2.len());
                    let (lo, hi) = (Operand::Const(ConstId(6)), Operand::Const(ConstId(7)));
                    let x = self.float(Op::Clamp(a, lo, hi));
                    let y = self.float(Op::Clamp(b, lo, hi));
                    self.float(Op::Fuzzy2(self.calls2[k], reg(x), reg(y)));
                }
                _ => self.arithmetic(1),
            }
        }
    }

    /// The expression `pattern[*at..]` over `leaves`; advances `at`.
    fn expression(&mut self, leaves: &[u32], pattern: &[u8], at: &mut usize) -> Operand {
        let op = pattern[*at];
        *at += 1;
        if op == b'.' {
            return reg(leaves[self.rng.below(leaves.len())]);
        }
        let mut args = Vec::new();
        while pattern[*at] != b')' {
            *at += 1; // '(' or ','
            args.push(self.expression(leaves, pattern, at));
        }
        *at += 1;
        let leaf = reg(leaves[self.rng.below(leaves.len())]);
        let op = match op {
            b'+' => Op::Bin(BinOp::Add, args[0], args[1]),
            b'-' => Op::Bin(BinOp::Sub, args[0], args[1]),
            b'*' => Op::Bin(BinOp::Mul, args[0], args[1]),
            b'/' => Op::Bin(BinOp::Div, args[0], args[1]),
            b'c' => Op::Clamp(args[0], Operand::Lit(-1.0), args[1]),
            b's' => {
                let c = self.push(Op::Bin(BinOp::Ge, leaf, Operand::Lit(0.5)), Ty::Bool);
                Op::Select(reg(c), args[0], args[1])
            }
            _ => {
                let c = self.push(Op::Bin(BinOp::Lt, leaf, Operand::Lit(0.5)), Ty::Bool);
                let k = self.push(Op::Bin(BinOp::And, reg(c), reg(c)), Ty::Bool);
                Op::Select(reg(k), args[0], args[1])
            }
        };
        reg(self.push(op, Ty::Float))
    }

    /// A random expression tree over `leaves` (each inner node used once,
    /// by its parent): the shapes the fused kinds come from.
    fn tree(&mut self, leaves: &[u32], depth: u32) -> Operand {
        if depth == 0 || self.rng.chance(25) {
            return match self.rng.below(6) {
                0 => Operand::Const(ConstId(self.rng.below(6) as u32)),
                _ => reg(leaves[self.rng.below(leaves.len())]),
            };
        }
        let x = self.tree(leaves, depth - 1);
        let y = self.tree(leaves, depth - 1);
        let op = match self.rng.below(10) {
            0..=2 => Op::Bin(BinOp::Mul, x, y),
            3 | 4 => Op::Bin(BinOp::Sub, x, y),
            5 | 6 => Op::Bin(BinOp::Add, x, y),
            7 => Op::Bin(BinOp::Div, x, y),
            8 => Op::Clamp(x, Operand::Lit(-1.0), y),
            _ => {
                let cmp = [BinOp::Lt, BinOp::Ge][self.rng.below(2)];
                let c = self.push(Op::Bin(cmp, x, Operand::Lit(0.5)), Ty::Bool);
                let z = self.tree(leaves, depth - 1);
                Op::Select(reg(c), y, z)
            }
        };
        reg(self.push(op, Ty::Float))
    }

    /// Fused shapes and expression trees over the values so far.
    fn shapes_and_trees(&mut self) {
        for _ in 0..4 {
            let pattern = SHAPES[self.rng.below(SHAPES.len())].as_bytes();
            let leaves = self.floats.clone();
            if let Operand::Reg(Reg(r)) = self.expression(&leaves, pattern, &mut 0) {
                self.floats.push(r);
            }
        }
        for _ in 0..12 {
            let depth = 1 + self.rng.below(4) as u32;
            let leaves = self.floats.clone();
            if let Operand::Reg(Reg(r)) = self.tree(&leaves, depth) {
                self.floats.push(r);
            }
        }
    }

    /// `&&` of bounds tests, finiteness tests, comparisons and the hold's
    /// finiteness sum `Σ (x - x) == 0`, in a random shape: the good test.
    fn good(&mut self) -> u32 {
        let mut tests: Vec<u32> = Vec::new();
        for _ in 0..(2 + self.rng.below(6)) {
            let x = self.any_float();
            let t = match self.rng.below(5) {
                0 => {
                    let m = self.push(Op::Un(UnOp::Abs, x), Ty::Float);
                    let bound = Operand::Const(ConstId([4, 5, 5][self.rng.below(3)]));
                    self.push(Op::Bin(BinOp::Le, reg(m), bound), Ty::Bool)
                }
                1 | 2 => self.push(Op::Un(UnOp::IsFinite, x), Ty::Bool),
                3 => self.push(Op::Bin(BinOp::Lt, Operand::Lit(-1e300), x), Ty::Bool),
                _ => self.push(Op::Bin(BinOp::Lt, Operand::Lit(0.0), x), Ty::Bool),
            };
            tests.push(t);
        }
        let mut terms: Vec<u32> = (0..(1 + self.rng.below(5)))
            .map(|_| {
                let x = self.any_float();
                self.push(Op::Bin(BinOp::Sub, x, x), Ty::Float)
            })
            .collect();
        while terms.len() > 1 {
            let x = terms.remove(self.rng.below(terms.len()));
            let y = terms.pop().expect("two");
            terms.push(self.push(Op::Bin(BinOp::Add, reg(x), reg(y)), Ty::Float));
        }
        let finite = Op::Bin(BinOp::Eq, reg(terms[0]), Operand::Lit(0.0));
        tests.push(self.push(finite, Ty::Bool));
        while tests.len() > 1 {
            let x = tests.remove(self.rng.below(tests.len()));
            let y = tests.pop().expect("two");
            tests.push(self.push(Op::Bin(BinOp::And, reg(x), reg(y)), Ty::Bool));
        }
        tests[0]
    }

    /// The hold (most of the time), stores (some of loaded values, which a
    /// store before may have overwritten already) and outputs.
    fn effects(&mut self, good: u32) {
        if self.rng.chance(80) {
            self.push(Op::HoldUnless(reg(good)), Ty::Unit);
        }
        for s in 0..SLOTS {
            let v = if self.rng.chance(40) {
                self.loads[self.rng.below(self.loads.len())]
            } else {
                self.floats[self.rng.below(self.floats.len())]
            };
            self.push(Op::Store(SlotId(s), reg(v)), Ty::Unit);
        }
        let flag = self.any_bool();
        self.push(Op::Store(FLAG, flag), Ty::Unit);
        let fields = [
            OutputField::Thrust,
            OutputField::DeltaA,
            OutputField::DeltaT,
            OutputField::Surface(fsmc_runtime::Channel::Pitch),
            OutputField::AttitudeReference(1),
        ];
        for f in fields {
            let v = self.any_float();
            self.push(Op::Output(f, v), Ty::Unit);
        }
        if self.rng.chance(50) {
            self.push(
                Op::Output(OutputField::Held, Operand::Bool(false)),
                Ty::Unit,
            );
        }
    }

    /// The tables of one call of each fuzzy kernel, on the universe [-1, 1].
    fn kernels(&mut self) {
        let input = vec![[-1.0, -1.0, 0.0], [-1.0, 0.0, 1.0], [0.0, 1.0, 1.0]];
        let skewed = vec![[-1.0, -1.0, 0.25], [-0.5, 0.0, 0.75], [-0.25, 1.0, 1.0]];
        let peaks = vec![-0.8, 0.1, 0.9];
        let consequents = vec![[-1.0, -0.7, -0.2], [-0.3, 0.0, 0.4], [0.2, 0.8, 1.0]];
        let closed = closed_form::build(
            &skewed,
            -1.0,
            1.0,
            Defuzz::CenterOfAverage { peaks: &peaks },
        )
        .expect("a closed form");
        let mut table = |data: TableData| {
            self.tables.push(Table {
                name: format!("T{}", self.tables.len()),
                doc: String::new(),
                data,
            });
            TableId(self.tables.len() as u32 - 1)
        };
        let knots = table(TableData::Numbers(vec![-1.0, 0.0, 1.0]));
        let values = table(TableData::Numbers(peaks.clone()));
        let slopes = table(TableData::Numbers(vec![0.9, 0.8]));
        let input = table(TableData::Triangles(input));
        let skewed = table(TableData::Triangles(skewed));
        let peaks = table(TableData::Numbers(peaks));
        let consequents = table(TableData::Triangles(consequents));
        let closed = table(TableData::Numbers(closed));
        let calls2: Vec<Fuzzy2> = two_input_tables()
            .into_iter()
            .map(|t| match t {
                Table2::Bilinear(t) => Fuzzy2::Bilinear {
                    table: table(TableData::Numbers(t)),
                },
                Table2::RuleCells(t) => Fuzzy2::RuleCells {
                    table: table(TableData::Numbers(t)),
                },
            })
            .collect();
        self.calls2 = calls2;
        self.calls = vec![
            Fuzzy::Table {
                knots,
                values,
                slopes,
            },
            Fuzzy::CenterOfAverage {
                input: skewed,
                peaks,
            },
            Fuzzy::ClosedForm { table: closed },
            Fuzzy::Centroid {
                input,
                consequents,
                lo: ConstId(6),
                hi: ConstId(7),
            },
        ];
    }
}

/// The tables of two-input rule bases on [-1, 1]² (`crate::closed_form2`):
/// product and centre of average over complementary partitions (bilinear),
/// min and centroid, and product and centroid over overlapping skewed
/// terms (rule cells).
fn two_input_tables() -> Vec<Table2> {
    let universe = |name: &str, terms: &[[f64; 3]]| Universe {
        name: name.into(),
        range: Interval {
            min: -1.0,
            max: 1.0,
        },
        terms: terms
            .iter()
            .enumerate()
            .map(|(i, &[a, b, c])| Term {
                name: format!("T{i}"),
                a,
                b,
                c,
            })
            .collect(),
    };
    let even = [[-1.5, -1.0, 0.0], [-1.0, 0.0, 1.0], [0.0, 1.0, 1.5]];
    let skewed = [[-1.5, -1.0, 0.25], [-0.5, 0.1, 0.75], [-0.25, 1.0, 1.5]];
    let outputs = [
        [-1.5, -1.0, -0.2],
        [-0.6, -0.3, 0.1],
        [-0.3, 0.0, 0.4],
        [0.1, 0.5, 0.8],
        [0.2, 1.0, 1.5],
    ];
    // Rows: s, columns: ṡ, monotone in each.
    let rules = vec![0, 0, 2, 1, 2, 3, 2, 4, 4];
    let rule_base = |s: &[[f64; 3]], and, defuzzifier| RuleBase {
        name: "pd".into(),
        input: universe("s", s),
        rate: Some(universe("ds", s)),
        output: universe("u", &outputs),
        rules: rules.clone(),
        and,
        defuzzifier,
    };
    let tables: Vec<Table2> = [
        rule_base(&even, Conjunction::Product, Defuzzifier::CenterOfAverage),
        rule_base(&even, Conjunction::Min, Defuzzifier::Centroid),
        rule_base(&skewed, Conjunction::Product, Defuzzifier::Centroid),
        // Output terms a complementary partition: the closed-form centroid.
        RuleBase {
            output: universe("u", &even),
            rules: vec![0, 0, 1, 0, 1, 2, 1, 2, 2],
            ..rule_base(&skewed, Conjunction::Min, Defuzzifier::Centroid)
        },
    ]
    .iter()
    .map(|rb| closed_form2::build(rb).expect("a compiled form"))
    .collect();
    assert!(matches!(tables[0], Table2::Bilinear(_)));
    assert!(matches!(&tables[1], Table2::RuleCells(t) if t[1] == 1.0));
    assert!(matches!(
        &tables[3],
        Table2::RuleCells(t) if t[1] == fsmc_runtime::fuzzy::RULE_CELLS_PARTITION_CENTROID
    ));
    tables
}

/// A random program over `base`'s name and source.
fn random_program(rng: &mut Rng, base: &Program) -> Program {
    let mut g = Gen {
        rng,
        insts: Vec::new(),
        floats: Vec::new(),
        bools: Vec::new(),
        loads: Vec::new(),
        tables: Vec::new(),
        calls: Vec::new(),
        calls2: Vec::new(),
    };
    g.kernels();
    g.inputs_and_loads();
    g.arithmetic(40);
    g.every_op(30);
    g.shapes_and_trees();
    let good = g.good();
    g.effects(good);
    let mut memory: Vec<Slot> = (0..SLOTS)
        .map(|s| Slot {
            name: format!("s{s}"),
            init: Value::Float(s as f64 - 1.5),
            doc: String::new(),
        })
        .collect();
    memory.push(Slot {
        name: "flag".into(),
        init: Value::Bool(true),
        doc: String::new(),
    });
    Program {
        consts: CONSTS
            .iter()
            .enumerate()
            .map(|(i, &value)| Const {
                name: format!("C{i}"),
                value,
                doc: String::new(),
            })
            .collect(),
        tables: g.tables,
        memory,
        held: vec![
            (OutputField::Thrust, SlotId(0)),
            (OutputField::DeltaE, SlotId(2)),
        ],
        insts: g.insts,
        ..base.clone()
    }
}

/// Equal bits, or both NaN: which NaN an operation on two NaNs returns
/// is the compiler's choice in generated code too.
fn same(x: f64, y: f64) -> bool {
    x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan())
}

fn fields(c: &Command) -> [f64; OUTPUTS] {
    let mut f = [0.0; OUTPUTS];
    f[..5].copy_from_slice(&[c.thrust, c.delta_a, c.delta_e, c.delta_r, c.delta_t]);
    f[5..11].copy_from_slice(&c.surfaces);
    f[11..14].copy_from_slice(&c.attitude_reference);
    f[14] = if c.held { 1.0 } else { 0.0 };
    f
}

/// The evaluator's memory as the interpreter's value file holds it.
fn as_numbers(memory: &[Val<f64>]) -> Vec<f64> {
    memory
        .iter()
        .map(|v| match *v {
            Val::Float(x) => x,
            Val::Bool(b) => f64::from(u8::from(b)),
            Val::Unit => panic!("a slot holds a value"),
        })
        .collect()
}

#[test]
fn random_programs_match_the_ir() {
    let base = lower(&crate::fixture::aerosonde_fsmc()).expect("lowers");
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let specials = [f64::NAN, f64::INFINITY, -0.0, 1e-310, 2e300];
    for _ in 0..500 {
        let p = random_program(&mut rng, &base);
        let mut interp = Interpreted::from_program(p.clone());
        let mut eval = Evaluator::<f64>::new(p.clone());
        for step in 0..20 {
            if rng.chance(5) {
                interp.reset();
                Controller::reset(&mut eval);
            }
            let mut value = || {
                if rng.chance(10) {
                    specials[rng.below(specials.len())]
                } else {
                    (rng.below(2001) as f64 - 1000.0) / 250.0
                }
            };
            let x = State {
                pn: value(),
                pe: value(),
                pd: value(),
                u: value(),
                v: value(),
                w: value(),
                ..State::default()
            };
            let r = Reference {
                roll: value(),
                ..Reference::default()
            };
            let dt = value();
            let want = fields(&eval.step(&x, &r, dt));
            let got = fields(&interp.run(&x, &r, dt));
            let memory = as_numbers(eval.memory());
            let agree = want.iter().zip(&got).all(|(&w, &g)| same(w, g))
                && memory
                    .iter()
                    .zip(interp.memory())
                    .all(|(&w, &g)| same(w, g));
            assert!(agree, "step {step}: {want:?} != {got:?}\n{p}");
        }
    }
}

/// Every operation of the IR appears in the random programs.
#[test]
fn random_programs_use_every_op() {
    let base = lower(&crate::fixture::aerosonde_fsmc()).expect("lowers");
    let mut rng = Rng(7);
    let mut seen: Vec<String> = Vec::new();
    for _ in 0..50 {
        for inst in random_program(&mut rng, &base).insts {
            let kind = match inst.op {
                Op::Un(u, _) => format!("{u:?}"),
                Op::Bin(b, ..) => format!("{b:?}"),
                Op::Fuzzy(f, _) => format!("{f:?}").split(' ').next().unwrap_or("").into(),
                Op::Fuzzy2(f, ..) => format!("{f:?}").split(' ').next().unwrap_or("").into(),
                other => format!("{other:?}").split('(').next().unwrap_or("").into(),
            };
            if !seen.contains(&kind) {
                seen.push(kind);
            }
        }
    }
    // 12 unary, 13 binary, 4 one-input and 2 two-input kernels, 10 other
    // kinds of op.
    assert_eq!(seen.len(), 12 + 13 + 4 + 2 + 10, "{seen:?}");
    for kernel in ["Bilinear", "RuleCells"] {
        assert!(seen.iter().any(|k| k == kernel), "{kernel}: {seen:?}");
    }
}

/// The same random programs in f32: the f32 interpreter (fed through
/// `Widened`, as the simulator flies it) against the f32 evaluator, bit for
/// bit, command and memory; and every number an f32 step returns is an f32.
#[test]
fn random_programs_evaluate_in_f32() {
    let base = lower(&crate::fixture::aerosonde_fsmc()).expect("lowers");
    let mut rng = Rng(0x5eed);
    let specials = [f64::NAN, f64::INFINITY, -0.0, 1e-40, 2e300];
    for _ in 0..200 {
        let mut p = random_program(&mut rng, &base);
        p.precision = Precision::F32;
        let mut interp = fsmc_runtime::Widened(Interpreted::<f32>::compile(p.clone()));
        let mut eval = Evaluator::<f32>::new(p.clone());
        for step in 0..10 {
            if rng.chance(5) {
                interp.reset();
                Controller::reset(&mut eval);
            }
            let mut value = || {
                if rng.chance(10) {
                    specials[rng.below(specials.len())]
                } else {
                    (rng.below(2001) as f64 - 1000.0) / 250.0
                }
            };
            let x = State {
                pn: value(),
                pe: value(),
                pd: value(),
                u: value(),
                v: value(),
                w: value(),
                ..State::default()
            };
            let r = Reference {
                roll: value(),
                ..Reference::default()
            };
            let dt = value();
            let want = fields(&eval.step(&x, &r, dt));
            let got = fields(&interp.step(&x, &r, dt));
            for v in want {
                assert!(v.is_nan() || v as f32 as f64 == v, "{v} is not an f32");
            }
            let memory: Vec<f64> = eval
                .memory()
                .iter()
                .map(|v| match *v {
                    Val::Float(x) => f64::from(x),
                    Val::Bool(b) => f64::from(u8::from(b)),
                    Val::Unit => panic!("a slot holds a value"),
                })
                .collect();
            let agree = want.iter().zip(&got).all(|(&w, &g)| same(w, g))
                && memory
                    .iter()
                    .zip(interp.0.memory())
                    .all(|(&w, &g)| same(w, f64::from(g)));
            assert!(agree, "f32 step {step}: {want:?} != {got:?}\n{p}");
        }
    }
}
