//! The checked `environment NAME { … }` file (fsmc-dsl) as the flight loop's
//! plain-data [`fsmc_sim::Environment`]. The two crates are independent (the
//! sim knows no language), so this is the one place that maps one onto the
//! other. The checker refuses everything the flight loop cannot fly (E065,
//! E071, E072), so the mapping cannot fail on a checked environment; the one
//! error left is a combination of command-line options (`--truth` with a
//! perturbing environment).
use fsmc_dsl::{environment as dsl, model::Interval, model::Model};
use fsmc_sim::env::{
    Actuators, Dryden, Feasibility, GaussMarkov, Ground, Gust, Perturbation, SensorGroup, Sensors,
    SurfaceActuator, Timing, Truth, Wind, WindDirection,
};
use fsmc_sim::{Aircraft, Environment};

/// The half-width of a range the checker made symmetric (E071).
fn half_width(i: Interval) -> f64 {
    debug_assert_eq!(
        i.min, -i.max,
        "the checker refuses asymmetric ranges (E071)"
    );
    i.max.abs()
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
    debug_assert!(p.additive.is_empty(), "refused by the checker (E072)");
    let perturbation = Perturbation {
        aero: half_width(p.aero),
        aero_zero: 0.0,
        mass: half_width(p.mass),
        inertia: half_width(p.inertia),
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
    let s = &env.sensors;
    let d = &s.drift;
    let c = &env.controller;
    debug_assert!(
        a.thrust.rate.is_none()
            && [d.velocity, d.attitude, d.rates, d.airspeed, d.alpha_beta]
                .iter()
                .all(Option::is_none)
            && c.delay_samples <= 1,
        "refused by the checker (E072, E065)"
    );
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
        out.feasibility = Some(Feasibility::for_alpha([alpha.min, alpha.max]));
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
