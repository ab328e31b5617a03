//! No input may panic, hang, or be slow to reject: random bytes, mutations
//! and truncations of the shipped specs, and explicit pathological cases.
//! The time bound is a generous guard against hangs, not a benchmark.
use std::path::Path;
use std::time::Duration;

/// CPU time of this thread: what the input costs, whatever else the machine
/// is doing (a wall clock fails these guards on a loaded machine).
#[derive(Clone, Copy)]
struct CpuClock(Duration);

impl CpuClock {
    fn now() -> Self {
        CpuClock(thread_cpu_time())
    }
    fn elapsed(&self) -> Duration {
        thread_cpu_time().saturating_sub(self.0)
    }
}

#[cfg(unix)]
fn thread_cpu_time() -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

#[cfg(not(unix))]
fn thread_cpu_time() -> Duration {
    use std::sync::OnceLock;
    static START: OnceLock<std::time::Instant> = OnceLock::new();
    START.get_or_init(std::time::Instant::now).elapsed()
}

use fsmc_dsl::SourceLoader;
use proptest::prelude::*;

/// Serves the shipped plant file to any include, so mutations of a spec
/// get past the include and exercise the checker.
struct SpecsLoader;

impl SourceLoader for SpecsLoader {
    fn load(&self, path: &str) -> Option<String> {
        let name = Path::new(path).file_name()?.to_str()?;
        std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../specs")
                .join(name),
        )
        .ok()
    }
}

/// The most CPU time any rejection may take.
const GUARD: Duration = Duration::from_secs(1);

/// `text` with the value after `key ` in `surface x { … }` replaced by
/// `value`, so the tests do not depend on the shipped spec's tuned numbers.
fn with_first_value(text: &str, key: &str, value: &str) -> String {
    let surface = text.find("surface x {").expect("surface x");
    let at = surface + text[surface..].find(&format!("{key} ")).expect(key) + key.len() + 1;
    let end = at + text[at..].find(char::is_whitespace).unwrap();
    format!("{}{value}{}", &text[..at], &text[end..])
}

fn spec(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../specs")
            .join(name),
    )
    .unwrap()
}

/// Loads and formats `bytes`; returns whether loading succeeded. Panics
/// (the failure) only if a stage panics or exceeds the guard.
fn exercise(bytes: &[u8]) -> bool {
    let t = CpuClock::now();
    let loaded = fsmc_dsl::load_bytes("specs/fuzz.fsmc", bytes, &SpecsLoader);
    if let Err(r) = &loaded {
        assert!(!r.is_empty(), "an error report must say something");
        let _ = r.render(false);
        let _ = r.render(true);
    }
    if let Ok(text) = std::str::from_utf8(bytes) {
        if let Ok(formatted) = fsmc_dsl::format_str("fuzz.fsmc", text) {
            // Formatting keeps a file parseable and is idempotent.
            let again = fsmc_dsl::format_str("fuzz.fsmc", &formatted);
            assert_eq!(
                again.as_deref().ok(),
                Some(formatted.as_str()),
                "input:\n{text}"
            );
        }
    }
    assert!(t.elapsed() < GUARD, "took {:?}", t.elapsed());
    loaded.is_ok()
}

fn rejects(bytes: &[u8]) {
    assert!(
        !exercise(bytes),
        "expected an error for {:?}",
        String::from_utf8_lossy(&bytes[..bytes.len().min(80)])
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        exercise(&bytes);
    }

    #[test]
    fn random_tokens(words in proptest::collection::vec(prop_oneof![
        Just("controller"), Just("plant"), Just("rulebase"), Just("{"), Just("}"), Just("("), Just(")"),
        Just(","), Just("->"), Just(".."), Just("±"), Just("1"), Just("-0.5"), Just("1/3"), Just("1e999"),
        Just("kg"), Just("m/s"), Just("deg"), Just("x"), Just("surface"), Just("input"), Just("in"),
        Just("tri"), Just("rules"), Just("\"aerosonde_plant.fsmc\""), Just("// c\n"), Just("/*"),
    ], 0..200)) {
        exercise(words.join(" ").as_bytes());
    }

    #[test]
    fn truncated_specs(cut in 0usize..4000, which in 0usize..4) {
        let names = ["aerosonde_fsmc.fsmc", "aerosonde_smc.fsmc", "aerosonde_smc_tanh.fsmc", "aerosonde_plant.fsmc"];
        let text = spec(names[which]);
        let mut cut = cut.min(text.len());
        while !text.is_char_boundary(cut) { cut -= 1; }
        exercise(&text.as_bytes()[..cut]);
    }

    #[test]
    fn mutated_specs(edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..3), 1..8)) {
        let mut bytes = spec("aerosonde_fsmc.fsmc").into_bytes();
        for (at, b, op) in edits {
            if bytes.is_empty() { break; }
            let i = at.index(bytes.len());
            match op {
                0 => bytes[i] = b,
                1 => { bytes.remove(i); }
                _ => bytes.insert(i, b),
            }
        }
        exercise(&bytes);
    }

    #[test]
    fn comments_anywhere_keep_the_model(at in proptest::collection::vec((any::<prop::sample::Index>(), any::<bool>()), 1..12)) {
        // Comments at arbitrary whitespace positions: the spec still loads to
        // the same model, and its canonical form is a fixed point.
        let src = spec("aerosonde_fsmc.fsmc");
        // Spaces outside the spec's own comments.
        let spaces: Vec<usize> = src
            .char_indices()
            .filter(|&(i, c)| c == ' ' && !src[src[..i].rfind('\n').map_or(0, |l| l + 1)..i].contains("//"))
            .map(|(i, _)| i)
            .collect();
        let mut cuts: Vec<(usize, bool)> = at.iter().map(|(i, line)| (spaces[i.index(spaces.len())], *line)).collect();
        cuts.sort();
        let mut text = src.clone();
        for &(pos, line) in cuts.iter().rev() {
            text.insert_str(pos, if line { " // note\n" } else { " /* note */ " });
        }
        let want = fsmc_dsl::load_str("specs/a.fsmc", &src, &SpecsLoader).unwrap().model;
        let got = fsmc_dsl::load_str("specs/a.fsmc", &text, &SpecsLoader).unwrap().model;
        prop_assert_eq!(&got.surfaces, &want.surfaces);
        let formatted = fsmc_dsl::format_str("a.fsmc", &text).unwrap();
        let again = fsmc_dsl::load_str("specs/a.fsmc", &formatted, &SpecsLoader)
            .unwrap_or_else(|r| panic!("{r}\n{formatted}"))
            .model;
        let mut again = again;
        again.source = got.source.clone();
        prop_assert_eq!(&again, &got);
        prop_assert_eq!(fsmc_dsl::format_str("a.fsmc", &formatted).unwrap(), formatted.clone());
        prop_assert_eq!(formatted.matches("note").count(), cuts.len());
    }

    #[test]
    fn mutated_numbers(i in 0usize..200, text in "(-?[0-9]{1,5}(\\.[0-9]{1,3})?(e-?[0-9]{1,4})?|nan|inf|-inf|1/0|0/0)") {
        // Replace the i-th number of the spec by an arbitrary literal.
        let src = spec("aerosonde_fsmc.fsmc");
        let mut count = 0;
        let mut out = String::new();
        let mut rest = src.as_str();
        while let Some(pos) = rest.find(|c: char| c.is_ascii_digit()) {
            let end = rest[pos..].find(|c: char| !(c.is_ascii_digit() || c == '.')).map(|e| pos + e).unwrap_or(rest.len());
            out.push_str(&rest[..pos]);
            out.push_str(if count == i { &text } else { &rest[pos..end] });
            count += 1;
            rest = &rest[end..];
        }
        out.push_str(rest);
        exercise(out.as_bytes());
    }
}

fn codes(bytes: &[u8]) -> Vec<&'static str> {
    let t = CpuClock::now();
    let r = fsmc_dsl::load_bytes("big.fsmc", bytes, &SpecsLoader).unwrap_err();
    assert!(t.elapsed() < GUARD, "took {:?}", t.elapsed());
    r.codes()
}

#[test]
fn ten_megabyte_file() {
    let line = "    surface x { slope 1  gain 60 N  switch sign }\n";
    let mut s = String::from("controller Big {\n");
    while s.len() < 10_000_000 {
        s.push_str(line);
    }
    s.push_str("}\n");
    assert_eq!(codes(s.as_bytes()), ["E007"]);
    assert_eq!(
        fsmc_dsl::format_str("big.fsmc", &s).unwrap_err().codes(),
        ["E007"]
    );
    rejects(s.as_bytes());
    rejects(&vec![b'a'; 10_000_000]);
    rejects(&vec![0xff; 10_000_000]);
}

#[test]
fn file_at_the_size_limit() {
    // Just under the limit the file is parsed and checked, still quickly.
    let line = "    surface x { slope 1  gain 60 N  switch sign }\n";
    let mut s = String::from("controller Big {\n    plant \"aerosonde_plant.fsmc\"\n");
    while s.len() + line.len() + 2 < fsmc_dsl::MAX_FILE_BYTES {
        s.push_str(line);
    }
    s.push_str("}\n");
    let c = codes(s.as_bytes());
    assert!(c.contains(&"E011"), "{c:?}");
    assert!(c.len() <= fsmc_dsl::diagnostics::MAX_DIAGNOSTICS);
    let mut comment = String::from("/*");
    comment.push_str(&"x".repeat(fsmc_dsl::MAX_FILE_BYTES - 10));
    assert_eq!(codes(comment.as_bytes()), ["E001"]); // unterminated block comment
}

#[test]
fn deep_nesting() {
    rejects("{".repeat(100_000).as_bytes());
    let nested = format!(
        "controller C {}{}",
        "{".repeat(100_000),
        "}".repeat(100_000)
    );
    rejects(nested.as_bytes());
    rejects(
        format!(
            "controller C {{ options {{ allocation {} }} }}",
            "(".repeat(100_000)
        )
        .as_bytes(),
    );
}

#[test]
fn huge_and_non_finite_numbers() {
    let base = spec("aerosonde_fsmc.fsmc");
    for bad in [
        "1e999", "1e400", "-1e400", "nan", "NaN", "inf", "-inf", "infinity", "1/0", "0/0",
    ] {
        let text = with_first_value(&base, "gain", bad);
        assert_ne!(text, base);
        rejects(text.as_bytes());
    }
    // Tiny numbers are fine as numbers (and here rejected only by the checks that apply).
    let ok = with_first_value(&base, "slope", "1e-300");
    assert!(exercise(ok.as_bytes()));
}

#[test]
fn invalid_utf8_is_reported() {
    let mut bytes = spec("aerosonde_fsmc.fsmc").into_bytes();
    bytes.insert(40, 0xff);
    let r = fsmc_dsl::load_bytes("x.fsmc", &bytes, &SpecsLoader).unwrap_err();
    assert_eq!(r.codes(), ["E006"]);
    let dir = std::env::temp_dir().join(format!("fsmc-dsl-bad-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.fsmc");
    std::fs::write(&path, &bytes).unwrap();
    let r = fsmc_dsl::load_file(&path).unwrap_err();
    assert_eq!(r.codes(), ["E006"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn shipped_specs_still_load_through_the_fuzz_harness() {
    for name in [
        "aerosonde_fsmc.fsmc",
        "aerosonde_smc.fsmc",
        "aerosonde_smc_tanh.fsmc",
    ] {
        assert!(exercise(spec(name).as_bytes()), "{name}");
    }
}

#[test]
fn expensive_rule_bases_stay_fast() {
    // Worst case for the exact centroid: the maximum number of terms, all
    // overlapping everywhere, so every output term is active at every x.
    let n = fsmc_dsl::check::MAX_TERMS;
    let terms = |p: &str| {
        (0..n)
            .map(|i| {
                format!(
                    "{p}{i} tri(-1, {}, 1)",
                    -1.0 + 2.0 * i as f64 / (n - 1) as f64
                )
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    let rules = (0..n)
        .map(|i| format!("I{i} -> O{i}"))
        .collect::<Vec<_>>()
        .join("  ");
    let rb = format!(
        "rulebase wide {{\n input s in -1 .. 1 {{ {} }}\n output u in -1 .. 1 {{ {} }}\n rules {{ {rules} }}\n defuzzify centroid\n }}\n",
        terms("I"),
        terms("O")
    );
    let base = spec("aerosonde_fsmc.fsmc");
    let text = base.replace(
        "    rulebase seven {",
        &format!("{rb}\n    rulebase seven {{"),
    );
    exercise(text.as_bytes());
    // Many small rule bases up to the size limit.
    let small = "rulebase rNAME { input s in -1 .. 1 { N Z P } output u in -1 .. 1 { N Z P } rules { N -> N  Z -> Z  P -> P } }\n";
    let mut many = String::new();
    let mut i = 0;
    while base.len() + many.len() + small.len() + 16 < fsmc_dsl::MAX_FILE_BYTES {
        many.push_str(&small.replace("NAME", &i.to_string()));
        i += 1;
    }
    let text = base.replace(
        "    rulebase seven {",
        &format!("{many}\n    rulebase seven {{"),
    );
    let t = CpuClock::now();
    let r = fsmc_dsl::load_bytes("many.fsmc", text.as_bytes(), &SpecsLoader).unwrap_err();
    assert!(t.elapsed() < GUARD, "{i} rule bases took {:?}", t.elapsed());
    assert!(r.codes().contains(&"E036"));
    // The most rule bases allowed, each of the expensive kind.
    let wide: String = (0..fsmc_dsl::check::MAX_RULE_BASES - 1)
        .map(|k| rb.replace("wide", &format!("wide{k}")))
        .collect();
    let text = base.replace(
        "    rulebase seven {",
        &format!("{wide}\n    rulebase seven {{"),
    );
    assert!(exercise(text.as_bytes()));
}

// ------------------------------------------------------------ environments

fn env_file(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../specs/env")
            .join(name),
    )
    .unwrap()
}

/// [`exercise`] for environment files: never panics, rejects quickly, and a
/// loaded environment holds only finite values.
fn exercise_env(bytes: &[u8]) -> bool {
    let t = CpuClock::now();
    let loaded = fsmc_dsl::load_environment_bytes("specs/env/fuzz.fsmc", bytes);
    match &loaded {
        Err(r) => {
            assert!(!r.is_empty(), "an error report must say something");
            let _ = r.render(false);
        }
        Ok(l) => {
            let text = format!("{:?}", l.environment);
            assert!(
                !text.contains("NaN") && !text.contains("inf"),
                "non-finite value in a checked environment: {text}"
            );
            let _ = l.environment.summary();
        }
    }
    if let Ok(text) = std::str::from_utf8(bytes) {
        if let Ok(formatted) = fsmc_dsl::format_str("fuzz.fsmc", text) {
            let again = fsmc_dsl::format_str("fuzz.fsmc", &formatted);
            assert_eq!(
                again.as_deref().ok(),
                Some(formatted.as_str()),
                "input:\n{text}"
            );
        }
    }
    assert!(t.elapsed() < GUARD, "took {:?}", t.elapsed());
    loaded.is_ok()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_environments(which in 0usize..3, edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..3), 1..8)) {
        let names = ["ideal.fsmc", "realistic.fsmc", "severe.fsmc"];
        let mut bytes = env_file(names[which]).into_bytes();
        for (at, b, op) in edits {
            if bytes.is_empty() { break; }
            let i = at.index(bytes.len());
            match op {
                0 => bytes[i] = b,
                1 => { bytes.remove(i); }
                _ => bytes.insert(i, b),
            }
        }
        exercise_env(&bytes);
    }

    #[test]
    fn truncated_environments(cut in 0usize..1500, which in 0usize..3) {
        let names = ["ideal.fsmc", "realistic.fsmc", "severe.fsmc"];
        let text = env_file(names[which]);
        let mut cut = cut.min(text.len());
        while !text.is_char_boundary(cut) { cut -= 1; }
        exercise_env(&text.as_bytes()[..cut]);
    }

    #[test]
    fn environment_numbers_replaced(i in 0usize..40, text in "(-?[0-9]{1,5}(\\.[0-9]{1,3})?(e-?[0-9]{1,4})?|nan|inf|-inf|1/0|0/0|1e300|-1e300)") {
        // Any literal in place of the i-th number of severe.fsmc: accepted
        // only within bounds, and never a non-finite value.
        let src = env_file("severe.fsmc");
        let mut count = 0;
        let mut out = String::new();
        let mut rest = src.as_str();
        while let Some(pos) = rest.find(|c: char| c.is_ascii_digit()) {
            let end = rest[pos..].find(|c: char| !(c.is_ascii_digit() || c == '.')).map(|e| pos + e).unwrap_or(rest.len());
            out.push_str(&rest[..pos]);
            out.push_str(if count == i { &text } else { &rest[pos..end] });
            count += 1;
            rest = &rest[end..];
        }
        out.push_str(rest);
        exercise_env(out.as_bytes());
    }

    #[test]
    fn random_environment_tokens(words in proptest::collection::vec(prop_oneof![
        Just("environment"), Just("e"), Just("{"), Just("}"), Just("("), Just(")"), Just(","), Just(".."),
        Just("±"), Just("1"), Just("-0.5"), Just("1e300"), Just("1e999"), Just("Hz"), Just("%"), Just("sample"),
        Just("m/s"), Just("deg"), Just("s"), Just("wind"), Just("steady"), Just("gust"), Just("start"),
        Just("sensors"), Just("position"), Just("bias"), Just("drift"), Just("gauss_markov"), Just("sigma"),
        Just("tau"), Just("actuators"), Just("surfaces"), Just("lag"), Just("rate"), Just("controller"),
        Just("delay"), Just("plant"), Just("additive"), Just("C_L_q"), Just("turbulence"), Just("dryden"),
        Just("light"), Just("direction"), Just("headwind"), Just("// c\n"),
    ], 0..200)) {
        exercise_env(words.join(" ").as_bytes());
    }
}

#[test]
fn absurd_environment_values_are_rejected() {
    let base = env_file("realistic.fsmc");
    for (from, to) in [
        ("position 0.5 m", "position -0.5 m"),  // σ < 0
        ("position 0.5 m", "position 1e300 m"), // absurd
        ("rate 5 rad/s", "rate 0 rad/s"),       // rate ≤ 0
        ("rate 5 rad/s", "rate -5 rad/s"),
        ("lag 0.02 s", "lag -0.02 s"),   // τ < 0
        ("rate 200 Hz", "rate 300 Hz"),  // does not divide 1 kHz
        ("rate 200 Hz", "rate 2000 Hz"), // exceeds it
        ("rate 200 Hz", "rate 1e-300 Hz"),
        ("delay 0 samples", "delay 0.5 samples"),
        ("delay 0 samples", "delay 1e300 samples"),
        ("mass ±10 %", "mass ±100 %"), // −100 % mass
        ("mass ±10 %", "mass -100 .. 0 %"),
        ("steady 0 .. 3 m/s", "steady 0 .. 1e300 m/s"),
        ("max_rms 2 m", "max_rms 0 m"),
        ("max_rms 2 m", "max_rms nan"),
        ("position 0.5 m", "position inf"),
        ("position 0.5 m", "position 1e400 m"),
    ] {
        let text = base.replacen(from, to, 1);
        assert_ne!(text, base, "{from}");
        assert!(!exercise_env(text.as_bytes()), "accepted {to}");
    }
    for name in ["ideal.fsmc", "realistic.fsmc", "severe.fsmc"] {
        assert!(exercise_env(env_file(name).as_bytes()), "{name}");
    }
}

#[test]
fn huge_environment_files_are_rejected_quickly() {
    let mut s = String::from("environment big {\n");
    while s.len() < 10_000_000 {
        s.push_str("    wind { steady 0 .. 3 m/s }\n");
    }
    s.push_str("}\n");
    assert_eq!(
        fsmc_dsl::load_environment_str("big.fsmc", &s)
            .unwrap_err()
            .codes(),
        ["E007"]
    );
    // Just under the limit: parsed and checked, duplicates capped, still fast.
    let mut s = String::from("environment big {\n");
    let line = "    wind { steady 0 .. 3 m/s }\n";
    while s.len() + line.len() + 2 < fsmc_dsl::MAX_FILE_BYTES {
        s.push_str(line);
    }
    s.push_str("}\n");
    let t = CpuClock::now();
    let r = fsmc_dsl::load_environment_str("big.fsmc", &s).unwrap_err();
    assert!(t.elapsed() < GUARD, "took {:?}", t.elapsed());
    assert!(r.codes().iter().all(|c| *c == "E011"));
    assert!(r.len() <= fsmc_dsl::diagnostics::MAX_DIAGNOSTICS);
    rejects(format!("environment e {}", "{".repeat(100_000)).as_bytes());
    assert!(!exercise_env(
        format!(
            "environment e {{ wind {{ turbulence dryden{} }} }}",
            "(".repeat(100_000)
        )
        .as_bytes()
    ));
}

/// E004: a controller name the backends cannot use as a type name (a Rust
/// or C keyword, a primitive type, a C-reserved name) is refused at the name,
/// instead of the emitter falling back to raw tokens.
#[test]
fn controller_name_must_be_a_type_name_in_every_backend() {
    let text = spec("aerosonde_fsmc.fsmc");
    let at = text
        .find("controller AerosondeFsmc")
        .expect("controller line");
    let line = text[..at].matches('\n').count() + 1;
    for bad in ["fn", "struct", "f64", "int", "_Bool", "__fsmc", "Self"] {
        let renamed = text.replacen("controller AerosondeFsmc", &format!("controller {bad}"), 1);
        let r = fsmc_dsl::load_bytes("specs/renamed.fsmc", renamed.as_bytes(), &SpecsLoader)
            .expect_err(bad);
        assert_eq!(r.codes(), ["E004"], "{bad}: {}", r.render(false));
        let shown = r.render(false);
        assert!(
            shown.contains(&format!("specs/renamed.fsmc:{line}:12")),
            "{bad}: {shown}"
        );
    }
    let fine = text.replacen("controller AerosondeFsmc", "controller aerosonde_v2", 1);
    assert!(exercise(fine.as_bytes()));
}
