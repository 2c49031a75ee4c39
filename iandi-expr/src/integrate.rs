//! Integration with respect to one symbol for the regressor class of I&I
//! designs.
//!
//! Supported (after expansion, term by term, times factors free of `v`):
//! `v^n` (rational `n > -1`), `|v| * v^n` and `sign(v) * v^n` (integer
//! `n >= 0`), `|v|`, `sign(v)`, and `sin`, `cos`, `exp` of an affine argument
//! `a*v + b` (`a` free of `v`, nonzero). A power `(a*v + b)^n` of an affine
//! form (rational `n` other than 1 and −1) times factors free of `v` is
//! integrated before any expansion and stays factored,
//! `((a*v + b)^(n+1) − b^(n+1)) / (a*(n+1))`: exact, as large as its input,
//! and free of the cancellation of the expanded monomials. Anything else is
//! `Err(NotIntegrable { term })` naming the offending term — never a wrong
//! answer.
//!
//! The integral is definite from 0: `∫_0^v`, so the result vanishes at `v = 0`
//! (`∫cos(a v + b) dv = (sin(a v + b) - sin(b))/a`). This is the choice the
//! paper's `β = γ ∫ ψ dx` needs.

use crate::arena::Ctx;
use crate::error::ExprError;
use crate::node::{Func, Id, Node};
use crate::num::{Num, Rational};

impl Ctx {
    /// `∫_0^v e dv` for the regressor class (see the module docs).
    pub fn integrate(&mut self, e: Id, v: Id) -> Result<Id, ExprError> {
        let var = match self.node(v) {
            Node::Sym(s) => s.to_string(),
            _ => {
                return Err(ExprError::NotASymbol {
                    text: self.to_text(v),
                })
            }
        };
        // A power of an affine form keeps its factored antiderivative: its
        // expansion into monomials grows with the exponent (and multiplies
        // with every other power in the term) and cancels catastrophically
        // where the form is small.
        let mut out = Vec::new();
        let mut rest = Vec::new();
        for t in self.summands(e) {
            match self.integrate_affine_power(t, v) {
                Some(r) => out.push(r),
                None => rest.push(t),
            }
        }
        let rest = self.add(&rest);
        let ex = self.expand(rest);
        let terms = self.summands(ex);
        for t in terms {
            match self.integrate_term(t, v) {
                Some(r) => out.push(r),
                None => {
                    return Err(ExprError::NotIntegrable {
                        term: self.to_text(t),
                        var,
                    })
                }
            }
        }
        let r = self.add(&out);
        Ok(self.simplify(r))
    }

    /// `∫_0^v k·(a v + b)^n dv = k·((a v + b)^(n+1) − b^(n+1)) / (a (n+1))` for a
    /// term `k·(a v + b)^n`: `k` and `a ≠ 0` free of `v`, the base a sum, `n` a
    /// rational other than 1 and −1 (a convergent integral: `b` is not the
    /// number 0 when `n < −1`). `None` for any other term.
    fn integrate_affine_power(&mut self, t: Id, v: Id) -> Option<Id> {
        let (c, unit) = self.split_coeff(t);
        let mut free = vec![self.num(c)];
        let mut found = None;
        for (b, e) in self.factors_of(unit) {
            if !self.depends_on(b, v) {
                free.push(self.pow_rat(b, e));
            } else if found.is_none() && matches!(self.node(b), Node::Add { .. }) {
                found = Some((b, e));
            } else {
                return None;
            }
        }
        let (base, n) = found?;
        let n1 = n.checked_add(Rational::ONE)?;
        if n.is_one() || n1.is_zero() || self.degree(base, v) != Some(1) {
            return None;
        }
        let a = self.coeff(base, v, 1);
        let a = self.simplify(a);
        if self.is_zero(a) || self.depends_on(a, v) {
            return None;
        }
        let b = self.coeff(base, v, 0);
        let b = self.simplify(b);
        if n1.is_negative() && self.is_zero(b) {
            return None;
        }
        let at_v = self.pow_rat(base, n1);
        let at_0 = self.pow_rat(b, n1);
        let diff = self.sub(at_v, at_0);
        let scaled = self.scale(Num::ONE.div(Num::Rat(n1)), diff);
        let k = self.mul(&free);
        let r = self.mul(&[k, scaled]);
        self.div(r, a).ok()
    }

    fn integrate_term(&mut self, t: Id, v: Id) -> Option<Id> {
        if !self.depends_on(t, v) {
            return Some(self.mul(&[t, v]));
        }
        let (c, unit) = self.split_coeff(t);
        let mut free = vec![self.num(c)];
        let mut power = Rational::ZERO; // exponent of v
        let mut special: Option<(Id, Rational)> = None; // the one other v-dependent factor
        for (b, e) in self.factors_of(unit) {
            if b == v {
                power = e;
            } else if !self.depends_on(b, v) {
                free.push(self.pow_rat(b, e));
            } else if special.is_none() {
                special = Some((b, e));
            } else {
                return None;
            }
        }
        let k = self.mul(&free);
        let result = match special {
            None => {
                // v^n, n > -1
                let n1 = power.checked_add(Rational::ONE)?;
                if !n1.is_negative() && !n1.is_zero() {
                    let p = self.pow_rat(v, n1);
                    let inv = Num::ONE.div(Num::Rat(n1));
                    self.scale(inv, p)
                } else {
                    return None;
                }
            }
            Some((b, e)) => {
                let node = self.node(b).clone();
                let n = power.as_integer().filter(|&n| n >= 0)?;
                match node {
                    Node::Func { func, args } if args[0] == v && e == Rational::ONE => {
                        match func {
                            // ∫ |v| v^n = |v| v^(n+1) / (n+2)
                            Func::Abs => {
                                let p = self.powi(v, n + 1);
                                let m = self.mul(&[b, p]);
                                self.div_int(m, n + 2)
                            }
                            // ∫ sign(v) v^n = |v| v^n / (n+1)
                            Func::Sign => {
                                let a = self.abs(v);
                                let p = self.powi(v, n);
                                let m = self.mul(&[a, p]);
                                self.div_int(m, n + 1)
                            }
                            _ => self.integrate_affine(func, args[0], v, n)?,
                        }
                    }
                    Node::Func { func, args } if e == Rational::ONE => {
                        self.integrate_affine(func, args[0], v, n)?
                    }
                    _ => return None,
                }
            }
        };
        Some(self.mul(&[k, result]))
    }

    /// `∫_0^v f(a v + b) dv` for `f` in `sin cos exp` (no extra power of `v`).
    fn integrate_affine(&mut self, func: Func, arg: Id, v: Id, n: i64) -> Option<Id> {
        if n != 0 || !matches!(func, Func::Sin | Func::Cos | Func::Exp) {
            return None;
        }
        if self.degree(arg, v) != Some(1) {
            return None;
        }
        let a = self.coeff(arg, v, 1);
        let a = self.simplify(a);
        if self.is_zero(a) || self.depends_on(a, v) {
            return None;
        }
        let b = self.coeff(arg, v, 0);
        let b = self.simplify(b);
        let (at_v, at_0) = match func {
            Func::Sin => {
                let c = self.cos(arg);
                let c0 = self.cos(b);
                (self.neg(c), self.neg(c0))
            }
            Func::Cos => (self.sin(arg), self.sin(b)),
            _ => (self.exp(arg), self.exp(b)),
        };
        let diff = self.sub(at_v, at_0);
        self.div(diff, a).ok()
    }
}
