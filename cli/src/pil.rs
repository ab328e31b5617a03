//! `fsmc pil`: processor-in-the-loop on an emulated Cortex-M4F (docs/pil.md).
//!
//! The spec's generated controller is built for `thumbv7em-none-eabihf` as a
//! bare-metal image (a small no_std crate under the target directory, a
//! C-ABI shim over flat arrays) and stepped on unicorn's Cortex-M4 by
//! `tools/pil/cortex_m4.py`, over pipes, in closed loop with the host plant.
//! Each step the host's interpreter of the same precision steps too: it is
//! bit-identical to the generated code, so every command field must match.
//!
//! Exit codes: 0 bit-identical, 1 invalid spec or a command that differs
//! from the host (or an emulator fault), 2 usage error or a missing tool
//! (one line saying what to install).
use std::{
    io::{BufRead, BufReader, IsTerminal, Read, Write},
    path::{Path, PathBuf},
    process::{Child, ChildStdin, ChildStdout, Command, ExitCode, Stdio},
    time::Instant,
};

use fsmc_codegen::AnyPrecision;
use fsmc_runtime::{Controller, Reference, State};
use fsmc_sim::{
    fmt::num,
    metrics::Metrics,
    scenario::{fly_with_progress, Flight, Progress},
};

use crate::sim::{Failure, DEFAULT_MAX_RMS};
use crate::sim::{FlightOptions, PlantArg, ScenarioArg};

/// The bare-metal target of the image.
pub const TARGET: &str = "thumbv7em-none-eabihf";
/// Core clock the tick share is computed for [Hz] (an STM32F4 at full speed).
pub const CLOCK_HZ: f64 = 168e6;
/// The control tick the share is of [s] (1 kHz, the scenarios' dt).
pub const TICK_S: f64 = 1e-3;

const RUNNER: &str = include_str!("../../tools/pil/cortex_m4.py");
const IMAGE_MAIN: &str = include_str!("../../tools/pil/image/main.rs");
const IMAGE_MANIFEST: &str = include_str!("../../tools/pil/image/Cargo.toml");
const IMAGE_CONFIG: &str = include_str!("../../tools/pil/image/config.toml");
const IMAGE_LINK: &str = include_str!("../../tools/pil/image/link.x");
/// What to run when the emulator's packages are missing.
pub const INSTALL_EMULATOR: &str = "pip install unicorn capstone";
/// What to run when the target's standard library is missing.
pub const INSTALL_TARGET: &str = "rustup target add thumbv7em-none-eabihf";

/// The float type of the generated controller (the IR's).
pub use fsmc_codegen::ir::Precision;

/// Bytes of one value of `precision` on the wire.
fn size(precision: Precision) -> usize {
    match precision {
        Precision::F64 => 8,
        Precision::F32 => 4,
    }
}

#[derive(clap::Args)]
pub struct PilArgs {
    /// Spec to fly.
    pub spec: PathBuf,
    /// Built-in scenario (docs/scenarios.md).
    #[arg(long, value_enum, default_value_t = ScenarioArg::Tnl)]
    pub scenario: ScenarioArg,
    /// Plant (default: the scenario's own).
    #[arg(long, value_name = "PLANT", value_parser = PlantArg::parse)]
    pub plant: Option<PlantArg>,
    /// Float type of the generated controller (docs/precision.md).
    #[arg(long, value_parser = crate::parse_precision, default_value = "f64", value_name = "f32|f64")]
    pub precision: Precision,
    /// Fly in this environment (one draw of it, chosen by --draw and --seed).
    #[arg(long, value_name = "FILE")]
    pub env: Option<PathBuf>,
    /// Draw index of the environment.
    #[arg(long, value_name = "K", requires = "env")]
    pub draw: Option<u64>,
    /// Seed of the environment's draws.
    #[arg(long, default_value_t = 7, requires = "env")]
    pub seed: u64,
    /// Fly only the first SECONDS of the scenario.
    #[arg(long, value_name = "SECONDS")]
    pub duration: Option<f64>,
    /// Print one JSON object instead of the report.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: PilArgs) -> ExitCode {
    match pil(&args) {
        Ok(report) => {
            if args.json {
                crate::outln!("{}", report.json());
            } else {
                crate::out!("{}", report.text());
            }
            if report.bit_identical {
                ExitCode::SUCCESS
            } else {
                eprintln!(
                    "error: {}: {} of {} steps differ from the host (max |Δ| {})",
                    args.spec.display(),
                    report.differing_steps,
                    report.steps,
                    num(report.max_abs_diff)
                );
                ExitCode::from(1)
            }
        }
        Err(f) => f.exit(),
    }
}

/// One PIL flight, measured.
#[derive(Clone, Debug)]
pub struct Report {
    pub spec: PathBuf,
    pub controller: String,
    pub precision: Precision,
    pub scenario: String,
    pub steps: usize,
    /// Largest |PIL − host| over every command field (`held` as 0/1).
    pub max_abs_diff: f64,
    /// Every field of every step equal to the host's bit for bit.
    pub bit_identical: bool,
    pub differing_steps: usize,
    pub instructions: Summary,
    pub cycles: Summary,
    /// `.text` of the image: the step and everything it calls [bytes].
    pub text_bytes: u64,
    /// Most stack one step used (painting) [bytes].
    pub stack_bytes: u32,
    /// RMS e_tr of the flight [m].
    pub rms_e_tr: f64,
    /// Wall time of the emulation per step, counting included [s].
    pub emulation_s_per_step: f64,
    pub image: PathBuf,
}

/// Mean and maximum of a per-step count.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Summary {
    pub mean: f64,
    pub max: u32,
}

impl Summary {
    fn of(values: &[u32]) -> Summary {
        let max = values.iter().copied().max().unwrap_or(0);
        let sum: f64 = values.iter().map(|&v| f64::from(v)).sum();
        Summary {
            mean: sum / values.len().max(1) as f64,
            max,
        }
    }
}

impl Report {
    /// Share of a 1 kHz tick at 168 MHz the worst step takes.
    pub fn tick_share(&self) -> f64 {
        f64::from(self.cycles.max) / (CLOCK_HZ * TICK_S)
    }

    /// The JSON object of `--json` (docs/pil.md: exactly these keys).
    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "max_abs_diff_vs_host": self.max_abs_diff,
            "instructions_per_step": { "mean": self.instructions.mean, "max": self.instructions.max },
            "cycles_per_step": { "mean": self.cycles.mean, "max": self.cycles.max },
            "text_bytes": self.text_bytes,
            "stack_bytes": self.stack_bytes,
            "tick_share": self.tick_share(),
            "rms_e_tr": self.rms_e_tr,
        })
    }

    /// The report `fsmc pil` prints.
    pub fn text(&self) -> String {
        let verdict = if self.bit_identical {
            "bit-identical to the host on every step".to_string()
        } else {
            format!(
                "DIFFERS on {} steps, max |Δ| {}",
                self.differing_steps,
                num(self.max_abs_diff)
            )
        };
        let share = |c: f64| format!("{:.1} %", 100.0 * c / (CLOCK_HZ * TICK_S));
        format!(
            "fsmc pil: {} ({}, {}) on {}, {} steps on an emulated Cortex-M4F\n\
             \x20 commands      {verdict}\n\
             \x20 instructions  mean {:.0}, max {} per step\n\
             \x20 cycles        mean {:.0}, max {} per step (estimated, docs/pil.md timing table)\n\
             \x20 1 kHz tick    mean {}, worst {} at 168 MHz\n\
             \x20 stack         {} bytes (painted)\n\
             \x20 text          {} bytes (.text of the image)\n\
             \x20 RMS e_tr      {} m\n\
             \x20 emulation     {:.2} ms per step (per-block counting)\n\
             \x20 image         {}\n",
            self.spec.display(),
            self.controller,
            self.precision.name(),
            self.scenario,
            self.steps,
            self.instructions.mean,
            self.instructions.max,
            self.cycles.mean,
            self.cycles.max,
            share(self.cycles.mean),
            share(f64::from(self.cycles.max)),
            self.stack_bytes,
            self.text_bytes,
            num(self.rms_e_tr),
            1e3 * self.emulation_s_per_step,
            self.image.display(),
        )
    }
}

/// Runs `fsmc pil` up to its report.
pub fn pil(args: &PilArgs) -> Result<Report, Failure> {
    let generated =
        fsmc_codegen::generate_file_in(&args.spec, &args.spec.to_string_lossy(), args.precision)
            .map_err(|e| match e {
                fsmc_codegen::Error::Spec { rendered, io } => Failure::Spec {
                    rendered: format!("{}\n", rendered.trim_end()),
                    io,
                },
                fsmc_codegen::Error::Lower(e) => Failure::Spec {
                    rendered: format!("error: {}: {e}\n", args.spec.display()),
                    io: false,
                },
                e @ fsmc_codegen::Error::Io { .. } => Failure::Usage(e.to_string()),
            })?;
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(Failure::Usage(format!(
                "--duration {} must be a positive number of seconds",
                num(d)
            )));
        }
    }
    let host = AnyPrecision::new(&generated.model, args.precision)
        .map_err(|e| Failure::Usage(format!("{}: {e}", args.spec.display())))?;
    let dirs = Dirs::new(&args.spec, args.precision)?;
    let runner = dirs.write_runner()?;
    let missing = missing_tools(&runner);
    if !missing.is_empty() {
        return Err(Failure::Usage(format!(
            "fsmc pil cannot run: {}",
            missing.join("; ")
        )));
    }
    let elf = build_image(
        &dirs,
        &generated.code,
        &generated.model.name,
        args.precision,
    )?;
    let (emulator, text_bytes) = Emulator::start(&runner, &elf, args.precision)?;
    let mut pil = Pil::new(host, emulator);
    let (flight, metrics) = fly(args, &generated.model, &mut pil)?;
    if let Some(e) = pil.error.take() {
        return Err(Failure::Data(format!("emulated Cortex-M4F: {e}")));
    }
    pil.emulator.quit();
    let steps = pil.instructions.len();
    Ok(Report {
        spec: args.spec.clone(),
        controller: generated.model.name.clone(),
        precision: args.precision,
        scenario: format!("{} ({:?} plant)", flight.scenario, flight.plant).to_lowercase(),
        steps,
        max_abs_diff: pil.max_abs_diff,
        bit_identical: pil.differing_steps == 0,
        differing_steps: pil.differing_steps,
        instructions: Summary::of(&pil.instructions),
        cycles: Summary::of(&pil.cycles),
        text_bytes,
        stack_bytes: pil.stack_bytes,
        rms_e_tr: metrics.rms,
        emulation_s_per_step: pil.emulation_s / steps.max(1) as f64,
        image: elf,
    })
}

/// Flies the scenario (or one draw of `--env`) with the PIL controller.
fn fly(
    args: &PilArgs,
    model: &fsmc_dsl::model::Model,
    pil: &mut Pil,
) -> Result<(Flight, Metrics), Failure> {
    let mut o = FlightOptions::new(args.scenario.name(), PlantArg::Full);
    o.plant = args.plant.clone();
    o.env = args.env.clone();
    o.draw = args.draw;
    o.seed = args.seed;
    o.max_rms = DEFAULT_MAX_RMS;
    let mut scenario = crate::sim::scenario_of(&o, crate::sim::aircraft_of(&model.plant))?;
    if let Some(d) = args.duration {
        scenario.duration = scenario.duration.min(d);
    }
    pil.reset();
    if o.env.is_some() {
        return crate::sim::fly_in_environment(pil, &scenario, model, &o);
    }
    let started = Instant::now();
    let show = std::io::stderr().is_terminal();
    let mut shown = false;
    let mut progress = |p: &Progress| {
        if show && started.elapsed().as_secs_f64() > 1.0 {
            shown = true;
            eprint!("\r  pil: {:5.1} / {:.1} s ", p.t, p.duration);
        }
    };
    let flight = fly_with_progress(pil, &scenario, &model.limits, Some(&mut progress));
    if shown {
        eprintln!();
    }
    let metrics = Metrics::of(&flight);
    Ok((flight, metrics))
}

/// The cache folders: the runner beside every image, one image crate per
/// spec and precision, under the target directory.
struct Dirs {
    root: PathBuf,
    image: PathBuf,
}

impl Dirs {
    fn new(spec: &Path, precision: Precision) -> Result<Dirs, Failure> {
        let target = std::env::var_os("CARGO_TARGET_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| source_tree().join("target"));
        let root = std::path::absolute(target.join("fsmc-pil"))
            .map_err(|e| Failure::Usage(format!("cannot find the target directory: {e}")))?;
        // Distinct folders for same-named specs in different places.
        let canonical = spec.canonicalize().unwrap_or_else(|_| spec.to_path_buf());
        let mut hasher = std::hash::DefaultHasher::new();
        std::hash::Hash::hash(&canonical, &mut hasher);
        let stem = spec
            .file_stem()
            .map_or_else(|| "spec".into(), |s| s.to_string_lossy().into_owned());
        let key = std::hash::Hasher::finish(&hasher) & 0xffff_ffff;
        let image = root.join(format!("{stem}-{}-{key:08x}", precision.name()));
        Ok(Dirs { root, image })
    }

    fn write_runner(&self) -> Result<PathBuf, Failure> {
        let path = self.root.join("cortex_m4.py");
        write(&path, RUNNER)?;
        Ok(path)
    }
}

/// The fsmc source tree this binary was built from (its runtime is the
/// image's dependency).
fn source_tree() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Writes `path` when its content differs, through a temporary file named
/// after this process: several `fsmc pil` runs (parallel tests, a CI
/// matrix) may write the same runner or image at once, and each renames a
/// whole file into place.
fn write(path: &Path, content: &str) -> Result<(), Failure> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == content) {
        return Ok(());
    }
    let fail = |e: std::io::Error| {
        Failure::Usage(format!(
            "cannot write the PIL image: {}: {e}",
            path.display()
        ))
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(fail)?;
    }
    let name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_string_lossy());
    let tmp = path.with_file_name(format!(".{name}.{}.partial", std::process::id()));
    std::fs::write(&tmp, content)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            fail(e)
        })
}

/// What is missing to build and run the image, each with what to install:
/// the runner's Python and its packages, rustc with the target, cargo.
fn missing_tools(runner: &Path) -> Vec<String> {
    let mut missing = Vec::new();
    match fsmc_sim::python::command()
        .arg(runner)
        .arg("--probe")
        .output()
    {
        Err(e) => missing.push(fsmc_sim::python::not_found(&e)),
        Ok(out) if !out.status.success() => {
            let stderr = String::from_utf8_lossy(&out.stderr);
            missing.push(match stderr.lines().last() {
                Some(line) if out.status.code() == Some(2) => line.to_string(),
                _ => format!(
                    "the PIL runner does not start under {} ({}): {INSTALL_EMULATOR}",
                    fsmc_sim::python::interpreter().to_string_lossy(),
                    stderr.trim()
                ),
            });
        }
        Ok(_) => {}
    }
    match Command::new(rustc()).args(["--print", "sysroot"]).output() {
        Err(e) => missing.push(format!(
            "cannot run rustc ({e}): install Rust (rustup), then {INSTALL_TARGET}"
        )),
        Ok(out) => {
            let sysroot = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
            if !sysroot.join("lib/rustlib").join(TARGET).is_dir() {
                missing.push(format!(
                    "the Rust target {TARGET} is not installed: {INSTALL_TARGET}"
                ));
            }
        }
    }
    if let Err(e) = Command::new(cargo()).arg("--version").output() {
        missing.push(format!(
            "cannot run cargo ({e}): install Rust with cargo (rustup)"
        ));
    }
    missing
}

/// The cargo that builds the image: `$CARGO` (the one running us, under
/// `cargo run`/`cargo test`), else `cargo` on PATH.
fn cargo() -> std::ffi::OsString {
    std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into())
}

/// The rustc whose sysroot must hold the target: `$RUSTC`, else `rustc`.
fn rustc() -> std::ffi::OsString {
    std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into())
}

/// Writes the image crate and builds it with cargo; the ELF's path.
fn build_image(
    dirs: &Dirs,
    code: &str,
    controller: &str,
    precision: Precision,
) -> Result<PathBuf, Failure> {
    let dir = &dirs.image;
    let runtime = std::path::absolute(source_tree().join("runtime"))
        .map_err(|e| Failure::Usage(e.to_string()))?;
    if !runtime.join("Cargo.toml").is_file() {
        return Err(Failure::Usage(format!(
            "fsmc pil builds against the fsmc source tree's runtime, not found at {}",
            runtime.display()
        )));
    }
    let toml_path = |p: &Path| p.to_string_lossy().replace('\\', "/");
    write(
        &dir.join("Cargo.toml"),
        &IMAGE_MANIFEST.replace("{{RUNTIME}}", &toml_path(&runtime)),
    )?;
    write(
        &dir.join(".cargo/config.toml"),
        &IMAGE_CONFIG.replace("{{LINK}}", &toml_path(&dir.join("link.x"))),
    )?;
    write(&dir.join("link.x"), IMAGE_LINK)?;
    write(&dir.join("src/controller.rs"), code)?;
    // The runtime's types of the image's precision (f64 today; the f32
    // route names its own here).
    let types = "use fsmc_runtime::{Reference, State};";
    write(
        &dir.join("src/main.rs"),
        &IMAGE_MAIN
            .replace("{{FLOAT}}", precision.name())
            .replace("{{TYPES}}", types)
            .replace("{{CONTROLLER}}", controller),
    )?;
    // The workspace's lock pins the image's dependencies (libm) to the
    // versions the host was built with.
    let lock = dir.join("Cargo.lock");
    if !lock.exists() {
        if let Ok(text) = std::fs::read_to_string(source_tree().join("Cargo.lock")) {
            write(&lock, &text)?;
        }
    }
    let mut build = Command::new(cargo());
    build
        .args(["build", "--release", "--quiet", "--target", TARGET])
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", dir.join("target"));
    for (key, _) in std::env::vars_os() {
        let key = key.to_string_lossy();
        if key.contains("RUSTFLAGS")
            || key.starts_with("CARGO_BUILD_")
            || key.starts_with("CARGO_PROFILE_")
        {
            build.env_remove(&*key);
        }
    }
    let out = build
        .output()
        .map_err(|e| Failure::Usage(format!("cannot run cargo ({e}): install Rust (rustup)")))?;
    if !out.status.success() {
        return Err(Failure::Data(format!(
            "building the PIL image in {} failed:\n{}",
            dir.display(),
            String::from_utf8_lossy(&out.stderr).trim_end()
        )));
    }
    Ok(dir
        .join("target")
        .join(TARGET)
        .join("release/fsmc-pil-image"))
}

/// One step's answer from the emulator.
struct Stepped {
    command: [f64; 14],
    held: bool,
    instructions: u32,
    cycles: u32,
    stack: u32,
    seconds: f64,
}

/// The runner process: the image on the emulated Cortex-M4F.
struct Emulator {
    child: Child,
    input: ChildStdin,
    output: BufReader<ChildStdout>,
    precision: Precision,
}

impl Emulator {
    /// Starts the runner on `elf`; the emulator and the image's `.text` size.
    fn start(runner: &Path, elf: &Path, precision: Precision) -> Result<(Emulator, u64), Failure> {
        let mut child = fsmc_sim::python::command()
            .arg(runner)
            .arg(elf)
            .arg(format!("--precision={}", precision.name()))
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| Failure::Usage(fsmc_sim::python::not_found(&e)))?;
        let input = child.stdin.take().expect("piped stdin");
        let mut output = BufReader::new(child.stdout.take().expect("piped stdout"));
        let mut line = String::new();
        let header: Option<serde_json::Value> = output
            .read_line(&mut line)
            .ok()
            .and_then(|_| serde_json::from_str(&line).ok());
        let Some(text_bytes) = header.as_ref().and_then(|h| h["text_bytes"].as_u64()) else {
            let _ = child.wait();
            return Err(Failure::Data(format!(
                "the PIL runner did not start on {} (its message is above)",
                elf.display()
            )));
        };
        let emulator = Emulator {
            child,
            input,
            output,
            precision,
        };
        Ok((emulator, text_bytes))
    }

    fn reset(&mut self) -> std::io::Result<()> {
        self.input.write_all(b"R")?;
        self.input.flush()?;
        let mut ack = [0u8; 4];
        self.output.read_exact(&mut ack)
    }

    fn step(&mut self, x: &State, r: &Reference, dt: f64) -> std::io::Result<Stepped> {
        // The shim's order: state (15), reference (10), dt.
        let values = (x.to_array().into_iter())
            .chain([x.va, x.alpha, x.beta])
            .chain(r.position)
            .chain(r.velocity)
            .chain(r.acceleration)
            .chain([r.roll, dt]);
        let mut request = Vec::with_capacity(1 + 26 * 8);
        request.push(b'S');
        for v in values {
            match self.precision {
                Precision::F64 => request.extend_from_slice(&v.to_le_bytes()),
                Precision::F32 => request.extend_from_slice(&(v as f32).to_le_bytes()),
            }
        }
        self.input.write_all(&request)?;
        self.input.flush()?;
        let n = size(self.precision);
        let mut reply = vec![0u8; 14 * n + 24];
        self.output.read_exact(&mut reply)?;
        let mut command = [0.0; 14];
        for (k, c) in command.iter_mut().enumerate() {
            let bytes = &reply[k * n..(k + 1) * n];
            *c = match self.precision {
                Precision::F64 => f64::from_le_bytes(bytes.try_into().expect("8 bytes")),
                Precision::F32 => f64::from(f32::from_le_bytes(bytes.try_into().expect("4 bytes"))),
            };
        }
        let tail = &reply[14 * n..];
        let word =
            |k: usize| u32::from_le_bytes(tail[4 * k..4 * k + 4].try_into().expect("4 bytes"));
        Ok(Stepped {
            command,
            held: word(0) != 0,
            instructions: word(1),
            cycles: word(2),
            stack: word(3),
            seconds: f64::from_le_bytes(tail[16..24].try_into().expect("8 bytes")),
        })
    }

    fn quit(&mut self) {
        let _ = self.input.write_all(b"Q").and_then(|()| self.input.flush());
        let _ = self.child.wait();
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        // The runner ends on end of input; do not leave it behind.
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// The PIL controller: the emulated image flies, the host's interpreter of
/// the same code and precision checks every command.
struct Pil {
    host: AnyPrecision,
    emulator: Emulator,
    error: Option<String>,
    instructions: Vec<u32>,
    cycles: Vec<u32>,
    stack_bytes: u32,
    max_abs_diff: f64,
    differing_steps: usize,
    emulation_s: f64,
}

impl Pil {
    fn new(host: AnyPrecision, emulator: Emulator) -> Pil {
        Pil {
            host,
            emulator,
            error: None,
            instructions: Vec::new(),
            cycles: Vec::new(),
            stack_bytes: 0,
            max_abs_diff: 0.0,
            differing_steps: 0,
            emulation_s: 0.0,
        }
    }

    /// Compares the emulator's command with the host's, field by field.
    fn compare(&mut self, target: &Stepped, host: &fsmc_runtime::Command) {
        if let Some(diff) = difference(&target.command, target.held, host) {
            self.max_abs_diff = self.max_abs_diff.max(diff);
            self.differing_steps += 1;
        }
    }
}

/// `None` when the emulated command (`command`, `held`) equals the host's
/// bit for bit; else the largest |difference| of a field (`held` as 0/1; a
/// NaN on one side is infinitely far; +0 and −0 differ by 0 yet differ).
fn difference(command: &[f64; 14], held: bool, host: &fsmc_runtime::Command) -> Option<f64> {
    let mut differs = held != host.held;
    let mut diff: f64 = if differs { 1.0 } else { 0.0 };
    for (t, h) in command.iter().zip(flat(host)) {
        if t.to_bits() != h.to_bits() {
            differs = true;
            diff = diff.max(if t.is_nan() || h.is_nan() {
                f64::INFINITY
            } else {
                (t - h).abs()
            });
        }
    }
    differs.then_some(diff)
}

/// A command's fields in the shim's order (tools/pil/image/main.rs).
fn flat(c: &fsmc_runtime::Command) -> [f64; 14] {
    let [s0, s1, s2, s3, s4, s5] = c.surfaces;
    let [a0, a1, a2] = c.attitude_reference;
    [
        c.thrust, c.delta_a, c.delta_e, c.delta_r, c.delta_t, s0, s1, s2, s3, s4, s5, a0, a1, a2,
    ]
}

impl Controller for Pil {
    fn step(&mut self, state: &State, reference: &Reference, dt: f64) -> fsmc_runtime::Command {
        let host = self.host.step(state, reference, dt);
        if self.error.is_some() {
            return host;
        }
        match self.emulator.step(state, reference, dt) {
            Ok(target) => {
                self.compare(&target, &host);
                self.instructions.push(target.instructions);
                self.cycles.push(target.cycles);
                self.stack_bytes = self.stack_bytes.max(target.stack);
                self.emulation_s += target.seconds;
                let [thrust, delta_a, delta_e, delta_r, delta_t, s0, s1, s2, s3, s4, s5, a0, a1, a2] =
                    target.command;
                fsmc_runtime::Command {
                    thrust,
                    delta_a,
                    delta_e,
                    delta_r,
                    delta_t,
                    surfaces: [s0, s1, s2, s3, s4, s5],
                    attitude_reference: [a0, a1, a2],
                    held: target.held,
                }
            }
            Err(e) => {
                self.error = Some(format!("the runner stopped ({e}); its message is above"));
                host
            }
        }
    }

    fn reset(&mut self) {
        self.host.reset();
        if self.error.is_none() {
            if let Err(e) = self.emulator.reset() {
                self.error = Some(format!("the runner stopped ({e}); its message is above"));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn command() -> fsmc_runtime::Command {
        fsmc_runtime::Command {
            thrust: 12.0,
            delta_a: -0.1,
            surfaces: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            attitude_reference: [0.1, 0.2, 0.3],
            ..Default::default()
        }
    }

    /// Bit for bit or not: a sign of zero, a NaN, `held` all count.
    #[test]
    fn difference_is_none_only_when_every_bit_agrees() {
        let host = command();
        let same = flat(&host);
        assert_eq!(difference(&same, false, &host), None);
        let mut off = same;
        off[1] += 0.25;
        assert_eq!(difference(&off, false, &host), Some(0.25));
        let mut zero = same;
        zero[2] = -0.0; // the host's δe is +0
        assert_eq!(difference(&zero, false, &host), Some(0.0));
        let mut nan = same;
        nan[13] = f64::NAN;
        assert_eq!(difference(&nan, false, &host), Some(f64::INFINITY));
        assert_eq!(difference(&same, true, &host), Some(1.0));
    }

    #[test]
    fn summary_and_tick_share() {
        let s = Summary::of(&[10, 30, 20]);
        assert_eq!((s.mean, s.max), (20.0, 30));
        assert_eq!(Summary::of(&[]), Summary::default());
        // 168,000 cycles fill a 1 kHz tick at 168 MHz.
        assert_eq!(CLOCK_HZ * TICK_S, 168_000.0);
    }
}
