//! The design model's gains (docs/model.md §2): the combined lateral
//! coefficients and the attitude gains g(Va) that the checker (reachability
//! sign), the code generator (constant folding) and the simulator's design
//! plant all use — one formula, here.

use crate::Airframe;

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

impl Airframe {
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
}
