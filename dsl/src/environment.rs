//! The checked environment: the world a controller flies in (an
//! `environment NAME { … }` file, `dsl/README.md` § Environment files).
//! Plain data, every number in SI (angles in radians, times in seconds,
//! fractions as 0.2 for 20 %), built only by the checker, so every value is
//! finite and within the bounds the README states: no NaN can reach a flight.
//!
//! An absent block is the ideal world for that component: no perturbation,
//! still air, perfect sensors and actuators, the controller at the plant's
//! 1 kHz without delay, no ground. [`Environment::ideal`] is that world.

use std::fmt::Write;

use fsmc_world::environment::{DrydenParameters, DRYDEN_LIGHT, DRYDEN_MODERATE};

use crate::model::{Interval, SourceInfo};

/// The plant's integration rate (docs/scenarios.md: RK4 at 1 kHz); the
/// controller rate must divide it. The world's ([`fsmc_world::environment`]).
pub const PLANT_RATE_HZ: f64 = fsmc_world::environment::PLANT_RATE_HZ as f64;

/// Default tracking threshold: a flight tracks when its RMS e_tr ≤ 2 m (issue 8).
pub const DEFAULT_MAX_RMS: f64 = fsmc_world::environment::TRACKING_THRESHOLD;

/// A checked environment file.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// `environment realistic { … }` → `"realistic"`.
    pub name: String,
    /// The file and the SHA-256 of its text (campaigns refuse to merge shards
    /// of different environments). Empty for [`Environment::ideal`].
    pub source: SourceInfo,
    pub tracking: Tracking,
    pub plant: PlantPerturbation,
    pub wind: Wind,
    pub sensors: Sensors,
    pub actuators: Actuators,
    pub controller: ControllerTiming,
    /// `None`: no ground (flights may pass below any altitude).
    pub ground: Option<Ground>,
}

/// `tracking { max_rms 2 m }`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tracking {
    /// A completed flight tracks when its RMS tracking error is ≤ this [m]; > 0.
    pub max_rms: f64,
}

/// `plant { aero ±20 %  mass ±10 %  inertia ±10 %  additive { C_L_q ±0.5 } }`:
/// how the flown aircraft differs from the spec's plant. Each multiplicative
/// range is relative: a coefficient `c` of the group becomes `c·(1 + x)`,
/// x drawn (by the sim) from `[min, max]`; −1 < min ≤ max < 1, so every
/// factor is positive. `[0, 0]`: unperturbed.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantPerturbation {
    /// Aerodynamic coefficients (the `longitudinal` and `lateral` groups).
    pub aero: Interval,
    /// Mass.
    pub mass: Interval,
    /// Jx, Jy, Jz, Jxz: four independent factors from this range, redrawn by
    /// the simulator until the inertia is physically valid (docs/environment.md).
    pub inertia: Interval,
    /// Additive ranges: the coefficient becomes `c + x`, x from the range
    /// (for coefficients the plant has at zero). Names are the plant file's
    /// (`C_L_q`, `C_n_0`, …). The language reads them; the checker refuses
    /// them (E072) while the flight loop cannot fly them, so a checked
    /// environment has none.
    pub additive: Vec<AdditiveRange>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct AdditiveRange {
    /// A longitudinal or lateral coefficient name of the plant file (`C_Y_0`).
    pub coefficient: String,
    /// Dimensionless, |bounds| ≤ 100.
    pub range: Interval,
}

/// `wind { steady 0 .. 3 m/s  direction any  turbulence dryden(light)  gust { … } }`.
#[derive(Clone, Debug, PartialEq)]
pub struct Wind {
    /// Mean (steady) wind speed drawn per flight from `[min, max]` [m/s],
    /// 0 ≤ min ≤ max ≤ 50. `[0, 0]`: still air.
    pub steady: Interval,
    /// Where the mean wind blows from.
    pub direction: WindDirection,
    pub turbulence: Turbulence,
    /// Discrete 1 − cos gusts, in file order.
    pub gusts: Vec<Gust>,
}

/// Direction of the mean wind.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WindDirection {
    /// Uniform over all directions (`direction any`, the default).
    Any,
    /// `direction headwind(45 deg)`: in a scenario with a runway (tnl) the
    /// wind blows from within ±`half_width` [rad] of the runway heading, into
    /// the aircraft's face (one takes off and lands into the wind); scenarios
    /// without a runway take any direction. 0 < half_width ≤ π.
    Headwind { half_width: f64 },
    /// `direction from(270 deg)`: always from this azimuth [rad], clockwise
    /// from north (meteorological convention), 0 ≤ azimuth < 2π.
    From { azimuth: f64 },
}

/// Continuous turbulence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Turbulence {
    /// `turbulence none` (the default).
    None,
    /// `turbulence dryden(light)`, `dryden(moderate)` or explicit parameters:
    /// MIL-F-8785C Dryden forming filters, low altitude, body axes.
    Dryden(Dryden),
}

/// Dryden parameters (σ in m/s, L in m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dryden {
    /// `light`, `moderate`, or `None` when written out.
    pub preset: Option<DrydenPreset>,
    /// Intensities σ_u, σ_v, σ_w [m/s]: 0 ≤ σ ≤ 20.
    pub sigma_u: f64,
    pub sigma_v: f64,
    pub sigma_w: f64,
    /// Scale lengths L_u, L_v, L_w [m]: 0 < L ≤ 10 000.
    pub l_u: f64,
    pub l_v: f64,
    pub l_w: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DrydenPreset {
    Light,
    Moderate,
}

impl Dryden {
    /// Light turbulence at low altitude (issue 8; MIL-F-8785C): σ_u = σ_v = 1.06 m/s,
    /// σ_w = 0.7 m/s, L_u = L_v = 200 m, L_w = 50 m.
    pub const LIGHT: Dryden = Dryden::preset(DrydenPreset::Light, DRYDEN_LIGHT);
    /// Moderate: σ_u = σ_v = 2.12 m/s, σ_w = 1.4 m/s, the same lengths.
    pub const MODERATE: Dryden = Dryden::preset(DrydenPreset::Moderate, DRYDEN_MODERATE);

    const fn preset(preset: DrydenPreset, p: DrydenParameters) -> Dryden {
        Dryden {
            preset: Some(preset),
            sigma_u: p.sigma[0],
            sigma_v: p.sigma[1],
            sigma_w: p.sigma[2],
            l_u: p.length[0],
            l_v: p.length[1],
            l_w: p.length[2],
        }
    }
}

/// `gust { start 30 s  length 2 s  u 0 m/s  v 3 m/s  w 0 m/s }`: a discrete
/// gust `a·(1 − cos(2π(t − start)/length))/2` for start ≤ t ≤ start + length,
/// added to the plant's body-axis gust input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gust {
    /// Onset [s], 0 ≤ start ≤ 3600.
    pub start: f64,
    /// Duration [s], 0 < length ≤ 600.
    pub length: f64,
    /// Peak amplitude per body axis (u, v, w) [m/s], each |a| ≤ 50.
    pub amplitude: [f64; 3],
}

/// One value per sensor group (what the controller receives).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PerSensor<T> {
    /// North, east, down position [m].
    pub position: T,
    /// Velocity (u, v, w) [m/s].
    pub velocity: T,
    /// φ, θ, ψ [rad].
    pub attitude: T,
    /// p, q, r [rad/s].
    pub rates: T,
    /// Airspeed Va [m/s].
    pub airspeed: T,
    /// α and β [rad].
    pub alpha_beta: T,
}

/// `sensors { position 0.5 m … bias { … } drift { … } }`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Sensors {
    /// White-noise standard deviation per group (per axis), SI; 0 = exact.
    pub noise: PerSensor<f64>,
    /// Constant bias per group, drawn per flight and axis uniformly from the
    /// interval, SI; `[0, 0]` = none.
    pub bias: PerSensor<Interval>,
    /// First-order Gauss–Markov drift per group (GPS-like), `None` = none.
    pub drift: PerSensor<Option<GaussMarkov>>,
}

/// `gauss_markov(sigma 1 m, tau 60 s)`: ḃ = −b/τ + w, stationary σ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaussMarkov {
    /// Stationary standard deviation, SI unit of the group; ≥ 0.
    pub sigma: f64,
    /// Correlation time [s]; 0 < τ ≤ 86 400.
    pub tau: f64,
}

/// `actuators { surfaces { lag 0.02 s  rate 5 rad/s }  aileron { … }  thrust { lag 0.1 s } }`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuators {
    pub aileron: SurfaceActuator,
    pub elevator: SurfaceActuator,
    pub rudder: SurfaceActuator,
    pub thrust: ThrustActuator,
}

/// A control surface: command → rate limit → first-order lag → position limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceActuator {
    /// First-order lag time constant τ [s]; 0 = none; 0 ≤ τ ≤ 10.
    pub lag: f64,
    /// Rate limit [rad/s]; `None` = unlimited; 0 < rate ≤ 1000.
    pub rate: Option<f64>,
    /// Symmetric position limit ±limit [rad]; `None` = the spec's limits; 0 < limit ≤ π/2.
    pub limit: Option<f64>,
}

/// The motor: first-order thrust lag and an optional rate limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThrustActuator {
    /// Time constant τ [s]; 0 = none; 0 ≤ τ ≤ 10.
    pub lag: f64,
    /// Rate limit [N/s]; `None` = unlimited; 0 < rate ≤ 1e6.
    pub rate: Option<f64>,
}

impl SurfaceActuator {
    pub const IDEAL: SurfaceActuator = SurfaceActuator {
        lag: 0.0,
        rate: None,
        limit: None,
    };
}

/// `controller { rate 200 Hz  delay 1 sample }`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerTiming {
    /// Controller rate [Hz]; divides [`PLANT_RATE_HZ`]; 1 ≤ rate ≤ 1000.
    pub rate_hz: f64,
    /// Plant steps per controller sample: `1000 / rate_hz`, exact (zero-order hold).
    pub steps_per_sample: u32,
    /// The command computed at sample k is applied at sample k + delay; 0 ≤ delay ≤ 10.
    pub delay_samples: u32,
}

impl ControllerTiming {
    /// The controller's own period [s] (the `dt` passed to `step`).
    pub fn period(&self) -> f64 {
        self.steps_per_sample as f64 / PLANT_RATE_HZ
    }
}

/// `ground { altitude 0 m }`: below this altitude (h, up) a flight has crashed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    /// [m], |altitude| ≤ 10 000.
    pub altitude: f64,
}

impl Environment {
    /// Today's world: the spec's plant exactly, still air, exact sensors and
    /// actuators, the controller at 1 kHz without delay, no ground, 2 m threshold.
    pub fn ideal() -> Environment {
        Environment {
            name: "ideal".to_string(),
            source: SourceInfo::default(),
            tracking: Tracking {
                max_rms: DEFAULT_MAX_RMS,
            },
            plant: PlantPerturbation {
                aero: Interval::new(0.0, 0.0),
                mass: Interval::new(0.0, 0.0),
                inertia: Interval::new(0.0, 0.0),
                additive: Vec::new(),
            },
            wind: Wind {
                steady: Interval::new(0.0, 0.0),
                direction: WindDirection::Any,
                turbulence: Turbulence::None,
                gusts: Vec::new(),
            },
            sensors: Sensors::default(),
            actuators: Actuators {
                aileron: SurfaceActuator::IDEAL,
                elevator: SurfaceActuator::IDEAL,
                rudder: SurfaceActuator::IDEAL,
                thrust: ThrustActuator {
                    lag: 0.0,
                    rate: None,
                },
            },
            controller: ControllerTiming {
                rate_hz: PLANT_RATE_HZ,
                steps_per_sample: 1,
                delay_samples: 0,
            },
            ground: None,
        }
    }

    /// True when this environment changes nothing in a flight (the tracking
    /// threshold and the name aside): flights are today's, bit for bit.
    pub fn is_ideal(&self) -> bool {
        let mut me = self.clone();
        let ideal = Environment::ideal();
        me.name = ideal.name.clone();
        me.source = ideal.source.clone();
        me.tracking = ideal.tracking;
        me == ideal
    }

    /// One screen for `fsmc check env.fsmc`.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "{}: environment {} ✓", self.source.path, self.name);
        let _ = writeln!(s, "  tracking: RMS e_tr ≤ {} m", self.tracking.max_rms);
        self.plant.summarize(&mut s);
        self.wind.summarize(&mut s);
        self.sensors.summarize(&mut s);
        self.actuators.summarize(&mut s);
        let c = &self.controller;
        let _ = writeln!(
            s,
            "  controller: {} Hz (every {} plant steps), delay {} sample(s)",
            c.rate_hz, c.steps_per_sample, c.delay_samples
        );
        let _ = writeln!(
            s,
            "  ground: {}",
            self.ground.map_or("none".to_string(), |g| format!(
                "crash below {} m",
                g.altitude
            ))
        );
        if !self.source.hash.is_empty() {
            let _ = writeln!(
                s,
                "  source: {} (sha256 {})",
                self.source.path,
                &self.source.hash[..16]
            );
        }
        s
    }
}

/// The summary's lines, one component each.
impl PlantPerturbation {
    fn summarize(&self, s: &mut String) {
        let p = self;
        let _ = write!(
            s,
            "  plant: aero {}, mass {}, inertia {}",
            pct(p.aero),
            pct(p.mass),
            pct(p.inertia)
        );
        for a in &p.additive {
            let _ = write!(
                s,
                ", {} + [{}, {}]",
                a.coefficient, a.range.min, a.range.max
            );
        }
        s.push('\n');
    }
}

impl Wind {
    fn summarize(&self, s: &mut String) {
        let w = self;
        let dir = match w.direction {
            WindDirection::Any => "any direction".to_string(),
            WindDirection::Headwind { half_width } => format!(
                "headwind ±{:.1} deg on a runway, else any direction",
                half_width.to_degrees()
            ),
            WindDirection::From { azimuth } => {
                format!("from {:.1} deg", azimuth.to_degrees())
            }
        };
        let turb = match w.turbulence {
            Turbulence::None => "no turbulence".to_string(),
            Turbulence::Dryden(d) => format!(
                "Dryden{} σ_uvw {}/{}/{} m/s, L_uvw {}/{}/{} m",
                match d.preset {
                    Some(DrydenPreset::Light) => " light:",
                    Some(DrydenPreset::Moderate) => " moderate:",
                    None => "",
                },
                d.sigma_u,
                d.sigma_v,
                d.sigma_w,
                d.l_u,
                d.l_v,
                d.l_w
            ),
        };
        let _ = writeln!(
            s,
            "  wind: steady {} … {} m/s, {dir}; {turb}; {} gust(s)",
            w.steady.min,
            w.steady.max,
            w.gusts.len()
        );
        for g in &w.gusts {
            let _ = writeln!(
                s,
                "    gust at {} s for {} s, peak (u, v, w) = ({}, {}, {}) m/s",
                g.start, g.length, g.amplitude[0], g.amplitude[1], g.amplitude[2]
            );
        }
    }
}

impl Sensors {
    fn summarize(&self, s: &mut String) {
        let n = &self.noise;
        let _ = writeln!(
            s,
            "  sensor noise σ: position {} m, velocity {} m/s, attitude {:.3} deg, rates {:.3} deg/s, airspeed {} m/s, α/β {:.3} deg",
            n.position,
            n.velocity,
            n.attitude.to_degrees(),
            n.rates.to_degrees(),
            n.airspeed,
            n.alpha_beta.to_degrees()
        );
        let (b, d) = (&self.bias, &self.drift);
        let groups = [
            ("position", b.position, d.position),
            ("velocity", b.velocity, d.velocity),
            ("attitude", b.attitude, d.attitude),
            ("rates", b.rates, d.rates),
            ("airspeed", b.airspeed, d.airspeed),
            ("alpha_beta", b.alpha_beta, d.alpha_beta),
        ];
        for (name, bias, drift) in groups {
            if bias.min != 0.0 || bias.max != 0.0 {
                let _ = writeln!(s, "    {name} bias in [{}, {}] (SI)", bias.min, bias.max);
            }
            if let Some(d) = drift {
                let _ = writeln!(
                    s,
                    "    {name} drift: Gauss–Markov σ {} (SI), τ {} s",
                    d.sigma, d.tau
                );
            }
        }
    }
}

impl Actuators {
    fn summarize(&self, s: &mut String) {
        let a = self;
        for (name, x) in [
            ("aileron", a.aileron),
            ("elevator", a.elevator),
            ("rudder", a.rudder),
        ] {
            let _ = writeln!(
                s,
                "  {name:<8}  lag {} s, rate {}, limit {}",
                x.lag,
                x.rate
                    .map_or("unlimited".to_string(), |r| format!("{r} rad/s")),
                x.limit
                    .map_or("the spec's".to_string(), |l| format!("±{l} rad"))
            );
        }
        let _ = writeln!(
            s,
            "  thrust    lag {} s, rate {}",
            a.thrust.lag,
            a.thrust
                .rate
                .map_or("unlimited".to_string(), |r| format!("{r} N/s"))
        );
    }
}

/// `±20 %` or `-10 % … +20 %`.
fn pct(iv: Interval) -> String {
    let (a, b) = (iv.min * 100.0, iv.max * 100.0);
    if a == -b {
        format!("±{} %", round6(b))
    } else {
        format!("{} … {} %", round6(a), round6(b))
    }
}

/// Percentages read back without binary noise (`20`, not `20.000000000000004`).
fn round6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}
