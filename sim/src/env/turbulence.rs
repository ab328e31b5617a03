//! Dryden turbulence and discrete 1 − cos gusts: the gust velocity fed to the
//! full plant's body-axis gust input (`FullPlant::gust_body`, docs/model.md
//! §1 air data: the air-relative velocity is `v − Rᵀ w − g_body`).
//!
//! # Dryden (MIL-F-8785C §3.7; MIL-HDBK-1797 §4.9)
//! The Dryden model shapes unit white noise through rational forming
//! filters whose spectra match the turbulence spectra of the specification.
//! For a mean airspeed `V`, scale lengths `L_u, L_v, L_w` and intensities
//! `σ_u, σ_v, σ_w`, with `T_i = L_i / V`:
//!
//! ```text
//! H_u(s) = σ_u √(2 T_u / π) · 1 / (1 + T_u s)
//! H_v(s) = σ_v √(T_v / π)   · (1 + √3 T_v s) / (1 + T_v s)²
//! H_w(s) = σ_w √(T_w / π)   · (1 + √3 T_w s) / (1 + T_w s)²
//! ```
//!
//! whose outputs have variance `σ_i²` and autocorrelations (over the time lag τ)
//! `R_u = σ_u² e^(−τ/T_u)` and `R_{v,w} = σ² e^(−τ/T) (1 − τ/(2T))`.
//!
//! Low altitude, MIL-F-8785C ties `L` and `σ` to the height; we use the fixed
//! values of the usual small-UAV presets (e.g. Beard & McLain, *Small
//! Unmanned Aircraft*, Table 4.1, at 50 m): **light** `L_u = L_v = 200 m`,
//! `L_w = 50 m`, `σ_u = σ_v = 1.06 m/s`, `σ_w = 0.7 m/s`; **moderate** the
//! same lengths with `σ_u = σ_v = 2.12 m/s`, `σ_w = 1.4 m/s`. The
//! components are applied along the body axes (the common small-UAV
//! simplification of the specification's flight-path axes) and `V` is one
//! fixed airspeed per flight (the scenario's airspeed,
//! [`crate::scenario::Scenario::airspeed`]), so the filters are
//! time-invariant.
//!
//! Discretisation at the plant step `h`: `u` is the exact first-order
//! Gauss–Markov recursion `x⁺ = a x + σ √(1 − a²) n`, `a = e^(−h/T)`. `v` and
//! `w` are the filter's two-state realisation (double pole at −1/T) with the
//! exact transition `Φ = e^(Ah)` and the process covariance `Q = ∫₀ʰ e^(As) B Bᵀ
//! e^(Aᵀs) ds` (Simpson's rule); the output is scaled so that its stationary
//! variance (from the discrete Lyapunov equation `P = Φ P Φᵀ + Q`) is exactly σ².
//!
//! # Discrete gusts
//! The 1 − cos shape of MIL-F-8785C §3.7.4: a gust starting at `t₀` lasting `D`
//! with peak body-axis velocity `A` is `A/2 · (1 − cos(2π (t − t₀)/D))` for
//! `t₀ ≤ t ≤ t₀ + D`, zero elsewhere.
use fsmc_world::environment::{DRYDEN_LIGHT, DRYDEN_MODERATE};

use super::rng::Rng;

/// Dryden turbulence parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Dryden {
    /// Scale lengths L_u, L_v, L_w [m].
    pub length: [f64; 3],
    /// Intensities σ_u, σ_v, σ_w [m/s].
    pub sigma: [f64; 3],
}

impl Dryden {
    /// Light turbulence (low altitude).
    pub const LIGHT: Dryden = Dryden {
        length: DRYDEN_LIGHT.length,
        sigma: DRYDEN_LIGHT.sigma,
    };
    /// Moderate turbulence (low altitude).
    pub const MODERATE: Dryden = Dryden {
        length: DRYDEN_MODERATE.length,
        sigma: DRYDEN_MODERATE.sigma,
    };
}

/// First-order exact Gauss–Markov (the `u` filter).
#[derive(Clone, Copy, Debug)]
struct First {
    a: f64,
    b: f64,
    x: f64,
}

impl First {
    fn new(t: f64, sigma: f64, h: f64, rng: &mut Rng) -> First {
        let a = (-h / t).exp();
        First {
            a,
            b: sigma * (-(-2.0 * h / t).exp_m1()).sqrt(),
            // Stationary start.
            x: sigma * rng.gauss(),
        }
    }

    #[inline]
    fn step(&mut self, rng: &mut Rng) -> f64 {
        let y = self.x;
        self.x = self.a * self.x + self.b * rng.gauss();
        y
    }
}

/// Second-order Dryden filter (the `v` and `w` filters).
#[derive(Clone, Copy, Debug)]
struct Second {
    phi: [[f64; 2]; 2],
    /// Lower Cholesky factor of Q.
    l: [[f64; 2]; 2],
    /// Output row, variance-normalised.
    c: [f64; 2],
    x: [f64; 2],
}

/// Lower Cholesky factor of a 2×2 covariance (clamped at semi-definite).
fn chol2(q11: f64, q12: f64, q22: f64) -> [[f64; 2]; 2] {
    let l11 = q11.max(0.0).sqrt();
    let l21 = if l11 > 0.0 { q12 / l11 } else { 0.0 };
    let l22 = (q22 - l21 * l21).max(0.0).sqrt();
    [[l11, 0.0], [l21, l22]]
}

impl Second {
    fn new(t: f64, sigma: f64, h: f64, rng: &mut Rng) -> Second {
        let p = 1.0 / t;
        // A = [[0, 1], [−p², −2p]], B = [0, 1]ᵀ:
        // e^(As) = e^(−ps) [[1 + ps, s], [−p² s, 1 − ps]].
        let e = |s: f64| {
            let k = (-p * s).exp();
            [
                [k * (1.0 + p * s), k * s],
                [-k * p * p * s, k * (1.0 - p * s)],
            ]
        };
        let phi = e(h);
        // Q = ∫₀ʰ g gᵀ ds, g(s) = e^(As) B (column 2 of e^(As)), Simpson's rule.
        let n = 16;
        let mut q = [0.0; 3];
        for i in 0..=n {
            let s = h * i as f64 / n as f64;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let m = e(s);
            let g = [m[0][1], m[1][1]];
            q[0] += w * g[0] * g[0];
            q[1] += w * g[0] * g[1];
            q[2] += w * g[1] * g[1];
        }
        let q = q.map(|v| v * h / (3.0 * n as f64));
        // Stationary P = Φ P Φᵀ + Q, solved for (P11, P12, P22).
        let [[a, b], [c, d]] = phi;
        let m = [
            [1.0 - a * a, -2.0 * a * b, -b * b],
            [-a * c, 1.0 - (a * d + b * c), -b * d],
            [-c * c, -2.0 * c * d, 1.0 - d * d],
        ];
        let pv = solve3(m, q);
        // Output ∝ x1 + √3 T x2 (the zero of 1 + √3 T s).
        let c0 = [1.0, 3f64.sqrt() * t];
        let var = c0[0] * c0[0] * pv[0] + 2.0 * c0[0] * c0[1] * pv[1] + c0[1] * c0[1] * pv[2];
        let k = if var > 0.0 && var.is_finite() {
            sigma / var.sqrt()
        } else {
            0.0
        };
        // Stationary start: x ~ N(0, P).
        let lp = chol2(pv[0], pv[1], pv[2]);
        let (n1, n2) = (rng.gauss(), rng.gauss());
        Second {
            phi,
            l: chol2(q[0], q[1], q[2]),
            c: [k * c0[0], k * c0[1]],
            x: [lp[0][0] * n1, lp[1][0] * n1 + lp[1][1] * n2],
        }
    }

    #[inline]
    fn step(&mut self, rng: &mut Rng) -> f64 {
        let y = self.c[0] * self.x[0] + self.c[1] * self.x[1];
        let (n1, n2) = (rng.gauss(), rng.gauss());
        let [x1, x2] = self.x;
        let p = &self.phi;
        self.x = [
            p[0][0] * x1 + p[0][1] * x2 + self.l[0][0] * n1,
            p[1][0] * x1 + p[1][1] * x2 + self.l[1][0] * n1 + self.l[1][1] * n2,
        ];
        y
    }
}

/// Gaussian elimination with partial pivoting of a 3×3 system.
fn solve3(mut m: [[f64; 3]; 3], mut v: [f64; 3]) -> [f64; 3] {
    for col in 0..3 {
        let piv = (col..3)
            .max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))
            .unwrap_or(col);
        m.swap(col, piv);
        v.swap(col, piv);
        for r in col + 1..3 {
            let f = m[r][col] / m[col][col];
            let pivot_row = m[col];
            for (x, p) in m[r].iter_mut().zip(pivot_row).skip(col) {
                *x -= f * p;
            }
            v[r] -= f * v[col];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        let s: f64 = (r + 1..3).map(|c| m[r][c] * x[c]).sum();
        x[r] = (v[r] - s) / m[r][r];
    }
    x
}

/// The running Dryden filters of one flight, stepped at the plant rate.
#[derive(Clone, Debug)]
pub struct DrydenState {
    u: First,
    v: Second,
    w: Second,
    rng: Rng,
}

impl DrydenState {
    /// Filters for `d` at the mean `airspeed` [m/s] (which turns its
    /// lengths into times), stepped every `h` seconds, started in their
    /// stationary distribution, drawing from the turbulence stream `seed`.
    pub fn new(d: &Dryden, airspeed: f64, h: f64, seed: u64) -> DrydenState {
        let mut rng = Rng::new(seed);
        let t = d.length.map(|l| l / airspeed);
        DrydenState {
            u: First::new(t[0], d.sigma[0], h, &mut rng),
            v: Second::new(t[1], d.sigma[1], h, &mut rng),
            w: Second::new(t[2], d.sigma[2], h, &mut rng),
            rng,
        }
    }

    /// The body-axis turbulence `[u_g, v_g, w_g]` [m/s] over this plant step;
    /// advances the filters.
    #[inline]
    pub fn step(&mut self) -> [f64; 3] {
        [
            self.u.step(&mut self.rng),
            self.v.step(&mut self.rng),
            self.w.step(&mut self.rng),
        ]
    }
}

/// A discrete 1 − cos gust.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Gust {
    /// Start time t₀ [s].
    pub start: f64,
    /// Duration D [s] (> 0).
    pub duration: f64,
    /// Peak body-axis gust velocity A [m/s] (reached at t₀ + D/2).
    pub amplitude: [f64; 3],
}

impl Gust {
    /// The gust velocity at `t` [m/s].
    pub fn at(&self, t: f64) -> [f64; 3] {
        let x = (t - self.start) / self.duration;
        if !(0.0..=1.0).contains(&x) {
            return [0.0; 3];
        }
        let s = 0.5 * (1.0 - (std::f64::consts::TAU * x).cos());
        self.amplitude.map(|a| a * s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sample variance and normalised autocorrelation at the lags (in samples).
    fn stats(y: &[f64], lags: &[usize]) -> (f64, Vec<f64>) {
        let n = y.len() as f64;
        let mean = y.iter().sum::<f64>() / n;
        let var = y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        let rho = lags
            .iter()
            .map(|&l| {
                let c = y
                    .windows(l + 1)
                    .map(|w| (w[0] - mean) * (w[l] - mean))
                    .sum::<f64>()
                    / (y.len() - l) as f64;
                c / var
            })
            .collect();
        (var, rho)
    }

    /// The light preset over 4000 s at 1 kHz (kept every 10 ms): σ within
    /// statistical tolerance, and the autocorrelation at lags T/2 and T against
    /// Dryden's e^(−τ/T) (u) and e^(−τ/T)(1 − τ/2T) (v, w). With
    /// N = 4000 s / T independent stretches, the relative error of a variance
    /// estimate is about √(2/N) (u: T = 10 s, N = 400: 7 %), so the bounds are
    /// about 3 standard errors.
    #[test]
    fn dryden_variance_and_correlation_length() {
        const V: f64 = 20.0;
        let d = Dryden::LIGHT;
        let h = 0.001;
        let mut s = DrydenState::new(&d, V, h, 99);
        let n = 4_000_000;
        let keep = 10;
        let mut y = [(); 3].map(|_| Vec::with_capacity(n / keep));
        for k in 0..n {
            let g = s.step();
            if k % keep == 0 {
                for i in 0..3 {
                    y[i].push(g[i]);
                }
            }
        }
        for (i, name) in ["u", "v", "w"].iter().enumerate() {
            let t = d.length[i] / V;
            let lag = |tau: f64| (tau / (h * keep as f64)).round() as usize;
            let (var, rho) = stats(&y[i], &[lag(0.5 * t), lag(t)]);
            let sd = var.sqrt();
            let tol = if i == 2 { 0.12 } else { 0.25 };
            assert!(
                (sd / d.sigma[i] - 1.0).abs() < tol,
                "{name}: σ {sd} vs {}",
                d.sigma[i]
            );
            let r = |x: f64| {
                if i == 0 {
                    (-x).exp()
                } else {
                    (-x).exp() * (1.0 - 0.5 * x)
                }
            };
            for (got, x) in rho.iter().zip([0.5, 1.0]) {
                assert!(
                    (got - r(x)).abs() < 0.12,
                    "{name}: ρ({x} T) = {got} vs {}",
                    r(x)
                );
            }
        }
    }

    /// The discretisation is exact: the output's stationary variance is σ²
    /// whatever the step (checked against the analytic P via many short runs).
    #[test]
    fn second_order_normalisation_is_step_independent() {
        for h in [0.001, 0.01, 0.1] {
            let f = Second::new(2.5, 0.7, h, &mut Rng::new(1));
            // Recompute C P Cᵀ by iterating P = Φ P Φᵀ + Q from 0.
            let q = {
                let l = f.l;
                [
                    l[0][0] * l[0][0],
                    l[0][0] * l[1][0],
                    l[1][0] * l[1][0] + l[1][1] * l[1][1],
                ]
            };
            let [[a, b], [c, d]] = f.phi;
            let mut p = [0.0; 3];
            for _ in 0..200_000 {
                p = [
                    a * a * p[0] + 2.0 * a * b * p[1] + b * b * p[2] + q[0],
                    a * c * p[0] + (a * d + b * c) * p[1] + b * d * p[2] + q[1],
                    c * c * p[0] + 2.0 * c * d * p[1] + d * d * p[2] + q[2],
                ];
            }
            let k = f.c;
            let var = k[0] * k[0] * p[0] + 2.0 * k[0] * k[1] * p[1] + k[1] * k[1] * p[2];
            assert!((var.sqrt() - 0.7).abs() < 1e-3, "h={h}: {}", var.sqrt());
        }
    }

    #[test]
    fn one_minus_cos_gust() {
        let g = Gust {
            start: 2.0,
            duration: 1.0,
            amplitude: [0.0, 0.0, 4.0],
        };
        assert_eq!(g.at(1.99), [0.0; 3]);
        assert_eq!(g.at(2.0)[2], 0.0);
        assert!((g.at(2.5)[2] - 4.0).abs() < 1e-12);
        assert!((g.at(2.25)[2] - 2.0).abs() < 1e-12);
        assert!(g.at(3.0)[2].abs() < 1e-12);
        assert_eq!(g.at(3.01), [0.0; 3]);
    }
}
