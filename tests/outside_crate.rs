//! The README's three ways to use a generated controller (macro, `build.rs`
//! `Builder`, checked-in `fsmc gen` file), each built as its own crate
//! *outside* this workspace from the README's own snippets — so a newcomer
//! who copies them gets a crate that compiles.
//!
//! The snippets are the README's `<!-- route NAME: FILE -->` code blocks,
//! written verbatim; the only changes are that each `fsmc-… = "0.1"`
//! requirement becomes a path to this checkout (the crates are not on a
//! registry here) and that each crate's package is named after its folder
//! (see [`unique_name`]). Cargo runs `--offline` with a copy of this workspace's
//! `Cargo.lock`, so dependency versions are the workspace's.
//!
//! Slow only the first time (it compiles the generator's dependencies once
//! more, outside the workspace: 1–3 min on 2 cores), so it is `#[ignore]`d in
//! the default suite and run by `.ci/run` with
//! `cargo test -p fsmc-tests --test outside_crate -- --ignored`. All routes
//! share one target directory under this workspace's target dir
//! (`tests/outside-crate`), kept between runs, so a warm run takes seconds.
//! The crates themselves live under the system temp dir (not inside this
//! workspace, which cargo would otherwise take as their workspace).
//!
//! The `controller!` error cases (`macros/tests/ui/*.rs`, each with the
//! compiler output it must give in a `.stderr` beside it) are built here too,
//! each as a macro-route crate of its own: the same dependency graph as the
//! macro route, so they cost seconds once that route is built.
use std::path::{Path, PathBuf};
use std::process::Command;

use fsmc_tests::repo_root;

/// `(route, file, contents)` of every `<!-- route NAME: FILE -->` block.
fn readme_routes() -> Vec<(String, String, String)> {
    let readme = std::fs::read_to_string(repo_root().join("README.md")).unwrap();
    let mut out = Vec::new();
    let mut lines = readme.lines();
    while let Some(line) = lines.next() {
        let Some(tag) = line
            .trim()
            .strip_prefix("<!-- route ")
            .and_then(|t| t.strip_suffix("-->"))
        else {
            continue;
        };
        let (route, file) = tag.trim().split_once(": ").expect("`route NAME: FILE`");
        let fence = lines.next().expect("a code block after the route tag");
        assert!(
            fence.starts_with("```"),
            "{route} {file}: expected a code block"
        );
        let body: Vec<&str> = lines
            .by_ref()
            .take_while(|l| !l.starts_with("```"))
            .collect();
        out.push((route.to_string(), file.to_string(), body.join("\n") + "\n"));
    }
    out
}

/// This workspace's target directory (where this test binary lives).
fn target_dir() -> PathBuf {
    // <target>/<profile>/deps/outside_crate-<hash>
    let exe = std::env::current_exe().unwrap();
    exe.ancestors().nth(3).unwrap().to_path_buf()
}

/// The `fsmc-… = "0.1"` requirements as paths to this checkout.
fn localise(manifest: &str) -> String {
    let root = repo_root();
    manifest
        .lines()
        .map(|l| {
            let crate_dir = |name: &str| match name {
                "fsmc-macros" => Some("macros"),
                "fsmc-runtime" => Some("runtime"),
                "fsmc-codegen" => Some("codegen"),
                _ => None,
            };
            match l.split_once(" = ") {
                Some((name, req)) if req.starts_with('"') && crate_dir(name).is_some() => {
                    let dir = root.join(crate_dir(name).unwrap());
                    format!("{name} = {{ path = {:?} }}", dir.to_string_lossy())
                }
                _ => l.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// Writes one route's crate into `dir` (README files, localised manifest,
/// the spec and its plant file, the workspace's lock file).
fn write_crate(dir: &Path, route: &str, files: &[(String, String, String)]) {
    std::fs::create_dir_all(dir.join("src")).unwrap();
    std::fs::create_dir_all(dir.join("specs")).unwrap();
    let specs = repo_root().join("specs");
    for f in ["aerosonde_fsmc.fsmc", "aerosonde_plant.fsmc"] {
        std::fs::copy(specs.join(f), dir.join("specs").join(f)).unwrap();
    }
    std::fs::copy(repo_root().join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    for (r, file, body) in files {
        if r != route {
            continue;
        }
        let body = if file == "Cargo.toml" {
            unique_name(&localise(body), dir)
        } else {
            body.clone()
        };
        write_if_changed(&dir.join(file), &body);
    }
}

/// The package named after its folder (`uav` → `uav-macro`, …): the crates
/// share one target directory, and cargo keys a root package's build by its
/// name and version, not its folder, so two crates of one name and manifest
/// would pass for each other (a case that must fail would reuse another
/// crate's successful build).
fn unique_name(manifest: &str, dir: &Path) -> String {
    let folder = dir.file_name().unwrap().to_string_lossy();
    manifest
        .lines()
        .map(|l| match l.strip_prefix("name = ") {
            Some(name) => format!("name = \"{}-{folder}\"", name.trim_matches('"')),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// Keeps mtimes (and so cargo's fingerprints) of unchanged files.
fn write_if_changed(path: &Path, body: &str) {
    if std::fs::read_to_string(path).is_ok_and(|old| old == body) {
        return;
    }
    std::fs::write(path, body).unwrap();
}

/// `cargo build --offline` of the crate in `dir`; (success, stderr).
fn cargo_build(dir: &Path) -> (bool, String) {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(dir)
        .args(["build", "--offline", "--quiet", "--target-dir"])
        .arg(target_dir().join("tests").join("outside-crate"))
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET_DIR")
        .env("CARGO_TERM_COLOR", "never")
        .output()
        .expect("cargo runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A directory for the crates, outside this workspace, stable per checkout
/// (so the shared target dir's fingerprints stay valid between runs).
fn crates_dir() -> PathBuf {
    let root = repo_root().to_string_lossy().into_owned();
    let tag: u64 = root.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    });
    std::env::temp_dir().join(format!("fsmc-outside-crate-{tag:016x}"))
}

#[test]
#[ignore = "builds the README's crates outside the workspace (minutes cold); .ci/run runs it with --ignored"]
fn readme_routes_build_outside_the_workspace() {
    let files = readme_routes();
    let mut routes: Vec<String> = files.iter().map(|(r, ..)| r.clone()).collect();
    routes.dedup();
    assert_eq!(
        routes,
        ["macro", "build", "checked-in"],
        "README route blocks"
    );
    let base = crates_dir();
    for route in &routes {
        let dir = base.join(route);
        write_crate(&dir, route, &files);
        if route == "checked-in" {
            // What `fsmc gen specs/aerosonde_fsmc.fsmc -o src/controller.rs`
            // writes: the checked-in generated file (kept fresh by codegen_fresh).
            let generated =
                std::fs::read_to_string(repo_root().join("generated/aerosonde_fsmc.rs")).unwrap();
            write_if_changed(&dir.join("src/controller.rs"), &generated);
        }
        let (ok, stderr) = cargo_build(&dir);
        assert!(
            ok,
            "route `{route}` ({}) does not build:\n{stderr}",
            dir.display()
        );
    }

    // The build route with an invalid spec: the build fails and shows the
    // rendered diagnostic (Builder's error returned with `?` from main).
    let dir = base.join("build-invalid");
    write_crate(&dir, "build", &files);
    let spec = std::fs::read_to_string(dir.join("specs/aerosonde_fsmc.fsmc")).unwrap();
    write_if_changed(
        &dir.join("specs/aerosonde_fsmc.fsmc"),
        &spec.replacen("switch fuzzy", "switch fuzy", 1),
    );
    let (ok, stderr) = cargo_build(&dir);
    assert!(!ok, "an invalid spec must fail the build");
    assert!(
        stderr.contains("Error: error[E010]: unknown switching law `fuzy`"),
        "the build script's error is the rendered report:\n{stderr}"
    );
    assert!(
        stderr.contains("\n  ┌─ specs/aerosonde_fsmc.fsmc:") || stderr.contains("┌─"),
        "with its source snippet on its own lines:\n{stderr}"
    );
    assert!(
        !stderr.contains("rendered:"),
        "not a Debug struct:\n{stderr}"
    );
}

/// Every `macros/tests/ui/<case>.rs`, built as the `src/lib.rs` of a
/// macro-route crate (with the `.fsmc` files beside the cases at its root,
/// where the macro resolves relative spec paths), fails to compile with the
/// compiler output of `<case>.stderr`, its source path read as `src/lib.rs`.
#[test]
#[ignore = "builds crates outside the workspace (minutes cold); .ci/run runs it with --ignored"]
fn controller_macro_errors_outside_the_workspace() {
    let files = readme_routes();
    let ui = repo_root().join("macros/tests/ui");
    let mut cases: Vec<PathBuf> = std::fs::read_dir(&ui)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "rs"))
        .collect();
    cases.sort();
    assert!(!cases.is_empty(), "no UI cases in {}", ui.display());
    for case in &cases {
        let name = case.file_stem().unwrap().to_string_lossy().into_owned();
        let dir = crates_dir().join(format!("macro-ui-{name}"));
        // The macro route with the case as its `src/lib.rs`, written once (so
        // an unchanged case keeps its mtime and its build stays fresh).
        let source = std::fs::read_to_string(case).unwrap();
        let lib = format!("#![allow(dead_code)]\n{source}");
        let mut case_files = files.clone();
        for (route, file, body) in &mut case_files {
            if route == "macro" && file == "src/lib.rs" {
                *body = lib.clone();
            }
        }
        write_crate(&dir, "macro", &case_files);
        for e in std::fs::read_dir(&ui).unwrap().flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "fsmc") {
                let body = std::fs::read_to_string(&p).unwrap();
                write_if_changed(&dir.join(p.file_name().unwrap()), &body);
            }
        }
        let expected = std::fs::read_to_string(case.with_extension("stderr"))
            .unwrap()
            .replace(&format!("tests/ui/{name}.rs:1:"), "src/lib.rs:2:")
            .replace("\n1 | ", "\n2 | ");
        let (ok, stderr) = cargo_build(&dir);
        // Trailing white space of each line aside (rustc pads blank lines).
        let stderr = trim_lines(&stderr);
        let expected = trim_lines(&expected);
        assert!(!ok, "UI case `{name}` must not compile");
        assert!(
            stderr.contains(expected.trim_end()),
            "UI case `{name}`: the compiler output\n{stderr}\ndoes not contain\n{expected}"
        );
    }
}

fn trim_lines(text: &str) -> String {
    text.lines()
        .map(str::trim_end)
        .collect::<Vec<_>>()
        .join("\n")
}
