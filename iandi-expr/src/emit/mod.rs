//! Emission of Rust tokens through a small code IR.
//!
//! `graph -> Program (SSA assignments over the DAG, IR expressions) -> tokens`,
//! one stage per file: the IR (`program`), building it with common
//! subexpressions bound (`cse`), rewriting it (`optimise`, with the rules in
//! `rewrite` and the evaluation order in `balance`), weighing it (`cost`) and
//! lowering it to tokens (`lower`).
//!
//! * Every non-leaf node used more than once (counting all parents reachable
//!   from the outputs and the outputs themselves) becomes a binding
//!   `let __tN: f64 = ...;`, in dependency order, numbered in order of first
//!   need, so output is deterministic. Arguments of `sign` are bound too (the
//!   emitted `if` reads them twice).
//! * Expressions are fully parenthesised: every operand that is not atomic
//!   (literal, symbol, binding, call) is wrapped in parentheses; the top level
//!   of a binding or output is not (no `unused_parens`).
//! * Literals are explicit `f64`: integers `3.0_f64`; a non-integer rational
//!   `p/q` is emitted as `(p.0_f64 / q.0_f64)` — the correctly rounded IEEE
//!   quotient, exactly the `f64` nearest to `p/q` (for `|p|, q < 2^53`), which
//!   the compiler folds; floats use the shortest round-trip text (`0.1_f64`).
//! * Powers: `powi(n)` for integer exponents, `sqrt()` for `1/2`, `powf`
//!   otherwise; negative exponents become a division (`y / x.powi(2)`,
//!   `1.0_f64 / x.sqrt()`).
//! * Functions call `f64` methods: `sin() cos() tan() atan() asin() acos()
//!   tanh() exp() ln() abs()`, `y.atan2(x)`; `sign`, `min`, `max` and `sat`
//!   are the rules of [`crate::semantics`] (NaN, ±0 and `lo > hi` defined
//!   there once): calls through the caller's path in [`lower_program_fma`]
//!   (`::iandi_runtime::semantics::sat(v, lo, hi)`), the rule written out as
//!   a block of selects in [`lower_program`]; `ite` is an `if`/`else`
//!   expression.
//! * Before lowering to tokens, [`emit_block`] runs [`optimize`] (common
//!   factors out of sums, monomials cancelled into sums, negation into sums,
//!   latency-ordered pairwise sums and products, a quotient `a / d` found in
//!   several products bound once); [`program_with`] shares
//!   partial sums (a sum containing all terms of another needed sum reads it)
//!   and lets symbols stand for expressions (fused closed-loop programs).
//! * [`cost`] weighs a program's operations ([`OpCount`], one implementation
//!   of the [`CostFunction`] trait), for callers that choose between programs
//!   or expressions computing the same thing (the macro's closed loop: update
//!   law as written or with the control substituted); [`cost_of`] weighs the
//!   code emitted for a set of expressions, [`form_cost`] one symbolic form
//!   (its emitted code, then its text length), for choosing between forms.
//!
//! * [`lower_program_fma`] / [`emit_block_fma`] emit every two-term sum with
//!   a product term, `a * b ± c`, as `fma(±a, b, ±c)` through a path the
//!   caller names (the macro: `iandi_runtime::fma`, which is `f64::mul_add`
//!   where the target has the instruction and `a * b + c` otherwise); rustc
//!   never contracts `a * b + c` itself.
//!
//! The emitted code computes what [`crate::Ctx::eval`] computes, up to
//! rounding: `x / y^n` versus `x * y^-n`, and the rewrites above reassociate
//! sums and products (each is exact in real arithmetic).

mod balance;
pub mod c;
mod cost;
mod cse;
mod lower;
mod optimise;
mod program;
mod rewrite;

pub use cost::{cost, cost_of, cost_of_expr, cost_of_with, form_cost, CostFunction, OpCount};
pub use cse::{program, program_with};
pub use lower::{
    binding_latency, fma_split, lower_program, lower_program_fma, lower_program_lanes, Code,
    FmaSplit,
};
pub use optimise::{optimize, optimize_expr};
pub use program::{IrExpr, Program};

use crate::arena::Ctx;
use crate::node::Id;
use proc_macro2::TokenStream;

/// Emit `outputs` as Rust tokens; `sym` maps a symbol name to an `f64`
/// expression that binds at least as tightly as a method call (a path, field
/// access, index, or parenthesised expression), e.g. `quote!(self.gamma)`.
pub fn emit_block(cx: &Ctx, outputs: &[Id], sym: &dyn Fn(&str) -> TokenStream) -> Code {
    let p = optimize(&program(cx, outputs));
    lower_program(&p, sym)
}

/// [`emit_block`] with fused multiply-adds through the function at the path
/// `fma` and the rules called at the path `rules` (see [`lower_program_fma`]).
pub fn emit_block_fma(
    cx: &Ctx,
    outputs: &[Id],
    sym: &dyn Fn(&str) -> TokenStream,
    fma: &TokenStream,
    rules: &TokenStream,
) -> Code {
    let p = optimize(&program(cx, outputs));
    lower_program_fma(&p, sym, fma, rules)
}

/// [`emit_block`] with symbol definitions (see [`program_with`]).
pub fn emit_block_with(
    cx: &Ctx,
    defs: &[(&str, Id)],
    outputs: &[Id],
    sym: &dyn Fn(&str) -> TokenStream,
) -> Code {
    let p = optimize(&program_with(cx, defs, outputs));
    lower_program(&p, sym)
}

/// Emit one expression as a block `{ let ...; value }`.
pub fn emit_expr(cx: &Ctx, e: Id, sym: &dyn Fn(&str) -> TokenStream) -> TokenStream {
    emit_block(cx, &[e], sym).scalar_block()
}
