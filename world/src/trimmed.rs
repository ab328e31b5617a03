//! The trimmed lift curve (docs/model.md §3.4): lift and drag with the
//! elevator that balances pitch, `δe_bal(α) = −(C_m0 + C_mα α) / C_mδe`.
//! One home for the checker's envelope lint, the generator's folded
//! constants, the simulator's trim and its feasibility tests.
//!
//! Two forms, each written once because the callers' numbers depend on the
//! exact floating-point expression: [`Airframe::trimmed`] evaluates at one
//! α, [`Airframe::trimmed_curve`] gives the straight line's coefficients.

use crate::airframe::Airframe;

/// The trimmed (`C_m = 0`, q = 0) elevator and coefficients at one α.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trimmed {
    /// `δe_bal(α)` [rad]; 0 when `C_mδe = 0` (no trim: the plain curve).
    pub delta_e: f64,
    /// `C_L(α, δe_bal(α))`.
    pub c_l: f64,
    /// `C_D(α, δe_bal(α))`.
    pub c_d: f64,
}

/// The trimmed curves as straight lines, `C_L,trim(α) = c_l_0 + c_l_alpha α`
/// and `C_D,trim(α) = c_d_0 + c_d_alpha α` (δe eliminated symbolically).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimmedCurve {
    pub c_l_0: f64,
    pub c_l_alpha: f64,
    pub c_d_0: f64,
    pub c_d_alpha: f64,
}

impl Airframe {
    /// The trimmed elevator, lift and drag at `alpha` [rad]:
    /// `C_L,trim(α) = C_L0 + C_Lα α + C_Lδe δe_bal(α)`, `C_D` alike.
    pub fn trimmed(&self, alpha: f64) -> Trimmed {
        let a = &self.aero;
        let delta_e = if a.c_m_delta_e != 0.0 {
            -(a.c_m_0 + a.c_m_alpha * alpha) / a.c_m_delta_e
        } else {
            0.0
        };
        Trimmed {
            delta_e,
            c_l: a.c_l_0 + a.c_l_alpha * alpha + a.c_l_delta_e * delta_e,
            c_d: a.c_d_0 + a.c_d_alpha * alpha + a.c_d_delta_e * delta_e,
        }
    }

    /// The straight lines of the trimmed curves (the constants the code
    /// generator folds); `None` when `C_mδe = 0` (no pitch balance).
    pub fn trimmed_curve(&self) -> Option<TrimmedCurve> {
        let a = &self.aero;
        let cm_de = a.c_m_delta_e;
        (cm_de != 0.0).then(|| TrimmedCurve {
            c_l_0: a.c_l_0 - a.c_l_delta_e * a.c_m_0 / cm_de,
            c_l_alpha: a.c_l_alpha - a.c_l_delta_e * a.c_m_alpha / cm_de,
            c_d_0: a.c_d_0 - a.c_d_delta_e * a.c_m_0 / cm_de,
            c_d_alpha: a.c_d_alpha - a.c_d_delta_e * a.c_m_alpha / cm_de,
        })
    }

    /// The α [rad] at which the trimmed lift coefficient is `c_l`, from the
    /// curve through α = 0 and α = 1 (non-finite for a flat curve).
    pub fn trimmed_alpha_for(&self, c_l: f64) -> f64 {
        let c0 = self.trimmed(0.0).c_l;
        let c1 = self.trimmed(1.0).c_l - c0;
        (c_l - c0) / c1
    }

    /// The airspeed [m/s] at which the wing carries the weight in level
    /// flight with lift coefficient `c_l`: `√(2 m g / (ρ S C_L))` (NaN or
    /// infinite when `c_l ≤ 0`).
    pub fn level_airspeed(&self, c_l: f64) -> f64 {
        (2.0 * self.mass * self.gravity / (self.rho * self.wing_area * c_l)).sqrt()
    }

    /// The lift coefficient that carries the weight in level flight at `va`
    /// [m/s]: `2 m g / (ρ S Va²)`.
    pub fn level_lift(&self, va: f64) -> f64 {
        2.0 * self.mass * self.gravity / (self.rho * self.wing_area * va * va)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_two_forms_agree_on_table_3_2() {
        let a = Airframe::aerosonde();
        let line = a.trimmed_curve().unwrap();
        for alpha in [-0.2, 0.0, 0.1, 16f64.to_radians()] {
            let t = a.trimmed(alpha);
            assert!((t.c_l - (line.c_l_0 + line.c_l_alpha * alpha)).abs() < 1e-12);
            assert!((t.c_d - (line.c_d_0 + line.c_d_alpha * alpha)).abs() < 1e-12);
        }
        // docs/model.md §3.4: 0.2968 + 3.7236 α.
        assert!((line.c_l_0 - 0.2968).abs() < 1e-4 && (line.c_l_alpha - 3.7236).abs() < 1e-4);
        let alpha = a.trimmed_alpha_for(a.level_lift(20.0));
        assert!((a.trimmed(alpha).c_l - a.level_lift(20.0)).abs() < 1e-12);
    }
}
