//! Node identifiers and the read-only node view.

use crate::num::{Num, Rational};
use std::fmt;

/// Handle to a hash-consed node of a [`crate::Ctx`]. Equal handles mean equal
/// (canonical) expressions. Handles are only meaningful for the context that
/// made them.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Id(pub(crate) u32);

impl Id {
    /// Position of the node in its arena (creation order).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Debug for Id {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{}", self.0)
    }
}

/// A comparison used by the piecewise [`Func::Ite`].
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum Cmp {
    /// `a < b`
    Lt,
    /// `a <= b`
    Le,
    /// `a > b`
    Gt,
    /// `a >= b`
    Ge,
}

impl Cmp {
    /// Evaluate on floats (any comparison with NaN is false).
    pub fn holds(self, a: f64, b: f64) -> bool {
        match self {
            Cmp::Lt => a < b,
            Cmp::Le => a <= b,
            Cmp::Gt => a > b,
            Cmp::Ge => a >= b,
        }
    }
    /// The operator as written in text and Rust: `<`, `<=`, `>`, `>=`.
    pub fn symbol(self) -> &'static str {
        match self {
            Cmp::Lt => "<",
            Cmp::Le => "<=",
            Cmp::Gt => ">",
            Cmp::Ge => ">=",
        }
    }
}

/// Function heads. `Sqrt` is accepted by [`crate::Ctx::func`] but is stored as
/// the power `x^(1/2)`; every other variant is stored as a `Node::Func`.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum Func {
    /// `|x|`
    Abs,
    /// `sign(x)` with `sign(0) = 0`
    Sign,
    /// `sqrt(x)` (normalised to `x^(1/2)`)
    Sqrt,
    /// `exp(x)`
    Exp,
    /// natural logarithm
    Ln,
    /// `sin(x)`
    Sin,
    /// `cos(x)`
    Cos,
    /// `tan(x)`
    Tan,
    /// `atan(x)`
    Atan,
    /// `atan2(y, x)`
    Atan2,
    /// `asin(x)`
    Asin,
    /// `acos(x)`
    Acos,
    /// `tanh(x)`
    Tanh,
    /// `min(a, b)`
    Min,
    /// `max(a, b)`
    Max,
    /// `sat(v, lo, hi) = min(max(v, lo), hi)` (never panics, even for `lo > hi`)
    Sat,
    /// `ite(a cmp b, then, else)`; arguments `[a, b, then, else]`
    Ite(Cmp),
}

impl Func {
    /// Number of arguments.
    pub fn arity(self) -> usize {
        match self {
            Func::Atan2 | Func::Min | Func::Max => 2,
            Func::Sat => 3,
            Func::Ite(_) => 4,
            _ => 1,
        }
    }
    /// Name in the text syntax (and the DSL).
    pub fn name(self) -> &'static str {
        match self {
            Func::Abs => "abs",
            Func::Sign => "sign",
            Func::Sqrt => "sqrt",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Atan => "atan",
            Func::Atan2 => "atan2",
            Func::Asin => "asin",
            Func::Acos => "acos",
            Func::Tanh => "tanh",
            Func::Min => "min",
            Func::Max => "max",
            Func::Sat => "sat",
            Func::Ite(_) => "ite",
        }
    }
    /// Look a function up by its text name (`ite` is not here: it needs a [`Cmp`]).
    pub fn from_name(name: &str) -> Option<Func> {
        Some(match name {
            "abs" => Func::Abs,
            "sign" => Func::Sign,
            "sqrt" => Func::Sqrt,
            "exp" => Func::Exp,
            "ln" => Func::Ln,
            "sin" => Func::Sin,
            "cos" => Func::Cos,
            "tan" => Func::Tan,
            "atan" => Func::Atan,
            "atan2" => Func::Atan2,
            "asin" => Func::Asin,
            "acos" => Func::Acos,
            "tanh" => Func::Tanh,
            "min" => Func::Min,
            "max" => Func::Max,
            "sat" => Func::Sat,
            _ => return None,
        })
    }
}

/// Read-only view of one canonical node.
///
/// Invariants kept by the smart constructors of [`crate::Ctx`]:
/// * `Add`: at least one term; terms are sorted, distinct, have nonzero
///   coefficients, and are neither numbers, sums nor products with a
///   coefficient other than one; one term with coefficient 1 and a zero
///   constant never occurs (it is the term itself).
/// * `Mul`: factors sorted by base, distinct bases, nonzero exponents, bases
///   are not products (except under a non-integer exponent) nor numbers with an
///   integer exponent; `coeff` is nonzero; `coeff*(sum)^1` is distributed.
/// * `Pow`: the exponent is not a number (numeric powers live in `Mul`).
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// Numeric constant.
    Num(Num),
    /// Symbol.
    Sym(Box<str>),
    /// `constant + Σ coeff_i * term_i`
    Add {
        /// Constant part.
        constant: Num,
        /// `(term, coefficient)` pairs.
        terms: Vec<(Id, Num)>,
    },
    /// `coeff * Π base_i ^ exp_i`
    Mul {
        /// Numeric coefficient.
        coeff: Num,
        /// `(base, exponent)` pairs.
        factors: Vec<(Id, Rational)>,
    },
    /// `base ^ exp` for a non-numeric exponent.
    Pow {
        /// Base.
        base: Id,
        /// Exponent.
        exp: Id,
    },
    /// Function application.
    Func {
        /// Head.
        func: Func,
        /// Arguments (as many as `func.arity()`).
        args: Vec<Id>,
    },
}
