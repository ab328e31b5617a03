//! `fsmc import` (docs/fuzzy.md): the hand-written `.fis` and `.fll` files
//! of `tests/import/` become rule-base files that pass fsmc's checks and
//! mean what their source says; every construct fsmc cannot represent is
//! an error naming it and its line.
use std::path::{Path, PathBuf};

use fsmc_dsl::import::import;
use fsmc_dsl::model::{Conjunction, Defuzzifier, RuleBase};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/import")
}

fn imported(file: &str) -> (RuleBase, String) {
    let path = dir().join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let (_, fsmc) = import(file, &text).unwrap_or_else(|r| panic!("{file}: {r}"));
    let loaded = fsmc_dsl::load_rule_base_str(file, &fsmc)
        .unwrap_or_else(|r| panic!("{file}:\n{fsmc}\n{r}"));
    assert!(loaded.warnings.is_empty(), "{}", loaded.warnings);
    (loaded.rule_bases.into_iter().next().unwrap(), fsmc)
}

#[test]
fn every_file_imports_checks_and_is_canonical() {
    let mut n = 0;
    for e in std::fs::read_dir(dir()).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".fis") || name.ends_with(".fll") {
            let (_, text) = imported(&name);
            assert_eq!(
                fsmc_dsl::format_str(&name, &text).unwrap(),
                text,
                "{name} is in canonical form"
            );
            n += 1;
        }
    }
    assert!(n >= 4, "{n} files");
}

/// The FIS lists its terms out of peak order: fsmc sorts them and
/// renumbers the rules, so the table is the PD table clamp(i + j − 3).
#[test]
fn a_fis_table_is_read_in_peak_order() {
    let (rb, text) = imported("pd_table.fis");
    assert_eq!(
        (rb.and, rb.defuzzifier),
        (Conjunction::Min, Defuzzifier::Centroid)
    );
    let names: Vec<&str> = rb.input.terms.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["NB", "NM", "NS", "ZE", "PS", "PM", "PB"]);
    for i in 0..7 {
        for j in 0..7 {
            assert_eq!(rb.rule(i, j), (i + j).saturating_sub(3).min(6));
        }
    }
    assert!(text.contains("MATLAB samples the output Range"), "{text}");
    assert!(text.starts_with("// Imported by fsmc"), "{text}");
}

#[test]
fn sugeno_and_tsk_constants_become_centre_of_average_peaks() {
    let (rb, _) = imported("seven_sugeno.fis");
    assert_eq!(rb.defuzzifier, Defuzzifier::CenterOfAverage);
    for k in 0..=20 {
        let x = -1.0 + k as f64 / 10.0;
        // Identity constants on a complementary partition: F(x) = x.
        assert!((fsmc_dsl::fuzzy::eval(&rb, x) - x).abs() < 1e-6, "F({x})");
    }
    let (tsk, _) = imported("seven_tsk.fll");
    let peaks: Vec<f64> = tsk.output.terms.iter().map(|t| t.b).collect();
    assert_eq!(peaks, [-1.0, -0.8, -0.3, 0.0, 0.3, 0.8, 1.0]);
}

#[test]
fn product_and_from_fll() {
    let (rb, _) = imported("pd_product.fll");
    assert_eq!(rb.and, Conjunction::Product);
    assert_eq!(rb.name, "pd_fll");
}

/// `(file name, text with one bad construct, code, line, words the message names)`.
fn errors() -> Vec<(&'static str, String, &'static str, usize, &'static str)> {
    let fis = std::fs::read_to_string(dir().join("pd_table.fis")).unwrap();
    let fll = std::fs::read_to_string(dir().join("pd_product.fll")).unwrap();
    let line_of =
        |text: &str, needle: &str| text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    let first_rule_fis = line_of(&fis, "[Rules]") + 1;
    let first_rule_fll = line_of(&fll, "rule: ");
    let swap = |text: &str, from: &str, to: &str| text.replacen(from, to, 1);
    let fis_rule = fis.lines().nth(first_rule_fis - 1).unwrap().to_string();
    let fll_rule = fll.lines().nth(first_rule_fll - 1).unwrap().to_string();
    vec![
        (
            "g.fis",
            swap(&fis, "'NB':'trimf'", "'NB':'gaussmf'"),
            "E090",
            line_of(&fis, "'NB':'trimf'"),
            "gaussmf",
        ),
        (
            "g.fis",
            swap(&fis, "NumInputs=2", "NumInputs=3"),
            "E090",
            line_of(&fis, "NumInputs"),
            "3 inputs",
        ),
        (
            "g.fis",
            swap(&fis, "ImpMethod='min'", "ImpMethod='prod'"),
            "E090",
            line_of(&fis, "ImpMethod"),
            "ImpMethod",
        ),
        (
            "g.fis",
            swap(&fis, "DefuzzMethod='centroid'", "DefuzzMethod='bisector'"),
            "E090",
            line_of(&fis, "DefuzzMethod"),
            "bisector",
        ),
        (
            "g.fis",
            swap(&fis, &fis_rule, &fis_rule.replace("(1) : 1", "(1) : 2")),
            "E090",
            first_rule_fis,
            "OR",
        ),
        (
            "g.fis",
            swap(&fis, &fis_rule, &fis_rule.replace("(1)", "(0.5)")),
            "E090",
            first_rule_fis,
            "weight",
        ),
        (
            "g.fis",
            swap(&fis, &fis_rule, &format!("0{}", &fis_rule[1..])),
            "E090",
            first_rule_fis,
            "does not name",
        ),
        (
            "g.fis",
            swap(&fis, &format!("{fis_rule}\n"), ""),
            "E090",
            line_of(&fis, "[Rules]") + 48,
            "48 of 49",
        ),
        (
            "g.fis",
            swap(&fis, "Range=[-1 1]", "Range=[1 -1]"),
            "E091",
            line_of(&fis, "Range="),
            "Range",
        ),
        ("g.fis", "Name='x'\n".to_string(), "E091", 1, "not a FIS"),
        (
            "g.fll",
            swap(&fll, "Triangle", "Gaussian"),
            "E090",
            line_of(&fll, "Triangle"),
            "Gaussian",
        ),
        (
            "g.fll",
            swap(&fll, &fll_rule, &fll_rule.replace(" and ", " or ")),
            "E090",
            first_rule_fll,
            "or",
        ),
        (
            "g.fll",
            swap(
                &fll,
                &fll_rule,
                &fll_rule.replace("s is NB", "s is very NB"),
            ),
            "E090",
            first_rule_fll,
            "very",
        ),
        (
            "g.fll",
            swap(
                &fll,
                "implication: Minimum",
                "implication: AlgebraicProduct",
            ),
            "E090",
            line_of(&fll, "implication"),
            "implication",
        ),
        (
            "g.fll",
            swap(
                &fll,
                "defuzzifier: Centroid 1000",
                "defuzzifier: Bisector 1000",
            ),
            "E090",
            line_of(&fll, "defuzzifier"),
            "Bisector",
        ),
        (
            "g.fll",
            swap(&fll, "Engine: pd_fll", "Engine: pd-fll"),
            "E090",
            1,
            "pd-fll",
        ),
        (
            "g.fll",
            format!(
                "{fll}  rule: {}\n",
                fll_rule.trim().trim_start_matches("rule: ")
            ),
            "E090",
            fll.lines().count() + 1,
            "second rule",
        ),
    ]
}

#[test]
fn what_fsmc_cannot_represent_is_an_error_at_its_line() {
    for (name, text, code, line, words) in errors() {
        let report = match import(name, &text) {
            Ok((_, out)) => panic!("{name} ({words}) imported:\n{out}"),
            Err(r) => r,
        };
        assert_eq!(report.codes(), [code], "{words}: {report}");
        let rendered = report.render(false);
        assert!(
            rendered.contains(&format!("{name}:{line}:")),
            "{words}: expected line {line}\n{rendered}"
        );
        assert!(rendered.contains(words), "{words}:\n{rendered}");
    }
}
