//! The stall of the full plant (docs/model.md §1.1): how far lift, drag and
//! pitching moment depart from their linear forms beyond the stall onset.
//!
//! Exactly zero change inside the onsets (the plant adds nothing there, so
//! it stays bit for bit the linear plant); beyond an onset a cubic blend
//! `h(t) = t² (3 − 2t)`, `t = (α − α_s) / Δα` clamped to [0, 1], goes from
//! the linear static coefficients to a flat plate's. `h(0) = h'(0) = 0` and
//! `h(1) = 1, h'(1) = 0`, so the coefficients are C¹ at both ends.
use fsmc_world::{Aero, Stall};

/// `h(t)` of the blend at α [rad]; `None` inside the linear range.
pub fn blend(stall: &Stall, alpha: f64) -> Option<f64> {
    let beyond = if alpha > stall.alpha_max {
        alpha - stall.alpha_max
    } else if alpha < stall.alpha_min {
        stall.alpha_min - alpha
    } else {
        return None;
    };
    let t = (beyond / stall.width).min(1.0);
    Some(t * t * (3.0 - 2.0 * t))
}

/// `[ΔC_L, ΔC_D, ΔC_m]` at α [rad] with `(sα, cα) = (sin α, cos α)`: the
/// blended coefficients minus the linear ones (docs/model.md §1.1),
///
/// ```text
/// ΔC = h(α) (C_fp(α) − C_lin(α)),  C_N = C_N90 sα,
/// C_L,fp = C_N cα,  C_D,fp = C_D0 + C_N sα,
/// C_m,fp = C_m0 − (x_n + ¼ |sα|) C_N,  x_n = −C_mα / C_Lα,
/// ```
///
/// `None` inside the onsets. The rate and surface terms are not blended.
#[inline]
pub fn excess(aero: &Aero, stall: &Stall, alpha: f64, sa: f64, ca: f64) -> Option<[f64; 3]> {
    let h = blend(stall, alpha)?;
    let normal = stall.c_n_90 * sa;
    let neutral = if aero.c_l_alpha != 0.0 {
        -aero.c_m_alpha / aero.c_l_alpha
    } else {
        0.0
    };
    // C_•0 cancels in the drag and the moment (both forms carry it).
    let lift = normal * ca - (aero.c_l_0 + aero.c_l_alpha * alpha);
    let drag = normal * sa - aero.c_d_alpha * alpha;
    let pitch = -(neutral + 0.25 * sa.abs()) * normal - aero.c_m_alpha * alpha;
    Some([h * lift, h * drag, h * pitch])
}

#[cfg(test)]
mod tests {
    use super::*;
    use fsmc_runtime::Interval;

    fn stall() -> Stall {
        Stall::beyond(Interval::new(-10f64.to_radians(), 16f64.to_radians()))
    }

    fn coefficients(alpha: f64) -> [f64; 3] {
        let a = fsmc_world::Airframe::aerosonde().aero;
        let (sa, ca) = alpha.sin_cos();
        let d = excess(&a, &stall(), alpha, sa, ca).unwrap_or([0.0; 3]);
        [
            a.c_l_0 + a.c_l_alpha * alpha + d[0],
            a.c_d_0 + a.c_d_alpha * alpha + d[1],
            a.c_m_0 + a.c_m_alpha * alpha + d[2],
        ]
    }

    #[test]
    fn nothing_changes_inside_the_onsets() {
        let a = fsmc_world::Airframe::aerosonde().aero;
        for deg in [-11.99, -5.0, 0.0, 10.0, 16.0, 17.99] {
            let al = f64::to_radians(deg);
            let (sa, ca) = al.sin_cos();
            assert_eq!(excess(&a, &stall(), al, sa, ca), None, "{deg}°");
        }
        assert_eq!(
            excess(&a, &Stall::NONE, 1.5, 1.5f64.sin(), 1.5f64.cos()),
            None
        );
    }

    #[test]
    fn the_coefficients_are_c1_through_both_ends_of_the_blend() {
        let s = stall();
        for edge in [
            s.alpha_max,
            s.alpha_max + s.width,
            s.alpha_min,
            s.alpha_min - s.width,
        ] {
            let h = 1e-7;
            let (lo, mid, hi) = (
                coefficients(edge - h),
                coefficients(edge),
                coefficients(edge + h),
            );
            for i in 0..3 {
                assert!((hi[i] - lo[i]).abs() < 1e-5, "value jumps at {edge}");
                let (left, right) = ((mid[i] - lo[i]) / h, (hi[i] - mid[i]) / h);
                assert!(
                    (left - right).abs() < 1e-4,
                    "slope jumps at {edge}: {left} vs {right}"
                );
            }
        }
    }

    #[test]
    fn lift_peaks_near_the_onset_and_falls_to_the_flat_plate() {
        let s = stall();
        let cl = |deg: f64| coefficients(deg.to_radians())[0];
        let peak = (160..400)
            .map(|d| cl(d as f64 / 10.0))
            .fold(f64::MIN, f64::max);
        assert!(peak < cl(18.0) + 0.1, "peak {peak}");
        let full = s.alpha_max + s.width;
        let flat = 1.98 * full.sin() * full.cos();
        assert!((coefficients(full)[0] - flat).abs() < 1e-12);
        assert!(cl(30.0) < cl(18.0) * 0.7);
        // Beyond stall the drag grows and the moment stays nose-down.
        assert!(coefficients(0.6)[1] > 0.5 && coefficients(0.6)[2] < 0.0);
    }
}
