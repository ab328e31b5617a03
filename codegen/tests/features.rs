//! One small spec per feature of the lowering (`tests/features/*.fsmc`: each
//! switching law, each allocation, each compensation, the reference filter
//! against zero derivatives), pinned twice: as the IR listing
//! (`Program`'s `Display`) and as the generated Rust. A change to the law
//! shows up here as a readable diff of the one feature it touches; accept it
//! with `cargo insta review` (or `INSTA_UPDATE=always`) once it is right.
//! The shipped controllers are pinned by `tests/codegen_fresh.rs`.
use std::path::Path;

use fsmc_codegen::{emit, lower, Program};

/// The spec's program; a feature spec must check without warnings. The
/// source is named from the repository root, so no snapshot holds a
/// machine's absolute path.
fn program(path: &Path) -> Program {
    let loaded = fsmc_dsl::load_file(path).unwrap_or_else(|r| panic!("{}", r.render(false)));
    assert!(
        loaded.warnings.is_empty(),
        "{}: {:?}",
        path.display(),
        loaded.warnings.codes()
    );
    let mut model = loaded.model;
    model.source.path = spec_name(path);
    model.source.files = vec![spec_name(path), "specs/aerosonde_plant.fsmc".into()];
    lower(&model).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The spec's path as the header names it (machine-independent).
fn spec_name(path: &Path) -> String {
    format!(
        "codegen/tests/features/{}",
        path.file_name().unwrap().to_string_lossy()
    )
}

#[test]
fn features_as_ir() {
    insta::glob!("features/*.fsmc", |path| {
        insta::assert_snapshot!("ir", program(path).to_string());
    });
}

#[test]
fn features_as_rust() {
    insta::glob!("features/*.fsmc", |path| {
        let p = program(path);
        let file = emit::file(&p, &emit::Header::new(&p, &spec_name(path)));
        // The version and the hash of the spec text are not the feature.
        let code: String = file
            .lines()
            .filter(|l| !l.starts_with("// sha256:") && !l.starts_with("// fsmc:"))
            .map(|l| l.replace(emit::FSMC_VERSION, "<version>") + "\n")
            .collect();
        insta::assert_snapshot!("rust", code);
    });
}
