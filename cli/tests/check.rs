//! `fsmc check` / `fsmc fmt` exit codes and output: 0 valid, 1 invalid spec,
//! 2 usage or I/O error.

use crate::common;
use common::{fsmc, root};

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn shipped_specs_check_with_a_summary() {
    let out = fsmc(&[
        "check",
        "specs/aerosonde_fsmc.fsmc",
        "specs/aerosonde_smc.fsmc",
        "specs/aerosonde_smc_tanh.fsmc",
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}\n{}",
        text(&out.stderr)
    );
    for name in ["AerosondeFsmc", "AerosondeSmc", "AerosondeSmcTanh"] {
        assert!(stdout.contains(&format!("controller {name} ✓")), "{stdout}");
    }
    // Reachability rule per channel, with the envelope's ends.
    assert!(
        stdout.contains("roll     fuzzy(seven, scale 2.085 rad/s)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("g = +14.9857 … +93.6609 1/s² ⇒ k > 0  ✓ k = 0.3173 rad"),
        "{stdout}"
    );
    assert!(stdout.contains("⇒ k < 0  ✓ k = -0.6287 rad"), "{stdout}");
    assert!(stdout.contains("tanh(eps 1.458 m/s)"), "{stdout}");
    // The surface and actuator features of the summary.
    for line in [
        "rate limits: aileron 5 rad/s, elevator 5 rad/s, rudder 5 rad/s",
        "integral c_i = 8 1/s², |c_i ∫e| ≤ 1.845 rad/s",
        "input filter ω = 8.499 rad/s",
        "flight_path air, allocation_filter 7.801 rad/s",
    ] {
        assert!(stdout.contains(line), "no `{line}` in\n{stdout}");
    }
    // The FSMC's rule base is exactly sat, acknowledged with `allow W002`:
    // the shipped specs check clean.
    let stderr = text(&out.stderr);
    assert!(stderr.is_empty(), "{stderr}");
}

#[test]
fn lint_is_a_warning_not_an_error() {
    // The same rule base without `allow W002`: a warning, exit 0.
    let out = fsmc(&["check", "dsl/tests/golden/W002_fuzzy_is_sat.fsmc"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    assert!(stderr.contains("warning[W002]"), "{stderr}");
    assert!(
        !stderr.contains('\u{1b}'),
        "no colour when stderr is not a terminal"
    );
}

#[test]
fn invalid_spec_exits_1_with_diagnostics() {
    let out = fsmc(&["check", "dsl/tests/golden/E042_wrong_gain_sign.fsmc"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(stderr.contains("error[E042]"), "{stderr}");
    assert!(
        stderr.contains("dsl/tests/golden/E042_wrong_gain_sign.fsmc:17:35"),
        "{stderr}"
    );
    assert!(out.stdout.is_empty());
}

#[test]
fn one_invalid_among_valid_exits_1() {
    let out = fsmc(&[
        "check",
        "specs/aerosonde_smc.fsmc",
        "dsl/tests/golden/E041_slope_not_positive.fsmc",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stdout).contains("AerosondeSmc"));
}

#[test]
fn missing_file_exits_2() {
    let out = fsmc(&[
        "check",
        "specs/aerosonde_fsmc.fsmc",
        "specs/no_such_spec.fsmc",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("error[E000]: cannot read `specs/no_such_spec.fsmc`"));
    let out = fsmc(&["fmt", "specs/no_such_spec.fsmc"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn usage_error_exits_2() {
    assert_eq!(fsmc(&["check"]).status.code(), Some(2));
    assert_eq!(
        fsmc(&["check", "--no-such-flag", "x.fsmc"]).status.code(),
        Some(2)
    );
}

#[test]
fn fmt_prints_the_canonical_form() {
    let out = fsmc(&["fmt", "specs/aerosonde_fsmc.fsmc"]);
    assert_eq!(out.status.code(), Some(0));
    let want = std::fs::read_to_string(root().join("specs/aerosonde_fsmc.fsmc")).unwrap();
    assert_eq!(text(&out.stdout), want);
    assert_eq!(
        fsmc(&["fmt", "--check", "specs/aerosonde_plant.fsmc"])
            .status
            .code(),
        Some(0)
    );
    let out = fsmc(&["fmt", "dsl/tests/golden/E001_unclosed_block.fsmc"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("error[E001]"));
}

#[test]
fn plant_files_check_on_their_own() {
    let out = fsmc(&["check", "specs/aerosonde_plant.fsmc"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("plant aerosonde ✓"), "{stdout}");
    assert!(
        stdout.contains("roll     g = +14.9857 … +93.6609 1/s² ⇒ k > 0"),
        "{stdout}"
    );
    let out = fsmc(&[
        "check",
        "dsl/tests/golden/common/plant_E051_not_positive.fsmc",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("error[E051]"));
}

#[test]
fn environment_files_check_on_their_own() {
    let out = fsmc(&[
        "check",
        "specs/env/ideal.fsmc",
        "specs/env/realistic.fsmc",
        "specs/env/severe.fsmc",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("specs/env/realistic.fsmc: environment realistic ✓"),
        "{stdout}"
    );
    assert!(
        stdout.contains("controller: 100 Hz (every 10 plant steps), delay 1 sample(s)"),
        "{stdout}"
    );
    let out = fsmc(&["check", "dsl/tests/golden/many_errors_env.fsmc"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("error[E064]") && stderr.contains("error[E060]"),
        "{stderr}"
    );
    assert_eq!(
        fsmc(&["fmt", "--check", "specs/env/severe.fsmc"])
            .status
            .code(),
        Some(0)
    );
}
