//! Full-plant RK4 steps per second (target ≥ 5 M/s on one core), side by side
//! with `baseline`, a frozen copy of the implementation before the speed-up,
//! so one run gives both medians on the same machine load.
use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use fsmc_sim::{Aircraft, FullPlant, Inputs};

const STEPS: u64 = 10_000;

fn full_plant(c: &mut Criterion) {
    let plant = FullPlant::new(Aircraft::aerosonde());
    let trim = plant.trim(20.0).unwrap();
    let mut x0 = trim.state;
    x0[6] = 0.1; // slightly off-trim so every term is live
    x0[9] = 0.05;
    let u = Inputs {
        delta_a: 0.01,
        delta_r: -0.01,
        ..trim.inputs
    };
    let old = baseline::Plant::new(Aircraft::aerosonde());
    // The baseline computes the same thing (to rounding).
    let (a, b) = (
        plant.step(&x0, &u, &[0.0; 3], 0.001),
        old.step(&x0, &u, &[0.0; 3], 0.001),
    );
    assert!(a.iter().zip(&b).all(|(a, b)| (a - b).abs() <= 1e-12));

    let mut g = c.benchmark_group("full_plant");
    g.throughput(Throughput::Elements(STEPS));
    g.bench_function("rk4_step_x10000", |b| {
        b.iter(|| {
            let mut x = black_box(x0);
            for _ in 0..STEPS {
                x = plant.step(&x, black_box(&u), &[0.0; 3], 0.001);
            }
            x
        })
    });
    g.bench_function("baseline_rk4_step_x10000", |b| {
        b.iter(|| {
            let mut x = black_box(x0);
            for _ in 0..STEPS {
                x = old.step(&x, black_box(&u), &[0.0; 3], 0.001);
            }
            x
        })
    });
    let windy = plant.with_wind([3.0, -2.0, 0.0]);
    g.bench_function("rk4_step_x10000_wind", |b| {
        b.iter(|| {
            let mut x = black_box(x0);
            for _ in 0..STEPS {
                x = windy.step(&x, black_box(&u), &[0.0; 3], 0.001);
            }
            x
        })
    });
    let old_windy = old.with_wind([3.0, -2.0, 0.0]);
    g.bench_function("baseline_rk4_step_x10000_wind", |b| {
        b.iter(|| {
            let mut x = black_box(x0);
            for _ in 0..STEPS {
                x = old_windy.step(&x, black_box(&u), &[0.0; 3], 0.001);
            }
            x
        })
    });
    g.finish();
}

criterion_group!(benches, full_plant);
criterion_main!(benches);

/// The plant step as it was before the speed-up (commit 037cfc2), kept
/// only as the bench's yardstick.
mod baseline {
    use fsmc_sim::rk4::rk4_step;
    use fsmc_sim::{Aircraft, Gammas, Inputs};
    use nalgebra::{Matrix3, Vector3};

    #[inline(always)]
    fn rotation_sc(sf: f64, cf: f64, st: f64, ct: f64, sp: f64, cp: f64) -> Matrix3<f64> {
        Matrix3::new(
            ct * cp,
            sf * st * cp - cf * sp,
            cf * st * cp + sf * sp,
            ct * sp,
            sf * st * sp + cf * cp,
            cf * st * sp - sf * cp,
            -st,
            sf * ct,
            cf * ct,
        )
    }

    #[derive(Clone, Copy)]
    struct Precomputed {
        inv_m: f64,
        g: f64,
        half_rho_s: f64,
        half_c: f64,
        half_b: f64,
        inv_jy: f64,
        gm: Gammas,
        k_prop: f64,
        k_motor2: f64,
        k_torque: f64,
    }

    #[derive(Clone, Copy)]
    pub struct Plant {
        aircraft: Aircraft,
        pre: Precomputed,
        wind_ned: [f64; 3],
        gust_body: [f64; 3],
    }

    impl Plant {
        pub fn new(a: Aircraft) -> Plant {
            Plant {
                aircraft: a,
                pre: Precomputed {
                    inv_m: 1.0 / a.mass,
                    g: a.gravity,
                    half_rho_s: 0.5 * a.rho * a.wing_area,
                    half_c: 0.5 * a.chord,
                    half_b: 0.5 * a.span,
                    inv_jy: 1.0 / a.jy,
                    gm: a.gammas(),
                    k_prop: 0.5 * a.rho * a.s_prop * a.c_prop,
                    k_motor2: a.k_motor * a.k_motor,
                    k_torque: a.k_tp * a.k_omega * a.k_omega,
                },
                wind_ned: [0.0; 3],
                gust_body: [0.0; 3],
            }
        }

        pub fn with_wind(mut self, wind_ned: [f64; 3]) -> Plant {
            self.wind_ned = wind_ned;
            self
        }

        #[inline(always)]
        fn relative_velocity(&self, x: &[f64; 12], r: &Matrix3<f64>) -> Vector3<f64> {
            let vb = Vector3::new(x[3], x[4], x[5]);
            let w = &self.wind_ned;
            let gust = Vector3::from(self.gust_body);
            if w[0] == 0.0 && w[1] == 0.0 && w[2] == 0.0 {
                vb - gust
            } else {
                vb - (r.tr_mul(&Vector3::from(*w)) + gust)
            }
        }

        #[inline(always)]
        fn derivatives_with(
            &self,
            x: &[f64; 12],
            trig: &Trig,
            u: &Inputs,
            force_ned: &[f64; 3],
        ) -> [f64; 12] {
            let k = &self.pre;
            let a = &self.aircraft;
            let gm = &k.gm;
            let (p, q, rr) = (x[9], x[10], x[11]);
            let [sf, cf, st, ct, sp, cp] = trig.0;
            let rot = rotation_sc(sf, cf, st, ct, sp, cp);
            let vb = Vector3::new(x[3], x[4], x[5]);
            let vrel = self.relative_velocity(x, &rot);
            let (ur, vr, wr) = (vrel.x, vrel.y, vrel.z);
            let va2 = ur * ur + vr * vr + wr * wr;
            let va = va2.sqrt();
            let nxz = (ur * ur + wr * wr).sqrt();
            let (alpha, ca, sa) = if ur > 0.0 {
                let inv = 1.0 / nxz;
                ((wr / ur).atan(), ur * inv, wr * inv)
            } else if nxz > 0.0 {
                let inv = 1.0 / nxz;
                (wr.atan2(ur), ur * inv, wr * inv)
            } else {
                (0.0, 1.0, 0.0)
            };
            let (beta, inv_va) = if va > 0.0 {
                let inv = 1.0 / va;
                ((vr * inv).clamp(-1.0, 1.0).asin(), inv)
            } else {
                (0.0, 0.0)
            };
            let qc = k.half_c * inv_va * q;
            let pb = k.half_b * inv_va * p;
            let rb = k.half_b * inv_va * rr;
            let de = u.delta_e;
            let (da, dr) = (u.delta_a, u.delta_r);
            let cl = a.aero.c_l_0
                + a.aero.c_l_alpha * alpha
                + a.aero.c_l_q * qc
                + a.aero.c_l_delta_e * de;
            let cd = a.aero.c_d_0
                + a.aero.c_d_alpha * alpha
                + a.aero.c_d_q * qc
                + a.aero.c_d_delta_e * de;
            let cm = a.aero.c_m_0
                + a.aero.c_m_alpha * alpha
                + a.aero.c_m_q * qc
                + a.aero.c_m_delta_e * de;
            let cy = a.aero.c_y_0
                + a.aero.c_y_beta * beta
                + a.aero.c_y_p * pb
                + a.aero.c_y_r * rb
                + a.aero.c_y_delta_a * da
                + a.aero.c_y_delta_r * dr;
            let cell = a.aero.c_ell_0
                + a.aero.c_ell_beta * beta
                + a.aero.c_ell_p * pb
                + a.aero.c_ell_r * rb
                + a.aero.c_ell_delta_a * da
                + a.aero.c_ell_delta_r * dr;
            let cn = a.aero.c_n_0
                + a.aero.c_n_beta * beta
                + a.aero.c_n_p * pb
                + a.aero.c_n_r * rb
                + a.aero.c_n_delta_a * da
                + a.aero.c_n_delta_r * dr;
            let qs = k.half_rho_s * va2;
            let dt2 = u.delta_t * u.delta_t;
            let thrust = k.k_prop * (k.k_motor2 * dt2 - va2);
            let fe = if force_ned.iter().all(|f| *f == 0.0) {
                Vector3::zeros()
            } else {
                rot.tr_mul(&Vector3::from(*force_ned))
            };
            let mg = a.mass * k.g;
            let fx = -mg * st + qs * (-ca * cd + sa * cl) + thrust + fe.x;
            let fy = mg * ct * sf + qs * cy + fe.y;
            let fz = mg * ct * cf + qs * (-sa * cd - ca * cl) + fe.z;
            let l = qs * a.span * cell - k.k_torque * dt2;
            let ma = qs * a.chord * cm;
            let n = qs * a.span * cn;
            let pos = rot * vb;
            let inv_ct = 1.0 / ct;
            let tt = st * inv_ct;
            [
                pos.x,
                pos.y,
                pos.z,
                rr * x[4] - q * x[5] + fx * k.inv_m,
                p * x[5] - rr * x[3] + fy * k.inv_m,
                q * x[3] - p * x[4] + fz * k.inv_m,
                p + q * sf * tt + rr * cf * tt,
                q * cf - rr * sf,
                (q * sf + rr * cf) * inv_ct,
                gm.g1 * p * q - gm.g2 * q * rr + gm.g3 * l + gm.g4 * n,
                gm.g5 * p * rr - gm.g6 * (p * p - rr * rr) + ma * k.inv_jy,
                gm.g7 * p * q - gm.g1 * q * rr + gm.g4 * l + gm.g8 * n,
            ]
        }

        #[inline]
        pub fn step(&self, x: &[f64; 12], u: &Inputs, force_ned: &[f64; 3], dt: f64) -> [f64; 12] {
            let base = Trig::of(x);
            rk4_step(x, dt, |y| {
                let trig = base.shifted([y[6] - x[6], y[7] - x[7], y[8] - x[8]]);
                self.derivatives_with(y, &trig, u, force_ned)
            })
        }
    }

    #[derive(Clone, Copy)]
    struct Trig([f64; 6]);

    impl Trig {
        #[inline(always)]
        fn of(x: &[f64; 12]) -> Trig {
            let (sf, cf) = x[6].sin_cos();
            let (st, ct) = x[7].sin_cos();
            let (sp, cp) = x[8].sin_cos();
            Trig([sf, cf, st, ct, sp, cp])
        }

        #[inline(always)]
        fn shifted(&self, d: [f64; 3]) -> Trig {
            let mut out = [0.0; 6];
            for i in 0..3 {
                let (s0, c0) = (self.0[2 * i], self.0[2 * i + 1]);
                let di = d[i];
                let (sd, cd) = if di == 0.0 {
                    (0.0, 1.0)
                } else if di.abs() <= 0.1 {
                    let d2 = di * di;
                    let sd = di
                        * (1.0
                            - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0))));
                    let cd = 1.0
                        - d2 / 2.0
                            * (1.0
                                - d2 / 12.0
                                    * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0 * (1.0 - d2 / 90.0))));
                    (sd, cd)
                } else {
                    di.sin_cos()
                };
                out[2 * i] = s0 * cd + c0 * sd;
                out[2 * i + 1] = c0 * cd - s0 * sd;
            }
            Trig(out)
        }
    }
}
