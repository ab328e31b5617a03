//! The C backend (docs/c-backend.md) ≡ the interpreter, bit for bit: the C
//! of every shipped, feature and test-only spec is compiled by the system
//! compiler under `-std=c99 -Wall -Wextra -Werror -pedantic
//! -ffp-contract=off` (all specs and the runtime in one invocation, so
//! several controllers link into one program), and a small driver steps
//! it over the equivalence corpus of `codegen_equivalence` (stateful
//! sequences, resets, spoiled inputs that take the hold path). Clang, when
//! installed, builds it too, and on an FMA-capable x86-64 a build with
//! `-mfma -ffp-contract=fast` must give the same bits (the files switch
//! contraction off themselves). The C kernels are compared with the Rust
//! ones on dense grids, random bit patterns and special values, and the f32
//! C is compiled under `-Wdouble-promotion` (by `arm-none-eabi-gcc` for a
//! Cortex-M4F when installed).
//!
//! About 20 s on two cores, nearly all of it C compilation (the 10
//! controllers by up to three compilers, one invocation each, in parallel
//! with the interpreter's side); the steps and kernels take a second.
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use fsmc_codegen::back::c;
use fsmc_codegen::ir::Precision;
use fsmc_runtime::{fuzzy, math, Controller, Reference, State};
use fsmc_tests::repo_root;
use rand::{rngs::StdRng, Rng, SeedableRng};

use crate::codegen_equivalence::{bits, drift, model, random_reference, random_state, spoil};

const WARNINGS: [&str; 6] = [
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-pedantic",
    "-ffp-contract=off",
];

/// Every spec the equivalence test covers, the test-only `survive` and
/// the feature specs.
fn spec_paths() -> Vec<String> {
    let mut v: Vec<String> = crate::codegen_equivalence::specs()
        .into_iter()
        .map(|(s, _)| {
            if s.ends_with(".fsmc") {
                s.to_string()
            } else {
                format!("specs/{s}.fsmc")
            }
        })
        .collect();
    v.push("tests/ui/specs/survive.fsmc".into());
    // One small spec per feature (codegen/tests/features/).
    let features = fsmc_tests::repo_root().join("codegen/tests/features");
    let mut more: Vec<String> = std::fs::read_dir(&features)
        .unwrap()
        .filter_map(|e| {
            let name = e.ok()?.file_name().to_string_lossy().into_owned();
            name.ends_with(".fsmc")
                .then(|| format!("codegen/tests/features/{name}"))
        })
        .collect();
    more.sort();
    // Feature specs the equivalence test covers already are listed once.
    more.retain(|m| !v.contains(m));
    v.extend(more);
    v
}

/// A C compiler that answers `--version`, if any.
fn compiler(name: &str) -> Option<String> {
    Command::new(name)
        .arg("--version")
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|_| name.to_string())
}

/// The C of every spec in `precision`, with the runtime, in `dir`; the
/// controllers' `(type name, function prefix)` and source file names.
fn write_c(dir: &Path, precision: Precision) -> Vec<(c::CNames, String)> {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("fsmc_runtime.h"), c::RUNTIME_H).unwrap();
    std::fs::write(dir.join("fsmc_runtime.c"), c::RUNTIME_C).unwrap();
    spec_paths()
        .iter()
        .map(|rel| {
            let g = fsmc_codegen::generate_c(&repo_root().join(rel), rel, precision).unwrap();
            let f = &g.files;
            std::fs::write(dir.join(&f.header_name), &f.header).unwrap();
            std::fs::write(dir.join(&f.source_name), &f.source).unwrap();
            (c::CNames::new(&g.program), f.source_name.clone())
        })
        .collect()
}

/// The driver: `ctrl` mode reads records `[op u8][index u8][26 f64]` (op
/// 0 resets controller `index`, 1 steps it and writes the command's 15
/// numbers); `kernel` and `fuzzy` modes evaluate the runtime's kernels.
fn driver(names: &[(c::CNames, String)], headers: &[String]) -> String {
    driver_in(names, headers, Precision::F64)
}

/// [`driver`] for controllers of `precision`: in f32 the records' doubles
/// are rounded to float as they enter (C's conversion, round to nearest,
/// as Rust's `as f32`) and the command is widened exactly on the way out.
fn driver_in(names: &[(c::CNames, String)], headers: &[String], precision: Precision) -> String {
    let s = driver_f64(names, headers);
    if precision == Precision::F64 {
        return s;
    }
    format!("#define FSMC_DRIVER_F32 1\n{s}")
        .replace("fsmc_command step(", "fsmc_command_f32 step(")
        .replace(
            "const fsmc_state *x, const fsmc_reference *r, double dt)",
            "const fsmc_state_f32 *x, const fsmc_reference_f32 *r, float dt)",
        )
        .replace("{ fsmc_command z;", "{ fsmc_command_f32 z;")
        .replace("        fsmc_state x = {", "        fsmc_state_f32 x = {")
        .replace(
            "        fsmc_reference r = {",
            "        fsmc_reference_f32 r = {",
        )
        .replace(
            "fsmc_command c = step(head[1], &x, &r, v[25]);",
            "fsmc_command_f32 c = step(head[1], &x, &r, (float)v[25]);",
        )
}

fn driver_f64(names: &[(c::CNames, String)], headers: &[String]) -> String {
    let mut s =
        String::from("#include <stdio.h>\n#include <string.h>\n#include \"fsmc_runtime.h\"\n");
    for h in headers {
        s.push_str(&format!("#include \"{h}\"\n"));
    }
    for (k, (n, _)) in names.iter().enumerate() {
        s.push_str(&format!("static {} c{k};\n", n.type_name));
    }
    s.push_str(
        "static fsmc_command step(int k, const fsmc_state *x, const fsmc_reference *r, double dt)\n{\n    (void)x;\n    (void)r;\n    (void)dt;\n    switch (k) {\n",
    );
    for (k, (n, _)) in names.iter().enumerate() {
        s.push_str(&format!(
            "    case {k}: return {}_step(&c{k}, x, r, dt);\n",
            n.prefix
        ));
    }
    s.push_str("    default: { fsmc_command z; memset(&z, 0, sizeof z); return z; }\n    }\n}\n");
    s.push_str("static void reset(int k)\n{\n    switch (k) {\n");
    for (k, (n, _)) in names.iter().enumerate() {
        s.push_str(&format!("    case {k}: {}_init(&c{k}); break;\n", n.prefix));
    }
    s.push_str("    default: break;\n    }\n}\n");
    s.push_str(DRIVER_MAIN);
    s
}

const DRIVER_MAIN: &str = r#"
#ifdef FSMC_DRIVER_F32
#define R(v) ((float)(v))
#else
#define R(v) (v)
#endif
static double buf[4][1 << 14];
static unsigned read_doubles(double *to) {
    unsigned n = 0;
    if (fread(&n, sizeof n, 1, stdin) != 1 || n > (1u << 14)) return 0;
    if (fread(to, sizeof(double), n, stdin) != n) return 0;
    return n;
}
int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "kernel") == 0) {
        unsigned char id;
        double a[3], out[2];
        while (fread(&id, 1, 1, stdin) == 1 && fread(a, sizeof(double), 3, stdin) == 3) {
            out[1] = 0.0;
            switch (id) {
            case 0: out[0] = fsmc_abs(a[0]); break;
            case 1: out[0] = fsmc_sqrt(a[0]); break;
            case 2: out[0] = fsmc_sin(a[0]); break;
            case 3: out[0] = fsmc_cos(a[0]); break;
            case 4: fsmc_sin_cos(a[0], &out[0], &out[1]); break;
            case 5: out[0] = fsmc_asin(a[0]); break;
            case 6: out[0] = fsmc_atan2(a[0], a[1]); break;
            case 7: out[0] = fsmc_tanh(a[0]); break;
            case 8: out[0] = fsmc_exp(a[0]); break;
            case 9: out[0] = fsmc_sign(a[0]); break;
            case 10: out[0] = fsmc_wrap_pi(a[0]); break;
            case 11: out[0] = fsmc_clamp(a[0], a[1], a[2]); break;
            case 12: out[0] = fsmc_max(a[0], a[1]); break;
            case 13: out[0] = fsmc_min(a[0], a[1]); break;
            default: out[0] = fsmc_is_finite(a[0]) ? 1.0 : 0.0; break;
            }
            fwrite(out, sizeof(double), 2, stdout);
        }
        return 0;
    }
    if (argc > 1 && strcmp(argv[1], "kernel32") == 0) {
        float a, out[3];
        while (fread(&a, sizeof a, 1, stdin) == 1) {
            out[0] = fsmc_sqrt_f32(a);
            out[1] = fsmc_abs_f32(a);
            out[2] = fsmc_is_finite_f32(a) ? 1.0f : 0.0f;
            fwrite(out, sizeof(float), 3, stdout);
        }
        return 0;
    }
    if (argc > 1 && strcmp(argv[1], "fuzzy") == 0) {
        unsigned char kind;
        double lohi[2];
        while (fread(&kind, 1, 1, stdin) == 1) {
            unsigned n[4];
            for (int i = 0; i < 4; i++) n[i] = read_doubles(buf[i]);
            if (fread(lohi, sizeof(double), 2, stdin) != 2) return 1;
            for (unsigned i = 0; i < n[3]; i++) {
                double x = buf[3][i], y;
                const double (*t0)[3] = (const double (*)[3])buf[0];
                const double (*t1)[3] = (const double (*)[3])buf[1];
                switch (kind) {
                case 0: y = fsmc_piecewise_linear(x, buf[0], n[0], buf[1], n[1], buf[2], n[2]); break;
                case 1: y = fsmc_center_of_average(x, t0, n[0] / 3, buf[1], n[1]); break;
                case 2: y = fsmc_closed_form(x, buf[0], n[0]); break;
                default: y = fsmc_centroid(x, t0, n[0] / 3, t1, n[1] / 3, lohi[0], lohi[1]); break;
                }
                fwrite(&y, sizeof y, 1, stdout);
            }
        }
        return 0;
    }
    unsigned char head[2];
    double v[26];
    while (fread(head, 1, 2, stdin) == 2 && fread(v, sizeof(double), 26, stdin) == 26) {
        if (head[0] == 0) {
            reset(head[1]);
            continue;
        }
        fsmc_state x = { R(v[0]), R(v[1]), R(v[2]), R(v[3]), R(v[4]), R(v[5]), R(v[6]), R(v[7]),
                         R(v[8]), R(v[9]), R(v[10]), R(v[11]), R(v[12]), R(v[13]), R(v[14]) };
        fsmc_reference r = { { R(v[15]), R(v[16]), R(v[17]) }, { R(v[18]), R(v[19]), R(v[20]) },
                             { R(v[21]), R(v[22]), R(v[23]) }, R(v[24]) };
        fsmc_command c = step(head[1], &x, &r, v[25]);
        double out[15] = { c.thrust, c.delta_a, c.delta_e, c.delta_r, c.delta_t,
                           c.surfaces[0], c.surfaces[1], c.surfaces[2], c.surfaces[3],
                           c.surfaces[4], c.surfaces[5], c.attitude_reference[0],
                           c.attitude_reference[1], c.attitude_reference[2], c.held ? 1.0 : 0.0 };
        fwrite(out, sizeof(double), 15, stdout);
    }
    return 0;
}
"#;

/// Compiles the driver with every controller and the runtime in one
/// invocation of `cc` with `extra` flags; the executable.
fn build(cc: &str, dir: &Path, sources: &[String], extra: &[&str], exe: &str) -> PathBuf {
    let out = dir.join(exe);
    let o = Command::new(cc)
        .current_dir(dir)
        .args(WARNINGS)
        .args(extra)
        .arg("driver.c")
        .arg("fsmc_runtime.c")
        .args(sources)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{cc} {extra:?} failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// Runs `exe mode` on `input`; its stdout.
fn run(exe: &Path, mode: &str, input: Vec<u8>) -> Vec<u8> {
    let mut child = Command::new(exe)
        .arg(mode)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || stdin.write_all(&input).unwrap());
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    assert!(out.status.success(), "{} {mode} failed", exe.display());
    out.stdout
}

fn doubles(bytes: &[u8]) -> Vec<f64> {
    bytes
        .chunks_exact(8)
        .map(|c| f64::from_ne_bytes(c.try_into().unwrap()))
        .collect()
}

fn push(buf: &mut Vec<u8>, xs: &[f64]) {
    for x in xs {
        buf.extend_from_slice(&x.to_ne_bytes());
    }
}

fn record(buf: &mut Vec<u8>, op: u8, k: u8, x: &State, r: &Reference, dt: f64) {
    buf.extend_from_slice(&[op, k]);
    push(buf, &x.to_array());
    push(buf, &[x.va, x.alpha, x.beta]);
    push(buf, &r.position);
    push(buf, &r.velocity);
    push(buf, &r.acceleration);
    push(buf, &[r.roll, dt]);
}

/// The corpus of `codegen_equivalence` for each controller (fewer steps:
/// 200 sequences of 60), with the interpreter's commands as the expected
/// output.
fn corpus(paths: &[String]) -> (Vec<u8>, Vec<Vec<u64>>, usize) {
    corpus_in(paths, Precision::F64)
}

/// [`corpus`] with the interpreter of `precision` (in f32 the f32
/// interpreter, its inputs rounded and its command widened: `Widened`).
fn corpus_in(paths: &[String], precision: Precision) -> (Vec<u8>, Vec<Vec<u64>>, usize) {
    let (mut input, mut expected, mut held) = (Vec::new(), Vec::new(), 0);
    for (k, rel) in paths.iter().enumerate() {
        let mut interp = fsmc_codegen::AnyPrecision::new(&model(rel), precision).unwrap();
        let mut rng = StdRng::seed_from_u64(0xC0DE ^ k as u64);
        for _ in 0..200 {
            interp.reset();
            let mut x = random_state(&mut rng);
            let mut r = random_reference(&mut rng, &x);
            record(&mut input, 0, k as u8, &x, &r, 0.0);
            for step in 0..60 {
                let mut dt = if rng.gen_bool(0.5) {
                    0.001
                } else {
                    rng.gen_range(1e-4..0.2)
                };
                drift(&mut rng, &mut x, dt);
                if step % 10 == 0 {
                    r = random_reference(&mut rng, &x);
                }
                let (mut xs, mut rs) = (x, r);
                if rng.gen_bool(0.03) {
                    spoil(&mut rng, &mut xs, &mut rs, &mut dt);
                }
                record(&mut input, 1, k as u8, &xs, &rs, dt);
                let a = interp.step(&xs, &rs, dt);
                held += a.held as usize;
                expected.push(bits(&a));
            }
        }
    }
    (input, expected, held)
}

/// The C command's bits in the order of [`bits`].
fn c_bits(v: &[f64]) -> Vec<u64> {
    let mut b: Vec<u64> = v[..5].iter().map(|x| x.to_bits()).collect();
    b.push((v[14] != 0.0) as u64);
    b.extend(v[5..14].iter().map(|x| x.to_bits()));
    b
}

#[test]
fn generated_c_equals_interpreter_bit_for_bit() {
    let Some(cc) = compiler("cc") else {
        eprintln!("note: no C compiler (`cc`) installed: the C backend test is skipped");
        return;
    };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("codegen_c/f64");
    let names = write_c(&dir, Precision::F64);
    let headers: Vec<String> = names.iter().map(|(_, s)| s.replace(".c", ".h")).collect();
    std::fs::write(dir.join("driver.c"), driver(&names, &headers)).unwrap();
    let sources: Vec<String> = names.iter().map(|(_, s)| s.clone()).collect();
    let paths = spec_paths();
    // Builds in parallel with the corpus (the interpreter's side).
    let (exes, (input, expected, held)) = std::thread::scope(|s| {
        let mut builds = vec![s.spawn(|| build(&cc, &dir, &sources, &["-O2"], "gcc-O2"))];
        if let Some(clang) = compiler("clang") {
            let (dir, sources) = (&dir, &sources);
            builds.push(s.spawn(move || build(&clang, dir, sources, &["-O2"], "clang-O2")));
        } else {
            eprintln!("note: clang not installed: the C is checked with `cc` only");
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("fma") {
            builds.push(s.spawn(|| {
                let fast = ["-O3", "-mfma", "-ffp-contract=fast"];
                build(&cc, &dir, &sources, &fast, "gcc-fma")
            }));
        }
        let corpus = corpus(&paths);
        let exes: Vec<PathBuf> = builds.into_iter().map(|b| b.join().unwrap()).collect();
        (exes, corpus)
    });
    assert!(
        held > 100 && held < expected.len() / 10,
        "hold path run {held} times"
    );
    for exe in &exes {
        let out = doubles(&run(exe, "ctrl", input.clone()));
        assert_eq!(out.len(), 15 * expected.len(), "{}", exe.display());
        for (k, (want, got)) in expected.iter().zip(out.chunks_exact(15)).enumerate() {
            let which = &paths[k / 12_000];
            assert_eq!(
                want,
                &c_bits(got),
                "{}: {which}, step {} differs from the interpreter",
                exe.display(),
                k % 12_000
            );
        }
        eprintln!(
            "{}: {} steps of {} controllers identical ({held} held)",
            exe.display(),
            expected.len(),
            paths.len()
        );
    }
}

/// The f32 C of every spec equals the f32 interpreter bit for bit over the
/// same corpus (inputs rounded to float once, as `Widened` rounds them for
/// the interpreter), with gcc and, when installed, clang.
#[test]
fn generated_f32_c_equals_f32_interpreter_bit_for_bit() {
    let Some(cc) = compiler("cc") else {
        eprintln!("note: no C compiler (`cc`) installed: the f32 C backend test is skipped");
        return;
    };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("codegen_c/f32-equal");
    let names = write_c(&dir, Precision::F32);
    let headers: Vec<String> = names.iter().map(|(_, s)| s.replace(".c", ".h")).collect();
    std::fs::write(
        dir.join("driver.c"),
        driver_in(&names, &headers, Precision::F32),
    )
    .unwrap();
    let sources: Vec<String> = names.iter().map(|(_, s)| s.clone()).collect();
    let paths = spec_paths();
    let (exes, (input, expected, held)) = std::thread::scope(|s| {
        let mut builds = vec![s.spawn(|| build(&cc, &dir, &sources, &["-O2"], "gcc-O2-f32"))];
        if let Some(clang) = compiler("clang") {
            let (dir, sources) = (&dir, &sources);
            builds.push(s.spawn(move || build(&clang, dir, sources, &["-O2"], "clang-O2-f32")));
        }
        let corpus = corpus_in(&paths, Precision::F32);
        let exes: Vec<PathBuf> = builds.into_iter().map(|b| b.join().unwrap()).collect();
        (exes, corpus)
    });
    assert!(held > 100, "hold path run {held} times");
    for exe in &exes {
        let out = doubles(&run(exe, "ctrl", input.clone()));
        assert_eq!(out.len(), 15 * expected.len(), "{}", exe.display());
        for (k, (want, got)) in expected.iter().zip(out.chunks_exact(15)).enumerate() {
            assert_eq!(
                want,
                &c_bits(got),
                "{}: {}, step {} differs from the f32 interpreter",
                exe.display(),
                paths[k / 12_000],
                k % 12_000
            );
        }
        eprintln!(
            "{}: {} f32 steps identical ({held} held)",
            exe.display(),
            expected.len()
        );
    }
}

/// Inputs for the one-argument kernels: specials, a dense grid over the
/// flight range, every binade by random bit patterns, the edges of the
/// kernels' branches.
fn arguments(rng: &mut StdRng) -> Vec<f64> {
    let mut v = vec![
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        -0.5,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        f64::MIN_POSITIVE,
        5e-324,
        -5e-324,
        f64::MAX,
        f64::MIN,
        core::f64::consts::PI,
        -core::f64::consts::PI,
        core::f64::consts::FRAC_PI_2,
        core::f64::consts::FRAC_PI_4,
        3.0 * core::f64::consts::FRAC_PI_2,
        2.0 * core::f64::consts::PI,
        f64::from_bits(0x4086_2e42_fefa_39ef), // exp's overflow threshold
        709.79,
        -708.396_418_532_264_1,
        f64::from_bits(0xc087_4910_d52d_3051), // exp's underflow threshold
        -745.14,
        -740.0,
        20.0,
        20.000001,
        1e6,
        -1e6,
        1647099.0,
        1e10,
        1e22,
        1e300,
        2.0f64.powi(1000),
        5.0e15,
        1.0e19,
    ];
    let specials = v.len();
    for k in 0..=20_000 {
        v.push(-12.0 + 24.0 * k as f64 / 20_000.0);
    }
    for k in 0..=4000 {
        v.push(-1.0 + 2.0 * k as f64 / 4000.0);
    }
    // Large angles, for the Payne–Hanek reduction of sin and cos.
    for _ in 0..5_000 {
        v.push(rng.gen_range(1.6e6..1e9) * if rng.gen_bool(0.5) { 1.0 } else { -1.0 });
    }
    for _ in 0..20_000 {
        v.push(f64::from_bits(rng.gen()));
        let m: f64 = rng.gen_range(-1.0..1.0);
        v.push(m * 2f64.powi(rng.gen_range(-60..40)));
    }
    // Around the branch points (± a few ulps).
    let edges: Vec<f64> = v[..specials].to_vec();
    for e in edges.into_iter().filter(|e| e.is_finite()) {
        for d in -3i64..=3 {
            v.push(f64::from_bits(e.to_bits().wrapping_add(d as u64)));
        }
    }
    v
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

#[test]
fn c_kernels_equal_the_rust_kernels() {
    let Some(cc) = compiler("cc") else {
        eprintln!("note: no C compiler (`cc`) installed: the C kernel test is skipped");
        return;
    };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("codegen_c/kernels");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("fsmc_runtime.h"), c::RUNTIME_H).unwrap();
    std::fs::write(dir.join("fsmc_runtime.c"), c::RUNTIME_C).unwrap();
    std::fs::write(dir.join("driver.c"), driver(&[], &[])).unwrap();
    let exe = build(&cc, &dir, &[], &["-O2"], "kernels");
    let mut rng = StdRng::seed_from_u64(0x4b45_524e);
    let args = arguments(&mut rng);
    type Rust = fn(f64, f64, f64) -> (f64, f64);
    let kernels: [(&str, Rust); 15] = [
        ("abs", |a, _, _| (math::abs(a), 0.0)),
        ("sqrt", |a, _, _| (math::sqrt(a), 0.0)),
        ("sin", |a, _, _| (math::sin(a), 0.0)),
        ("cos", |a, _, _| (math::cos(a), 0.0)),
        ("sin_cos", |a, _, _| math::sin_cos(a)),
        ("asin", |a, _, _| (math::asin(a), 0.0)),
        ("atan2", |a, b, _| (math::atan2(a, b), 0.0)),
        ("tanh", |a, _, _| (math::tanh(a), 0.0)),
        ("exp", |a, _, _| (math::exp(a), 0.0)),
        ("sign", |a, _, _| (math::sign(a), 0.0)),
        ("wrap_pi", |a, _, _| (math::wrap_pi(a), 0.0)),
        ("clamp", |a, b, c| (math::clamp(a, b.min(c), b.max(c)), 0.0)),
        ("max", |a, b, _| (math::max(a, b), 0.0)),
        ("min", |a, b, _| (math::min(a, b), 0.0)),
        ("is_finite", |a, _, _| (a.is_finite() as u8 as f64, 0.0)),
    ];
    let mut input = Vec::new();
    let mut cases = Vec::new();
    for (id, (_, f)) in kernels.iter().enumerate() {
        let two = matches!(id, 6 | 11 | 12 | 13);
        for (i, &a) in args.iter().enumerate() {
            // Two-argument kernels: a with a partner drawn from the same set.
            let b = if two {
                args[(i * 7919 + 13) % args.len()]
            } else {
                0.0
            };
            let c = if id == 11 {
                args[(i * 104_729 + 1) % args.len()]
            } else {
                0.0
            };
            let (lo, hi) = (b.min(c), b.max(c));
            let (b, c) = if id == 11 { (lo, hi) } else { (b, c) };
            input.push(id as u8);
            push(&mut input, &[a, b, c]);
            cases.push((id, [a, b, c], f(a, b, c)));
        }
        // atan2 and asin over their whole planes / domains, densely.
        if id == 6 || id == 5 {
            for _ in 0..20_000 {
                let (a, b) = (rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0));
                input.push(id as u8);
                push(&mut input, &[a, b, 0.0]);
                cases.push((id, [a, b, 0.0], f(a, b, 0.0)));
            }
        }
    }
    let out = doubles(&run(&exe, "kernel", input));
    assert_eq!(out.len(), 2 * cases.len());
    for ((id, a, want), got) in cases.iter().zip(out.chunks_exact(2)) {
        assert!(
            same(want.0, got[0]) && same(want.1, got[1]),
            "{}({:e}, {:e}, {:e}): Rust {want:?}, C ({:e}, {:e})",
            kernels[*id].0,
            a[0],
            a[1],
            a[2],
            got[0],
            got[1]
        );
    }
    eprintln!("{} kernel evaluations identical", cases.len());
    fuzzy_kernels_equal(&exe, &mut rng);
    exact_f32_kernels_equal(&exe, &mut rng);
}

/// The f32 kernels whose result IEEE fixes (square root, |x|, finiteness)
/// against Rust's f32 operations: every exponent with its edge
/// significands, and random bit patterns. (The f32 transcendental kernels
/// transliterate `fsmc_runtime::math32`; docs/c-backend.md, "Limits".)
fn exact_f32_kernels_equal(exe: &Path, rng: &mut StdRng) {
    let mut xs: Vec<f32> = Vec::new();
    for e in 0..256u32 {
        for m in [0u32, 1, 2, 0x3f_ffff, 0x40_0000, 0x7f_fffe, 0x7f_ffff] {
            for sign in [0, 1u32 << 31] {
                xs.push(f32::from_bits(sign | e << 23 | m));
            }
        }
    }
    xs.extend((0..1_000_000).map(|_| f32::from_bits(rng.gen())));
    let mut input = Vec::new();
    for x in &xs {
        input.extend_from_slice(&x.to_ne_bytes());
    }
    let out = run(exe, "kernel32", input);
    let got: Vec<f32> = out
        .chunks_exact(4)
        .map(|c| f32::from_ne_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(got.len(), 3 * xs.len());
    for (x, g) in xs.iter().zip(got.chunks_exact(3)) {
        let want = [x.sqrt(), x.abs(), x.is_finite() as u8 as f32];
        for (w, g) in want.iter().zip(g) {
            assert!(
                w.to_bits() == g.to_bits() || (w.is_nan() && g.is_nan()),
                "f32 kernel at {x:e} ({:#x}): Rust {want:?}, C {g:?}",
                x.to_bits()
            );
        }
    }
    eprintln!("{} f32 sqrt/abs/is_finite evaluations identical", xs.len());
}

/// One fuzzy kernel call for the driver: `(kind, a, b, c, lo, hi)`.
type FuzzyCall = (u8, Vec<f64>, Vec<f64>, Vec<f64>, f64, f64);

/// The fuzzy kernels on the tables of every spec that calls one, and on
/// synthetic partitions, over dense and random x.
fn fuzzy_kernels_equal(exe: &Path, rng: &mut StdRng) {
    use fsmc_codegen::ir::{Fuzzy, Op};
    let seven: Vec<[f64; 3]> = (0..7)
        .map(|i| {
            let b = -1.0 + i as f64 / 3.0;
            [b - 1.0 / 3.0, b, b + 1.0 / 3.0]
        })
        .collect();
    let overlapping: Vec<[f64; 3]> = (0..9)
        .map(|i| {
            let b = -1.0 + i as f64 / 4.0;
            [b - 0.6, b, b + 0.45]
        })
        .collect();
    let shoulders = vec![[-1.0, -1.0, 0.0], [-1.0, 0.0, 1.0], [0.0, 1.0, 1.0]];
    let mut calls: Vec<FuzzyCall> = Vec::new();
    let flat = |t: &[[f64; 3]]| t.iter().flatten().copied().collect::<Vec<f64>>();
    for t in [&seven, &overlapping, &shoulders] {
        let peaks: Vec<f64> = t.iter().map(|x| x[1] * 0.8).collect();
        calls.push((1, flat(t), peaks, vec![], 0.0, 0.0));
        calls.push((3, flat(t), flat(&seven), vec![], -1.0, 1.0));
        calls.push((3, flat(t), flat(t), vec![], -1.2, 1.1));
    }
    let knots: Vec<f64> = (0..7).map(|i| -1.0 + i as f64 / 3.0).collect();
    let values: Vec<f64> = knots.iter().map(|k| k * k * k).collect();
    let slopes: Vec<f64> = (0..6)
        .map(|i| (values[i + 1] - values[i]) / (knots[i + 1] - knots[i]))
        .collect();
    calls.push((0, knots, values, slopes, 0.0, 0.0));
    for rel in spec_paths() {
        let p = fsmc_codegen::lower(&model(&rel)).unwrap();
        for inst in &p.insts {
            let Op::Fuzzy(f, _) = inst.op else { continue };
            calls.push(match f {
                Fuzzy::Table {
                    knots,
                    values,
                    slopes,
                } => (
                    0,
                    p.numbers(knots),
                    p.numbers(values),
                    p.numbers(slopes),
                    0.0,
                    0.0,
                ),
                Fuzzy::CenterOfAverage { input, peaks } => (
                    1,
                    flat(&p.triangles(input)),
                    p.numbers(peaks),
                    vec![],
                    0.0,
                    0.0,
                ),
                Fuzzy::ClosedForm { table } => (2, p.numbers(table), vec![], vec![], 0.0, 0.0),
                Fuzzy::Centroid {
                    input,
                    consequents,
                    lo,
                    hi,
                } => (
                    3,
                    flat(&p.triangles(input)),
                    flat(&p.triangles(consequents)),
                    vec![],
                    p.value(lo),
                    p.value(hi),
                ),
            });
        }
    }
    let mut xs: Vec<f64> = (0..=4000).map(|k| -1.2 + 2.4 * k as f64 / 4000.0).collect();
    xs.extend((0..2000).map(|_| rng.gen_range(-1.1..1.1)));
    xs.extend([0.0, -0.0, 1.0, -1.0, f64::NAN, 1.0 / 3.0, -2.0 / 3.0]);
    let mut input = Vec::new();
    let mut want = Vec::new();
    let tri =
        |v: &[f64]| -> Vec<[f64; 3]> { v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect() };
    for (kind, a, b, c, lo, hi) in &calls {
        input.push(*kind);
        for t in [a, b, c, &xs] {
            input.extend_from_slice(&(t.len() as u32).to_ne_bytes());
            push(&mut input, t);
        }
        push(&mut input, &[*lo, *hi]);
        for &x in &xs {
            want.push(match kind {
                0 => fuzzy::piecewise_linear(x, a, b, c),
                1 => fuzzy::center_of_average(x, &tri(a), b),
                2 => fuzzy::closed_form(x, a),
                _ => fuzzy::centroid(x, &tri(a), &tri(b), *lo, *hi),
            });
        }
    }
    let got = doubles(&run(exe, "fuzzy", input));
    assert_eq!(got.len(), want.len());
    for (k, (w, g)) in want.iter().zip(&got).enumerate() {
        let call = &calls[k / xs.len()];
        assert!(
            same(*w, *g),
            "fuzzy kind {} (call {}) at x = {:e}: Rust {w:e}, C {g:e}",
            call.0,
            k / xs.len(),
            xs[k % xs.len()]
        );
    }
    eprintln!(
        "{} fuzzy evaluations ({} calls) identical",
        want.len(),
        calls.len()
    );
}

/// The f32 C of every spec and the runtime compile without a warning under
/// `-Wdouble-promotion` (no double anywhere in an f32 step), with the
/// system compiler and, when installed, `arm-none-eabi-gcc` for a
/// Cortex-M4F (CI installs it); on the host, every f32 and f64 controller
/// links into one program, each steps to a finite command, and the headers
/// compile as C++11.
#[test]
fn f32_c_compiles_without_double_promotion() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("codegen_c/f32");
    let names = write_c(&dir, Precision::F32);
    let mut sources: Vec<String> = names.iter().map(|(_, s)| s.clone()).collect();
    sources.push("fsmc_runtime.c".into());
    let m4 = [
        "-mcpu=cortex-m4",
        "-mfpu=fpv4-sp-d16",
        "-mfloat-abi=hard",
        "-mthumb",
    ];
    let mut compilers: Vec<(String, Vec<&str>)> = Vec::new();
    match compiler("cc") {
        Some(cc) => compilers.push((cc, vec![])),
        None => eprintln!("note: no C compiler (`cc`) installed: f32 C not compiled on the host"),
    }
    match compiler("arm-none-eabi-gcc") {
        Some(arm) => compilers.push((arm, m4.to_vec())),
        None => eprintln!(
            "note: arm-none-eabi-gcc not installed (apt install gcc-arm-none-eabi): \
             the Cortex-M4F build of the f32 C is skipped"
        ),
    }
    std::thread::scope(|s| {
        for (cc, target) in &compilers {
            let (dir, sources, count) = (&dir, &sources, names.len());
            s.spawn(move || {
                let o = Command::new(cc)
                    .current_dir(dir)
                    .args(WARNINGS)
                    .args(["-Wdouble-promotion", "-O2", "-c"])
                    .args(target)
                    .args(sources)
                    .output()
                    .unwrap();
                assert!(
                    o.status.success(),
                    "{cc} -Wdouble-promotion failed:\n{}",
                    String::from_utf8_lossy(&o.stderr)
                );
                eprintln!("{cc}: the f32 C of {count} specs compiles");
            });
        }
    });
    if let Some(cc) = compiler("cc") {
        both_precisions_link(&cc, &dir, &names);
    }
}

/// Every controller in f64 and in f32 in one program: one good step each.
fn both_precisions_link(cc: &str, dir: &Path, f32_names: &[(c::CNames, String)]) {
    let f64_names = write_c(dir, Precision::F64);
    let mut main = String::from("#include <stdio.h>\n");
    let all: Vec<&(c::CNames, String)> = f64_names.iter().chain(f32_names).collect();
    for (_, src) in &all {
        main.push_str(&format!("#include \"{}\"\n", src.replace(".c", ".h")));
    }
    main.push_str("int main(void)\n{\n    int bad = 0;\n");
    for (k, (n, src)) in all.iter().enumerate() {
        let rt = if src.ends_with("_f32.c") { "_f32" } else { "" };
        main.push_str(&format!(
            "    {{\n        {t} c;\n        fsmc_state{rt} x = {{ 0, 0, -30, 20, 0, 1, 0, 0.05f, 0, 0, 0, 0, 20, 0.05f, 0 }};\n        \
             fsmc_reference{rt} r = {{ {{ 1, 0, -30 }}, {{ 20, 0, 0 }}, {{ 0, 0, 0 }}, 0 }};\n        \
             {p}_init(&c);\n        fsmc_command{rt} u = {p}_step(&c, &x, &r, 0.01f);\n        \
             if (u.held || !(u.thrust == u.thrust)) {{ printf(\"{k} {p}\\n\"); bad = 1; }}\n    }}\n",
            t = n.type_name,
            p = n.prefix,
        ));
    }
    main.push_str("    return bad;\n}\n");
    std::fs::write(dir.join("both.c"), main).unwrap();
    let mut sources: Vec<String> = all.iter().map(|(_, s)| s.clone()).collect();
    sources.push("fsmc_runtime.c".into());
    let o = Command::new(cc)
        .current_dir(dir)
        .args(WARNINGS)
        .args(["-O2", "both.c", "-o", "both"])
        .args(&sources)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run = Command::new(dir.join("both")).output().unwrap();
    assert!(
        run.status.success(),
        "a controller held or gave NaN:\n{}",
        String::from_utf8_lossy(&run.stdout)
    );
    eprintln!(
        "{} controllers (f64 and f32) linked into one program",
        all.len()
    );
    // The headers are C++ too (`extern "C"`).
    if let Some(cxx) = compiler("c++") {
        let includes: String = all
            .iter()
            .map(|(_, s)| format!("#include \"{}\"\n", s.replace(".c", ".h")))
            .collect();
        std::fs::write(
            dir.join("headers.cpp"),
            includes + "int main() { return 0; }\n",
        )
        .unwrap();
        let o = Command::new(cxx)
            .current_dir(dir)
            .args([
                "-std=c++11",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-pedantic",
                "-c",
            ])
            .args(["headers.cpp", "-o", "headers.o"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        eprintln!("the headers compile as C++11");
    }
}
