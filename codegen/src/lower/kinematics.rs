//! Input validation, air data, attitude trigonometry, the body→NED rotation
//! and the NED velocity (docs/model.md §1, §3.0): what every later stage reads.
use fsmc_runtime::Channel;

use super::builder::{Lw, Vec3, ONE, V, ZERO};
use super::INPUT_BOUNDS;
use crate::ir::*;

/// The measured state as the law uses it.
pub struct Kinematics {
    /// True when every input is finite, not absurd, and dt > 0.
    pub input_ok: V,
    pub dt: V,
    /// Airspeed clamped into the envelope, its square, 1/Va, 1/Va².
    pub va: V,
    pub va2: V,
    pub inv_va: V,
    pub inv_va2: V,
    /// φ, θ, ψ as measured.
    pub angle: Vec3,
    /// sin and cos of φ, θ, ψ.
    pub sin: Vec3,
    pub cos: Vec3,
    /// Body rates p, q, r.
    pub rate: Vec3,
    pub alpha: V,
    pub beta: V,
    /// Body→NED rotation R, row major.
    pub rot: [Vec3; 3],
    /// Ground velocity in NED, R (u, v, w).
    pub vel: Vec3,
}

/// Input validation: every state and reference field and dt within
/// [`INPUT_BOUNDS`], dt > 0. Reads every input, so later reads reuse these.
pub fn input_ok(lw: &mut Lw) -> V {
    lw.block("Input validation: every input finite and not absurd, dt > 0 (else hold the last good command)");
    let b = INPUT_BOUNDS;
    let kb_pos = lw.k(
        "POSITION_BOUND",
        b.position,
        "Largest plausible position [m].",
    );
    let kb_vel = lw.k(
        "VELOCITY_BOUND",
        b.velocity,
        "Largest plausible speed [m/s] or acceleration [m/s²].",
    );
    let kb_ang = lw.k(
        "ANGLE_BOUND",
        b.angle,
        "Largest plausible angle [rad] (ψ may wind up).",
    );
    let kb_rate = lw.k("RATE_BOUND", b.rate, "Largest plausible body rate [rad/s].");
    let kb_dt = lw.k("DT_BOUND", b.dt, "Largest plausible step [s].");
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
        let x = lw.input(inp);
        let ax = lw.un(UnOp::Abs, x);
        let c = lw.bin(BinOp::Le, ax, bound);
        ok = Some(match ok {
            Some(o) => lw.and(o, c),
            None => c,
        });
    }
    let dt = lw.input(Input::Dt);
    let dt_pos = lw.bin(BinOp::Lt, ZERO, dt);
    let ok_in = lw.and(ok.unwrap_or(ONE), dt_pos);
    lw.name(ok_in, "input_ok")
}

/// The airspeed filter's memory (`airspeed_filter ω`), if any.
pub struct AirspeedMemory {
    filtered: Option<SlotId>,
}

pub fn declare(lw: &mut Lw) -> AirspeedMemory {
    let filtered = lw.m.options.airspeed_filter.map(|_| {
        lw.declare(
            "va_filtered",
            0.0,
            "Airspeed filter state: the low-passed measured airspeed [m/s] (docs/model.md §3.0).",
        )
    });
    AirspeedMemory { filtered }
}

/// Air data, attitude and the NED velocity.
pub fn lower(lw: &mut Lw, input_ok: V, mem: &AirspeedMemory, started: SlotId) -> Kinematics {
    use StateField as S;
    let va_in = lw.st(S::Va);
    let dt = lw.input(Input::Dt);
    let va_in = match (mem.filtered, lw.m.options.airspeed_filter) {
        (Some(slot), Some(omega)) => {
            lw.block("Airspeed filter: Va_f1 = Va + (Va_f0 − Va) exp(−ω dt) (docs/model.md §3.0)");
            let decay = lw.decay(
                "NEG_AIRSPEED_FILTER_OMEGA",
                omega,
                "−ω of the airspeed filter [rad/s].",
                dt,
                "airspeed_filter_decay",
            );
            let started = lw.prev(started);
            lw.low_pass(slot, va_in, decay, started, false, "va_filtered")
        }
        _ => va_in,
    };
    lw.block("Airspeed clamped into the envelope before any gain uses it (docs/model.md §3.0)");
    let (va_min, va_max) = lw.airspeed_envelope();
    let va = lw.clamp(va_in, va_min, va_max);
    let va = lw.name(va, "va");
    let va2 = lw.mul(va, va);
    let va2 = lw.name(va2, "va2");
    // Divisions are the slowest scalar op: divide once, multiply after.
    let inv_va = lw.div(ONE, va);
    let inv_va = lw.name(inv_va, "inv_va");
    let inv_va2 = lw.mul(inv_va, inv_va);
    let inv_va2 = lw.name(inv_va2, "inv_va2");

    lw.block("Attitude trigonometry and the body→NED rotation R (docs/model.md §1)");
    let angle = [lw.st(S::Phi), lw.st(S::Theta), lw.st(S::Psi)];
    let (sphi, cphi) = lw.sincos(angle[0], "phi");
    let (sth, cth) = lw.sincos(angle[1], "theta");
    let (spsi, cpsi) = lw.sincos(angle[2], "psi");
    let rot = rotation(lw, [sphi, sth, spsi], [cphi, cth, cpsi]);
    let body = [lw.st(S::U), lw.st(S::V), lw.st(S::W)];
    let vel = lw.mat_vec3(&rot, body, ["v_n", "v_e", "v_d"]);
    Kinematics {
        input_ok,
        dt,
        va,
        va2,
        inv_va,
        inv_va2,
        angle,
        sin: [sphi, sth, spsi],
        cos: [cphi, cth, cpsi],
        rate: [lw.st(S::P), lw.st(S::Q), lw.st(S::R)],
        alpha: lw.st(S::Alpha),
        beta: lw.st(S::Beta),
        rot,
        vel,
    }
}

/// R(φ, θ, ψ), body→NED (docs/model.md §1).
fn rotation(lw: &mut Lw, s: Vec3, c: Vec3) -> [Vec3; 3] {
    let [sphi, sth, spsi] = s;
    let [cphi, cth, cpsi] = c;
    let r11 = lw.mul(cth, cpsi);
    let r11 = lw.name(r11, "r11");
    let t = lw.mul(sphi, sth);
    let t = lw.name(t, "s_phi_s_theta");
    let t2 = lw.mul(cphi, sth);
    let t2 = lw.name(t2, "c_phi_s_theta");
    let a = lw.mul(t, cpsi);
    let b = lw.mul(cphi, spsi);
    let r12 = lw.sub(a, b);
    let r12 = lw.name(r12, "r12");
    let a = lw.mul(t2, cpsi);
    let b = lw.mul(sphi, spsi);
    let r13 = lw.add(a, b);
    let r13 = lw.name(r13, "r13");
    let r21 = lw.mul(cth, spsi);
    let r21 = lw.name(r21, "r21");
    let a = lw.mul(t, spsi);
    let b = lw.mul(cphi, cpsi);
    let r22 = lw.add(a, b);
    let r22 = lw.name(r22, "r22");
    let a = lw.mul(t2, spsi);
    let b = lw.mul(sphi, cpsi);
    let r23 = lw.sub(a, b);
    let r23 = lw.name(r23, "r23");
    let r31 = lw.neg(sth);
    let r31 = lw.name(r31, "r31");
    let r32 = lw.mul(sphi, cth);
    let r32 = lw.name(r32, "r32");
    let r33 = lw.mul(cphi, cth);
    let r33 = lw.name(r33, "r33");
    [[r11, r12, r13], [r21, r22, r23], [r31, r32, r33]]
}

/// The position channels, in NED order.
pub const POSITION_CHANNELS: [Channel; 3] = [Channel::X, Channel::Y, Channel::Z];
