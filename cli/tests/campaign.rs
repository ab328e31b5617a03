//! `fsmc campaign` end to end: a small campaign (few flights, the first
//! seconds of two scenarios) in the realistic environment through the
//! library functions and the binary; shards merged ≡ unsharded; merge refusing
//! other campaigns; bad arguments exit 2 with a message.
use std::path::PathBuf;

use fsmc::campaign::{merge_paths, run_campaign, RunArgs};

use crate::common;
use common::{fsmc, root};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fsmc-campaign-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn args(flights: u64) -> RunArgs {
    let r = root();
    let mut a = RunArgs::new(
        &[
            &r.join("specs/aerosonde_fsmc.fsmc"),
            &r.join("specs/aerosonde_smc.fsmc"),
        ],
        &r.join("specs/env/realistic.fsmc"),
        flights,
        "helix-wide,tnl",
    );
    a.duration = Some(2.0);
    a.seed = 5;
    a
}

fn report_json(r: &fsmc_campaign::Report) -> String {
    serde_json::to_string_pretty(r).unwrap()
}

#[test]
fn shards_merge_into_the_unsharded_report_and_outputs_are_written() {
    let whole_dir = tmp("whole");
    let mut a = args(5);
    a.threads = Some(2);
    a.out = Some(whole_dir.clone());
    let (whole, report) = run_campaign(&a, false).unwrap();
    assert_eq!(whole.records.len(), 5 * 2 * 2);
    // Same seed, other thread count: the same flights.
    let mut again = args(5);
    again.threads = Some(1);
    let (_, report1) = run_campaign(&again, false).unwrap();
    assert_eq!(report_json(&report), report_json(&report1));
    // Paired: both specs flew the same draws (same wind, same factors).
    for r in whole.records.iter().filter(|r| r.spec == 0) {
        let twin = whole
            .records
            .iter()
            .find(|o| o.spec == 1 && o.scenario == r.scenario && o.draw == r.draw)
            .unwrap();
        assert_eq!(r.draw_info, twin.draw_info);
    }
    // The draws differ from flight to flight.
    assert_ne!(whole.records[0].draw_info, whole.records[1].draw_info);

    // Three shards into three folders, merged.
    let dirs: Vec<PathBuf> = (1..=3)
        .map(|k| {
            let d = tmp(&format!("shard{k}"));
            let mut s = args(5);
            s.shard = Some(format!("{k}/3"));
            s.out = Some(d.clone());
            run_campaign(&s, false).unwrap();
            d
        })
        .collect();
    let (merged, merged_report) = merge_paths(&dirs).unwrap();
    assert_eq!(merged.records, whole.records);
    assert_eq!(report_json(&merged_report), report_json(&report));
    // …and the report JSON written by the unsharded run is the same text.
    let written = std::fs::read_to_string(whole_dir.join("report.json")).unwrap();
    assert_eq!(written.trim_end(), report_json(&merged_report));

    for f in [
        "shard-1-of-1.json",
        "report.json",
        "flights.csv",
        "rms_cdf.png",
        "rms_cdf.svg",
        "chattering.png",
        "rms_vs_alpha.png",
        "rms_vs_wind.svg",
        "worst_path.png",
    ] {
        assert!(whole_dir.join(f).is_file(), "{f} missing");
    }
    assert!(dirs[1].join("shard-2-of-3.json").is_file());
    assert!(dirs[1].join("flights-2-of-3.csv").is_file());
    let csv = std::fs::read_to_string(whole_dir.join("flights.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "seed",
        "draw",
        "verdict",
        "rms_m",
        "wind_speed_m_s",
        "trim_alpha_deg",
        "factor_mass",
        "fly_again",
    ] {
        assert!(head.contains(&col), "{col} not in the CSV header");
    }
    let first = lines.next().unwrap();
    assert!(
        first.contains("fsmc sim ")
            && first.contains("--env ")
            && first.contains("--draw 0 --seed 5"),
        "{first}"
    );
    assert_eq!(csv.lines().count(), 1 + 20);

    // The binary's merge writes the unsharded run's folder, byte for byte:
    // it flies the worst flight again (from the recorded spec paths) for
    // worst_path, and leaves no temporary file.
    let merged_dir = tmp("merged");
    let mut merge_args = vec!["campaign", "merge"];
    merge_args.extend(dirs.iter().map(|d| d.to_str().unwrap()));
    merge_args.extend(["--out", merged_dir.to_str().unwrap()]);
    let out = fsmc(&merge_args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let names = |d: &PathBuf| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(&merged_dir), names(&whole_dir));
    for f in names(&whole_dir) {
        let same = std::fs::read(whole_dir.join(&f)).unwrap()
            == std::fs::read(merged_dir.join(&f)).unwrap();
        assert!(same, "merged {f} differs from the unsharded run's");
    }
    // Recorded specs gone: merged all the same, without worst_path, and says so.
    let gone_dir = tmp("gone");
    std::fs::create_dir_all(&gone_dir).unwrap();
    let shard = std::fs::read_to_string(whole_dir.join("shard-1-of-1.json")).unwrap();
    let gone = shard.replace("specs/aerosonde_fsmc.fsmc", "specs/gone.fsmc");
    assert_ne!(gone, shard);
    std::fs::write(gone_dir.join("shard-1-of-1.json"), gone).unwrap();
    let gone_out = gone_dir.join("merged");
    let out = fsmc(&[
        "campaign",
        "merge",
        gone_dir.to_str().unwrap(),
        "--out",
        gone_out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("no worst_path plot") && err.contains("gone.fsmc"),
        "{err}"
    );
    assert!(gone_out.join("report.json").is_file() && !gone_out.join("worst_path.png").exists());

    // Merging the whole run with a shard of it: shard counts differ.
    let e = match merge_paths(&[whole_dir.clone(), dirs[0].clone()]) {
        Err(fsmc::sim::Failure::Data(m)) => m,
        _ => panic!("merged a whole run with a shard of it"),
    };
    assert!(e.contains("different shard counts"), "{e}");
    for d in dirs.iter().chain([&whole_dir, &merged_dir, &gone_dir]) {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn merge_refuses_shards_of_another_campaign() {
    let (a, b) = (tmp("seed5"), tmp("seed6"));
    let mut s = args(2);
    s.shard = Some("1/2".into());
    s.out = Some(a.clone());
    run_campaign(&s, false).unwrap();
    let mut t = args(2);
    t.seed = 6;
    t.shard = Some("2/2".into());
    t.out = Some(b.clone());
    run_campaign(&t, false).unwrap();
    let out = fsmc(&[
        "campaign",
        "merge",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("different campaigns") && err.contains("seed 5 vs 6"),
        "{err}"
    );
    // One shard alone: the other is missing, and nothing is written.
    let merged = tmp("merged-incomplete");
    let out = fsmc(&[
        "campaign",
        "merge",
        a.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("missing shard 2 of 2"), "{err}");
    assert!(
        !merged.exists(),
        "a failed merge wrote {}",
        merged.display()
    );
    let _ = (std::fs::remove_dir_all(&a), std::fs::remove_dir_all(&b));
}

#[test]
fn the_binary_prints_table_and_json() {
    let base = [
        "campaign",
        "specs/aerosonde_fsmc.fsmc",
        "--env",
        "specs/env/ideal.fsmc",
        "--flights",
        "2",
        "--scenario",
        "helix-wide",
        "--duration",
        "1",
    ];
    let out = fsmc(&base);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("scenario helix-wide") && table.contains("aerosonde_fsmc"));
    assert!(table.contains("tracked fraction"));
    // Not a terminal: no progress bar.
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut with_json = base.to_vec();
    with_json.push("--json");
    let out = fsmc(&with_json);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = &v["specs"][0];
    assert_eq!(s["spec"], "aerosonde_fsmc");
    for stats in [&s["overall"], &s["scenarios"]["helix-wide"]] {
        for key in [
            "flights",
            "tracked",
            "tracked_fraction",
            "crashed",
            "diverged",
            "infeasible",
        ] {
            assert!(stats[key].is_number(), "{key}: {stats}");
        }
        for key in ["median", "p95", "max"] {
            assert!(stats["rms_m"].get(key).is_some(), "{key}");
        }
    }
    // The ideal world: every draw is the same flight, and it tracks.
    assert_eq!(s["overall"]["tracked"], 2);
    assert_eq!(v["campaign"]["environment"], "ideal");
}

#[test]
fn bad_arguments_exit_2_with_a_message() {
    let spec = "specs/aerosonde_fsmc.fsmc";
    let env = "specs/env/ideal.fsmc";
    for (extra, expect) in [
        (vec!["--flights", "0"], "--flights must be at least 1"),
        (vec!["--shard", "3/2"], "--shard 3/2"),
        (vec!["--shard", "0/2"], "shards count from 1"),
        (vec!["--shard", "1/0"], "N must be at least 1"),
        (vec!["--threads", "0"], "--threads must be at least 1"),
        (vec!["--scenario", "loop"], "unknown scenario 'loop'"),
        (vec!["--scenario", "tnl,tnl"], "listed twice"),
        (vec!["--scenario", ","], "no scenario given"),
    ] {
        let mut a = vec!["campaign", spec, "--env", env];
        a.extend(&extra);
        let out = fsmc(&a);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(expect), "{extra:?}: {err}");
    }
    // No --env, no spec, a missing environment file.
    let out = fsmc(&["campaign", spec]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--env"));
    let out = fsmc(&["campaign", "--env", env]);
    assert_eq!(out.status.code(), Some(2));
    let out = fsmc(&["campaign", spec, "--env", "nope.fsmc"]);
    assert_eq!(out.status.code(), Some(2));
    let out = fsmc(&["campaign", "merge", "/nonexistent-dir"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn a_campaign_flight_is_flown_again_by_its_fly_again_command() {
    let dir = tmp("again");
    let mut a = args(2);
    a.duration = None;
    a.scenario = "helix-wide".into();
    a.out = Some(dir.clone());
    let (result, _) = run_campaign(&a, false).unwrap();
    let record = result
        .records
        .iter()
        .find(|r| r.spec == 0 && r.draw == 1)
        .unwrap();
    let csv = std::fs::read_to_string(dir.join("flights.csv")).unwrap();
    let row = csv
        .lines()
        .find(|l| l.starts_with("5,1,aerosonde_fsmc,"))
        .unwrap();
    let command = row.rsplit(',').next().unwrap();
    let words: Vec<&str> = command.split(' ').collect();
    assert_eq!(words[..2], ["fsmc", "sim"], "{command}");
    let mut argv = words[1..].to_vec();
    argv.push("--json");
    let out = fsmc(&argv);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
    assert_eq!(v["rms_m"].as_f64(), record.rms_m, "{command}");
    assert_eq!(v["flown_s"].as_f64(), Some(record.flown_s));
    assert_eq!(
        out.status.code(),
        Some(if record.verdict.completed() { 0 } else { 1 })
    );
    let _ = std::fs::remove_dir_all(&dir);

    // The ideal environment is today's flight; --draw needs --env.
    let plain = fsmc(&[
        "sim",
        "specs/aerosonde_fsmc.fsmc",
        "--scenario",
        "step",
        "--json",
    ]);
    let ideal = fsmc(&[
        "sim",
        "specs/aerosonde_fsmc.fsmc",
        "--scenario",
        "step",
        "--env",
        "specs/env/ideal.fsmc",
        "--json",
    ]);
    assert_eq!(plain.stdout, ideal.stdout);
    let out = fsmc(&["sim", "specs/aerosonde_fsmc.fsmc", "--draw", "3"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--draw needs --env"));
}
