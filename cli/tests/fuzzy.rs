//! `fsmc eval` and `fsmc import` (docs/fuzzy.md): output, files and exit
//! codes (0 ok, 1 invalid input, 2 usage or I/O error).

use crate::common;
use common::{fsmc, root};

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn eval_prints_17_significant_digits_per_point() {
    let out = fsmc(&[
        "eval",
        "specs/aerosonde_fsmc.fsmc",
        "--at",
        "0.5",
        "--at",
        "-2",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    // The shipped rule base is exactly sat (W002): F(0.5) = 0.5, F(−2) = −1 (clamped).
    assert_eq!(text(&out.stdout), "seven(0.5) = 0.5\nseven(-2) = -1\n");
    let two = "dsl/tests/golden/ok_two_input.fsmc";
    let out = fsmc(&["eval", two, "--rulebase", "pd_rules", "--at", "0.5,-1"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    // Midway between the peaks PS, PM of s and N, Z of ds, product AND:
    // ¼ (NS + PS + ZE + PM) = 1/6, printed with 17 significant digits.
    let stdout = text(&out.stdout);
    let value: f64 = stdout
        .trim()
        .strip_prefix("pd_rules(0.5, -1) = ")
        .unwrap()
        .parse()
        .unwrap();
    assert!((value - 1.0 / 6.0).abs() < 1e-15, "{stdout}");
    assert_eq!(
        stdout.trim().len() - "pd_rules(0.5, -1) = 0.".len(),
        17,
        "{stdout}"
    );
}

#[test]
fn eval_says_what_is_wrong() {
    let two = "dsl/tests/golden/ok_two_input.fsmc";
    for (args, words) in [
        (
            vec!["eval", two, "--at", "0.5,0"],
            "say which with --rulebase",
        ),
        (
            vec!["eval", two, "--rulebase", "pdx", "--at", "0"],
            "no rule base `pdx`",
        ),
        (
            vec!["eval", two, "--rulebase", "pd", "--at", "0.5"],
            "has two inputs",
        ),
        (
            vec!["eval", two, "--rulebase", "pd", "--at", "0.5,x"],
            "`x` is not a number",
        ),
        (
            vec!["eval", "specs/aerosonde_fsmc.fsmc", "--at", "0.5,1"],
            "has one input",
        ),
        (
            vec!["eval", "no_such_file.fsmc", "--at", "0"],
            "cannot read",
        ),
    ] {
        let out = fsmc(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            text(&out.stderr).contains(words),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
}

#[test]
fn import_writes_a_rule_base_file_that_check_and_eval_read() {
    let dir = std::env::temp_dir().join(format!("fsmc-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out_file = dir.join("pd.fsmc");
    let out = fsmc(&[
        "import",
        "dsl/tests/import/pd_table.fis",
        "-o",
        out_file.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let written = std::fs::read_to_string(&out_file).unwrap();
    assert!(written.contains("rulebase pd_table {"), "{written}");
    let out = fsmc(&["check", out_file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("pd_table: s (7 terms) × ds (7 terms), and min"),
        "{}",
        text(&out.stdout)
    );
    let out = fsmc(&["eval", out_file.to_str().unwrap(), "--at", "0,0"]);
    assert_eq!(text(&out.stdout), "pd_table(0, 0) = 0\n");
    // To standard output without -o.
    let out = fsmc(&["import", "dsl/tests/import/seven_tsk.fll"]);
    assert_eq!(out.status.code(), Some(0));
    assert!(text(&out.stdout).contains("defuzzify center_of_average"));
    // An unsupported construct: exit 1, the diagnostic at its line, no file.
    let bad = dir.join("bad.fis");
    let fis = std::fs::read_to_string(root().join("dsl/tests/import/pd_table.fis")).unwrap();
    std::fs::write(&bad, fis.replace("'NB':'trimf'", "'NB':'trapmf'")).unwrap();
    let bad_out = dir.join("bad.fsmc");
    let out = fsmc(&[
        "import",
        bad.to_str().unwrap(),
        "-o",
        bad_out.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("error[E090]: membership function `trapmf`"),
        "{}",
        text(&out.stderr)
    );
    assert!(!bad_out.exists());
    let out = fsmc(&["import", "no_such.fis"]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}
