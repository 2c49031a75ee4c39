//! The design pipeline of a `design!` block, as an ordinary library:
//! [`parse`] → [`validate`] → [`derive`] → [`emit`] (see `docs/ARCHITECTURE.md`).
//!
//! The `design!` macro (`iandi-macros`) is a thin shim over [`expand()`]; the
//! command line and the exporters run the same stages at run time on a token
//! stream or on a file's text.
#![forbid(unsafe_code)]

pub mod ast;
pub mod builtin;
pub mod derive;
pub mod emit;
pub mod expand;
pub mod fold;
pub mod naming;
pub mod parse;
pub mod program;
pub mod validate;

pub use expand::{
    derive_text, derive_tokens, derive_tokens_with, expand, expand_with_runtime, try_expand,
};
