//! The JSBSim plant (docs/jsbsim.md), when the `jsbsim` Python module is
//! importable; under CI (`CI=true`) its absence fails instead of skipping.
use fsmc_runtime::{Command, Controller, Limits, Reference, State};
use fsmc_sim::env::{fly_plant, Draw, Environment, Outcome, Setup};
use fsmc_sim::env::{DivergeReason, Dryden, EnvSample, PlantFactors};
use fsmc_sim::flight_plant::{Plant, Profile, Start, StartError};
use fsmc_sim::jsbsim::{JsbsimError, JsbsimPlant};
use fsmc_sim::scenario::Scenario;
use fsmc_sim::Aircraft;

/// The J3Cub, or `None` (with a note) when JSBSim is not installed here.
fn cub() -> Option<JsbsimPlant> {
    match JsbsimPlant::open("J3Cub") {
        Ok(p) => Some(p),
        Err(e @ (JsbsimError::NotInstalled { .. } | JsbsimError::Python { .. })) => {
            assert!(
                std::env::var("CI").map_or(true, |v| v != "true"),
                "CI must have JSBSim: {e}"
            );
            eprintln!("skipped: {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}

/// Holds one command (JSBSim's trim, here).
struct Hold(Command);
impl Controller for Hold {
    fn step(&mut self, _s: &State, _r: &Reference, _dt: f64) -> Command {
        self.0
    }
    fn reset(&mut self) {}
}

/// JSBSim's trim at 30 m/s, 300 m, heading 30°, held for 3 s: the airspeed,
/// altitude and heading stay, in the project's units and frames; the trim
/// offsets are not left under the command (holding JSBSim's trim in
/// radians flies it).
#[test]
fn trim_held_flies_level() {
    let Some(mut cub) = cub() else { return };
    let info = cub.info().clone();
    assert_eq!(info.aircraft, "J3Cub");
    assert!(info.mass > 300.0 && info.mass < 600.0, "{info:?}");
    assert!(info.travel.elevator.iter().all(|t| *t > 0.05), "{info:?}");
    let heading = 30f64.to_radians();
    let mut sc = Scenario::helix_wide(Aircraft::aerosonde())
        .unwrap()
        .at_airspeed(30.0)
        .unwrap();
    sc.start = Start::Trim {
        airspeed: 30.0,
        position: [10.0, -5.0, -300.0],
        heading,
    };
    sc.duration = 3.0;
    // Learn the trim, then hold it.
    cub.start(&sc.start, [0.0; 3]).unwrap();
    let [de, da, dr, dt] = cub.trimmed();
    let x0 = cub.state();
    assert!((x0[8] - heading).abs() < 1e-9 && (x0[2] + 300.0).abs() < 1e-6);
    assert!((cub.truth().va - 30.0).abs() < 1e-3);
    let mut hold = Hold(Command {
        delta_e: de,
        delta_a: da,
        delta_r: dr,
        delta_t: dt,
        ..Default::default()
    });
    let env = Environment::ideal();
    let draw = Draw::nominal(&sc.aircraft);
    let mut last = [0.0; 12];
    let mut obs = |s: &fsmc_sim::env::EnvSample| last = s.x;
    let setup = Setup {
        scenario: &sc,
        limits: &Limits::thesis(),
        env: &env,
        draw: &draw,
    };
    let t0 = std::time::Instant::now();
    let summary = fly_plant(&mut hold, &mut cub, setup, Some(&mut obs)).unwrap();
    let per_step = t0.elapsed().as_secs_f64() / 3000.0;
    eprintln!("JSBSim step round trip: {:.1} µs", per_step * 1e6);
    assert_eq!(summary.outcome, Outcome::Completed);
    // 3 s at 30 m/s along 30° from (10, −5).
    let run = 90.0;
    let (n, e) = (10.0 + run * heading.cos(), -5.0 + run * heading.sin());
    assert!(
        (last[0] - n).abs() < 1.0 && (last[1] - e).abs() < 1.0,
        "{last:?}"
    );
    assert!((last[2] + 300.0).abs() < 1.0, "{last:?}");
    assert!((cub.truth().va - 30.0).abs() < 0.2, "{}", cub.truth().va);
    assert!((last[8] - heading).abs() < 0.02, "{last:?}");
}

/// The Cub stepped one plant step per round trip: the same plant without
/// [`Plant::ahead`] (the trait's default ignores what is announced).
struct OneByOne<'a>(&'a mut JsbsimPlant);
impl Plant for OneByOne<'_> {
    fn profile(&self) -> Profile {
        self.0.profile()
    }
    fn start(&mut self, start: &Start, wind: [f64; 3]) -> Result<(), StartError> {
        self.0.start(start, wind)
    }
    fn state(&self) -> [f64; 12] {
        self.0.state()
    }
    fn truth(&self) -> State {
        self.0.truth()
    }
    fn ned_velocity(&self) -> [f64; 3] {
        self.0.ned_velocity()
    }
    fn set_gust(&mut self, gust: [f64; 3]) {
        self.0.set_gust(gust)
    }
    fn step(&mut self, position: &Command, force: [f64; 3], dt: f64) {
        self.0.step(position, force, dt)
    }
    fn own_turbulence(&mut self, d: &Dryden, airspeed: f64, seed: u64) -> bool {
        self.0.own_turbulence(d, airspeed, seed)
    }
    fn perturb(&mut self, factors: &PlantFactors) {
        self.0.perturb(factors)
    }
    fn divergence(&self, r: &Reference) -> Option<DivergeReason> {
        self.0.divergence(r)
    }
}

/// Wiggles the surfaces about JSBSim's trim, a new command every call.
struct Wiggle(Command, f64);
impl Controller for Wiggle {
    fn step(&mut self, _s: &State, _r: &Reference, dt: f64) -> Command {
        self.1 += dt;
        let w = (7.0 * self.1).sin();
        Command {
            delta_e: self.0.delta_e + 0.03 * w,
            delta_a: self.0.delta_a - 0.05 * w,
            delta_r: self.0.delta_r + 0.04 * w,
            delta_t: self.0.delta_t + 0.1 * w,
            ..self.0
        }
    }
    fn reset(&mut self) {
        self.1 = 0.0;
    }
}

/// In a world like `realistic` (a 200 Hz controller, lagging rate-limited
/// servos, JSBSim's own turbulence) with a discrete gust in the middle, the
/// steps taken ahead, a round trip per controller period, fly the same
/// flight as one round trip per plant step: every step's state and air
/// data bit for bit.
#[test]
fn steps_ahead_fly_the_same_flight() {
    let Some(mut cub) = cub() else { return };
    let mut env = Environment::ideal();
    env.timing.rate_hz = 200;
    env.actuators = fsmc_sim::env::Actuators::uniform(0.02, 5.0, 0.1);
    env.turbulence = Some(Dryden::LIGHT);
    env.gusts.push(fsmc_sim::env::Gust {
        start: 1.0,
        duration: 0.5,
        amplitude: [0.0, 2.0, 1.0],
    });
    let mut sc = Scenario::helix_wide(Aircraft::aerosonde())
        .unwrap()
        .at_airspeed(30.0)
        .unwrap();
    sc.duration = 2.5;
    cub.start(&sc.start, [0.0; 3]).unwrap();
    let [de, da, dr, dt] = cub.trimmed();
    let trim = Command {
        delta_e: de,
        delta_a: da,
        delta_r: dr,
        delta_t: dt,
        ..Default::default()
    };
    let mut draw = Draw::nominal(&sc.aircraft);
    draw.turbulence_seed = 11;
    let setup = Setup {
        scenario: &sc,
        limits: &Limits::thesis(),
        env: &env,
        draw: &draw,
    };
    let fly = |plant: &mut dyn Plant| {
        let mut steps = Vec::new();
        let mut obs = |s: &EnvSample| steps.push((s.x, s.truth, s.position));
        let summary = fly_plant(&mut Wiggle(trim, 0.0), plant, setup, Some(&mut obs)).unwrap();
        assert_eq!(summary.outcome, Outcome::Completed);
        steps
    };
    let ahead = fly(&mut cub);
    let one_by_one = fly(&mut OneByOne(&mut cub));
    assert_eq!(ahead.len(), 2501);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (k, (a, b)) in ahead.iter().zip(&one_by_one).enumerate() {
        let air = |s: &State| [s.va, s.alpha, s.beta];
        let (ta, tb) = (air(&a.1), air(&b.1));
        assert_eq!(bits(&a.0), bits(&b.0), "state at step {k}");
        assert_eq!(bits(&ta), bits(&tb), "air data at step {k}");
        assert_eq!(a.2, b.2, "actuator positions at step {k}");
    }
    // The servos moved within the controller's periods: the planned
    // positions were not the command repeated.
    assert!(ahead
        .windows(2)
        .any(|w| w[0].2 != w[1].2 && w[0].2.delta_e != w[1].2.delta_e));
}

/// An airspeed the Cub cannot trim at: JSBSim's trim failure, one line.
#[test]
fn trim_failure_is_one_line() {
    let Some(mut cub) = cub() else { return };
    let start = Start::Trim {
        airspeed: 90.0,
        position: [0.0, 0.0, -300.0],
        heading: 0.0,
    };
    match cub.start(&start, [0.0; 3]) {
        Err(StartError::Refused(why)) => {
            assert!(why.contains("trim") && !why.contains('\n'), "{why}");
        }
        other => panic!("{other:?}"),
    }
    // The bridge lives on: a trimmable start works after the failure.
    let ok = Start::Trim {
        airspeed: 30.0,
        position: [0.0, 0.0, -300.0],
        heading: 0.0,
    };
    cub.start(&ok, [0.0; 3]).unwrap();
}

/// An unknown aircraft lists the installed ones that match.
#[test]
fn unknown_aircraft_lists_matches() {
    if cub().is_none() {
        return;
    }
    match JsbsimPlant::open("c17") {
        Err(JsbsimError::UnknownAircraft { name, matches }) => {
            assert_eq!(name, "c17");
            assert!(matches.iter().any(|m| m == "c172p"), "{matches:?}");
        }
        other => panic!("{:?}", other.err()),
    }
}
