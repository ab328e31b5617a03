//! `fsmc init` (docs/init.md): an untuned spec for any plant file flies the
//! ideal helix-wide (RMS ≤ 2 m, verdict ok) — the Aerosonde, the Ultra
//! Stick, the imported J3Cub and c172p, and a perturbed plant standing for an
//! airframe the rules were never looked at with; bad plants are clear errors.
use std::path::Path;

use crate::common::{fsmc, root, stderr, temp_dir};

/// `fsmc init` of `plant` into `dir`, then the ideal helix-wide at the same
/// airspeed; returns the spec's text and the flight's JSON.
fn init_and_fly(
    dir: &Path,
    plant: &str,
    extra: &[&str],
    airspeed: &str,
) -> (String, serde_json::Value) {
    let spec = dir.join("my_uav.fsmc");
    let spec_s = spec.to_string_lossy().into_owned();
    let mut args = vec![
        "init",
        "--plant",
        plant,
        "-o",
        &spec_s,
        "--airspeed",
        airspeed,
    ];
    args.extend_from_slice(extra);
    let init = fsmc(&args);
    assert_eq!(init.status.code(), Some(0), "{}", stderr(&init));
    let check = fsmc(&["check", &spec_s]);
    assert_eq!(check.status.code(), Some(0), "{}", stderr(&check));
    assert!(!stderr(&check).contains("warning"), "{}", stderr(&check));
    let sim = fsmc(&[
        "sim",
        &spec_s,
        "--scenario",
        "helix-wide",
        "--airspeed",
        airspeed,
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&sim.stdout)
        .unwrap_or_else(|e| panic!("{plant}: {e}: {}", stderr(&sim)));
    (std::fs::read_to_string(&spec).unwrap(), v)
}

fn assert_flies(plant: &str, v: &serde_json::Value) {
    let rms = v["rms_m"].as_f64().unwrap();
    assert_eq!(v["ok"], true, "{plant}: {}", v["verdict"]);
    assert!(rms <= 2.0, "{plant}: RMS {rms} m");
    assert_eq!(v["limit_violations"], 0, "{plant}");
}

#[test]
fn untuned_specs_fly_the_ideal_helix_for_the_shipped_plants() {
    let cases: [(&str, &[&str], &str); 4] = [
        ("specs/aerosonde_plant.fsmc", &[], "20"),
        // Imported from JSBSim's c172p: its envelope (24.75 .. 67.5 m/s)
        // excludes the scenarios' own 20 m/s, so the flight is built at 45.
        (
            "specs/c172p_plant.fsmc",
            &["--travel", "0.262,0.401,0.279"],
            "45",
        ),
        (
            "specs/ultrastick25e_plant.fsmc",
            &["--travel", "0.436,0.436,0.436"],
            "20",
        ),
        (
            "specs/j3cub_plant.fsmc",
            &["--travel", "0.31,0.14,0.52"],
            "30",
        ),
    ];
    for (plant, extra, v) in cases {
        let dir = temp_dir(
            "init",
            Path::new(plant).file_stem().unwrap().to_str().unwrap(),
        );
        let (text, flight) = init_and_fly(&dir, plant, extra, v);
        assert_flies(plant, &flight);
        // The file says what made it, and every surface number has its rule.
        assert!(
            text.contains(&format!("fsmc {}", env!("CARGO_PKG_VERSION"))),
            "{text}"
        );
        assert!(text.contains(plant), "{text}");
        for key in ["slope ", "gain ", "scale ", "input_filter "] {
            for line in text.lines().filter(|l| l.trim_start().starts_with(key)) {
                assert!(line.contains("//"), "{plant}: no rule on `{line}`");
            }
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}

/// The Ultra Stick made 1.5× heavier, with twice the inertia and surfaces
/// of 60 % the control power: an airframe no rule was chosen with.
#[test]
fn an_untuned_spec_flies_the_ideal_helix_for_a_perturbed_airframe() {
    let mut text = std::fs::read_to_string(root().join("specs/ultrastick25e_plant.fsmc")).unwrap();
    // Scale the number after the token `key` outside comments.
    let scale = |text: &mut String, key: &str, factor: f64| {
        let mut out = String::new();
        let mut found = false;
        for line in text.lines() {
            let (code, comment) = line.split_at(line.find("//").unwrap_or(line.len()));
            let mut tokens: Vec<String> = code.split(' ').map(str::to_string).collect();
            if let Some(i) = tokens.iter().position(|t| t == key) {
                let v: f64 = tokens[i + 1]
                    .parse()
                    .unwrap_or_else(|e| panic!("{key}: {e}"));
                tokens[i + 1] = format!("{}", v * factor);
                found = true;
            }
            out.push_str(&tokens.join(" "));
            out.push_str(comment);
            out.push('\n');
        }
        assert!(found, "{key} not in the plant file");
        *text = out;
    };
    scale(&mut text, "mass", 1.5);
    for j in ["Jx", "Jy", "Jz", "Jxz"] {
        scale(&mut text, j, 2.0);
    }
    for c in [
        "C_L_delta_e",
        "C_D_delta_e",
        "C_m_delta_e",
        "C_Y_delta_a",
        "C_Y_delta_r",
        "C_l_delta_a",
        "C_l_delta_r",
        "C_n_delta_a",
        "C_n_delta_r",
    ] {
        scale(&mut text, c, 0.6);
    }
    // 1.5× the weight needs √1.5 the airspeed at α_max: level from 14 m/s.
    let text = text
        .replace("plant ultrastick25e", "plant heavy_stick")
        .replace("airspeed 12 .. 26 m/s", "airspeed 14 .. 26 m/s");
    let dir = temp_dir("init", "perturbed");
    let plant = dir.join("heavy_stick_plant.fsmc");
    std::fs::write(&plant, text).unwrap();
    let plant = plant.to_string_lossy().into_owned();
    let (_, flight) = init_and_fly(&dir, &plant, &["--travel", "0.436,0.436,0.436"], "20");
    assert_flies(&plant, &flight);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_plants_are_clear_errors() {
    let dir = temp_dir("init", "bad");
    let out = dir.join("x.fsmc").to_string_lossy().into_owned();
    // Missing plant file: the checker's I/O diagnostic, exit 2, no file.
    let missing = fsmc(&["init", "--plant", "no/such_plant.fsmc", "-o", &out]);
    assert_eq!(missing.status.code(), Some(2), "{}", stderr(&missing));
    assert!(
        stderr(&missing).contains("no/such_plant.fsmc"),
        "{}",
        stderr(&missing)
    );
    assert!(!Path::new(&out).exists());
    // An invalid plant: the checker's diagnostics with line and column.
    let aerosonde = std::fs::read_to_string(root().join("specs/aerosonde_plant.fsmc")).unwrap();
    let broken = dir.join("broken_plant.fsmc");
    std::fs::write(&broken, aerosonde.replace("C_m_q -3.6\n", "")).unwrap();
    let invalid = fsmc(&["init", "--plant", broken.to_str().unwrap(), "-o", &out]);
    assert_eq!(invalid.status.code(), Some(1), "{}", stderr(&invalid));
    assert!(stderr(&invalid).contains("E015"), "{}", stderr(&invalid));
    assert!(
        stderr(&invalid).contains("broken_plant.fsmc:"),
        "{}",
        stderr(&invalid)
    );
    // Control power of the wrong sign, and zero.
    let cases: [(&[(&str, &str)], &str); 2] = [
        (
            &[("C_m_delta_e -0.5", "C_m_delta_e 0.5")],
            "pitch control power",
        ),
        (
            &[
                ("C_l_delta_a 0.08", "C_l_delta_a 0"),
                ("C_n_delta_a 0.06", "C_n_delta_a 0"),
            ],
            "roll control power",
        ),
    ];
    for (edits, channel) in cases {
        let text = edits
            .iter()
            .fold(aerosonde.clone(), |t, (a, b)| t.replace(a, b));
        let bad = dir.join("bad_plant.fsmc");
        std::fs::write(&bad, text).unwrap();
        let o = fsmc(&["init", "--plant", bad.to_str().unwrap(), "-o", &out]);
        assert_eq!(o.status.code(), Some(1), "{channel}: {}", stderr(&o));
        assert!(stderr(&o).contains(channel), "{channel}: {}", stderr(&o));
        assert!(!Path::new(&out).exists(), "{channel}");
    }
    // An airspeed outside the envelope is a usage error.
    let fast = fsmc(&[
        "init",
        "--plant",
        "specs/aerosonde_plant.fsmc",
        "-o",
        &out,
        "--airspeed",
        "40",
    ]);
    assert_eq!(fast.status.code(), Some(2), "{}", stderr(&fast));
    assert!(stderr(&fast).contains("envelope"), "{}", stderr(&fast));
    std::fs::remove_dir_all(&dir).ok();
}

/// `fsmc tune` of an init spec: every number it changed says so and keeps
/// its init value and rule; the header no longer says "untuned".
#[test]
fn tuning_an_init_spec_rewrites_the_rules_it_broke() {
    let dir = temp_dir("init", "tuned");
    let spec = dir.join("my_uav.fsmc");
    let tuned = dir.join("my_uav_tuned.fsmc");
    let (spec_s, tuned_s) = (spec.to_str().unwrap(), tuned.to_str().unwrap());
    let init = fsmc(&[
        "init",
        "--plant",
        "specs/aerosonde_plant.fsmc",
        "-o",
        spec_s,
    ]);
    assert_eq!(init.status.code(), Some(0), "{}", stderr(&init));
    let tune = fsmc(&[
        "tune",
        spec_s,
        "--scenario",
        "step",
        "--max-duration",
        "8",
        "--generations",
        "2",
        "--threads",
        "2",
        "--out",
        tuned_s,
    ]);
    assert_eq!(tune.status.code(), Some(0), "{}", stderr(&tune));
    let before = std::fs::read_to_string(&spec).unwrap();
    let after = std::fs::read_to_string(&tuned).unwrap();
    assert!(before.contains("untuned"), "{before}");
    assert!(!after.contains("untuned"), "{after}");
    assert!(after.contains("then tuned by `fsmc tune`"), "{after}");
    // Line by line (the tuner adds its header line): a line whose numbers
    // changed carries `tuned from <its old numbers>; init rule: <its rule>`.
    let mut changed = 0;
    for (b, a) in before.lines().zip(after.lines().skip(1)) {
        let Some((code_b, rule)) = b.split_once("  // ") else {
            continue;
        };
        let code_a = a.split_once("  // ").map_or(a, |(c, _)| c);
        if code_a == code_b {
            assert_eq!(a, b, "an unchanged line keeps its comment");
        } else {
            changed += 1;
            let old: Vec<&str> = code_b
                .split([' ', '(', ','])
                .filter(|t| t.parse::<f64>().is_ok())
                .collect();
            let comment = a.split_once("  // ").map(|(_, c)| c).unwrap_or("");
            assert!(
                comment.starts_with("tuned from ")
                    && comment.ends_with(&format!("; init rule: {rule}")),
                "`{a}` (was `{b}`)"
            );
            assert!(old.iter().any(|o| comment.contains(o)), "`{a}` (was `{b}`)");
        }
    }
    assert!(changed > 5, "only {changed} lines tuned:\n{after}");
    let check = fsmc(&["check", tuned_s]);
    assert_eq!(check.status.code(), Some(0), "{}", stderr(&check));
    std::fs::remove_dir_all(&dir).ok();
}

/// `--switch sign` and `--switch tanh`: the same numbers, another law.
#[test]
fn the_switching_law_can_be_sign_or_tanh() {
    let dir = temp_dir("init", "switch");
    let mut texts = Vec::new();
    for law in ["fuzzy", "tanh", "sign"] {
        let out = dir.join(format!("{law}.fsmc"));
        let o = fsmc(&[
            "init",
            "--plant",
            "specs/ultrastick25e_plant.fsmc",
            "--travel",
            "0.436,0.436,0.436",
            "--switch",
            law,
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{law}: {}", stderr(&o));
        let check = fsmc(&["check", out.to_str().unwrap()]);
        assert_eq!(check.status.code(), Some(0), "{law}: {}", stderr(&check));
        assert!(
            !stderr(&check).contains("warning"),
            "{law}: {}",
            stderr(&check)
        );
        texts.push(std::fs::read_to_string(&out).unwrap());
    }
    let numbers = |t: &str, key: &str| -> Vec<String> {
        t.lines()
            .filter(|l| l.trim_start().starts_with(key))
            .map(|l| {
                l.split_once("  //")
                    .map_or(l, |(c, _)| c)
                    .trim()
                    .to_string()
            })
            .collect()
    };
    for key in ["slope ", "gain ", "input_filter ", "integral", "limits "] {
        assert_eq!(numbers(&texts[0], key), numbers(&texts[2], key), "{key}");
        assert_eq!(numbers(&texts[0], key), numbers(&texts[1], key), "{key}");
    }
    let laws = |t: &str, law: &str| {
        t.lines()
            .filter(|l| l.trim_start().starts_with(law))
            .count()
    };
    assert_eq!(laws(&texts[2], "switch sign"), 6, "{}", texts[2]);
    assert!(!texts[2].contains("rulebase"), "{}", texts[2]);
    assert!(
        texts[2].contains("controller Ultrastick25eSmc"),
        "{}",
        texts[2]
    );
    assert_eq!(laws(&texts[1], "switch tanh(eps "), 6, "{}", texts[1]);
    // tanh's ε is the fuzzy scale.
    let scales: Vec<&str> = texts[0]
        .lines()
        .filter_map(|l| {
            l.split_once("scale ")
                .map(|(_, r)| r.split(')').next().unwrap())
        })
        .collect();
    let eps: Vec<&str> = texts[1]
        .lines()
        .filter_map(|l| {
            l.split_once("eps ")
                .map(|(_, r)| r.split(')').next().unwrap())
        })
        .collect();
    assert_eq!(scales, eps);
    std::fs::remove_dir_all(&dir).ok();
}
