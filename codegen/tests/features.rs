//! One small spec per feature of the lowering (`tests/features/*.fsmc`: each
//! switching law, each allocation, each compensation, the reference filter
//! against zero derivatives), pinned twice: as the IR listing
//! (`Program`'s `Display`) and as the generated Rust. A change to the law
//! shows up here as a readable diff of the one feature it touches; accept it
//! with `cargo insta review` (or `INSTA_UPDATE=always`) once it is right.
//! The shipped controllers are pinned by `tests/codegen_fresh.rs`.
use std::path::Path;

use fsmc_codegen::ir::Precision;
use fsmc_codegen::lower::lower_in;
use fsmc_codegen::{emit, Program};

/// The spec's program; a feature spec must check without warnings. The
/// source is named from the repository root, so no snapshot holds a
/// machine's absolute path.
fn program(path: &Path) -> Program {
    program_in(path, Precision::F64)
}

/// [`program`] in `precision`.
fn program_in(path: &Path, precision: Precision) -> Program {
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
    lower_in(&model, precision).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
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
        insta::assert_snapshot!("rust", rust(path, Precision::F64));
    });
}

/// The f32 Rust of one spec per allocation (thesis with the centroid
/// kernel, lift) and of the tanh law: f32 types and literals, `math32`.
#[test]
fn features_as_rust_f32() {
    insta::glob!(
        "features/{allocation_lift,law_fuzzy_centroid,law_tanh}.fsmc",
        |path| {
            insta::assert_snapshot!("rust_f32", rust(path, Precision::F32));
        }
    );
}

/// The generated file, its version and the hash of the spec text (which are
/// not the feature) redacted.
fn rust(path: &Path, precision: Precision) -> String {
    let p = program_in(path, precision);
    let file = emit::file(&p, &emit::Header::new(&p, &spec_name(path)));
    file.lines()
        .filter(|l| !l.starts_with("// sha256:") && !l.starts_with("// fsmc:"))
        .map(|l| l.replace(emit::FSMC_VERSION, "<version>") + "\n")
        .collect()
}
