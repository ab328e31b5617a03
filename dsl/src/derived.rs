//! Quantities derived from the plant coefficients that both the checker
//! (reachability sign) and the code generator (constant folding) need.
//! Equations: `docs/model.md` §1 (Γ) and §2 (design gains).

use crate::model::Plant;

/// The inertia constants are the airframe's (`fsmc-world`).
pub use fsmc_world::Gammas;

/// The design model's gains are the airframe's (`fsmc-world`).
pub use fsmc_world::{DesignGains, Lateral};

impl Plant {
    /// The design gains divided by their airspeed power: gφ1/Va, gφ2/Va²,
    /// gθ1/Va, gθ2/Va², gθ3/Va², gψ1/Va, gψ2/Va² (the constants the code
    /// generator folds; `design_gains(1.0)`, exact since ×1 is exact).
    pub fn design_gain_coefficients(&self) -> DesignGains {
        self.design_gains(1.0)
    }

    /// The input gain g of a channel at airspeed `va` (docs/model.md §3.1):
    /// 1/m for positions, gφ2, gθ3, gψ2 for the angles.
    pub fn input_gain(&self, channel: fsmc_runtime::Channel, va: f64) -> f64 {
        use fsmc_runtime::Channel::*;
        let g = self.design_gains(va);
        match channel {
            X | Y | Z => 1.0 / self.mass,
            Roll => g.g_phi2,
            Pitch => g.g_theta3,
            Yaw => g.g_psi2,
        }
    }
}

/// The trimmed lift curve and level flight (docs/model.md §3.4), on the
/// airframe's one trimmed curve ([`fsmc_world::Trimmed`]).
impl Plant {
    /// `C_L,trim(α) = C_L0 + C_Lα α + C_Lδe δe_bal(α)` with the elevator that
    /// balances pitch, `δe_bal(α) = −(C_m0 + C_mα α) / C_mδe` (`C_mδe = 0`
    /// means no trim, and the plain curve).
    pub fn trimmed_lift(&self, alpha: f64) -> f64 {
        self.airframe.trimmed(alpha).c_l
    }

    /// The slowest level flight on the wing alone within the α envelope,
    /// `√(2 m g / (ρ S C_L,trim(α_max)))` [m/s]; `None` when the wing gives
    /// no positive lift at α_max.
    pub fn min_level_airspeed(&self) -> Option<f64> {
        let cl = self.trimmed_lift(self.envelope.alpha.max);
        let v = self.airframe.level_airspeed(cl);
        (cl > 0.0 && v.is_finite()).then_some(v)
    }

    /// The α of level flight on the wing alone at airspeed `va` on the
    /// trimmed lift curve (possibly beyond the α envelope); `None` for a
    /// flat curve.
    pub fn trimmed_alpha(&self, va: f64) -> Option<f64> {
        let alpha = self
            .airframe
            .trimmed_alpha_for(self.airframe.level_lift(va));
        alpha.is_finite().then_some(alpha)
    }
}
