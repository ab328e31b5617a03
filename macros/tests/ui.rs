//! trybuild UI tests of `controller!`'s errors (tests/ui/*.rs + .stderr).
//!
//! This lives in `fsmc-macros` (not the workspace's `tests/` crate) so that
//! trybuild builds its cases against this crate's dependency graph only —
//! runtime, macros-impl, codegen, dsl — not the CLI and plotters.
//!
//! Pinned for stable .stderr: trybuild builds the cases in its own project
//! directory `<target>/tests/trybuild/fsmc-macros/`, whose
//! `CARGO_MANIFEST_DIR` the macro resolves spec paths against; so this
//! harness first copies the specs of tests/ui/ there, and the cases name them
//! by bare relative file names, which is all the diagnostics show. The I/O
//! message is the Linux one (`No such file or directory (os error 2)`).
//!
//! `#[ignore]`d in the default suite: trybuild compiles the macro's whole
//! dependency graph (syn, pest, …) once more in its own target directory,
//! over two minutes on a cold 2-core machine — more than the rest of the
//! suite's run. `.ci/run` runs it with
//! `cargo test -p fsmc-macros --test ui -- --ignored`.
use std::path::{Path, PathBuf};

fn trybuild_project_dir() -> PathBuf {
    // <target>/<profile>/deps/ui-<hash>
    let exe = std::env::current_exe().unwrap();
    let target = exe.ancestors().nth(3).unwrap().to_path_buf();
    target.join("tests").join("trybuild").join("fsmc-macros")
}

#[test]
#[ignore = "compiles the macro graph again (minutes cold); .ci/run runs it"]
fn macro_errors() {
    let ui = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ui");
    let project = trybuild_project_dir();
    std::fs::create_dir_all(&project).unwrap();
    for e in std::fs::read_dir(&ui).unwrap().flatten() {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "fsmc") {
            std::fs::copy(&p, project.join(p.file_name().unwrap())).unwrap();
        }
    }
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
