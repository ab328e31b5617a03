//! `fsmc-macros-impl`: the proc-macro behind `fsmc_macros::controller!`.
//! Use `fsmc-macros`; this crate exists only because a proc-macro crate
//! cannot also export the runtime the generated code needs (see the
//! `fsmc-macros` crate docs). All logic lives in
//! [`fsmc_codegen::macro_expansion_with_runtime`].
use proc_macro::TokenStream;
use syn::parse::{Parse, ParseStream};

/// `runtime_path; "spec.fsmc"`: the path through which the generated code
/// names `fsmc-runtime` (`fsmc_macros::controller!` passes
/// `$crate::runtime`; kept as tokens, since `$crate` is no ordinary path
/// segment), then the spec path.
struct Input {
    runtime: proc_macro2::TokenStream,
    spec: syn::LitStr,
}

impl Parse for Input {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let mut runtime = proc_macro2::TokenStream::new();
        while !input.peek(syn::Token![;]) {
            runtime.extend([input.parse::<proc_macro2::TokenTree>()?]);
        }
        input.parse::<syn::Token![;]>()?;
        let spec = input.parse::<syn::LitStr>()?;
        if !input.is_empty() {
            return Err(input.error("expected only the spec path, a string literal"));
        }
        Ok(Input { runtime, spec })
    }
}

/// Expands to the controller struct generated from a `.fsmc` spec, naming
/// the runtime through the given path. Called by `fsmc_macros::controller!`.
#[doc(hidden)]
#[proc_macro]
pub fn controller_with_runtime(input: TokenStream) -> TokenStream {
    let input = match syn::parse::<Input>(input) {
        Ok(i) => i,
        Err(e) => return e.to_compile_error().into(),
    };
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default();
    fsmc_codegen::macro_expansion_with_runtime(
        std::path::Path::new(&dir),
        &input.spec.value(),
        input.runtime,
    )
    .into()
}
