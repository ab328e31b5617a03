//! `fsmc-macros`: thin proc-macro front of `fsmc-codegen`.
//!
//! ```ignore
//! fsmc_macros::controller!("specs/aerosonde_fsmc.fsmc");
//! let mut c = AerosondeFsmc::new();
//! ```
//! The path is relative to the calling crate's `CARGO_MANIFEST_DIR`. The
//! expansion `include_str!`s every file read, so cargo rebuilds when the spec
//! or its plant file changes; an invalid spec becomes `compile_error!`
//! carrying the rendered diagnostic. All logic lives in
//! [`fsmc_codegen::macro_expansion`].
use proc_macro::TokenStream;

/// Expands to the controller struct generated from a `.fsmc` spec.
#[proc_macro]
pub fn controller(input: TokenStream) -> TokenStream {
    let lit = match syn::parse::<syn::LitStr>(input) {
        Ok(l) => l,
        Err(e) => return e.to_compile_error().into(),
    };
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default();
    fsmc_codegen::macro_expansion(std::path::Path::new(&dir), &lit.value()).into()
}
