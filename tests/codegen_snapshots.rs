//! insta snapshots of the generated, prettyplease-formatted code of every
//! shipped controller spec (tests/snapshots/codegen_snapshots__<stem>.snap).
use fsmc_tests::{controller_specs, repo_root};

#[test]
fn generated_code_snapshots() {
    let root = repo_root();
    for (stem, rel) in controller_specs() {
        let model =
            fsmc_codegen::load_spec_at(&root, &rel).unwrap_or_else(|e| panic!("{rel}: {e}"));
        let program = fsmc_codegen::lower(&model).unwrap_or_else(|e| panic!("{rel}: {e}"));
        let code =
            fsmc_codegen::emit::file(&program, &fsmc_codegen::emit::Header::new(&program, &rel));
        insta::with_settings!({ snapshot_path => root.join("tests/snapshots"), prepend_module_to_snapshot => true, omit_expression => true }, {
            insta::assert_snapshot!(stem.clone(), code);
        });
    }
}
