use fsmc_codegen::{emit, fixture, lower};

#[test]
fn print_fixture_file() {
    let p = lower(&fixture::aerosonde_fsmc()).unwrap();
    let f = emit::file(&p, &emit::Header::new(&p, "fixture"));
    assert!(!f.contains("__fsmc_comment"), "a comment marker survived");
    std::fs::write(std::env::temp_dir().join("fixture_gen.rs"), &f).unwrap();
}
