//! The shipped FSMC spec for this crate's unit tests, loaded from
//! `specs/aerosonde_fsmc.fsmc` (Table 3.2 is typed once, in the plant file).
use fsmc_dsl::model::Model;

/// `specs/aerosonde_fsmc.fsmc`: allocation lift, compensate none, filter ω 30,
/// fuzzy switching everywhere.
pub fn aerosonde_fsmc() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/aerosonde_fsmc.fsmc");
    match fsmc_dsl::load_file(std::path::Path::new(path)) {
        Ok(l) => l.model,
        Err(r) => panic!("{path}:\n{}", r.render(false)),
    }
}
