//! `fsmc tune` end to end: a short run on a deliberately poor spec improves
//! the objective and keeps every sign, the same seed gives the same result,
//! the output checks, and bad arguments get clear errors.
use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common;
use common::{fsmc, root};

/// A copy of the perfect-world FSMC spec (cli/tests/data) with position gains a tenth of the
/// shipped ones and roll/pitch slopes halved: it flies, but poorly.
fn poor_spec(dir: &Path) -> PathBuf {
    let text =
        std::fs::read_to_string(root().join("cli/tests/data/perfect_world_fsmc.fsmc")).unwrap();
    let plant = root()
        .join("specs/aerosonde_plant.fsmc")
        .canonicalize()
        .unwrap();
    let text = text
        .replace(
            "\"aerosonde_plant.fsmc\"",
            &format!("{:?}", plant.display().to_string()),
        )
        .replace("gain 40 N", "gain 4 N")
        .replace("surface roll { slope 10", "surface roll { slope 5")
        .replace("surface pitch { slope 10", "surface pitch { slope 5");
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join("poor.fsmc");
    std::fs::write(&p, text).unwrap();
    p
}

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("fsmc-tune-{name}-{}", std::process::id()))
}

fn json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "not JSON ({e}): {}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

fn quick(spec: &Path, out: &Path) -> Output {
    fsmc(&[
        "tune",
        spec.to_str().unwrap(),
        "--scenario",
        "step",
        "--max-duration",
        "12",
        "--generations",
        "3",
        "--threads",
        "2",
        "--seed",
        "5",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ])
}

#[test]
fn a_short_run_improves_the_objective_keeps_the_signs_and_repeats() {
    let dir = scratch("improve");
    let spec = poor_spec(&dir);
    let out_a = dir.join("a/tuned.fsmc");
    let a = quick(&spec, &out_a);
    assert_eq!(
        a.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&a.stderr)
    );
    let va = json(&a);
    let start = va["objective"]["start"].as_f64().unwrap();
    let tuned = va["objective"]["tuned"].as_f64().unwrap();
    assert!(tuned < start, "objective {start} -> {tuned}");
    assert_eq!(va["generations"], 3);
    let params = va["params"].as_array().unwrap();
    assert_eq!(
        params.len(),
        19,
        "6 slopes, 6 gains, 6 scales, filter omega"
    );
    for p in params {
        let (s, t) = (p["start"].as_f64().unwrap(), p["tuned"].as_f64().unwrap());
        assert_eq!(s.signum(), t.signum(), "{p}");
    }
    // The written spec keeps the input's layout and comments, names its
    // tuning, and passes the checker from its new directory.
    let written = std::fs::read_to_string(&out_a).unwrap();
    let input = std::fs::read_to_string(&spec).unwrap();
    assert!(written.starts_with("// fsmc tune: objective"), "{written}");
    assert_eq!(written.lines().count(), input.lines().count() + 1);
    for comment in input.lines().filter(|l| l.trim_start().starts_with("//")) {
        assert!(written.contains(comment), "lost comment {comment}");
    }
    let check = fsmc(&["check", out_a.to_str().unwrap()]);
    assert_eq!(
        check.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );

    // Same seed, same result.
    let out_b = dir.join("b.fsmc");
    let b = quick(&spec, &out_b);
    let vb = json(&b);
    assert_eq!(va["params"], vb["params"]);
    assert_eq!(va["objective"], vb["objective"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_arguments_get_clear_errors() {
    let dir = scratch("bad");
    let spec = poor_spec(&dir);
    let s = spec.to_str().unwrap();
    let cases: [(&[&str], i32, &str); 6] = [
        (&["--budget", "0"], 2, "positive duration"),
        (&["--budget", "ten"], 2, "expected a duration"),
        (
            &["--params", "slope,bogus"],
            2,
            "`bogus` names no tunable parameter",
        ),
        (&["--generations", "0"], 2, "at least 1"),
        (&["--scenario", "helix"], 2, "tune flies the full plant"),
        (&["--max-rms", "0"], 2, "--max-rms"),
    ];
    for (args, code, needle) in cases {
        let mut all = vec!["tune", s];
        all.extend_from_slice(args);
        let out = fsmc(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
    }
    // A spec that does not check is refused with its diagnostics.
    let broken = dir.join("broken.fsmc");
    std::fs::write(
        &broken,
        std::fs::read_to_string(&spec)
            .unwrap()
            .replace("gain -2 rad", "gain 2 rad"),
    )
    .unwrap();
    let out = fsmc(&["tune", broken.to_str().unwrap(), "--generations", "1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("E042") && err.contains("does not check"),
        "{err}"
    );
    let missing = fsmc(&["tune", "no/such.fsmc"]);
    assert_eq!(missing.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn with_an_environment_every_candidate_flies_the_same_campaign_and_is_validated_on_held_out_draws()
{
    let dir = scratch("env");
    let spec = poor_spec(&dir);
    let out = dir.join("t.fsmc");
    let run = || {
        fsmc(&[
            "tune",
            spec.to_str().unwrap(),
            "--scenario",
            "helix-wide",
            "--max-duration",
            "4",
            "--env",
            "specs/env/realistic.fsmc",
            "--flights",
            "2",
            "--validation-flights",
            "3",
            "--generations",
            "1",
            "--params",
            "x.gain,y.gain",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ])
    };
    let a = run();
    assert_eq!(
        a.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&a.stderr)
    );
    let v = json(&a);
    assert_eq!(v["search_campaign"]["start"]["flights"], 2);
    assert_eq!(v["validation"]["tuned"]["flights"], 3);
    assert_ne!(
        v["validation"]["seed"], 1,
        "held-out draws use another seed"
    );
    for k in ["tracked_fraction", "crashed", "rms_m"] {
        assert!(!v["validation"]["start"][k].is_null(), "{k}: {v}");
    }
    // Common random numbers: the same search, the same result.
    let b = json(&run());
    assert_eq!(v["params"], b["params"]);
    assert_eq!(v["validation"], b["validation"]);
    // No candidate file is left beside the spec.
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(".fsmc-tune-"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    std::fs::remove_dir_all(&dir).ok();
}
