//! The decoupled design plant of docs/model.md §2 with d = 0 (the thesis's "pure
//! scenario"): a thrust-vectoring point mass with decoupled attitude.
//!
//! State `x = [pn pe pd vn ve vd φ θ ψ φ' θ' ψ']` (position and velocity in
//! NED, Euler angles and their rates).
use nalgebra::Vector3;

use crate::plant::{rotation, Aircraft};
use crate::rk4::rk4_step;

/// Nominal airspeed of the design plant's attitude gains [m/s] (docs/model.md §2).
pub const NOMINAL_AIRSPEED: f64 = 20.0;

/// The attitude gains g(Va) of docs/model.md §2 [4.1–4.17], the airframe's
/// ([`Aircraft::design_gains`]).
pub use fsmc_world::DesignGains;

/// Design-plant inputs: thrust U1 [N] and the three surfaces [rad].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DesignInputs {
    pub thrust: f64,
    pub delta_a: f64,
    pub delta_e: f64,
    pub delta_r: f64,
}

/// The design plant (stateless, like [`crate::FullPlant`]).
#[derive(Clone, Copy, Debug)]
pub struct DesignPlant {
    pub mass: f64,
    pub g: f64,
    pub gains: DesignGains,
}

impl DesignPlant {
    /// Mass and gravity from `a`, gains at [`NOMINAL_AIRSPEED`].
    pub fn new(a: &Aircraft) -> DesignPlant {
        DesignPlant {
            mass: a.mass,
            g: a.gravity,
            gains: a.design_gains(NOMINAL_AIRSPEED),
        }
    }

    /// docs/model.md §2 with d = 0; `force_ned` [N] is the scenario disturbance.
    #[inline]
    pub fn derivatives(&self, x: &[f64; 12], u: &DesignInputs, force_ned: &[f64; 3]) -> [f64; 12] {
        let g = &self.gains;
        let (st, ct) = x[7].sin_cos();
        let (sp, cp) = x[8].sin_cos();
        let inv_m = 1.0 / self.mass;
        // [4.16]: Ux = U1 cθ cψ, Uy = U1 cθ sψ, Uz = −U1 sθ + m g.
        let ux = u.thrust * ct * cp;
        let uy = u.thrust * ct * sp;
        let uz = -u.thrust * st + self.mass * self.g;
        [
            x[3],
            x[4],
            x[5],
            (ux + force_ned[0]) * inv_m,
            (uy + force_ned[1]) * inv_m,
            (uz + force_ned[2]) * inv_m,
            x[9],
            x[10],
            x[11],
            g.g_phi1 * x[9] + g.g_phi2 * u.delta_a,
            g.g_theta1 * x[10] + g.g_theta2 * x[7] + g.g_theta3 * u.delta_e,
            g.g_psi1 * x[11] + g.g_psi2 * u.delta_r,
        ]
    }

    /// One RK4 step, inputs held.
    pub fn step(
        &self,
        x: &[f64; 12],
        u: &DesignInputs,
        force_ned: &[f64; 3],
        dt: f64,
    ) -> [f64; 12] {
        rk4_step(x, dt, |y| self.derivatives(y, u, force_ned))
    }

    /// The controller's measurement (docs/model.md §3.0): `u v w = Rᵀ v_ned`,
    /// `p q r` from the Euler rates, `Va = 20`, `α = θ`, `β = 0`.
    pub fn measure(&self, x: &[f64; 12]) -> fsmc_runtime::State {
        let (phi, theta, psi) = (x[6], x[7], x[8]);
        let r = rotation(phi, theta, psi);
        let vb = r.tr_mul(&Vector3::new(x[3], x[4], x[5]));
        let [p, q, rr] = body_rates(phi, theta, x[9], x[10], x[11]);
        fsmc_runtime::State::from_array(
            [
                x[0], x[1], x[2], vb.x, vb.y, vb.z, phi, theta, psi, p, q, rr,
            ],
            NOMINAL_AIRSPEED,
            theta,
            0.0,
        )
    }
}

/// Body rates from Euler rates: the inverse of the kinematics of docs/model.md §1,
/// `p = φ' − sθ ψ'`, `q = cφ θ' + sφ cθ ψ'`, `r = −sφ θ' + cφ cθ ψ'`.
pub fn body_rates(phi: f64, theta: f64, phi_d: f64, theta_d: f64, psi_d: f64) -> [f64; 3] {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    [
        phi_d - st * psi_d,
        cf * theta_d + sf * ct * psi_d,
        -sf * theta_d + cf * ct * psi_d,
    ]
}

/// Euler-angle rates from body rates (the kinematics of docs/model.md §1;
/// the inverse of [`body_rates`]).
pub fn euler_rates(phi: f64, theta: f64, p: f64, q: f64, r: f64) -> [f64; 3] {
    let (sf, cf) = phi.sin_cos();
    let (tt, ct) = (theta.tan(), theta.cos());
    let qr = q * sf + r * cf;
    [p + qr * tt, q * cf - r * sf, qr / ct]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gains_match_constants() {
        let g = Aircraft::aerosonde().design_gains(20.0);
        let want = [
            (g.g_phi1, -9.26133485662021),
            (g.g_phi2, 41.62706757288164),
            (g.g_theta1, -0.3990799868675313),
            (g.g_theta2, -8.871245598590308),
            (g.g_theta3, -11.672691577092511),
            (g.g_psi1, -5.533769950212374),
            (g.g_psi2, -3.8656921265499538),
        ];
        for (got, w) in want {
            assert!((got - w).abs() < 1e-12, "{got} vs {w}");
        }
        let g15 = Aircraft::aerosonde().design_gains(15.0);
        assert!((g15.g_psi2 - -2.174451821184349).abs() < 1e-12);
    }

    /// Euler rates → body rates inverts the kinematic matrix of docs/model.md §1.
    #[test]
    fn body_rates_invert_euler_kinematics() {
        let (phi, theta) = (0.4_f64, -0.6_f64);
        let [p, q, r] = body_rates(phi, theta, 0.3, -0.2, 0.7);
        let (sf, cf, tt, ct) = (phi.sin(), phi.cos(), theta.tan(), theta.cos());
        assert!((p + q * sf * tt + r * cf * tt - 0.3).abs() < 1e-15);
        assert!((q * cf - r * sf + 0.2).abs() < 1e-15);
        assert!(((q * sf + r * cf) / ct - 0.7).abs() < 1e-15);
    }

    /// Thrust equal to the weight, nose straight up, hovers.
    #[test]
    fn vertical_thrust_hovers() {
        let a = Aircraft::aerosonde();
        let plant = DesignPlant::new(&a);
        let mut x = [0.0; 12];
        x[7] = std::f64::consts::FRAC_PI_2;
        let de = -plant.gains.g_theta2 * x[7] / plant.gains.g_theta3;
        let u = DesignInputs {
            thrust: a.mass * a.gravity,
            delta_e: de,
            ..Default::default()
        };
        for _ in 0..1000 {
            x = plant.step(&x, &u, &[0.0; 3], 0.001);
        }
        assert!(x[..6].iter().all(|v| v.abs() < 1e-12), "{x:?}");
        let m = plant.measure(&x);
        assert_eq!((m.va, m.alpha, m.beta), (20.0, x[7], 0.0));
    }
}
