//! `fsmc plant import jsbsim:AIRCRAFT --airspeed V --altitude H -o FILE`:
//! a plant file in the project's linear form (docs/model.md §1) fitted to a
//! JSBSim aircraft around its trim (docs/jsbsim.md "Plant import"), each
//! coefficient commented with its fit residual and range. A fit whose
//! residual is over its bound is an error, not a file.
//!
//! Exit codes: 0 written, 1 a fit over its bound or no trim, 2 usage, I/O,
//! or no JSBSim.
use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;

use fsmc_sim::fmt::num;
use fsmc_sim::jsbsim::{import, Imported, JsbsimError};

/// Largest RMS residual of an aerodynamic coefficient's line [-]
/// (docs/jsbsim.md "Plant import").
pub const MAX_AERO_RESIDUAL: f64 = 0.05;
/// Largest RMS residual of the propeller law, as a share of the largest
/// thrust measured.
pub const MAX_THRUST_RESIDUAL: f64 = 0.5;

/// The coefficients of the plant file, in its order, by block.
const LONGITUDINAL: [&str; 13] = [
    "C_L_0",
    "C_L_alpha",
    "C_L_q",
    "C_L_delta_e",
    "C_D_0",
    "C_D_alpha",
    "C_D_q",
    "C_D_delta_e",
    "C_D_p",
    "C_m_0",
    "C_m_alpha",
    "C_m_q",
    "C_m_delta_e",
];
const LATERAL: [&str; 18] = [
    "C_Y_0",
    "C_Y_beta",
    "C_Y_p",
    "C_Y_r",
    "C_Y_delta_a",
    "C_Y_delta_r",
    "C_l_0",
    "C_l_beta",
    "C_l_p",
    "C_l_r",
    "C_l_delta_a",
    "C_l_delta_r",
    "C_n_0",
    "C_n_beta",
    "C_n_p",
    "C_n_r",
    "C_n_delta_a",
    "C_n_delta_r",
];

pub fn run(source: &str, airspeed: f64, altitude: f64, out: &Path) -> ExitCode {
    let fail = |code: u8, msg: String| {
        eprintln!("error: {msg}");
        ExitCode::from(code)
    };
    let Some(aircraft) = source.strip_prefix("jsbsim:").filter(|a| !a.is_empty()) else {
        return fail(
            2,
            format!("'{source}': the source is jsbsim:AIRCRAFT, e.g. jsbsim:J3Cub"),
        );
    };
    if !(airspeed.is_finite() && airspeed > 0.0 && altitude.is_finite() && altitude >= 0.0) {
        return fail(
            2,
            "--airspeed must be positive and --altitude at least 0".into(),
        );
    }
    let imported = match import(aircraft, airspeed, altitude) {
        Ok(i) => i,
        Err(e @ JsbsimError::Bridge(_)) => return fail(1, format!("jsbsim:{aircraft}: {e}")),
        Err(e) => return fail(2, format!("jsbsim:{aircraft}: {e}")),
    };
    let text = match plant_file(&imported) {
        Ok(t) => t,
        Err(e) => return fail(1, format!("jsbsim:{aircraft}: {e}")),
    };
    if let Err(e) = std::fs::write(out, text) {
        return fail(2, format!("cannot write {}: {e}", out.display()));
    }
    eprintln!(
        "{} written: jsbsim:{aircraft} fitted around JSBSim's trim at {} m/s, {} m (α {} deg)",
        out.display(),
        num(airspeed),
        num(altitude),
        num(imported.trim.alpha.to_degrees())
    );
    ExitCode::SUCCESS
}

/// A plant name from an aircraft name: lower case letters, digits, `_`.
fn plant_name(aircraft: &str) -> String {
    let mut name: String = aircraft
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    if !name.starts_with(|c: char| c.is_ascii_alphabetic()) {
        name.insert_str(0, "jsbsim_");
    }
    name
}

/// The plant file's text, or why a fit is nonsense.
pub fn plant_file(i: &Imported) -> Result<String, String> {
    let find = |name: &str| i.coefficients.iter().find(|c| c.0 == name);
    for c in &i.coefficients {
        if !(c.1.is_finite() && c.2.is_finite()) || c.2 > MAX_AERO_RESIDUAL {
            return Err(format!(
                "{} = {} fits JSBSim with a residual of {}, over the bound {MAX_AERO_RESIDUAL}: \
                 the linear model does not hold around this trim",
                c.0,
                num(c.1),
                num(c.2)
            ));
        }
    }
    if !find("C_L_alpha").is_some_and(|c| c.1 > 0.0) {
        return Err("the fitted lift slope C_L_alpha is not positive".into());
    }
    let p = &i.propeller;
    if !(p.a > 0.0 && p.b > 0.0) || p.residual > MAX_THRUST_RESIDUAL * p.max_thrust {
        return Err(format!(
            "the propeller law T = a δt² − b Va² fits JSBSim's thrust with a = {}, b = {}, \
             residual {} N: it needs a, b > 0 and a residual under {} of the {} N measured",
            num(p.a),
            num(p.b),
            num(p.residual),
            num(MAX_THRUST_RESIDUAL),
            num(p.max_thrust)
        ));
    }
    let (Some(&(v_min, alpha_slow)), Some(&(v_max, _))) = (i.envelope.first(), i.envelope.last())
    else {
        return Err("JSBSim trims at no airspeed of the envelope's grid".into());
    };
    Ok(format_file(i, v_min, v_max, alpha_slow))
}

/// Writes the file (see [`plant_file`]).
fn format_file(i: &Imported, v_min: f64, v_max: f64, alpha_slow: f64) -> String {
    let mut f = String::new();
    let [jx, jy, jz, jxz] = i.inertia;
    let [s, b, c] = i.geometry;
    let p = &i.propeller;
    // T = ½ ρ S_prop C_prop ((k_motor δt)² − Va²) with C_prop = 1.
    let s_prop = 2.0 * p.b / i.rho;
    let k_motor = (p.a / p.b).sqrt();
    let t = &i.trim;
    let _ = writeln!(
        f,
        "// JSBSim's {} fitted by `fsmc plant import` around JSBSim's trim at {} m/s, {} m\n\
         // (α {} deg, δe {} rad, δt {}, thrust {} N; docs/jsbsim.md \"Plant import\").\n\
         // Each coefficient: a least-squares line through JSBSim's aerodynamic\n\
         // coefficients probed with no time passing (α̇ = 0: the q terms hold no α̇\n\
         // term), commented with its RMS residual and the range fitted over; the\n\
         // constant terms put each line through JSBSim's value at the trim.\n\
         // Surface travel: elevator −{}/+{} rad, aileron ±{} rad, rudder ±{} rad.",
        i.aircraft,
        num(i.airspeed),
        num(i.altitude),
        fix(t.alpha.to_degrees(), 3),
        fix(t.elevator, 5),
        fix(t.throttle, 4),
        fix(t.thrust, 1),
        fix(i.travel.elevator[0], 3),
        fix(i.travel.elevator[1], 3),
        fix(i.travel.aileron[1], 3),
        fix(i.travel.rudder[1], 3),
    );
    let _ = writeln!(f, "plant {} {{", plant_name(&i.aircraft));
    let _ = writeln!(f, "    mass {} kg", fix(i.mass, 3));
    let _ = writeln!(f, "    gravity {} m/s2", fix(i.gravity, 4));
    let _ = writeln!(
        f,
        "    inertia {{ Jx {} kg m2  Jy {} kg m2  Jz {} kg m2  Jxz {} kg m2 }}",
        fix(jx, 3),
        fix(jy, 3),
        fix(jz, 3),
        fix(jxz, 3)
    );
    let _ = writeln!(
        f,
        "    geometry {{ S {} m2  b {} m  c {} m }}",
        fix(s, 4),
        fix(b, 4),
        fix(c, 4)
    );
    let _ = writeln!(
        f,
        "    air {{ rho {} kg/m3 }}  // at {} m",
        fix(i.rho, 5),
        num(i.altitude)
    );
    let _ = writeln!(
        f,
        "    // T = a δt² − b Va², a = {} N, b = {} N s²/m²: b from JSBSim's thrust over Va² at\n\
         \x20   // δt 0.5, 0.75, 1 (3 s settled each), a through the trim; RMS residual {} N over\n\
         \x20   // those 9 points (largest thrust {} N)",
        fix(p.a, 2),
        fix(p.b, 5),
        fix(p.residual, 1),
        fix(p.max_thrust, 1)
    );
    let _ = writeln!(
        f,
        "    propeller {{ S_prop {} m2  C_prop 1  k_motor {} m/s  k_Tp 0  k_Omega 0 }}",
        fix(s_prop, 5),
        fix(k_motor, 3)
    );
    for (block, names) in [
        ("longitudinal", &LONGITUDINAL[..]),
        ("lateral", &LATERAL[..]),
    ] {
        let _ = writeln!(f, "    {block} {{");
        for name in names {
            let line = match i.coefficients.iter().find(|c| c.0 == *name) {
                Some((_, _, res, _, _, unit)) if unit == "symmetric" => format!(
                    "        {name} 0  // symmetric (JSBSim at its trim, surfaces removed: {})",
                    fix(*res, 6)
                ),
                Some((_, v, res, lo, hi, unit)) if lo == hi => {
                    format!(
                        "        {name} {}  // through the trim (residual {})",
                        fix(*v, 6),
                        fix(*res, 6)
                    )
                    .replace(&format!(" (residual {})", fix(0.0, 6)), "")
                        + &if unit == "rad" && *lo != 0.0 {
                            format!(" at α {} deg", fix(lo.to_degrees(), 3))
                        } else {
                            String::new()
                        }
                }
                Some((_, v, res, lo, hi, unit)) => format!(
                    "        {name} {}  // residual {}, over {} .. {} {unit}",
                    fix(*v, 6),
                    fix(*res, 6),
                    fix(*lo, 4),
                    fix(*hi, 4)
                ),
                None => {
                    format!("        {name} 0  // unused by the linear model (docs/model.md §1)")
                }
            };
            let _ = writeln!(f, "{line}");
        }
        let _ = writeln!(f, "    }}");
    }
    // The α envelope: up to 2° beyond what JSBSim's slowest trim needs.
    let alpha_max = (alpha_slow.to_degrees() + 2.0).max(2.0);
    let _ = writeln!(
        f,
        "    // JSBSim trims from {} to {} m/s (grid of V/20); α {} deg at the slowest\n\
         \x20   envelope {{ airspeed {} .. {} m/s  alpha -10 .. {} deg }}",
        num(v_min),
        num(v_max),
        fix(alpha_slow.to_degrees(), 2),
        num(v_min),
        num(v_max),
        fix(alpha_max, 1)
    );
    f.push_str("}\n");
    f
}

/// `v` with `digits` decimals, without trailing zeros ("-0" as "0").
fn fix(v: f64, digits: usize) -> String {
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}
