//! The one table of airframe parameters: the name a spec's plant block
//! writes (`C_L_0`), its group, unit and meaning, where it lives in an
//! [`Airframe`] or [`Envelope`], and, for the 30 aerodynamic coefficients,
//! the column name the campaign's CSV and JSON have always used (`C_L0`,
//! `C_ell0`; kept as data so that published campaign files stay valid).
//!
//! The checker reads every spec name, unit and group from here, fills an
//! [`Airframe`] through [`Airframe::set`], and the simulator's perturbation
//! walks [`aero_coefficients`] in this order (the order of its random draws).

use core::fmt;

use fsmc_runtime::Interval;

use crate::airframe::{Aero, Airframe, Envelope};

/// The physical unit of a parameter (the checker maps it onto its own unit
/// kinds and checks what the spec writes against it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    Dimensionless,
    Mass,
    Acceleration,
    Inertia,
    Area,
    Length,
    Density,
    Speed,
    Angle,
}

/// Where a parameter's value goes.
#[derive(Clone, Copy)]
pub enum Slot {
    /// A number of the airframe.
    Number(fn(&mut Airframe) -> &mut f64),
    /// An aerodynamic coefficient, and its campaign column name.
    Aero {
        csv_name: &'static str,
        field: fn(&mut Aero) -> &mut f64,
    },
    /// A range of the envelope.
    Range(fn(&mut Envelope) -> &mut Interval),
    /// Accepted in a spec and not used by the linear model (`C_D_p`).
    Unused,
}

/// One parameter of a plant block.
#[derive(Clone, Copy)]
pub struct Coefficient {
    /// The plant-block group it is written in (`""`: the block itself).
    pub group: &'static str,
    /// The name as a spec writes it.
    pub name: &'static str,
    pub unit: Unit,
    /// Must a plant block give it?
    pub required: bool,
    /// What it is, for messages and docs.
    pub meaning: &'static str,
    pub slot: Slot,
}

impl fmt::Debug for Coefficient {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Coefficient")
            .field("group", &self.group)
            .field("name", &self.name)
            .field("unit", &self.unit)
            .finish_non_exhaustive()
    }
}

impl Coefficient {
    /// Is this one a range (`airspeed 12 .. 30 m/s`) rather than a number?
    pub fn is_range(&self) -> bool {
        matches!(self.slot, Slot::Range(_))
    }

    /// The campaign column name of an aerodynamic coefficient.
    pub fn csv_name(&self) -> Option<&'static str> {
        match self.slot {
            Slot::Aero { csv_name, .. } => Some(csv_name),
            _ => None,
        }
    }
}

/// Every parameter of a plant block, in the order of docs/model.md §1 and
/// of a plant file.
pub const COEFFICIENTS: &[Coefficient] = &[
    Coefficient {
        group: "",
        name: "mass",
        unit: Unit::Mass,
        required: true,
        meaning: "mass m [kg]",
        slot: Slot::Number(|a| &mut a.mass),
    },
    Coefficient {
        group: "",
        name: "gravity",
        unit: Unit::Acceleration,
        required: true,
        meaning: "gravity g [m/s²]",
        slot: Slot::Number(|a| &mut a.gravity),
    },
    Coefficient {
        group: "inertia",
        name: "Jx",
        unit: Unit::Inertia,
        required: true,
        meaning: "roll inertia Jx [kg m²]",
        slot: Slot::Number(|a| &mut a.jx),
    },
    Coefficient {
        group: "inertia",
        name: "Jy",
        unit: Unit::Inertia,
        required: true,
        meaning: "pitch inertia Jy [kg m²]",
        slot: Slot::Number(|a| &mut a.jy),
    },
    Coefficient {
        group: "inertia",
        name: "Jz",
        unit: Unit::Inertia,
        required: true,
        meaning: "yaw inertia Jz [kg m²]",
        slot: Slot::Number(|a| &mut a.jz),
    },
    Coefficient {
        group: "inertia",
        name: "Jxz",
        unit: Unit::Inertia,
        required: true,
        meaning: "product of inertia Jxz [kg m²]",
        slot: Slot::Number(|a| &mut a.jxz),
    },
    Coefficient {
        group: "geometry",
        name: "S",
        unit: Unit::Area,
        required: true,
        meaning: "wing area S [m²]",
        slot: Slot::Number(|a| &mut a.wing_area),
    },
    Coefficient {
        group: "geometry",
        name: "b",
        unit: Unit::Length,
        required: true,
        meaning: "span b [m]",
        slot: Slot::Number(|a| &mut a.span),
    },
    Coefficient {
        group: "geometry",
        name: "c",
        unit: Unit::Length,
        required: true,
        meaning: "mean chord c [m]",
        slot: Slot::Number(|a| &mut a.chord),
    },
    Coefficient {
        group: "air",
        name: "rho",
        unit: Unit::Density,
        required: true,
        meaning: "air density ρ [kg/m³]",
        slot: Slot::Number(|a| &mut a.rho),
    },
    Coefficient {
        group: "propeller",
        name: "S_prop",
        unit: Unit::Area,
        required: true,
        meaning: "propeller disc area S_prop [m²]",
        slot: Slot::Number(|a| &mut a.s_prop),
    },
    Coefficient {
        group: "propeller",
        name: "C_prop",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "propeller coefficient C_prop",
        slot: Slot::Number(|a| &mut a.c_prop),
    },
    Coefficient {
        group: "propeller",
        name: "k_motor",
        unit: Unit::Speed,
        required: true,
        meaning: "motor constant k_motor [m/s]",
        slot: Slot::Number(|a| &mut a.k_motor),
    },
    Coefficient {
        group: "propeller",
        name: "k_Tp",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "propeller torque constant k_Tp",
        slot: Slot::Number(|a| &mut a.k_tp),
    },
    Coefficient {
        group: "propeller",
        name: "k_Omega",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "propeller speed constant k_Ω",
        slot: Slot::Number(|a| &mut a.k_omega),
    },
    Coefficient {
        group: "longitudinal",
        name: "C_L_0",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "lift at α = 0",
        slot: Slot::Aero {
            csv_name: "C_L0",
            field: |a| &mut a.c_l_0,
        },
    },
    Coefficient {
        group: "longitudinal",
        name: "C_L_alpha",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "lift slope [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_L_alpha",
            field: |a| &mut a.c_l_alpha,
        },
    },
    Coefficient {
        group: "longitudinal",
        name: "C_L_q",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "lift per pitch rate",
        slot: Slot::Aero {
            csv_name: "C_L_q",
            field: |a| &mut a.c_l_q,
        },
    },
    Coefficient {
        group: "longitudinal",
        name: "C_L_delta_e",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "lift per elevator [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_L_delta_e",
            field: |a| &mut a.c_l_delta_e,
        },
    },
    Coefficient {
        group: "longitudinal",
        name: "C_D_0",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "drag at α = 0",
        slot: Slot::Aero {
            csv_name: "C_D0",
            field: |a| &mut a.c_d_0,
        },
    },
    Coefficient {
        group: "longitudinal",
        name: "C_D_alpha",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "drag slope [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_D_alpha",
            field: |a| &mut a.c_d_alpha,
        },
    },
    Coefficient {
        group: "longitudinal",
        name: "C_D_q",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "drag per pitch rate",
        slot: Slot::Aero {
            csv_name: "C_D_q",
            field: |a| &mut a.c_d_q,
        },
    },
    Coefficient {
        group: "longitudinal",
        name: "C_D_delta_e",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "drag per elevator [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_D_delta_e",
            field: |a| &mut a.c_d_delta_e,
        },
    },
    Coefficient {
        group: "longitudinal",
        name: "C_D_p",
        unit: Unit::Dimensionless,
        required: false,
        meaning: "parasitic drag (Table 3.2; the linear model of docs/model.md §1 does not use it)",
        slot: Slot::Unused,
    },
    Coefficient {
        group: "longitudinal",
        name: "C_m_0",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "pitching moment at α = 0",
        slot: Slot::Aero {
            csv_name: "C_m0",
            field: |a| &mut a.c_m_0,
        },
    },
    Coefficient {
        group: "longitudinal",
        name: "C_m_alpha",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "pitching moment slope [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_m_alpha",
            field: |a| &mut a.c_m_alpha,
        },
    },
    Coefficient {
        group: "longitudinal",
        name: "C_m_q",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "pitch damping",
        slot: Slot::Aero {
            csv_name: "C_m_q",
            field: |a| &mut a.c_m_q,
        },
    },
    Coefficient {
        group: "longitudinal",
        name: "C_m_delta_e",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "pitching moment per elevator [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_m_delta_e",
            field: |a| &mut a.c_m_delta_e,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_Y_0",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "side force at β = 0",
        slot: Slot::Aero {
            csv_name: "C_Y0",
            field: |a| &mut a.c_y_0,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_Y_beta",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "side force per sideslip [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_Y_beta",
            field: |a| &mut a.c_y_beta,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_Y_p",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "side force per roll rate",
        slot: Slot::Aero {
            csv_name: "C_Y_p",
            field: |a| &mut a.c_y_p,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_Y_r",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "side force per yaw rate",
        slot: Slot::Aero {
            csv_name: "C_Y_r",
            field: |a| &mut a.c_y_r,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_Y_delta_a",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "side force per aileron [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_Y_delta_a",
            field: |a| &mut a.c_y_delta_a,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_Y_delta_r",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "side force per rudder [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_Y_delta_r",
            field: |a| &mut a.c_y_delta_r,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_l_0",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "rolling moment at β = 0",
        slot: Slot::Aero {
            csv_name: "C_ell0",
            field: |a| &mut a.c_ell_0,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_l_beta",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "rolling moment per sideslip [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_ell_beta",
            field: |a| &mut a.c_ell_beta,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_l_p",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "roll damping",
        slot: Slot::Aero {
            csv_name: "C_ell_p",
            field: |a| &mut a.c_ell_p,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_l_r",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "rolling moment per yaw rate",
        slot: Slot::Aero {
            csv_name: "C_ell_r",
            field: |a| &mut a.c_ell_r,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_l_delta_a",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "rolling moment per aileron [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_ell_delta_a",
            field: |a| &mut a.c_ell_delta_a,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_l_delta_r",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "rolling moment per rudder [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_ell_delta_r",
            field: |a| &mut a.c_ell_delta_r,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_n_0",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "yawing moment at β = 0",
        slot: Slot::Aero {
            csv_name: "C_n0",
            field: |a| &mut a.c_n_0,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_n_beta",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "yawing moment per sideslip [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_n_beta",
            field: |a| &mut a.c_n_beta,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_n_p",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "yawing moment per roll rate",
        slot: Slot::Aero {
            csv_name: "C_n_p",
            field: |a| &mut a.c_n_p,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_n_r",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "yaw damping",
        slot: Slot::Aero {
            csv_name: "C_n_r",
            field: |a| &mut a.c_n_r,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_n_delta_a",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "yawing moment per aileron [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_n_delta_a",
            field: |a| &mut a.c_n_delta_a,
        },
    },
    Coefficient {
        group: "lateral",
        name: "C_n_delta_r",
        unit: Unit::Dimensionless,
        required: true,
        meaning: "yawing moment per rudder [1/rad]",
        slot: Slot::Aero {
            csv_name: "C_n_delta_r",
            field: |a| &mut a.c_n_delta_r,
        },
    },
    Coefficient {
        group: "envelope",
        name: "airspeed",
        unit: Unit::Speed,
        required: true,
        meaning: "airspeed envelope [m/s]",
        slot: Slot::Range(|e| &mut e.airspeed),
    },
    Coefficient {
        group: "envelope",
        name: "alpha",
        unit: Unit::Angle,
        required: true,
        meaning: "angle-of-attack envelope [rad]",
        slot: Slot::Range(|e| &mut e.alpha),
    },
];

/// The parameter a spec calls `name`.
pub fn coefficient(name: &str) -> Option<&'static Coefficient> {
    COEFFICIENTS.iter().find(|c| c.name == name)
}

/// The 30 aerodynamic coefficients in table order: spec name, campaign
/// column name and field.
pub fn aero_coefficients(
) -> impl Iterator<Item = (&'static str, &'static str, fn(&mut Aero) -> &mut f64)> {
    COEFFICIENTS.iter().filter_map(|c| match c.slot {
        Slot::Aero { csv_name, field } => Some((c.name, csv_name, field)),
        _ => None,
    })
}

/// A name that is not a number of the airframe.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownCoefficient(pub String);

impl fmt::Display for UnknownCoefficient {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}` is not a number of the airframe", self.0)
    }
}

impl Airframe {
    /// Sets the parameter a spec calls `name`. A name that is not in
    /// [`COEFFICIENTS`], or is an envelope range, is an error; `C_D_p`
    /// (accepted, unused) is ignored.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), UnknownCoefficient> {
        let unknown = || UnknownCoefficient(name.into());
        match coefficient(name).ok_or_else(unknown)?.slot {
            Slot::Number(field) => *field(self) = value,
            Slot::Aero { field, .. } => *field(&mut self.aero) = value,
            Slot::Unused => {}
            Slot::Range(_) => return Err(unknown()),
        }
        Ok(())
    }

    /// Reads the number a spec calls `name` (`None` for a range, `C_D_p`
    /// or an unknown name).
    pub fn get(&self, name: &str) -> Option<f64> {
        let mut copy = *self;
        match coefficient(name)?.slot {
            Slot::Number(field) => Some(*field(&mut copy)),
            Slot::Aero { field, .. } => Some(*field(&mut copy.aero)),
            Slot::Unused | Slot::Range(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_number_round_trips_and_unknown_names_are_refused() {
        let mut a = Airframe::default();
        for (i, c) in COEFFICIENTS.iter().enumerate() {
            if matches!(c.slot, Slot::Number(_) | Slot::Aero { .. }) {
                a.set(c.name, i as f64 + 1.0).unwrap();
            }
        }
        for (i, c) in COEFFICIENTS.iter().enumerate() {
            if matches!(c.slot, Slot::Number(_) | Slot::Aero { .. }) {
                assert_eq!(a.get(c.name), Some(i as f64 + 1.0), "{}", c.name);
            }
        }
        assert_eq!(a.set("C_L0", 1.0), Err(UnknownCoefficient("C_L0".into())));
        assert!(a.set("alpha", 1.0).is_err());
        assert_eq!(a.set("C_D_p", 1.0), Ok(()));
        assert_eq!(aero_coefficients().count(), 30);
        assert_eq!(
            a.aero.c_ell_0,
            1.0 + COEFFICIENTS.iter().position(|c| c.name == "C_l_0").unwrap() as f64
        );
    }
}
