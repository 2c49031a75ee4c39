//! Plain infix text. [`Ctx::parse`] reads it back to the same node.
//!
//! Syntax: `+ - * / ^` with mathematical precedence (`^` right-associative and
//! tighter than unary minus), integers and `p/q` are exact, floats are printed
//! with Rust's shortest round-trip formatting (always with `.` or `e`), powers
//! `1/2` print as `sqrt(..)`, negative powers as division, functions as in the
//! DSL: `abs sign sqrt exp ln sin cos tan atan atan2 asin acos tanh min max
//! sat ite(a < b, t, e)`. Sums print their terms in
//! canonical order, then the constant.

use crate::arena::Ctx;
use crate::node::{Func, Id, Node};
use crate::num::{Num, Rational};

/// Precedence of a printed fragment (higher binds tighter).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
pub(crate) enum Prec {
    Sum = 1,
    Neg = 2,
    Product = 3,
    Power = 4,
    Atom = 5,
}

pub(crate) fn float_text(f: f64) -> String {
    if f.is_nan() {
        "nan".into()
    } else if f.is_infinite() {
        if f > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else {
        let s = format!("{f:?}");
        if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
            s
        } else {
            format!("{s}.0")
        }
    }
}

impl Ctx {
    /// Plain text that [`Ctx::parse`] reads back to the same node.
    ///
    /// Written into one buffer, each node in place (a fragment's precedence,
    /// which decides its parentheses, is known before it is written).
    pub fn to_text(&self, e: Id) -> String {
        let mut out = String::with_capacity(64);
        self.write_text(e, &mut out);
        out
    }

    pub(crate) fn num_text(n: Num) -> (String, Prec) {
        match n {
            Num::Rat(r) => {
                let p = if r.is_negative() {
                    Prec::Neg
                } else if r.is_integer() {
                    Prec::Atom
                } else {
                    Prec::Product
                };
                (r.to_string(), p)
            }
            Num::Float(f) => {
                let p = if f < 0.0 { Prec::Neg } else { Prec::Atom };
                (float_text(f), p)
            }
        }
    }

    /// The precedence of `to_text(e)`, without writing it.
    fn text_prec(&self, e: Id) -> Prec {
        match self.node(e) {
            Node::Num(n) => Self::num_text_prec(*n),
            Node::Sym(_) | Node::Func { .. } => Prec::Atom,
            Node::Add { .. } => Prec::Sum,
            Node::Pow { .. } => Prec::Power,
            Node::Mul { coeff, factors } => {
                if coeff.is_negative() {
                    Prec::Neg
                } else {
                    self.product_prec(coeff.abs(), factors)
                }
            }
        }
    }

    /// The precedence [`Ctx::num_text`] gives `n`.
    fn num_text_prec(n: Num) -> Prec {
        match n {
            Num::Rat(r) if r.is_negative() => Prec::Neg,
            Num::Rat(r) if r.is_integer() => Prec::Atom,
            Num::Rat(_) => Prec::Product,
            Num::Float(f) if f < 0.0 => Prec::Neg,
            Num::Float(_) => Prec::Atom,
        }
    }

    /// The precedence of the power `b^e` as a product writes it.
    fn power_prec(&self, b: Id, e: Rational) -> Prec {
        if e.is_one() {
            let p = self.text_prec(b);
            if p <= Prec::Neg {
                Prec::Atom
            } else {
                p
            }
        } else if e == Rational::HALF {
            Prec::Atom
        } else {
            Prec::Power
        }
    }

    /// The precedence of `coeff * Π b^e` (non-negative coefficient): a
    /// product once there is a denominator or two numerator entries, else
    /// the one entry's (`1` when there is none).
    fn product_prec(&self, coeff: Num, factors: &[(Id, Rational)]) -> Prec {
        let (mut n_num, mut has_den) = (0usize, false);
        let mut single = Prec::Atom;
        match coeff {
            Num::Rat(r) => {
                n_num += usize::from(r.numer() != 1);
                has_den |= r.denom() != 1;
            }
            Num::Float(f) => n_num += usize::from(f != 1.0),
        }
        for &(b, e) in factors {
            if e.is_negative() {
                has_den = true;
            } else {
                n_num += 1;
                if n_num == 1 {
                    single = self.power_prec(b, e);
                }
            }
        }
        if has_den || n_num >= 2 {
            Prec::Product
        } else {
            single
        }
    }

    /// `to_text(e)`, in parentheses when it binds looser than `min`.
    fn write_wrapped(&self, e: Id, min: Prec, out: &mut String) {
        if self.text_prec(e) < min {
            out.push('(');
            self.write_text(e, out);
            out.push(')');
        } else {
            self.write_text(e, out);
        }
    }

    fn write_text(&self, e: Id, out: &mut String) {
        use std::fmt::Write as _;
        match self.node(e) {
            Node::Num(n) => out.push_str(&Self::num_text(*n).0),
            Node::Sym(s) => out.push_str(s),
            Node::Add { constant, terms } => {
                for (k, &(t, c)) in terms.iter().enumerate() {
                    let neg = c.is_negative();
                    if k == 0 {
                        if neg {
                            out.push('-');
                        }
                    } else {
                        out.push_str(if neg { " - " } else { " + " });
                    }
                    let one = [(t, Rational::ONE)];
                    let fs: &[(Id, Rational)] = match self.node(t) {
                        Node::Mul { factors, .. } => factors,
                        _ => &one,
                    };
                    self.write_text_product(c.abs(), fs, out);
                }
                if !constant.is_zero() {
                    out.push_str(if constant.is_negative() { " - " } else { " + " });
                    out.push_str(&Self::num_text(constant.abs()).0);
                }
            }
            Node::Mul { coeff, factors } => {
                if coeff.is_negative() {
                    out.push('-');
                }
                self.write_text_product(coeff.abs(), factors, out);
            }
            Node::Pow { base, exp } => {
                self.write_wrapped(*base, Prec::Atom, out);
                out.push('^');
                self.write_wrapped(*exp, Prec::Atom, out);
            }
            Node::Func { func, args } => {
                if let Func::Ite(c) = func {
                    out.push_str("ite(");
                    self.write_text(args[0], out);
                    let _ = write!(out, " {} ", c.symbol());
                    self.write_text(args[1], out);
                    out.push_str(", ");
                    self.write_text(args[2], out);
                    out.push_str(", ");
                    self.write_text(args[3], out);
                    out.push(')');
                } else {
                    out.push_str(func.name());
                    out.push('(');
                    for (k, &a) in args.iter().enumerate() {
                        if k > 0 {
                            out.push_str(", ");
                        }
                        self.write_text(a, out);
                    }
                    out.push(')');
                }
            }
        }
    }

    /// `b^e` as a factor of a product (`e` positive).
    fn write_text_power(&self, b: Id, e: Rational, out: &mut String) {
        use std::fmt::Write as _;
        if e.is_one() {
            if self.text_prec(b) <= Prec::Neg {
                out.push('(');
                self.write_text(b, out);
                out.push(')');
            } else {
                self.write_text(b, out);
            }
            return;
        }
        if e == Rational::HALF {
            out.push_str("sqrt(");
            self.write_text(b, out);
            out.push(')');
            return;
        }
        self.write_wrapped(b, Prec::Atom, out);
        if e.is_integer() && !e.is_negative() {
            let _ = write!(out, "^{e}");
        } else {
            let _ = write!(out, "^({e})");
        }
    }

    /// `coeff * Π b^e` with a non-negative coefficient, negative powers as a
    /// denominator.
    fn write_text_product(&self, coeff: Num, factors: &[(Id, Rational)], out: &mut String) {
        use std::fmt::Write as _;
        let mut empty = true;
        let mut coeff_den = None;
        match coeff {
            Num::Rat(r) => {
                if r.numer() != 1 {
                    let _ = write!(out, "{}", r.numer());
                    empty = false;
                }
                if r.denom() != 1 {
                    coeff_den = Some(r.denom());
                }
            }
            Num::Float(f) => {
                if f != 1.0 {
                    out.push_str(&float_text(f));
                    empty = false;
                }
            }
        }
        let mut n_neg = 0usize;
        let mut neg_tight = false;
        for &(b, e) in factors {
            if e.is_negative() {
                n_neg += 1;
                neg_tight = self.power_prec(b, e.neg()) >= Prec::Power;
            } else {
                if !empty {
                    out.push('*');
                }
                self.write_text_power(b, e, out);
                empty = false;
            }
        }
        if empty {
            out.push('1');
        }
        // `x/(2*(a + b))` would read back as `x/(2*a + 2*b)` (a number times a
        // single sum distributes), so such a coefficient is divided separately:
        // `x/2/(a + b)`.
        let split_den = coeff_den.is_some()
            && factors.iter().any(|&(b, e)| {
                e == Rational::MINUS_ONE && matches!(self.node(b), Node::Add { .. })
            });
        if split_den {
            let _ = write!(out, "/{}", coeff_den.unwrap_or(1));
            coeff_den = None;
        }
        let n_den = usize::from(coeff_den.is_some()) + n_neg;
        if n_den == 0 {
            return;
        }
        // One denominator entry that binds at least as tightly as a power
        // stands alone; any other denominator is parenthesised.
        let tight = n_den == 1 && (coeff_den.is_some() || neg_tight);
        out.push('/');
        if !tight {
            out.push('(');
        }
        let mut first = true;
        if let Some(d) = coeff_den {
            let _ = write!(out, "{d}");
            first = false;
        }
        for &(b, e) in factors {
            if e.is_negative() {
                if !first {
                    out.push('*');
                }
                self.write_text_power(b, e.neg(), out);
                first = false;
            }
        }
        if !tight {
            out.push(')');
        }
    }
}

/// Number of decimal digits of `v` written by `{}` (with a `-` for negatives).
fn int_len(v: i64) -> usize {
    let mut n = if v < 0 { 2 } else { 1 };
    let mut u = v.unsigned_abs();
    while u >= 10 {
        u /= 10;
        n += 1;
    }
    n
}

/// Length of `r.to_string()`.
fn rational_len(r: Rational) -> usize {
    if r.denom() == 1 {
        int_len(r.numer())
    } else {
        int_len(r.numer()) + 1 + int_len(r.denom())
    }
}

impl Ctx {
    /// `self.to_text(e).len()`, without writing the text: each distinct node's
    /// length is computed once, so the cost is linear in the DAG (the text is
    /// the expression written out as a tree, which can be far larger). Used to
    /// choose the shorter of equal forms. A fragment's precedence, which
    /// decides its parentheses, is [`Ctx::text_prec`]'s, as when writing.
    pub fn text_len(&self, e: Id) -> usize {
        let mut memo = crate::arena::FxMap::default();
        self.len_of(e, &mut memo)
    }

    /// `to_text(e).len()`, memoised per node.
    fn len_of(&self, e: Id, memo: &mut crate::arena::FxMap<Id, usize>) -> usize {
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let r = match self.node(e) {
            Node::Num(n) => Self::num_text(*n).0.len(),
            Node::Sym(s) => s.len(),
            Node::Add { constant, terms } => {
                let mut len = 0;
                for (k, &(t, c)) in terms.iter().enumerate() {
                    let one = [(t, Rational::ONE)];
                    let fs: &[(Id, Rational)] = match self.node(t) {
                        Node::Mul { factors, .. } => factors,
                        _ => &one,
                    };
                    len += self.product_len(c.abs(), fs, memo)
                        + if k == 0 {
                            usize::from(c.is_negative())
                        } else {
                            3
                        };
                }
                if !constant.is_zero() {
                    len += 3 + Self::num_text(constant.abs()).0.len();
                }
                len
            }
            Node::Mul { coeff, factors } => {
                self.product_len(coeff.abs(), factors, memo) + usize::from(coeff.is_negative())
            }
            Node::Pow { base, exp } => {
                self.wrap_len(*base, Prec::Atom, memo) + 1 + self.wrap_len(*exp, Prec::Atom, memo)
            }
            Node::Func { func, args } => {
                let parts: usize = args.iter().map(|&a| self.len_of(a, memo)).sum();
                match func {
                    // `ite(a c b, t, e)`
                    Func::Ite(c) => parts + c.symbol().len() + 11,
                    f => f.name().len() + 2 + parts + 2 * args.len().saturating_sub(1),
                }
            }
        };
        memo.insert(e, r);
        r
    }

    /// Length of `write_wrapped(e, min)`.
    fn wrap_len(&self, e: Id, min: Prec, memo: &mut crate::arena::FxMap<Id, usize>) -> usize {
        let l = self.len_of(e, memo);
        if self.text_prec(e) < min {
            l + 2
        } else {
            l
        }
    }

    /// Length of `write_text_power(b, e)`.
    fn power_len(&self, b: Id, e: Rational, memo: &mut crate::arena::FxMap<Id, usize>) -> usize {
        if e.is_one() {
            let l = self.len_of(b, memo);
            return if self.text_prec(b) <= Prec::Neg {
                l + 2
            } else {
                l
            };
        }
        if e == Rational::HALF {
            return self.len_of(b, memo) + 6;
        }
        let ex = if e.is_integer() && !e.is_negative() {
            rational_len(e)
        } else {
            rational_len(e) + 2
        };
        self.wrap_len(b, Prec::Atom, memo) + 1 + ex
    }

    /// Length of `write_text_product(coeff, factors)`.
    fn product_len(
        &self,
        coeff: Num,
        factors: &[(Id, Rational)],
        memo: &mut crate::arena::FxMap<Id, usize>,
    ) -> usize {
        let (mut n_num, mut l_num) = (0usize, 0usize);
        let (mut n_den, mut l_den) = (0usize, 0usize);
        let mut den_tight = true;
        let mut coeff_den_len = None;
        match coeff {
            Num::Rat(r) => {
                if r.numer() != 1 {
                    n_num += 1;
                    l_num += int_len(r.numer());
                }
                if r.denom() != 1 {
                    n_den += 1;
                    l_den += int_len(r.denom());
                }
            }
            Num::Float(f) => {
                if f != 1.0 {
                    n_num += 1;
                    l_num += float_text(f).len();
                }
            }
        }
        let split_den = n_den > 0
            && factors.iter().any(|&(b, e)| {
                e == Rational::MINUS_ONE && matches!(self.node(b), Node::Add { .. })
            });
        if split_den {
            coeff_den_len = Some(l_den);
            n_den = 0;
            l_den = 0;
        }
        for &(b, e) in factors {
            if e.is_negative() {
                n_den += 1;
                l_den += self.power_len(b, e.neg(), memo);
                den_tight = self.power_prec(b, e.neg()) >= Prec::Power;
            } else {
                n_num += 1;
                l_num += self.power_len(b, e, memo);
            }
        }
        let mut s = match n_num {
            0 => 1,
            1 => l_num,
            k => l_num + k - 1,
        };
        if let Some(c) = coeff_den_len {
            s += 1 + c;
        }
        if n_den > 0 {
            // One denominator entry as tight as a power stands alone.
            let d = if n_den == 1 && den_tight {
                l_den
            } else {
                l_den + n_den - 1 + 2
            };
            s += 1 + d;
        }
        s
    }
}
