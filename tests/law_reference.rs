//! An independent reference of the control law: docs/model.md §3 written out
//! by hand as plain Rust (std maths, no IR, no lowering code), compared with
//! the interpreter on random state sequences for every option combination:
//! allocation thesis/lift × compensate none/model/position/attitude ×
//! reference derivatives zero/filter × every roll reference × every
//! switching law (sign, sat, tanh, fuzzy centre of average — identity,
//! piecewise linear, general — and fuzzy centroid) × shipped and wide limits.
//!
//! `codegen_equivalence` proves generated code ≡ interpreter; this proves the
//! interpreter ≡ the equations. Agreement: |a − b| ≤ 1e-12 · max(unit, |a|, |b|)
//! for every command field, unit 1 (rad, or the surface's unit) and m g for
//! thrust, which is a difference of forces of that size (the two sides differ
//! only by rounding order and by std vs libm maths).
//!
//! The fuzzy switching term is the one exception to "by hand": it calls the
//! runtime's kernels (`fsmc_dsl::fuzzy::eval`), which `codegen_fuzzy.rs`
//! checks against its own, deliberately different, evaluation of the
//! definition; a third copy here would only repeat one of the two.
use std::f64::consts::PI;

use fsmc_codegen::lower::INPUT_BOUNDS;
use fsmc_codegen::Interpreted;
use fsmc_dsl::model::*;
use fsmc_runtime::{Channel, Command, Controller, Reference, State};
use fsmc_tests::repo_root;
use rand::{rngs::StdRng, Rng, SeedableRng};

/// docs/model.md §3, step by step, with its own memory.
struct Law<'m> {
    m: &'m Model,
    started: bool,
    /// Last good thrust, δa, δe, δr, δt.
    cmd: [f64; 5],
    s: [f64; 6],
    att: [f64; 3],
    psi_raw: f64,
    lift_dir: [f64; 3],
    /// Filter (angle, rate) of φ_d, θ_d, ψ_d.
    filt: [(f64, f64); 3],
    /// ∫e of each surface (§3.1, integral surfaces).
    integral: [f64; 6],
    /// Input-filter state (e, ė) of each surface (§3.1).
    inputs: [(f64, f64); 6],
    /// Allocation-filter state: U1, φ_d, θ_d, ψ_d (§3.5).
    smoothed: [f64; 4],
    /// Airspeed-filter state (§3.0).
    va_filtered: f64,
    /// This step's lift solve had a raw α within 1e-12 rad of where the
    /// stall-thrust rule of §3.4 switches (α_max − 1e-9): the law is
    /// discontinuous there and the two implementations may take different
    /// branches by rounding.
    knife_edge: bool,
}

fn clamp(x: f64, i: Interval) -> f64 {
    x.max(i.min).min(i.max)
}

/// Wrap to (−π, π].
fn wrap(x: f64) -> f64 {
    let mut y = x - 2.0 * PI * ((x + PI) / (2.0 * PI)).floor();
    if y <= -PI {
        y += 2.0 * PI;
    }
    y
}

/// σ(s), docs/model.md §3.1 and §3.7.
fn sigma(law: &SwitchingLaw, s: f64) -> f64 {
    match law {
        SwitchingLaw::Sign => {
            if s > 0.0 {
                1.0
            } else if s < 0.0 {
                -1.0
            } else {
                0.0
            }
        }
        SwitchingLaw::Sat { width } => (s / width).clamp(-1.0, 1.0),
        SwitchingLaw::Tanh { eps } => (s / eps).tanh(),
        SwitchingLaw::Fuzzy {
            rule_base: rb,
            scale,
            ..
        } => {
            // The rule base goes straight to the runtime's kernels (through
            // the checked model's evaluation), not through the lowering's
            // tables; the kernels themselves are checked against the
            // definition by an independent quadrature in codegen_fuzzy.rs.
            fsmc_dsl::fuzzy::eval(rb, clamp(s / scale, rb.input.range))
        }
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn input_ok(x: &State, r: &Reference, dt: f64) -> bool {
    let b = INPUT_BOUNDS;
    let within = |v: f64, bound: f64| v.abs() <= bound;
    let pos = [x.pn, x.pe, x.pd]
        .iter()
        .chain(&r.position)
        .all(|&v| within(v, b.position));
    let vel = [x.u, x.v, x.w, x.va]
        .iter()
        .chain(&r.velocity)
        .chain(&r.acceleration)
        .all(|&v| within(v, b.velocity));
    let ang = [x.phi, x.theta, x.psi, x.alpha, x.beta, r.roll]
        .iter()
        .all(|&v| within(v, b.angle));
    let rate = [x.p, x.q, x.r].iter().all(|&v| within(v, b.rate));
    pos && vel && ang && rate && within(dt, b.dt) && dt > 0.0
}

impl<'m> Law<'m> {
    fn new(m: &'m Model) -> Self {
        let l = m.limits;
        Law {
            m,
            started: false,
            cmd: [
                clamp(0.0, l.thrust),
                clamp(0.0, l.aileron),
                clamp(0.0, l.elevator),
                clamp(0.0, l.rudder),
                0.0,
            ],
            s: [0.0; 6],
            att: [0.0; 3],
            psi_raw: 0.0,
            lift_dir: [0.0, 0.0, -1.0],
            filt: [(0.0, 0.0); 3],
            integral: [0.0; 6],
            inputs: [(0.0, 0.0); 6],
            smoothed: [0.0; 4],
            va_filtered: 0.0,
            knife_edge: false,
        }
    }

    /// The reference's memory under the interpreter's slot names.
    fn slots(&mut self) -> Vec<(String, &mut f64)> {
        let mut v: Vec<(String, &mut f64)> = Vec::new();
        let [t, a, e, r, d] = &mut self.cmd;
        for (n, x) in ["thrust", "delta_a", "delta_e", "delta_r", "delta_t"]
            .into_iter()
            .zip([t, a, e, r, d])
        {
            v.push((n.into(), x));
        }
        for (c, x) in Channel::ALL.into_iter().zip(self.s.iter_mut()) {
            v.push((format!("s_{}", c.name()), x));
        }
        for (n, x) in ["phi_d", "theta_d", "psi_d"]
            .into_iter()
            .zip(self.att.iter_mut())
        {
            v.push((n.into(), x));
        }
        v.push(("psi_d_raw".into(), &mut self.psi_raw));
        for (n, x) in ["n", "e", "d"].into_iter().zip(self.lift_dir.iter_mut()) {
            v.push((format!("lift_dir_{n}"), x));
        }
        for (n, (x, r)) in ["phi", "theta", "psi"]
            .into_iter()
            .zip(self.filt.iter_mut())
        {
            v.push((format!("filter_{n}"), x));
            v.push((format!("filter_{n}_rate"), r));
        }
        for ((c, i), (e, ed)) in Channel::ALL
            .into_iter()
            .zip(self.integral.iter_mut())
            .zip(self.inputs.iter_mut())
        {
            let n = c.name();
            v.push((format!("integral_{n}"), i));
            v.push((format!("e_{n}_filtered"), e));
            v.push((format!("e_{n}_dot_filtered"), ed));
        }
        for (n, x) in ["thrust", "phi_d", "theta_d", "psi_d"]
            .into_iter()
            .zip(self.smoothed.iter_mut())
        {
            v.push((format!("allocation_filter_{n}"), x));
        }
        v.push(("va_filtered".into(), &mut self.va_filtered));
        v
    }

    /// §3.1 input filter: x₁ = x + (x₀ − x) e^(−ω dt) for e and ė, the
    /// error's difference wrapped on a wrapped channel; the first good step
    /// starts at its inputs.
    fn filter_inputs(&self, i: usize, e: f64, ed: f64, dt: f64, wrapped: bool) -> (f64, f64) {
        let Some(w) = self.m.surfaces[i].input_filter else {
            return (e, ed);
        };
        let (e0, ed0) = if self.started {
            self.inputs[i]
        } else {
            (e, ed)
        };
        let decay = (-w * dt).exp();
        let de = if wrapped { wrap(e0 - e) } else { e0 - e };
        (e + de * decay, ed + (ed0 - ed) * decay)
    }

    /// c_i ∫e of surface i at the start of the step (0 without integral).
    fn integral_term(&self, i: usize) -> f64 {
        self.m.surfaces[i]
            .integral
            .map_or(0.0, |int| int.gain * self.integral[i])
    }

    /// Takes the interpreter's memory, so every step is compared from the
    /// same start (rounding differences do not accumulate through memory).
    fn sync(&mut self, interp: &Interpreted) {
        let names: Vec<String> = interp
            .program()
            .memory
            .iter()
            .map(|s| s.name.clone())
            .collect();
        let values = interp.memory().to_vec();
        for (n, v) in names.iter().zip(values) {
            if n == "started" {
                self.started = v != 0.0;
                continue;
            }
            // The remembered filter decays e^(−ω dt) and their dt are a cache
            // of the lowering; this reference computes exp every step, so the
            // comparison checks that the cache is exact.
            if n == "last_dt" || n.contains("decay") {
                continue;
            }
            let mut slots = self.slots();
            let slot = slots.iter_mut().find(|(s, _)| s == n);
            let (_, x) = slot.unwrap_or_else(|| panic!("unknown memory slot {n}"));
            **x = v;
        }
        if !names.iter().any(|n| n == "filter_phi") {
            // The filter's angle is the attitude reference the controller keeps.
            for i in 0..3 {
                self.filt[i].0 = self.att[i];
            }
        }
    }

    fn last(&self, held: bool) -> Command {
        Command {
            thrust: self.cmd[0],
            delta_a: self.cmd[1],
            delta_e: self.cmd[2],
            delta_r: self.cmd[3],
            delta_t: self.cmd[4],
            surfaces: self.s,
            attitude_reference: self.att,
            held,
        }
    }

    fn step(&mut self, x: &State, r: &Reference, dt: f64) -> Command {
        self.knife_edge = false;
        if !input_ok(x, r, dt) {
            return self.last(true);
        }
        let m = self.m;
        let p = &m.plant;
        let a = &p.aero;
        let o = m.options;
        let lift = o.allocation == Allocation::Lift;
        let [_, da0, de0, dr0, dt0] = self.cmd;

        // §3.0: Va (low-passed with an airspeed filter) clamped into the envelope.
        let va_in = match o.airspeed_filter {
            Some(w) => {
                let v0 = if self.started { self.va_filtered } else { x.va };
                x.va + (v0 - x.va) * (-w * dt).exp()
            }
            None => x.va,
        };
        let va = clamp(va_in, p.envelope.airspeed);
        let qbar = 0.5 * p.rho * va * va;
        let (sf, cf) = x.phi.sin_cos();
        let (st, ct) = x.theta.sin_cos();
        let (sp, cp) = x.psi.sin_cos();
        // §1: R body→NED.
        let rot = [
            [ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
            [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
            [-st, sf * ct, cf * ct],
        ];
        let body = [x.u, x.v, x.w];
        let vel = rot.map(|row| dot(row, body));

        // §3.2: outer loop.
        let posn = [x.pn, x.pe, x.pd];
        let mut s = [0.0; 6];
        let mut edot = [0.0; 3];
        let mut err = [0.0; 6];
        let mut erate = [0.0; 6];
        for i in 0..3 {
            let c = m.surfaces[i].slope;
            let (e, ed) = self.filter_inputs(
                i,
                posn[i] - r.position[i],
                vel[i] - r.velocity[i],
                dt,
                false,
            );
            err[i] = e;
            erate[i] = ed;
            edot[i] = ed;
            s[i] = ed + c * e + self.integral_term(i);
        }
        let dhat = if o.compensate.position && !lift {
            // §2: aerodynamic force in NED, previous surfaces.
            let (sa, ca) = x.alpha.sin_cos();
            let cq = p.chord / (2.0 * va);
            let bv = p.span / (2.0 * va);
            let cl = a.c_l_0 + a.c_l_alpha * x.alpha + a.c_l_q * cq * x.q + a.c_l_delta_e * de0;
            let cd = a.c_d_0 + a.c_d_alpha * x.alpha + a.c_d_q * cq * x.q + a.c_d_delta_e * de0;
            let cy = a.c_y_0
                + a.c_y_beta * x.beta
                + a.c_y_p * bv * x.p
                + a.c_y_r * bv * x.r
                + a.c_y_delta_a * da0
                + a.c_y_delta_r * dr0;
            let qs = qbar * p.wing_area;
            let fb = [
                qs * (-ca * cd + sa * cl),
                qs * cy,
                qs * (-sa * cd - ca * cl),
            ];
            rot.map(|row| dot(row, fb))
        } else {
            [0.0; 3]
        };
        let mut force = [0.0; 3];
        for i in 0..3 {
            let sf = &m.surfaces[i];
            let ci_e = sf.integral.map_or(0.0, |int| int.gain * err[i]);
            force[i] = p.mass * (r.acceleration[i] - sf.slope * edot[i] - ci_e)
                - dhat[i]
                - sf.gain * sigma(&sf.law, s[i]);
        }

        // §3.3 / §3.4: allocation.
        let psi_prev = if self.started { self.psi_raw } else { x.psi };
        let continuous = |raw: f64| psi_prev + wrap(raw - psi_prev);
        let mg = p.mass * p.gravity;
        let (u1_raw, raw, new_dir) = if !lift {
            let [ux, uy, uz] = force;
            let h = (ux * ux + uy * uy).sqrt();
            let u1 = (ux * ux + uy * uy + (mg - uz) * (mg - uz)).sqrt();
            let psi_d = if h < 0.01 * mg {
                psi_prev
            } else {
                continuous(uy.atan2(ux))
            };
            let theta_d = (mg - uz).atan2(h);
            let phi_d = match o.roll_reference {
                RollReference::Trajectory => r.roll,
                _ => 0.0,
            };
            (u1, [phi_d, theta_d, psi_d], None)
        } else {
            let f = [
                force[0] / p.mass,
                force[1] / p.mass,
                force[2] / p.mass - p.gravity,
            ];
            let vh = match o.flight_path {
                FlightPath::Ground => {
                    let speed = dot(vel, vel).sqrt().max(1e-6);
                    vel.map(|v| v / speed)
                }
                // §3.4, flight_path air: the air-relative velocity's direction.
                FlightPath::Air => {
                    let (sa, ca) = x.alpha.sin_cos();
                    let (sb, cb) = x.beta.sin_cos();
                    rot.map(|row| dot(row, [ca * cb, sb, sa * cb]))
                }
            };
            let ft = dot(f, vh);
            let fnv = [f[0] - ft * vh[0], f[1] - ft * vh[1], f[2] - ft * vh[2]];
            let fnn = dot(fnv, fnv).sqrt();
            let w = if fnn >= 0.01 * p.gravity {
                fnv.map(|v| v / fnn)
            } else {
                self.lift_dir
            };
            // Trimmed curves: δe from C_m = 0.
            let de_bal = |al: f64| -(a.c_m_0 + a.c_m_alpha * al) / a.c_m_delta_e;
            let cl_trim = |al: f64| a.c_l_0 + a.c_l_alpha * al + a.c_l_delta_e * de_bal(al);
            let cd_trim = |al: f64| a.c_d_0 + a.c_d_alpha * al + a.c_d_delta_e * de_bal(al);
            let slope = a.c_l_alpha - a.c_l_delta_e * a.c_m_alpha / a.c_m_delta_e;
            let qs = qbar * p.wing_area;
            let env = p.envelope.alpha;
            let (mut u1, mut al) = (0.0f64, 0.0f64);
            for _ in 0..3 {
                let wanted = (p.mass * fnn - u1 * al.sin()) / qs;
                let raw_al = (wanted - cl_trim(0.0)) / slope;
                // The stall-thrust rule switches at raw α = α_max; the stall
                // thrust itself makes the next iterate land there, so rounding
                // order alone can decide the branch (see `knife_edge`).
                if (raw_al - (env.max - 1e-9)).abs() <= 1e-12 {
                    self.knife_edge = true;
                }
                al = clamp(raw_al, env);
                u1 = (p.mass * ft + qs * cd_trim(al)) / al.cos();
                // "At α_max" with the law's 1e-9 rad tolerance (§3.4).
                if raw_al >= env.max - 1e-9 {
                    u1 = u1.max((p.mass * fnn - qs * cl_trim(env.max)) / env.max.sin());
                }
                u1 = clamp(u1, m.limits.thrust);
            }
            let (mut sa, mut ca) = al.sin_cos();
            // §3.4 envelope protection: the measured α beyond the envelope
            // turns the attitude away from the stall; above α_max, thrust.
            // sin, cos of α_p = α_d − k e_α by the difference formulas.
            if let Some(k) = o.alpha_protection {
                let led = match o.alpha_protection_lead {
                    Some(tau) => x.alpha + tau * x.q,
                    None => x.alpha,
                };
                let above = (led - env.max).max(0.0);
                let below = (env.min - led).max(0.0);
                let (sb, cb) = (k * (above - below)).sin_cos();
                (sa, ca) = (sa * cb - ca * sb, ca * cb + sa * sb);
                u1 = clamp(u1 + k * (p.mass * p.gravity) * above, m.limits.thrust);
            }
            let xb = [0, 1, 2].map(|i| ca * vh[i] + sa * w[i]);
            let zb = [0, 1, 2].map(|i| sa * vh[i] - ca * w[i]);
            let yb_d = zb[0] * xb[1] - zb[1] * xb[0];
            let theta_d = -xb[2].clamp(-1.0, 1.0).asin();
            let psi_d = continuous(xb[1].atan2(xb[0]));
            let phi_d = match o.roll_reference {
                RollReference::CoordinatedTurn => yb_d.atan2(zb[2]),
                RollReference::Trajectory => r.roll,
                RollReference::Zero => 0.0,
            };
            (u1, [phi_d, theta_d, psi_d], Some(w))
        };

        // §3.5: the allocation filter, a first-order low-pass of U1 and the raw
        // references (the unsmoothed ψ_d stays the heading memory).
        let heading_raw = raw[2];
        let (u1_raw, raw, smoothed) = match o.allocation_filter {
            Some(w) => {
                let decay = (-w * dt).exp();
                let now = [u1_raw, raw[0], raw[1], raw[2]];
                let x1: [f64; 4] = std::array::from_fn(|j| {
                    let x0 = if self.started {
                        self.smoothed[j]
                    } else {
                        now[j]
                    };
                    now[j] + (x0 - now[j]) * decay
                });
                (x1[0], [x1[1], x1[2], x1[3]], x1)
            }
            None => (u1_raw, raw, self.smoothed),
        };

        // §3.5: reference filters, exact over dt (or raw, zero derivatives).
        let mut refs = raw.map(|v| (v, 0.0, 0.0));
        let mut new_filt = self.filt;
        if let ReferenceDerivatives::Filter { omega } = o.reference_derivatives {
            for i in 0..3 {
                let w = omega[i];
                let u = raw[i];
                let (x0, v0) = if self.started { self.filt[i] } else { (u, 0.0) };
                let e0 = x0 - u;
                let k = v0 + w * e0;
                let decay = (-w * dt).exp();
                let x1 = u + (e0 + k * dt) * decay;
                let v1 = (v0 - w * k * dt) * decay;
                let acc = w * w * (u - x1) - 2.0 * w * v1;
                refs[i] = (x1, v1, acc);
                new_filt[i] = (x1, v1);
            }
        }

        // §1: Euler rates; §2: gains at Va.
        let tt = st / ct;
        let rates = [
            x.p + (x.q * sf + x.r * cf) * tt,
            x.q * cf - x.r * sf,
            (x.q * sf + x.r * cf) / ct,
        ];
        let (rho, sw, b, c, jy) = (p.rho, p.wing_area, p.span, p.chord, p.jy);
        let jg = p.jx * p.jz - p.jxz * p.jxz;
        let g1 = p.jxz * (p.jx - p.jy + p.jz) / jg;
        let g2 = (p.jz * (p.jz - p.jy) + p.jxz * p.jxz) / jg;
        let g3 = p.jz / jg;
        let g4 = p.jxz / jg;
        let g5 = (p.jz - p.jx) / jy;
        let g6 = p.jxz / jy;
        let g7 = ((p.jx - p.jy) * p.jx + p.jxz * p.jxz) / jg;
        let g8 = p.jx / jg;
        let cpx = |l: f64, n: f64| g3 * l + g4 * n;
        let crx = |l: f64, n: f64| g4 * l + g8 * n;
        let g_phi1 = 0.25 * rho * va * sw * b * b * cpx(a.c_ell_p, a.c_n_p);
        let g_phi2 = 0.5 * rho * va * va * sw * b * cpx(a.c_ell_delta_a, a.c_n_delta_a);
        let g_th1 = rho * va * c * c * sw * a.c_m_q / (4.0 * jy);
        let g_th2 = rho * va * va * c * sw * a.c_m_alpha / (2.0 * jy);
        let g_th3 = rho * va * va * c * sw * a.c_m_delta_e / (2.0 * jy);
        let g_psi1 = 0.25 * rho * va * sw * b * b * crx(a.c_ell_r, a.c_n_r);
        let g_psi2 = 0.5 * rho * va * va * sw * b * crx(a.c_ell_delta_r, a.c_n_delta_r);

        // d̂φ, d̂θ, d̂ψ: eqs. 4.2, 4.3, 4.6 corrected, ḋ neglected, previous command.
        let dh = if o.compensate.attitude {
            let bv = b / (2.0 * va);
            let qsb = qbar * sw * b;
            let prop = p.k_tp * (p.k_omega * dt0) * (p.k_omega * dt0);
            let roll_rest = cpx(a.c_ell_0, a.c_n_0)
                + cpx(a.c_ell_beta, a.c_n_beta) * x.beta
                + cpx(a.c_ell_r, a.c_n_r) * bv * x.r
                + cpx(a.c_ell_delta_r, a.c_n_delta_r) * dr0;
            let yaw_rest = crx(a.c_ell_0, a.c_n_0)
                + crx(a.c_ell_beta, a.c_n_beta) * x.beta
                + crx(a.c_ell_p, a.c_n_p) * bv * x.p
                + crx(a.c_ell_delta_a, a.c_n_delta_a) * da0;
            // φ'' ≈ ṗ: the decoupled model keeps gφ1 φ' + gφ2 δa.
            let d_phi = g1 * x.p * x.q - g2 * x.q * x.r + qsb * roll_rest
                - g_phi1 * (rates[0] - x.p)
                - g3 * prop;
            let d_theta = g5 * x.p * x.r - g6 * (x.p * x.p - x.r * x.r)
                + qbar * sw * c * a.c_m_0 / jy
                + g_th2 * (x.alpha - x.theta)
                - g_th1 * (rates[1] - x.q);
            let d_psi = g7 * x.p * x.q - g1 * x.q * x.r + qsb * yaw_rest
                - g_psi1 * (rates[2] - x.r)
                - g4 * prop;
            [d_phi, d_theta, d_psi]
        } else {
            [0.0; 3]
        };

        // §3.5: attitude laws.
        let angles = [x.phi, x.theta, x.psi];
        let g_rate = [g_phi1, g_th1, g_psi1];
        let g_in = [g_phi2, g_th3, g_psi2];
        let mut raw_cmd = [0.0; 3];
        for i in 0..3 {
            let sf = &m.surfaces[3 + i];
            let (rd, rdd, rddd) = refs[i];
            let e = angles[i] - rd;
            let e = if i == 2 { wrap(e) } else { e };
            let ed = rates[i] - rdd;
            let (e, ed) = self.filter_inputs(3 + i, e, ed, dt, i == 2);
            // With an input filter the law's rate and angle are the filtered ones.
            let (rate, angle) = if sf.input_filter.is_some() {
                (ed + rdd, e + rd)
            } else {
                (rates[i], angles[i])
            };
            err[3 + i] = e;
            erate[3 + i] = ed;
            s[3 + i] = ed + sf.slope * e + self.integral_term(3 + i);
            let stiff = if i == 1 { g_th2 * angle } else { 0.0 };
            let ci_e = sf.integral.map_or(0.0, |int| int.gain * e);
            raw_cmd[i] = (-sf.slope * ed - ci_e - g_rate[i] * rate - stiff - dh[i] + rddd)
                / g_in[i]
                - sf.gain * sigma(&sf.law, s[3 + i]);
        }

        // §3.6: limits and throttle.
        let l = m.limits;
        // Commanded-rate limits: at most rate·dt from the last good command,
        // not before the first good step.
        let rate_limit = |x: f64, prev: f64, rate: Option<f64>| match rate {
            Some(rt) if self.started => x.clamp(prev - rt * dt, prev + rt * dt),
            _ => x,
        };
        let rl = m.rate_limits;
        let thrust = rate_limit(clamp(u1_raw, l.thrust), self.cmd[0], rl.thrust);
        let surf = [
            rate_limit(clamp(raw_cmd[0], l.aileron), da0, rl.aileron),
            rate_limit(clamp(raw_cmd[1], l.elevator), de0, rl.elevator),
            rate_limit(clamp(raw_cmd[2], l.rudder), dr0, rl.rudder),
        ];
        // §3.1 integrals: run inside the boundary layer, bounded, and not
        // while an attitude command is clipped the way the integral pushes.
        let mut integral = self.integral;
        for i in 0..6 {
            let sf = &m.surfaces[i];
            let Some(int) = sf.integral else { continue };
            let layer = match &sf.law {
                SwitchingLaw::Sign => None,
                SwitchingLaw::Sat { width } => Some((-width, *width)),
                SwitchingLaw::Tanh { eps } => Some((-eps, *eps)),
                SwitchingLaw::Fuzzy {
                    rule_base, scale, ..
                } => Some((
                    rule_base.input.range.min * scale,
                    rule_base.input.range.max * scale,
                )),
            };
            let inside = layer.is_none_or(|(lo, hi)| lo < s[i] && s[i] < hi);
            let windup = i >= 3 && {
                let d = raw_cmd[i - 3] - surf[i - 3];
                -sf.gain * err[i] * d > 0.0
            };
            if inside && !windup {
                let bound = int.limit / int.gain;
                integral[i] = (self.integral[i] + err[i] * dt).clamp(-bound, bound);
            }
        }
        // A thrust below the propeller's drag at zero throttle (U1 < 0 far
        // enough) asks for no throttle: the square root of max(·, 0).
        let dt_raw = (2.0 * thrust / (p.rho * p.s_prop * p.c_prop) + va * va)
            .max(0.0)
            .sqrt()
            / p.k_motor;
        let throttle = dt_raw.clamp(0.0, 1.0);

        let finite = [u1_raw, raw_cmd[0], raw_cmd[1], raw_cmd[2], dt_raw]
            .iter()
            .chain(&s)
            .chain(&refs.map(|r| r.0))
            .all(|v| v.is_finite());
        if !finite {
            eprintln!(
                "DEBUG held: u1 {u1_raw} raw {raw_cmd:?} dt_raw {dt_raw} s {s:?} thrust {thrust}"
            );
            return self.last(true);
        }
        self.started = true;
        self.cmd = [thrust, surf[0], surf[1], surf[2], throttle];
        self.s = s;
        self.att = refs.map(|r| r.0);
        self.psi_raw = heading_raw;
        self.smoothed = smoothed;
        if o.airspeed_filter.is_some() {
            self.va_filtered = va_in;
        }
        if let Some(w) = new_dir {
            self.lift_dir = w;
        }
        self.filt = new_filt;
        self.integral = integral;
        for (i, sf) in m.surfaces.iter().enumerate() {
            if sf.input_filter.is_some() {
                self.inputs[i] = (err[i], erate[i]);
            }
        }
        self.last(false)
    }
}

fn fields(c: &Command) -> Vec<(&'static str, f64)> {
    let mut v = vec![
        ("thrust", c.thrust),
        ("delta_a", c.delta_a),
        ("delta_e", c.delta_e),
        ("delta_r", c.delta_r),
        ("delta_t", c.delta_t),
    ];
    for ch in Channel::ALL {
        v.push((ch.name(), c.surfaces[ch as usize]));
    }
    v.extend(
        ["phi_d", "theta_d", "psi_d"]
            .into_iter()
            .zip(c.attitude_reference),
    );
    v
}

fn random_state(rng: &mut StdRng) -> State {
    let va: f64 = rng.gen_range(8.0..35.0);
    let alpha: f64 = rng.gen_range(-0.2..0.4);
    let beta: f64 = rng.gen_range(-0.2..0.2);
    State {
        pn: rng.gen_range(-300.0..300.0),
        pe: rng.gen_range(-300.0..300.0),
        pd: rng.gen_range(-200.0..0.0),
        u: va * alpha.cos() * beta.cos(),
        v: va * beta.sin(),
        w: va * alpha.sin() * beta.cos(),
        phi: rng.gen_range(-0.8..0.8),
        theta: rng.gen_range(-0.5..0.5),
        psi: rng.gen_range(-7.0..7.0),
        p: rng.gen_range(-1.0..1.0),
        q: rng.gen_range(-1.0..1.0),
        r: rng.gen_range(-1.0..1.0),
        va: va + rng.gen_range(-1.0..1.0),
        alpha,
        beta,
    }
}

fn random_reference(rng: &mut StdRng, x: &State) -> Reference {
    Reference {
        position: [
            x.pn + rng.gen_range(-10.0..10.0),
            x.pe + rng.gen_range(-10.0..10.0),
            x.pd + rng.gen_range(-5.0..5.0),
        ],
        velocity: [
            x.u * x.psi.cos() + rng.gen_range(-3.0..3.0),
            x.u * x.psi.sin() + rng.gen_range(-3.0..3.0),
            rng.gen_range(-1.0..1.0),
        ],
        acceleration: [
            rng.gen_range(-2.0..2.0),
            rng.gen_range(-2.0..2.0),
            rng.gen_range(-1.0..1.0),
        ],
        roll: rng.gen_range(-0.4..0.4),
    }
}

/// Every switching law, scaled for positions (m/s) and angles (rad/s).
fn laws(seven: &RuleBase, position: bool) -> Vec<(&'static str, SwitchingLaw)> {
    let k = if position { 1.0 } else { 0.5 };
    let mut centroid = seven.clone();
    centroid.defuzzifier = Defuzzifier::Centroid;
    // Complementary partition, non-identity rules: the piecewise-linear table.
    let mut table = seven.clone();
    table.rules = vec![0, 0, 1, 3, 5, 6, 6];
    // Not complementary (one term widened): the general centre of average.
    let mut general = table.clone();
    general.input.terms[2].c += 0.1;
    let fuzzy = |rule_base: RuleBase| SwitchingLaw::Fuzzy {
        rule_base: Box::new(rule_base),
        scale: k,
        rate: None,
    };
    vec![
        ("sign", SwitchingLaw::Sign),
        ("sat", SwitchingLaw::Sat { width: k }),
        ("tanh", SwitchingLaw::Tanh { eps: 0.5 * k }),
        ("fuzzy-identity", fuzzy(seven.clone())),
        ("fuzzy-table", fuzzy(table)),
        ("fuzzy-general", fuzzy(general)),
        ("fuzzy-centroid", fuzzy(centroid)),
    ]
}

#[test]
fn interpreter_is_the_law_of_model_md_section_3() {
    let root = repo_root();
    let base = plain_base(&root);
    let SwitchingLaw::Fuzzy {
        rule_base: seven, ..
    } = base.surfaces[0].law.clone()
    else {
        panic!("aerosonde_fsmc switches with the rule base `seven`")
    };
    let compensations = [(false, false), (true, true), (true, false), (false, true)];
    let derivatives = [
        ReferenceDerivatives::Zero,
        ReferenceDerivatives::Filter { omega: [30.0; 3] },
    ];
    let rolls = [
        RollReference::Zero,
        RollReference::Trajectory,
        RollReference::CoordinatedTurn,
    ];
    let mut rng = StdRng::seed_from_u64(0x5eed_0011);
    let mut combos = 0;
    let mut stats = Stats::default();
    for wide in [false, true] {
        for alloc in [Allocation::Thesis, Allocation::Lift] {
            for (cp, ca) in compensations {
                for rd in derivatives {
                    for rr in rolls {
                        if rr == RollReference::CoordinatedTurn && alloc == Allocation::Thesis {
                            continue;
                        }
                        for li in 0..laws(&seven, true).len() {
                            let mut m = base.clone();
                            m.options = Options {
                                allocation: alloc,
                                compensate: Compensation {
                                    position: cp,
                                    attitude: ca,
                                },
                                reference_derivatives: rd,
                                roll_reference: rr,
                                flight_path: FlightPath::Ground,
                                allocation_filter: None,
                                airspeed_filter: None,
                                alpha_protection: None,
                                alpha_protection_lead: None,
                            };
                            for s in m.surfaces.iter_mut() {
                                s.law = laws(&seven, s.channel.is_position())[li].1.clone();
                            }
                            if wide {
                                // Saturation would hide the law: widen every limit.
                                m.limits.aileron = Interval::new(-50.0, 50.0);
                                m.limits.elevator = Interval::new(-50.0, 50.0);
                                m.limits.rudder = Interval::new(-50.0, 50.0);
                            }
                            let name = format!(
                                "{alloc:?} compensate({cp},{ca}) {rd:?} {rr:?} {} wide={wide}",
                                laws(&seven, true)[li].0
                            );
                            combos += 1;
                            stats.fly(&m, &name, &mut rng);
                        }
                    }
                }
            }
        }
    }
    // limits × compensation × derivatives × (2 thesis + 3 lift roll references) × laws
    assert_eq!(combos, 2 * 4 * 2 * 5 * 7, "every option combination ran");
    stats.report(combos);
}

/// What a comparison saw, over every combination.
#[derive(Default)]
struct Stats {
    compared: usize,
    /// Steps skipped at the stall rule's discontinuity (`Law::knife_edge`).
    knife_edges: usize,
    steps: usize,
    inside: usize,
    surface_cmds: usize,
    worst: (f64, String),
}

impl Stats {
    /// Flies the interpreter and the reference on one random state
    /// sequence (60 steps, one bad dt, dt changing) and compares every command field and
    /// every memory slot after every step.
    fn fly(&mut self, m: &Model, name: &str, rng: &mut StdRng) {
        let (compared, inside, surface_cmds, worst) = (
            &mut self.compared,
            &mut self.inside,
            &mut self.surface_cmds,
            &mut self.worst,
        );
        let weight = m.plant.mass * m.plant.gravity;
        let mut interp = Interpreted::new(m).expect("lowers");
        let mut law = Law::new(m);
        let mut x = random_state(rng);
        for k in 0..60 {
            if k % 20 == 0 {
                x = random_state(rng);
            }
            let r = random_reference(rng, &x);
            // One bad dt (held), and dt changes, which the remembered filter
            // decays must follow.
            let dt = match k {
                30 => f64::NAN,
                40..=44 => 0.02,
                50 => 0.005,
                _ => 0.01,
            };
            law.sync(&interp);
            let got = interp.step(&x, &r, dt);
            let want = law.step(&x, &r, dt);
            self.steps += 1;
            if law.knife_edge {
                self.knife_edges += 1;
                continue;
            }
            // The memory the step leaves behind, slot by slot.
            let names: Vec<String> = interp
                .program()
                .memory
                .iter()
                .map(|s| s.name.clone())
                .collect();
            let after = interp.memory().to_vec();
            let mine = law.slots();
            for (n, a) in names.iter().zip(after) {
                let b = match mine.iter().find(|(s, _)| s == n) {
                    Some((_, v)) => **v,
                    None => continue, // `started`, compared through `held`
                };
                let unit = if n == "thrust" { weight } else { 1.0 };
                let err = (a - b).abs() / a.abs().max(b.abs()).max(unit);
                assert!(
                    err <= 1e-12,
                    "{name} step {k}: memory {n} interpreter {a:e} vs model.md {b:e}"
                );
            }
            assert_eq!(got.held, want.held, "{name} step {k}: held");
            for ((f, a), (_, b)) in fields(&got).into_iter().zip(fields(&want)) {
                // Thrust is a difference of forces of the order of
                // the weight: that is its scale.
                let unit = if f == "thrust" { weight } else { 1.0 };
                let err = (a - b).abs() / a.abs().max(b.abs()).max(unit);
                assert!(
                    err <= 1e-12,
                    "{name} step {k}: {f} interpreter {a:e} vs model.md {b:e}"
                );
                if err > worst.0 {
                    *worst = (err, format!("{name} {f}"));
                }
                *compared += 1;
            }
            let l = m.limits;
            for (v, i) in [
                (got.delta_a, l.aileron),
                (got.delta_e, l.elevator),
                (got.delta_r, l.rudder),
            ] {
                *surface_cmds += 1;
                *inside += usize::from(i.min < v && v < i.max);
            }
            x.pn += x.u * 0.01;
            x.phi += x.p * 0.01;
            x.psi += x.r * 0.01;
        }
    }

    fn report(&self, combos: usize) {
        assert!(
            self.knife_edges * 100 < self.steps,
            "{} of {} steps at the stall rule's discontinuity",
            self.knife_edges,
            self.steps
        );
        // The comparison must see the law, not only its saturation.
        assert!(
            self.inside * 3 > self.surface_cmds,
            "only {} of {} surface commands unsaturated",
            self.inside,
            self.surface_cmds
        );
        eprintln!(
            "{combos} combinations, {} values compared, {}/{} surface commands unsaturated, {} of {} steps skipped at the stall rule's discontinuity, worst relative difference {:e} ({})",
            self.compared, self.inside, self.surface_cmds, self.knife_edges, self.steps, self.worst.0, self.worst.1
        );
    }
}

/// The surface and actuator features of docs/model.md §3.1, §3.4 to §3.6 —
/// integral surfaces, input filters, commanded-rate limits, the allocation
/// filter, the air-relative flight path — alone and together, against the same reference, with every
/// switching law, both allocations (air only with lift) and both kinds of
/// reference derivatives.
#[test]
fn surface_and_actuator_features_are_the_law() {
    let root = repo_root();
    let base = plain_base(&root);
    let SwitchingLaw::Fuzzy {
        rule_base: seven, ..
    } = base.surfaces[0].law.clone()
    else {
        panic!("aerosonde_fsmc switches with the rule base `seven`")
    };
    let features = [
        "integral",
        "input_filter",
        "integral+filter",
        "rate_limits",
        "allocation_filter",
        "air",
        "protection",
        "all",
    ];
    let mut rng = StdRng::seed_from_u64(0x5eed_0012);
    let mut stats = Stats::default();
    let mut combos = 0;
    for feature in features {
        for alloc in [Allocation::Thesis, Allocation::Lift] {
            let air = feature == "air" || feature == "all";
            let protection = feature == "protection" || feature == "all";
            if (air || protection) && alloc == Allocation::Thesis {
                continue;
            }
            for rd in [
                ReferenceDerivatives::Zero,
                ReferenceDerivatives::Filter { omega: [30.0; 3] },
            ] {
                for li in 0..laws(&seven, true).len() {
                    let mut m = base.clone();
                    m.options.allocation = alloc;
                    m.options.roll_reference = match alloc {
                        Allocation::Thesis => RollReference::Trajectory,
                        Allocation::Lift => RollReference::CoordinatedTurn,
                    };
                    m.options.reference_derivatives = rd;
                    if air {
                        m.options.flight_path = FlightPath::Air;
                    }
                    if protection {
                        m.options.alpha_protection = Some(2.0);
                        m.options.alpha_protection_lead = Some(0.3);
                    }
                    let integral = feature.contains("integral") || feature == "all";
                    let filter = feature.contains("filter") || feature == "all";
                    for s in m.surfaces.iter_mut() {
                        s.law = laws(&seven, s.channel.is_position())[li].1.clone();
                        let scale = if s.channel.is_position() { 1.0 } else { 0.3 };
                        if integral {
                            // Limits small enough that the bound is reached.
                            s.integral = Some(Integral {
                                gain: 2.0 * scale,
                                limit: 0.05 * scale,
                            });
                        }
                        if filter {
                            s.input_filter = Some(if s.channel.is_position() { 8.0 } else { 40.0 });
                        }
                    }
                    if feature == "allocation_filter" || feature == "all" {
                        m.options.allocation_filter = Some(12.0);
                        m.options.airspeed_filter = Some(4.0);
                    }
                    if feature == "rate_limits" || feature == "all" {
                        m.rate_limits = RateLimits {
                            thrust: Some(500.0),
                            aileron: Some(3.0),
                            elevator: Some(4.0),
                            rudder: Some(5.0),
                        };
                    }
                    // Saturation would hide the law: wide limits (the rate limits still clip).
                    m.limits.aileron = Interval::new(-50.0, 50.0);
                    m.limits.elevator = Interval::new(-50.0, 50.0);
                    m.limits.rudder = Interval::new(-50.0, 50.0);
                    let name = format!("{feature} {alloc:?} {rd:?} {}", laws(&seven, true)[li].0);
                    combos += 1;
                    stats.fly(&m, &name, &mut rng);
                }
            }
        }
    }
    // (5 features × 2 allocations + 3 lift-only) × 2 derivatives × laws
    assert_eq!(combos, (5 * 2 + 3) * 2 * 7, "every feature combination ran");
    stats.report(combos);
}

/// The shipped FSMC spec (its plant, rule base, limits and numbers) with the
/// surface and actuator features switched off, so each test adds exactly
/// the features it names.
fn plain_base(root: &std::path::Path) -> Model {
    let mut m = fsmc_codegen::load_spec_at(root, "specs/aerosonde_fsmc.fsmc").expect("spec");
    for s in m.surfaces.iter_mut() {
        s.integral = None;
        s.input_filter = None;
    }
    m.rate_limits = RateLimits::default();

    m.options.flight_path = FlightPath::Ground;
    m.options.allocation_filter = None;
    m.options.airspeed_filter = None;
    m.options.alpha_protection = None;
    m.options.alpha_protection_lead = None;
    m
}
