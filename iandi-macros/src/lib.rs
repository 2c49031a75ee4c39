//! The `design!` macro: parse → validate → derive → emit (see `docs/DSL.md`).
//!
//! The implementation lives in ordinary modules; [`design`] only converts between
//! `proc_macro` and `proc_macro2` and calls `expand::expand`. Tests reach the same
//! modules by `#[path]`-including them from each test file (a proc-macro crate
//! cannot export plain functions), so `expand` is tested as a function.
#![forbid(unsafe_code)]

mod ast;
mod derive;
mod emit;
mod expand;
mod parse;
mod validate;

use proc_macro::TokenStream;

/// Declares an Immersion and Invariance adaptive design; see `docs/DSL.md` and
/// `docs/guide.md`.
#[proc_macro]
pub fn design(input: TokenStream) -> TokenStream {
    expand::expand(input.into()).into()
}
