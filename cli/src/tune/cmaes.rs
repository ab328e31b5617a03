//! CMA-ES, the (μ/μ_w, λ) covariance matrix adaptation evolution strategy
//! (Hansen, "The CMA Evolution Strategy: A Tutorial", 2016, the default
//! parameters of its Table 1), with ask/tell so the caller evaluates a
//! generation in parallel.
//!
//! Written here rather than taken from a crate: the published Rust crates
//! either pull a second nalgebra and FreeType (for plots) into the build or
//! draw from a thread-local RNG, and `fsmc tune` must give the same result
//! for the same seed. This one draws every sample from one SplitMix64 stream
//! (Box–Muller normals) and uses the workspace's nalgebra for the
//! eigendecomposition of C.
//!
//! Box bounds are handled by evaluating the projection of a sample onto the
//! box and adding the squared distance to it as a penalty (the caller does
//! that with [`Cmaes::project`]); the distribution itself stays unbounded.
use fsmc_sim::disturbance::SplitMix64;
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// The optimiser's state for an `n`-dimensional problem.
pub struct Cmaes {
    n: usize,
    lambda: usize,
    mu: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
    mean: DVector<f64>,
    sigma: f64,
    p_sigma: DVector<f64>,
    p_c: DVector<f64>,
    c: DMatrix<f64>,
    /// Eigenvectors (columns) and square roots of the eigenvalues of `c`.
    b: DMatrix<f64>,
    d: DVector<f64>,
    generation: usize,
    rng: SplitMix64,
    spare_normal: Option<f64>,
    lower: f64,
    upper: f64,
}

impl Cmaes {
    /// Starts at `mean` with step size `sigma`; samples are projected onto
    /// `[lower, upper]` in every coordinate before evaluation.
    pub fn new(mean: Vec<f64>, sigma: f64, lower: f64, upper: f64, seed: u64) -> Cmaes {
        let n = mean.len().max(1);
        let nf = n as f64;
        let lambda = 4 + (3.0 * nf.ln()).floor() as usize;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| (mu as f64 + 0.5).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let mut mean = DVector::from_vec(mean);
        if mean.is_empty() {
            mean = DVector::zeros(1);
        }
        Cmaes {
            n,
            lambda,
            mu,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
            mean,
            sigma,
            p_sigma: DVector::zeros(n),
            p_c: DVector::zeros(n),
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            generation: 0,
            rng: SplitMix64(seed),
            spare_normal: None,
            lower,
            upper,
        }
    }

    /// Candidates per generation (λ).
    pub fn population(&self) -> usize {
        self.lambda
    }

    pub fn generation(&self) -> usize {
        self.generation
    }

    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// The distribution's mean (the current estimate of the optimum).
    pub fn mean(&self) -> Vec<f64> {
        self.mean.iter().copied().collect()
    }

    /// A standard normal deviate (Box–Muller on two uniforms in (0, 1]).
    fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        let u1 = 1.0 - self.rng.next_unit(); // (0, 1]
        let u2 = self.rng.next_unit();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare_normal = Some(r * s);
        r * c
    }

    /// λ new candidates, unprojected.
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        (0..self.lambda)
            .map(|_| {
                let z = DVector::from_fn(self.n, |_, _| self.normal());
                let y = &self.b * z.component_mul(&self.d);
                (&self.mean + self.sigma * y).iter().copied().collect()
            })
            .collect()
    }

    /// The point actually evaluated for `x` and the penalty for leaving the box.
    pub fn project(&self, x: &[f64]) -> (Vec<f64>, f64) {
        let p: Vec<f64> = x.iter().map(|v| v.clamp(self.lower, self.upper)).collect();
        let penalty = x.iter().zip(&p).map(|(a, b)| (a - b) * (a - b)).sum();
        (p, penalty)
    }

    /// Updates the distribution from the candidates of [`ask`](Self::ask)
    /// and their costs (lower is better; non-finite costs rank last).
    pub fn tell(&mut self, candidates: &[Vec<f64>], costs: &[f64]) {
        let mut order: Vec<usize> = (0..candidates.len()).collect();
        let key = |i: usize| {
            let c = costs[i];
            if c.is_finite() {
                c
            } else {
                f64::MAX
            }
        };
        order.sort_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
        let old = self.mean.clone();
        let ys: Vec<DVector<f64>> = order
            .iter()
            .take(self.mu)
            .map(|&i| (DVector::from_column_slice(&candidates[i]) - &old) / self.sigma)
            .collect();
        let mut y_w = DVector::zeros(self.n);
        for (w, y) in self.weights.iter().zip(&ys) {
            y_w += *w * y;
        }
        self.mean = &old + self.sigma * &y_w;

        // C^{-1/2} y_w = B D⁻¹ Bᵀ y_w.
        let inv_sqrt_c_y = &self.b * (self.b.transpose() * &y_w).component_div(&self.d);
        self.p_sigma = (1.0 - self.c_sigma) * &self.p_sigma
            + (self.c_sigma * (2.0 - self.c_sigma) * self.mu_eff).sqrt() * inv_sqrt_c_y;
        let g = (self.generation + 1) as f64;
        let norm_ps = self.p_sigma.norm();
        let h_sigma = norm_ps / (1.0 - (1.0 - self.c_sigma).powf(2.0 * g)).sqrt()
            < (1.4 + 2.0 / (self.n as f64 + 1.0)) * self.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        self.p_c = (1.0 - self.c_c) * &self.p_c
            + h * (self.c_c * (2.0 - self.c_c) * self.mu_eff).sqrt() * &y_w;
        let mut rank_mu = DMatrix::zeros(self.n, self.n);
        for (w, y) in self.weights.iter().zip(&ys) {
            rank_mu += *w * y * y.transpose();
        }
        let delta_h = (1.0 - h) * self.c_c * (2.0 - self.c_c);
        self.c = (1.0 - self.c_1 - self.c_mu + self.c_1 * delta_h) * &self.c
            + self.c_1 * &self.p_c * self.p_c.transpose()
            + self.c_mu * rank_mu;
        self.sigma *= ((self.c_sigma / self.d_sigma) * (norm_ps / self.chi_n - 1.0)).exp();
        self.sigma = self.sigma.clamp(1e-12, 1e6);
        self.generation += 1;
        self.decompose();
    }

    /// B and D from C (kept symmetric; eigenvalues floored so D stays finite).
    fn decompose(&mut self) {
        let sym = (&self.c + self.c.transpose()) * 0.5;
        let eig = SymmetricEigen::new(sym.clone());
        if eig.eigenvalues.iter().all(|v| v.is_finite()) {
            self.c = sym;
            self.b = eig.eigenvectors;
            self.d = eig.eigenvalues.map(|v| v.max(1e-20).sqrt());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(
        f: impl Fn(&[f64]) -> f64,
        x0: Vec<f64>,
        generations: usize,
        seed: u64,
    ) -> (f64, Vec<f64>) {
        let mut es = Cmaes::new(x0, 0.5, -10.0, 10.0, seed);
        let mut best = (f64::INFINITY, vec![]);
        for _ in 0..generations {
            let xs = es.ask();
            let costs: Vec<f64> = xs
                .iter()
                .map(|x| {
                    let (p, pen) = es.project(x);
                    let c = f(&p) + pen;
                    if c < best.0 {
                        best = (c, p.clone());
                    }
                    c
                })
                .collect();
            es.tell(&xs, &costs);
        }
        best
    }

    #[test]
    fn minimises_a_rotated_ill_conditioned_quadratic() {
        // f(x) = Σ 10^(3 i/(n−1)) (Σ_j R_ij (x_j − 1))², a rotated ellipsoid.
        let n = 8;
        let f = |x: &[f64]| {
            (0..n)
                .map(|i| {
                    let r: f64 = (0..n)
                        .map(|j| {
                            ((i * 7 + j * 3) % 5) as f64 * 0.2 - 0.4
                                + if i == j { 1.0 } else { 0.0 }
                        })
                        .zip(x)
                        .map(|(r, xj)| r * (xj - 1.0))
                        .sum();
                    10f64.powf(3.0 * i as f64 / (n - 1) as f64) * r * r
                })
                .sum::<f64>()
        };
        let (best, _) = run(f, vec![-3.0; n], 400, 1);
        assert!(best < 1e-8, "best {best}");
    }

    #[test]
    fn same_seed_same_path_other_seed_other_path() {
        let sphere = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>();
        let a = run(sphere, vec![2.0; 5], 20, 7);
        let b = run(sphere, vec![2.0; 5], 20, 7);
        let c = run(sphere, vec![2.0; 5], 20, 8);
        assert_eq!(a.1, b.1);
        assert_ne!(a.1, c.1);
    }

    #[test]
    fn stays_in_the_box_when_the_optimum_is_outside() {
        let f = |x: &[f64]| x.iter().map(|v| (v - 50.0).powi(2)).sum::<f64>();
        let (_, x) = run(f, vec![0.0; 3], 200, 3);
        for v in x {
            assert!((v - 10.0).abs() < 1e-3, "{v}");
        }
    }

    #[test]
    fn normals_have_unit_variance() {
        let mut es = Cmaes::new(vec![0.0], 1.0, -1.0, 1.0, 11);
        let n = 200_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let z = es.normal();
            s += z;
            s2 += z * z;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(
            mean.abs() < 0.01 && (var - 1.0).abs() < 0.01,
            "{mean} {var}"
        );
    }
}
