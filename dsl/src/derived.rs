//! Quantities derived from the plant coefficients that both the checker
//! (reachability sign) and the code generator (constant folding) need.
//! Equations: `docs/model.md` §1 (Γ) and §2 (design gains).

use crate::model::Plant;

/// The inertia constants are the airframe's (`fsmc-world`).
pub use fsmc_world::Gammas;

/// Combined lateral coefficients `C_p• = Γ3 C_ℓ• + Γ4 C_n•`,
/// `C_r• = Γ4 C_ℓ• + Γ8 C_n•` (docs/model.md §2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lateral {
    pub c_p_0: f64,
    pub c_p_beta: f64,
    pub c_p_p: f64,
    pub c_p_r: f64,
    pub c_p_delta_a: f64,
    pub c_p_delta_r: f64,
    pub c_r_0: f64,
    pub c_r_beta: f64,
    pub c_r_p: f64,
    pub c_r_r: f64,
    pub c_r_delta_a: f64,
    pub c_r_delta_r: f64,
}

/// Decoupled attitude-model gains at one airspeed (docs/model.md §2, eqs. 4.1–4.7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignGains {
    pub g_phi1: f64,
    pub g_phi2: f64,
    pub g_theta1: f64,
    pub g_theta2: f64,
    pub g_theta3: f64,
    pub g_psi1: f64,
    pub g_psi2: f64,
}

impl Plant {
    /// Combined lateral coefficients.
    pub fn lateral(&self) -> Lateral {
        let g = self.gammas();
        let a = &self.aero;
        let p = |l: f64, n: f64| g.g3 * l + g.g4 * n;
        let r = |l: f64, n: f64| g.g4 * l + g.g8 * n;
        Lateral {
            c_p_0: p(a.c_ell_0, a.c_n_0),
            c_p_beta: p(a.c_ell_beta, a.c_n_beta),
            c_p_p: p(a.c_ell_p, a.c_n_p),
            c_p_r: p(a.c_ell_r, a.c_n_r),
            c_p_delta_a: p(a.c_ell_delta_a, a.c_n_delta_a),
            c_p_delta_r: p(a.c_ell_delta_r, a.c_n_delta_r),
            c_r_0: r(a.c_ell_0, a.c_n_0),
            c_r_beta: r(a.c_ell_beta, a.c_n_beta),
            c_r_p: r(a.c_ell_p, a.c_n_p),
            c_r_r: r(a.c_ell_r, a.c_n_r),
            c_r_delta_a: r(a.c_ell_delta_a, a.c_n_delta_a),
            c_r_delta_r: r(a.c_ell_delta_r, a.c_n_delta_r),
        }
    }

    /// Design-model gains at airspeed `va` [m/s].
    pub fn design_gains(&self, va: f64) -> DesignGains {
        let lat = self.lateral();
        let (rho, s, b, c, jy) = (self.rho, self.wing_area, self.span, self.chord, self.jy);
        let a = &self.aero;
        DesignGains {
            g_phi1: 0.25 * rho * va * s * b * b * lat.c_p_p,
            g_phi2: 0.5 * rho * va * va * s * b * lat.c_p_delta_a,
            g_theta1: rho * va * c * c * s * a.c_m_q / (4.0 * jy),
            g_theta2: rho * va * va * c * s * a.c_m_alpha / (2.0 * jy),
            g_theta3: rho * va * va * c * s * a.c_m_delta_e / (2.0 * jy),
            g_psi1: 0.25 * rho * va * s * b * b * lat.c_r_r,
            g_psi2: 0.5 * rho * va * va * s * b * lat.c_r_delta_r,
        }
    }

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
