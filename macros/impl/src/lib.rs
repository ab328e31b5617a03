//! `fsmc-macros-impl`: the proc-macro behind `fsmc_macros::controller!`.
//! Use `fsmc-macros`; this crate exists only because a proc-macro crate
//! cannot also export the runtime the generated code needs (see the
//! `fsmc-macros` crate docs). All logic lives in
//! [`fsmc_codegen::macro_expansion_with_runtime`].
use proc_macro::TokenStream;
use syn::parse::{Parse, ParseStream};

/// `runtime_path; "spec.fsmc" [, precision = f32 | f64]`: the path through
/// which the generated code names `fsmc-runtime` (`fsmc_macros::controller!`
/// passes `$crate::runtime`; kept as tokens, since `$crate` is no ordinary
/// path segment), then the spec path and the options.
struct Input {
    runtime: proc_macro2::TokenStream,
    spec: syn::LitStr,
    precision: fsmc_codegen::ir::Precision,
}

impl Parse for Input {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let mut runtime = proc_macro2::TokenStream::new();
        while !input.peek(syn::Token![;]) {
            runtime.extend([input.parse::<proc_macro2::TokenTree>()?]);
        }
        input.parse::<syn::Token![;]>()?;
        let spec = input.parse::<syn::LitStr>()?;
        let mut precision = fsmc_codegen::ir::Precision::F64;
        while !input.is_empty() {
            input.parse::<syn::Token![,]>()?;
            if input.is_empty() {
                break;
            }
            let key = input.parse::<syn::Ident>().map_err(|e| {
                syn::Error::new(e.span(), "expected an option: `precision = f32` or `f64`")
            })?;
            if key != "precision" {
                return Err(syn::Error::new(
                    key.span(),
                    format!("unknown option `{key}`: the one option is `precision = f32` or `f64`"),
                ));
            }
            input.parse::<syn::Token![=]>()?;
            let value = input.parse::<syn::Ident>()?;
            precision = fsmc_codegen::ir::Precision::from_name(&value.to_string()).ok_or_else(|| {
                syn::Error::new(
                    value.span(),
                    format!("unknown precision `{value}`: expected `f32` or `f64` (docs/precision.md)"),
                )
            })?;
        }
        Ok(Input {
            runtime,
            spec,
            precision,
        })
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
    fsmc_codegen::macro_expansion_in(
        std::path::Path::new(&dir),
        &input.spec.value(),
        input.runtime,
        input.precision,
    )
    .into()
}
