//! The ground: a flat runway at a given altitude. The aircraft is a point
//! (its centre of gravity); its height over the ground is `h_g = −pd − altitude`.
//! An environment without a ground flies a plant with air (the full plant)
//! over the default one, [`Ground::RUNWAY`]: a flight that reaches the
//! ground is a crash in every environment (the design plant, the thesis's
//! abstract model, has none).
//!
//! **Contact** is the first plant step at whose end `h_g ≤ 0`; its time,
//! place and velocity are interpolated linearly within that 1 ms step to
//! `h_g = 0`. The flight ends at contact. A contact is a **touchdown** when
//! all of these hold, and a **crash** otherwise:
//!
//! 1. the scenario lands (it has a planned touchdown point: `tnl`);
//! 2. the sink rate (`ṗd`, down positive) is at most `max_sink_rate`
//!    (default 2 m/s; the planned flare ends at 0.59 m/s);
//! 3. the contact lies on the runway: a strip centred on the planned
//!    touchdown point along the landing course, `|along| ≤ half_length`
//!    (default 150 m) and `|cross| ≤ half_width` (default 15 m).
//!
//! A landing flight that reaches the end of its reference still airborne
//! but within `flare_height` (default 0.5 m) of the ground has reached the
//! runway at the end of the flare: its touchdown is reported at the last
//! sample (with `contact: false`).
use fsmc_runtime::Reference;

use super::outcome::CrashReason;
use crate::scenario::Scenario;

/// The runway and the touchdown rule.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ground {
    /// Runway altitude [m] (up).
    pub altitude: f64,
    /// Largest sink rate of a touchdown [m/s].
    pub max_sink_rate: f64,
    /// Runway half-length and half-width around the planned touchdown point [m].
    pub half_length: f64,
    pub half_width: f64,
    /// Height under which an airborne end of a landing counts as a touchdown [m].
    pub flare_height: f64,
}

impl Ground {
    /// The runway at altitude 0 with the default rule.
    pub const RUNWAY: Ground = Ground {
        altitude: 0.0,
        max_sink_rate: 2.0,
        half_length: 150.0,
        half_width: 15.0,
        flare_height: 0.5,
    };
}

/// Where a scenario plans to land.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Landing {
    /// Planned touchdown point (north, east) [m].
    pub point: [f64; 2],
    /// Landing course, clockwise from north [rad].
    pub course: f64,
    /// Planned touchdown time [s].
    pub time: f64,
}

impl Scenario {
    /// The runway heading (clockwise from north [rad]) that a headwind
    /// sector is centred on: `tnl` takes off north (ψ = 0; it lands on a 45°
    /// course). Other scenarios have none.
    pub fn runway_heading(&self) -> Option<f64> {
        (self.name == "tnl").then_some(0.0)
    }

    /// The planned touchdown of a landing scenario (`tnl`: the end of the
    /// reference, on its final course).
    pub fn landing(&self) -> Option<Landing> {
        if self.name != "tnl" {
            return None;
        }
        let r: Reference = self.trajectory.reference(self.duration);
        Some(Landing {
            point: [r.position[0], r.position[1]],
            course: r.velocity[1].atan2(r.velocity[0]),
            time: self.duration,
        })
    }
}

/// A contact with the ground, or the end of a landing.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Touchdown {
    /// Time [s].
    pub time: f64,
    /// Place (north, east) [m].
    pub position: [f64; 2],
    /// Along- and cross-track error from the planned point [m] (along
    /// positive beyond it, cross positive right of the course); `None` in a
    /// scenario that does not land.
    pub along: Option<f64>,
    pub cross: Option<f64>,
    /// Sink rate (down positive) [m/s].
    pub sink_rate: f64,
    /// Ground speed [m/s].
    pub ground_speed: f64,
    /// False: the flight ended airborne within the flare height.
    pub contact: bool,
}

impl Ground {
    /// Height over the ground of NED down position `pd`.
    pub fn height(&self, pd: f64) -> f64 {
        -pd - self.altitude
    }

    /// The contact on the step from `(t0, p0)` to `(t1, p1)` (NED
    /// positions), if `p1` is on or below the ground; `v1` is the NED
    /// velocity at `t1`.
    pub fn contact(
        &self,
        (t0, p0): (f64, [f64; 3]),
        (t1, p1): (f64, [f64; 3]),
        v1: [f64; 3],
        landing: Option<&Landing>,
    ) -> Option<Touchdown> {
        let (h0, h1) = (self.height(p0[2]), self.height(p1[2]));
        if h1 > 0.0 {
            return None;
        }
        let f = if h0 > h1 {
            (h0 / (h0 - h1)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let lerp = |a: f64, b: f64| a + f * (b - a);
        let position = [lerp(p0[0], p1[0]), lerp(p0[1], p1[1])];
        Some(self.touchdown(lerp(t0, t1), position, v1, landing, true))
    }

    pub(crate) fn touchdown(
        &self,
        time: f64,
        position: [f64; 2],
        v: [f64; 3],
        landing: Option<&Landing>,
        contact: bool,
    ) -> Touchdown {
        let (along, cross) = match landing {
            Some(l) => {
                let (s, c) = l.course.sin_cos();
                let d = [position[0] - l.point[0], position[1] - l.point[1]];
                (Some(d[0] * c + d[1] * s), Some(-d[0] * s + d[1] * c))
            }
            None => (None, None),
        };
        Touchdown {
            time,
            position,
            along,
            cross,
            sink_rate: v[2],
            ground_speed: v[0].hypot(v[1]),
            contact,
        }
    }

    /// Why a contact is a crash, if it is.
    pub fn crash_reason(&self, t: &Touchdown, landing: Option<&Landing>) -> Option<CrashReason> {
        if landing.is_none() {
            return Some(CrashReason::NoLanding {
                position: t.position,
            });
        }
        if t.sink_rate.is_nan() || t.sink_rate > self.max_sink_rate {
            return Some(CrashReason::SinkRate {
                sink_rate: t.sink_rate,
                limit: self.max_sink_rate,
            });
        }
        let (along, cross) = (t.along.unwrap_or(f64::NAN), t.cross.unwrap_or(f64::NAN));
        if along.is_nan()
            || cross.is_nan()
            || along.abs() > self.half_length
            || cross.abs() > self.half_width
        {
            return Some(CrashReason::OffRunway {
                along,
                cross,
                half_length: self.half_length,
                half_width: self.half_width,
            });
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::Aircraft;
    use crate::scenario::PlantKind;

    #[test]
    fn tnl_lands_at_the_end_of_its_course() {
        let s = Scenario::tnl(Aircraft::aerosonde(), PlantKind::Full);
        let l = s.landing().unwrap();
        assert!((l.point[0] - 1297.602374).abs() < 1e-5);
        assert!((l.point[1] - 864.219860).abs() < 1e-5);
        assert!((l.course - std::f64::consts::FRAC_PI_4).abs() < 1e-9);
        assert_eq!(s.runway_heading(), Some(0.0));
        let h = Scenario::helix_wide(Aircraft::aerosonde()).unwrap();
        assert!(h.landing().is_none() && h.runway_heading().is_none());
    }

    #[test]
    fn contact_is_interpolated_and_judged() {
        let g = Ground::RUNWAY;
        let l = Landing {
            point: [100.0, 0.0],
            course: 0.0,
            time: 10.0,
        };
        let x0 = [99.0, 0.0, -0.01];
        let mut x1 = [99.02, 0.0, 0.01];
        let td = g
            .contact((1.0, x0), (1.001, x1), [20.0, 0.0, 0.5], Some(&l))
            .unwrap();
        assert!((td.time - 1.0005).abs() < 1e-12);
        assert!((td.along.unwrap() + 0.99).abs() < 1e-9 && td.cross.unwrap().abs() < 1e-12);
        assert!(g.crash_reason(&td, Some(&l)).is_none());
        assert!(g.crash_reason(&td, None).is_some());
        let hard = g
            .contact((1.0, x0), (1.001, x1), [20.0, 0.0, 3.0], Some(&l))
            .unwrap();
        assert!(matches!(
            g.crash_reason(&hard, Some(&l)),
            Some(CrashReason::SinkRate { .. })
        ));
        x1[1] = 40.0;
        let off = g
            .contact((1.0, x0), (1.001, x1), [20.0, 0.0, 0.5], Some(&l))
            .unwrap();
        assert!(g
            .crash_reason(&off, Some(&l))
            .unwrap()
            .to_string()
            .contains("off the runway"));
        x1[2] = -0.001;
        assert!(g
            .contact((1.0, x0), (1.001, x1), [20.0, 0.0, 0.5], Some(&l))
            .is_none());
    }
}
