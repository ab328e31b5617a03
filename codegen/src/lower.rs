//! Lowering: the control law of `docs/model.md` §3, written once, from a checked
//! [`Model`] to a straight-line [`Program`].
//!
//! Design choices (documented here because both backends inherit them):
//! * Every plant-derived coefficient is folded at lowering time into a named
//!   constant (exact f64); terms whose coefficient is exactly 0 are dropped.
//! * `Va` is clamped into the airspeed envelope before anything uses it
//!   (§3.0), also for the throttle law.
//! * Reference filters (§3.5) are critically damped, `ẍ = ω²(u − x) − 2ω ẋ`,
//!   advanced over `dt` by the *exact* solution with the newest raw reference
//!   held over the step: `x₁ = u + (e₀ + k dt) E`, `ẋ₁ = (ẋ₀ − ω k dt) E` with
//!   `e₀ = x₀ − u`, `k = ẋ₀ + ω e₀`, `E = exp(−ω dt)`. Stable and exact for
//!   any `dt > 0`; one `exp` per step shared by the three filters.
//! * Input validation: every state and reference field and `dt` must satisfy
//!   `|v| ≤ bound` (false for NaN/±∞), `dt > 0`, with the bounds of
//!   [`InputBounds`]. If that fails, or any raw command or surface value is
//!   non-finite, the step returns the last good command with `held = true`
//!   and leaves all memory untouched. Before the first good step the "last
//!   good command" is: thrust `clamp(0, thrust limits)`, surfaces
//!   `clamp(0, limits)`, throttle 0 (motor off), surfaces and attitude
//!   reference 0.
//! * ψ_d is made continuous as `ψ_prev + wrap_pi(ψ_raw − ψ_prev)` (no
//!   float→int conversion); before the first good step ψ_prev is the
//!   measured ψ.
use std::collections::HashSet;
use std::fmt;

use fsmc_dsl::model::{
    Allocation, Defuzzifier, Model, ReferenceDerivatives, RollReference, RuleBase, Surface,
    SwitchingLaw,
};
use fsmc_runtime::Channel;

use crate::ir::*;

/// Bounds beyond which an input is "absurd" and the step holds its command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputBounds {
    /// State and reference positions [m].
    pub position: f64,
    /// Velocities [m/s], reference accelerations [m/s²], airspeed [m/s].
    pub velocity: f64,
    /// φ, θ, ψ, α, β and the roll reference [rad] (ψ may wind up).
    pub angle: f64,
    /// Body rates [rad/s].
    pub rate: f64,
    /// Largest step [s].
    pub dt: f64,
}

/// The bounds every lowered controller uses.
pub const INPUT_BOUNDS: InputBounds = InputBounds {
    position: 1.0e7,
    velocity: 1.0e4,
    angle: 1.0e6,
    rate: 1.0e4,
    dt: 1.0e3,
};

/// Why a model cannot be lowered (the checker should have caught these).
#[derive(Clone, Debug, PartialEq)]
pub struct LowerError(pub String);

impl fmt::Display for LowerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot lower the model: {}", self.0)
    }
}

impl std::error::Error for LowerError {}

/// Lowers a checked model to its control-law program.
pub fn lower(model: &Model) -> Result<Program, LowerError> {
    let mut lw = Lw::new(model);
    lw.control_law()?;
    let mut prog = lw.finish();
    prune(&mut prog);
    // A valid spec can still fold to an overflow (e.g. `Jx 1e300` makes Γ
    // infinite, `omega 1e300` makes ω² infinite): such a controller could only
    // ever hold its command, so refuse it here, with the constant's name.
    if let Some(c) = prog.consts.iter().find(|c| !c.value.is_finite()) {
        return Err(LowerError(format!(
            "constant {} = {} is not finite: the spec's numbers overflow ({})",
            c.name, c.value, c.doc
        )));
    }
    let finite = |t: &Table| match &t.data {
        TableData::Numbers(v) => v.iter().all(|x| x.is_finite()),
        TableData::Triangles(v) => v.iter().flatten().all(|x| x.is_finite()),
    };
    if let Some(t) = prog.tables.iter().find(|t| !finite(t)) {
        return Err(LowerError(format!(
            "table {} has a non-finite entry: the spec's numbers overflow",
            t.name
        )));
    }
    Ok(prog)
}

/// Instruction builder with name bookkeeping.
struct Lw<'m> {
    m: &'m Model,
    prog: Program,
    names: HashSet<String>,
    pending_comment: Option<String>,
}

type V = Operand;

const ZERO: V = Operand::Lit(0.0);
const ONE: V = Operand::Lit(1.0);

impl<'m> Lw<'m> {
    fn new(m: &'m Model) -> Self {
        let names = ["x", "r", "dt", "math", "fuzzy", "self", "ok"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        Lw {
            m,
            prog: Program {
                name: m.name.clone(),
                source: m.source.clone(),
                consts: Vec::new(),
                tables: Vec::new(),
                memory: Vec::new(),
                insts: Vec::new(),
            },
            names,
            pending_comment: None,
        }
    }

    fn finish(self) -> Program {
        self.prog
    }

    // ---- constants, tables, memory -------------------------------------

    /// A named constant (deduplicated by name; the first value wins).
    fn k(&mut self, name: &str, value: f64, doc: &str) -> V {
        if let Some(i) = self.prog.consts.iter().position(|c| c.name == name) {
            return Operand::Const(ConstId(i as u32));
        }
        self.prog.consts.push(Const {
            name: name.to_string(),
            value,
            doc: doc.to_string(),
        });
        Operand::Const(ConstId(self.prog.consts.len() as u32 - 1))
    }

    fn const_id(&mut self, name: &str, value: f64, doc: &str) -> ConstId {
        match self.k(name, value, doc) {
            Operand::Const(id) => id,
            _ => unreachable!("k always returns a constant"),
        }
    }

    fn table(&mut self, name: &str, doc: &str, data: TableData) -> TableId {
        if let Some(i) = self.prog.tables.iter().position(|t| t.name == name) {
            return TableId(i as u32);
        }
        self.prog.tables.push(Table {
            name: name.to_string(),
            doc: doc.to_string(),
            data,
        });
        TableId(self.prog.tables.len() as u32 - 1)
    }

    fn slot(&mut self, name: &str, ty: Ty, init: f64, doc: &str) -> SlotId {
        self.prog.memory.push(Slot {
            name: name.to_string(),
            ty,
            init,
            doc: doc.to_string(),
        });
        SlotId(self.prog.memory.len() as u32 - 1)
    }

    // ---- instructions -----------------------------------------------------

    fn comment(&mut self, text: &str) {
        self.pending_comment = Some(text.to_string());
    }

    fn push(&mut self, op: Op, ty: Ty) -> V {
        let comment = self.pending_comment.take();
        self.prog.insts.push(Inst {
            op,
            ty,
            name: None,
            comment,
        });
        Operand::Reg(Reg(self.prog.insts.len() as u32 - 1))
    }

    /// Gives `v` a domain name (unique: `_2`, `_3` appended when taken).
    fn name(&mut self, v: V, name: &str) -> V {
        if let Operand::Reg(Reg(i)) = v {
            let inst = &self.prog.insts[i as usize];
            if inst.name.is_none() && !matches!(inst.op, Op::Input(_)) {
                let mut n = name.to_string();
                let mut k = 2;
                while self.names.contains(&n) {
                    n = format!("{name}_{k}");
                    k += 1;
                }
                self.names.insert(n.clone());
                self.prog.insts[i as usize].name = Some(n);
            }
        }
        v
    }

    fn input(&mut self, i: Input) -> V {
        // Reuse an earlier read of the same field.
        if let Some(pos) = self
            .prog
            .insts
            .iter()
            .position(|inst| inst.op == Op::Input(i))
        {
            return Operand::Reg(Reg(pos as u32));
        }
        self.push(Op::Input(i), Ty::F64)
    }
    fn st(&mut self, f: StateField) -> V {
        self.input(Input::State(f))
    }
    fn load(&mut self, s: SlotId) -> V {
        let ty = self.prog.memory[s.0 as usize].ty;
        let v = self.push(Op::Load(s), ty);
        let n = format!("prev_{}", self.prog.memory[s.0 as usize].name);
        let n = n.replace("prev_prev_", "prev_");
        self.name(v, &n)
    }
    fn store(&mut self, s: SlotId, v: V) {
        self.push(Op::Store(s, v), Ty::Unit);
    }
    fn output(&mut self, f: OutputField, v: V) {
        self.push(Op::Output(f, v), Ty::Unit);
    }

    fn un(&mut self, op: UnOp, a: V) -> V {
        let ty = match op {
            UnOp::IsFinite | UnOp::Not => Ty::Bool,
            _ => Ty::F64,
        };
        self.push(Op::Un(op, a), ty)
    }
    fn bin(&mut self, op: BinOp, a: V, b: V) -> V {
        let ty = match op {
            BinOp::Lt | BinOp::Le | BinOp::Ge | BinOp::And | BinOp::Or => Ty::Bool,
            _ => Ty::F64,
        };
        self.push(Op::Bin(op, a, b), ty)
    }
    fn add(&mut self, a: V, b: V) -> V {
        self.bin(BinOp::Add, a, b)
    }
    fn sub(&mut self, a: V, b: V) -> V {
        self.bin(BinOp::Sub, a, b)
    }
    fn mul(&mut self, a: V, b: V) -> V {
        self.bin(BinOp::Mul, a, b)
    }
    fn div(&mut self, a: V, b: V) -> V {
        self.bin(BinOp::Div, a, b)
    }
    fn neg(&mut self, a: V) -> V {
        self.un(UnOp::Neg, a)
    }
    fn sqrt(&mut self, a: V) -> V {
        self.un(UnOp::Sqrt, a)
    }
    /// (sin a, cos a) through one `sin_cos` call, named `s_<n>` / `c_<n>`.
    fn sincos(&mut self, a: V, n: &str) -> (V, V) {
        let s = self.push(Op::SinCos(a), Ty::F64);
        let s = self.name(s, &format!("s_{n}"));
        let Operand::Reg(r) = s else {
            unreachable!("push returns a register")
        };
        let c = self.push(Op::CosOf(r), Ty::F64);
        let c = self.name(c, &format!("c_{n}"));
        (s, c)
    }

    fn atan2(&mut self, y: V, x: V) -> V {
        self.bin(BinOp::Atan2, y, x)
    }
    fn clamp(&mut self, x: V, lo: V, hi: V) -> V {
        self.push(Op::Clamp(x, lo, hi), Ty::F64)
    }
    fn select(&mut self, c: V, a: V, b: V) -> V {
        let ty = self.ty(a);
        self.push(Op::Select(c, a, b), ty)
    }
    fn and(&mut self, a: V, b: V) -> V {
        self.bin(BinOp::And, a, b)
    }
    fn ty(&self, v: V) -> Ty {
        match v {
            Operand::Reg(Reg(i)) => self.prog.insts[i as usize].ty,
            _ => Ty::F64,
        }
    }

    /// `c0 + Σ coef_i · x_i`, left to right; a term whose coefficient is
    /// `None` (an exactly-zero plant constant, see [`Lw::knz`]) or whose value
    /// is the literal 0 is dropped.
    fn lin(&mut self, c0: Option<V>, terms: &[(Option<V>, V)]) -> V {
        let mut acc = c0;
        for &(coef, x) in terms {
            let Some(c) = coef else { continue };
            if x == ZERO {
                continue;
            }
            let t = self.mul(c, x);
            acc = Some(match acc {
                Some(a) => self.add(a, t),
                None => t,
            });
        }
        acc.unwrap_or(ZERO)
    }

    /// `Σ x_i`, left to right, dropping literal zeros.
    fn sum(&mut self, terms: &[V]) -> V {
        let mut acc: Option<V> = None;
        for &x in terms {
            if x == ZERO {
                continue;
            }
            acc = Some(match acc {
                Some(a) => self.add(a, x),
                None => x,
            });
        }
        acc.unwrap_or(ZERO)
    }

    /// `c · x`, or 0 when the coefficient is `None` (exactly zero).
    fn kmul(&mut self, c: Option<V>, x: V) -> V {
        match c {
            Some(c) if x != ZERO => self.mul(c, x),
            _ => ZERO,
        }
    }

    /// `a − b`, dropping literal zeros (`−b` when `a` is 0).
    fn sub_opt(&mut self, a: V, b: V) -> V {
        match (a == ZERO, b == ZERO) {
            (_, true) => a,
            (true, false) => self.neg(b),
            (false, false) => self.sub(a, b),
        }
    }

    /// A plant constant that may be zero: `None` when it is exactly 0.
    fn knz(&mut self, name: &str, value: f64, doc: &str) -> Option<V> {
        if value == 0.0 {
            None
        } else {
            Some(self.k(name, value, doc))
        }
    }

    // ---- the control law ----------------------------------------------------

    fn control_law(&mut self) -> Result<(), LowerError> {
        let m = self.m;
        let p = &m.plant;
        let opts = m.options;
        if opts.allocation == Allocation::Thesis
            && opts.roll_reference == RollReference::CoordinatedTurn
        {
            return Err(LowerError(
                "roll_reference coordinated_turn needs allocation lift".into(),
            ));
        }
        for s in &m.surfaces {
            if let SwitchingLaw::Fuzzy { rule_base, .. } = &s.law {
                validate_rule_base(rule_base)?;
            }
        }

        // -- memory ----------------------------------------------------------
        let lim = m.limits;
        let t0 = fsmc_runtime::math::clamp(0.0, lim.thrust.min, lim.thrust.max);
        let a0 = fsmc_runtime::math::clamp(0.0, lim.aileron.min, lim.aileron.max);
        let e0 = fsmc_runtime::math::clamp(0.0, lim.elevator.min, lim.elevator.max);
        let r0 = fsmc_runtime::math::clamp(0.0, lim.rudder.min, lim.rudder.max);
        let sl_started = self.slot("started", Ty::Bool, 0.0, "True after the first good step.");
        let sl_thrust = self.slot("thrust", Ty::F64, t0, "Last good thrust U1 [N].");
        let sl_da = self.slot("delta_a", Ty::F64, a0, "Last good aileron δa [rad].");
        let sl_de = self.slot("delta_e", Ty::F64, e0, "Last good elevator δe [rad].");
        let sl_dr = self.slot("delta_r", Ty::F64, r0, "Last good rudder δr [rad].");
        let sl_dt = self.slot("delta_t", Ty::F64, 0.0, "Last good throttle δt.");
        let mut sl_s = Vec::new();
        for c in Channel::ALL {
            let n = format!("s_{}", c.name());
            sl_s.push(self.slot(
                &n,
                Ty::F64,
                0.0,
                "Last good sliding-surface value (logging).",
            ));
        }
        let sl_att: Vec<SlotId> = ["phi_d", "theta_d", "psi_d"]
            .iter()
            .map(|n| {
                self.slot(
                    n,
                    Ty::F64,
                    0.0,
                    "Last good attitude reference tracked by the inner loop [rad].",
                )
            })
            .collect();
        let sl_psi_raw = self.slot(
            "psi_d_raw",
            Ty::F64,
            0.0,
            "Last unfiltered, unwrapped heading reference ψ_d [rad] (docs/model.md §3.3).",
        );
        let lift = opts.allocation == Allocation::Lift;
        let sl_w: Vec<SlotId> = if lift {
            [
                ("lift_dir_n", 0.0),
                ("lift_dir_e", 0.0),
                ("lift_dir_d", -1.0),
            ]
            .iter()
            .map(|(n, init)| {
                self.slot(
                    n,
                    Ty::F64,
                    *init,
                    "Last lift direction ŵ, NED (docs/model.md §3.4); starts straight up.",
                )
            })
            .collect()
        } else {
            Vec::new()
        };
        let omega = match opts.reference_derivatives {
            ReferenceDerivatives::Filter { omega } => Some(omega),
            ReferenceDerivatives::Zero => None,
        };
        let sl_filt: Vec<(SlotId, SlotId)> = if omega.is_some() {
            ["phi", "theta", "psi"]
                .iter()
                .map(|a| {
                    let x = self.slot(
                        &format!("filter_{a}"),
                        Ty::F64,
                        0.0,
                        "Reference filter state: angle [rad] (docs/model.md §3.5).",
                    );
                    let v = self.slot(
                        &format!("filter_{a}_rate"),
                        Ty::F64,
                        0.0,
                        "Reference filter state: rate [rad/s].",
                    );
                    (x, v)
                })
                .collect()
        } else {
            Vec::new()
        };

        // -- constants used everywhere --------------------------------------
        let mass = self.k("MASS", p.mass, "Mass m [kg].");
        let weight = self.k("WEIGHT", p.mass * p.gravity, "Weight m g [N].");
        let va_min = self.k(
            "VA_MIN",
            p.envelope.airspeed.min,
            "Airspeed envelope, lower end [m/s] (docs/model.md §3.0).",
        );
        let va_max = self.k(
            "VA_MAX",
            p.envelope.airspeed.max,
            "Airspeed envelope, upper end [m/s].",
        );

        // -- input validation -----------------------------------------------
        self.comment("Input validation: every input finite and not absurd, dt > 0 (else hold the last good command)");
        let b = INPUT_BOUNDS;
        let kb_pos = self.k(
            "POSITION_BOUND",
            b.position,
            "Largest plausible position [m].",
        );
        let kb_vel = self.k(
            "VELOCITY_BOUND",
            b.velocity,
            "Largest plausible speed [m/s] or acceleration [m/s²].",
        );
        let kb_ang = self.k(
            "ANGLE_BOUND",
            b.angle,
            "Largest plausible angle [rad] (ψ may wind up).",
        );
        let kb_rate = self.k("RATE_BOUND", b.rate, "Largest plausible body rate [rad/s].");
        let kb_dt = self.k("DT_BOUND", b.dt, "Largest plausible step [s].");
        let mut checks: Vec<(Input, V)> = Vec::new();
        use StateField as S;
        for f in StateField::ALL {
            let bound = match f {
                S::Pn | S::Pe | S::Pd => kb_pos,
                S::U | S::V | S::W | S::Va => kb_vel,
                S::Phi | S::Theta | S::Psi | S::Alpha | S::Beta => kb_ang,
                S::P | S::Q | S::R => kb_rate,
            };
            checks.push((Input::State(f), bound));
        }
        for i in 0..3u8 {
            checks.push((Input::Reference(RefField::Position(i)), kb_pos));
            checks.push((Input::Reference(RefField::Velocity(i)), kb_vel));
            checks.push((Input::Reference(RefField::Acceleration(i)), kb_vel));
        }
        checks.push((Input::Reference(RefField::Roll), kb_ang));
        checks.push((Input::Dt, kb_dt));
        let mut ok: Option<V> = None;
        for (inp, bound) in checks {
            let x = self.input(inp);
            let ax = self.un(UnOp::Abs, x);
            let c = self.bin(BinOp::Le, ax, bound);
            ok = Some(match ok {
                Some(o) => self.and(o, c),
                None => c,
            });
        }
        let dt = self.input(Input::Dt);
        let dt_pos = self.bin(BinOp::Lt, ZERO, dt);
        let ok_in = self.and(ok.unwrap_or(ONE), dt_pos);
        let ok_in = self.name(ok_in, "input_ok");

        // -- memory reads ---------------------------------------------------
        self.comment("Controller memory at the start of the step");
        let started = self.load(sl_started);
        let prev_thrust = self.load(sl_thrust);
        let prev_da = self.load(sl_da);
        let prev_de = self.load(sl_de);
        let prev_dr = self.load(sl_dr);
        let prev_dt = self.load(sl_dt);
        let prev_s: Vec<V> = sl_s.iter().map(|&s| self.load(s)).collect();
        let prev_att: Vec<V> = sl_att.iter().map(|&s| self.load(s)).collect();
        let prev_psi_raw = self.load(sl_psi_raw);
        let prev_w: Vec<V> = sl_w.iter().map(|&s| self.load(s)).collect();
        let prev_filt: Vec<(V, V)> = sl_filt
            .iter()
            .map(|&(a, b)| (self.load(a), self.load(b)))
            .collect();

        // -- air data and attitude --------------------------------------------
        self.comment(
            "Airspeed clamped into the envelope before any gain uses it (docs/model.md §3.0)",
        );
        let va_in = self.st(S::Va);
        let va = self.clamp(va_in, va_min, va_max);
        let va = self.name(va, "va");
        let va2 = self.mul(va, va);
        let va2 = self.name(va2, "va2");
        // Divisions are the slowest scalar op: divide once, multiply after.
        let inv_va = self.div(ONE, va);
        let inv_va = self.name(inv_va, "inv_va");
        let inv_va2 = self.mul(inv_va, inv_va);
        let inv_va2 = self.name(inv_va2, "inv_va2");

        self.comment("Attitude trigonometry and the body→NED rotation R (docs/model.md §1)");
        let phi = self.st(S::Phi);
        let theta = self.st(S::Theta);
        let psi = self.st(S::Psi);
        let (sphi, cphi) = self.sincos(phi, "phi");
        let (sth, cth) = self.sincos(theta, "theta");
        let (spsi, cpsi) = self.sincos(psi, "psi");
        let r11 = self.mul(cth, cpsi);
        let r11 = self.name(r11, "r11");
        let t = self.mul(sphi, sth);
        let t = self.name(t, "s_phi_s_theta");
        let t2 = self.mul(cphi, sth);
        let t2 = self.name(t2, "c_phi_s_theta");
        let a = self.mul(t, cpsi);
        let bb = self.mul(cphi, spsi);
        let r12 = self.sub(a, bb);
        let r12 = self.name(r12, "r12");
        let a = self.mul(t2, cpsi);
        let bb = self.mul(sphi, spsi);
        let r13 = self.add(a, bb);
        let r13 = self.name(r13, "r13");
        let r21 = self.mul(cth, spsi);
        let r21 = self.name(r21, "r21");
        let a = self.mul(t, spsi);
        let bb = self.mul(cphi, cpsi);
        let r22 = self.add(a, bb);
        let r22 = self.name(r22, "r22");
        let a = self.mul(t2, spsi);
        let bb = self.mul(sphi, cpsi);
        let r23 = self.sub(a, bb);
        let r23 = self.name(r23, "r23");
        let r31 = self.neg(sth);
        let r31 = self.name(r31, "r31");
        let r32 = self.mul(sphi, cth);
        let r32 = self.name(r32, "r32");
        let r33 = self.mul(cphi, cth);
        let r33 = self.name(r33, "r33");
        let rot = [[r11, r12, r13], [r21, r22, r23], [r31, r32, r33]];
        let (u, v, w) = (self.st(S::U), self.st(S::V), self.st(S::W));
        let mut vel = [ZERO; 3];
        for (i, name) in ["v_n", "v_e", "v_d"].iter().enumerate() {
            let x = self.lin(
                None,
                &[
                    (Some(rot[i][0]), u),
                    (Some(rot[i][1]), v),
                    (Some(rot[i][2]), w),
                ],
            );
            vel[i] = self.name(x, name);
        }

        // -- outer loop: position surfaces (§3.1, §3.2) ------------------------
        let pos_fields = [S::Pn, S::Pe, S::Pd];
        let chans = [Channel::X, Channel::Y, Channel::Z];
        let mut s_pos = [ZERO; 3];
        let mut edot_pos = [ZERO; 3];
        for i in 0..3 {
            let c = chans[i];
            let n = c.name();
            self.comment(&format!(
                "{} position surface s = ė + c e (NED), docs/model.md §3.1",
                axis_word(c)
            ));
            let pi = self.st(pos_fields[i]);
            let pdi = self.input(Input::Reference(RefField::Position(i as u8)));
            let e = self.sub(pi, pdi);
            let e = self.name(e, &format!("e_{n}"));
            let vdi = self.input(Input::Reference(RefField::Velocity(i as u8)));
            let ed = self.sub(vel[i], vdi);
            let ed = self.name(ed, &format!("e_{n}_dot"));
            let slope = self.k(
                &format!("SLOPE_{}", n.to_uppercase()),
                m.surface(c).slope,
                "Surface slope c [1/s].",
            );
            let ce = self.mul(slope, e);
            let s = self.add(ed, ce);
            s_pos[i] = self.name(s, &format!("s_{n}"));
            edot_pos[i] = ed;
        }

        // d̂ for the outer loop: aerodynamic force in NED (§2, [4.14] corrected).
        let alpha = self.st(S::Alpha);
        let beta = self.st(S::Beta);
        let (pr, qr, rr) = (self.st(S::P), self.st(S::Q), self.st(S::R));
        let aero = p.aero;
        let qbar_s = if opts.compensate.position && !lift {
            self.comment("Position disturbance estimate d̂: aerodynamic force in NED with the previous surfaces (docs/model.md §2, eq. 4.14 corrected)");
            let k = self.k("HALF_RHO_S", 0.5 * p.rho * p.wing_area, "½ ρ S [kg/m].");
            let x = self.mul(k, va2);
            Some(self.name(x, "qbar_s"))
        } else {
            // Zero, or ignored by allocation lift (it inverts the aerodynamics itself).
            None
        };
        let mut dhat = [ZERO; 3];
        if let Some(qbar_s) = qbar_s {
            let (sa, ca) = self.sincos(alpha, "alpha");
            // c/(2 Va) q and b/(2 Va) p, r
            let hc = 0.5 * p.chord;
            let hb = 0.5 * p.span;
            let clq = self.knz("C_L_Q_HALF_C", aero.c_l_q * hc, "C_Lq c/2 [m].");
            let cdq = self.knz("C_D_Q_HALF_C", aero.c_d_q * hc, "C_Dq c/2 [m].");
            let cyp = self.knz("C_Y_P_HALF_B", aero.c_y_p * hb, "C_Yp b/2 [m].");
            let cyr = self.knz("C_Y_R_HALF_B", aero.c_y_r * hb, "C_Yr b/2 [m].");
            let q_over_va = if clq.is_some() || cdq.is_some() {
                let x = self.mul(qr, inv_va);
                Some(self.name(x, "q_over_va"))
            } else {
                None
            };
            let cl0 = self.knz("C_L_0", aero.c_l_0, "Lift coefficient C_L0.");
            let cla = self.knz("C_L_ALPHA", aero.c_l_alpha, "C_Lα [1/rad].");
            let clde = self.knz("C_L_DELTA_E", aero.c_l_delta_e, "C_Lδe [1/rad].");
            let mut terms = vec![(cla, alpha), (clde, prev_de)];
            if let Some(qv) = q_over_va {
                terms.insert(1, (clq, qv));
            }
            let terms: Vec<(Option<V>, V)> =
                terms.into_iter().filter(|(c, _)| c.is_some()).collect();
            let c_l = self.lin(cl0, &terms);
            let c_l = self.name(c_l, "c_lift");
            let cd0 = self.knz("C_D_0", aero.c_d_0, "Drag coefficient C_D0.");
            let cda = self.knz("C_D_ALPHA", aero.c_d_alpha, "C_Dα [1/rad].");
            let cdde = self.knz("C_D_DELTA_E", aero.c_d_delta_e, "C_Dδe [1/rad].");
            let mut terms = vec![(cda, alpha), (cdde, prev_de)];
            if let Some(qv) = q_over_va {
                terms.insert(1, (cdq, qv));
            }
            let terms: Vec<(Option<V>, V)> =
                terms.into_iter().filter(|(c, _)| c.is_some()).collect();
            let c_d = self.lin(cd0, &terms);
            let c_d = self.name(c_d, "c_drag");
            let cy0 = self.knz("C_Y_0", aero.c_y_0, "Side-force coefficient C_Y0.");
            let cyb = self.knz("C_Y_BETA", aero.c_y_beta, "C_Yβ [1/rad].");
            let cyda = self.knz("C_Y_DELTA_A", aero.c_y_delta_a, "C_Yδa [1/rad].");
            let cydr = self.knz("C_Y_DELTA_R", aero.c_y_delta_r, "C_Yδr [1/rad].");
            let rate_part = if cyp.is_some() || cyr.is_some() {
                let x = self.lin(None, &[(cyp, pr), (cyr, rr)]);
                self.mul(x, inv_va)
            } else {
                ZERO
            };
            let c_y = self.lin(cy0, &[(cyb, beta), (cyda, prev_da), (cydr, prev_dr)]);
            let c_y = self.sum(&[c_y, rate_part]);
            let c_y = self.name(c_y, "c_side");
            // body force / q̄S: [−cα C_D + sα C_L, C_Y, −sα C_D − cα C_L]
            let a1 = self.mul(ca, c_d);
            let a1 = self.neg(a1);
            let a2 = self.mul(sa, c_l);
            let fxb = self.add(a1, a2);
            let fxb = self.mul(qbar_s, fxb);
            let fxb = self.name(fxb, "f_aero_x");
            let fyb = self.mul(qbar_s, c_y);
            let fyb = self.name(fyb, "f_aero_y");
            let a1 = self.mul(sa, c_d);
            let a1 = self.neg(a1);
            let a2 = self.mul(ca, c_l);
            let fzb = self.sub(a1, a2);
            let fzb = self.mul(qbar_s, fzb);
            let fzb = self.name(fzb, "f_aero_z");
            for (i, n) in ["d_hat_x", "d_hat_y", "d_hat_z"].iter().enumerate() {
                let x = self.lin(
                    None,
                    &[
                        (Some(rot[i][0]), fxb),
                        (Some(rot[i][1]), fyb),
                        (Some(rot[i][2]), fzb),
                    ],
                );
                dhat[i] = self.name(x, n);
            }
        }

        // U_i = m (a_d,i − c_i ė_i) − d̂_i − k_i σ(s_i)
        let mut force = [ZERO; 3];
        for i in 0..3 {
            let c = chans[i];
            let n = c.name();
            let surf = m.surface(c);
            self.comment(&format!(
                "{} force U_{n} = m (a_d − c ė) − d̂ − k σ(s), docs/model.md §3.2 (eqs. 4.31–4.34 corrected)",
                axis_word(c)
            ));
            let ad = self.input(Input::Reference(RefField::Acceleration(i as u8)));
            let slope = self.k(&format!("SLOPE_{}", n.to_uppercase()), surf.slope, "");
            let ce = self.mul(slope, edot_pos[i]);
            let acc = self.sub(ad, ce);
            let ueq = self.mul(mass, acc);
            let ueq = if dhat[i] != ZERO {
                self.sub(ueq, dhat[i])
            } else {
                ueq
            };
            let ueq = self.name(ueq, &format!("u_{n}_eq"));
            let sw = self.switching(surf, s_pos[i])?;
            let kk = self.k(
                &format!("GAIN_{}", n.to_uppercase()),
                surf.gain,
                "Switching gain k [N].",
            );
            let ks = self.mul(kk, sw);
            let ui = self.sub(ueq, ks);
            force[i] = self.name(ui, &format!("u_{n}"));
        }

        // -- allocation -----------------------------------------------------------
        let psi_prev = self.select(started, prev_psi_raw, psi);
        let psi_prev = self.name(psi_prev, "psi_d_prev");
        let two_pi_wrap = |lw: &mut Self, raw: V| -> V {
            let d = lw.sub(raw, psi_prev);
            let d = lw.un(UnOp::WrapPi, d);
            lw.add(psi_prev, d)
        };
        let (thrust_raw, phi_d_raw, theta_d_raw, psi_d_raw, new_w) = if !lift {
            self.comment("Allocation, thesis (docs/model.md §3.3, eq. 4.19 corrected): thrust magnitude and attitude references");
            let [ux, uy, uz] = force;
            let a = self.mul(ux, ux);
            let b2 = self.mul(uy, uy);
            let h2 = self.add(a, b2);
            let h2 = self.name(h2, "u_horizontal_sq");
            let h = self.sqrt(h2);
            let h = self.name(h, "u_horizontal");
            let vz = self.sub(weight, uz);
            let vz = self.name(vz, "u_vertical");
            let vz2 = self.mul(vz, vz);
            let s = self.add(h2, vz2);
            let u1 = self.sqrt(s);
            let u1 = self.name(u1, "u1");
            self.comment("ψ_d = atan2(Uy, Ux), continuous, held while √(Ux² + Uy²) < 0.01 m g");
            let raw = self.atan2(uy, ux);
            let raw = self.name(raw, "psi_d_atan2");
            let unwrapped = two_pi_wrap(self, raw);
            let unwrapped = self.name(unwrapped, "psi_d_unwrapped");
            let hold = self.k(
                "HEADING_HOLD_FORCE",
                0.01 * p.mass * p.gravity,
                "Below this horizontal force ψ_d is held: 0.01 m g [N].",
            );
            let small = self.bin(BinOp::Lt, h, hold);
            let psi_d = self.select(small, psi_prev, unwrapped);
            let psi_d = self.name(psi_d, "psi_d_raw");
            let th = self.atan2(vz, h);
            let th = self.name(th, "theta_d_raw");
            let phi_d = match opts.roll_reference {
                RollReference::Trajectory => self.input(Input::Reference(RefField::Roll)),
                _ => ZERO,
            };
            (u1, phi_d, th, psi_d, None)
        } else {
            self.comment("Allocation, lift-based (docs/model.md §3.4): specific force f = U/m − g_e, split along the velocity");
            let fnames = ["f_n", "f_e", "f_d"];
            let mut f = [ZERO; 3];
            for i in 0..3 {
                let inv_m = self.k("INV_MASS", 1.0 / p.mass, "1/m [1/kg].");
                let a = self.mul(force[i], inv_m);
                let a = if i == 2 {
                    let g = self.k("GRAVITY", p.gravity, "Gravity g [m/s²].");
                    self.sub(a, g)
                } else {
                    a
                };
                f[i] = self.name(a, fnames[i]);
            }
            let a = self.mul(vel[0], vel[0]);
            let b2 = self.mul(vel[1], vel[1]);
            let c2 = self.mul(vel[2], vel[2]);
            let s = self.add(a, b2);
            let s = self.add(s, c2);
            let vn = self.sqrt(s);
            let vmin = self.k(
                "SPEED_FLOOR",
                1.0e-6,
                "Guards v̂ = v/|v| against |v| = 0 [m/s].",
            );
            let vn = self.bin(BinOp::Max, vn, vmin);
            let vn = self.name(vn, "speed");
            let inv_vn = self.div(ONE, vn);
            let inv_vn = self.name(inv_vn, "inv_speed");
            let mut vh = [ZERO; 3];
            for (i, n) in ["v_hat_n", "v_hat_e", "v_hat_d"].iter().enumerate() {
                let x = self.mul(vel[i], inv_vn);
                vh[i] = self.name(x, n);
            }
            let ft = self.lin(
                None,
                &[
                    (Some(f[0]), vh[0]),
                    (Some(f[1]), vh[1]),
                    (Some(f[2]), vh[2]),
                ],
            );
            let ft = self.name(ft, "f_t");
            let mut fnv = [ZERO; 3];
            for (i, n) in ["f_normal_n", "f_normal_e", "f_normal_d"]
                .iter()
                .enumerate()
            {
                let x = self.mul(ft, vh[i]);
                let x = self.sub(f[i], x);
                fnv[i] = self.name(x, n);
            }
            let a = self.mul(fnv[0], fnv[0]);
            let b2 = self.mul(fnv[1], fnv[1]);
            let c2 = self.mul(fnv[2], fnv[2]);
            let s = self.add(a, b2);
            let s = self.add(s, c2);
            let fnn = self.sqrt(s);
            let fnn = self.name(fnn, "f_normal");
            self.comment("Lift direction ŵ = f_n/|f_n|; the previous one while |f_n| < 0.01 g");
            let wmin = self.k(
                "LIFT_DIRECTION_MIN",
                0.01 * p.gravity,
                "Below this normal specific force ŵ is kept: 0.01 g [m/s²].",
            );
            let wok = self.bin(BinOp::Ge, fnn, wmin);
            let wok = self.name(wok, "lift_dir_ok");
            let inv_fnn = self.div(ONE, fnn);
            let inv_fnn = self.name(inv_fnn, "inv_f_normal");
            let mut wv = [ZERO; 3];
            for (i, n) in ["w_hat_n", "w_hat_e", "w_hat_d"].iter().enumerate() {
                let x = self.mul(fnv[i], inv_fnn);
                let x = self.select(wok, x, prev_w[i]);
                wv[i] = self.name(x, n);
            }

            self.comment("Joint thrust / angle-of-attack solve on the trimmed lift curve, 3 iterations from U1 = 0 (docs/model.md §3.4)");
            let cm_de = aero.c_m_delta_e;
            if cm_de == 0.0 {
                return Err(LowerError(
                    "C_m_delta_e = 0: no pitch balance for the trimmed lift curve".into(),
                ));
            }
            let cl_trim0 = aero.c_l_0 - aero.c_l_delta_e * aero.c_m_0 / cm_de;
            let cl_trima = aero.c_l_alpha - aero.c_l_delta_e * aero.c_m_alpha / cm_de;
            if cl_trima == 0.0 || !cl_trima.is_finite() {
                return Err(LowerError("the trimmed lift curve has zero slope".into()));
            }
            let cd_trim0 = aero.c_d_0 - aero.c_d_delta_e * aero.c_m_0 / cm_de;
            let cd_trima = aero.c_d_alpha - aero.c_d_delta_e * aero.c_m_alpha / cm_de;
            let amin = p.envelope.alpha.min;
            let amax = p.envelope.alpha.max;
            let k_cl0 = self.k(
                "C_L_TRIM_0",
                cl_trim0,
                "Trimmed lift curve C_L,trim(α) = C_L_TRIM_0 + C_L_TRIM_ALPHA α (δe from C_m = 0).",
            );
            let k_cla = self.k(
                "INV_C_L_TRIM_ALPHA",
                1.0 / cl_trima,
                "1/(trimmed lift-curve slope) [rad].",
            );
            let k_cd0 = self.knz(
                "C_D_TRIM_0",
                cd_trim0,
                "Trimmed drag C_D(α, δe_bal(α)) = C_D_TRIM_0 + C_D_TRIM_ALPHA α.",
            );
            let k_cda = self.knz("C_D_TRIM_ALPHA", cd_trima, "Trimmed drag slope [1/rad].");
            let k_amin = self.k(
                "ALPHA_MIN",
                amin,
                "Angle-of-attack envelope, lower end [rad].",
            );
            let k_amax = self.k(
                "ALPHA_MAX",
                amax,
                "Angle-of-attack envelope, upper end [rad].",
            );
            let k_samax = self.k("INV_SIN_ALPHA_MAX", 1.0 / amax.sin(), "1/sin α_max.");
            let k_clmax = self.k(
                "C_L_TRIM_AT_ALPHA_MAX",
                cl_trim0 + cl_trima * amax,
                "C_L,trim(α_max).",
            );
            let k_tmin = self.k(
                "THRUST_MIN",
                lim.thrust.min,
                "Thrust limit, lower [N] (Table 4.2).",
            );
            let k_tmax = self.k(
                "THRUST_MAX",
                lim.thrust.max,
                "Thrust limit, upper [N] (Table 4.2).",
            );
            let k_hrs = self.k("HALF_RHO_S", 0.5 * p.rho * p.wing_area, "½ ρ S [kg/m].");
            let qbar_s = self.mul(k_hrs, va2);
            let qbar_s = self.name(qbar_s, "qbar_s");
            let k_ihrs = self.k(
                "INV_HALF_RHO_S",
                1.0 / (0.5 * p.rho * p.wing_area),
                "1/(½ ρ S) [m/kg].",
            );
            let inv_qbar_s = self.mul(k_ihrs, inv_va2);
            let inv_qbar_s = self.name(inv_qbar_s, "inv_qbar_s");
            let mfn = self.mul(mass, fnn);
            let mfn = self.name(mfn, "lift_wanted");
            let mft = self.mul(mass, ft);
            let mft = self.name(mft, "m_f_t");
            // stall thrust rule: (m |f_n| − q̄S C_L,trim(α_max)) / sin α_max
            let l = self.mul(qbar_s, k_clmax);
            let st = self.sub(mfn, l);
            let u1_stall = self.mul(st, k_samax);
            let u1_stall = self.name(u1_stall, "u1_stall");
            let mut u1 = ZERO;
            let mut cos_a = ZERO;
            let mut sin_a = ZERO;
            for it in 1..=3 {
                let lift_req = if it == 1 {
                    mfn
                } else {
                    let x = self.mul(u1, sin_a);
                    self.sub(mfn, x)
                };
                let clr = self.mul(lift_req, inv_qbar_s);
                let x = self.sub(clr, k_cl0);
                let araw = self.mul(x, k_cla);
                let araw = self.name(araw, &format!("alpha_d_raw_{it}"));
                let ad = self.clamp(araw, k_amin, k_amax);
                let alpha_d = self.name(ad, &format!("alpha_d_{it}"));
                (sin_a, cos_a) = self.sincos(alpha_d, &format!("alpha_d_{it}"));
                let cd = self.lin(k_cd0, &[(k_cda, alpha_d)]);
                let dr = self.mul(qbar_s, cd);
                let num = self.add(mft, dr);
                let x = self.div(num, cos_a);
                let x = self.name(x, &format!("u1_drag_{it}"));
                let at_max = self.bin(BinOp::Ge, araw, k_amax);
                let mx = self.bin(BinOp::Max, x, u1_stall);
                let x = self.select(at_max, mx, x);
                let x = self.clamp(x, k_tmin, k_tmax);
                u1 = self.name(x, &format!("u1_{it}"));
            }

            self.comment("Desired body axes x_b = cα v̂ + sα ŵ, z_b = sα v̂ − cα ŵ, y_b = z_b × x_b → θ_d, ψ_d, φ_d");
            let mut xb = [ZERO; 3];
            let mut zb = [ZERO; 3];
            for i in 0..3 {
                let a = self.mul(cos_a, vh[i]);
                let b2 = self.mul(sin_a, wv[i]);
                let x = self.add(a, b2);
                xb[i] = self.name(x, ["x_b_n", "x_b_e", "x_b_d"][i]);
                let a = self.mul(sin_a, vh[i]);
                let b2 = self.mul(cos_a, wv[i]);
                let z = self.sub(a, b2);
                zb[i] = self.name(z, ["z_b_n", "z_b_e", "z_b_d"][i]);
            }
            let a = self.mul(zb[0], xb[1]);
            let b2 = self.mul(zb[1], xb[0]);
            let yb_d = self.sub(a, b2);
            let yb_d = self.name(yb_d, "y_b_d");
            let neg1 = Operand::Lit(-1.0);
            let xd = self.clamp(xb[2], neg1, ONE);
            let asn = self.un(UnOp::Asin, xd);
            let th = self.neg(asn);
            let th = self.name(th, "theta_d_raw");
            let raw = self.atan2(xb[1], xb[0]);
            let raw = self.name(raw, "psi_d_atan2");
            let psi_d = two_pi_wrap(self, raw);
            let psi_d = self.name(psi_d, "psi_d_raw");
            let phi_d = match opts.roll_reference {
                RollReference::CoordinatedTurn => {
                    let x = self.atan2(yb_d, zb[2]);
                    self.name(x, "phi_d_raw")
                }
                RollReference::Trajectory => self.input(Input::Reference(RefField::Roll)),
                RollReference::Zero => ZERO,
            };
            (u1, phi_d, th, psi_d, Some(wv))
        };

        let k_tmin = self.k(
            "THRUST_MIN",
            lim.thrust.min,
            "Thrust limit, lower [N] (Table 4.2).",
        );
        let k_tmax = self.k(
            "THRUST_MAX",
            lim.thrust.max,
            "Thrust limit, upper [N] (Table 4.2).",
        );

        // -- reference filters (§3.5) -----------------------------------------------
        let raws = [phi_d_raw, theta_d_raw, psi_d_raw];
        let angle_names = ["phi", "theta", "psi"];
        let mut refs = [(ZERO, ZERO, ZERO); 3];
        let mut filt_new = Vec::new();
        if let Some(omega) = omega {
            self.comment("Critically damped reference filters, exact over dt (docs/model.md §3.5): x1 = u + (e0 + k dt) E, v1 = (v0 − ω k dt) E");
            let k_om = self.k(
                "OMEGA",
                omega,
                "Reference-filter natural frequency ω [rad/s].",
            );
            let k_nom = self.k("NEG_OMEGA", -omega, "−ω [rad/s].");
            let k_om2 = self.k("OMEGA_SQ", omega * omega, "ω² [1/s²].");
            let k_2om = self.k("TWO_OMEGA", 2.0 * omega, "2ω [1/s].");
            let x = self.mul(k_nom, dt);
            let e = self.un(UnOp::Exp, x);
            let e = self.name(e, "filter_decay");
            for i in 0..3 {
                let an = angle_names[i];
                let uin = raws[i];
                let (px, pv) = prev_filt[i];
                let x0 = self.select(started, px, uin);
                let x0 = self.name(x0, &format!("{an}_f0"));
                let v0 = self.select(started, pv, ZERO);
                let v0 = self.name(v0, &format!("{an}_f0_rate"));
                let e0 = self.sub(x0, uin);
                let e0 = self.name(e0, &format!("{an}_f0_err"));
                let oe = self.mul(k_om, e0);
                let kk = self.add(v0, oe);
                let kdt = self.mul(kk, dt);
                let kdt = self.name(kdt, &format!("{an}_k_dt"));
                let s = self.add(e0, kdt);
                let s = self.mul(s, e);
                let x1 = self.add(uin, s);
                let x1 = self.name(x1, &format!("{an}_d"));
                let okd = self.mul(k_om, kdt);
                let vv = self.sub(v0, okd);
                let v1 = self.mul(vv, e);
                let v1 = self.name(v1, &format!("{an}_d_dot"));
                let d = self.sub(uin, x1);
                let a1 = self.mul(k_om2, d);
                let a2 = self.mul(k_2om, v1);
                let acc = self.sub(a1, a2);
                let acc = self.name(acc, &format!("{an}_d_ddot"));
                refs[i] = (x1, v1, acc);
                filt_new.push((x1, v1));
            }
        } else {
            for i in 0..3 {
                refs[i] = (raws[i], ZERO, ZERO);
            }
        }

        // -- inner loop: Euler rates, surfaces, gains (§3.5, §2) ------------------------
        self.comment("Euler rates from the body rates (docs/model.md §1)");
        let a = self.mul(qr, sphi);
        let b2 = self.mul(rr, cphi);
        let qs_rc = self.add(a, b2);
        let qs_rc = self.name(qs_rc, "q_s_phi_r_c_phi");
        let inv_cth = self.div(ONE, cth);
        let inv_cth = self.name(inv_cth, "inv_c_theta");
        let tth = self.mul(sth, inv_cth);
        let tth = self.name(tth, "t_theta");
        let d_phi1 = self.mul(qs_rc, tth);
        let d_phi1 = self.name(d_phi1, "d_phi1");
        let phi_dot = self.add(pr, d_phi1);
        let phi_dot = self.name(phi_dot, "phi_dot");
        let a = self.mul(qr, cphi);
        let b2 = self.mul(rr, sphi);
        let theta_dot = self.sub(a, b2);
        let theta_dot = self.name(theta_dot, "theta_dot");
        let psi_dot = self.mul(qs_rc, inv_cth);
        let psi_dot = self.name(psi_dot, "psi_dot");

        self.comment(
            "Design gains at the clamped airspeed, g(Va) (docs/model.md §2, eqs. 4.1–4.7 corrected)",
        );
        let lat = p.lateral();
        let (rho, sw, bspan, chord, jy) = (p.rho, p.wing_area, p.span, p.chord, p.jy);
        let k = self.k(
            "G_PHI1_OVER_VA",
            0.25 * rho * sw * bspan * bspan * lat.c_p_p,
            "gφ1/Va = ¼ ρ S b² C_pp.",
        );
        let x = self.mul(k, va);
        let g_phi1 = self.name(x, "g_phi1");
        let k = self.k(
            "G_PHI2_OVER_VA2",
            0.5 * rho * sw * bspan * lat.c_p_delta_a,
            "gφ2/Va² = ½ ρ S b C_pδa.",
        );
        let x = self.mul(k, va2);
        let g_phi2 = self.name(x, "g_phi2");
        let k = self.k(
            "G_THETA1_OVER_VA",
            rho * chord * chord * sw * aero.c_m_q / (4.0 * jy),
            "gθ1/Va = ρ c² S C_mq/(4 Jy).",
        );
        let x = self.mul(k, va);
        let g_theta1 = self.name(x, "g_theta1");
        let k = self.k(
            "G_THETA2_OVER_VA2",
            rho * chord * sw * aero.c_m_alpha / (2.0 * jy),
            "gθ2/Va² = ρ c S C_mα/(2 Jy).",
        );
        let x = self.mul(k, va2);
        let g_theta2 = self.name(x, "g_theta2");
        let k = self.k(
            "G_THETA3_OVER_VA2",
            rho * chord * sw * aero.c_m_delta_e / (2.0 * jy),
            "gθ3/Va² = ρ c S C_mδe/(2 Jy) (docs/corrections.md item 17).",
        );
        let x = self.mul(k, va2);
        let g_theta3 = self.name(x, "g_theta3");
        let k = self.k(
            "G_PSI1_OVER_VA",
            0.25 * rho * sw * bspan * bspan * lat.c_r_r,
            "gψ1/Va = ¼ ρ S b² C_rr (docs/corrections.md item 13).",
        );
        let x = self.mul(k, va);
        let g_psi1 = self.name(x, "g_psi1");
        let k = self.k(
            "G_PSI2_OVER_VA2",
            0.5 * rho * sw * bspan * lat.c_r_delta_r,
            "gψ2/Va² = ½ ρ S b C_rδr (docs/corrections.md item 14).",
        );
        let x = self.mul(k, va2);
        let g_psi2 = self.name(x, "g_psi2");
        let _ = (g_phi2, g_theta3, g_psi2);
        let mut inv_g2 = [ZERO; 3];
        for (i, (n, v)) in [
            (
                "INV_G_PHI2_OVER_VA2",
                0.5 * rho * sw * bspan * lat.c_p_delta_a,
            ),
            (
                "INV_G_THETA3_OVER_VA2",
                rho * chord * sw * aero.c_m_delta_e / (2.0 * jy),
            ),
            (
                "INV_G_PSI2_OVER_VA2",
                0.5 * rho * sw * bspan * lat.c_r_delta_r,
            ),
        ]
        .into_iter()
        .enumerate()
        {
            let k = self.k(n, 1.0 / v, "Va²/g2 of the channel's input gain.");
            let x = self.mul(k, inv_va2);
            inv_g2[i] = self.name(x, ["inv_g_phi2", "inv_g_theta3", "inv_g_psi2"][i]);
        }

        // d̂φ, d̂θ, d̂ψ (eqs. 4.2, 4.3, 4.6 corrected, ḋ neglected, previous command).
        let (dphi, dtheta, dpsi) = if opts.compensate.attitude {
            self.comment("Attitude disturbance estimates d̂φ, d̂θ, d̂ψ: eqs. 4.2, 4.3, 4.6 corrected, ḋ terms neglected, previous command");
            let g = p.gammas();
            let hb = 0.5 * bspan;
            let k_g1 = self.knz("GAMMA_1", g.g1, "Γ1 (docs/model.md §1).");
            let k_g2 = self.knz("GAMMA_2", g.g2, "Γ2.");
            let k_g5 = self.knz("GAMMA_5", g.g5, "Γ5.");
            let k_g6 = self.knz("GAMMA_6", g.g6, "Γ6.");
            let k_g7 = self.knz("GAMMA_7", g.g7, "Γ7 (docs/corrections.md item 8).");
            let k_hrsb = self.k("HALF_RHO_S_B", 0.5 * rho * sw * bspan, "½ ρ S b [kg].");
            let prop_torque = p.k_tp * p.k_omega * p.k_omega;
            let pq = self.mul(pr, qr);
            let pq = self.name(pq, "pq");
            let qrr = self.mul(qr, rr);
            let qrr = self.name(qrr, "qr");
            // roll
            let cp0 = self.knz("C_P_0", lat.c_p_0, "C_p0 = Γ3 C_ℓ0 + Γ4 C_n0.");
            let cpb = self.knz("C_P_BETA", lat.c_p_beta, "C_pβ.");
            let cpr = self.knz("C_P_R_HALF_B", lat.c_p_r * hb, "C_pr b/2 [m].");
            let cpdr = self.knz("C_P_DELTA_R", lat.c_p_delta_r, "C_pδr.");
            let r_over_va = self.mul(rr, inv_va);
            let terms: Vec<(Option<V>, V)> = [(cpb, beta), (cpr, r_over_va), (cpdr, prev_dr)]
                .into_iter()
                .filter(|(c, _)| c.is_some())
                .collect();
            let coef = self.lin(cp0, &terms);
            let coef = self.name(coef, "c_roll_rest");
            let mom = self.mul(k_hrsb, va2);
            let mom = self.name(mom, "qbar_s_b");
            let aerom = self.mul(mom, coef);
            let t1 = self.kmul(k_g1, pq);
            let t2 = self.kmul(k_g2, qrr);
            let x = self.sub_opt(t1, t2);
            let x = self.sum(&[x, aerom]);
            let a = self.mul(g_phi1, d_phi1);
            let mut dphi = self.sub(x, a);
            let dt_sq = if prop_torque != 0.0 {
                let x = self.mul(prev_dt, prev_dt);
                Some(self.name(x, "prev_delta_t_sq"))
            } else {
                None
            };
            if let Some(d2) = dt_sq {
                let k = self.k(
                    "PROP_ROLL_TORQUE",
                    g.g3 * prop_torque,
                    "Γ3 k_Tp k_Ω² (propeller torque into ṗ).",
                );
                let x = self.mul(k, d2);
                dphi = self.sub(dphi, x);
            }
            let dphi = self.name(dphi, "d_hat_phi");
            // pitch
            let pp = self.mul(pr, pr);
            let rr2 = self.mul(rr, rr);
            let pr_ = self.mul(pr, rr);
            let pr_ = self.name(pr_, "pr");
            let diff = self.sub(pp, rr2);
            let m0 = self.knz(
                "PITCH_MOMENT_0_OVER_VA2",
                rho * chord * sw * aero.c_m_0 / (2.0 * jy),
                "ρ c S C_m0/(2 Jy).",
            );
            let m0t = match m0 {
                Some(k) => self.mul(k, va2),
                None => ZERO,
            };
            let aoa_off = self.sub(alpha, theta);
            let d_theta1 = self.sub(theta_dot, qr);
            let d_theta1 = self.name(d_theta1, "d_theta1");
            let t1 = self.kmul(k_g5, pr_);
            let t2 = self.kmul(k_g6, diff);
            let x = self.sub_opt(t1, t2);
            let ga = self.mul(g_theta2, aoa_off);
            let x = self.sum(&[x, m0t, ga]);
            let a = self.mul(g_theta1, d_theta1);
            let dtheta = self.sub(x, a);
            let dtheta = self.name(dtheta, "d_hat_theta");
            // yaw
            let cr0 = self.knz("C_R_0", lat.c_r_0, "C_r0 = Γ4 C_ℓ0 + Γ8 C_n0.");
            let crb = self.knz("C_R_BETA", lat.c_r_beta, "C_rβ.");
            let crp = self.knz("C_R_P_HALF_B", lat.c_r_p * hb, "C_rp b/2 [m].");
            let crda = self.knz("C_R_DELTA_A", lat.c_r_delta_a, "C_rδa.");
            let p_over_va = self.mul(pr, inv_va);
            let terms: Vec<(Option<V>, V)> = [(crb, beta), (crp, p_over_va), (crda, prev_da)]
                .into_iter()
                .filter(|(c, _)| c.is_some())
                .collect();
            let coef = self.lin(cr0, &terms);
            let coef = self.name(coef, "c_yaw_rest");
            let aerom = self.mul(mom, coef);
            let d_psi1 = self.sub(psi_dot, rr);
            let d_psi1 = self.name(d_psi1, "d_psi1");
            let t1 = self.kmul(k_g7, pq);
            let t2 = self.kmul(k_g1, qrr);
            let x = self.sub_opt(t1, t2);
            let x = self.sum(&[x, aerom]);
            let a = self.mul(g_psi1, d_psi1);
            let mut dpsi = self.sub(x, a);
            if let Some(d2) = dt_sq {
                let k = self.k(
                    "PROP_YAW_TORQUE",
                    g.g4 * prop_torque,
                    "Γ4 k_Tp k_Ω² (propeller torque into ṙ).",
                );
                let x = self.mul(k, d2);
                dpsi = self.sub(dpsi, x);
            }
            let dpsi = self.name(dpsi, "d_hat_psi");
            (dphi, dtheta, dpsi)
        } else {
            (ZERO, ZERO, ZERO)
        };

        // -- attitude laws ---------------------------------------------------------------
        let ang_in = [phi, theta, psi];
        let rates = [phi_dot, theta_dot, psi_dot];
        let achans = [Channel::Roll, Channel::Pitch, Channel::Yaw];
        let mut s_att = [ZERO; 3];
        let mut raw_cmd = [ZERO; 3];
        let info = [("Roll",), ("Pitch",), ("Yaw",)];
        for i in 0..3 {
            let c = achans[i];
            let n = c.name();
            let surf = m.surface(c);
            let an = angle_names[i];
            let (rd, rdd, rddd) = refs[i];
            self.comment(&format!(
                "{} surface s = ė + c e, docs/model.md §3.5{}",
                info[i].0,
                if i == 2 {
                    " (yaw error wrapped to (−π, π])"
                } else {
                    ""
                }
            ));
            let e = self.sub(ang_in[i], rd);
            let e = if i == 2 { self.un(UnOp::WrapPi, e) } else { e };
            let e = self.name(e, &format!("e_{an}"));
            let ed = if rdd == ZERO {
                rates[i]
            } else {
                self.sub(rates[i], rdd)
            };
            let ed = if rdd == ZERO {
                ed
            } else {
                self.name(ed, &format!("e_{an}_dot"))
            };
            let slope = self.k(
                &format!("SLOPE_{}", n.to_uppercase()),
                surf.slope,
                "Surface slope c [1/s].",
            );
            let ce = self.mul(slope, e);
            let s = self.add(ed, ce);
            s_att[i] = self.name(s, &format!("s_{n}"));

            self.comment(
                [
                    "Roll law (aileron): δa = (φ̈_d − cφ ėφ − gφ1 φ̇ − d̂φ) / gφ2 − kφ σ(sφ), docs/model.md §3.5, eq. 4.38",
                    "Pitch law (elevator): δe = (θ̈_d − cθ ėθ − gθ1 θ̇ − gθ2 θ − d̂θ) / gθ3 − kθ σ(sθ), docs/model.md §3.5, eq. 4.42",
                    "Yaw law (rudder): δr = (ψ̈_d − cψ ėψ − gψ1 ψ̇ − d̂ψ) / gψ2 − kψ σ(sψ), docs/model.md §3.5, eq. 4.46",
                ][i],
            );
            let ced = self.mul(slope, ed);
            let mut num = if rddd == ZERO {
                self.neg(ced)
            } else {
                self.sub(rddd, ced)
            };
            let g1 = [g_phi1, g_theta1, g_psi1][i];
            let x = self.mul(g1, rates[i]);
            num = self.sub(num, x);
            if i == 1 {
                let x = self.mul(g_theta2, theta);
                num = self.sub(num, x);
            }
            let dh = [dphi, dtheta, dpsi][i];
            if dh != ZERO {
                num = self.sub(num, dh);
            }
            let ueq = self.mul(num, inv_g2[i]);
            let ueq = self.name(ueq, &format!("{}_eq", ["delta_a", "delta_e", "delta_r"][i]));
            let sw = self.switching(surf, s_att[i])?;
            let kk = self.k(
                &format!("GAIN_{}", n.to_uppercase()),
                surf.gain,
                "Switching gain k [rad].",
            );
            let ks = self.mul(kk, sw);
            let u = self.sub(ueq, ks);
            raw_cmd[i] = self.name(u, &format!("{}_raw", ["delta_a", "delta_e", "delta_r"][i]));
        }

        // -- saturation and throttle (§3.6) -----------------------------------------------
        self.comment("Saturation after the law (docs/model.md §3.6, Table 4.2)");
        let thrust = self.clamp(thrust_raw, k_tmin, k_tmax);
        let thrust = self.name(thrust, "thrust");
        let lims = [lim.aileron, lim.elevator, lim.rudder];
        let lnames = ["AILERON", "ELEVATOR", "RUDDER"];
        let mut cmd = [ZERO; 3];
        for i in 0..3 {
            let lo = self.k(
                &format!("{}_MIN", lnames[i]),
                lims[i].min,
                "Deflection limit, lower [rad].",
            );
            let hi = self.k(
                &format!("{}_MAX", lnames[i]),
                lims[i].max,
                "Deflection limit, upper [rad].",
            );
            let x = self.clamp(raw_cmd[i], lo, hi);
            cmd[i] = self.name(x, ["delta_a", "delta_e", "delta_r"][i]);
        }
        self.comment("Throttle from thrust, inverse propeller law δt = √(2 U1/(ρ S_prop C_prop) + Va²)/k_motor, clamped to [0, 1]");
        let k = self.k(
            "TWO_OVER_RHO_SPROP_CPROP",
            2.0 / (p.rho * p.s_prop * p.c_prop),
            "2/(ρ S_prop C_prop) [m²/(N s²)·m²].",
        );
        let x = self.mul(k, thrust);
        let x = self.add(x, va2);
        let x = self.bin(BinOp::Max, x, ZERO);
        let x = self.sqrt(x);
        let km = self.k("INV_K_MOTOR", 1.0 / p.k_motor, "1/k_motor [s/m].");
        let dtr = self.mul(x, km);
        let dtr = self.name(dtr, "delta_t_raw");
        let dtc = self.clamp(dtr, ZERO, ONE);
        let dtc = self.name(dtc, "delta_t");

        // -- hold logic ---------------------------------------------------------------------
        self.comment("Hold the last good command when the input or any raw result is unusable");
        let mut okv = ok_in;
        let mut finite_checks = vec![thrust_raw, raw_cmd[0], raw_cmd[1], raw_cmd[2], dtr];
        finite_checks.extend_from_slice(&s_pos);
        finite_checks.extend_from_slice(&s_att);
        for r in refs.iter() {
            finite_checks.push(r.0);
        }
        for x in finite_checks {
            let f = self.un(UnOp::IsFinite, x);
            okv = self.and(okv, f);
        }
        let ok = self.name(okv, "good");
        let outs = [
            (
                OutputField::Thrust,
                thrust,
                prev_thrust,
                sl_thrust,
                "out_thrust",
            ),
            (OutputField::DeltaA, cmd[0], prev_da, sl_da, "out_delta_a"),
            (OutputField::DeltaE, cmd[1], prev_de, sl_de, "out_delta_e"),
            (OutputField::DeltaR, cmd[2], prev_dr, sl_dr, "out_delta_r"),
            (OutputField::DeltaT, dtc, prev_dt, sl_dt, "out_delta_t"),
        ];
        let mut stores: Vec<(SlotId, V)> = Vec::new();
        let mut outputs: Vec<(OutputField, V)> = Vec::new();
        for (f, new, old, slot, n) in outs {
            let x = self.select(ok, new, old);
            let x = self.name(x, n);
            outputs.push((f, x));
            stores.push((slot, x));
        }
        let s_all = [s_pos[0], s_pos[1], s_pos[2], s_att[0], s_att[1], s_att[2]];
        for (i, c) in Channel::ALL.iter().enumerate() {
            let x = self.select(ok, s_all[i], prev_s[i]);
            let x = self.name(x, &format!("out_s_{}", c.name()));
            outputs.push((OutputField::Surface(*c), x));
            stores.push((sl_s[i], x));
        }
        for i in 0..3 {
            let x = self.select(ok, refs[i].0, prev_att[i]);
            let x = self.name(x, &format!("out_{}_d", angle_names[i]));
            outputs.push((OutputField::AttitudeReference(i as u8), x));
            stores.push((sl_att[i], x));
        }
        let x = self.select(ok, psi_d_raw, prev_psi_raw);
        stores.push((sl_psi_raw, x));
        if let Some(wv) = new_w {
            for i in 0..3 {
                let x = self.select(ok, wv[i], prev_w[i]);
                stores.push((sl_w[i], x));
            }
        }
        for (i, (x1, v1)) in filt_new.iter().enumerate() {
            let (px, pv) = prev_filt[i];
            let a = self.select(ok, *x1, px);
            let b2 = self.select(ok, *v1, pv);
            stores.push((sl_filt[i].0, a));
            stores.push((sl_filt[i].1, b2));
        }
        let st = self.bin(BinOp::Or, ok, started);
        stores.push((sl_started, st));
        let held = self.un(UnOp::Not, ok);
        outputs.push((OutputField::Held, held));

        self.comment("Remember this step (memory untouched when held)");
        for (s, v) in stores {
            self.store(s, v);
        }
        for (f, v) in outputs {
            self.output(f, v);
        }
        Ok(())
    }

    /// σ(s) of a surface's switching law (docs/model.md §3.1, §3.7).
    fn switching(&mut self, surf: &Surface, s: V) -> Result<V, LowerError> {
        let n = surf.channel.name();
        let up = n.to_uppercase();
        Ok(match &surf.law {
            SwitchingLaw::Sign => {
                let x = self.un(UnOp::Sign, s);
                self.name(x, &format!("sigma_{n}"))
            }
            SwitchingLaw::Sat { width } => {
                let w = self.k(
                    &format!("INV_SAT_WIDTH_{up}"),
                    1.0 / *width,
                    "1/Φ, Φ the boundary-layer width of sat(s/Φ).",
                );
                let x = self.mul(s, w);
                let x = self.clamp(x, Operand::Lit(-1.0), ONE);
                self.name(x, &format!("sigma_{n}"))
            }
            SwitchingLaw::Tanh { eps } => {
                let e = self.k(
                    &format!("INV_TANH_EPS_{up}"),
                    1.0 / *eps,
                    "1/ε of tanh(s/ε).",
                );
                let x = self.mul(s, e);
                let x = self.un(UnOp::Tanh, x);
                self.name(x, &format!("sigma_{n}"))
            }
            SwitchingLaw::Fuzzy { rule_base, scale } => {
                let sc = self.k(
                    &format!("INV_FUZZY_SCALE_{up}"),
                    1.0 / *scale,
                    "1/s_max, the fuzzy input scale (x = s/s_max).",
                );
                let rb = rule_base;
                let rbn = rb.name.to_uppercase();
                let lo = self.k(
                    &format!("{rbn}_INPUT_MIN"),
                    rb.input.range.min,
                    "Fuzzy input universe, lower end.",
                );
                let hi = self.k(
                    &format!("{rbn}_INPUT_MAX"),
                    rb.input.range.max,
                    "Fuzzy input universe, upper end.",
                );
                let x = self.mul(s, sc);
                let x = self.clamp(x, lo, hi);
                let x = self.name(x, &format!("x_{n}"));
                if is_identity(rb) {
                    // F(x) = x exactly on the universe (docs/model.md §3.7; lint W002):
                    // the clamped input is the defuzzified output, no table needed.
                    self.comment(&format!(
                        "Rule base `{}` is the identity on its universe: σ = F(x) = x",
                        rb.name
                    ));
                    return Ok(self.name(x, &format!("sigma_{n}")));
                }
                let call = self.fuzzy_call(rb)?;
                let f = self.push(Op::Fuzzy(call, x), Ty::F64);
                self.name(f, &format!("sigma_{n}"))
            }
        })
    }

    fn fuzzy_call(&mut self, rb: &RuleBase) -> Result<Fuzzy, LowerError> {
        let rbn = rb.name.to_uppercase();
        let input: Vec<[f64; 3]> = rb.input.terms.iter().map(|t| [t.a, t.b, t.c]).collect();
        let cons: Vec<[f64; 3]> = rb
            .rules
            .iter()
            .map(|&o| {
                let t = &rb.output.terms[o];
                [t.a, t.b, t.c]
            })
            .collect();
        Ok(match rb.defuzzifier {
            Defuzzifier::CenterOfAverage => {
                let peaks: Vec<f64> = cons.iter().map(|t| t[1]).collect();
                if complementary(&input, rb.input.range.min, rb.input.range.max) {
                    let knots: Vec<f64> = input.iter().map(|t| t[1]).collect();
                    let slopes: Vec<f64> = (0..knots.len() - 1)
                        .map(|i| (peaks[i + 1] - peaks[i]) / (knots[i + 1] - knots[i]))
                        .collect();
                    let kn = self.table(&format!("{rbn}_KNOTS"), "Input term peaks (complementary partition: centre of average is piecewise linear through them).", TableData::Numbers(knots));
                    let va = self.table(
                        &format!("{rbn}_VALUES"),
                        "Consequent peaks of the rule of each input term.",
                        TableData::Numbers(peaks),
                    );
                    let sl = self.table(
                        &format!("{rbn}_SLOPES"),
                        "Slopes between consecutive knots.",
                        TableData::Numbers(slopes),
                    );
                    Fuzzy::Table {
                        knots: kn,
                        values: va,
                        slopes: sl,
                    }
                } else {
                    let it = self.table(
                        &format!("{rbn}_INPUT"),
                        "Input terms [a, b, c].",
                        TableData::Triangles(input),
                    );
                    let pk = self.table(
                        &format!("{rbn}_PEAKS"),
                        "Consequent peak of each rule.",
                        TableData::Numbers(peaks),
                    );
                    Fuzzy::CenterOfAverage {
                        input: it,
                        peaks: pk,
                    }
                }
            }
            Defuzzifier::Centroid => {
                let it = self.table(
                    &format!("{rbn}_INPUT"),
                    "Input terms [a, b, c].",
                    TableData::Triangles(input),
                );
                let ct = self.table(
                    &format!("{rbn}_CONSEQUENTS"),
                    "Consequent term [a, b, c] of each rule.",
                    TableData::Triangles(cons),
                );
                let lo = self.const_id(
                    &format!("{rbn}_OUTPUT_MIN"),
                    rb.output.range.min,
                    "Fuzzy output universe, lower end.",
                );
                let hi = self.const_id(
                    &format!("{rbn}_OUTPUT_MAX"),
                    rb.output.range.max,
                    "Fuzzy output universe, upper end.",
                );
                Fuzzy::Centroid {
                    input: it,
                    consequents: ct,
                    lo,
                    hi,
                }
            }
        })
    }
}

/// True when centre of average over a complementary input partition maps
/// every input term's peak to itself and the universe ends at the end peaks:
/// then F is piecewise linear through (b_i, b_i), i.e. F(x) = x on the
/// (clamped) universe.
fn is_identity(rb: &RuleBase) -> bool {
    let input: Vec<[f64; 3]> = rb.input.terms.iter().map(|t| [t.a, t.b, t.c]).collect();
    let (lo, hi) = (rb.input.range.min, rb.input.range.max);
    rb.defuzzifier == Defuzzifier::CenterOfAverage
        && complementary(&input, lo, hi)
        && input.first().is_some_and(|t| t[1] == lo)
        && input.last().is_some_and(|t| t[1] == hi)
        && rb.rules.len() == input.len()
        && rb
            .rules
            .iter()
            .zip(&input)
            .all(|(&o, t)| rb.output.terms.get(o).is_some_and(|c| c.b == t[1]))
}

fn axis_word(c: Channel) -> &'static str {
    match c {
        Channel::X => "North (x)",
        Channel::Y => "East (y)",
        Channel::Z => "Down (z)",
        Channel::Roll => "Roll",
        Channel::Pitch => "Pitch",
        Channel::Yaw => "Yaw",
    }
}

fn validate_rule_base(rb: &RuleBase) -> Result<(), LowerError> {
    if rb.input.terms.is_empty() || rb.rules.len() != rb.input.terms.len() {
        return Err(LowerError(format!(
            "rule base {}: one rule per input term needed",
            rb.name
        )));
    }
    if rb.rules.iter().any(|&o| o >= rb.output.terms.len()) {
        return Err(LowerError(format!(
            "rule base {}: a rule names a missing output term",
            rb.name
        )));
    }
    Ok(())
}

/// True when the input terms form a complementary (Ruspini) partition of
/// `[lo, hi]`: strictly increasing peaks, term i spanning exactly
/// `[b_(i−1), b_(i+1)]`, and the end terms covering the universe ends.
pub fn complementary(terms: &[[f64; 3]], lo: f64, hi: f64) -> bool {
    let n = terms.len();
    if n < 2 {
        return false;
    }
    for i in 0..n {
        let [a, b, c] = terms[i];
        if i > 0 && !(terms[i - 1][1] < b && a == terms[i - 1][1]) {
            return false;
        }
        if i + 1 < n && c != terms[i + 1][1] {
            return false;
        }
    }
    let [a0, b0, _] = terms[0];
    let [_, bn, cn] = terms[n - 1];
    let left = b0 <= lo || a0 < lo || a0 == b0;
    let right = bn >= hi || cn > hi || cn == bn;
    left && right
}

/// Dead-code elimination: drops instructions and constants nothing uses,
/// renumbering registers.
fn prune(prog: &mut Program) {
    let n = prog.insts.len();
    let mut live = vec![false; n];
    for i in (0..n).rev() {
        if prog.insts[i].op.is_effect() {
            live[i] = true;
        }
        if live[i] {
            for o in prog.insts[i].op.operands() {
                if let Operand::Reg(Reg(j)) = o {
                    live[j as usize] = true;
                }
            }
        }
    }
    let mut map = vec![u32::MAX; n];
    let mut new = Vec::new();
    let mut carry: Option<String> = None;
    for (i, inst) in prog.insts.drain(..).enumerate() {
        if live[i] {
            map[i] = new.len() as u32;
            let mut inst = inst;
            if inst.comment.is_none() {
                inst.comment = carry.take();
            } else {
                carry = None;
            }
            new.push(inst);
        } else if inst.comment.is_some() {
            carry = inst.comment;
        }
    }
    let remap = |o: Operand| match o {
        Operand::Reg(Reg(j)) => Operand::Reg(Reg(map[j as usize])),
        x => x,
    };
    for inst in &mut new {
        inst.op = match inst.op {
            Op::Un(u, a) => Op::Un(u, remap(a)),
            Op::Bin(b, x, y) => Op::Bin(b, remap(x), remap(y)),
            Op::Clamp(a, b, c) => Op::Clamp(remap(a), remap(b), remap(c)),
            Op::Select(a, b, c) => Op::Select(remap(a), remap(b), remap(c)),
            Op::Fuzzy(f, a) => Op::Fuzzy(f, remap(a)),
            Op::SinCos(a) => Op::SinCos(remap(a)),
            Op::CosOf(Reg(j)) => Op::CosOf(Reg(map[j as usize])),
            Op::Store(s, a) => Op::Store(s, remap(a)),
            Op::Output(f, a) => Op::Output(f, remap(a)),
            op => op,
        };
    }
    prog.insts = new;
    // Constants: keep only the used ones (also those referenced by fuzzy calls).
    let mut used = vec![false; prog.consts.len()];
    for inst in &prog.insts {
        for o in inst.op.operands() {
            if let Operand::Const(ConstId(c)) = o {
                used[c as usize] = true;
            }
        }
        if let Op::Fuzzy(Fuzzy::Centroid { lo, hi, .. }, _) = inst.op {
            used[lo.0 as usize] = true;
            used[hi.0 as usize] = true;
        }
    }
    let mut cmap = vec![u32::MAX; prog.consts.len()];
    let mut consts = Vec::new();
    for (i, c) in prog.consts.drain(..).enumerate() {
        if used[i] {
            cmap[i] = consts.len() as u32;
            consts.push(c);
        }
    }
    prog.consts = consts;
    let cm = |o: Operand| match o {
        Operand::Const(ConstId(j)) => Operand::Const(ConstId(cmap[j as usize])),
        x => x,
    };
    for inst in &mut prog.insts {
        inst.op = match inst.op {
            Op::Un(u, a) => Op::Un(u, cm(a)),
            Op::Bin(b, x, y) => Op::Bin(b, cm(x), cm(y)),
            Op::Clamp(a, b, c) => Op::Clamp(cm(a), cm(b), cm(c)),
            Op::Select(a, b, c) => Op::Select(cm(a), cm(b), cm(c)),
            Op::Fuzzy(f, a) => {
                let f = match f {
                    Fuzzy::Centroid {
                        input,
                        consequents,
                        lo,
                        hi,
                    } => Fuzzy::Centroid {
                        input,
                        consequents,
                        lo: ConstId(cmap[lo.0 as usize]),
                        hi: ConstId(cmap[hi.0 as usize]),
                    },
                    f => f,
                };
                Op::Fuzzy(f, cm(a))
            }
            Op::SinCos(a) => Op::SinCos(cm(a)),
            Op::Store(s, a) => Op::Store(s, cm(a)),
            Op::Output(f, a) => Op::Output(f, cm(a)),
            op => op,
        };
    }
}
