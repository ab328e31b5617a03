//! What a newcomer runs into first: honest verdicts, the feasibility check of
//! a user trajectory, readable numbers, CSV dialects, option conflicts,
//! `compare --out` folders and overlays, `gen --out`, `gen --lang c`, `plant trim`
//! warnings.

use crate::common;
use common::{fsmc, stderr, temp_dir};

fn write(dir: &std::path::Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn a_flight_over_the_threshold_is_not_tracked_and_exits_1() {
    let strict = fsmc(&[
        "sim",
        "specs/aerosonde_fsmc.fsmc",
        "--trajectory",
        "cli/tests/data/s_turn.csv",
        "--max-rms",
        "0.001",
        "--json",
    ]);
    assert_eq!(strict.status.code(), Some(1), "{}", stderr(&strict));
    let v: serde_json::Value = serde_json::from_slice(&strict.stdout).unwrap();
    assert_eq!(v["tracked"], false);
    assert_eq!(v["ok"], false);
    assert_eq!(v["max_rms_m"], 0.001);
    let verdict = v["verdict"].as_str().unwrap();
    assert!(verdict.starts_with("not tracked: RMS e_tr"), "{verdict}");
    assert!(
        stderr(&strict).contains("not tracked"),
        "{}",
        stderr(&strict)
    );
    // The default threshold (2 m) passes the same flight.
    let default = fsmc(&[
        "sim",
        "specs/aerosonde_fsmc.fsmc",
        "--trajectory",
        "cli/tests/data/s_turn.csv",
    ]);
    assert_eq!(default.status.code(), Some(0), "{}", stderr(&default));
    let table = String::from_utf8_lossy(&default.stdout);
    assert!(table.contains("tracked"), "{table}");
    // A bad threshold is a usage error.
    let bad = fsmc(&["sim", "specs/aerosonde_fsmc.fsmc", "--max-rms", "-1"]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
}

#[test]
fn infeasible_trajectories_are_named_before_flying() {
    let dir = temp_dir("newcomer", "feasible");
    // name, file, what the message must say.
    let cases = [
        (
            "slow",
            "t,north,east,h\n0,0,0,100\n5,70,0,100\n10,140,0,100\n",
            vec!["row 2", "stall-limited minimum", "14 m/s < 16.86 m/s"],
        ),
        (
            "fast",
            "t,north,east,h\n0,0,0,100\n5,1000,0,100\n10,2000,0,100\n",
            vec!["row 2", "full-throttle maximum", "200 m/s"],
        ),
        (
            "vertical",
            "t,north,east,h\n0,0,0,100\n5,0,0,200\n10,0,0,300\n",
            vec!["row 2", "climb angle", "90 deg"],
        ),
        (
            // 20 m/s on a 20 m radius: 2 g of turn.
            "tight_turn",
            &{
                let mut s = String::from("t,north,east,h,vn,ve,vh\n");
                for i in 0..=20 {
                    let t = i as f64 * 0.5;
                    let a = t; // 1 rad/s
                    s += &format!(
                        "{t},{},{},100,{},{},0\n",
                        20.0 * a.sin(),
                        20.0 * (1.0 - a.cos()),
                        20.0 * a.cos(),
                        20.0 * a.sin()
                    );
                }
                s
            },
            vec!["row 2", "load factor"],
        ),
    ];
    for (name, text, wanted) in &cases {
        let file = write(&dir, &format!("{name}.csv"), text);
        let out = fsmc(&["sim", "specs/aerosonde_fsmc.fsmc", "--trajectory", &file]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{name}: {err}");
        assert!(err.starts_with("error: "), "{name}: {err}");
        for w in wanted {
            assert!(err.contains(w), "{name}: no '{w}' in {err}");
        }
        assert!(out.stdout.is_empty(), "{name}: flew anyway");
    }
    // Feasible for the plant, but beyond the spec's airspeed envelope and
    // away from the 20 m/s start: warnings, then the verdict.
    let fast = write(
        &dir,
        "forty.csv",
        "t,north,east,h\n0,0,0,100\n5,200,0,100\n10,400,0,100\n",
    );
    let out = fsmc(&["sim", "specs/aerosonde_fsmc.fsmc", "--trajectory", &fast]);
    let err = stderr(&out);
    assert!(
        err.contains("outside the spec's airspeed envelope 12 .. 30 m/s"),
        "{err}"
    );
    assert!(err.contains("starts at an airspeed of 40 m/s"), "{err}");
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("not tracked"), "{err}");
    // --fly-infeasible downgrades it to a warning (and the flight is then
    // judged by its verdict).
    let slow = dir.join("slow.csv");
    let out = fsmc(&[
        "sim",
        "specs/aerosonde_fsmc.fsmc",
        "--trajectory",
        slow.to_str().unwrap(),
        "--fly-infeasible",
        "--json",
    ]);
    assert!(stderr(&out).starts_with("warning: "), "{}", stderr(&out));
    assert!(!out.stdout.is_empty());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn values_beyond_any_physical_range_name_the_row_in_readable_numbers() {
    let dir = temp_dir("newcomer", "range");
    for big in ["1e308", "1e12", "1e10", "1e8", "-1e8"] {
        for (col, text) in [
            (
                "north",
                format!("t,north,east,h\n0,0,0,100\n5,{big},0,100\n"),
            ),
            (
                "east",
                format!("t,north,east,h\n0,0,0,100\n5,0,{big},100\n"),
            ),
            ("h", format!("t,north,east,h\n0,0,0,100\n5,100,0,{big}\n")),
        ] {
            let file = write(&dir, "big.csv", &text);
            let out = fsmc(&["sim", "specs/aerosonde_fsmc.fsmc", "--trajectory", &file]);
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(1), "{big} {col}: {err}");
            assert!(
                err.contains("row 3") && err.contains(&format!("'{col}'")),
                "{big} {col}: {err}"
            );
            assert!(err.contains("physical range"), "{big} {col}: {err}");
            assert!(err.len() < 400, "{big} {col}: {err}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn semicolon_and_quoted_csv_files_fly_like_the_comma_file() {
    let dir = temp_dir("newcomer", "csv");
    let text = std::fs::read_to_string(common::root().join("cli/tests/data/s_turn.csv")).unwrap();
    let semicolons: String = text
        .lines()
        .map(|l| {
            let cells: Vec<String> = l
                .split(',')
                .map(|c| format!("\"{}\"", c.replace('.', ",")))
                .collect();
            cells.join(";") + "\r\n"
        })
        .collect();
    let file = write(&dir, "s_turn_semicolon.csv", &semicolons);
    let json = |path: &str| {
        let out = fsmc(&[
            "sim",
            "specs/aerosonde_fsmc.fsmc",
            "--trajectory",
            path,
            "--json",
        ]);
        assert_eq!(out.status.code(), Some(0), "{path}: {}", stderr(&out));
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let a = json("cli/tests/data/s_turn.csv");
    let b = json(&file);
    assert_eq!(a["rms_m"], b["rms_m"]);
    // Errors still name the row and column.
    let bad = write(&dir, "bad.csv", "t;north;east;h\n0;0;0;100\n5;x;0;100\n");
    let out = fsmc(&["sim", "specs/aerosonde_fsmc.fsmc", "--trajectory", &bad]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("row 3") && err.contains("'north'"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn options_that_would_be_ignored_are_errors() {
    for args in [
        &["sim", "specs/aerosonde_fsmc.fsmc", "--seed", "3"][..],
        &[
            "sim",
            "specs/aerosonde_fsmc.fsmc",
            "--scenario",
            "step",
            "--trajectory",
            "cli/tests/data/s_turn.csv",
        ][..],
        &["sim", "specs/aerosonde_fsmc.fsmc", "--fly-infeasible"][..],
    ] {
        let out = fsmc(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).starts_with("error: "), "{args:?}");
    }
    let help = fsmc(&["sim", "--help"]);
    let help = String::from_utf8_lossy(&help.stdout);
    for v in ["helix-wide", "tnl", "step", "--max-rms"] {
        assert!(help.contains(v), "help lacks {v}");
    }
}

#[test]
fn compare_out_keeps_every_spec_and_overlays_them() {
    let dir = temp_dir("newcomer", "compare");
    let out = fsmc(&[
        "compare",
        "specs/aerosonde_fsmc.fsmc",
        "specs/aerosonde_fsmc.fsmc",
        "--trajectory",
        "cli/tests/data/s_turn.csv",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    for sub in ["aerosonde_fsmc", "aerosonde_fsmc-2"] {
        assert!(dir.join(sub).join("trace.csv").is_file(), "{sub}");
        assert!(dir.join(sub).join("path.png").is_file(), "{sub}");
    }
    for f in ["path", "position", "attitude", "actuators", "airdata"] {
        for ext in ["png", "svg"] {
            let p = dir.join(format!("{f}.{ext}"));
            let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
            assert!(len > 1000, "{}: {len} bytes", p.display());
        }
    }
    let svg = std::fs::read_to_string(dir.join("position.svg")).unwrap();
    assert!(svg.contains("aerosonde_fsmc-2 (tracked"), "overlay legend");
    assert!(svg.contains("north [m]") && svg.contains("time t [s]"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn gen_takes_out_like_the_others_and_prefixes_io_errors() {
    let dir = temp_dir("newcomer", "gen");
    for flag in ["--out", "-o", "--output"] {
        let file = dir.join(format!("c{flag}.rs"));
        let out = fsmc(&[
            "gen",
            "specs/aerosonde_fsmc.fsmc",
            flag,
            file.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(0), "{flag}: {}", stderr(&out));
        assert!(std::fs::read_to_string(&file)
            .unwrap()
            .contains("@generated"));
    }
    let blocker = write(&dir, "a_file", "");
    let out = fsmc(&[
        "gen",
        "specs/aerosonde_fsmc.fsmc",
        "--out",
        &format!("{blocker}/x.rs"),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).starts_with("error: "), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn gen_lang_c_writes_the_controller_and_the_runtime_into_a_directory() {
    let dir = temp_dir("newcomer", "gen-c");
    for (precision, stem) in [("f64", "aerosonde_fsmc"), ("f32", "aerosonde_fsmc_f32")] {
        let out = fsmc(&[
            "gen",
            "specs/aerosonde_fsmc.fsmc",
            "--lang",
            "c",
            "--precision",
            precision,
            "-o",
            dir.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(0), "{precision}: {}", stderr(&out));
        let header = std::fs::read_to_string(dir.join(format!("{stem}.h"))).unwrap();
        assert!(header.contains("@generated by fsmc") && header.contains(&format!("{stem}_step(")));
        assert!(dir.join(format!("{stem}.c")).exists());
    }
    for f in ["fsmc_runtime.h", "fsmc_runtime.c"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    // Several files need a directory; f32 Rust is the f32 route.
    let no_dir = fsmc(&["gen", "specs/aerosonde_fsmc.fsmc", "--lang", "c"]);
    assert_eq!(no_dir.status.code(), Some(2));
    assert!(stderr(&no_dir).contains("-o DIR"), "{}", stderr(&no_dir));
    let rust_f32 = fsmc(&["gen", "specs/aerosonde_fsmc.fsmc", "--precision", "f32"]);
    assert_eq!(rust_f32.status.code(), Some(0), "{}", stderr(&rust_f32));
    assert!(String::from_utf8_lossy(&rust_f32.stdout).contains("math32::"));
    let bad = write(&dir, "bad.fsmc", "controller X {");
    let invalid = fsmc(&["gen", &bad, "--lang", "c", "-o", dir.to_str().unwrap()]);
    assert_eq!(invalid.status.code(), Some(1), "{}", stderr(&invalid));
    assert!(stderr(&invalid).contains("error["), "{}", stderr(&invalid));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plant_trim_warns_beyond_limits_and_takes_a_plant_file() {
    let out = fsmc(&["plant", "trim", "--airspeed", "5"]);
    assert_eq!(out.status.code(), Some(0));
    let err = stderr(&out);
    assert!(
        err.contains("warning: the trim needs δe = -1.201 rad"),
        "{err}"
    );
    assert!(err.contains("±0.92 rad"), "{err}");
    let quiet = fsmc(&["plant", "trim", "--airspeed", "20"]);
    assert!(stderr(&quiet).is_empty(), "{}", stderr(&quiet));
    let file = fsmc(&[
        "plant",
        "trim",
        "--airspeed",
        "20",
        "--plant-file",
        "specs/aerosonde_plant.fsmc",
    ]);
    assert_eq!(file.status.code(), Some(0), "{}", stderr(&file));
    // The shipped plant file is the built-in Aerosonde: the same trim.
    let numbers = |o: &std::process::Output| {
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .skip(1)
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(numbers(&file), numbers(&quiet));
    let missing = fsmc(&["plant", "trim", "--plant-file", "specs/nope.fsmc"]);
    assert_eq!(missing.status.code(), Some(2));
    let not_plant = fsmc(&["plant", "trim", "--plant-file", "specs/aerosonde_fsmc.fsmc"]);
    assert_eq!(not_plant.status.code(), Some(1), "{}", stderr(&not_plant));
}

/// `compare` exists to show a baseline that tracks worse: a clean flight that
/// does not track is reported (table, stderr note), not a failed command;
/// the same flight alone through `sim` is.
#[test]
fn compare_reports_a_clean_but_untracked_baseline_without_failing() {
    let args = |cmd: &'static str| {
        let mut v = vec![cmd, "specs/aerosonde_fsmc.fsmc"];
        if cmd == "compare" {
            v.push("specs/aerosonde_fsmc.fsmc");
        }
        v.extend([
            "--trajectory",
            "cli/tests/data/s_turn.csv",
            "--max-rms",
            "0.001",
        ]);
        v
    };
    let compare = fsmc(&args("compare"));
    let err = stderr(&compare);
    assert_eq!(compare.status.code(), Some(0), "{err}");
    assert!(
        err.contains("note: ") && err.contains("not tracked"),
        "{err}"
    );
    assert!(String::from_utf8_lossy(&compare.stdout).contains("NOT TRACKED"));
    let sim = fsmc(&args("sim"));
    assert_eq!(sim.status.code(), Some(1), "{}", stderr(&sim));
}
