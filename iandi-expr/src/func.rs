//! Smart constructors for function applications.
//!
//! Folding rules: a float argument folds to a float; exact arguments fold only
//! where the result is exact (`sin(0) = 0`, `cos(0) = 1`, `exp(0) = 1`,
//! `ln(1) = 0`, `abs`, `sign`, `min`, `max`, `sat`, `ite` of rationals).
//! Symmetries are canonicalised with the sign of the argument's leading
//! coefficient: odd functions (`sin tan atan asin tanh sign`) pull the minus
//! out, even ones (`cos abs`) drop it, so `sin(a - b) = -sin(b - a)` is one node.

use crate::arena::Ctx;
use crate::error::ExprError;
use crate::node::{Cmp, Func, Id, Node};
use crate::num::Num;

impl Ctx {
    /// Apply `func` to `args`, checking the arity. `Func::Sqrt` becomes `x^(1/2)`.
    pub fn func(&mut self, func: Func, args: &[Id]) -> Result<Id, ExprError> {
        if args.len() != func.arity() {
            return Err(ExprError::Arity {
                name: func.name().to_string(),
                expected: func.arity(),
                got: args.len(),
            });
        }
        Ok(self.apply(func, args))
    }

    /// Apply a function by its text name (`sqrt exp ln sin cos tan atan atan2
    /// asin acos tanh abs sign min max sat pow`). Use [`Ctx::ite`] for `ite`.
    pub fn call(&mut self, name: &str, args: &[Id]) -> Result<Id, ExprError> {
        if name == "pow" {
            if args.len() != 2 {
                return Err(ExprError::Arity {
                    name: name.into(),
                    expected: 2,
                    got: args.len(),
                });
            }
            return Ok(self.pow(args[0], args[1]));
        }
        match Func::from_name(name) {
            Some(f) => self.func(f, args),
            None => Err(ExprError::UnknownFunction {
                name: name.into(),
                pos: 0,
            }),
        }
    }

    /// Apply with arguments already checked (`args.len() == func.arity()`).
    pub(crate) fn apply(&mut self, func: Func, a: &[Id]) -> Id {
        match func {
            Func::Abs => self.abs(a[0]),
            Func::Sign => self.sign(a[0]),
            Func::Sqrt => self.sqrt(a[0]),
            Func::Exp => self.exp(a[0]),
            Func::Ln => self.ln(a[0]),
            Func::Sin => self.sin(a[0]),
            Func::Cos => self.cos(a[0]),
            Func::Tan => self.tan(a[0]),
            Func::Atan => self.atan(a[0]),
            Func::Atan2 => self.atan2(a[0], a[1]),
            Func::Asin => self.asin(a[0]),
            Func::Acos => self.acos(a[0]),
            Func::Tanh => self.tanh(a[0]),
            Func::Min => self.min(a[0], a[1]),
            Func::Max => self.max(a[0], a[1]),
            Func::Sat => self.sat(a[0], a[1], a[2]),
            Func::Ite(c) => self.ite(c, a[0], a[1], a[2], a[3]),
        }
    }

    fn raw(&mut self, func: Func, args: Vec<Id>) -> Id {
        self.intern(Node::Func { func, args })
    }

    fn float_arg(&self, a: Id) -> Option<f64> {
        match self.node(a) {
            Node::Num(Num::Float(f)) => Some(*f),
            _ => None,
        }
    }

    /// Whether the canonical form of `a` starts with a minus sign (negative
    /// number, negative coefficient, or a sum whose first term is negative).
    pub(crate) fn leading_negative(&self, a: Id) -> bool {
        match self.node(a) {
            Node::Num(n) => n.is_negative(),
            Node::Mul { coeff, .. } => coeff.is_negative(),
            Node::Add { terms, .. } => terms[0].1.is_negative(),
            _ => false,
        }
    }

    fn odd(&mut self, f: Func, a: Id, fold: fn(f64) -> f64) -> Id {
        if let Some(v) = self.float_arg(a) {
            return self.float(fold(v));
        }
        if self.is_zero(a) {
            return self.zero();
        }
        if self.leading_negative(a) {
            let na = self.neg(a);
            let inner = self.raw(f, vec![na]);
            return self.neg(inner);
        }
        self.raw(f, vec![a])
    }

    /// `exp(a)`; `exp(ln(u)) = u`.
    pub fn exp(&mut self, a: Id) -> Id {
        if let Some(v) = self.float_arg(a) {
            return self.float(v.exp());
        }
        if self.is_zero(a) {
            return self.one();
        }
        if let Node::Func {
            func: Func::Ln,
            args,
        } = self.node(a)
        {
            return args[0];
        }
        self.raw(Func::Exp, vec![a])
    }

    /// Natural logarithm; `ln(exp(u)) = u`.
    pub fn ln(&mut self, a: Id) -> Id {
        if let Some(v) = self.float_arg(a) {
            return self.float(v.ln());
        }
        if self.is_one(a) {
            return self.zero();
        }
        if let Node::Func {
            func: Func::Exp,
            args,
        } = self.node(a)
        {
            return args[0];
        }
        self.raw(Func::Ln, vec![a])
    }

    /// `sin(a)`.
    pub fn sin(&mut self, a: Id) -> Id {
        self.odd(Func::Sin, a, f64::sin)
    }

    /// `cos(a)`.
    pub fn cos(&mut self, a: Id) -> Id {
        if let Some(v) = self.float_arg(a) {
            return self.float(v.cos());
        }
        if self.is_zero(a) {
            return self.one();
        }
        let a = if self.leading_negative(a) {
            self.neg(a)
        } else {
            a
        };
        self.raw(Func::Cos, vec![a])
    }

    /// `tan(a)`.
    pub fn tan(&mut self, a: Id) -> Id {
        self.odd(Func::Tan, a, f64::tan)
    }

    /// `atan(a)`.
    pub fn atan(&mut self, a: Id) -> Id {
        self.odd(Func::Atan, a, f64::atan)
    }

    /// `asin(a)`.
    pub fn asin(&mut self, a: Id) -> Id {
        self.odd(Func::Asin, a, f64::asin)
    }

    /// `tanh(a)`.
    pub fn tanh(&mut self, a: Id) -> Id {
        self.odd(Func::Tanh, a, f64::tanh)
    }

    /// `acos(a)`; `acos(1) = 0`.
    pub fn acos(&mut self, a: Id) -> Id {
        if let Some(v) = self.float_arg(a) {
            return self.float(v.acos());
        }
        if self.is_one(a) {
            return self.zero();
        }
        self.raw(Func::Acos, vec![a])
    }

    /// `atan2(y, x)` (angle of the point `(x, y)`).
    pub fn atan2(&mut self, y: Id, x: Id) -> Id {
        if let (Some(yv), Some(xv)) = (self.as_num(y), self.as_num(x)) {
            if yv.is_float() || xv.is_float() {
                return self.float(yv.to_f64().atan2(xv.to_f64()));
            }
            if yv.is_zero() && xv.to_f64() > 0.0 {
                return self.zero();
            }
        }
        self.raw(Func::Atan2, vec![y, x])
    }

    /// `|a|`. Products split: `|c * Π b^e| = |c| * Π |b|^e` for integer `e`
    /// (so `|x^2| = x^2`); factors `b^(p/q)` with even `q` are already
    /// non-negative and stay as they are.
    pub fn abs(&mut self, a: Id) -> Id {
        match self.node(a).clone() {
            Node::Num(n) => self.num(n.abs()),
            Node::Func {
                func: Func::Abs | Func::Exp,
                ..
            } => a,
            Node::Func {
                func: Func::Sign, ..
            } => self.powi(a, 2),
            Node::Mul { coeff, factors } => {
                let mut parts = vec![self.num(coeff.abs())];
                let mut rest = Vec::new();
                for (b, e) in factors {
                    if e.is_integer() {
                        let ab = self.abs(b);
                        parts.push(self.pow_rat(ab, e));
                    } else if e.denom() % 2 == 0 {
                        parts.push(self.pow_rat(b, e));
                    } else {
                        rest.push((b, e));
                    }
                }
                if !rest.is_empty() {
                    let r = self.finish_mul(Num::ONE, rest);
                    parts.push(self.raw(Func::Abs, vec![r]));
                }
                self.mul(&parts)
            }
            Node::Add { .. } if self.leading_negative(a) => {
                let na = self.neg(a);
                self.raw(Func::Abs, vec![na])
            }
            _ => self.raw(Func::Abs, vec![a]),
        }
    }

    /// `sign(a)` with `sign(0) = 0`. Products split like [`Ctx::abs`].
    pub fn sign(&mut self, a: Id) -> Id {
        match self.node(a).clone() {
            Node::Num(n) => {
                let v = n.to_f64();
                if n.is_float() {
                    return self.float(crate::semantics::scalar::sign(v));
                }
                self.int(if v > 0.0 {
                    1
                } else if v < 0.0 {
                    -1
                } else {
                    0
                })
            }
            Node::Func {
                func: Func::Sign, ..
            } => a,
            Node::Func {
                func: Func::Exp, ..
            } => self.one(),
            Node::Func {
                func: Func::Abs,
                args,
            } => {
                let s = self.sign(args[0]);
                self.powi(s, 2)
            }
            Node::Mul { coeff, factors } => {
                let v = coeff.to_f64();
                let mut parts = vec![self.int(if v > 0.0 { 1 } else { -1 })];
                let mut rest = Vec::new();
                for (b, e) in factors {
                    if e.is_integer() {
                        // sign(b^e) = sign(b)^|e| for b != 0; the magnitude keeps
                        // b = 0 finite (sign(1/b) is never 1/sign(b) = inf).
                        let sb = self.sign(b);
                        parts.push(self.pow_rat(sb, e.abs()));
                    } else {
                        rest.push((b, e));
                    }
                }
                if !rest.is_empty() {
                    let r = self.finish_mul(Num::ONE, rest);
                    parts.push(self.raw(Func::Sign, vec![r]));
                }
                self.mul(&parts)
            }
            Node::Add { .. } if self.leading_negative(a) => {
                let na = self.neg(a);
                let s = self.raw(Func::Sign, vec![na]);
                self.neg(s)
            }
            _ => self.raw(Func::Sign, vec![a]),
        }
    }

    fn minmax(&mut self, f: Func, a: Id, b: Id) -> Id {
        if a == b {
            return a;
        }
        if let (Some(x), Some(y)) = (self.as_num(a), self.as_num(b)) {
            if x.is_float() || y.is_float() {
                // the run-time rule, NaN and signed zeros included
                let (p, q) = (x.to_f64(), y.to_f64());
                return self.float(match f {
                    Func::Min => crate::semantics::scalar::min(p, q),
                    _ => crate::semantics::scalar::max(p, q),
                });
            }
            let take_a = match f {
                Func::Min => x.total_cmp(y).is_le(),
                _ => x.total_cmp(y).is_ge(),
            };
            return self.num(if take_a { x } else { y });
        }
        let (a, b) = if self.cmp_base(a, b).is_le() {
            (a, b)
        } else {
            (b, a)
        };
        self.raw(f, vec![a, b])
    }

    /// `min(a, b)` (arguments sorted: it is commutative).
    pub fn min(&mut self, a: Id, b: Id) -> Id {
        self.minmax(Func::Min, a, b)
    }

    /// `max(a, b)`.
    pub fn max(&mut self, a: Id, b: Id) -> Id {
        self.minmax(Func::Max, a, b)
    }

    /// Saturation `sat(v, lo, hi) = min(max(v, lo), hi)` (NaN for a NaN `v`,
    /// `hi` when `lo > hi`: [`crate::semantics::sat`]). Folded only when all
    /// three are numbers: `sat(v, 3, 1)` stays, since it is NaN for a NaN `v`.
    pub fn sat(&mut self, v: Id, lo: Id, hi: Id) -> Id {
        if let (Some(x), Some(l), Some(h)) = (self.as_num(v), self.as_num(lo), self.as_num(hi)) {
            if x.is_float() || l.is_float() || h.is_float() {
                let r = crate::semantics::scalar::sat(x.to_f64(), l.to_f64(), h.to_f64());
                return self.float(r);
            }
            let m = self.max(v, lo);
            return self.min(m, hi);
        }
        self.raw(Func::Sat, vec![v, lo, hi])
    }

    /// Piecewise `if a cmp b { then } else { else_ }`.
    pub fn ite(&mut self, cmp: Cmp, a: Id, b: Id, then: Id, else_: Id) -> Id {
        if then == else_ {
            return then;
        }
        if let (Some(x), Some(y)) = (self.as_f64(a), self.as_f64(b)) {
            return if cmp.holds(x, y) { then } else { else_ };
        }
        self.raw(Func::Ite(cmp), vec![a, b, then, else_])
    }
}
