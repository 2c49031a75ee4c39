//! The `design!` macro (see issue #3).
#![forbid(unsafe_code)]

use proc_macro::TokenStream;

/// Declares an Immersion and Invariance adaptive design (placeholder until issue #3 lands).
#[proc_macro]
pub fn design(_input: TokenStream) -> TokenStream {
    "compile_error!(\"design! is not implemented yet\");".parse().unwrap()
}
