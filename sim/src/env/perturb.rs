//! The mismatched plant: the aircraft actually flown, drawn per flight around
//! the controller's own plant (or given outright, `--truth PLANT.fsmc`).
//!
//! Each aerodynamic coefficient `C` of the base aircraft is multiplied by its
//! own factor `f ~ U[1 − a, 1 + a]`; a coefficient that is zero in the base
//! (no factor can change it) instead gets an additive offset
//! `U[−z, z]`. The mass gets one factor `U[1 − m, 1 + m]`; each of
//! `Jx, Jy, Jz, Jxz` its own factor `U[1 − j, 1 + j]`. Geometry (S, b, c),
//! propulsion and air density are not perturbed.
//!
//! The inertia must stay physically valid: positive principal moments
//! (`Jx, Jy, Jz > 0`), the triangle inequalities (`Jx + Jy ≥ Jz`,
//! `Jy + Jz ≥ Jx`, `Jz + Jx ≥ Jy`) and `Jx Jz > Jxz²`. A draw that breaks
//! them is redrawn from the same stream (up to 1000 times, then the base
//! inertia is kept): the inertia factors are uniform on the valid part of
//! the box. Aerosonde at ±10 % breaks `Jx + Jy ≥ Jz` in a corner of the box.
use fsmc_world::coefficients::aero_coefficients;

use crate::plant::Aircraft;

use super::rng::Rng;

/// Multiplicative half-ranges (a fraction, 0.2 = ±20 %) and the additive
/// half-range for zero coefficients.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Perturbation {
    /// Aerodynamic coefficients, each its own factor `U[1 − aero, 1 + aero]`.
    pub aero: f64,
    /// Additive half-range for aerodynamic coefficients that are zero in the base.
    pub aero_zero: f64,
    /// Mass factor half-range.
    pub mass: f64,
    /// Inertia factors half-range (Jx, Jy, Jz, Jxz each).
    pub inertia: f64,
}

impl Perturbation {
    pub const NONE: Perturbation = Perturbation {
        aero: 0.0,
        aero_zero: 0.0,
        mass: 0.0,
        inertia: 0.0,
    };

    pub fn is_none(&self) -> bool {
        *self == Perturbation::NONE
    }
}

/// Which aircraft a flight flies.
#[allow(clippy::large_enum_variant)] // one per environment
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Truth {
    /// The controller's own plant, unperturbed (today's world).
    Nominal,
    /// The controller's plant with factors drawn per flight.
    Perturbed(Perturbation),
    /// A fixed aircraft (a separate plant file).
    Fixed(Aircraft),
}

/// What was drawn: factors (1 for zero coefficients) and offsets (0 for
/// non-zero ones).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlantFactors {
    pub mass: f64,
    /// Jx, Jy, Jz, Jxz.
    pub inertia: [f64; 4],
    /// In the order of the airframe's coefficient table
    /// ([`fsmc_world::coefficients::aero_coefficients`]).
    pub aero: [f64; 30],
    pub aero_offset: [f64; 30],
}

/// True when the inertia is physically valid (see the module docs).
pub fn inertia_valid(a: &Aircraft) -> bool {
    let (x, y, z, xz) = (a.jx, a.jy, a.jz, a.jxz);
    x > 0.0 && y > 0.0 && z > 0.0 && x + y >= z && y + z >= x && z + x >= y && x * z > xz * xz
}

/// Draws the truth aircraft around `base`.
pub fn perturb(base: &Aircraft, p: &Perturbation, rng: &mut Rng) -> (Aircraft, PlantFactors) {
    let mut a = *base;
    let mut f = PlantFactors {
        mass: 1.0,
        inertia: [1.0; 4],
        aero: [1.0; 30],
        aero_offset: [0.0; 30],
    };
    for (i, (_, _, field)) in aero_coefficients().enumerate() {
        let c = field(&mut a.aero);
        let u = rng.unit();
        if *c == 0.0 {
            let off = p.aero_zero * (2.0 * u - 1.0);
            f.aero_offset[i] = off;
            *c = off;
        } else {
            let k = 1.0 + p.aero * (2.0 * u - 1.0);
            f.aero[i] = k;
            *c *= k;
        }
    }
    f.mass = 1.0 + p.mass * (2.0 * rng.unit() - 1.0);
    a.mass *= f.mass;
    for _ in 0..1000 {
        let k = [0; 4].map(|_| 1.0 + p.inertia * (2.0 * rng.unit() - 1.0));
        let mut b = a;
        b.jx *= k[0];
        b.jy *= k[1];
        b.jz *= k[2];
        b.jxz *= k[3];
        if inertia_valid(&b) {
            f.inertia = k;
            a = b;
            break;
        }
    }
    (a, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perturbation_ranges_and_validity() {
        let base = Aircraft::aerosonde();
        let p = Perturbation {
            aero: 0.2,
            aero_zero: 0.01,
            mass: 0.1,
            inertia: 0.3,
        };
        let mut rng = Rng::new(5);
        for _ in 0..500 {
            let (a, f) = perturb(&base, &p, &mut rng);
            assert!(inertia_valid(&a));
            assert!((0.9..=1.1).contains(&f.mass));
            assert!(f.inertia.iter().all(|k| (0.7..=1.3).contains(k)));
            assert!((a.mass - base.mass * f.mass).abs() < 1e-12);
            assert!(f.aero.iter().all(|k| (0.8..=1.2).contains(k)));
            assert!((a.aero.c_l_alpha / base.aero.c_l_alpha - f.aero[1]).abs() < 1e-12);
            // C_L_q is zero in the Aerosonde: an offset, no factor.
            assert_eq!(f.aero[2], 1.0);
            assert!(a.aero.c_l_q.abs() <= 0.01 && a.aero.c_l_q == f.aero_offset[2]);
        }
        let (a, _) = perturb(&base, &Perturbation::NONE, &mut rng);
        assert_eq!(a, base);
    }
}
