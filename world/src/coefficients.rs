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

/// A required number of the airframe.
const fn number(
    group: &'static str,
    name: &'static str,
    unit: Unit,
    meaning: &'static str,
    field: fn(&mut Airframe) -> &mut f64,
) -> Coefficient {
    Coefficient {
        group,
        name,
        unit,
        required: true,
        meaning,
        slot: Slot::Number(field),
    }
}

/// A required aerodynamic coefficient (dimensionless, per rad) and its
/// campaign column name.
const fn aero(
    group: &'static str,
    name: &'static str,
    csv_name: &'static str,
    meaning: &'static str,
    field: fn(&mut Aero) -> &mut f64,
) -> Coefficient {
    Coefficient {
        group,
        name,
        unit: Unit::Dimensionless,
        required: true,
        meaning,
        slot: Slot::Aero { csv_name, field },
    }
}

/// Every parameter of a plant block, in the order of docs/model.md §1 and
/// of a plant file.
pub const COEFFICIENTS: &[Coefficient] = &[
    number("", "mass", Unit::Mass, "mass m [kg]", |a| &mut a.mass),
    number(
        "",
        "gravity",
        Unit::Acceleration,
        "gravity g [m/s²]",
        |a| &mut a.gravity,
    ),
    number(
        "inertia",
        "Jx",
        Unit::Inertia,
        "roll inertia Jx [kg m²]",
        |a| &mut a.jx,
    ),
    number(
        "inertia",
        "Jy",
        Unit::Inertia,
        "pitch inertia Jy [kg m²]",
        |a| &mut a.jy,
    ),
    number(
        "inertia",
        "Jz",
        Unit::Inertia,
        "yaw inertia Jz [kg m²]",
        |a| &mut a.jz,
    ),
    number(
        "inertia",
        "Jxz",
        Unit::Inertia,
        "product of inertia Jxz [kg m²]",
        |a| &mut a.jxz,
    ),
    number("geometry", "S", Unit::Area, "wing area S [m²]", |a| {
        &mut a.wing_area
    }),
    number("geometry", "b", Unit::Length, "span b [m]", |a| &mut a.span),
    number("geometry", "c", Unit::Length, "mean chord c [m]", |a| {
        &mut a.chord
    }),
    number(
        "air",
        "rho",
        Unit::Density,
        "air density ρ [kg/m³]",
        |a| &mut a.rho,
    ),
    number(
        "propeller",
        "S_prop",
        Unit::Area,
        "propeller disc area S_prop [m²]",
        |a| &mut a.s_prop,
    ),
    number(
        "propeller",
        "C_prop",
        Unit::Dimensionless,
        "propeller coefficient C_prop",
        |a| &mut a.c_prop,
    ),
    number(
        "propeller",
        "k_motor",
        Unit::Speed,
        "motor constant k_motor [m/s]",
        |a| &mut a.k_motor,
    ),
    number(
        "propeller",
        "k_Tp",
        Unit::Dimensionless,
        "propeller torque constant k_Tp",
        |a| &mut a.k_tp,
    ),
    number(
        "propeller",
        "k_Omega",
        Unit::Dimensionless,
        "propeller speed constant k_Ω",
        |a| &mut a.k_omega,
    ),
    aero("longitudinal", "C_L_0", "C_L0", "lift at α = 0", |a| {
        &mut a.c_l_0
    }),
    aero(
        "longitudinal",
        "C_L_alpha",
        "C_L_alpha",
        "lift slope [1/rad]",
        |a| &mut a.c_l_alpha,
    ),
    aero(
        "longitudinal",
        "C_L_q",
        "C_L_q",
        "lift per pitch rate",
        |a| &mut a.c_l_q,
    ),
    aero(
        "longitudinal",
        "C_L_delta_e",
        "C_L_delta_e",
        "lift per elevator [1/rad]",
        |a| &mut a.c_l_delta_e,
    ),
    aero("longitudinal", "C_D_0", "C_D0", "drag at α = 0", |a| {
        &mut a.c_d_0
    }),
    aero(
        "longitudinal",
        "C_D_alpha",
        "C_D_alpha",
        "drag slope [1/rad]",
        |a| &mut a.c_d_alpha,
    ),
    aero(
        "longitudinal",
        "C_D_q",
        "C_D_q",
        "drag per pitch rate",
        |a| &mut a.c_d_q,
    ),
    aero(
        "longitudinal",
        "C_D_delta_e",
        "C_D_delta_e",
        "drag per elevator [1/rad]",
        |a| &mut a.c_d_delta_e,
    ),
    Coefficient {
        group: "longitudinal",
        name: "C_D_p",
        unit: Unit::Dimensionless,
        required: false,
        meaning: "parasitic drag (Table 3.2; the linear model of docs/model.md §1 does not use it)",
        slot: Slot::Unused,
    },
    aero(
        "longitudinal",
        "C_m_0",
        "C_m0",
        "pitching moment at α = 0",
        |a| &mut a.c_m_0,
    ),
    aero(
        "longitudinal",
        "C_m_alpha",
        "C_m_alpha",
        "pitching moment slope [1/rad]",
        |a| &mut a.c_m_alpha,
    ),
    aero("longitudinal", "C_m_q", "C_m_q", "pitch damping", |a| {
        &mut a.c_m_q
    }),
    aero(
        "longitudinal",
        "C_m_delta_e",
        "C_m_delta_e",
        "pitching moment per elevator [1/rad]",
        |a| &mut a.c_m_delta_e,
    ),
    aero("lateral", "C_Y_0", "C_Y0", "side force at β = 0", |a| {
        &mut a.c_y_0
    }),
    aero(
        "lateral",
        "C_Y_beta",
        "C_Y_beta",
        "side force per sideslip [1/rad]",
        |a| &mut a.c_y_beta,
    ),
    aero(
        "lateral",
        "C_Y_p",
        "C_Y_p",
        "side force per roll rate",
        |a| &mut a.c_y_p,
    ),
    aero(
        "lateral",
        "C_Y_r",
        "C_Y_r",
        "side force per yaw rate",
        |a| &mut a.c_y_r,
    ),
    aero(
        "lateral",
        "C_Y_delta_a",
        "C_Y_delta_a",
        "side force per aileron [1/rad]",
        |a| &mut a.c_y_delta_a,
    ),
    aero(
        "lateral",
        "C_Y_delta_r",
        "C_Y_delta_r",
        "side force per rudder [1/rad]",
        |a| &mut a.c_y_delta_r,
    ),
    aero(
        "lateral",
        "C_l_0",
        "C_ell0",
        "rolling moment at β = 0",
        |a| &mut a.c_ell_0,
    ),
    aero(
        "lateral",
        "C_l_beta",
        "C_ell_beta",
        "rolling moment per sideslip [1/rad]",
        |a| &mut a.c_ell_beta,
    ),
    aero("lateral", "C_l_p", "C_ell_p", "roll damping", |a| {
        &mut a.c_ell_p
    }),
    aero(
        "lateral",
        "C_l_r",
        "C_ell_r",
        "rolling moment per yaw rate",
        |a| &mut a.c_ell_r,
    ),
    aero(
        "lateral",
        "C_l_delta_a",
        "C_ell_delta_a",
        "rolling moment per aileron [1/rad]",
        |a| &mut a.c_ell_delta_a,
    ),
    aero(
        "lateral",
        "C_l_delta_r",
        "C_ell_delta_r",
        "rolling moment per rudder [1/rad]",
        |a| &mut a.c_ell_delta_r,
    ),
    aero("lateral", "C_n_0", "C_n0", "yawing moment at β = 0", |a| {
        &mut a.c_n_0
    }),
    aero(
        "lateral",
        "C_n_beta",
        "C_n_beta",
        "yawing moment per sideslip [1/rad]",
        |a| &mut a.c_n_beta,
    ),
    aero(
        "lateral",
        "C_n_p",
        "C_n_p",
        "yawing moment per roll rate",
        |a| &mut a.c_n_p,
    ),
    aero("lateral", "C_n_r", "C_n_r", "yaw damping", |a| &mut a.c_n_r),
    aero(
        "lateral",
        "C_n_delta_a",
        "C_n_delta_a",
        "yawing moment per aileron [1/rad]",
        |a| &mut a.c_n_delta_a,
    ),
    aero(
        "lateral",
        "C_n_delta_r",
        "C_n_delta_r",
        "yawing moment per rudder [1/rad]",
        |a| &mut a.c_n_delta_r,
    ),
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
    stall(
        "alpha_max",
        Unit::Angle,
        "positive stall onset α_s+ [rad] (default: envelope α_max + 2°)",
        |a| &mut a.stall.alpha_max,
    ),
    stall(
        "alpha_min",
        Unit::Angle,
        "negative stall onset α_s− [rad] (default: envelope α_min − 2°)",
        |a| &mut a.stall.alpha_min,
    ),
    stall(
        "width",
        Unit::Angle,
        "blend width from onset to full stall [rad] (default 8°)",
        |a| &mut a.stall.width,
    ),
    stall(
        "C_N_90",
        Unit::Dimensionless,
        "flat-plate normal-force coefficient at 90° (default 1.98)",
        |a| &mut a.stall.c_n_90,
    ),
];

/// An optional number of the `stall { … }` group (docs/model.md §1.1);
/// the checker defaults what a plant block leaves out.
const fn stall(
    name: &'static str,
    unit: Unit,
    meaning: &'static str,
    field: fn(&mut Airframe) -> &mut f64,
) -> Coefficient {
    Coefficient {
        group: "stall",
        name,
        unit,
        required: false,
        meaning,
        slot: Slot::Number(field),
    }
}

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
