//! The `design!` macro: parse → validate → derive → emit (see `docs/DSL.md`).
//!
//! The implementation lives in ordinary modules; [`design`] only converts between
//! `proc_macro` and `proc_macro2` and calls `expand::expand`. Tests reach the same
//! modules by `#[path]`-including them (a proc-macro crate cannot export plain
//! functions), so `expand` is tested as a function.
#![forbid(unsafe_code)]

#[allow(dead_code)]
mod ast;
#[allow(dead_code)]
mod parse;
#[allow(dead_code)]
mod validate;

use proc_macro::TokenStream;

/// Declares an Immersion and Invariance adaptive design; see `docs/DSL.md` and
/// `docs/guide.md`. (Derivation and emission land with iandi-expr's core.)
#[proc_macro]
pub fn design(input: TokenStream) -> TokenStream {
    let (d, mut errors) = parse::parse_design(input.into());
    if errors.is_empty() {
        if let Err(e) = validate::validate(&d) {
            errors = e;
        }
    }
    let mut err = syn::Error::new(
        proc_macro2::Span::call_site(),
        "design!: derivation and code generation are not available yet (waiting for iandi-expr)",
    );
    for e in errors {
        err.combine(e);
    }
    err.to_compile_error().into()
}
