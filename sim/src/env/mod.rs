//! The real-world environment a flight happens in (issue 8): a mismatched
//! plant, actuators, sensors, controller timing, wind, turbulence, gusts and
//! the ground — plain data ([`Environment`]), one flight's random draw of it
//! ([`Draw`]), and the flight loop that composes them ([`fly_in`]).
//!
//! [`Environment::ideal`] is today's world: the controller's own plant, exact
//! actuators and sensors, the controller at 1 kHz, still air, the default
//! ground ([`ground`]).
//! With it [`fly_in`] reproduces [`crate::scenario::fly`] bit for bit (which
//! is itself a thin call of it).
//!
//! Each model is documented in its module: [`perturb`] (mismatched plant),
//! [`actuator`], [`sensor`], [`turbulence`] (Dryden and 1 − cos gusts),
//! [`ground`] (crash and touchdown), [`feasible`] (infeasible draws),
//! [`stream`] (streaming metrics), [`rng`] (the per-component random streams);
//! docs/environment.md gathers them.
use std::fmt;

use crate::plant::Aircraft;
use crate::scenario::Scenario;

pub mod actuator;
pub mod feasible;
mod fly;
pub mod ground;
pub mod outcome;
pub mod perturb;
pub mod rng;
pub mod sensor;
pub mod stream;
pub mod turbulence;

pub use actuator::{Actuators, SurfaceActuator};
pub use feasible::{Feasibility, Infeasible, Unflyable};
pub(crate) use fly::fly_held;
pub use fly::{check_flyable, fly_in, fly_plant, EnvSample, FlightSummary, Setup};
pub use ground::{Ground, Landing, Touchdown};
pub use outcome::{CrashReason, DivergeReason, Outcome};
pub use perturb::{Perturbation, PlantFactors, Truth};
pub use sensor::{GaussMarkov, SensorBiases, SensorGroup, Sensors};
pub use stream::{FlightMetrics, MetricsStream};
pub use turbulence::{Dryden, Gust};

use rng::{stream_seed, Rng, Stream};

/// The plant's rate [Hz] (docs/scenarios.md: 1 kHz) and the default
/// tracking threshold [m]: the world's, shared with the language.
pub use fsmc_world::environment::{PLANT_RATE_HZ, TRACKING_THRESHOLD};

/// When the controller runs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Timing {
    /// Controller rate [Hz]; must divide the plant's 1 kHz. The controller
    /// is called every `1000 / rate_hz` plant steps with `dt` = its period;
    /// its command is held in between (zero-order hold), and so is the
    /// measurement it saw.
    pub rate_hz: u32,
    /// One-sample delay: the command computed at one controller sample
    /// reaches the actuators at the next one (one period later). Over the
    /// first period the first command is applied (there is no earlier one).
    pub delay: bool,
}

impl Timing {
    pub const IDEAL: Timing = Timing {
        rate_hz: PLANT_RATE_HZ,
        delay: false,
    };
}

/// Direction the mean wind blows *from*.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum WindDirection {
    /// Uniform over all directions.
    Any,
    /// Within `±half_width` [rad] of a headwind on the scenario's runway
    /// heading ([`Scenario::runway_heading`]); any direction in a scenario
    /// without a runway.
    Headwind { half_width: f64 },
    /// Always from this direction, clockwise from north [rad].
    From(f64),
}

/// Steady (mean) wind, drawn once per flight, horizontal.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Wind {
    /// Speed range `[lo, hi]` [m/s], drawn uniformly.
    pub speed: [f64; 2],
    pub direction: WindDirection,
}

impl Wind {
    pub const CALM: Wind = Wind {
        speed: [0.0, 0.0],
        direction: WindDirection::Any,
    };
}

/// Everything about the world of a flight except the controller and the
/// scenario. Plain data: the `environment NAME { … }` language is converted
/// into it by the CLI.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Environment {
    /// The aircraft flown.
    pub truth: Truth,
    pub actuators: Actuators,
    pub sensors: Sensors,
    pub timing: Timing,
    pub wind: Wind,
    /// Dryden turbulence (full plant only); `None`: none.
    pub turbulence: Option<Dryden>,
    /// Discrete 1 − cos gusts (full plant only).
    pub gusts: Vec<Gust>,
    /// The ground; `None`: none (today's world: flights may pass through it).
    pub ground: Option<Ground>,
    /// The infeasible-draw test; `None`: every draw is flown.
    pub feasibility: Option<Feasibility>,
    /// RMS e_tr at or below which a completed flight tracked [m].
    pub tracking_threshold: f64,
}

/// Why an environment cannot be flown.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvError {
    /// A value out of its domain: which field, its value, what it must be.
    Invalid {
        field: String,
        value: f64,
        must: String,
    },
    /// The controller rate does not divide the plant rate.
    ControllerRate { rate_hz: u32, plant_hz: f64 },
    /// Wind, turbulence or gusts on the design plant, which has no air.
    NoAir { scenario: String },
    /// The truth aircraft has no trim at the scenario's airspeed for a
    /// trimmed start.
    Trim(String),
}

impl fmt::Display for EnvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EnvError::Invalid { field, value, must } => {
                write!(f, "environment: {field} = {value} must be {must}")
            }
            EnvError::ControllerRate { rate_hz, plant_hz } => write!(
                f,
                "environment: controller rate {rate_hz} Hz must divide the plant's {plant_hz} Hz \
                 (e.g. 50, 100, 200, 250, 500, 1000)"
            ),
            EnvError::NoAir { scenario } => write!(
                f,
                "environment: wind, turbulence and gusts need the full plant; scenario \
                 '{scenario}' flies the design plant, which has no air (docs/model.md §2)"
            ),
            EnvError::Trim(e) => write!(f, "environment: the drawn aircraft: {e}"),
        }
    }
}

impl std::error::Error for EnvError {}

fn check(
    field: impl Into<String>,
    value: f64,
    ok: bool,
    must: impl Into<String>,
) -> Result<(), EnvError> {
    if ok {
        Ok(())
    } else {
        Err(EnvError::Invalid {
            field: field.into(),
            value,
            must: must.into(),
        })
    }
}

fn finite_nonneg(field: &str, v: f64) -> Result<(), EnvError> {
    check(field, v, v.is_finite() && v >= 0.0, "finite and ≥ 0")
}

/// `v` finite and in `[0, max]`.
fn in_range(
    field: impl Into<String>,
    v: f64,
    max: f64,
    must: impl Into<String>,
) -> Result<(), EnvError> {
    check(field, v, v.is_finite() && (0.0..=max).contains(&v), must)
}

/// Longest time a model may state [s] where the language has no bound of
/// its own (sim-only fields).
const MAX_TIME: f64 = 1.0e6;

/// The checks of [`Environment::validate`], one component each, against the
/// bounds the language's checker uses ([`fsmc_world::environment::bounds`]),
/// so every checked environment file validates.
mod valid {
    use super::*;
    use fsmc_world::environment::{bounds, MAX_DELAY_SAMPLES};

    pub(super) fn truth(truth: &Truth) -> Result<(), EnvError> {
        let Truth::Perturbed(p) = truth else {
            return Ok(());
        };
        for (n, v) in [
            ("perturbation.aero", p.aero),
            ("perturbation.mass", p.mass),
            ("perturbation.inertia", p.inertia),
        ] {
            check(
                n,
                v,
                v.is_finite() && (0.0..1.0).contains(&v),
                "a fraction in [0, 1)",
            )?;
        }
        in_range(
            "perturbation.aero_zero",
            p.aero_zero,
            bounds::ADDITIVE,
            format!("in [0, {}]", bounds::ADDITIVE),
        )
    }

    pub(super) fn actuators(a: &Actuators) -> Result<(), EnvError> {
        for (name, s) in [
            ("aileron", &a.aileron),
            ("elevator", &a.elevator),
            ("rudder", &a.rudder),
        ] {
            in_range(
                format!("actuators.{name}.tau"),
                s.tau,
                bounds::LAG,
                format!("in [0, {}] s", bounds::LAG),
            )?;
            check(
                format!("actuators.{name}.rate_limit"),
                s.rate_limit,
                s.rate_limit == f64::INFINITY
                    || (s.rate_limit > 0.0 && s.rate_limit <= bounds::SURFACE_RATE),
                format!("in (0, {}] rad/s (∞: none)", bounds::SURFACE_RATE),
            )?;
            if let Some([lo, hi]) = s.position_limit {
                let inside = |v: f64| v.is_finite() && v.abs() <= bounds::SURFACE_LIMIT;
                check(
                    format!("actuators.{name}.position_limit.min"),
                    lo,
                    inside(lo) && inside(hi) && lo < hi,
                    "finite, |·| ≤ π/2 rad, below the max",
                )?;
            }
        }
        in_range(
            "actuators.motor_tau",
            a.motor_tau,
            bounds::LAG,
            format!("in [0, {}] s", bounds::LAG),
        )
    }

    pub(super) fn sensors(sn: &Sensors) -> Result<(), EnvError> {
        let names = [
            "position",
            "velocity",
            "attitude",
            "rates",
            "airspeed",
            "air_angles",
        ];
        for ((name, g), max) in names.iter().zip(sn.groups()).zip(bounds::SENSORS) {
            in_range(
                format!("sensors.{name}.noise"),
                g.noise,
                max,
                "finite, in [0, the group's bound]",
            )?;
            let [lo, hi] = g.bias;
            check(
                format!("sensors.{name}.bias"),
                lo,
                lo.is_finite() && hi.is_finite() && lo <= hi && lo.abs() <= max && hi.abs() <= max,
                "a finite range lo ≤ hi within the group's bound",
            )?;
        }
        if let Some(d) = sn.position_drift {
            in_range(
                "sensors.position_drift.sigma",
                d.sigma,
                bounds::SENSORS[0],
                format!("finite, in [0, {}] m", bounds::SENSORS[0]),
            )?;
            check(
                "sensors.position_drift.tau",
                d.tau,
                d.tau.is_finite() && d.tau > 0.0 && d.tau <= bounds::DRIFT_TAU,
                format!("in (0, {}] s", bounds::DRIFT_TAU),
            )?;
        }
        Ok(())
    }

    pub(super) fn timing(t: Timing) -> Result<(), EnvError> {
        let r = t.rate_hz;
        if r == 0 || PLANT_RATE_HZ % r != 0 {
            return Err(EnvError::ControllerRate {
                rate_hz: r,
                plant_hz: PLANT_RATE_HZ as f64,
            });
        }
        // `delay` is one sample or none: MAX_DELAY_SAMPLES = 1 by construction.
        debug_assert_eq!(MAX_DELAY_SAMPLES, 1);
        Ok(())
    }

    pub(super) fn wind(w: &Wind) -> Result<(), EnvError> {
        let [lo, hi] = w.speed;
        check(
            "wind.speed.min",
            lo,
            lo.is_finite() && lo >= 0.0 && lo <= hi,
            "finite, ≥ 0, ≤ the max",
        )?;
        check(
            "wind.speed.max",
            hi,
            hi.is_finite() && hi <= bounds::STEADY_WIND,
            format!("finite, ≤ {} m/s", bounds::STEADY_WIND),
        )?;
        match w.direction {
            WindDirection::Any => Ok(()),
            WindDirection::Headwind { half_width } => in_range(
                "wind.direction.half_width",
                half_width,
                std::f64::consts::PI,
                "in [0, π] rad",
            ),
            WindDirection::From(d) => check(
                "wind.direction.from",
                d,
                d.is_finite() && d.abs() <= 100.0,
                "finite",
            ),
        }
    }

    pub(super) fn turbulence(d: &Dryden) -> Result<(), EnvError> {
        for i in 0..3 {
            check(
                format!("turbulence.length[{i}]"),
                d.length[i],
                d.length[i] > 0.0 && d.length[i] <= bounds::DRYDEN_LENGTH,
                format!("in (0, {}] m", bounds::DRYDEN_LENGTH),
            )?;
            in_range(
                format!("turbulence.sigma[{i}]"),
                d.sigma[i],
                bounds::DRYDEN_SIGMA,
                format!("in [0, {}] m/s", bounds::DRYDEN_SIGMA),
            )?;
        }
        Ok(())
    }

    pub(super) fn gust(i: usize, g: &Gust) -> Result<(), EnvError> {
        in_range(
            format!("gusts[{i}].start"),
            g.start,
            bounds::GUST_START,
            format!("in [0, {}] s", bounds::GUST_START),
        )?;
        check(
            format!("gusts[{i}].duration"),
            g.duration,
            g.duration > 0.0 && g.duration <= bounds::GUST_LENGTH,
            format!("in (0, {}] s", bounds::GUST_LENGTH),
        )?;
        for v in g.amplitude {
            check(
                format!("gusts[{i}].amplitude"),
                v,
                v.is_finite() && v.abs() <= bounds::GUST_AMPLITUDE,
                format!("finite, |·| ≤ {} m/s", bounds::GUST_AMPLITUDE),
            )?;
        }
        Ok(())
    }

    pub(super) fn ground(g: &Ground) -> Result<(), EnvError> {
        check(
            "ground.altitude",
            g.altitude,
            g.altitude.is_finite() && g.altitude.abs() <= bounds::GROUND_ALTITUDE,
            format!("finite, |·| ≤ {} m", bounds::GROUND_ALTITUDE),
        )?;
        check(
            "ground.max_sink_rate",
            g.max_sink_rate,
            g.max_sink_rate > 0.0 && g.max_sink_rate <= 100.0,
            "in (0, 100] m/s",
        )?;
        for (n, v) in [
            ("ground.half_length", g.half_length),
            ("ground.half_width", g.half_width),
        ] {
            check(n, v, v > 0.0 && v <= 1e5, "in (0, 1e5] m")?;
        }
        finite_nonneg("ground.flare_height", g.flare_height)
    }

    pub(super) fn feasibility(f: &Feasibility) -> Result<(), EnvError> {
        check(
            "feasibility.alpha.min",
            f.alpha[0],
            f.alpha[0].is_finite()
                && f.alpha[1].is_finite()
                && f.alpha[0] < f.alpha[1]
                && f.alpha[0] > -1.5
                && f.alpha[1] < 1.5,
            "a range inside ±1.5 rad",
        )?;
        check(
            "feasibility.sample",
            f.sample,
            f.sample.is_finite() && f.sample >= 0.001 && f.sample <= 10.0,
            "in [0.001, 10] s",
        )?;
        check(
            "feasibility.sustain",
            f.sustain,
            f.sustain.is_finite() && f.sustain >= 0.0 && f.sustain <= MAX_TIME,
            "finite, ≥ 0 s",
        )
    }

    pub(super) fn tracking(th: f64) -> Result<(), EnvError> {
        check(
            "tracking_threshold",
            th,
            th > 0.0 && th <= bounds::TRACKING_MAX_RMS,
            format!("in (0, {}] m", bounds::TRACKING_MAX_RMS),
        )
    }
}

impl Environment {
    /// Today's world (see the module docs).
    pub fn ideal() -> Environment {
        Environment {
            truth: Truth::Nominal,
            actuators: Actuators::IDEAL,
            sensors: Sensors::PERFECT,
            timing: Timing::IDEAL,
            wind: Wind::CALM,
            turbulence: None,
            gusts: Vec::new(),
            ground: None,
            feasibility: None,
            tracking_threshold: TRACKING_THRESHOLD,
        }
    }

    /// The issue's **realistic** world: aero coefficients ±20 %, mass and
    /// inertia ±10 %; steady wind 0–3 m/s (tnl: within ±45° of a headwind)
    /// plus Dryden light; sensors σ 0.5 m position, 0.2 m/s velocity, 0.5°
    /// attitude, 1°/s rates, 0.2 m/s Va, 0.5° α/β; surfaces τ = 0.02 s and
    /// 5 rad/s, motor τ = 0.1 s; controller 200 Hz; the runway; the
    /// feasibility test with the Aerosonde specs' α envelope (a caller with
    /// a spec sets its own). The shipped `realistic` environment file is
    /// meant to convert to exactly this.
    pub fn realistic() -> Environment {
        Environment {
            truth: Truth::Perturbed(Perturbation {
                aero: 0.2,
                aero_zero: 0.0,
                mass: 0.1,
                inertia: 0.1,
            }),
            actuators: Actuators::uniform(0.02, 5.0, 0.1),
            sensors: Sensors {
                position: SensorGroup::noise(0.5),
                velocity: SensorGroup::noise(0.2),
                attitude: SensorGroup::noise(0.5f64.to_radians()),
                rates: SensorGroup::noise(1f64.to_radians()),
                airspeed: SensorGroup::noise(0.2),
                air_angles: SensorGroup::noise(0.5f64.to_radians()),
                position_drift: None,
            },
            timing: Timing {
                rate_hz: 200,
                delay: false,
            },
            wind: Wind {
                speed: [0.0, 3.0],
                direction: WindDirection::Headwind {
                    half_width: std::f64::consts::FRAC_PI_4,
                },
            },
            turbulence: Some(Dryden::LIGHT),
            gusts: Vec::new(),
            ground: Some(Ground::RUNWAY),
            feasibility: Some(Feasibility::aerosonde()),
            tracking_threshold: TRACKING_THRESHOLD,
        }
    }

    /// The issue's **severe** world: [`Environment::realistic`] with steady
    /// wind 0–5 m/s, Dryden moderate, surfaces τ = 0.05 s and 3 rad/s, and
    /// the controller at 100 Hz with a one-sample delay.
    pub fn severe() -> Environment {
        let mut e = Environment::realistic();
        e.wind.speed = [0.0, 5.0];
        e.turbulence = Some(Dryden::MODERATE);
        e.actuators = Actuators::uniform(0.05, 3.0, 0.1);
        e.timing = Timing {
            rate_hz: 100,
            delay: true,
        };
        e
    }

    /// True when any model acts on the air (wind, turbulence, gusts).
    pub fn has_air(&self) -> bool {
        self.wind.speed[1] > 0.0 || self.turbulence.is_some() || !self.gusts.is_empty()
    }

    /// Checks every value (finite, within the bounds the language checks,
    /// rate divides 1 kHz); never a NaN flight from a bad environment.
    pub fn validate(&self) -> Result<(), EnvError> {
        valid::truth(&self.truth)?;
        valid::actuators(&self.actuators)?;
        valid::sensors(&self.sensors)?;
        valid::timing(self.timing)?;
        valid::wind(&self.wind)?;
        if let Some(d) = &self.turbulence {
            valid::turbulence(d)?;
        }
        for (i, g) in self.gusts.iter().enumerate() {
            valid::gust(i, g)?;
        }
        if let Some(g) = &self.ground {
            valid::ground(g)?;
        }
        if let Some(f) = &self.feasibility {
            valid::feasibility(f)?;
        }
        valid::tracking(self.tracking_threshold)
    }

    /// Plant steps per controller step, for `scenario`'s plant step.
    pub fn hold_steps(&self, scenario: &Scenario) -> Result<usize, EnvError> {
        let r = self.timing.rate_hz;
        let plant_hz = 1.0 / scenario.dt;
        let n = plant_hz / r as f64;
        if r == 0 || !(n.is_finite() && n >= 1.0 && (n - n.round()).abs() < 1e-9) {
            return Err(EnvError::ControllerRate {
                rate_hz: r,
                plant_hz,
            });
        }
        Ok(n.round() as usize)
    }
}

/// Everything random about one flight, a pure function of `(environment,
/// base aircraft, scenario, seed, flight index)` ([`Draw::new`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Draw {
    pub seed: u64,
    pub index: u64,
    /// The aircraft flown.
    pub truth: Aircraft,
    /// The perturbation factors, when the truth was drawn.
    pub factors: Option<PlantFactors>,
    /// The draw's steady wind in NED [m/s] (added to the scenario's own).
    pub wind_ned: [f64; 3],
    /// Its speed [m/s] and the direction it blows from (clockwise from north) [rad].
    pub wind_speed: f64,
    pub wind_from: f64,
    pub biases: SensorBiases,
    /// Seeds of the streams drawn during the flight.
    pub turbulence_seed: u64,
    pub noise_seed: u64,
    pub drift_seed: u64,
}

impl Draw {
    /// Draw number `index` of a campaign seeded `seed`: each component from
    /// its own stream ([`rng::stream_seed`]).
    pub fn new(
        env: &Environment,
        base: &Aircraft,
        scenario: &Scenario,
        seed: u64,
        index: u64,
    ) -> Draw {
        let s = |c| stream_seed(seed, index, c);
        let mut prng = Rng::new(s(Stream::Perturbation));
        let (truth, factors) = match &env.truth {
            Truth::Nominal => (*base, None),
            Truth::Fixed(a) => (*a, None),
            Truth::Perturbed(p) => {
                let (a, f) = perturb::perturb(base, p, &mut prng);
                (a, Some(f))
            }
        };
        let mut wrng = Rng::new(s(Stream::Wind));
        let speed = wrng.uniform(env.wind.speed[0], env.wind.speed[1]);
        let u = wrng.unit();
        let from = match (env.wind.direction, scenario.runway_heading()) {
            (WindDirection::From(d), _) => d,
            (WindDirection::Headwind { half_width }, Some(h)) => h + half_width * (2.0 * u - 1.0),
            _ => std::f64::consts::TAU * u,
        };
        let wind_ned = if speed == 0.0 {
            [0.0; 3]
        } else {
            [-speed * from.cos(), -speed * from.sin(), 0.0]
        };
        let biases = env.sensors.draw_biases(&mut Rng::new(s(Stream::Bias)));
        Draw {
            seed,
            index,
            truth,
            factors,
            wind_ned,
            wind_speed: speed,
            wind_from: from,
            biases,
            turbulence_seed: s(Stream::Turbulence),
            noise_seed: s(Stream::Noise),
            drift_seed: s(Stream::Drift),
        }
    }

    /// The nominal draw of [`Environment::ideal`]: `base`, calm, no bias.
    pub fn nominal(base: &Aircraft) -> Draw {
        Draw {
            seed: 0,
            index: 0,
            truth: *base,
            factors: None,
            wind_ned: [0.0; 3],
            wind_speed: 0.0,
            wind_from: 0.0,
            biases: SensorBiases::default(),
            turbulence_seed: 0,
            noise_seed: 0,
            drift_seed: 0,
        }
    }

    /// The truth's wings-level trim α [rad] at `airspeed` [m/s], if it
    /// trims (for the campaign's plots against the draw).
    pub fn trim_alpha(&self, airspeed: f64) -> Option<f64> {
        crate::plant::FullPlant::new(self.truth)
            .trim(airspeed)
            .ok()
            .map(|t| t.alpha)
    }
}

#[cfg(test)]
mod tests;
