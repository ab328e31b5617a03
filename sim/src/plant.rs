//! The full 12-state 6-DoF Aerosonde plant of docs/model.md §1 (the reference for
//! closed-loop verification), its air data, and the wings-level trim.
//!
//! Independent of the controller and of `fsmc-dsl` by design: the plant is
//! the yardstick, so it shares no equations with what it measures. It shares
//! with the language only the airframe's data and the trimmed lift curve
//! (`fsmc-world`), both plain statements of the airframe, not of the control law.
pub use fsmc_world::{Aero, Gammas};
use nalgebra::Matrix3;
#[cfg(test)]
use nalgebra::Vector3;

use crate::rk4::rk4_step;
use crate::stall;

/// Airframe, propulsion and air parameters (docs/model.md §1, thesis
/// Table 3.2): the airframe a spec's plant block describes
/// ([`fsmc_world::Airframe`], shared with the language as plain data), so a
/// spec's plant is flown as written. `c_ell_*` are the rolling-moment
/// coefficients (the table's lateral "C_l…"). The equations of motion below
/// are the simulator's own.
pub type Aircraft = fsmc_world::Airframe;

/// The four plant inputs of docs/model.md §0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inputs {
    pub delta_e: f64,
    pub delta_a: f64,
    pub delta_r: f64,
    /// Throttle δt ∈ [0, 1].
    pub delta_t: f64,
}

/// Rotation body→NED of docs/model.md §1 (3-2-1 Euler angles).
pub fn rotation(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    let r = Rot::of(&Trig([sf, cf, st, ct, sp, cp])).0;
    Matrix3::new(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8])
}

/// The rotation body→NED (docs/model.md §1) as row-major plain floats: the hot
/// derivative multiplies by hand instead of building a `Matrix3`.
#[derive(Clone, Copy, Debug)]
struct Rot([f64; 9]);

impl Rot {
    #[inline(always)]
    fn of(t: &Trig) -> Rot {
        let [sf, cf, st, ct, sp, cp] = t.0;
        let (sfst, cfst) = (sf * st, cf * st);
        Rot([
            ct * cp,
            sfst * cp - cf * sp,
            cfst * cp + sf * sp,
            ct * sp,
            sfst * sp + cf * cp,
            cfst * sp - sf * cp,
            -st,
            sf * ct,
            cf * ct,
        ])
    }

    /// `R v` (body → NED).
    #[inline(always)]
    fn mul(&self, v: [f64; 3]) -> [f64; 3] {
        let r = &self.0;
        [
            r[0] * v[0] + r[1] * v[1] + r[2] * v[2],
            r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
            r[6] * v[0] + r[7] * v[1] + r[8] * v[2],
        ]
    }

    /// `Rᵀ v` (NED → body).
    #[inline(always)]
    fn tr_mul(&self, v: [f64; 3]) -> [f64; 3] {
        let r = &self.0;
        [
            r[0] * v[0] + r[3] * v[1] + r[6] * v[2],
            r[1] * v[0] + r[4] * v[1] + r[7] * v[2],
            r[2] * v[0] + r[5] * v[1] + r[8] * v[2],
        ]
    }
}

/// A linear coefficient set folded with its force or moment scale `k`
/// (docs/model.md §1): `k C_•0`, `k C_•α` (or β), the rate terms `k C_•q c/2`
/// (or `k C_•p b/2`, `k C_•r b/2`, which multiply `Va q`, `Va p`, `Va r`
/// since `q̄ (c/2Va) q ∝ Va q`) and the surface terms.
#[derive(Clone, Copy, Debug)]
struct Folded {
    k0: f64,
    angle: f64,
    p: f64,
    q: f64,
    r: f64,
    de: f64,
    da: f64,
    dr: f64,
}

impl Folded {
    /// Longitudinal `k (C0, Cα, Cq c/2, Cδe)`.
    fn lon(k: f64, half_c: f64, c: [f64; 4]) -> Folded {
        Folded {
            k0: k * c[0],
            angle: k * c[1],
            p: 0.0,
            q: k * c[2] * half_c,
            r: 0.0,
            de: k * c[3],
            da: 0.0,
            dr: 0.0,
        }
    }

    /// Lateral `k (C0, Cβ, Cp b/2, Cr b/2, Cδa, Cδr)`.
    fn lat(k: f64, half_b: f64, c: [f64; 6]) -> Folded {
        Folded {
            k0: k * c[0],
            angle: k * c[1],
            p: k * c[2] * half_b,
            q: 0.0,
            r: k * c[3] * half_b,
            de: 0.0,
            da: k * c[4],
            dr: k * c[5],
        }
    }

    /// The part fixed by the held surfaces (per step).
    #[inline(always)]
    fn held(&self, u: &Inputs) -> f64 {
        self.k0 + self.de * u.delta_e + self.da * u.delta_a + self.dr * u.delta_r
    }
}

/// Parameter products that do not depend on the state, computed once. Forces
/// are per unit mass; the roll and yaw moments come pre-multiplied by Γ
/// (`Γ3 C_ℓ + Γ4 C_n`, `Γ4 C_ℓ + Γ8 C_n`, docs/model.md §1–2), so each
/// derivative is a handful of multiply-adds.
#[derive(Clone, Copy, Debug)]
struct Precomputed {
    g: f64,
    inv_m: f64,
    /// ½ρS/m · (C_L, C_D, C_Y).
    lift: Folded,
    drag: Folded,
    side: Folded,
    /// ½ρSc/Jy · C_m.
    pitch: Folded,
    /// ½ρSb · (Γ3 C_ℓ + Γ4 C_n) and ½ρSb · (Γ4 C_ℓ + Γ8 C_n).
    roll: Folded,
    yaw: Folded,
    /// ½ρ S_prop C_prop / m, and times k_motor².
    prop: f64,
    prop_motor: f64,
    /// Γ3 k_Tp k_Ω², Γ4 k_Tp k_Ω² (the propeller torque in ṗ, ṙ).
    torque_p: f64,
    torque_r: f64,
    g1: f64,
    g2: f64,
    g5: f64,
    g6: f64,
    g7: f64,
    /// ½ρS/m and ½ρSc/Jy, the scales of the stall's coefficient changes.
    qs_m: f64,
    qsc_jy: f64,
}

impl Precomputed {
    fn new(a: &Aircraft) -> Precomputed {
        let gm = a.gammas();
        let (half_c, half_b) = (0.5 * a.chord, 0.5 * a.span);
        let qs = 0.5 * a.rho * a.wing_area;
        let qs_m = qs / a.mass;
        let qsb = qs * a.span;
        let lat = |ell: f64, n: f64, g_ell: f64, g_n: f64| g_ell * ell + g_n * n;
        let ell = [
            a.aero.c_ell_0,
            a.aero.c_ell_beta,
            a.aero.c_ell_p,
            a.aero.c_ell_r,
            a.aero.c_ell_delta_a,
            a.aero.c_ell_delta_r,
        ];
        let n = [
            a.aero.c_n_0,
            a.aero.c_n_beta,
            a.aero.c_n_p,
            a.aero.c_n_r,
            a.aero.c_n_delta_a,
            a.aero.c_n_delta_r,
        ];
        let combined = |g_ell: f64, g_n: f64| {
            let mut c = [0.0; 6];
            for i in 0..6 {
                c[i] = lat(ell[i], n[i], g_ell, g_n);
            }
            c
        };
        let prop = 0.5 * a.rho * a.s_prop * a.c_prop / a.mass;
        let torque = a.k_tp * a.k_omega * a.k_omega;
        Precomputed {
            g: a.gravity,
            inv_m: 1.0 / a.mass,
            lift: Folded::lon(
                qs_m,
                half_c,
                [
                    a.aero.c_l_0,
                    a.aero.c_l_alpha,
                    a.aero.c_l_q,
                    a.aero.c_l_delta_e,
                ],
            ),
            drag: Folded::lon(
                qs_m,
                half_c,
                [
                    a.aero.c_d_0,
                    a.aero.c_d_alpha,
                    a.aero.c_d_q,
                    a.aero.c_d_delta_e,
                ],
            ),
            side: Folded::lat(
                qs_m,
                half_b,
                [
                    a.aero.c_y_0,
                    a.aero.c_y_beta,
                    a.aero.c_y_p,
                    a.aero.c_y_r,
                    a.aero.c_y_delta_a,
                    a.aero.c_y_delta_r,
                ],
            ),
            pitch: Folded::lon(
                qs * a.chord / a.jy,
                half_c,
                [
                    a.aero.c_m_0,
                    a.aero.c_m_alpha,
                    a.aero.c_m_q,
                    a.aero.c_m_delta_e,
                ],
            ),
            roll: Folded::lat(qsb, half_b, combined(gm.g3, gm.g4)),
            yaw: Folded::lat(qsb, half_b, combined(gm.g4, gm.g8)),
            prop,
            prop_motor: prop * a.k_motor * a.k_motor,
            torque_p: gm.g3 * torque,
            torque_r: gm.g4 * torque,
            g1: gm.g1,
            g2: gm.g2,
            g5: gm.g5,
            g6: gm.g6,
            g7: gm.g7,
            qs_m,
            qsc_jy: qs * a.chord / a.jy,
        }
    }
}

/// What the held inputs and environment fix for a whole RK4 step: the
/// input-dependent parts of every force and moment, computed once per step
/// instead of once per stage.
#[derive(Clone, Copy, Debug)]
struct Held {
    lift: f64,
    drag: f64,
    side: f64,
    pitch: f64,
    roll: f64,
    yaw: f64,
    /// ½ρ S_prop C_prop (k_motor δt)² / m.
    thrust: f64,
    torque_p: f64,
    torque_r: f64,
    /// Extra NED force per unit mass, `None` when zero.
    force: Option<[f64; 3]>,
    /// Steady NED wind and body gust, `None` when zero.
    wind: Option<[f64; 3]>,
    gust: Option<[f64; 3]>,
}

/// The body of [`FullPlant::step`], a macro so that the RK4 stage closure is
/// defined inside each compiled variant (a closure inherits its enclosing
/// function's target features, and only then inlines into it).
macro_rules! step_body {
    ($plant:expr, $x:expr, $u:expr, $force:expr, $dt:expr) => {{
        let (plant, x) = ($plant, $x);
        let base = Trig::of(x);
        let held = plant.held($u, $force);
        rk4_step(x, $dt, |y| {
            let trig = base.shifted([y[6] - x[6], y[7] - x[7], y[8] - x[8]]);
            plant.derivatives_with(y, &trig, &held)
        })
    }};
}

/// The full 6-DoF plant (docs/model.md §1): parameters plus the environment
/// (steady NED wind, body gust). Stateless: the state `x = [pn pe pd u v w φ θ
/// ψ p q r]` is passed in, so one plant can step many states.
#[derive(Clone, Copy, Debug)]
pub struct FullPlant {
    aircraft: Aircraft,
    pre: Precomputed,
    /// Steady wind in NED [m/s].
    pub wind_ned: [f64; 3],
    /// Gust in body axes [m/s].
    pub gust_body: [f64; 3],
}

impl FullPlant {
    pub fn new(aircraft: Aircraft) -> FullPlant {
        FullPlant {
            aircraft,
            pre: Precomputed::new(&aircraft),
            wind_ned: [0.0; 3],
            gust_body: [0.0; 3],
        }
    }

    pub fn with_wind(mut self, wind_ned: [f64; 3]) -> FullPlant {
        self.wind_ned = wind_ned;
        self
    }

    pub fn with_gust(mut self, gust_body: [f64; 3]) -> FullPlant {
        self.gust_body = gust_body;
        self
    }

    pub fn aircraft(&self) -> &Aircraft {
        &self.aircraft
    }

    /// The steady wind, `None` when calm (the common case skips `Rᵀ w`).
    #[inline(always)]
    fn wind(&self) -> Option<[f64; 3]> {
        let w = self.wind_ned;
        (w != [0.0; 3]).then_some(w)
    }

    /// The gust, `None` when zero.
    #[inline(always)]
    fn gust(&self) -> Option<[f64; 3]> {
        let g = self.gust_body;
        (g != [0.0; 3]).then_some(g)
    }

    /// The per-step constants for inputs `u` and extra force `force_ned`.
    #[inline(always)]
    fn held(&self, u: &Inputs, force_ned: &[f64; 3]) -> Held {
        let k = &self.pre;
        let dt2 = u.delta_t * u.delta_t;
        let calm = |v: &[f64; 3]| v.iter().all(|c| *c == 0.0);
        Held {
            lift: k.lift.held(u),
            drag: k.drag.held(u),
            side: k.side.held(u),
            pitch: k.pitch.held(u),
            roll: k.roll.held(u),
            yaw: k.yaw.held(u),
            thrust: k.prop_motor * dt2,
            torque_p: k.torque_p * dt2,
            torque_r: k.torque_r * dt2,
            force: (!calm(force_ned)).then(|| force_ned.map(|f| f * k.inv_m)),
            wind: self.wind(),
            gust: self.gust(),
        }
    }

    /// True air data `(Va, α, β)` of state `x`.
    pub fn air_data(&self, x: &[f64; 12]) -> (f64, f64, f64) {
        let rot = Rot::of(&Trig::of(x));
        let [ur, vr, wr] = relative_velocity(x, &rot, &self.wind(), &self.gust());
        air_data_of(ur, vr, wr)
    }

    /// The measurement the controller sees: the true state and true air data.
    pub fn measure(&self, x: &[f64; 12]) -> fsmc_runtime::State {
        let (va, alpha, beta) = self.air_data(x);
        fsmc_runtime::State::from_array(*x, va, alpha, beta)
    }

    /// State derivative (docs/model.md §1) with `force_ned` [N] an extra force in
    /// NED (the scenario disturbance).
    #[inline]
    pub fn derivatives(&self, x: &[f64; 12], u: &Inputs, force_ned: &[f64; 3]) -> [f64; 12] {
        self.derivatives_with(x, &Trig::of(x), &self.held(u, force_ned))
    }

    /// [`FullPlant::derivatives`] with the Euler angles' sines and cosines and
    /// the per-step constants given (docs/model.md §1, coefficients folded in
    /// [`Precomputed`]).
    #[inline(always)]
    fn derivatives_with(&self, x: &[f64; 12], trig: &Trig, h: &Held) -> [f64; 12] {
        let k = &self.pre;
        let [u, v, w] = [x[3], x[4], x[5]];
        let (p, q, r) = (x[9], x[10], x[11]);
        let [sf, cf, st, ct, _, _] = trig.0;
        let rot = Rot::of(trig);

        // Air data: α = atan2(wr, ur), β = asin(vr/Va), once per stage.
        let [ur, vr, wr] = relative_velocity(x, &rot, &h.wind, &h.gust);
        let nxz2 = ur * ur + wr * wr;
        let va2 = nxz2 + vr * vr;
        let va = va2.sqrt();
        let nxz = nxz2.sqrt();
        let (alpha, ca, sa) = if ur > 0.0 {
            // atan(wr/ur) = atan2(wr, ur) for ur > 0, and cheaper.
            let inv = 1.0 / nxz;
            ((wr / ur).atan(), ur * inv, wr * inv)
        } else if nxz > 0.0 {
            let inv = 1.0 / nxz;
            (wr.atan2(ur), ur * inv, wr * inv)
        } else {
            (0.0, 1.0, 0.0)
        };
        let beta = if va > 0.0 {
            (vr / va).clamp(-1.0, 1.0).asin()
        } else {
            0.0
        };

        // Forces per unit mass and moments (over Γ, Jy): q̄S C = Va² (held +
        // C_α α) + Va (rate terms), the rate terms' 1/Va folded away. Each
        // sum adds its α or β term last: those come from atan/asin, the
        // slowest link of the chain from one RK4 stage to the next.
        let (vp, vq, vr_) = (va * p, va * q, va * r);
        let lift0 = va2 * h.lift + k.lift.q * vq;
        let drag0 = va2 * h.drag + k.drag.q * vq;
        let (lift_a, drag_a) = (va2 * k.lift.angle, va2 * k.drag.angle);
        let thrust = h.thrust - k.prop * va2;
        let [fx, fy, fz] = match &h.force {
            None => [0.0; 3],
            Some(f) => rot.tr_mul(*f),
        };
        let gct = k.g * ct;
        // Body x and z aerodynamic force: (sα C_L − cα C_D, −sα C_D − cα C_L).
        let ax = (sa * lift0 - ca * drag0) + (sa * lift_a - ca * drag_a) * alpha;
        let az = (sa * drag0 + ca * lift0) + (sa * drag_a + ca * lift_a) * alpha;
        let beta_term =
            |c: &Folded, held: f64| (va2 * held + (c.p * vp + c.r * vr_), va2 * c.angle);
        let (side0, side_b) = beta_term(&k.side, h.side);
        let (roll0, roll_b) = beta_term(&k.roll, h.roll);
        let (yaw0, yaw_b) = beta_term(&k.yaw, h.yaw);
        let pitch0 = va2 * h.pitch + k.pitch.q * vq;
        let pitch_a = va2 * k.pitch.angle;

        let mut q_dot = (k.g5 * p * r - k.g6 * (p * p - r * r) + pitch0) + pitch_a * alpha;
        // Beyond the stall onset only (docs/model.md §1.1): inside it the
        // linear plant's operations are untouched, bit for bit.
        let (ax, az) = match stall::excess(&self.aircraft.aero, &self.aircraft.stall, alpha, sa, ca)
        {
            None => (ax, az),
            Some([dl, dd, dm]) => {
                let (dl, dd) = (va2 * k.qs_m * dl, va2 * k.qs_m * dd);
                q_dot += va2 * k.qsc_jy * dm;
                (ax + (sa * dl - ca * dd), az + (sa * dd + ca * dl))
            }
        };

        let pos = rot.mul([u, v, w]);
        let inv_ct = 1.0 / ct;
        let qr = q * sf + r * cf;
        [
            pos[0],
            pos[1],
            pos[2],
            (r * v - q * w + (thrust - k.g * st + fx)) + ax,
            (p * w - r * u + (gct * sf + fy + side0)) + side_b * beta,
            (q * u - p * v + (gct * cf + fz)) - az,
            p + qr * (st * inv_ct),
            q * cf - r * sf,
            qr * inv_ct,
            (k.g1 * p * q - k.g2 * q * r + (roll0 - h.torque_p)) + roll_b * beta,
            q_dot,
            (k.g7 * p * q - k.g1 * q * r + (yaw0 - h.torque_r)) + yaw_b * beta,
        ]
    }

    /// One RK4 step of length `dt`, inputs and force held over the step.
    /// The input-dependent constants are folded once per step, and the
    /// stages' angle sines and cosines come from those at `x` by the
    /// addition theorem (the stage increments are small): 3 `sin_cos` calls
    /// per step instead of 12.
    #[inline]
    pub fn step(&self, x: &[f64; 12], u: &Inputs, force_ned: &[f64; 3], dt: f64) -> [f64; 12] {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.step_avx2(x, u, force_ned, dt) };
        }
        self.step_generic(x, u, force_ned, dt)
    }

    /// [`FullPlant::step`] compiled for AVX2 (VEX three-operand encoding,
    /// ≈ 15 % faster). Bit-identical to [`FullPlant::step_generic`]: the
    /// same IEEE operations in the same order (Rust never fuses a multiply
    /// and an add on its own), only encoded differently.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn step_avx2(&self, x: &[f64; 12], u: &Inputs, force_ned: &[f64; 3], dt: f64) -> [f64; 12] {
        step_body!(self, x, u, force_ned, dt)
    }

    #[inline(always)]
    fn step_generic(&self, x: &[f64; 12], u: &Inputs, force_ned: &[f64; 3], dt: f64) -> [f64; 12] {
        step_body!(self, x, u, force_ned, dt)
    }

    /// Wings-level, constant-altitude trim at airspeed `va` (no wind), heading
    /// north at the origin. Lateral trim is the zero-deflection one, exact
    /// when `C_Y0 = C_ℓ0 = C_n0 = 0` and `k_Tp = 0` (Table 3.2).
    pub fn trim(&self, va: f64) -> Result<Trim, TrimError> {
        let a = &self.aircraft;
        if !(va.is_finite() && va > 0.0) {
            return Err(TrimError::BadAirspeed(va));
        }
        let qs = 0.5 * a.rho * a.wing_area * va * va;
        // Fz = 0 with θ = α (γ = 0) on the trimmed curves (δe from pitch
        // balance C_m = 0, q = 0), as a function of α alone.
        let fz = |al: f64| {
            let t = self.trimmed(al);
            a.mass * a.gravity * al.cos() + qs * (-al.sin() * t.c_d - al.cos() * t.c_l)
        };
        let mut al = 0.1;
        let mut converged = false;
        for _ in 0..100 {
            let h = 1e-7;
            let d = (fz(al + h) - fz(al - h)) / (2.0 * h);
            if d == 0.0 || !d.is_finite() {
                break;
            }
            let step = fz(al) / d;
            al -= step.clamp(-0.2, 0.2);
            if step.abs() < 1e-15 {
                converged = true;
                break;
            }
        }
        // Newton may stop one ulp short of 1e-15 steps; accept a tiny residual.
        if !converged && (!al.is_finite() || fz(al).abs() >= 1e-9) {
            return Err(TrimError::NoConvergence(va));
        }
        let fsmc_world::Trimmed {
            delta_e,
            c_l: cl,
            c_d: cd,
        } = self.trimmed(al);
        let thrust = a.mass * a.gravity * al.sin() - qs * (-al.cos() * cd + al.sin() * cl);
        let delta_t = a
            .throttle_for(thrust, va)
            .filter(|dt| *dt <= 1.0)
            .ok_or(TrimError::NoThrottle(va))?;
        let inputs = Inputs {
            delta_e,
            delta_a: 0.0,
            delta_r: 0.0,
            delta_t,
        };
        let state = [
            0.0,
            0.0,
            0.0,
            va * al.cos(),
            0.0,
            va * al.sin(),
            0.0,
            al,
            0.0,
            0.0,
            0.0,
            0.0,
        ];
        let still = FullPlant::new(*a);
        let d = still.derivatives(&state, &inputs, &[0.0; 3]);
        let residual = d[3..].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        // A trim the model cannot hold (overflow at absurd airspeeds) is no trim.
        if residual.is_nan() || residual > 1e-6 {
            return Err(TrimError::NoConvergence(va));
        }
        Ok(Trim {
            va,
            alpha: al,
            theta: al,
            delta_e,
            delta_t,
            thrust,
            inputs,
            state,
            residual,
        })
    }
}

impl FullPlant {
    /// The wings-level state at airspeed `va` [m/s] (origin, heading north)
    /// of an aircraft released there: its trim's when it trims; otherwise
    /// level flight at the α the linear trimmed lift curve would need,
    /// clamped inside the stall onsets (and ±0.5 rad) — it cannot hold level
    /// flight, and the controller flies it from there.
    pub fn release(&self, va: f64) -> [f64; 12] {
        if let Ok(t) = self.trim(va) {
            return t.state;
        }
        let a = &self.aircraft;
        let wanted = a.trimmed_alpha_for(a.level_lift(va));
        let s = &a.stall;
        let alpha = if wanted.is_finite() {
            wanted.clamp(s.alpha_min.max(-0.5), s.alpha_max.min(0.5))
        } else {
            0.0
        };
        let mut x = [0.0; 12];
        (x[3], x[5], x[7]) = (va * alpha.cos(), va * alpha.sin(), alpha);
        x
    }

    /// The trimmed elevator, lift and drag at α [rad] on this plant's
    /// curves: [`Aircraft::trimmed`] inside the stall onsets, and beyond
    /// them with the stall's changes (docs/model.md §1.1), the elevator
    /// balancing the stalled moment too.
    pub fn trimmed(&self, alpha: f64) -> fsmc_world::Trimmed {
        let a = &self.aircraft;
        let t = a.trimmed(alpha);
        let (sa, ca) = alpha.sin_cos();
        match stall::excess(&a.aero, &a.stall, alpha, sa, ca) {
            None => t,
            Some([dl, dd, dm]) => {
                let de = if a.aero.c_m_delta_e != 0.0 {
                    -dm / a.aero.c_m_delta_e
                } else {
                    0.0
                };
                fsmc_world::Trimmed {
                    delta_e: t.delta_e + de,
                    c_l: t.c_l + dl + a.aero.c_l_delta_e * de,
                    c_d: t.c_d + dd + a.aero.c_d_delta_e * de,
                }
            }
        }
    }
}

/// Body-axis air-relative velocity `[ur vr wr]` (docs/model.md §1 air data);
/// `None` skips a zero wind or gust.
#[inline(always)]
fn relative_velocity(
    x: &[f64; 12],
    rot: &Rot,
    wind: &Option<[f64; 3]>,
    gust: &Option<[f64; 3]>,
) -> [f64; 3] {
    let vb = [x[3], x[4], x[5]];
    match (wind, gust) {
        (None, None) => vb,
        (None, Some(g)) => [vb[0] - g[0], vb[1] - g[1], vb[2] - g[2]],
        (Some(w), g) => {
            let wb = rot.tr_mul(*w);
            let g = g.unwrap_or([0.0; 3]);
            [
                vb[0] - (wb[0] + g[0]),
                vb[1] - (wb[1] + g[1]),
                vb[2] - (wb[2] + g[2]),
            ]
        }
    }
}

/// `[sin φ, cos φ, sin θ, cos θ, sin ψ, cos ψ]`.
#[derive(Clone, Copy, Debug)]
struct Trig([f64; 6]);

impl Trig {
    #[inline(always)]
    fn of(x: &[f64; 12]) -> Trig {
        let (sf, cf) = x[6].sin_cos();
        let (st, ct) = x[7].sin_cos();
        let (sp, cp) = x[8].sin_cos();
        Trig([sf, cf, st, ct, sp, cp])
    }

    /// The sines and cosines of the angles plus `d` (exact differences of
    /// nearby floats): addition theorem with Taylor series of sin d and
    /// cos d − 1 (truncation < 1e-18 for |d| ≤ 0.1, coefficients as constant
    /// reciprocals so no division); larger steps call `sin_cos`.
    #[inline(always)]
    fn shifted(&self, d: [f64; 3]) -> Trig {
        const S3: f64 = -1.0 / 6.0;
        const S5: f64 = 1.0 / 120.0;
        const S7: f64 = -1.0 / 5040.0;
        const S9: f64 = 1.0 / 362880.0;
        const C2: f64 = -0.5;
        const C4: f64 = 1.0 / 24.0;
        const C6: f64 = -1.0 / 720.0;
        const C8: f64 = 1.0 / 40320.0;
        const C10: f64 = -1.0 / 3628800.0;
        let mut out = [0.0; 6];
        for i in 0..3 {
            let (s0, c0) = (self.0[2 * i], self.0[2 * i + 1]);
            let di = d[i];
            if di == 0.0 {
                out[2 * i] = s0;
                out[2 * i + 1] = c0;
                continue;
            }
            // sin d and cos d − 1.
            let (sd, cm1) = if di.abs() <= 0.1 {
                // Estrin's scheme: a shorter dependency chain than Horner's.
                let d2 = di * di;
                let d4 = d2 * d2;
                let sd = di + di * d2 * ((S3 + d2 * S5) + d4 * (S7 + d2 * S9));
                let cm1 = d2 * ((C2 + d2 * C4) + d4 * ((C6 + d2 * C8) + d4 * C10));
                (sd, cm1)
            } else {
                let (sd, cd) = di.sin_cos();
                (sd, cd - 1.0)
            };
            out[2 * i] = s0 + (c0 * sd + s0 * cm1);
            out[2 * i + 1] = c0 + (c0 * cm1 - s0 * sd);
        }
        Trig(out)
    }
}

/// `(Va, α, β)` from the body air-relative velocity.
pub fn air_data_of(ur: f64, vr: f64, wr: f64) -> (f64, f64, f64) {
    let va = (ur * ur + vr * vr + wr * wr).sqrt();
    let alpha = if ur == 0.0 && wr == 0.0 {
        0.0
    } else {
        wr.atan2(ur)
    };
    let beta = if va > 0.0 {
        (vr / va).clamp(-1.0, 1.0).asin()
    } else {
        0.0
    };
    (va, alpha, beta)
}

/// A wings-level trim (docs/model.md §1 check values).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trim {
    pub va: f64,
    pub alpha: f64,
    pub theta: f64,
    pub delta_e: f64,
    pub delta_t: f64,
    /// Thrust [N].
    pub thrust: f64,
    pub inputs: Inputs,
    /// Trim state at the origin heading north.
    pub state: [f64; 12],
    /// Largest |derivative| over u…r (all but position).
    pub residual: f64,
}

impl Trim {
    /// The trim state placed at `position` (NED) with heading `psi`.
    pub fn state_at(&self, position: [f64; 3], psi: f64) -> [f64; 12] {
        let mut x = self.state;
        x[0..3].copy_from_slice(&position);
        x[8] = psi;
        x
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TrimError {
    BadAirspeed(f64),
    NoConvergence(f64),
    /// The drag needs negative thrust below what δt = 0 gives, or more
    /// than δt = 1 gives.
    NoThrottle(f64),
}

impl std::fmt::Display for TrimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TrimError::BadAirspeed(v) => write!(
                f,
                "airspeed {} m/s is not positive and finite",
                crate::fmt::num(*v)
            ),
            TrimError::NoConvergence(v) => {
                write!(f, "trim at {} m/s did not converge", crate::fmt::num(*v))
            }
            TrimError::NoThrottle(v) => write!(
                f,
                "no throttle in [0, 1] trims at {} m/s",
                crate::fmt::num(*v)
            ),
        }
    }
}

impl std::error::Error for TrimError {}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn gammas_match_constants() {
        let g = Aircraft::aerosonde().gammas();
        assert!(close(g.gamma, 1.43562344, 1e-12));
        assert!(close(g.g1, 0.12147151902172897, 1e-14));
        assert!(close(g.g2, 0.7746545013224356, 1e-14));
        assert!(close(g.g3, 1.2252516579138606, 1e-14));
        assert!(close(g.g4, 0.0838660031909203, 1e-14));
        assert!(close(g.g5, 0.8234361233480175, 1e-14));
        assert!(close(g.g6, 0.10607929515418502, 1e-14));
        assert!(close(g.g7, -0.16826312058543708, 1e-14));
        assert!(close(g.g8, 0.5742452909517832, 1e-14));
    }

    #[test]
    fn trim_at_20_and_15() {
        let plant = FullPlant::new(Aircraft::aerosonde());
        let t = plant.trim(20.0).unwrap();
        assert!(t.residual < 1e-10, "residual {}", t.residual);
        assert!(close(t.alpha, 0.17144894914161504, 1e-12));
        assert!(close(t.delta_e, -0.17706120134762746, 1e-12));
        assert!(close(t.delta_t, 0.2766146025833022, 1e-12));
        assert!(close(t.thrust, 11.529337670913106, 1e-9));
        assert!(close(t.state[3], 19.706771915626184, 1e-11));
        assert!(close(t.state[5], 3.4122046634818144, 1e-11));
        let t = plant.trim(15.0).unwrap();
        assert!(t.residual < 1e-10, "residual {}", t.residual);
        assert!(close(t.alpha, 0.35961054397057496, 1e-12));
        assert!(close(t.delta_e, -0.32006401341763696, 1e-12));
        assert!(close(t.delta_t, 0.22182881445717154, 1e-12));
        assert!(plant.trim(0.0).is_err());
        assert!(plant.trim(f64::NAN).is_err());
    }

    /// Holding the trim keeps every state but pn constant.
    #[test]
    fn no_trim_beyond_full_throttle() {
        let plant = FullPlant::new(Aircraft::aerosonde());
        // 1e9 m/s would need δt ≈ 1.3e7: not a trim.
        assert_eq!(plant.trim(1e9).unwrap_err(), TrimError::NoThrottle(1e9));
        assert!(plant.trim(f64::NAN).is_err());
        assert!(plant.trim(20.0).unwrap().delta_t <= 1.0);
    }

    #[test]
    fn trim_is_an_equilibrium() {
        let plant = FullPlant::new(Aircraft::aerosonde());
        let t = plant.trim(20.0).unwrap();
        let mut x = t.state;
        for _ in 0..1000 {
            x = plant.step(&x, &t.inputs, &[0.0; 3], 0.01);
        }
        assert!(close(
            x[0],
            t.state[3] * t.alpha.cos() * 10.0 + t.state[5] * t.alpha.sin() * 10.0,
            1e-8
        ));
        for (i, (xi, ti)) in x.iter().zip(&t.state).enumerate().skip(1) {
            assert!(
                close(*xi, *ti, 1e-9),
                "state {i}: {} vs {}",
                x[i],
                t.state[i]
            );
        }
    }

    #[test]
    fn rotation_is_orthogonal() {
        for &(f, t, p) in &[(0.3, -0.7, 2.1), (-1.2, 1.4, -3.0), (0.0, 0.0, 0.0)] {
            let r = rotation(f, t, p);
            let e = r.transpose() * r - Matrix3::identity();
            assert!(e.abs().max() < 1e-15);
            assert!((r.determinant() - 1.0).abs() < 1e-14);
        }
        // Pure yaw rotates body x (nose) towards east.
        let r = rotation(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let v = r * Vector3::new(1.0, 0.0, 0.0);
        assert!(close(v.y, 1.0, 1e-15));
    }

    /// The Γ form equals J⁻¹(M − ω × Jω) (docs/corrections.md item 22's check).
    #[test]
    fn gamma_form_equals_inertia_inverse() {
        let a = Aircraft::aerosonde();
        let g = a.gammas();
        let j = Matrix3::new(a.jx, 0.0, -a.jxz, 0.0, a.jy, 0.0, -a.jxz, 0.0, a.jz);
        let jinv = j.try_inverse().unwrap();
        for &(p, q, r, l, m, n) in &[
            (0.3, -0.2, 0.5, 0.0, 0.0, 0.0),
            (1.1, 0.7, -0.9, 0.4, -0.3, 0.2),
            (-2.0, 0.1, 0.3, -1.0, 2.0, 0.5),
        ] {
            let w = Vector3::new(p, q, r);
            let exact = jinv * (Vector3::new(l, m, n) - w.cross(&(j * w)));
            let pd = g.g1 * p * q - g.g2 * q * r + g.g3 * l + g.g4 * n;
            let qd = g.g5 * p * r - g.g6 * (p * p - r * r) + m / a.jy;
            let rd = g.g7 * p * q - g.g1 * q * r + g.g4 * l + g.g8 * n;
            assert!((exact - Vector3::new(pd, qd, rd)).abs().max() < 1e-13);
        }
    }

    /// With ρ = 0 (aero and propeller off) the plant falls freely.
    #[test]
    fn free_fall_without_air() {
        let mut a = Aircraft::aerosonde();
        a.rho = 0.0;
        let plant = FullPlant::new(a);
        let (u0, w0) = (12.0, -3.0);
        let theta: f64 = 0.2;
        let mut x = [
            0.0, 0.0, -100.0, u0, 0.0, w0, 0.0, theta, 0.4, 0.0, 0.0, 0.0,
        ];
        let inputs = Inputs::default();
        let dt = 0.01;
        for _ in 0..500 {
            x = plant.step(&x, &inputs, &[0.0; 3], dt);
        }
        let t = 5.0;
        let r = rotation(0.0, theta, 0.4);
        let v0 = r * Vector3::new(u0, 0.0, w0);
        let pos = Vector3::new(0.0, 0.0, -100.0)
            + v0 * t
            + Vector3::new(0.0, 0.0, 0.5 * a.gravity * t * t);
        let vel = v0 + Vector3::new(0.0, 0.0, a.gravity * t);
        let vb = r.transpose() * vel;
        for i in 0..3 {
            assert!(close(x[i], pos[i], 1e-9), "pos {i}");
            assert!(close(x[3 + i], vb[i], 1e-10), "vel {i}");
        }
        assert!(close(x[7], theta, 1e-15) && x[9..].iter().all(|v| *v == 0.0));
    }

    /// A NED force accelerates the point mass by F/m, in any attitude.
    #[test]
    fn extra_force_is_ned() {
        let mut a = Aircraft::aerosonde();
        a.rho = 0.0;
        a.gravity = 0.0;
        let plant = FullPlant::new(a);
        let x = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, -0.3, 1.0, 0.0, 0.0, 0.0];
        let f = [13.5, -27.0, 6.75];
        let d = plant.derivatives(&x, &Inputs::default(), &f);
        let acc = rotation(0.5, -0.3, 1.0) * Vector3::new(d[3], d[4], d[5]);
        assert!((acc - Vector3::new(1.0, -2.0, 0.5)).abs().max() < 1e-14);
    }

    #[test]
    fn air_data_with_wind() {
        let plant = FullPlant::new(Aircraft::aerosonde()).with_wind([5.0, 0.0, 0.0]);
        // Heading north at 20 m/s ground speed into a 5 m/s tail wind: Va = 15.
        let x = [0.0, 0.0, 0.0, 20.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let (va, al, be) = plant.air_data(&x);
        assert!(close(va, 15.0, 1e-14) && al == 0.0 && be == 0.0);
        // Cross wind from the west (blowing east) gives negative sideslip.
        let plant = FullPlant::new(Aircraft::aerosonde()).with_wind([0.0, 3.0, 0.0]);
        let (va, _, be) = plant.air_data(&x);
        assert!(close(va, (400.0f64 + 9.0).sqrt(), 1e-13));
        assert!(close(be, (-3.0 / va).asin(), 1e-15));
        let gusty = FullPlant::new(Aircraft::aerosonde()).with_gust([0.0, 0.0, 2.0]);
        let (_, al, _) = gusty.air_data(&x);
        assert!(close(al, (-2.0f64).atan2(20.0), 1e-15));
    }
}

#[cfg(test)]
mod order_tests {
    use super::*;

    /// The stage sines/cosines from the addition theorem match `sin_cos`.
    #[test]
    fn shifted_trig_matches_direct() {
        let x = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.7, -1.3, 2.9, 0.0, 0.0, 0.0];
        let base = Trig::of(&x);
        for d in [1e-9, -3e-4, 0.02, -0.0999, 0.1, 0.35] {
            let mut y = x;
            for v in &mut y[6..9] {
                *v += d;
            }
            let got = base.shifted([y[6] - x[6], y[7] - x[7], y[8] - x[8]]);
            let want = Trig::of(&y);
            for i in 0..6 {
                assert!((got.0[i] - want.0[i]).abs() < 4e-16, "d={d} i={i}");
            }
        }
    }

    /// RK4 on the full plant: the error ratio is ≈ 16 when dt halves
    /// (constant, off-trim inputs keep the right-hand side smooth).
    #[test]
    fn rk4_is_fourth_order_on_the_plant() {
        let plant = FullPlant::new(Aircraft::aerosonde());
        let trim = plant.trim(20.0).unwrap();
        let u = Inputs {
            delta_a: 0.05,
            delta_e: trim.delta_e + 0.05,
            delta_r: -0.02,
            delta_t: 0.5,
        };
        let run = |n: usize| {
            let dt = 2.0 / n as f64;
            let mut x = trim.state;
            for _ in 0..n {
                x = plant.step(&x, &u, &[0.0; 3], dt);
            }
            x
        };
        let exact = run(6400);
        let err = |n: usize| {
            let x = run(n);
            (0..12).map(|i| (x[i] - exact[i]).abs()).fold(0.0, f64::max)
        };
        let (e1, e2, e3) = (err(50), err(100), err(200));
        let (r1, r2) = (e1 / e2, e2 / e3);
        assert!(
            (r1 - 16.0).abs() < 2.0 && (r2 - 16.0).abs() < 2.0,
            "ratios {r1} {r2}"
        );
    }
}

#[cfg(test)]
mod folded_tests {
    use super::*;

    /// docs/model.md §1 written out plainly (no folding, nalgebra), the check on
    /// the folded hot derivative.
    fn plain(plant: &FullPlant, x: &[f64; 12], u: &Inputs, f_ned: &[f64; 3]) -> [f64; 12] {
        let a = plant.aircraft();
        let g = a.gammas();
        let r = rotation(x[6], x[7], x[8]);
        let vb = Vector3::new(x[3], x[4], x[5]);
        let vrel =
            vb - (r.transpose() * Vector3::from(plant.wind_ned) + Vector3::from(plant.gust_body));
        let (va, al, be) = air_data_of(vrel.x, vrel.y, vrel.z);
        let (p, q, rr) = (x[9], x[10], x[11]);
        let (qc, pb, rb) = (
            a.chord / (2.0 * va) * q,
            a.span / (2.0 * va) * p,
            a.span / (2.0 * va) * rr,
        );
        let (de, da, dr) = (u.delta_e, u.delta_a, u.delta_r);
        let cl = a.aero.c_l_0 + a.aero.c_l_alpha * al + a.aero.c_l_q * qc + a.aero.c_l_delta_e * de;
        let cd = a.aero.c_d_0 + a.aero.c_d_alpha * al + a.aero.c_d_q * qc + a.aero.c_d_delta_e * de;
        let cm = a.aero.c_m_0 + a.aero.c_m_alpha * al + a.aero.c_m_q * qc + a.aero.c_m_delta_e * de;
        let lat = |c: [f64; 6]| c[0] + c[1] * be + c[2] * pb + c[3] * rb + c[4] * da + c[5] * dr;
        let cy = lat([
            a.aero.c_y_0,
            a.aero.c_y_beta,
            a.aero.c_y_p,
            a.aero.c_y_r,
            a.aero.c_y_delta_a,
            a.aero.c_y_delta_r,
        ]);
        let cell = lat([
            a.aero.c_ell_0,
            a.aero.c_ell_beta,
            a.aero.c_ell_p,
            a.aero.c_ell_r,
            a.aero.c_ell_delta_a,
            a.aero.c_ell_delta_r,
        ]);
        let cn = lat([
            a.aero.c_n_0,
            a.aero.c_n_beta,
            a.aero.c_n_p,
            a.aero.c_n_r,
            a.aero.c_n_delta_a,
            a.aero.c_n_delta_r,
        ]);
        let qs = 0.5 * a.rho * va * va * a.wing_area;
        let (sa, ca) = al.sin_cos();
        let (st, ct) = x[7].sin_cos();
        let (sf, cf) = x[6].sin_cos();
        let mg = a.mass * a.gravity;
        let fe = r.transpose() * Vector3::from(*f_ned);
        let fx = -mg * st + qs * (-ca * cd + sa * cl) + a.thrust(u.delta_t, va) + fe.x;
        let fy = mg * ct * sf + qs * cy + fe.y;
        let fz = mg * ct * cf + qs * (-sa * cd - ca * cl) + fe.z;
        let kt = a.k_tp * a.k_omega * u.delta_t;
        let l = qs * a.span * cell - kt * a.k_omega * u.delta_t;
        let (ma, n) = (qs * a.chord * cm, qs * a.span * cn);
        let pos = r * vb;
        let m = a.mass;
        [
            pos.x,
            pos.y,
            pos.z,
            rr * x[4] - q * x[5] + fx / m,
            p * x[5] - rr * x[3] + fy / m,
            q * x[3] - p * x[4] + fz / m,
            p + q * sf * st / ct + rr * cf * st / ct,
            q * cf - rr * sf,
            (q * sf + rr * cf) / ct,
            g.g1 * p * q - g.g2 * q * rr + g.g3 * l + g.g4 * n,
            g.g5 * p * rr - g.g6 * (p * p - rr * rr) + ma / a.jy,
            g.g7 * p * q - g.g1 * q * rr + g.g4 * l + g.g8 * n,
        ]
    }

    /// Every coefficient live (the Aerosonde zeros C_Lq, C_Dq, C_Y0, C_Yp,
    /// k_Tp… made non-zero) so a folding slip in any term shows.
    fn busy() -> Aircraft {
        let mut a = Aircraft::aerosonde();
        a.aero.c_l_q = 7.95;
        a.aero.c_d_q = 0.4;
        a.aero.c_d_delta_e = 0.05;
        a.aero.c_y_0 = 0.01;
        a.aero.c_y_p = 0.07;
        a.aero.c_y_r = 0.11;
        a.aero.c_y_delta_a = 0.02;
        a.aero.c_ell_0 = 0.003;
        a.aero.c_n_0 = -0.002;
        a.k_tp = 1e-4;
        a.k_omega = 30.0;
        a
    }

    fn states() -> [[f64; 12]; 3] {
        [
            [
                1.0, 2.0, -50.0, 19.0, 1.5, 2.5, 0.3, 0.15, -2.0, 0.2, -0.1, 0.3,
            ],
            [
                0.0, 0.0, 0.0, 14.0, -3.0, 4.0, -0.8, -0.4, 3.0, -1.0, 0.6, -0.2,
            ],
            [
                5.0, -5.0, -10.0, -2.0, 0.5, 9.0, 1.2, 1.1, 0.5, 0.0, 0.0, 0.0,
            ],
        ]
    }

    #[test]
    fn folded_derivative_matches_model() {
        let u = Inputs {
            delta_e: -0.1,
            delta_a: 0.05,
            delta_r: -0.03,
            delta_t: 0.6,
        };
        let base = FullPlant::new(busy());
        let envs = [
            base,
            base.with_wind([3.0, -2.0, 0.5]),
            base.with_gust([0.5, 1.0, -0.7]),
            base.with_wind([-4.0, 1.0, 0.0]).with_gust([0.0, -0.3, 0.2]),
        ];
        for plant in &envs {
            for f in [[0.0; 3], [10.0, -5.0, 20.0]] {
                for x in &states() {
                    let got = plant.derivatives(x, &u, &f);
                    let want = plain(plant, x, &u, &f);
                    for i in 0..12 {
                        let tol = 1e-12 * (1.0 + want[i].abs());
                        assert!(
                            (got[i] - want[i]).abs() <= tol,
                            "i={i} {} vs {} (wind {:?}, gust {:?}, f {f:?})",
                            got[i],
                            want[i],
                            plant.wind_ned,
                            plant.gust_body
                        );
                    }
                }
            }
        }
    }

    /// The calm-air and no-force fast paths agree with the general paths
    /// (taken for a wind or force too small to matter) to rounding.
    #[test]
    fn fast_paths_match_general_paths() {
        let calm = FullPlant::new(busy());
        let breeze = calm.with_wind([1e-300, 0.0, 0.0]);
        let u = Inputs {
            delta_e: -0.1,
            delta_a: 0.05,
            delta_r: -0.03,
            delta_t: 0.6,
        };
        for x in &states() {
            let fast = calm.step(x, &u, &[0.0; 3], 0.01);
            let puff = calm.with_gust([0.0, 1e-300, 0.0]);
            for (plant, f) in [
                (breeze, [0.0; 3]),
                (puff, [0.0; 3]),
                (calm, [0.0, 0.0, 1e-300]),
            ] {
                let general = plant.step(x, &u, &f, 0.01);
                for i in 0..12 {
                    assert!(
                        (fast[i] - general[i]).abs() <= 1e-14 * (1.0 + fast[i].abs()),
                        "i={i}"
                    );
                }
            }
        }
    }

    /// `step` is the classical RK4 of `derivatives` (the stage trig shift and
    /// per-step folding change nothing beyond rounding).
    #[test]
    fn step_is_rk4_of_derivatives() {
        let plant = FullPlant::new(busy()).with_wind([2.0, 1.0, -0.5]);
        let u = Inputs {
            delta_e: 0.02,
            delta_a: -0.04,
            delta_r: 0.01,
            delta_t: 0.4,
        };
        let f = [3.0, 0.0, -2.0];
        for x in &states() {
            for dt in [0.001, 0.01, 0.1] {
                let got = plant.step(x, &u, &f, dt);
                let want = crate::rk4::rk4_step(x, dt, |y| plant.derivatives(y, &u, &f));
                for i in 0..12 {
                    assert!(
                        (got[i] - want[i]).abs() <= 1e-13 * (1.0 + want[i].abs()),
                        "dt={dt} i={i} {} vs {}",
                        got[i],
                        want[i]
                    );
                }
            }
        }
    }

    /// The AVX2 build of `step` gives the same bits as the generic one.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_step_is_bit_identical() {
        if !std::is_x86_feature_detected!("avx2") {
            return;
        }
        let u = Inputs {
            delta_e: -0.1,
            delta_a: 0.05,
            delta_r: -0.03,
            delta_t: 0.6,
        };
        let calm = FullPlant::new(busy());
        for plant in [
            calm,
            calm.with_wind([3.0, -2.0, 0.5]).with_gust([0.1, 0.2, 0.3]),
        ] {
            for f in [[0.0; 3], [10.0, -5.0, 20.0]] {
                for x0 in &states() {
                    let (mut a, mut b) = (*x0, *x0);
                    for _ in 0..200 {
                        a = plant.step_generic(&a, &u, &f, 0.01);
                        // SAFETY: AVX2 checked at the top of the test.
                        b = unsafe { plant.step_avx2(&b, &u, &f, 0.01) };
                    }
                    assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
                }
            }
        }
    }
}
