//! Named constants that more than one stage uses, each declared here once
//! (name, value, doc); a stage asks for it by function, so the number and its
//! documentation cannot drift apart between stages.
use fsmc_runtime::Channel;

use super::builder::{Lw, V};

impl Lw<'_> {
    /// Mass m [kg].
    pub fn mass(&mut self) -> V {
        let v = self.m.plant.mass;
        self.k("MASS", v, "Mass m [kg].")
    }

    /// Weight m g [N].
    pub fn weight(&mut self) -> V {
        let p = &self.m.plant;
        let v = p.mass * p.gravity;
        self.k("WEIGHT", v, "Weight m g [N].")
    }

    /// 1/m [1/kg].
    pub fn inv_mass(&mut self) -> V {
        let v = 1.0 / self.m.plant.mass;
        self.k("INV_MASS", v, "1/m [1/kg].")
    }

    /// Gravity g [m/s²].
    pub fn gravity(&mut self) -> V {
        let v = self.m.plant.gravity;
        self.k("GRAVITY", v, "Gravity g [m/s²].")
    }

    /// The airspeed envelope [m/s] (docs/model.md §3.0).
    pub fn airspeed_envelope(&mut self) -> (V, V) {
        let e = self.m.plant.envelope.airspeed;
        let lo = self.k(
            "VA_MIN",
            e.min,
            "Airspeed envelope, lower end [m/s] (docs/model.md §3.0).",
        );
        let hi = self.k("VA_MAX", e.max, "Airspeed envelope, upper end [m/s].");
        (lo, hi)
    }

    /// Thrust limits [N] (Table 4.2).
    pub fn thrust_limits(&mut self) -> (V, V) {
        let t = self.m.limits.thrust;
        let lo = self.limit(
            "THRUST_MIN",
            t.min,
            false,
            "Thrust limit, lower [N] (Table 4.2).",
        );
        let hi = self.limit(
            "THRUST_MAX",
            t.max,
            true,
            "Thrust limit, upper [N] (Table 4.2).",
        );
        (lo, hi)
    }

    /// An actuator limit (`upper` or lower), rounded toward the inside in
    /// the program's precision ([`Precision::round_inward`]): a command
    /// clamped to it is within the spec's limit in f32 too. In f64 it is
    /// the limit itself.
    pub fn limit(&mut self, name: &str, value: f64, upper: bool, doc: &str) -> V {
        let v = self.prog.precision.round_inward(value, upper);
        self.k(name, v, doc)
    }

    /// ½ ρ S [kg/m], the dynamic pressure times wing area over Va².
    pub fn half_rho_s(&mut self) -> V {
        let p = &self.m.plant;
        let v = 0.5 * p.rho * p.wing_area;
        self.k("HALF_RHO_S", v, "½ ρ S [kg/m].")
    }

    /// The slope c of a channel's surface [1/s].
    pub fn slope(&mut self, c: Channel) -> V {
        let v = self.m.surface(c).slope;
        let name = format!("SLOPE_{}", c.name().to_uppercase());
        self.k(&name, v, "Surface slope c [1/s].")
    }

    /// The switching gain k of a channel's surface (N for positions, rad for angles).
    pub fn gain(&mut self, c: Channel) -> V {
        let v = self.m.surface(c).gain;
        let name = format!("GAIN_{}", c.name().to_uppercase());
        let doc = if c.is_position() {
            "Switching gain k [N]."
        } else {
            "Switching gain k [rad]."
        };
        self.k(&name, v, doc)
    }
}

impl Lw<'_> {
    /// Declares the constants most stages use first, so they head the list.
    pub fn declare_shared(&mut self) {
        self.mass();
        self.weight();
        self.airspeed_envelope();
    }
}
