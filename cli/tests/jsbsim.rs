//! `--plant jsbsim:AIRCRAFT` and `--airspeed` end to end (docs/jsbsim.md):
//! run when the `jsbsim` Python module is importable; under CI (`CI=true`)
//! its absence fails instead of skipping. Each flight is a few seconds.
use std::path::PathBuf;
use std::process::{Command, Output};

use crate::common::{self, fsmc};

/// True when JSBSim can be flown here (false, with a note, when it cannot;
/// a failure under CI).
fn jsbsim_here() -> bool {
    let python = std::env::var("FSMC_PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = Command::new(&python)
        .args(["-c", "import jsbsim"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var("CI").map_or(true, |v| v != "true"),
            "CI must have JSBSim (pip install jsbsim)"
        );
        eprintln!("skipped: no jsbsim for {python}");
    }
    ok
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A 4 s straight and level path north at 30 m/s, 300 m up.
fn level_path() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fsmc-jsbsim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("level30.csv");
    let rows: String = (0..=4).map(|t| format!("{t},{},0,300\n", 30 * t)).collect();
    std::fs::write(&path, format!("t,north,east,h\n{rows}")).unwrap();
    path
}

/// The shipped FSMC holds a straight line on JSBSim's Cub from its trim.
#[test]
fn sim_flies_a_jsbsim_aircraft() {
    if !jsbsim_here() {
        return;
    }
    let path = level_path();
    let out = fsmc(&[
        "sim",
        "specs/aerosonde_fsmc.fsmc",
        "--trajectory",
        path.to_str().unwrap(),
        "--plant",
        "jsbsim:J3Cub",
        "--airspeed",
        "30",
        "--json",
    ]);
    let (stdout, stderr) = text(&out);
    let v: serde_json::Value =
        serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}: {stdout}\n{stderr}"));
    assert_eq!(v["plant"], "jsbsim:J3Cub", "{v}");
    assert_eq!(v["completed"], true, "{v}\n{stderr}");
    assert_eq!(v["limit_violations"], 0, "{v}");
    // Not tracked to 2 m: the Aerosonde's propeller law under-commands the
    // Cub's throttle (δt ≈ 0.46 where JSBSim's trim needs 0.57), so it
    // slows to 26 m/s and sinks 8 m in 4 s (6.1 m RMS measured,
    // docs/jsbsim.md); the flight must still follow the line north.
    let rms = v["rms_m"].as_f64().unwrap();
    assert!(
        rms < 10.0,
        "RMS e_tr {rms} m on a 4 s line from the trim\n{stderr}"
    );
}

/// Bad input: an unknown aircraft lists the installed ones that match
/// (exit 2); an airspeed it cannot trim at is JSBSim's trim failure in one
/// line (exit 1); a disturbance force is refused.
#[test]
fn jsbsim_bad_input() {
    if !jsbsim_here() {
        return;
    }
    let helix = |plant: &str, v: &str| {
        fsmc(&[
            "sim",
            "specs/aerosonde_fsmc.fsmc",
            "--scenario",
            "helix-wide",
            "--plant",
            plant,
            "--airspeed",
            v,
        ])
    };
    let out = helix("jsbsim:c17", "30");
    let (_, err) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("c172p") && err.contains("c17"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");

    let out = helix("jsbsim:J3Cub", "90");
    let (_, err) = text(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("trim") && err.contains("J3Cub"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");

    let out = fsmc(&[
        "sim",
        "specs/aerosonde_fsmc.fsmc",
        "--scenario",
        "step",
        "--plant",
        "jsbsim:J3Cub",
        "--disturbance",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out).1.contains("external force"));
}

/// Without jsbsim for the Python it runs (here one without its site
/// packages, through FSMC_PYTHON): one line saying `pip install jsbsim`,
/// exit 2.
#[test]
fn without_jsbsim_one_line_says_pip_install() {
    if !jsbsim_here() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("fsmc-nojsbsim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let wrapper = dir.join("python-bare");
    std::fs::write(&wrapper, "#!/bin/sh\nexec python3 -S \"$@\"\n").unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&wrapper, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let out = Command::new(env!("CARGO_BIN_EXE_fsmc"))
        .args([
            "sim",
            "specs/aerosonde_fsmc.fsmc",
            "--scenario",
            "helix-wide",
            "--plant",
            "jsbsim:J3Cub",
        ])
        .env("FSMC_PYTHON", &wrapper)
        .current_dir(common::root())
        .output()
        .unwrap();
    let (_, err) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("pip install jsbsim"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

/// A short campaign on JSBSim in the realistic world: every flight has a
/// verdict, the cost per flight is printed, the perturbation that cannot
/// be applied is named.
#[test]
fn campaign_on_jsbsim() {
    if !jsbsim_here() {
        return;
    }
    let out = fsmc(&[
        "campaign",
        "specs/aerosonde_fsmc.fsmc",
        "--env",
        "specs/env/realistic.fsmc",
        "--flights",
        "2",
        "--scenario",
        "helix-wide",
        "--plant",
        "jsbsim:J3Cub",
        "--airspeed",
        "30",
        "--duration",
        "2",
        "--json",
    ]);
    let (stdout, err) = text(&out);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("s per flight"), "{err}");
    assert!(err.contains("not applied"), "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"));
    assert!(v.to_string().contains("helix-wide"), "{v}");
}

/// `--airspeed 20` flies the built-in scenarios unchanged, bit for bit.
#[test]
fn airspeed_20_changes_nothing() {
    let step = |extra: &[&str]| {
        let mut args = vec![
            "sim",
            "specs/aerosonde_fsmc.fsmc",
            "--scenario",
            "step",
            "--plant",
            "full",
            "--json",
        ];
        args.extend_from_slice(extra);
        fsmc(&args)
    };
    let (a, b) = (step(&[]), step(&["--airspeed", "20"]));
    assert_eq!(a.status.code(), b.status.code());
    assert_eq!(text(&a).0, text(&b).0);
    let c = step(&["--airspeed", "25"]);
    assert_ne!(text(&a).0, text(&c).0);
}

/// `fsmc plant import`: the fitted plant file checks, and the project's
/// trim of it agrees with JSBSim's own trim (α within 0.5°, δe within
/// 0.005 rad, δt within 0.01); a fit over its residual bound is an error.
#[test]
fn imported_plant_trims_where_jsbsim_does() {
    if !jsbsim_here() {
        return;
    }
    let imported = fsmc_sim::jsbsim::import("J3Cub", 30.0, 300.0).unwrap();
    let text = fsmc::plant_import::plant_file(&imported).unwrap();
    let dir = std::env::temp_dir().join(format!("fsmc-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("j3cub_plant.fsmc");
    std::fs::write(&path, &text).unwrap();
    let plant = fsmc_dsl::load_plant_file(&path)
        .unwrap_or_else(|r| panic!("{}\n{text}", r.render(false)))
        .plant;
    let trim = fsmc_sim::FullPlant::new(fsmc::sim::aircraft_of(&plant))
        .trim(30.0)
        .unwrap();
    let j = imported.trim;
    let da = (trim.alpha - j.alpha).to_degrees();
    assert!(da.abs() < 0.5, "α {} vs JSBSim {}", trim.alpha, j.alpha);
    assert!(
        (trim.delta_e - j.elevator).abs() < 0.005,
        "δe {} vs {}",
        trim.delta_e,
        j.elevator
    );
    assert!(
        (trim.delta_t - j.throttle).abs() < 0.01,
        "δt {} vs {}",
        trim.delta_t,
        j.throttle
    );
    // The shipped import (specs/j3cub_plant.fsmc) trims there too, and the
    // hand-scaled example spec on it checks.
    let t = shipped_plant_trim("specs/j3cub_plant.fsmc", 30.0);
    assert!(
        (t.alpha - j.alpha).to_degrees().abs() < 0.5,
        "{} vs {}",
        t.alpha,
        j.alpha
    );
    let example = common::root().join("examples/jsbsim/j3cub_scaled_fsmc.fsmc");
    fsmc_dsl::load_file(&example).unwrap_or_else(|r| panic!("{}", r.render(false)));
    // Every coefficient is commented with its residual (or why it is what it is).
    for line in text.lines().filter(|l| l.trim_start().starts_with("C_")) {
        assert!(line.contains("//"), "{line}");
    }
    // A residual over the bound is an error naming the coefficient.
    let mut bad = imported.clone();
    bad.coefficients[0].2 = 2.0 * fsmc::plant_import::MAX_AERO_RESIDUAL;
    let e = fsmc::plant_import::plant_file(&bad).unwrap_err();
    assert!(e.contains(&bad.coefficients[0].0), "{e}");
    // The same doublets on both part slowly: both start in the same trim,
    // and the linear model follows JSBSim's Cub to metres in 10 s
    // (measured 0.01 / 0.7 / 3.0 m after 1 / 5 / 10 s).
    let mut cub = fsmc_sim::jsbsim::JsbsimPlant::open("J3Cub").unwrap();
    let aircraft = fsmc::sim::aircraft_of(&plant);
    let rows = fsmc::plant_compare::compare(&mut cub, &aircraft, 30.0, 300.0).unwrap();
    assert_eq!(
        rows.iter().map(|r| r.t).collect::<Vec<_>>(),
        [1.0, 5.0, 10.0]
    );
    assert!(rows[0].position < 0.1, "{rows:?}");
    assert!(
        rows[2].position < 10.0 && rows[2].attitude < 2f64.to_radians(),
        "{rows:?}"
    );
    // The command: an unknown aircraft lists the matches, exit 2.
    let out = fsmc(&[
        "plant",
        "import",
        "jsbsim:c17",
        "--airspeed",
        "30",
        "-o",
        path.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(common::stderr(&out).contains("c172p"));
}

/// The shipped J3Cub spec (`fsmc init` → `fsmc tune` on the project's
/// plant, never on JSBSim) tracks helix-wide on JSBSim's Cub at 30 m/s
/// within the 2 m verdict, no limit violated (docs/jsbsim.md "`fsmc init`
/// and `fsmc tune` on JSBSim" has the RMS and why it is above 1 m).
#[test]
fn the_shipped_j3cub_spec_tracks_helix_wide_on_jsbsim() {
    if !jsbsim_here() {
        return;
    }
    let o = fsmc(&[
        "sim",
        "specs/j3cub_fsmc.fsmc",
        "--scenario",
        "helix-wide",
        "--plant",
        "jsbsim:J3Cub",
        "--airspeed",
        "30",
        "--json",
    ]);
    let (out, err) = text(&o);
    let v: serde_json::Value =
        serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}\n{err}"));
    assert_eq!(v["ok"], true, "{}", v["verdict"]);
    assert_eq!(v["limit_violations"], 0);
    assert!(v["rms_m"].as_f64().unwrap() <= 2.0, "{}", v["rms_m"]);
}

/// The shipped c172p plant file (imported at 45 m/s, 300 m) trims where
/// JSBSim's c172p does, as the J3Cub's does.
#[test]
fn the_shipped_c172p_plant_trims_where_jsbsim_does() {
    if !jsbsim_here() {
        return;
    }
    let t = shipped_plant_trim("specs/c172p_plant.fsmc", 45.0);
    let j = fsmc_sim::jsbsim::import("c172p", 45.0, 300.0).unwrap().trim;
    assert!(
        (t.alpha - j.alpha).to_degrees().abs() < 0.5,
        "α {} vs JSBSim {}",
        t.alpha,
        j.alpha
    );
    assert!(
        (t.delta_t - j.throttle).abs() < 0.01,
        "δt {} vs {}",
        t.delta_t,
        j.throttle
    );
}

/// The project's full plant of a shipped plant file, trimmed at `va`.
fn shipped_plant_trim(rel: &str, va: f64) -> fsmc_sim::Trim {
    let shipped = fsmc_dsl::load_plant_file(&common::root().join(rel))
        .unwrap_or_else(|r| panic!("{}", r.render(false)))
        .plant;
    fsmc_sim::FullPlant::new(fsmc::sim::aircraft_of(&shipped))
        .trim(va)
        .unwrap()
}
