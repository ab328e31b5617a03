//! The checked `environment NAME { … }` file (fsmc-dsl) as the flight loop's
//! plain-data [`fsmc_sim::Environment`]. The two crates are independent (the
//! sim knows no language), so this is the one place that maps one onto the
//! other — and refuses, with the reason, what the flight loop cannot fly yet.
use fsmc_dsl::{environment as dsl, model::Interval, model::Model};
use fsmc_sim::env::{
    Actuators, Dryden, Feasibility, GaussMarkov, Ground, Gust, Perturbation, SensorGroup, Sensors,
    SurfaceActuator, Timing, Truth, Wind, WindDirection,
};
use fsmc_sim::{Aircraft, Environment};

/// The half-width of a symmetric range `[−h, h]`.
fn symmetric(what: &str, i: Interval) -> Result<f64, String> {
    if i.min == -i.max {
        Ok(i.max.abs())
    } else {
        Err(format!(
            "{what} [{}, {}] is not symmetric about 0; the flight loop draws factors from \
             symmetric ranges ±x only",
            i.min, i.max
        ))
    }
}

fn surface(s: &dsl::SurfaceActuator) -> SurfaceActuator {
    SurfaceActuator {
        tau: s.lag,
        rate_limit: s.rate.unwrap_or(f64::INFINITY),
        position_limit: s.limit.map(|l| [-l, l]),
    }
}

fn group(noise: f64, bias: Interval) -> SensorGroup {
    SensorGroup {
        noise,
        bias: [bias.min, bias.max],
    }
}

/// The flight loop's environment for `env` flown by the spec `model`;
/// `truth` replaces the spec's plant by another aircraft (`--truth`). The
/// infeasible-draw test uses the spec's angle-of-attack envelope and is on
/// whenever the environment is not the ideal world (so `ideal` stays
/// today's flights bit for bit).
pub fn sim_environment(
    env: &dsl::Environment,
    model: &Model,
    truth: Option<Aircraft>,
) -> Result<Environment, String> {
    let p = &env.plant;
    if !p.additive.is_empty() {
        return Err(format!(
            "plant.additive ({}): per-coefficient additive ranges are not supported by the \
             flight loop yet",
            p.additive
                .iter()
                .map(|a| a.coefficient.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let perturbation = Perturbation {
        aero: symmetric("plant.aero", p.aero)?,
        aero_zero: 0.0,
        mass: symmetric("plant.mass", p.mass)?,
        inertia: symmetric("plant.inertia", p.inertia)?,
    };
    let truth = match truth {
        Some(a) if perturbation.is_none() => Truth::Fixed(a),
        Some(_) => {
            return Err(
                "--truth gives a fixed aircraft, but the environment also perturbs the plant; \
                 use one or the other"
                    .into(),
            )
        }
        None if perturbation.is_none() => Truth::Nominal,
        None => Truth::Perturbed(perturbation),
    };
    let a = &env.actuators;
    if a.thrust.rate.is_some() {
        return Err(
            "actuators.thrust.rate: a thrust rate limit is not supported by the flight \
                    loop yet (only its lag)"
                .into(),
        );
    }
    let s = &env.sensors;
    let d = &s.drift;
    if [d.velocity, d.attitude, d.rates, d.airspeed, d.alpha_beta]
        .iter()
        .any(Option::is_some)
    {
        return Err(
            "sensors.drift: the flight loop models Gauss–Markov drift of the position \
                    only"
                .into(),
        );
    }
    let c = &env.controller;
    if c.delay_samples > 1 {
        return Err(format!(
            "controller.delay {} samples: the flight loop delays by at most one sample",
            c.delay_samples
        ));
    }
    let w = &env.wind;
    let direction = match w.direction {
        dsl::WindDirection::Any => WindDirection::Any,
        dsl::WindDirection::Headwind { half_width } => WindDirection::Headwind { half_width },
        dsl::WindDirection::From { azimuth } => WindDirection::From(azimuth),
    };
    let turbulence = match w.turbulence {
        dsl::Turbulence::None => None,
        dsl::Turbulence::Dryden(t) => Some(Dryden {
            length: [t.l_u, t.l_v, t.l_w],
            sigma: [t.sigma_u, t.sigma_v, t.sigma_w],
        }),
    };
    let mut out = Environment {
        truth,
        actuators: Actuators {
            aileron: surface(&a.aileron),
            elevator: surface(&a.elevator),
            rudder: surface(&a.rudder),
            motor_tau: a.thrust.lag,
        },
        sensors: Sensors {
            position: group(s.noise.position, s.bias.position),
            velocity: group(s.noise.velocity, s.bias.velocity),
            attitude: group(s.noise.attitude, s.bias.attitude),
            rates: group(s.noise.rates, s.bias.rates),
            airspeed: group(s.noise.airspeed, s.bias.airspeed),
            air_angles: group(s.noise.alpha_beta, s.bias.alpha_beta),
            position_drift: d.position.map(|g| GaussMarkov {
                sigma: g.sigma,
                tau: g.tau,
            }),
        },
        timing: Timing {
            rate_hz: c.rate_hz.round() as u32,
            delay: c.delay_samples == 1,
        },
        wind: Wind {
            speed: [w.steady.min, w.steady.max],
            direction,
        },
        turbulence,
        gusts: w
            .gusts
            .iter()
            .map(|g| Gust {
                start: g.start,
                duration: g.length,
                amplitude: g.amplitude,
            })
            .collect(),
        ground: env.ground.map(|g| Ground {
            altitude: g.altitude,
            ..Ground::RUNWAY
        }),
        feasibility: None,
        tracking_threshold: env.tracking.max_rms,
    };
    if out != Environment::ideal() || !env.is_ideal() {
        let alpha = model.plant.envelope.alpha;
        out.feasibility = Some(Feasibility {
            alpha: [alpha.min, alpha.max],
            ..Feasibility::aerosonde()
        });
    }
    out.validate().map_err(|e| e.to_string())?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn load(name: &str) -> dsl::Environment {
        let p = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../specs/env")
            .join(name);
        fsmc_dsl::load_environment_file(&p).unwrap().environment
    }

    fn spec() -> Model {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/aerosonde_fsmc.fsmc");
        fsmc_dsl::load_file(&p).unwrap().model
    }

    #[test]
    fn shipped_environments_convert() {
        let m = spec();
        assert_eq!(
            sim_environment(&load("ideal.fsmc"), &m, None).unwrap(),
            Environment::ideal()
        );
        let r = sim_environment(&load("realistic.fsmc"), &m, None).unwrap();
        assert_eq!(
            r.timing,
            Timing {
                rate_hz: 200,
                delay: false
            }
        );
        assert_eq!(r.actuators.elevator.rate_limit, 5.0);
        assert_eq!(r.wind.speed, [0.0, 3.0]);
        assert!(matches!(r.truth, Truth::Perturbed(p) if p.aero == 0.2 && p.mass == 0.1));
        assert!(r.feasibility.is_some() && r.ground.is_some());
        let s = sim_environment(&load("severe.fsmc"), &m, None).unwrap();
        assert_eq!(
            s.timing,
            Timing {
                rate_hz: 100,
                delay: true
            }
        );
        assert_eq!(s.turbulence.unwrap().sigma, Dryden::MODERATE.sigma);
        // The files say what the flight loop's definitions of the worlds say.
        assert_eq!(format!("{r:?}"), format!("{:?}", Environment::realistic()));
        assert_eq!(format!("{s:?}"), format!("{:?}", Environment::severe()));
        // A fixed truth aircraft and a perturbation do not go together.
        assert!(sim_environment(&load("realistic.fsmc"), &m, Some(Aircraft::aerosonde())).is_err());
    }
}
