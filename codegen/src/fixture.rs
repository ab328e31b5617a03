//! The shipped specs for this crate's unit tests, loaded from `specs/`
//! (Table 3.2 is typed once, in the plant file).
use fsmc_dsl::model::Model;

/// `specs/aerosonde_fsmc.fsmc`: allocation lift, compensate none, filter ω 30,
/// fuzzy switching everywhere.
pub fn aerosonde_fsmc() -> Model {
    spec("aerosonde_fsmc")
}

/// The shipped spec `specs/<stem>.fsmc`.
pub fn spec(stem: &str) -> Model {
    let path = format!("{}/../specs/{stem}.fsmc", env!("CARGO_MANIFEST_DIR"));
    match fsmc_dsl::load_file(std::path::Path::new(&path)) {
        Ok(l) => l.model,
        Err(r) => panic!("{path}:\n{}", r.render(false)),
    }
}
