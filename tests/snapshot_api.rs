//! The snapshot API for users' specs (`fsmc_codegen::snapshot`,
//! `fsmc::snapshot`): the canonical cases cover every rule-base region and
//! the hold path; a cosmetic change (comment, formatting, fsmc version)
//! leaves the snapshots unchanged; a one-ulp change of a gain changes the
//! behavioural one.
use std::path::PathBuf;

use fsmc_codegen::snapshot::{self, Behaviour, CodeOptions};
use fsmc_codegen::Interpreted;
use fsmc_dsl::model::Model;
use fsmc_runtime::Channel;
use fsmc_tests::{controller_specs, repo_root};

fn load(rel: &str) -> Model {
    fsmc_codegen::load_spec_at(&repo_root(), rel).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

fn measure(model: &Model) -> Behaviour {
    let point = fsmc::snapshot::operating_point(model).expect("trim");
    let mut c = Interpreted::new(model).expect("lowers");
    Behaviour::measure(model, &point, &mut c)
}

/// `text` written as `specs/<name>` in a scratch copy of `specs/` (so the
/// plant include resolves and the spec path is the shipped one), loaded.
fn load_variant(tag: &str, name: &str, text: &str) -> Model {
    let dir = scratch(tag);
    std::fs::write(dir.join("specs").join(name), text).unwrap();
    let m = fsmc_codegen::load_spec_at(&dir, &format!("specs/{name}"))
        .unwrap_or_else(|e| panic!("{tag}: {e}"));
    let _ = std::fs::remove_dir_all(&dir);
    m
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fsmc-snapshot-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(dir.join("specs")).unwrap();
    std::fs::copy(
        repo_root().join("specs/aerosonde_plant.fsmc"),
        dir.join("specs/aerosonde_plant.fsmc"),
    )
    .unwrap();
    dir
}

fn spec_text(rel: &str) -> String {
    std::fs::read_to_string(repo_root().join(rel)).unwrap()
}

fn check_coverage(label: &str, model: &Model, b: &Behaviour) {
    let cov = b.coverage();
    for c in Channel::ALL {
        let (_, regions) = snapshot::regions(&model.surface(c).law);
        for r in &regions {
            let hit = cov
                .iter()
                .find(|k| k.channel == c && k.region == r.label)
                .unwrap_or_else(|| panic!("{label}: no case for {}.{}", c.name(), r.label));
            assert!(
                hit.reached && r.contains(hit.x),
                "{label}: {}.{} reached x = {}",
                c.name(),
                r.label,
                hit.x
            );
        }
    }
    assert!(cov.iter().all(|k| k.reached), "{label}: {cov:?}");
    // The hold path: NaN after a good step returns that step's command, held;
    // NaN straight after reset returns the initial command, held.
    let base = *b.command("base").unwrap();
    assert!(!base.held);
    let held = *b.command("hold.nan_airspeed").unwrap();
    assert!(held.held, "{label}");
    assert_eq!(
        fsmc_runtime::Command {
            held: false,
            ..held
        },
        base,
        "{label}"
    );
    let first = b.command("hold.nan_reference").unwrap();
    assert!(first.held, "{label}");
    // Every other case flew the control law.
    for (case, cmd) in b.cases.iter().zip(&b.commands) {
        assert_eq!(
            cmd.held,
            case.id.starts_with("hold."),
            "{label}: {}",
            case.id
        );
    }
}

#[test]
fn canonical_cases_cover_every_region_and_the_hold_path() {
    for (stem, rel) in controller_specs() {
        let model = load(&rel);
        let b = measure(&model);
        check_coverage(&stem, &model, &b);
    }
}

/// A rule base that is not the identity (uneven terms, centroid), and the
/// sat law, which no shipped spec uses (edited into the perfect-world FSMC
/// spec of `cli/tests/data`, whose one-line surfaces are easy to edit).
#[test]
fn coverage_follows_the_spec_rule_bases_and_laws() {
    let text = spec_text("cli/tests/data/perfect_world_fsmc.fsmc")
        .replace(
            "rulebase seven {",
            "rulebase five {\n        input s in -2 .. 2 { NB tri(-3, -2, -0.5) NS tri(-2, -0.5, 0) ZE tri(-0.5, 0, 0.5) PS tri(0, 0.5, 2) PB tri(0.5, 2, 3) }\n        output u in -1 .. 1 { NB tri(-1.6, -1, -0.4) NS tri(-1, -0.4, 0) ZE tri(-0.4, 0, 0.4) PS tri(0, 0.4, 1) PB tri(0.4, 1, 1.6) }\n        rules { NB -> NB  NS -> NS  ZE -> ZE  PS -> PS  PB -> PB }\n        defuzzify centroid\n    }\n    rulebase seven {",
        )
        .replace(
            "surface roll { slope 10  gain 2 rad  switch fuzzy(seven, scale 0.5 rad/s) }",
            "surface roll { slope 10  gain 2 rad  switch fuzzy(five, scale 0.5 rad/s) }",
        )
        .replace(
            "surface x { slope 0.8  gain 40 N  switch fuzzy(seven, scale 1 m/s) }",
            "surface x { slope 0.8  gain 40 N  switch sat(width 2 m/s) }",
        );
    let model = load_variant("laws", "aerosonde_fsmc.fsmc", &text);
    let (_, roll) = snapshot::regions(&model.surface(Channel::Roll).law);
    let labels: Vec<&str> = roll.iter().map(|r| r.label.as_str()).collect();
    assert_eq!(
        labels,
        ["<NB", "NB..NS", "NS..ZE", "ZE..PS", "PS..PB", ">PB"],
        "{roll:?}"
    );
    let (w, x) = snapshot::regions(&model.surface(Channel::X).law);
    assert_eq!(w, 2.0);
    assert_eq!(x.len(), 4);
    check_coverage("laws", &model, &measure(&model));
}

#[test]
fn cosmetic_changes_leave_the_snapshots_unchanged() {
    let rel = "specs/aerosonde_fsmc.fsmc";
    let original = load(rel);
    let text = spec_text(rel);
    let commented = format!(
        "// A reviewer's note at the top.\n\n{}",
        text.replace(
            "    options {",
            "    // tuned on the full plant\n\n    options {"
        )
        .replace("slope 0.8  gain 40 N", "slope   0.8    gain  40 N")
    );
    // `fsmc fmt` of the commented, badly spaced variant.
    let formatted = fsmc_dsl::format_str(rel, &commented).expect("formats");
    assert_ne!(formatted, commented, "fmt changed nothing");
    let code0 = fsmc::snapshot::code(&original).unwrap();
    let behaviour0 = fsmc::snapshot::behaviour_of_spec(&original).unwrap();
    assert!(
        code0.contains(snapshot::VERSION_PLACEHOLDER) && code0.contains(snapshot::HASH_PLACEHOLDER)
    );
    for (tag, variant) in [("commented", commented), ("formatted", formatted)] {
        assert_ne!(variant, text, "{tag}: not a change");
        let model = load_variant(tag, "aerosonde_fsmc.fsmc", &variant);
        if tag == "commented" {
            assert_ne!(model.source.hash, original.source.hash, "{tag}");
        }
        assert_eq!(fsmc::snapshot::code(&model).unwrap(), code0, "{tag}: code");
        assert_eq!(
            fsmc::snapshot::behaviour_of_spec(&model).unwrap(),
            behaviour0,
            "{tag}: behaviour"
        );
    }

    // A version bump: the unredacted header changes, the redacted one does not.
    let program = fsmc_codegen::lower(&original).unwrap();
    let keep = CodeOptions {
        redact_version: false,
        ..CodeOptions::default()
    };
    let raw = snapshot::code(&program, &keep);
    let v = fsmc_codegen::emit::FSMC_VERSION;
    assert!(raw.contains(&format!("fsmc {v}")));
    let header_end = raw.find("\n\n").unwrap();
    let bumped = format!(
        "{}{}",
        raw[..header_end].replace(v, "98.7.6"),
        &raw[header_end..]
    );
    assert_ne!(bumped, raw);
    assert_eq!(snapshot::redact_version(&bumped, "98.7.6"), code0);
    assert_eq!(snapshot::redact_version(&raw, v), code0);
    // Only whole versions are redacted.
    assert_eq!(
        snapshot::redact_version("// fsmc 10.1.0 and 0.1.0.1 and 0.1.0.\nx", "0.1.0"),
        "// fsmc 10.1.0 and 0.1.0.1 and <version>.\nx"
    );
}

#[test]
fn an_absolute_spec_path_does_not_reach_the_snapshot() {
    let abs = repo_root().join("specs/aerosonde_fsmc.fsmc");
    let model = fsmc_codegen::load_spec(&abs).unwrap();
    let code = fsmc::snapshot::code(&model).unwrap();
    let root = repo_root();
    assert!(!code.contains(&*root.to_string_lossy()), "{code}");
    assert!(code.contains("`aerosonde_fsmc.fsmc`"));
    let named = snapshot::code(
        &fsmc_codegen::lower(&model).unwrap(),
        &CodeOptions {
            spec_path: Some("specs/aerosonde_fsmc.fsmc".into()),
            ..CodeOptions::default()
        },
    );
    assert_eq!(
        named,
        fsmc::snapshot::code(&load("specs/aerosonde_fsmc.fsmc")).unwrap()
    );
}

fn one_ulp_up(v: f64) -> f64 {
    // Away from zero by one ulp, whatever the sign.
    f64::from_bits(v.to_bits() + 1)
}

#[test]
fn one_ulp_of_any_gain_or_slope_changes_the_behaviour() {
    for rel in ["specs/aerosonde_fsmc.fsmc", "specs/aerosonde_smc_tanh.fsmc"] {
        let model = load(rel);
        let base = measure(&model).to_string();
        for c in Channel::ALL {
            for what in ["gain", "slope"] {
                let mut m = model.clone();
                let s = &mut m.surfaces[c as usize];
                if what == "gain" {
                    s.gain = one_ulp_up(s.gain);
                } else {
                    s.slope = one_ulp_up(s.slope);
                }
                let changed = measure(&m).to_string();
                assert_ne!(changed, base, "{rel}: one ulp of {} {what}", c.name());
            }
        }
    }
}

#[test]
fn behaviour_is_the_same_for_interpreter_and_generated_code() {
    // The generated AerosondeFsmc (checked-in file) and the interpreter give
    // the same table: the fingerprint pins what the compiled code does.
    mod generated {
        include!("../generated/aerosonde_fsmc.rs");
    }
    let model = load("specs/aerosonde_fsmc.fsmc");
    let mut compiled = generated::AerosondeFsmc::new();
    let a = fsmc::snapshot::behaviour(&model, &mut compiled).unwrap();
    let b = fsmc::snapshot::behaviour_of_spec(&model).unwrap();
    assert_eq!(a, b);
}
