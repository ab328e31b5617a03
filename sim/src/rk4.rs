//! Fixed-step classical Runge–Kutta (docs/model.md §1: RK4, inputs held over each step).

/// One RK4 step of `x' = f(x)` over `dt`; the caller holds its inputs constant
/// inside `f` for the whole step. The four stages share one call site of `f`,
/// so the compiler inlines a large right-hand side once instead of calling it
/// four times (same arithmetic as the textbook unrolled form).
#[inline(always)]
pub fn rk4_step<const N: usize>(
    x: &[f64; N],
    dt: f64,
    mut f: impl FnMut(&[f64; N]) -> [f64; N],
) -> [f64; N] {
    let h2 = 0.5 * dt;
    let offsets = [h2, h2, dt];
    let mut k = [[0.0; N]; 4];
    let mut y = *x;
    for s in 0..4 {
        k[s] = f(&y);
        if s < 3 {
            for i in 0..N {
                y[i] = x[i] + offsets[s] * k[s][i];
            }
        }
    }
    let h6 = dt / 6.0;
    let [k1, k2, k3, k4] = k;
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = x[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Global error of RK4 is O(dt⁴): halving dt divides it by ≈ 16.
    #[test]
    fn fourth_order_on_a_smooth_problem() {
        // x'' = -x (harmonic oscillator) and a nonlinear y' = -y², from t = 0 to 2.
        let f = |x: &[f64; 3]| [x[1], -x[0], -x[2] * x[2]];
        let exact = |t: f64| [t.cos(), -t.sin(), 1.0 / (1.0 + t)];
        let err = |n: usize| {
            let dt = 2.0 / n as f64;
            let mut x = [1.0, 0.0, 1.0];
            for _ in 0..n {
                x = rk4_step(&x, dt, f);
            }
            let e = exact(2.0);
            (0..3).map(|i| (x[i] - e[i]).abs()).fold(0.0, f64::max)
        };
        let (e1, e2) = (err(20), err(40));
        let ratio = e1 / e2;
        assert!((ratio - 16.0).abs() < 1.5, "ratio {ratio}");
    }
}
