//! `fsmc sim` / `fsmc compare` end to end: exit codes, JSON, outputs, user
//! trajectories and bad input.
use std::process::Output;

use crate::common;
use common::fsmc;

fn json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "not JSON ({e}): {}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

#[test]
fn sim_json_has_the_documented_keys() {
    let out = fsmc(&[
        "sim",
        "specs/aerosonde_fsmc.fsmc",
        "--scenario",
        "step",
        "--plant",
        "full",
        "--disturbance",
        "--json",
    ]);
    // The shipped FSMC does not settle the 14 m step within its 30 s (README,
    // "Other cases"): not tracked, exit 1, and the JSON all the same.
    assert_eq!(out.status.code(), Some(1));
    let v = json(&out);
    for key in [
        "spec",
        "controller",
        "scenario",
        "plant",
        "duration_s",
        "flown_s",
        "samples",
        "completed",
        "ok",
        "verdict",
        "mste_m2",
        "rms_m",
        "max_e_tr_m",
        "tip_of_first_percent",
        "settling_time_s",
        "steady_state_error_m",
        "limit_violations",
        "non_finite",
        "held_steps",
        "actuators",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    for a in ["thrust", "aileron", "elevator", "rudder"] {
        for k in [
            "chattering_index",
            "sign_changes_per_s",
            "saturation_fraction",
            "rms",
            "peak_abs",
            "limit_abs",
        ] {
            assert!(v["actuators"][a][k].is_number(), "{a}.{k}");
        }
    }
    assert_eq!(v["plant"], "full");
    // Never settled: `null`, and the flight is not ok.
    assert_eq!(v["settling_time_s"], "not settled");
    assert_eq!(v["ok"], false);
}

#[test]
fn compare_reports_tip_of_the_first_over_each() {
    let out = fsmc(&[
        "compare",
        "specs/aerosonde_fsmc.fsmc",
        "specs/aerosonde_smc.fsmc",
        "--scenario",
        "helix-wide",
        "--json",
    ]);
    // The sign-SMC with the shipped numbers leaves the path (README): a
    // result of the comparison, noted on stderr; exit 0.
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stderr).contains("note: specs/aerosonde_smc.fsmc"));
    let v = json(&out);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[0]["tip_of_first_percent"], 0.0);
    let (m0, m1) = (
        runs[0]["mste_m2"].as_f64().unwrap(),
        runs[1]["mste_m2"].as_f64().unwrap(),
    );
    let tip = runs[1]["tip_of_first_percent"].as_f64().unwrap();
    assert!((tip - (m1 - m0) / m1 * 100.0).abs() < 1e-9);
}

#[test]
fn user_trajectory_flies_and_writes_trace_and_plots() {
    let dir = std::env::temp_dir().join(format!("fsmc-sim-test-{}", std::process::id()));
    let out = fsmc(&[
        "sim",
        "specs/aerosonde_fsmc.fsmc",
        "--trajectory",
        "cli/tests/data/s_turn.csv",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out);
    assert!(v["ok"].as_bool().unwrap());
    assert!(v["rms_m"].as_f64().unwrap() < 1.0, "{}", v["rms_m"]);
    for f in [
        "trace.csv",
        "metrics.json",
        "path.png",
        "path.svg",
        "position.png",
        "position.svg",
        "attitude.png",
        "attitude.svg",
        "actuators.png",
        "actuators.svg",
    ] {
        let len = std::fs::metadata(dir.join(f)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 100, "{f}: {len} bytes");
    }
    let trace = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
    let rows = trace.lines().count();
    assert_eq!(rows, 1 + 3001, "100 Hz over 30 s plus a header");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_is_a_clear_error_not_a_panic() {
    // Unknown scenario, unreadable files, bad arguments: usage/I/O → 2.
    for args in [
        &["sim", "specs/aerosonde_fsmc.fsmc", "--scenario", "loop"][..],
        &["sim", "specs/nope.fsmc"][..],
        &[
            "sim",
            "specs/aerosonde_fsmc.fsmc",
            "--trajectory",
            "no/such.csv",
        ][..],
        &["sim", "specs/aerosonde_fsmc.fsmc", "--wind", "1,2"][..],
        &[
            "sim",
            "specs/aerosonde_fsmc.fsmc",
            "--scenario",
            "helix",
            "--plant",
            "full",
        ][..],
    ] {
        let out = fsmc(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(!stderr.trim().is_empty(), "{args:?}: no message");
    }
    // Bad data in a trajectory file: a clear message and exit 1.
    let dir = std::env::temp_dir().join(format!("fsmc-bad-spec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    let bad_files = [
        "specs/aerosonde_fsmc.fsmc".to_string(),
        write("long.csv", "t,north,east,h\n0,0,0,100\n1e9,20,0,100\n"),
        write("short.csv", "t,north,east,h\n0,0,0,100\n1e-300,0,0,100\n"),
        write(
            "dup.csv",
            "t,north,east,h\n0,0,0,100\n0,1,0,100\n1,2,0,100\n",
        ),
    ];
    for file in &bad_files {
        let out = fsmc(&["sim", "specs/aerosonde_fsmc.fsmc", "--trajectory", file]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{file}: {stderr}");
        assert!(stderr.starts_with("error: "), "{file}: {stderr}");
    }
    // A trajectory beyond any physical range (it used to fly with every step
    // held): rejected before flying, naming the row, in readable numbers.
    let far = write(
        "far.csv",
        "t,north,east,h\n0,0,0,1e300\n5,100,0,1e300\n10,200,0,1e300\n",
    );
    let out = fsmc(&["sim", "specs/aerosonde_fsmc.fsmc", "--trajectory", &far]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("row 2") && stderr.contains("'h'") && stderr.contains("1e300"),
        "{stderr}"
    );
    // An invalid spec: diagnostics and exit 1.
    let bad = dir.join("bad.fsmc");
    std::fs::write(&bad, "controller X { surface x { slope -1 } }").unwrap();
    let out = fsmc(&["sim", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("error["));
    std::fs::remove_dir_all(&dir).ok();
}

/// The thesis architecture cannot fly the full plant: off the catapult it
/// pulls into the stall (docs/model.md §1.1) and stays there, a failure of
/// its own with its reason.
#[test]
fn a_failing_flight_exits_1_with_a_reason() {
    let out = fsmc(&[
        "sim",
        "specs/aerosonde_fsmc_thesis.fsmc",
        "--scenario",
        "tnl",
        "--plant",
        "full",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("stalled at t =") && stderr.contains("beyond stall for"),
        "{stderr}"
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("STALLED"));
}

/// A flight that reaches the ground is a crash without `--env` too (the
/// default ground under the full plant), not a divergence 100 m below it.
#[test]
fn a_flight_into_the_ground_is_a_crash_without_env() {
    let out = fsmc(&[
        "sim",
        "specs/aerosonde_smc.fsmc",
        "--scenario",
        "helix-wide",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("crashed at t ="), "{stderr}");
    assert!(stderr.contains("hit the ground"), "{stderr}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("CRASHED"));
}
