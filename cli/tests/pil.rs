//! `fsmc pil` end to end (docs/pil.md): a short flight of the shipped lift
//! spec on the emulated Cortex-M4F equals the host bit for bit, its report's
//! keys and figures are sane, and bad input or a missing tool is one clear
//! line. Without the emulator or the target the flight test is skipped
//! locally (it says why) and fails in CI (`CI=true`).
use std::process::{Command, Output};

use crate::common;
use common::stderr;

const SPEC: &str = "specs/aerosonde_fsmc.fsmc";

fn pil(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fsmc"));
    c.arg("pil").args(args).current_dir(common::root());
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

/// True when the machine cannot run PIL and we are not in CI (the test then
/// prints why and passes); in CI a missing tool fails the test.
fn unavailable(out: &Output) -> bool {
    let missing = out.status.code() == Some(2) && stderr(out).contains("fsmc pil cannot run");
    if missing && std::env::var("CI").as_deref() != Ok("true") {
        eprintln!("skipped (not in CI): {}", stderr(out).trim());
        return true;
    }
    false
}

#[test]
fn pil_flight_is_bit_identical_to_the_host_and_measured() {
    let Some(f64_run) = flight("f64") else { return };
    let Some(f32_run) = flight("f32") else { return };
    // The f32 step in the bounds (deterministic counts, not time):
    // its stack within 1 KiB, and the f64 step (soft-float) at least 8×
    // its estimated cycles at the worst step.
    let cycles_max = |v: &serde_json::Value| v["cycles_per_step"]["max"].as_f64().unwrap();
    assert!(
        f32_run["stack_bytes"].as_u64().unwrap() <= 1024,
        "{f32_run}"
    );
    assert!(
        cycles_max(&f64_run) >= 8.0 * cycles_max(&f32_run),
        "f64 {f64_run}\nf32 {f32_run}"
    );
}

/// 0.3 s of the take-off in `precision` (301 steps, a few seconds of
/// emulation), its JSON checked for keys and sanity; `None` when the tools
/// are missing outside CI.
fn flight(precision: &str) -> Option<serde_json::Value> {
    let out = pil(
        &[
            SPEC,
            "--scenario",
            "tnl",
            "--duration",
            "0.3",
            "--precision",
            precision,
            "--json",
        ],
        &[],
    );
    if unavailable(&out) {
        return None;
    }
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "cycles_per_step",
            "instructions_per_step",
            "max_abs_diff_vs_host",
            "rms_e_tr",
            "stack_bytes",
            "text_bytes",
            "tick_share"
        ]
    );
    assert_eq!(v["max_abs_diff_vs_host"].as_f64(), Some(0.0));
    let get = |k: &str, f: &str| v[k][f].as_f64().unwrap();
    let (i_mean, i_max) = (
        get("instructions_per_step", "mean"),
        get("instructions_per_step", "max"),
    );
    let (c_mean, c_max) = (
        get("cycles_per_step", "mean"),
        get("cycles_per_step", "max"),
    );
    assert!(
        i_mean > 100.0 && i_mean <= i_max,
        "instructions {i_mean} / {i_max}"
    );
    assert!(
        c_mean >= i_mean && c_max >= i_max,
        "cycles {c_mean} / {c_max}"
    );
    let stack = v["stack_bytes"].as_u64().unwrap();
    assert!(stack > 0 && stack < 16 * 1024, "stack {stack}");
    assert!(v["text_bytes"].as_u64().unwrap() > 1000);
    let share = v["tick_share"].as_f64().unwrap();
    assert!(
        (share - c_max / 168_000.0).abs() < 1e-12,
        "tick share {share}"
    );
    let rms = v["rms_e_tr"].as_f64().unwrap();
    assert!((0.0..2.0).contains(&rms), "rms {rms}");
    Some(v)
}

#[test]
fn pil_of_an_invalid_spec_prints_its_diagnostics_and_exits_1() {
    let dir = std::env::temp_dir().join(format!("fsmc-pil-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("bad.fsmc");
    std::fs::write(&spec, "controller X {\n  bogus\n}\n").unwrap();
    let out = pil(&[spec.to_str().unwrap()], &[]);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("bad.fsmc:3:1"), "{}", stderr(&out));
}

#[test]
fn pil_without_its_tools_says_what_to_install_and_exits_2() {
    let dir = std::env::temp_dir().join(format!("fsmc-pil-tools-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A Python without site-packages (no unicorn), and a rustc whose
    // sysroot has no thumbv7em target.
    let script = |name: &str, body: &str| {
        let path = dir.join(name);
        std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
        }
        path.to_string_lossy().into_owned()
    };
    let no_site = script("python-no-site", "exec python3 -S \"$@\"");
    let no_target = script("rustc-no-target", "echo /nonexistent-sysroot");
    let cases = [
        (vec![("FSMC_PYTHON", "/nonexistent/python3")], "FSMC_PYTHON"),
        (
            vec![("FSMC_PYTHON", no_site.as_str())],
            "pip install unicorn capstone",
        ),
        (
            vec![("RUSTC", no_target.as_str())],
            "rustup target add thumbv7em-none-eabihf",
        ),
        (
            vec![("CARGO", "/nonexistent/cargo")],
            "install Rust with cargo",
        ),
    ];
    for (env, hint) in cases {
        let out = pil(&[SPEC, "--duration", "0.01"], &env);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{env:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{env:?}: {err}");
        assert!(err.contains(hint), "{env:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
