//! Loading the repository's specs for the integration tests (no model is
//! built by hand: Table 3.2 is typed once, in `specs/aerosonde_plant.fsmc`).
#![allow(dead_code)]
use std::path::{Path, PathBuf};

use fsmc_dsl::model::Model;

/// `path` relative to the repository root.
pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

/// The model of a spec file (relative to the repository root); panics with
/// the rendered diagnostics when it does not check.
pub fn load(path: &str) -> Model {
    let p = repo(path);
    match fsmc_dsl::load_file(&p) {
        Ok(l) => l.model,
        Err(r) => panic!("{}:\n{}", p.display(), r.render(false)),
    }
}

/// `specs/aerosonde_fsmc.fsmc`: allocation lift, compensate none, filter ω 30,
/// fuzzy switching from the seven-term rule base everywhere.
pub fn aerosonde_fsmc() -> Model {
    load("specs/aerosonde_fsmc.fsmc")
}
