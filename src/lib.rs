//! iandi: nonlinear adaptive control by Immersion and Invariance.
//!
//! This facade re-exports the runtime (with the `design!` macro) and the
//! paper's designs.
#![forbid(unsafe_code)]

pub mod cli;

pub use iandi_designs as designs;
pub use iandi_expr as expr;
pub use iandi_runtime as runtime;
pub use iandi_runtime::*;
