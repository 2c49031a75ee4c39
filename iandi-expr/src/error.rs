//! The one error type of the crate.

use thiserror::Error;

/// Everything that can go wrong in `iandi-expr`. No public function panics on
/// bad input; it returns one of these instead.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ExprError {
    /// Malformed expression text; `pos` is a byte offset into the input.
    #[error("parse error at byte {pos}: {msg}")]
    Parse {
        /// Byte offset of the offending token.
        pos: usize,
        /// What was expected or found.
        msg: String,
    },
    /// A call to a function name the language does not have.
    #[error("unknown function `{name}` at byte {pos}")]
    UnknownFunction {
        /// The name as written.
        name: String,
        /// Byte offset of the name (0 when not parsing).
        pos: usize,
    },
    /// A function applied to the wrong number of arguments.
    #[error("`{name}` takes {expected} argument(s), got {got}")]
    Arity {
        /// Function name.
        name: String,
        /// Number of arguments it takes.
        expected: usize,
        /// Number of arguments given.
        got: usize,
    },
    /// Division by a literal (numeric) zero.
    #[error("division by zero")]
    DivisionByZero,
    /// An integrand outside the supported regressor class.
    #[error("cannot integrate `{term}` with respect to `{var}` (supported: polynomials, |v|*v^n, sign(v)*v^n, sin/cos/exp of an affine argument, times factors free of v)")]
    NotIntegrable {
        /// The offending term, as plain text.
        term: String,
        /// The integration variable.
        var: String,
    },
    /// Evaluation met a symbol the environment does not bind.
    #[error("unbound symbol `{name}`")]
    UnboundSymbol {
        /// Symbol name.
        name: String,
    },
    /// An operation that needs a symbol (integration variable) got another node.
    #[error("`{text}` is not a symbol")]
    NotASymbol {
        /// The node, as plain text.
        text: String,
    },
    /// `solve_linear` on an expression that is not affine in the unknown.
    #[error("`{expr}` is not affine in `{var}` with a nonzero coefficient")]
    NotLinear {
        /// The expression, as plain text.
        expr: String,
        /// The unknown, as plain text.
        var: String,
    },
}
