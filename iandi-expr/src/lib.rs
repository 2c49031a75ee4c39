//! iandi's computer-algebra core: a hash-consed expression DAG with canonical
//! sums and products, derivatives, substitution, simplification, expansion,
//! integration of the regressor class, evaluation, printing (text and LaTeX),
//! parsing, and emission of Rust tokens with common-subexpression bindings;
//! and the workspace's deterministic random-number generator ([`Rng`]).
//!
//! ```
//! use iandi_expr::Ctx;
//! let mut cx = Ctx::new();
//! let x = cx.sym("x");
//! let beta = cx.parse("gamma*x^3/3").unwrap();
//! let d = cx.diff(beta, x);
//! assert_eq!(cx.to_text(d), "gamma*x^2");
//! assert_eq!(cx.parse("gamma*x^2").unwrap(), d);
//! ```
//!
//! Recursion: the operations recurse over the DAG's depth (not its size: wide
//! sums and products are flat nodes), so a caller bounds the depth. The text
//! parser refuses more than 200 levels of nesting; the design language keeps
//! every expression within 256 levels (`docs/DSL.md`, "Limits"), where the
//! operations need well under 512 KiB of stack (tested in
//! `tests/proptest.rs`). Exponent arithmetic never wraps or falls back to a
//! wrong value: past `i64` fractions an exponent becomes a float.
//!
//! Everything is deterministic: the same sequence of calls gives the same ids,
//! text and tokens (no hash-map iteration order reaches any output; terms
//! and factors are ordered structurally, not by creation order).
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod arena;
mod construct;
mod diff;
pub mod emit;
mod error;
pub mod eval;
mod func;
mod integrate;
mod latex;
mod node;
mod num;
mod parse;
mod poly;
mod print;
pub mod rng;
pub mod semantics;
mod simplify;
mod subs;

pub use arena::Ctx;
pub use diff::partial;
pub use error::ExprError;
pub use latex::latex_name;
pub use node::{Cmp, Func, Id, Node};
pub use num::{Num, Rational};
pub use rng::Rng;
