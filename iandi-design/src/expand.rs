//! The whole pipeline as plain functions: the expansion `design!` performs, and
//! the derivation alone — on a token stream or on a block body given as text —
//! for tools that run at run time (the command line, exporters, tests).

use crate::ast::Design;
use crate::derive::Derived;
use proc_macro2::{Span, TokenStream};

/// Expands a `design!` block: generated code, or `compile_error!`s carrying every
/// error found (with spans). Never panics.
pub fn expand(input: TokenStream) -> TokenStream {
    match try_expand(input) {
        Ok(ts) => ts,
        Err(errors) => combine(errors).to_compile_error(),
    }
}

/// [`expand`] with the path of the runtime for a block that names none
/// (`crate = path;` wins): what `design!` passes after reading the caller's
/// manifest.
pub fn expand_with_runtime(input: TokenStream, runtime: TokenStream) -> TokenStream {
    match derive_tokens(input) {
        Ok((mut design, derived)) => {
            design.krate.get_or_insert(runtime);
            crate::emit::emit(&design, &derived)
        }
        Err(errors) => combine(errors).to_compile_error(),
    }
}

/// The expansion, or every error found.
pub fn try_expand(input: TokenStream) -> Result<TokenStream, Vec<syn::Error>> {
    let (design, derived) = derive_tokens(input)?;
    Ok(crate::emit::emit(&design, &derived))
}

/// parse → validate → derive on the tokens of a block body (what stands between
/// the braces of `design! { ... }`): the design and its derivation, or every
/// error found (with spans into `input`).
pub fn derive_tokens(input: TokenStream) -> Result<(Design, Derived), Vec<syn::Error>> {
    derive_tokens_with(input, 1)
}

/// [`derive_tokens`] with the record's readable forms on up to `threads`
/// threads ([`crate::derive::derive_with`]): the same laws and record.
pub fn derive_tokens_with(
    input: TokenStream,
    threads: usize,
) -> Result<(Design, Derived), Vec<syn::Error>> {
    let (design, errors) = crate::parse::parse_design(input);
    if !errors.is_empty() {
        return Err(errors);
    }
    let resolved = crate::validate::validate(&design)?;
    let derived = crate::derive::derive_with(&design, &resolved, threads)?;
    Ok((design, derived))
}

/// [`derive_tokens`] on a block body given as text, e.g. read from a file at run
/// time. Text that is not Rust tokens (an unclosed bracket) is one error.
pub fn derive_text(text: &str) -> Result<(Design, Derived), Vec<syn::Error>> {
    let tokens: TokenStream = text.parse().map_err(|e: proc_macro2::LexError| {
        vec![syn::Error::new(
            Span::call_site(),
            format!("the design is not valid Rust tokens: {e}"),
        )]
    })?;
    derive_tokens(tokens)
}

fn combine(mut errors: Vec<syn::Error>) -> syn::Error {
    let mut first = errors.remove(0);
    for e in errors {
        first.combine(e);
    }
    first
}
