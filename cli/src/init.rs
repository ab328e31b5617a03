//! `fsmc init --plant PLANT.fsmc -o SPEC.fsmc`: a complete lift-allocation
//! FSMC spec for any plant file, every number derived from the plant by the
//! rules of docs/init.md and commented with the rule that gave it.
//!
//! Exit codes: 0 written, 1 an unusable plant (its diagnostics, or a control
//! power of the wrong sign), 2 usage or I/O error.
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Component, Path, PathBuf};
use std::process::ExitCode;

use fsmc_dsl::model::Plant;
use fsmc_sim::fmt::num;

#[derive(clap::Args)]
pub struct InitArgs {
    /// The plant file the spec is for (e.g. from `fsmc plant import`).
    #[arg(long, value_name = "PLANT.fsmc")]
    pub plant: PathBuf,
    /// The spec to write.
    #[arg(short = 'o', long = "out", value_name = "SPEC.fsmc")]
    pub out: PathBuf,
    /// Design airspeed [m/s], inside the plant's envelope (default: the
    /// scenarios' 20 m/s, clamped into the envelope). Fly the spec with
    /// `--airspeed` at the same speed.
    #[arg(long, value_name = "V")]
    pub airspeed: Option<f64>,
    /// Surface travel `aileron,elevator,rudder` [rad], e.g. the travel
    /// `fsmc plant import` reports (default: thesis Table 4.2, 0.92 each).
    #[arg(long, value_name = "A,E,R")]
    pub travel: Option<String>,
    /// Largest surface rate the servos can move [rad/s] (default 5, the
    /// hobby-grade servos of specs/env/realistic.fsmc).
    #[arg(long, value_name = "RAD/S", default_value_t = 5.0)]
    pub servo_rate: f64,
    /// Switching law of the six surfaces: `fuzzy` (the FSMC), `tanh` (ε =
    /// the fuzzy scale) or `sign` (the classical SMC); every other number is
    /// the same (docs/init.md).
    #[arg(long = "switch", value_enum, default_value_t = Switch::Fuzzy)]
    pub switch: Switch,
}

/// The switching law `fsmc init` writes (docs/init.md "Boundary layer").
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Switch {
    Fuzzy,
    Tanh,
    Sign,
}

/// How the spec's first line starts (`fsmc tune` looks for it).
pub const INIT_MARK: &str = "// Written by `fsmc init`";
/// The header's words for an untuned spec; `fsmc tune` replaces them by
/// [`TUNED`] (docs/init.md "Tuning").
pub const UNTUNED: &str = "untuned: every number from the plant by the rules of\n\
// docs/init.md, commented with its rule.";
/// What a tuned spec's header says instead of [`UNTUNED`].
pub const TUNED: &str = "then tuned by `fsmc tune` (line 1): a number it changed\n\
// says `tuned from` its init value and rule (docs/init.md \"Tuning\").";

/// The scenarios' definition speed (docs/scenarios.md "At another airspeed").
const SCENARIO_AIRSPEED: f64 = 20.0;
/// Thesis Table 4.2: every surface ±0.92 rad.
const THESIS_TRAVEL: f64 = 0.92;

pub fn run(args: InitArgs) -> ExitCode {
    let fail = |code: u8, msg: String| {
        eprintln!("error: {msg}");
        ExitCode::from(code)
    };
    let travel = match args.travel.as_deref().map(parse_travel).transpose() {
        Ok(t) => t.unwrap_or([THESIS_TRAVEL; 3]),
        Err(e) => return fail(2, e),
    };
    if !(args.servo_rate.is_finite() && args.servo_rate > 0.0) {
        return fail(2, "--servo-rate must be a positive number of rad/s".into());
    }
    let plant = match fsmc_dsl::load_plant_file(&args.plant) {
        Ok(loaded) => {
            eprint!(
                "{}",
                loaded.warnings.render(std::io::stderr().is_terminal())
            );
            loaded.plant
        }
        Err(report) => {
            eprint!("{}", report.render(std::io::stderr().is_terminal()));
            return ExitCode::from(if report.is_io() { 2 } else { 1 });
        }
    };
    let inputs = Inputs {
        airspeed: args.airspeed,
        travel,
        servo_rate: args.servo_rate,
    };
    let design = match Design::new(&plant, &inputs) {
        Ok(d) => d,
        Err(InitError::Usage(e)) => return fail(2, format!("{}: {e}", args.plant.display())),
        Err(InitError::Plant(e)) => return fail(1, format!("{}: {e}", args.plant.display())),
    };
    let plant_ref = relative_path(&args.plant, &args.out);
    let text = design.spec_with(
        &plant,
        &plant_ref,
        &args.plant.display().to_string(),
        args.switch,
    );
    let written = crate::write_whole(&args.out, |p| std::fs::write(p, &text));
    if let Err(e) = written {
        return fail(2, format!("cannot write {}: {e}", args.out.display()));
    }
    // The file must pass the checker: anything else is a bug of these rules.
    if let Err(report) = fsmc_dsl::load_file(&args.out) {
        eprint!("{}", report.render(std::io::stderr().is_terminal()));
        return fail(
            1,
            format!(
                "{} does not pass `fsmc check` (a bug of `fsmc init`)",
                args.out.display()
            ),
        );
    }
    eprintln!(
        "{} written for {} at {} m/s: fly it with --airspeed {}",
        args.out.display(),
        plant.name,
        num(design.va),
        num(design.va)
    );
    ExitCode::SUCCESS
}

fn parse_travel(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            format!("--travel '{s}': expected three numbers `aileron,elevator,rudder` [rad]")
        })?;
    match v.as_slice() {
        [a, e, r] if v.iter().all(|x| x.is_finite() && *x > 0.0 && *x < 1.6) => Ok([*a, *e, *r]),
        _ => Err(format!(
            "--travel '{s}': expected three travels `aileron,elevator,rudder` in (0, 1.6) rad"
        )),
    }
}

/// The path of `plant` as the spec at `out` names it (relative to the
/// spec's folder when both are relative or both absolute).
fn relative_path(plant: &Path, out: &Path) -> String {
    let abs = |p: &Path| {
        std::path::absolute(p).map(|a| {
            a.components().fold(PathBuf::new(), |mut acc, c| {
                match c {
                    Component::ParentDir => {
                        acc.pop();
                    }
                    Component::CurDir => {}
                    c => acc.push(c),
                }
                acc
            })
        })
    };
    let (Ok(p), Ok(o)) = (abs(plant), abs(out)) else {
        return plant.display().to_string();
    };
    let dir = o.parent().unwrap_or(Path::new("/"));
    let (pc, dc): (Vec<_>, Vec<_>) = (p.components().collect(), dir.components().collect());
    let common = pc.iter().zip(&dc).take_while(|(a, b)| a == b).count();
    let mut rel = PathBuf::new();
    for _ in common..dc.len() {
        rel.push("..");
    }
    for c in &pc[common..] {
        rel.push(c);
    }
    rel.to_string_lossy().replace('\\', "/")
}

/// What `fsmc init` takes besides the plant.
#[derive(Clone, Debug)]
pub struct Inputs {
    pub airspeed: Option<f64>,
    /// Aileron, elevator, rudder travel [rad].
    pub travel: [f64; 3],
    pub servo_rate: f64,
}

#[derive(Debug)]
pub enum InitError {
    /// A flag outside what the plant allows (exit 2).
    Usage(String),
    /// A plant no spec can be derived for (exit 1).
    Plant(String),
}

/// One number of the spec and the rule that gave it (docs/init.md).
#[derive(Clone, Debug)]
pub struct Rule {
    pub value: f64,
    pub why: String,
}

fn rule(value: f64, why: impl Into<String>) -> Rule {
    Rule {
        value,
        why: why.into(),
    }
}

/// One sliding surface's numbers.
#[derive(Clone, Debug)]
pub struct SurfaceDesign {
    pub name: &'static str,
    pub slope: Rule,
    pub gain: Rule,
    pub scale: Rule,
    pub input_filter: Rule,
    /// Integral `c_i` and its limit, for z and pitch.
    pub integral: Option<(Rule, Rule)>,
}

/// Every number of the spec (docs/init.md).
#[derive(Clone, Debug)]
pub struct Design {
    pub va: f64,
    pub thrust: (Rule, Rule),
    pub travel: [f64; 3],
    pub servo_rate: f64,
    pub surfaces: Vec<SurfaceDesign>,
    pub reference: [Rule; 3],
    pub allocation_filter: Rule,
    pub airspeed_filter: Rule,
    pub alpha_protection: Rule,
    pub alpha_lead: Rule,
    /// The loop rates, for the header: ω_p, λ_p, ω_ref, λ_att [1/s].
    pub ladder: [f64; 4],
}

/// The position loop's slope in units of g/V (docs/init.md "Ladder"):
/// the path error decays in the time the aircraft needs to turn its path
/// by half a radian at 1 g.
pub const POSITION_BANDWIDTH: f64 = 2.0;
/// Separation between a loop and the one it serves (docs/init.md "Ladder").
pub const SEPARATION: f64 = 3.0;
/// Share of the weight the position switching term can push
/// (docs/init.md "Switching gains").
pub const POSITION_AUTHORITY: f64 = 0.3;
/// Share of a surface's travel its switching term can use.
pub const SURFACE_AUTHORITY: f64 = 0.5;

impl Design {
    /// The numbers for `plant`, or why none can be derived.
    pub fn new(plant: &Plant, inputs: &Inputs) -> Result<Design, InitError> {
        let env = plant.envelope.airspeed;
        let va = match inputs.airspeed {
            Some(v) if !(v.is_finite() && v >= env.min && v <= env.max) => {
                return Err(InitError::Usage(format!(
                    "--airspeed {} is outside the plant's airspeed envelope {} .. {} m/s",
                    num(v),
                    num(env.min),
                    num(env.max)
                )))
            }
            Some(v) => v,
            None => SCENARIO_AIRSPEED.clamp(env.min, env.max),
        };
        let powers = control_powers(plant, va)?;
        let (m, g) = (plant.mass, plant.gravity);
        let t_max = plant.thrust(1.0, va);
        if t_max.is_nan() || t_max <= 0.0 {
            return Err(InitError::Plant(format!(
                "full throttle gives no thrust at {} m/s (T = {} N: check S_prop, C_prop, k_motor)",
                num(va),
                num(t_max)
            )));
        }
        let t_min = plant.thrust(0.0, va);
        let wp = POSITION_BANDWIDTH * g / va;
        let lp = SEPARATION * wp;
        let wref = SEPARATION * lp;
        let la = SEPARATION * wref;
        let ladder = [wp, lp, wref, la];
        let mut surfaces = position_surfaces(m, g, ladder);
        surfaces.extend(attitude_surfaces(&powers, inputs.travel, ladder));
        let r = |v: f64, why: &str| rule(v, why);
        Ok(Design {
            va,
            thrust: (
                r(
                    t_min,
                    "propeller drag at zero throttle and V (docs/model.md §3.6)",
                ),
                r(
                    t_max,
                    "propeller law at full throttle and V (docs/model.md §1)",
                ),
            ),
            travel: inputs.travel,
            servo_rate: inputs.servo_rate,
            surfaces,
            reference: [
                r(wref, "ω_ref = 3 λ_p"),
                r(wref, "ω_ref = 3 λ_p"),
                r(wref, "ω_ref = 3 λ_p"),
            ],
            allocation_filter: r(SEPARATION * wref, "3 ω_ref: above the reference filter"),
            airspeed_filter: r(SEPARATION * la, "3 λ_att: above the attitude loop"),
            alpha_protection: r(1.0, "a weight of thrust per radian beyond the envelope"),
            alpha_lead: r(2.0 / wref, "2/ω_ref: the reference filter's lag"),
            ladder,
        })
    }
}

/// gφ2, gθ3, gψ2 at `va`, each checked for the sign the laws need
/// (docs/model.md §3.1).
fn control_powers(plant: &Plant, va: f64) -> Result<[f64; 3], InitError> {
    let d = plant.design_gains(va);
    let checks = [
        (
            d.g_phi2,
            1.0,
            "roll",
            "g_phi2 = ½ρVa²Sb·C_p_delta_a",
            "C_l_delta_a (δa > 0 rolls right)",
        ),
        (
            d.g_theta3,
            -1.0,
            "pitch",
            "g_theta3 = ρVa²cS·C_m_delta_e/(2Jy)",
            "C_m_delta_e (δe > 0 pitches nose down)",
        ),
        (
            d.g_psi2,
            -1.0,
            "yaw",
            "g_psi2 = ½ρVa²Sb·C_r_delta_r",
            "C_n_delta_r (δr > 0 yaws nose left)",
        ),
    ];
    for (value, sign, channel, formula, coef) in checks {
        if !(value.is_finite() && value * sign > 0.0) {
            let want = if sign > 0.0 { "positive" } else { "negative" };
            return Err(InitError::Plant(format!(
                "{channel} control power {formula} is {} at {} m/s; it must be {want}: check {coef}",
                num(value),
                num(va)
            )));
        }
    }
    let slope = plant.trimmed_lift(0.01) - plant.trimmed_lift(0.0);
    if slope.is_nan() || slope <= 0.0 {
        return Err(InitError::Plant(
            "the trimmed lift curve does not rise with α (docs/model.md §3.4): check C_L_alpha, C_m_alpha, C_L_delta_e, C_m_delta_e".into(),
        ));
    }
    Ok([d.g_phi2, d.g_theta3, d.g_psi2])
}

/// x, y, z: slope ω_p, surface rate λ_p, gain a share of the weight.
fn position_surfaces(m: f64, g: f64, [wp, lp, ..]: [f64; 4]) -> Vec<SurfaceDesign> {
    let k = POSITION_AUTHORITY * m * g;
    let scale = k / (m * lp);
    ["x", "y", "z"]
        .into_iter()
        .map(|name| SurfaceDesign {
            name,
            slope: rule(wp, "ω_p = 2 g/V"),
            gain: rule(k, "0.3 m g: out-pushes a 20 % lift error with margin 1.5"),
            scale: rule(scale, "k/(m λ_p): the surface decays at λ_p = 3 ω_p"),
            input_filter: rule(SEPARATION * lp, "3 λ_p"),
            integral: (name == "z").then(|| {
                (
                    rule(wp * wp / 4.0, "c²/4: critically damped"),
                    rule(scale, "the scale: carries the whole switching authority"),
                )
            }),
        })
        .collect()
}

/// roll, pitch, yaw: slope ω_ref, surface rate λ_att, gain a share of the travel.
fn attitude_surfaces(
    powers: &[f64; 3],
    travel: [f64; 3],
    [_, _, wref, la]: [f64; 4],
) -> Vec<SurfaceDesign> {
    ["roll", "pitch", "yaw"]
        .into_iter()
        .zip(powers.iter().zip(travel))
        .map(|(name, (&g, travel))| {
            let w = wref;
            let k = g.signum() * SURFACE_AUTHORITY * travel;
            let scale = g * k / la;
            SurfaceDesign {
                name,
                slope: rule(w, "ω_ref: the loop follows its reference"),
                gain: rule(k, "half the travel, sign of the control power (g·k > 0)"),
                scale: rule(scale, "g k/λ_att: the surface decays at λ_att = 3 ω_ref"),
                input_filter: rule(SEPARATION * la, "3 λ_att: above the surface's rate"),
                integral: (name == "pitch").then(|| {
                    (
                        rule(w * w / 4.0, "c²/4: critically damped"),
                        rule(scale, "the scale: carries the whole switching authority"),
                    )
                }),
            }
        })
        .collect()
}

/// A number as the spec writes it: 4 significant digits.
fn n(v: f64) -> String {
    num(v)
}

impl Design {
    /// The spec's text, with the fuzzy switching law.
    pub fn spec(&self, plant: &Plant, plant_ref: &str, plant_path: &str) -> String {
        self.spec_with(plant, plant_ref, plant_path, Switch::Fuzzy)
    }

    /// The spec's text with the switching law `switch`.
    pub fn spec_with(
        &self,
        plant: &Plant,
        plant_ref: &str,
        plant_path: &str,
        switch: Switch,
    ) -> String {
        let mut s = String::new();
        let [wp, lp, wref, la] = self.ladder;
        let _ = writeln!(
            s,
            "{INIT_MARK} (fsmc {}) for the plant {plant_path} (`{}`)\n\
             // at V = {} m/s, {UNTUNED} Fly it with `--airspeed {}`.\n\
             // Loop ladder (docs/init.md \"Ladder\"): position ω_p = 2 g/V = {} 1/s,\n\
             // its surface λ_p = {} 1/s, attitude reference ω_ref = {} rad/s,\n\
             // attitude surface λ_att = {} 1/s, each 3× the one it serves.",
            env!("CARGO_PKG_VERSION"),
            plant.name,
            n(self.va),
            n(self.va),
            n(wp),
            n(lp),
            n(wref),
            n(la)
        );
        let law = match switch {
            Switch::Fuzzy => "",
            Switch::Tanh => "Switching law tanh(s/ε), ε the fuzzy scale's rule (--switch tanh).\n// ",
            Switch::Sign => "Switching law sign(s), the classical SMC (--switch sign): no\n// boundary layer, so no scale; the integrals never run (docs/init.md).\n// ",
        };
        if !law.is_empty() {
            let _ = writeln!(s, "// {}", law.trim_end_matches("\n// "));
        }
        let _ = writeln!(
            s,
            "controller {} {{\n    plant \"{plant_ref}\"\n",
            controller_name(&plant.name, switch)
        );
        let (t0, t1) = &self.thrust;
        let [a, e, r] = self.travel;
        let _ = writeln!(
            s,
            "    // thrust: {} .. {}; surfaces: the travel given to `fsmc init`.\n    \
             limits {{ thrust {} .. {} N  aileron ±{} rad  elevator ±{} rad  rudder ±{} rad }}\n",
            t0.why,
            t1.why,
            n(t0.value),
            n(t1.value),
            n(a),
            n(e),
            n(r)
        );
        let rate = n(self.servo_rate);
        let _ = writeln!(
            s,
            "    // What the servos can do: the controller never commands faster.\n    \
             rate_limits {{ aileron {rate} rad/s  elevator {rate} rad/s  rudder {rate} rad/s }}\n"
        );
        if switch == Switch::Fuzzy {
            s.push_str(RULE_BASE);
        }
        for sd in &self.surfaces {
            write_surface(&mut s, sd, switch);
        }
        self.write_options(&mut s);
        s.push_str("}\n");
        s
    }

    fn write_options(&self, s: &mut String) {
        let [rr, rp, ry] = &self.reference;
        let _ = writeln!(
            s,
            "    options {{\n        allocation lift\n        \
             // the design model's gθ2 θ stands for gθ2 α: wrong by gθ2 (α − θ) in a\n        \
             // climb; the model's d̂ puts the measured α back (docs/init.md)\n        \
             compensate model(attitude)\n        \
             reference_derivatives filter(omega {} rad/s, pitch {} rad/s, yaw {} rad/s)  // {}\n        \
             allocation_filter {} rad/s  // {}\n        \
             airspeed_filter {} rad/s  // {}\n        \
             flight_path air\n        \
             alpha_protection {}  // {}\n        \
             alpha_protection_lead {} s  // {}\n    }}",
            n(rr.value),
            n(rp.value),
            n(ry.value),
            rr.why,
            n(self.allocation_filter.value),
            self.allocation_filter.why,
            n(self.airspeed_filter.value),
            self.airspeed_filter.why,
            n(self.alpha_protection.value),
            self.alpha_protection.why,
            n(self.alpha_lead.value),
            self.alpha_lead.why,
        );
    }
}

fn write_surface(s: &mut String, sd: &SurfaceDesign, switch: Switch) {
    let unit = if matches!(sd.name, "x" | "y" | "z") {
        ("N", "m/s")
    } else {
        ("rad", "rad/s")
    };
    let _ = writeln!(s, "    surface {} {{", sd.name);
    let _ = writeln!(
        s,
        "        slope {}  // {}",
        n(sd.slope.value),
        sd.slope.why
    );
    let _ = writeln!(
        s,
        "        gain {} {}  // {}",
        n(sd.gain.value),
        unit.0,
        sd.gain.why
    );
    let _ = match switch {
        Switch::Fuzzy => writeln!(
            s,
            "        switch fuzzy(seven, scale {} {})  // {}",
            n(sd.scale.value),
            unit.1,
            sd.scale.why
        ),
        Switch::Tanh => writeln!(
            s,
            "        switch tanh(eps {} {})  // {}",
            n(sd.scale.value),
            unit.1,
            sd.scale.why
        ),
        Switch::Sign => writeln!(s, "        switch sign"),
    };
    let _ = writeln!(
        s,
        "        input_filter {} rad/s  // {}",
        n(sd.input_filter.value),
        sd.input_filter.why
    );
    if let Some((ci, b)) = &sd.integral {
        let _ = writeln!(s, "        integral {}  // {}", n(ci.value), ci.why);
        let _ = writeln!(
            s,
            "        integral_limit {} {}  // {}",
            n(b.value),
            unit.1,
            b.why
        );
    }
    let _ = writeln!(s, "    }}");
}

/// `j3cub` → `J3cubFsmc` (`J3cubSmc`, `J3cubSmcTanh` for the other laws).
fn controller_name(plant: &str, switch: Switch) -> String {
    let mut out = String::new();
    for part in plant.split('_').filter(|p| !p.is_empty()) {
        let mut c = part.chars();
        if let Some(f) = c.next() {
            out.extend(f.to_uppercase());
            out.push_str(c.as_str());
        }
    }
    out.push_str(match switch {
        Switch::Fuzzy => "Fsmc",
        Switch::Tanh => "SmcTanh",
        Switch::Sign => "Smc",
    });
    out
}

const RULE_BASE: &str = "    // Thesis Table 4.1: seven evenly spaced triangles, identity rules.
    rulebase seven {
        input s in -1 .. 1 { NB NM NS ZE PS PM PB }
        output u in -1 .. 1 { NB NM NS ZE PS PM PB }
        rules { NB -> NB  NM -> NM  NS -> NS  ZE -> ZE  PS -> PS  PM -> PM  PB -> PB }
        defuzzify center_of_average
        // W002 says this rule base is exactly sat(s/scale). Known and kept on
        // purpose: it is the thesis's FSMC (README \"Results\").
        allow W002
    }

";
