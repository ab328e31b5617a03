//! The parameters of a fixed-wing aircraft (docs/model.md §1, thesis
//! Table 3.2): what a spec's plant block says and what the simulator flies.

use fsmc_runtime::Interval;

/// Linear aerodynamic coefficients of a fixed-wing airframe (docs/model.md §1),
/// dimensionless, per rad. Named in [`crate::COEFFICIENTS`] (`C_L_0` in a
/// spec is `c_l_0` here).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Aero {
    pub c_l_0: f64,
    pub c_l_alpha: f64,
    pub c_l_q: f64,
    pub c_l_delta_e: f64,
    pub c_d_0: f64,
    pub c_d_alpha: f64,
    pub c_d_q: f64,
    pub c_d_delta_e: f64,
    pub c_m_0: f64,
    pub c_m_alpha: f64,
    pub c_m_q: f64,
    pub c_m_delta_e: f64,
    pub c_y_0: f64,
    pub c_y_beta: f64,
    pub c_y_p: f64,
    pub c_y_r: f64,
    pub c_y_delta_a: f64,
    pub c_y_delta_r: f64,
    /// Rolling moment C_ℓ (the thesis's lateral "C_l…" entries).
    pub c_ell_0: f64,
    pub c_ell_beta: f64,
    pub c_ell_p: f64,
    pub c_ell_r: f64,
    pub c_ell_delta_a: f64,
    pub c_ell_delta_r: f64,
    pub c_n_0: f64,
    pub c_n_beta: f64,
    pub c_n_p: f64,
    pub c_n_r: f64,
    pub c_n_delta_a: f64,
    pub c_n_delta_r: f64,
}

/// Airframe, propulsion and air parameters (docs/model.md §1, thesis
/// Table 3.2), SI: a spec's plant block without its name and envelope, and
/// the aircraft the simulator flies. Filled by name through
/// [`crate::COEFFICIENTS`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Airframe {
    /// Mass m [kg].
    pub mass: f64,
    /// Gravity g [m/s²] (docs/model.md §0: 9.81).
    pub gravity: f64,
    /// Inertia [kg m²].
    pub jx: f64,
    pub jy: f64,
    pub jz: f64,
    pub jxz: f64,
    /// Wing area S [m²].
    pub wing_area: f64,
    /// Span b [m].
    pub span: f64,
    /// Mean chord c [m].
    pub chord: f64,
    /// Air density ρ [kg/m³].
    pub rho: f64,
    /// Propeller disc area S_prop [m²], C_prop, k_motor [m/s], k_Tp, k_Ω.
    pub s_prop: f64,
    pub c_prop: f64,
    pub k_motor: f64,
    pub k_tp: f64,
    pub k_omega: f64,
    pub aero: Aero,
    /// Where the wing stalls (docs/model.md §1.1); [`Stall::NONE`] keeps
    /// the coefficients linear at every α (thesis Table 3.2).
    pub stall: Stall,
}

/// The stall of the full plant (docs/model.md §1.1): below `alpha_max`
/// and above `alpha_min` the coefficients are exactly linear; beyond, a
/// cubic blend over `width` takes lift, drag and pitching moment to a flat
/// plate whose normal-force coefficient at 90° is `c_n_90`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Stall {
    /// Positive stall onset α_s+ [rad].
    pub alpha_max: f64,
    /// Negative stall onset α_s− [rad].
    pub alpha_min: f64,
    /// Blend width Δα from the onset to full stall [rad].
    pub width: f64,
    /// Flat-plate normal-force coefficient at α = 90° (Hoerner: 1.98).
    pub c_n_90: f64,
}

impl Stall {
    /// No stall: linear coefficients at every α (onsets at ±∞).
    pub const NONE: Stall = Stall {
        alpha_max: f64::INFINITY,
        alpha_min: f64::NEG_INFINITY,
        width: STALL_WIDTH,
        c_n_90: FLAT_PLATE_C_N_90,
    };

    /// The default stall of a plant block without `stall { … }`: the onsets
    /// [`STALL_MARGIN`] beyond the α envelope, so a controller that keeps α
    /// inside its envelope never meets the stall (docs/model.md §1.1).
    pub fn beyond(alpha: Interval) -> Stall {
        Stall {
            alpha_max: alpha.max + STALL_MARGIN,
            alpha_min: alpha.min - STALL_MARGIN,
            ..Stall::NONE
        }
    }

    /// Is this the linear plant ([`Stall::NONE`]'s onsets)?
    pub fn is_none(&self) -> bool {
        self.alpha_max == f64::INFINITY && self.alpha_min == f64::NEG_INFINITY
    }

    /// Is α [rad] beyond an onset (outside the exactly linear range)?
    pub fn is_beyond(&self, alpha: f64) -> bool {
        alpha > self.alpha_max || alpha < self.alpha_min
    }
}

impl Default for Stall {
    fn default() -> Stall {
        Stall::NONE
    }
}

/// The default margin of the stall onsets beyond the α envelope: 2° [rad].
pub const STALL_MARGIN: f64 = 2.0 * core::f64::consts::PI / 180.0;
/// The default blend width from onset to full stall: 8° [rad].
pub const STALL_WIDTH: f64 = 8.0 * core::f64::consts::PI / 180.0;
/// Normal-force coefficient of a flat plate broadside to the flow
/// (Hoerner, *Fluid-Dynamic Drag*, 1965, ch. 3).
pub const FLAT_PLATE_C_N_90: f64 = 1.98;

/// The flight envelope a controller is designed for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Envelope {
    /// Airspeed range [m/s]; measured `Va` is clamped into it (docs/model.md §3.0).
    pub airspeed: Interval,
    /// Angle-of-attack range [rad] (allocation `lift` clamps α_d into it).
    pub alpha: Interval,
}

/// Inertia constants (docs/model.md §1), `gamma = Jx Jz − Jxz²`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gammas {
    pub gamma: f64,
    pub g1: f64,
    pub g2: f64,
    pub g3: f64,
    pub g4: f64,
    pub g5: f64,
    pub g6: f64,
    pub g7: f64,
    pub g8: f64,
}

impl Airframe {
    /// The Aerosonde of thesis Table 3.2, g = 9.81 m/s²: the simulator's
    /// built-in aircraft, so it flies without reading a file
    /// (`specs/aerosonde_plant.fsmc` is checked equal to it by the CLI's tests).
    pub const fn aerosonde() -> Airframe {
        Airframe {
            mass: 13.5,
            gravity: 9.81,
            jx: 0.8244,
            jy: 1.135,
            jz: 1.759,
            jxz: 0.1204,
            wing_area: 0.55,
            span: 2.8956,
            chord: 0.18994,
            rho: 1.2682,
            s_prop: 0.2027,
            c_prop: 1.0,
            k_motor: 80.0,
            k_tp: 0.0,
            k_omega: 0.0,
            aero: Aero {
                c_l_0: 0.28,
                c_l_alpha: 3.45,
                c_l_q: 0.0,
                c_l_delta_e: -0.36,
                c_d_0: 0.03,
                c_d_alpha: 0.3,
                c_d_q: 0.0,
                c_d_delta_e: 0.0,
                c_m_0: -0.02338,
                c_m_alpha: -0.38,
                c_m_q: -3.6,
                c_m_delta_e: -0.5,
                c_y_0: 0.0,
                c_y_beta: -0.98,
                c_y_p: 0.0,
                c_y_r: 0.0,
                c_y_delta_a: 0.0,
                c_y_delta_r: -0.17,
                c_ell_0: 0.0,
                c_ell_beta: -0.12,
                c_ell_p: -0.26,
                c_ell_r: 0.14,
                c_ell_delta_a: 0.08,
                c_ell_delta_r: 0.105,
                c_n_0: 0.0,
                c_n_beta: 0.25,
                c_n_p: 0.022,
                c_n_r: -0.35,
                c_n_delta_a: 0.06,
                c_n_delta_r: -0.032,
            },
            stall: Stall::NONE,
        }
    }

    /// The inertia constants Γ, Γ1…Γ8 of docs/model.md §1.
    pub fn gammas(&self) -> Gammas {
        let (jx, jy, jz, jxz) = (self.jx, self.jy, self.jz, self.jxz);
        let gamma = jx * jz - jxz * jxz;
        Gammas {
            gamma,
            g1: jxz * (jx - jy + jz) / gamma,
            g2: (jz * (jz - jy) + jxz * jxz) / gamma,
            g3: jz / gamma,
            g4: jxz / gamma,
            g5: (jz - jx) / jy,
            g6: jxz / jy,
            g7: ((jx - jy) * jx + jxz * jxz) / gamma,
            g8: jx / gamma,
        }
    }

    /// Thrust [N] of the first-edition propeller law at throttle `delta_t`
    /// and airspeed `va` (docs/model.md §1).
    pub fn thrust(&self, delta_t: f64, va: f64) -> f64 {
        let k = self.k_motor * delta_t;
        0.5 * self.rho * self.s_prop * self.c_prop * (k * k - va * va)
    }

    /// Inverse of [`Airframe::thrust`]; `None` when no throttle ≥ 0 gives it.
    pub fn throttle_for(&self, thrust: f64, va: f64) -> Option<f64> {
        let sq = 2.0 * thrust / (self.rho * self.s_prop * self.c_prop) + va * va;
        (sq >= 0.0 && self.k_motor > 0.0).then(|| sq.sqrt() / self.k_motor)
    }
}
