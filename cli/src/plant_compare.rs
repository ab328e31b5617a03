//! `fsmc plant compare jsbsim:AIRCRAFT PLANT.fsmc --airspeed V`: the same
//! surface doublets replayed open loop on JSBSim's aircraft and on the
//! project's plant of a plant file, each from its own trim, and how fast the
//! two part (docs/jsbsim.md "Plant import"): a user sees how good the
//! linear model is.
use std::io::IsTerminal;
use std::path::Path;
use std::process::ExitCode;

use fsmc_runtime::Command;
use fsmc_sim::flight_plant::{Plant, Start};
use fsmc_sim::fmt::num;
use fsmc_sim::jsbsim::JsbsimPlant;
use fsmc_sim::scenario::{PlantKind, DT};
use fsmc_sim::FullPlant;

/// Times the divergence is reported at [s].
pub const REPORT_TIMES: [f64; 3] = [1.0, 5.0, 10.0];

/// The doublet offsets from trim at `t` [s]: δe, δa, δr [rad], each a
/// 1 s + / 1 s − pulse of a tenth of the surface's travel (elevator from
/// 0.5 s, aileron from 3 s, rudder from 6 s).
pub fn doublets(t: f64, travel: [f64; 3]) -> [f64; 3] {
    let pulse = |start: f64| {
        if (start..start + 1.0).contains(&t) {
            1.0
        } else if (start + 1.0..start + 2.0).contains(&t) {
            -1.0
        } else {
            0.0
        }
    };
    [
        0.1 * travel[0] * pulse(0.5),
        0.1 * travel[1] * pulse(3.0),
        0.1 * travel[2] * pulse(6.0),
    ]
}

/// How far the two flights are apart at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parting {
    pub t: f64,
    /// |Δ position| [m], |ΔVa| [m/s], the largest |Δ Euler angle| [rad],
    /// the largest |Δ body rate| [rad/s].
    pub position: f64,
    pub airspeed: f64,
    pub attitude: f64,
    pub rate: f64,
}

/// Flies both for the last of [`REPORT_TIMES`] and measures them at each.
pub fn compare(
    jsbsim: &mut JsbsimPlant,
    aircraft: &fsmc_sim::Aircraft,
    airspeed: f64,
    altitude: f64,
) -> Result<Vec<Parting>, String> {
    let start = Start::Trim {
        airspeed,
        position: [0.0, 0.0, -altitude],
        heading: 0.0,
    };
    jsbsim.start(&start, [0.0; 3]).map_err(|e| e.to_string())?;
    let [je, ja, jr, jt] = jsbsim.trimmed();
    let trim = FullPlant::new(*aircraft)
        .trim(airspeed)
        .map_err(|e| format!("the plant file: {e}"))?;
    let mut plant = PlantKind::Full.plant(aircraft);
    plant.start(&start, [0.0; 3]).map_err(|e| e.to_string())?;
    let t = jsbsim.info().travel;
    let travel = [t.elevator[1], t.aileron[1], t.rudder[1]];
    let mut out = Vec::new();
    let steps = (REPORT_TIMES[2] / DT).round() as usize;
    for k in 0..=steps {
        let time = k as f64 * DT;
        if let Some(&at) = REPORT_TIMES
            .iter()
            .find(|r| ((**r) - time).abs() < DT / 2.0)
        {
            out.push(parting(at, jsbsim, plant.as_ref()));
        }
        if k == steps {
            break;
        }
        let [de, da, dr] = doublets(time, travel);
        let on = |e: f64, a: f64, r: f64, thr: f64| Command {
            delta_e: e + de,
            delta_a: a + da,
            delta_r: r + dr,
            delta_t: thr,
            ..Default::default()
        };
        jsbsim.step(&on(je, ja, jr, jt), [0.0; 3], DT);
        plant.step(&on(trim.delta_e, 0.0, 0.0, trim.delta_t), [0.0; 3], DT);
        if jsbsim.failure().is_some() || !jsbsim.state().iter().all(|v| v.is_finite()) {
            return Err(format!(
                "JSBSim's flight became non-finite at t = {} s",
                num(time)
            ));
        }
    }
    Ok(out)
}

fn parting(t: f64, a: &dyn Plant, b: &dyn Plant) -> Parting {
    let (x, y) = (a.state(), b.state());
    let d = |i: usize| (x[i] - y[i]).abs();
    Parting {
        t,
        position: (0..3).map(|i| d(i) * d(i)).sum::<f64>().sqrt(),
        airspeed: (a.truth().va - b.truth().va).abs(),
        attitude: (6..9).map(d).fold(0.0, f64::max),
        rate: (9..12).map(d).fold(0.0, f64::max),
    }
}

pub fn run(source: &str, plant_file: &Path, airspeed: f64, altitude: f64) -> ExitCode {
    let fail = |code: u8, msg: String| {
        eprintln!("error: {msg}");
        ExitCode::from(code)
    };
    let Some(name) = source.strip_prefix("jsbsim:").filter(|a| !a.is_empty()) else {
        return fail(2, format!("'{source}': the first plant is jsbsim:AIRCRAFT"));
    };
    let loaded = match fsmc_dsl::load_plant_file(plant_file) {
        Ok(l) => l,
        Err(r) => {
            eprint!("{}", r.render(std::io::stderr().is_terminal()));
            return ExitCode::from(if r.is_io() { 2 } else { 1 });
        }
    };
    let aircraft = crate::sim::aircraft_of(&loaded.plant);
    let mut jsbsim = match crate::sim::open_jsbsim(name) {
        Ok(p) => p,
        Err(f) => return f.exit(),
    };
    let rows = match compare(&mut jsbsim, &aircraft, airspeed, altitude) {
        Ok(r) => r,
        Err(e) => return fail(1, e),
    };
    crate::outln!(
        "jsbsim:{name} vs {} from their trims at {} m/s, {} m: the same doublets open loop \
         (a tenth of each surface's travel: elevator 0.5–2.5 s, aileron 3–5 s, rudder 6–8 s)",
        plant_file.display(),
        num(airspeed),
        num(altitude)
    );
    crate::outln!(
        "{:>6}  {:>12}  {:>10}  {:>14}  {:>16}",
        "t [s]",
        "|Δp| [m]",
        "|ΔVa| [m/s]",
        "max |Δ angle| [deg]",
        "max |Δ rate| [deg/s]"
    );
    for r in &rows {
        crate::outln!(
            "{:>6}  {:>12.2}  {:>10.2}  {:>14.2}  {:>16.2}",
            num(r.t),
            r.position,
            r.airspeed,
            r.attitude.to_degrees(),
            r.rate.to_degrees()
        );
    }
    ExitCode::SUCCESS
}
