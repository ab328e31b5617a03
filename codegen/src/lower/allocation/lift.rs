//! Allocation B, lift-based and coordinated (docs/model.md §3.4): the
//! specific force f = U/m − g_e is split along the velocity; the wing's lift
//! supplies the normal part, the thrust the tangential part, and the roll
//! reference follows the lift direction.
use fsmc_dsl::model::{FlightPath, RollReference};

use super::{continuous_heading, Allocated, AllocationLaw, Context};
use crate::ir::*;
use crate::lower::builder::{Lw, Vec3, ONE, V, ZERO};
use crate::lower::LowerError;

/// The lift direction ŵ (NED) of the last good step.
pub struct Lift {
    dir: [SlotId; 3],
}

impl Lift {
    pub fn declare(lw: &mut Lw) -> Self {
        let dir = [
            ("lift_dir_n", 0.0),
            ("lift_dir_e", 0.0),
            ("lift_dir_d", -1.0),
        ]
        .map(|(n, init)| {
            lw.declare(
                n,
                init,
                "Last lift direction ŵ, NED (docs/model.md §3.4); starts straight up.",
            )
        });
        Lift { dir }
    }
}

/// The specific force split along the velocity.
struct Split {
    /// v̂ = v/|v|.
    v_hat: Vec3,
    /// f · v̂ [m/s²].
    f_t: V,
    /// |f − (f · v̂) v̂| [m/s²].
    f_normal: V,
    /// ŵ: the normal part's direction, or the last one when it is too small.
    w_hat: Vec3,
}

impl AllocationLaw for Lift {
    fn lower(&self, lw: &mut Lw, cx: &Context) -> Result<Allocated, LowerError> {
        let split = self.split(lw, cx);
        let (u1, sin_a, cos_a) = thrust_and_alpha(lw, cx, &split)?;
        let (u1, sin_a, cos_a) = match lw.m.options.alpha_protection {
            None => (u1, sin_a, cos_a),
            Some(k) => protect(lw, cx, k, u1, (sin_a, cos_a)),
        };
        lw.block("Desired body axes x_b = cα v̂ + sα ŵ, z_b = sα v̂ − cα ŵ, y_b = z_b × x_b → θ_d, ψ_d, φ_d");
        let mut xb = [ZERO; 3];
        let mut zb = [ZERO; 3];
        for i in 0..3 {
            let a = lw.mul(cos_a, split.v_hat[i]);
            let b = lw.mul(sin_a, split.w_hat[i]);
            let x = lw.add(a, b);
            xb[i] = lw.name(x, ["x_b_n", "x_b_e", "x_b_d"][i]);
            let a = lw.mul(sin_a, split.v_hat[i]);
            let b = lw.mul(cos_a, split.w_hat[i]);
            let z = lw.sub(a, b);
            zb[i] = lw.name(z, ["z_b_n", "z_b_e", "z_b_d"][i]);
        }
        let a = lw.mul(zb[0], xb[1]);
        let b = lw.mul(zb[1], xb[0]);
        let yb_d = lw.sub(a, b);
        let yb_d = lw.name(yb_d, "y_b_d");
        let xd = lw.clamp(xb[2], Operand::Lit(-1.0), ONE);
        let asn = lw.un(UnOp::Asin, xd);
        let th = lw.neg(asn);
        let th = lw.name(th, "theta_d_raw");
        let raw = lw.atan2(xb[1], xb[0]);
        let raw = lw.name(raw, "psi_d_atan2");
        let psi_d = continuous_heading(lw, cx, raw);
        let psi_d = lw.name(psi_d, "psi_d_raw");
        let phi_d = match lw.m.options.roll_reference {
            RollReference::CoordinatedTurn => {
                let x = lw.atan2(yb_d, zb[2]);
                lw.name(x, "phi_d_raw")
            }
            RollReference::Trajectory => lw.reference(RefField::Roll),
            RollReference::Zero => ZERO,
        };
        for i in 0..3 {
            lw.remember(self.dir[i], split.w_hat[i]);
        }
        Ok(Allocated {
            thrust_raw: u1,
            raw: [phi_d, th, psi_d],
            saturated: true,
        })
    }
}

impl Lift {
    /// f = U/m − g_e, v̂, f_t = f·v̂, f_n = f − f_t v̂, ŵ = f_n/|f_n|.
    fn split(&self, lw: &mut Lw, cx: &Context) -> Split {
        lw.block("Allocation, lift-based (docs/model.md §3.4): specific force f = U/m − g_e, split along the velocity");
        let fnames = ["f_n", "f_e", "f_d"];
        let mut f = [ZERO; 3];
        for i in 0..3 {
            let inv_m = lw.inv_mass();
            let a = lw.mul(cx.outer.force[i], inv_m);
            let a = if i == 2 {
                let g = lw.gravity();
                lw.sub(a, g)
            } else {
                a
            };
            f[i] = lw.name(a, fnames[i]);
        }
        let vh = match lw.m.options.flight_path {
            FlightPath::Ground => {
                let vel = cx.kin.vel;
                let vn = lw.norm3(vel);
                let vmin = lw.k(
                    "SPEED_FLOOR",
                    1.0e-6,
                    "Guards v̂ = v/|v| against |v| = 0 [m/s].",
                );
                let vn = lw.bin(BinOp::Max, vn, vmin);
                let vn = lw.name(vn, "speed");
                let inv_vn = lw.div(ONE, vn);
                let inv_vn = lw.name(inv_vn, "inv_speed");
                lw.scale3(vel, inv_vn, ["v_hat_n", "v_hat_e", "v_hat_d"])
            }
            FlightPath::Air => air_path(lw, cx),
        };
        let ft = lw.dot3(f, vh);
        let ft = lw.name(ft, "f_t");
        let mut fnv = [ZERO; 3];
        for (i, n) in ["f_normal_n", "f_normal_e", "f_normal_d"]
            .iter()
            .enumerate()
        {
            let x = lw.mul(ft, vh[i]);
            let x = lw.sub(f[i], x);
            fnv[i] = lw.name(x, n);
        }
        let fnn = lw.norm3(fnv);
        let fnn = lw.name(fnn, "f_normal");
        lw.block("Lift direction ŵ = f_n/|f_n|; the previous one while |f_n| < 0.01 g");
        let wmin_v = 0.01 * lw.m.plant.gravity;
        let wmin = lw.k(
            "LIFT_DIRECTION_MIN",
            wmin_v,
            "Below this normal specific force ŵ is kept: 0.01 g [m/s²].",
        );
        let wok = lw.bin(BinOp::Ge, fnn, wmin);
        let wok = lw.name(wok, "lift_dir_ok");
        let inv_fnn = lw.div(ONE, fnn);
        let inv_fnn = lw.name(inv_fnn, "inv_f_normal");
        let mut wv = [ZERO; 3];
        for (i, n) in ["w_hat_n", "w_hat_e", "w_hat_d"].iter().enumerate() {
            let x = lw.mul(fnv[i], inv_fnn);
            let prev = lw.prev(self.dir[i]);
            let x = lw.select(wok, x, prev);
            wv[i] = lw.name(x, n);
        }
        Split {
            v_hat: vh,
            f_t: ft,
            f_normal: fnn,
            w_hat: wv,
        }
    }
}

/// `flight_path air`: v̂ = R (cα cβ, sβ, sα cβ), the direction of the
/// air-relative velocity from the measured α, β and attitude (a unit vector
/// by construction). In a crosswind the wing's lift and the body then point
/// with the air, and the aircraft crabs (docs/model.md §3.4).
fn air_path(lw: &mut Lw, cx: &Context) -> Vec3 {
    lw.block("Flight path relative to the air: v̂ = R (cα cβ, sβ, sα cβ) (docs/model.md §3.4)");
    let (sa, ca) = lw.sincos(cx.kin.alpha, "alpha");
    let (sb, cb) = lw.sincos(cx.kin.beta, "beta");
    let u = lw.mul(ca, cb);
    let w = lw.mul(sa, cb);
    lw.mat_vec3(&cx.kin.rot, [u, sb, w], ["v_hat_n", "v_hat_e", "v_hat_d"])
}

/// Envelope protection (`alpha_protection k`, docs/model.md §3.4): the
/// measured α (led by `alpha_protection_lead τ`: α + τ q) beyond the
/// envelope, `e_α = max(0, α − α_max) − max(0, α_min − α)`,
/// turns the attitude demand away from the stall, `α_p = α_d − k e_α`, and
/// above α_max buys airspeed with thrust, `U1 + k m g max(0, α − α_max)`
/// (clamped to the thrust limits): path error traded for energy.
/// Returns U1 and sin, cos of α_p, from those of α_d and of `k e_α` by the
/// difference formulas (exactly α_d's when `e_α = 0`).
fn protect(lw: &mut Lw, cx: &Context, k: f64, u1: V, (sin_d, cos_d): (V, V)) -> (V, V, V) {
    lw.block("Envelope protection (docs/model.md §3.4): α_p = α_d − k e_α, U1 += k m g max(0, α_led − α_max)");
    let p = &lw.m.plant;
    let (amin, amax, weight) = (
        p.envelope.alpha.min,
        p.envelope.alpha.max,
        p.mass * p.gravity,
    );
    let k_amax = lw.k(
        "ALPHA_MAX",
        amax,
        "Angle-of-attack envelope, upper end [rad].",
    );
    let k_amin = lw.k(
        "ALPHA_MIN",
        amin,
        "Angle-of-attack envelope, lower end [rad].",
    );
    let k_gain = lw.k(
        "ALPHA_PROTECTION",
        k,
        "Envelope-protection gain k_α on the measured α beyond the envelope [1].",
    );
    let k_thrust = lw.k(
        "ALPHA_PROTECTION_THRUST",
        k * weight,
        "k_α m g: thrust per rad of measured α above α_max [N/rad].",
    );
    let alpha_m = match lw.m.options.alpha_protection_lead {
        None => cx.kin.alpha,
        Some(tau) => {
            let k_tau = lw.k(
                "ALPHA_PROTECTION_LEAD",
                tau,
                "Lead τ of the protected α, α + τ q [s]: the protection acts before the overshoot.",
            );
            let lead = lw.mul(k_tau, cx.kin.rate[1]);
            let a = lw.add(cx.kin.alpha, lead);
            lw.name(a, "alpha_led")
        }
    };
    let above = lw.sub(alpha_m, k_amax);
    let above = lw.bin(BinOp::Max, above, ZERO);
    let above = lw.name(above, "alpha_above_max");
    let below = lw.sub(k_amin, alpha_m);
    let below = lw.bin(BinOp::Max, below, ZERO);
    let excess = lw.sub(above, below);
    let excess = lw.name(excess, "alpha_excess");
    let back = lw.mul(k_gain, excess);
    let back = lw.name(back, "alpha_back");
    let (sb, cb) = lw.sincos(back, "alpha_back");
    let a = lw.mul(sin_d, cb);
    let b = lw.mul(cos_d, sb);
    let sin_a = lw.sub(a, b);
    let sin_a = lw.name(sin_a, "s_alpha_p");
    let a = lw.mul(cos_d, cb);
    let b = lw.mul(sin_d, sb);
    let cos_a = lw.add(a, b);
    let cos_a = lw.name(cos_a, "c_alpha_p");
    let boost = lw.mul(k_thrust, above);
    let u1 = lw.add(u1, boost);
    let (k_tmin, k_tmax) = lw.thrust_limits();
    let u1 = lw.clamp(u1, k_tmin, k_tmax);
    let u1 = lw.name(u1, "u1_protected");
    (u1, sin_a, cos_a)
}

/// How close to α_max [rad] a raw α_d counts as at α_max (docs/model.md §3.4),
/// in f64.
pub const STALL_RULE_TOLERANCE: f64 = 1e-9;

/// The same margin for an f32 program, in ulp of α_max: 1e-9 rad is below
/// half an f32 ulp at any α_max above 0.017 rad, so α_max − 1e-9 would round
/// to α_max and the rule would be decided by the last bit after all. The
/// iterate that lands on α_max comes out of about ten f32 operations, each
/// within ½ ulp; 64 ulp (1.9e-6 rad at α_max = 0.27) is well above that
/// and still far below any physical resolution (docs/precision.md).
pub const STALL_RULE_TOLERANCE_F32_ULP: f64 = 64.0;

/// The stall rule's margin in `precision`: [`STALL_RULE_TOLERANCE`] in f64,
/// [`STALL_RULE_TOLERANCE_F32_ULP`] ulp of `amax` in f32.
pub fn stall_rule_tolerance(precision: Precision, amax: f64) -> f64 {
    match precision {
        Precision::F64 => STALL_RULE_TOLERANCE,
        Precision::F32 => {
            let a = amax.abs() as f32;
            let ulp = (f32::from_bits(a.to_bits() + 1) - a) as f64;
            STALL_RULE_TOLERANCE_F32_ULP * ulp
        }
    }
}

/// The joint thrust / angle-of-attack solve on the trimmed lift curve: three
/// fixed-point iterations from U1 = 0. Returns U1 and sin, cos of α_d.
fn thrust_and_alpha(lw: &mut Lw, cx: &Context, sp: &Split) -> Result<(V, V, V), LowerError> {
    lw.block("Joint thrust / angle-of-attack solve on the trimmed lift curve, 3 iterations from U1 = 0 (docs/model.md §3.4)");
    let p = &lw.m.plant;
    let Some(curve) = p.trimmed_curve() else {
        return Err(LowerError(
            "C_m_delta_e = 0: no pitch balance for the trimmed lift curve".into(),
        ));
    };
    let (cl_trim0, cl_trima) = (curve.c_l_0, curve.c_l_alpha);
    if cl_trima == 0.0 || !cl_trima.is_finite() {
        return Err(LowerError("the trimmed lift curve has zero slope".into()));
    }
    let (cd_trim0, cd_trima) = (curve.c_d_0, curve.c_d_alpha);
    let (amin, amax) = (p.envelope.alpha.min, p.envelope.alpha.max);
    let inv_half_rho_s = 1.0 / (0.5 * p.rho * p.wing_area);
    let k_cl0 = lw.k(
        "C_L_TRIM_0",
        cl_trim0,
        "Trimmed lift curve C_L,trim(α) = C_L_TRIM_0 + C_L_TRIM_ALPHA α (δe from C_m = 0).",
    );
    let k_cla = lw.k(
        "INV_C_L_TRIM_ALPHA",
        1.0 / cl_trima,
        "1/(trimmed lift-curve slope) [rad].",
    );
    let k_cd0 = lw.knz(
        "C_D_TRIM_0",
        cd_trim0,
        "Trimmed drag C_D(α, δe_bal(α)) = C_D_TRIM_0 + C_D_TRIM_ALPHA α.",
    );
    let k_cda = lw.knz("C_D_TRIM_ALPHA", cd_trima, "Trimmed drag slope [1/rad].");
    let k_amin = lw.k(
        "ALPHA_MIN",
        amin,
        "Angle-of-attack envelope, lower end [rad].",
    );
    let k_amax = lw.k(
        "ALPHA_MAX",
        amax,
        "Angle-of-attack envelope, upper end [rad].",
    );
    let k_samax = lw.k("INV_SIN_ALPHA_MAX", 1.0 / amax.sin(), "1/sin α_max.");
    // The stall-thrust rule applies once α_d reaches α_max. The stall thrust
    // itself puts the next iterate exactly on α_max, so the test allows a
    // margin (1e-9 rad in f64, 64 ulp in f32): the branch must not be
    // decided by the last bit of rounding.
    let tolerance = stall_rule_tolerance(lw.prog.precision, amax);
    let at_max_doc = match lw.prog.precision {
        Precision::F64 => {
            "α_max − 1e-9 rad: from here on α_d counts as at α_max (stall-thrust rule).".to_string()
        }
        Precision::F32 => format!(
            "α_max − {tolerance:e} rad ({STALL_RULE_TOLERANCE_F32_ULP} f32 ulp): from here on α_d \
             counts as at α_max (stall-thrust rule)."
        ),
    };
    let k_at_max = lw.k("ALPHA_AT_MAX", amax - tolerance, &at_max_doc);
    let k_clmax = lw.k(
        "C_L_TRIM_AT_ALPHA_MAX",
        cl_trim0 + cl_trima * amax,
        "C_L,trim(α_max).",
    );
    let (k_tmin, k_tmax) = lw.thrust_limits();
    let k_hrs = lw.half_rho_s();
    let qbar_s = lw.mul(k_hrs, cx.kin.va2);
    let qbar_s = lw.name(qbar_s, "qbar_s");
    let k_ihrs = lw.k("INV_HALF_RHO_S", inv_half_rho_s, "1/(½ ρ S) [m/kg].");
    let inv_qbar_s = lw.mul(k_ihrs, cx.kin.inv_va2);
    let inv_qbar_s = lw.name(inv_qbar_s, "inv_qbar_s");
    let mass = lw.mass();
    let mfn = lw.mul(mass, sp.f_normal);
    let mfn = lw.name(mfn, "lift_wanted");
    let mft = lw.mul(mass, sp.f_t);
    let mft = lw.name(mft, "m_f_t");
    // stall thrust rule: (m |f_n| − q̄S C_L,trim(α_max)) / sin α_max
    let l = lw.mul(qbar_s, k_clmax);
    let st = lw.sub(mfn, l);
    let u1_stall = lw.mul(st, k_samax);
    let u1_stall = lw.name(u1_stall, "u1_stall");
    let mut u1 = ZERO;
    let mut cos_a = ZERO;
    let mut sin_a = ZERO;
    for it in 1..=3 {
        let lift_req = if it == 1 {
            mfn
        } else {
            let x = lw.mul(u1, sin_a);
            lw.sub(mfn, x)
        };
        let clr = lw.mul(lift_req, inv_qbar_s);
        let x = lw.sub(clr, k_cl0);
        let araw = lw.mul(x, k_cla);
        let araw = lw.name(araw, &format!("alpha_d_raw_{it}"));
        let ad = lw.clamp(araw, k_amin, k_amax);
        let alpha_d = lw.name(ad, &format!("alpha_d_{it}"));
        (sin_a, cos_a) = lw.sincos(alpha_d, &format!("alpha_d_{it}"));
        let cd = lw.lin(k_cd0, &[(k_cda, alpha_d)]);
        let dr = lw.mul(qbar_s, cd);
        let num = lw.add(mft, dr);
        let x = lw.div(num, cos_a);
        let x = lw.name(x, &format!("u1_drag_{it}"));
        let at_max = lw.bin(BinOp::Ge, araw, k_at_max);
        let mx = lw.bin(BinOp::Max, x, u1_stall);
        let x = lw.select(at_max, mx, x);
        let x = lw.clamp(x, k_tmin, k_tmax);
        u1 = lw.name(x, &format!("u1_{it}"));
    }
    Ok((u1, sin_a, cos_a))
}
