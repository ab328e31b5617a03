//! A JSBSim aircraft as a [`Plant`] (docs/jsbsim.md): the bridge
//! `sim/jsbsim/bridge.py`, shipped inside the binary and written to a cache
//! file ([`crate::python::script`]), runs one aircraft of the installed
//! `jsbsim` package in a Python process; this side drives it over its
//! stdin/stdout in lockstep.
//!
//! - Commands in radians are mapped through the model's own surface travel
//!   (`fcs/*-cmd-norm` ∈ [−1, 1] to `fcs/*-pos-rad`, probed at load, each
//!   side its own), the throttle to every engine's `throttle-cmd-norm`.
//! - JSBSim's trim leaves its result in `fcs/pitch-trim-cmd-norm` (and the
//!   roll and yaw trims); the bridge zeroes them after the trim, so the
//!   controller's command is the whole command.
//! - The state comes back in the project's units and frames: NED position
//!   from the start point on the tangent plane, body velocity over the
//!   ground, Euler angles and body rates relative to the (round, rotating)
//!   Earth; ψ is unwrapped here to stay continuous like the built-in plants'.
//! - When the controller runs slower than the plant, the flight loop
//!   announces the steps up to its next run ([`Plant::ahead`]) and they go
//!   to the bridge in one request, answered by every step's state: the same
//!   JSBSim steps with the same inputs, a round trip per controller period
//!   instead of per plant step (docs/jsbsim.md "Measured").
//! - Every step's state is checked: a non-finite one (JSBSim diverges into
//!   NaN silently) or a dead bridge is a [`DivergeReason::NonFiniteState`].
use std::collections::VecDeque;
use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::process::{Child, ChildStdin, ChildStdout, Command as Process, Stdio};

use fsmc_runtime::{Command, Reference, State};
use nalgebra::Vector3;

use crate::env::{DivergeReason, Dryden, PlantFactors};
use crate::flight_plant::{
    kinematic_divergence, Perturbable, Plant, Profile, Propulsion, Start, StartError, MAX_BODY_RATE,
};
use crate::plant::rotation;
use crate::scenario::{PlantKind, DT};

/// The bridge's source (docs/jsbsim.md describes its protocol).
pub const BRIDGE: &str = include_str!("../jsbsim/bridge.py");

/// Values of a bridge state reply (after its status).
const STATE_LEN: usize = 22;
/// Values of a start request.
const START_LEN: usize = 26;

/// Why a JSBSim aircraft cannot be flown.
#[derive(Clone, Debug, PartialEq)]
pub enum JsbsimError {
    /// The interpreter did not start.
    Python { python: String, error: String },
    /// The interpreter has no `jsbsim` module.
    NotInstalled { python: String },
    /// No installed aircraft has this name; those whose names match.
    UnknownAircraft { name: String, matches: Vec<String> },
    /// The bridge failed (its own words).
    Bridge(String),
}

impl std::fmt::Display for JsbsimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            JsbsimError::Python { python, error } => write!(
                f,
                "cannot run Python '{python}' for JSBSim ({error}); install Python 3 and \
                 `pip install jsbsim`, or point FSMC_PYTHON at a Python that has it"
            ),
            JsbsimError::NotInstalled { python } => write!(
                f,
                "JSBSim is not installed for '{python}': pip install jsbsim"
            ),
            JsbsimError::UnknownAircraft { name, matches } => write!(
                f,
                "no JSBSim aircraft '{name}' is installed; installed ones that match: {}",
                matches.join(", ")
            ),
            JsbsimError::Bridge(e) => write!(f, "JSBSim bridge: {e}"),
        }
    }
}

impl std::error::Error for JsbsimError {}

/// What the bridge reports of a loaded aircraft.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
pub struct JsbsimInfo {
    pub aircraft: String,
    /// Its mass with its fuel, as it flies [kg].
    pub mass: f64,
    pub engines: u32,
    /// Surface travel [rad] at `cmd-norm` −1 and +1 (magnitudes).
    pub travel: Travel,
    /// True when it has a point mass through which its mass can change.
    pub point_mass: bool,
}

/// Surface travel [rad], `[at −1, at +1]` (magnitudes).
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
pub struct Travel {
    pub elevator: [f64; 2],
    pub aileron: [f64; 2],
    pub rudder: [f64; 2],
}

/// JSBSim's Dryden (MIL-F-8785C) set for the coming flight: σ_w [m/s] (its
/// W20 = 10 σ_w) and the severity index for high altitude.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Turbulence {
    sigma_w: f64,
    severity: f64,
    seed: u64,
}

/// A JSBSim aircraft in flight, behind its bridge process.
pub struct JsbsimPlant {
    info: JsbsimInfo,
    child: Child,
    input: BufWriter<ChildStdin>,
    output: BufReader<ChildStdout>,
    /// The last reply: pn pe pd u v w φ θ ψ p q r Va α β vn ve vd δe δa δr δt.
    x: [f64; STATE_LEN],
    /// Whole turns added to JSBSim's ψ ∈ [0, 2π) to keep it continuous.
    turns: f64,
    /// JSBSim's trim: δe, δa, δr [rad], δt, of the last trimmed start.
    trimmed: [f64; 4],
    gust_body: [f64; 3],
    turbulence: Option<Turbulence>,
    mass_change: f64,
    /// Why the bridge stopped answering, if it did.
    failure: Option<String>,
    /// Commands (δe δa δr δt) announced by [`Plant::ahead`], not yet
    /// stepped, oldest first.
    planned: VecDeque<[f64; 4]>,
    /// Replies of the planned steps, taken ahead in one request by the first
    /// of them, oldest first; an error ends them.
    replies: VecDeque<Result<[f64; STATE_LEN], String>>,
}

impl JsbsimPlant {
    /// Starts the bridge on `aircraft` (a directory name of the package's
    /// `aircraft/`, e.g. `J3Cub`) with [`crate::python::interpreter`].
    pub fn open(aircraft: &str) -> Result<JsbsimPlant, JsbsimError> {
        let (mut child, stdin, output, line) = spawn(aircraft, &[])?;
        let info = match hello(&line, aircraft) {
            Ok(info) => info,
            Err(e) => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(e);
            }
        };
        Ok(JsbsimPlant {
            info,
            child,
            input: BufWriter::new(stdin),
            output,
            x: [0.0; STATE_LEN],
            turns: 0.0,
            trimmed: [0.0; 4],
            gust_body: [0.0; 3],
            turbulence: None,
            mass_change: 0.0,
            failure: None,
            planned: VecDeque::new(),
            replies: VecDeque::new(),
        })
    }

    /// The loaded aircraft.
    pub fn info(&self) -> &JsbsimInfo {
        &self.info
    }

    /// JSBSim's trim of the last trimmed start: δe, δa, δr [rad], δt.
    pub fn trimmed(&self) -> [f64; 4] {
        self.trimmed
    }

    /// Why the bridge stopped, if it did during a flight.
    pub fn failure(&self) -> Option<&str> {
        self.failure.as_deref()
    }

    /// Sends `op` with `values`; reads the status and the state (and, for
    /// a start, the trim). Errors: the bridge's message, or a broken pipe.
    fn request(&mut self, op: u8, values: &[f64], extra: usize) -> Result<Vec<f64>, String> {
        let mut frame = Vec::with_capacity(1 + 8 * values.len());
        frame.push(op);
        for v in values {
            frame.extend_from_slice(&v.to_le_bytes());
        }
        self.input.write_all(&frame).map_err(stopped)?;
        self.input.flush().map_err(stopped)?;
        read_reply(&mut self.output, extra)
    }

    /// Steps the planned commands in one `M` request, `steps` JSBSim steps
    /// each: their replies, up to and with the first error.
    fn request_planned(&mut self, steps: f64) -> VecDeque<Result<[f64; STATE_LEN], String>> {
        let mut frame = Vec::with_capacity(17 + 32 * self.planned.len());
        frame.push(b'M');
        let head = [self.planned.len() as f64, steps];
        for v in head.iter().chain(self.planned.iter().flatten()) {
            frame.extend_from_slice(&v.to_le_bytes());
        }
        let sent = self
            .input
            .write_all(&frame)
            .and_then(|()| self.input.flush());
        if let Err(e) = sent {
            return VecDeque::from([Err(stopped(e))]);
        }
        let mut replies = VecDeque::with_capacity(self.planned.len());
        for _ in 0..self.planned.len() {
            let reply = read_reply(&mut self.output, 0).map(|r| {
                let mut x = [0.0; STATE_LEN];
                x.copy_from_slice(&r);
                x
            });
            let failed = reply.is_err();
            replies.push_back(reply);
            if failed {
                break;
            }
        }
        replies
    }

    /// The planned step with command `c` and its reply; an error when the
    /// flight steps other inputs than it announced.
    fn take_planned(&mut self, c: [f64; 4], steps: f64) -> Result<[f64; STATE_LEN], String> {
        if self.replies.is_empty() {
            self.replies = self.request_planned(steps);
        }
        let planned = self.planned.pop_front();
        let reply = self.replies.pop_front();
        if planned != Some(c) || self.gust_body != [0.0; 3] {
            return Err("the flight stepped other inputs than it announced".into());
        }
        reply.unwrap_or_else(|| Err("the bridge answered fewer steps than planned".into()))
    }

    /// Takes a state reply; ψ continued from the last one.
    fn take(&mut self, reply: &[f64]) {
        let psi = reply[8];
        let before = self.x[8];
        let mut x = [0.0; STATE_LEN];
        x.copy_from_slice(&reply[..STATE_LEN]);
        if psi.is_finite() && before.is_finite() {
            let tau = std::f64::consts::TAU;
            self.turns = ((before - psi) / tau).round();
            x[8] = psi + self.turns * tau;
        }
        self.x = x;
    }
}

/// Starts the bridge on `aircraft` with `args` after it; its pipes and its
/// first line (without the newline).
fn spawn(
    aircraft: &str,
    args: &[String],
) -> Result<(Child, ChildStdin, BufReader<ChildStdout>, String), JsbsimError> {
    let python = crate::python::interpreter();
    let shown = python.to_string_lossy().into_owned();
    let script = crate::python::script("fsmc-jsbsim-bridge", BRIDGE)
        .map_err(|e| JsbsimError::Bridge(format!("cannot write the bridge script: {e}")))?;
    let mut child = Process::new(&python)
        .arg(&script)
        .arg(aircraft)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| JsbsimError::Python {
            python: shown.clone(),
            error: e.to_string(),
        })?;
    let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
        return Err(JsbsimError::Bridge("no pipes to the bridge".into()));
    };
    let mut output = BufReader::new(stdout);
    let mut line = String::new();
    match output.read_line(&mut line) {
        Ok(n) if n > 0 => {}
        _ => {
            let _ = child.kill();
            let _ = child.wait();
            return Err(JsbsimError::Python {
                python: shown,
                error: "it exited before the bridge answered".into(),
            });
        }
    }
    if line.trim_end() == "error nojsbsim" {
        let _ = child.wait();
        return Err(JsbsimError::NotInstalled { python: shown });
    }
    Ok((child, stdin, output, line.trim_end().to_string()))
}

/// What the bridge measures of an aircraft for `fsmc plant import`
/// (docs/jsbsim.md "Plant import"), SI units.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
pub struct Imported {
    pub aircraft: String,
    pub airspeed: f64,
    pub altitude: f64,
    pub mass: f64,
    pub gravity: f64,
    /// Jx, Jy, Jz, Jxz [kg m²] (Jxz = ∫xz dm, docs/model.md §1).
    pub inertia: [f64; 4],
    /// S [m²], b, c [m].
    pub geometry: [f64; 3],
    pub rho: f64,
    pub trim: ImportedTrim,
    pub travel: Travel,
    /// Name (`C_L_alpha`), value, fit residual, range fitted over (lo, hi)
    /// and its unit.
    pub coefficients: Vec<(String, f64, f64, f64, f64, String)>,
    pub propeller: ImportedPropeller,
    /// The airspeeds JSBSim trims at (grid 0.5 V .. 2 V) and their α [rad].
    pub envelope: Vec<(f64, f64)>,
}

/// JSBSim's trim at the import's airspeed (surfaces [rad], thrust [N]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
pub struct ImportedTrim {
    pub alpha: f64,
    pub elevator: f64,
    pub aileron: f64,
    pub rudder: f64,
    pub throttle: f64,
    pub thrust: f64,
}

/// The propeller law `T = a δt² − b Va²` fitted to JSBSim's thrust, its
/// RMS residual and the largest thrust measured [N].
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
pub struct ImportedPropeller {
    pub a: f64,
    pub b: f64,
    pub residual: f64,
    pub max_thrust: f64,
    /// (δt, Va [m/s], T [N]) measured.
    pub points: Vec<(f64, f64, f64)>,
}

/// Probes `aircraft` around JSBSim's trim at `airspeed` [m/s], `altitude`
/// [m] (the bridge's `--import` mode).
pub fn import(aircraft: &str, airspeed: f64, altitude: f64) -> Result<Imported, JsbsimError> {
    let args = [
        "--import".to_string(),
        airspeed.to_string(),
        altitude.to_string(),
    ];
    let (mut child, _stdin, _output, line) = spawn(aircraft, &args)?;
    let _ = child.wait();
    match line.strip_prefix("import ") {
        Some(json) => serde_json::from_str(json)
            .map_err(|e| JsbsimError::Bridge(format!("bad import answer: {e}"))),
        None => Err(hello(&line, aircraft)
            .err()
            .unwrap_or_else(|| JsbsimError::Bridge("the bridge did not import".into()))),
    }
}

/// The error of a broken pipe to the bridge.
fn stopped(e: std::io::Error) -> String {
    format!("the bridge stopped answering ({e})")
}

/// Reads a reply: its status and the state (and `extra` values after it),
/// or the bridge's error line.
fn read_reply(output: &mut impl BufRead, extra: usize) -> Result<Vec<f64>, String> {
    let status = read_f64s(output, 1).map_err(stopped)?[0];
    if status == 2.0 {
        let mut line = String::new();
        output.read_line(&mut line).map_err(stopped)?;
        return Err(line.trim_end().to_string());
    }
    read_f64s(output, STATE_LEN + extra).map_err(stopped)
}

/// Reads `n` little-endian f64.
fn read_f64s(r: &mut impl Read, n: usize) -> std::io::Result<Vec<f64>> {
    let mut buf = vec![0u8; 8 * n];
    r.read_exact(&mut buf)?;
    Ok(buf
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
        .collect())
}

/// The bridge's first line: `ready <json>` or `error <what>`.
fn hello(line: &str, aircraft: &str) -> Result<JsbsimInfo, JsbsimError> {
    if let Some(json) = line.strip_prefix("ready ") {
        return serde_json::from_str(json)
            .map_err(|e| JsbsimError::Bridge(format!("bad greeting {json}: {e}")));
    }
    let what = line.strip_prefix("error ").unwrap_or(line);
    if let Some(json) = what.strip_prefix("unknown ") {
        #[derive(serde::Deserialize)]
        struct Matches {
            matches: Vec<String>,
        }
        let m: Matches = serde_json::from_str(json)
            .map_err(|e| JsbsimError::Bridge(format!("bad answer {json}: {e}")))?;
        return Err(JsbsimError::UnknownAircraft {
            name: aircraft.into(),
            matches: m.matches,
        });
    }
    let what = ["load ", "import "]
        .iter()
        .find_map(|p| what.strip_prefix(p))
        .unwrap_or(what);
    Err(JsbsimError::Bridge(what.to_string()))
}

impl Drop for JsbsimPlant {
    fn drop(&mut self) {
        let _ = self.input.write_all(b"Q");
        let _ = self.input.flush();
        let _ = self.child.wait();
    }
}

/// The project's Dryden level as JSBSim's: σ_w, and the high-altitude
/// severity index (3: light, 10⁻², up to the light σ_w; 4: moderate, 10⁻³;
/// 6: severe, 10⁻⁵).
fn turbulence_of(d: &Dryden, seed: u64) -> Turbulence {
    let sigma_w = d.sigma[2];
    let severity = if sigma_w <= Dryden::LIGHT.sigma[2] {
        3.0
    } else if sigma_w <= Dryden::MODERATE.sigma[2] {
        4.0
    } else {
        6.0
    };
    Turbulence {
        sigma_w,
        severity,
        seed,
    }
}

impl Plant for JsbsimPlant {
    /// It stands for the full plant (throttle, air, a ground); of the
    /// perturbation only the mass, through a point mass.
    fn profile(&self) -> Profile {
        Profile {
            kind: PlantKind::Full,
            propulsion: Propulsion::Throttle,
            air: true,
            perturbable: Perturbable {
                aero: false,
                mass: self.info.point_mass,
                inertia: false,
            },
        }
    }

    fn start(&mut self, start: &Start, wind_ned: [f64; 3]) -> Result<(), StartError> {
        let mut f = [0.0; START_LEN];
        match *start {
            Start::Trim {
                airspeed,
                position,
                heading,
            } => {
                f[0] = 1.0;
                f[1] = airspeed;
                f[2..5].copy_from_slice(&position);
                f[5] = heading;
            }
            Start::State(x) => {
                f[2..5].copy_from_slice(&x[..3]);
                f[14..].copy_from_slice(&x);
            }
        }
        f[6..9].copy_from_slice(&wind_ned);
        f[9] = self.mass_change;
        if let Some(t) = self.turbulence.take() {
            f[10] = t.sigma_w;
            f[11] = t.severity;
            f[12] = (t.seed % 2_147_483_647) as f64;
        }
        f[13] = DT;
        self.x = [0.0; STATE_LEN];
        self.turns = 0.0;
        self.gust_body = [0.0; 3];
        self.mass_change = 0.0;
        self.planned.clear();
        self.replies.clear();
        let reply = self.request(b'I', &f, 4).map_err(StartError::Refused)?;
        self.take(&reply);
        self.trimmed.copy_from_slice(&reply[STATE_LEN..]);
        self.failure = None;
        Ok(())
    }

    fn state(&self) -> [f64; 12] {
        let mut x = [0.0; 12];
        x.copy_from_slice(&self.x[..12]);
        x
    }

    fn truth(&self) -> State {
        State::from_array(self.state(), self.x[12], self.x[13], self.x[14])
    }

    fn ned_velocity(&self) -> [f64; 3] {
        [self.x[15], self.x[16], self.x[17]]
    }

    fn set_gust(&mut self, gust_body: [f64; 3]) {
        self.gust_body = gust_body;
    }

    /// The extra NED force cannot be applied (JSBSim's external forces are
    /// declared in the aircraft's files): the CLI refuses a disturbance.
    fn step(&mut self, position: &Command, _force_ned: [f64; 3], dt: f64) {
        if self.failure.is_some() {
            return;
        }
        let c = [
            position.delta_e,
            position.delta_a,
            position.delta_r,
            position.delta_t,
        ];
        let steps = (dt / DT).round().max(1.0);
        let reply = if self.planned.is_empty() {
            let x = &self.x;
            let g = rotation(x[6], x[7], x[8]) * Vector3::from(self.gust_body);
            let f = [c[0], c[1], c[2], c[3], g.x, g.y, g.z, steps];
            self.request(b'S', &f, 0)
        } else {
            self.take_planned(c, steps).map(Vec::from)
        };
        match reply {
            Ok(reply) => self.take(&reply),
            Err(e) => {
                self.failure = Some(e);
                self.x = [f64::NAN; STATE_LEN];
            }
        }
    }

    fn looks_ahead(&self) -> bool {
        true
    }

    /// Plans the steps when there are several and no gust (a gust is turned
    /// to NED with each step's attitude, which only the bridge knows ahead:
    /// those steps go one by one, as before).
    fn ahead(&mut self, inputs: &[(Command, [f64; 3])]) {
        let calm = inputs.iter().all(|(_, g)| *g == [0.0; 3]);
        if self.failure.is_some() || inputs.len() < 2 || !calm || !self.planned.is_empty() {
            return;
        }
        self.planned.extend(
            inputs
                .iter()
                .map(|(p, _)| [p.delta_e, p.delta_a, p.delta_r, p.delta_t]),
        );
    }

    fn divergence(&self, reference: &Reference) -> Option<DivergeReason> {
        if !self.x.iter().all(|v| v.is_finite()) {
            return Some(DivergeReason::NonFiniteState);
        }
        kinematic_divergence(&self.state(), self.position(), reference).or_else(|| {
            self.x[9..12]
                .iter()
                .any(|w| w.abs() > MAX_BODY_RATE)
                .then_some(DivergeReason::BodyRate)
        })
    }

    fn own_turbulence(&mut self, dryden: &Dryden, _airspeed: f64, seed: u64) -> bool {
        self.turbulence = Some(turbulence_of(dryden, seed));
        true
    }

    /// The mass factor through the first point mass (its weight changes by
    /// `(f − 1) m`); aerodynamics and inertia are not changed.
    fn perturb(&mut self, factors: &PlantFactors) {
        if self.info.point_mass {
            self.mass_change = (factors.mass - 1.0) * self.info.mass;
        }
    }
}
