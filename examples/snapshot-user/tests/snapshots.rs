//! Snapshot tests of this crate's controller (insta; the `.snap` files in
//! `tests/snapshots/` are committed). After changing the spec, the plant file
//! or the fsmc version:
//!
//! ```sh
//! cargo test -p snapshot-user          # a change fails and writes tests/snapshots/*.snap.new
//! cargo insta review                   # look at each diff, accept or reject it
//! INSTA_UPDATE=always cargo test -p snapshot-user   # or accept them all
//! ```
use std::path::Path;

use snapshot_user::MyUav;

const SPEC: &str = "specs/my_uav.fsmc";

/// What the controller *is*: the generated code (fsmc version and spec hash
/// redacted, so an fsmc release or a comment in the spec changes nothing).
#[test]
fn generated_code() {
    let model = fsmc::snapshot::load_spec(Path::new(env!("CARGO_MANIFEST_DIR")), SPEC)
        .unwrap_or_else(|e| panic!("{e}"));
    insta::assert_snapshot!("code", fsmc::snapshot::code(&model).unwrap());
}

/// What it *does*: commands and surfaces of the macro-compiled `MyUav` on
/// the canonical cases, and short closed-loop figures on the reference plant.
#[test]
fn behaviour() {
    let model = fsmc::snapshot::load_spec(Path::new(env!("CARGO_MANIFEST_DIR")), SPEC)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut controller = MyUav::new();
    insta::assert_snapshot!(
        "behaviour",
        fsmc::snapshot::behaviour(&model, &mut controller).unwrap()
    );
}
