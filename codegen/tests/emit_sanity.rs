//! The emitted file is valid Rust with the parts a reviewer expects: the
//! `@generated` header with the options, one controller struct with `new`,
//! `reset` and `step`, the `Controller` impl, and no leftover comment markers.
use crate::common;

use fsmc_codegen::{emit, lower};

#[test]
fn emitted_file_parses_and_has_its_parts() {
    let p = lower(&common::aerosonde_fsmc()).unwrap();
    let f = emit::file(&p, &emit::Header::new(&p, "fixture"));
    assert!(!f.contains("__fsmc_comment"), "a comment marker survived");
    assert!(f.contains("@generated"), "no @generated header");
    assert!(
        f.contains("options:"),
        "the header does not name the options"
    );
    let file = syn::parse_file(&f).expect("the emitted file parses as Rust");
    let structs: Vec<String> = file
        .items
        .iter()
        .filter_map(|i| match i {
            syn::Item::Struct(s) => Some(s.ident.to_string()),
            _ => None,
        })
        .collect();
    assert_eq!(structs.len(), 1, "one controller struct: {structs:?}");
    assert_eq!(structs[0], p.name);
    let mut methods = Vec::new();
    let mut controller_impl = false;
    for item in &file.items {
        if let syn::Item::Impl(imp) = item {
            if let Some((_, path, _)) = &imp.trait_ {
                controller_impl |= path
                    .segments
                    .last()
                    .is_some_and(|s| s.ident == "Controller");
            }
            for it in &imp.items {
                if let syn::ImplItem::Fn(m) = it {
                    methods.push(m.sig.ident.to_string());
                }
            }
        }
    }
    assert!(controller_impl, "no `impl Controller`");
    for m in ["new", "reset", "step"] {
        assert!(methods.iter().any(|x| x == m), "no `{m}` in {methods:?}");
    }
}
