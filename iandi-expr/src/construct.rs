//! Smart constructors for numbers, symbols, sums, products and powers.
//!
//! These are the only way to make nodes. They flatten, sort, collect like
//! terms and factors, fold constants and apply the always-valid rules for
//! `abs` and `sign` in products:
//!
//! * `|u|^(2k) -> u^(2k)` and `|u|^(2k+1) -> |u| * u^(2k)` (integer powers),
//! * `sign(u)^(2k+1) -> sign(u)` and `sign(u)^(2k) -> sign(u)^2` for `k >= 1`
//!   (`sign(u)^2` is *not* `1`: it is `0` at `u = 0`),
//! * `sign(u) * u^n -> |u| * u^(n-1)` for integer `n >= 1` (so `sign(x)*x = |x|`),
//! * `sign(u) * |u| -> u`,
//! * `sign(u)^2 * u^n -> u^n` and `sign(u)^2 * |u| -> |u|` (`n >= 1`),
//! * a sum under an integer power starts with a positive term:
//!   `(-x + y)^3 -> -(x - y)^3` (so `-(a + b)*c` is one node however written).
//!
//! `|x|*|y|` is deliberately *not* merged into `|x*y|`; the opposite direction
//! is canonical (`abs` of a product splits into a product of `abs`), which
//! exposes cancellations like `|x*y|*|x| = x^2*|y|`.

use crate::arena::Ctx;
use crate::error::ExprError;
use crate::node::{Func, Id, Node};
use crate::num::{Num, Rational};

impl Ctx {
    // ----- leaves ----------------------------------------------------------

    /// The symbol `name` (the same name always gives the same id).
    pub fn sym(&mut self, name: &str) -> Id {
        self.intern(Node::Sym(name.into()))
    }

    /// A numeric node.
    pub fn num(&mut self, n: Num) -> Id {
        let n = match n {
            Num::Float(f) => Num::float(f),
            r => r,
        };
        self.intern(Node::Num(n))
    }

    /// The exact integer `n`.
    pub fn int(&mut self, n: i64) -> Id {
        self.num(Num::Rat(Rational::int(n)))
    }

    /// The exact rational `num/den`. A zero denominator (or a value that does
    /// not fit an `i64` fraction) gives the `f64` quotient instead.
    pub fn rat(&mut self, num: i64, den: i64) -> Id {
        match Rational::new(num, den) {
            Some(r) => self.num(Num::Rat(r)),
            None => self.num(Num::float(num as f64 / den as f64)),
        }
    }

    /// A floating-point literal (kept as a float: `float(2.0)` is not `int(2)`).
    pub fn float(&mut self, v: f64) -> Id {
        self.num(Num::float(v))
    }

    /// Exact zero.
    pub fn zero(&mut self) -> Id {
        self.int(0)
    }

    /// Exact one.
    pub fn one(&mut self) -> Id {
        self.int(1)
    }

    /// A symbol whose name starts with `__` and is not used anywhere yet.
    pub fn fresh_sym(&mut self, hint: &str) -> Id {
        loop {
            self.fresh_counter += 1;
            let name = format!("__{hint}{}", self.fresh_counter);
            if !self.has_symbol(&name) {
                return self.sym(&name);
            }
        }
    }

    fn has_symbol(&self, name: &str) -> bool {
        self.nodes
            .iter()
            .any(|n| matches!(n, Node::Sym(s) if &**s == name))
    }

    // ----- sums ------------------------------------------------------------

    /// n-ary sum.
    pub fn add(&mut self, args: &[Id]) -> Id {
        let mut constant = Num::ZERO;
        let mut terms = Vec::with_capacity(args.len());
        for &a in args {
            self.push_term(a, Num::ONE, &mut constant, &mut terms);
        }
        self.finish_add(constant, terms)
    }

    /// `a + b`.
    pub fn add2(&mut self, a: Id, b: Id) -> Id {
        self.add(&[a, b])
    }

    /// `a - b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        let nb = self.neg(b);
        self.add(&[a, nb])
    }

    /// `-a`.
    pub fn neg(&mut self, a: Id) -> Id {
        self.scale(Num::MINUS_ONE, a)
    }

    /// Sum of `coefficient * term` pairs.
    pub fn linear_combination(&mut self, pairs: &[(Num, Id)]) -> Id {
        let mut constant = Num::ZERO;
        let mut terms = Vec::with_capacity(pairs.len());
        for &(c, a) in pairs {
            self.push_term(a, c, &mut constant, &mut terms);
        }
        self.finish_add(constant, terms)
    }

    pub(crate) fn push_term(
        &mut self,
        a: Id,
        scale: Num,
        constant: &mut Num,
        terms: &mut Vec<(Id, Num)>,
    ) {
        if scale.is_zero() {
            return;
        }
        match self.node(a) {
            Node::Num(n) => *constant = constant.add(scale.mul(*n)),
            Node::Add {
                constant: c,
                terms: ts,
            } => {
                *constant = constant.add(scale.mul(*c));
                terms.extend(ts.iter().map(|&(t, k)| (t, scale.mul(k))));
            }
            Node::Mul { coeff, factors } if !coeff.is_one() => {
                let coeff = *coeff;
                let factors = factors.clone();
                let t = self.unit_product(factors);
                terms.push((t, scale.mul(coeff)));
            }
            _ => terms.push((a, scale)),
        }
    }

    /// The product of canonical `factors` with coefficient one.
    pub(crate) fn unit_product(&mut self, factors: Vec<(Id, Rational)>) -> Id {
        if factors.len() == 1 && factors[0].1.is_one() {
            return factors[0].0;
        }
        if factors.is_empty() {
            return self.one();
        }
        self.intern(Node::Mul {
            coeff: Num::ONE,
            factors,
        })
    }

    pub(crate) fn finish_add(&mut self, constant: Num, mut terms: Vec<(Id, Num)>) -> Id {
        terms.sort_by(|a, b| self.cmp_term(a.0, b.0));
        let mut merged: Vec<(Id, Num)> = Vec::with_capacity(terms.len());
        for (t, c) in terms {
            match merged.last_mut() {
                Some(last) if last.0 == t => last.1 = last.1.add(c),
                _ => merged.push((t, c)),
            }
        }
        merged.retain(|t| !t.1.is_zero());
        for t in merged.iter_mut() {
            t.1 = unit_coeff(t.1);
        }
        if merged.is_empty() {
            return self.num(constant);
        }
        let constant = if constant.is_zero() {
            Num::ZERO
        } else {
            constant
        };
        if merged.len() == 1 && constant.is_zero() {
            let (t, c) = merged[0];
            return self.scale(c, t);
        }
        self.intern(Node::Add {
            constant,
            terms: merged,
        })
    }

    /// `c * a` for a number `c` (distributes over sums).
    pub fn scale(&mut self, c: Num, a: Id) -> Id {
        if c.is_one() {
            return a;
        }
        if c.is_zero() {
            return self.zero();
        }
        match self.node(a).clone() {
            Node::Num(n) => self.num(c.mul(n)),
            Node::Add { constant, terms } => {
                let terms = terms.into_iter().map(|(t, k)| (t, c.mul(k))).collect();
                self.finish_add(c.mul(constant), terms)
            }
            Node::Mul { coeff, factors } => {
                let k = unit_coeff(c.mul(coeff));
                if k.is_zero() {
                    return self.zero();
                }
                if k.is_one() {
                    return self.unit_product(factors);
                }
                self.intern(Node::Mul { coeff: k, factors })
            }
            _ => self.intern(Node::Mul {
                coeff: unit_coeff(c),
                factors: vec![(a, Rational::ONE)],
            }),
        }
    }

    // ----- products --------------------------------------------------------

    /// n-ary product.
    pub fn mul(&mut self, args: &[Id]) -> Id {
        if let [a, b] = *args {
            return self.mul_pair(a, b);
        }
        let mut coeff = Num::ONE;
        let mut factors = Vec::with_capacity(args.len());
        for &a in args {
            match self.node(a) {
                Node::Num(n) => coeff = coeff.mul(*n),
                Node::Mul {
                    coeff: c,
                    factors: fs,
                } => {
                    coeff = coeff.mul(*c);
                    factors.extend(fs.iter().copied());
                }
                _ => factors.push((a, Rational::ONE)),
            }
        }
        self.finish_mul(coeff, factors)
    }

    /// `a * b` by merging the two factor lists, which are already in
    /// canonical order (a product's factors are kept sorted, and any other
    /// node is a list of one): the same list a sort of both lists together
    /// gives, ties (equal bases) left first, for fewer comparisons. This is
    /// the product [`Ctx::expand`] builds for every pair of terms.
    fn mul_pair(&mut self, a: Id, b: Id) -> Id {
        let mut coeff = Num::ONE;
        let (one, other) = ([(a, Rational::ONE)], [(b, Rational::ONE)]);
        let fa = self.factor_list(a, &one, &mut coeff);
        let fb = self.factor_list(b, &other, &mut coeff);
        let mut factors = Vec::with_capacity(fa.len() + fb.len());
        let (mut i, mut j) = (0, 0);
        while i < fa.len() && j < fb.len() {
            if self.cmp_base(fb[j].0, fa[i].0) == std::cmp::Ordering::Less {
                factors.push(fb[j]);
                j += 1;
            } else {
                factors.push(fa[i]);
                i += 1;
            }
        }
        factors.extend_from_slice(&fa[i..]);
        factors.extend_from_slice(&fb[j..]);
        self.finish_mul_from(coeff, factors, true)
    }

    /// The factors of `x` as a product: none for a number (its value is
    /// multiplied into `coeff`), a product's own list (its coefficient into
    /// `coeff`), else `alone` (`x` to the power one).
    fn factor_list<'a>(
        &'a self,
        x: Id,
        alone: &'a [(Id, Rational); 1],
        coeff: &mut Num,
    ) -> &'a [(Id, Rational)] {
        match self.node(x) {
            Node::Num(n) => {
                *coeff = coeff.mul(*n);
                &[]
            }
            Node::Mul { coeff: c, factors } => {
                *coeff = coeff.mul(*c);
                factors
            }
            _ => alone,
        }
    }

    /// `a * b`.
    pub fn mul2(&mut self, a: Id, b: Id) -> Id {
        self.mul(&[a, b])
    }

    /// `a / b`; `Err(DivisionByZero)` when `b` is a numeric zero.
    pub fn div(&mut self, a: Id, b: Id) -> Result<Id, ExprError> {
        if self.is_zero(b) {
            return Err(ExprError::DivisionByZero);
        }
        let inv = self.pow_rat(b, Rational::MINUS_ONE);
        Ok(self.mul(&[a, inv]))
    }

    /// `a / n` for a nonzero integer literal, infallible convenience for `n != 0`
    /// (`n == 0` gives the IEEE quotient as a float coefficient).
    pub fn div_int(&mut self, a: Id, n: i64) -> Id {
        let c = Num::ONE.div(Num::Rat(Rational::int(n)));
        self.scale(c, a)
    }

    pub(crate) fn finish_mul(&mut self, coeff: Num, factors: Vec<(Id, Rational)>) -> Id {
        self.finish_mul_from(coeff, factors, false)
    }

    /// [`Ctx::finish_mul`], told whether `factors` is already sorted.
    fn finish_mul_from(
        &mut self,
        mut coeff: Num,
        mut factors: Vec<(Id, Rational)>,
        mut sorted: bool,
    ) -> Id {
        // Each pass sorts, merges and rewrites; rewrites strictly shrink the
        // factor list or lower exponents, so this terminates quickly (the
        // last pass leaves the list sorted and merged, which `mul_pair`
        // relies on; the bound is a guard against a rewrite cycle).
        for pass in 0..64 {
            if !sorted {
                factors.sort_by(|a, b| self.cmp_base(a.0, b.0));
            }
            sorted = false;
            // Merge equal bases in place (no second list).
            let mut w = 0;
            for r in 0..factors.len() {
                let (b, e) = factors[r];
                if w > 0 && factors[w - 1].0 == b {
                    if let Some(s) = factors[w - 1].1.checked_add(e) {
                        factors[w - 1].1 = s;
                        continue;
                    }
                }
                factors[w] = (b, e);
                w += 1;
            }
            factors.truncate(w);
            factors.retain(|f| !f.1.is_zero());
            // The guard's last pass rewrites nothing, so the list a product
            // keeps is always sorted and merged.
            if pass == 63 {
                break;
            }
            let changed = self.rewrite_factors(&mut coeff, &mut factors);
            if !changed {
                break;
            }
        }
        if coeff.is_zero() {
            return self.zero();
        }
        if factors.is_empty() {
            return self.num(coeff);
        }
        let coeff = unit_coeff(coeff);
        if factors.len() == 1 && factors[0].1.is_one() {
            let b = factors[0].0;
            return self.scale(coeff, b);
        }
        self.intern(Node::Mul { coeff, factors })
    }

    /// One pass of the product rewrites; returns whether anything changed.
    fn rewrite_factors(&mut self, coeff: &mut Num, fs: &mut Vec<(Id, Rational)>) -> bool {
        // Most products have no factor a rewrite applies to: then the list
        // stays as it is (no copy of it).
        let mut changed = false;
        if fs.iter().any(|&(b, e)| self.may_rewrite_power(b, e)) {
            let (out, c) = self.rewrite_factor_powers(coeff, fs);
            *fs = out;
            changed = c;
        }
        changed |= self.cancel_signs(fs);
        if changed {
            fs.retain(|f| !f.1.is_zero());
        }
        changed
    }

    /// Whether [`Ctx::rewrite_factor_powers`] may change the factor `(b, e)`
    /// (its arms' conditions; numbers always go through it).
    fn may_rewrite_power(&self, b: Id, e: Rational) -> bool {
        match self.node(b) {
            Node::Num(_) => true,
            Node::Func {
                func: Func::Abs, ..
            } => e.is_integer() && e.numer().abs() >= 2,
            Node::Func {
                func: Func::Sign, ..
            } => e.is_integer() && e.numer().abs() >= 3,
            Node::Pow { .. } => e.is_integer() && !e.is_one(),
            Node::Add { .. } => e.is_integer() && self.leading_negative(b),
            _ => false,
        }
    }

    /// Numeric bases, powers of `abs`, `sign`, symbolic powers and negative
    /// sums: the rewritten factors, and whether any changed.
    fn rewrite_factor_powers(
        &mut self,
        coeff: &mut Num,
        fs: &[(Id, Rational)],
    ) -> (Vec<(Id, Rational)>, bool) {
        let mut changed = false;
        let mut out: Vec<(Id, Rational)> = Vec::with_capacity(fs.len());
        for &(b, e) in fs.iter() {
            // What the rewrites need of the base, read without cloning the
            // node (a sum's terms, a function's arguments): this runs for every
            // factor of every product built.
            let base = match self.node(b) {
                Node::Num(n) => Base::Num(*n),
                Node::Func {
                    func: Func::Abs,
                    args,
                } => Base::Abs(args[0]),
                Node::Func {
                    func: Func::Sign, ..
                } => Base::Sign,
                Node::Pow { base, exp } => Base::Pow(*base, *exp),
                Node::Add { .. } => Base::Add,
                _ => Base::Other,
            };
            match base {
                Base::Num(n) => {
                    let (c, rest) = self.num_pow(n, e);
                    if !c.is_one() || rest != Some((n, e)) {
                        changed = true;
                    }
                    *coeff = coeff.mul(c);
                    if let Some((nb, ne)) = rest {
                        let nb = self.num(nb);
                        out.push((nb, ne));
                    }
                }
                Base::Abs(arg) if e.is_integer() && e.numer().abs() >= 2 => {
                    let n = e.numer();
                    let even = n - n % 2;
                    out.push((arg, Rational::int(even)));
                    if n % 2 != 0 {
                        out.push((b, Rational::int(n % 2)));
                    }
                    changed = true;
                }
                Base::Sign if e.is_integer() && e.numer().abs() >= 3 => {
                    // sign(u)^n = sign(u)^(±1 or ±2) by parity, negative n too:
                    // `1/sign(u)^3` must be the node that its text parses back to
                    let n = e.numer();
                    let reduced = if n % 2 != 0 { 1 } else { 2 };
                    out.push((b, Rational::int(reduced * n.signum())));
                    changed = true;
                }
                Base::Pow(base, exp) if e.is_integer() && !e.is_one() => {
                    // (b^y)^n = b^(n*y): a symbolic power is one factor with exponent 1
                    let n = self.num(Num::Rat(e));
                    let ne = self.mul(&[exp, n]);
                    let p = self.pow(base, ne);
                    out.push((p, Rational::ONE));
                    changed = true;
                }
                Base::Add if e.is_integer() && self.leading_negative(b) => {
                    // (-s)^n = (-1)^n s^n: sums under integer powers start positive
                    let nb = self.neg(b);
                    if e.numer() % 2 != 0 {
                        *coeff = coeff.neg();
                    }
                    out.push((nb, e));
                    changed = true;
                }
                _ => out.push((b, e)),
            }
        }
        (out, changed)
    }

    /// `sign(u)` against `u^n` and `|u|` among the factors; whether any changed.
    fn cancel_signs(&mut self, out: &mut Vec<(Id, Rational)>) -> bool {
        let mut changed = false;
        let mut i = 0;
        while i < out.len() {
            let (b, e) = out[i];
            let u = match self.node(b) {
                Node::Func {
                    func: Func::Sign,
                    args,
                } if e == Rational::ONE || e == Rational::int(2) => args[0],
                _ => {
                    i += 1;
                    continue;
                }
            };
            let abs_u = self.find_abs(out, u);
            let pos_u = out
                .iter()
                .position(|f| f.0 == u && f.1.is_integer() && f.1.numer() >= 1);
            if e == Rational::ONE {
                if let Some(j) = abs_u {
                    // sign(u) * |u|^k  (k = 1 after the pass above)
                    let k = out[j].1;
                    if k == Rational::ONE {
                        out[j] = (u, Rational::ONE);
                        out.remove(i);
                        changed = true;
                        continue;
                    }
                }
                // n >= 1, so n - 1 cannot overflow; without it the factors stay.
                let lowered = pos_u.and_then(|j| Some((j, out[j].1.checked_sub(Rational::ONE)?)));
                if let Some((j, m)) = lowered {
                    let abs = self.abs(u);
                    out[j].1 = m;
                    out[i] = (abs, Rational::ONE);
                    changed = true;
                    i += 1;
                    continue;
                }
            } else if abs_u.is_some() || pos_u.is_some() {
                // sign(u)^2 is 1 wherever u != 0, and the cofactor vanishes at u = 0.
                out.remove(i);
                changed = true;
                continue;
            }
            i += 1;
        }
        changed
    }

    fn find_abs(&self, fs: &[(Id, Rational)], u: Id) -> Option<usize> {
        fs.iter().position(|&(b, e)| {
            e.is_integer()
                && e.numer() >= 1
                && matches!(self.node(b), Node::Func { func: Func::Abs, args } if args[0] == u)
        })
    }

    /// `n^e` split into a numeric coefficient and, when not exact, a remaining
    /// factor `(base, exponent)` with `0 < exponent < 1`; NaN for a negative
    /// base and a non-integer exponent, as `powf` gives.
    fn num_pow(&mut self, n: Num, e: Rational) -> (Num, Option<(Num, Rational)>) {
        if let Some(k) = e.as_integer() {
            return (n.powi(k), None);
        }
        match n {
            Num::Float(f) => (Num::float(f.powf(e.to_f64())), None),
            Num::Rat(r) => {
                if r.is_zero() {
                    return if e.is_negative() {
                        (Num::float(f64::INFINITY), None)
                    } else {
                        (Num::ZERO, None)
                    };
                }
                if r.is_one() {
                    return (Num::ONE, None);
                }
                if r.is_negative() {
                    // As `powf` (the evaluator and the generated code): a
                    // non-integer power of a negative number is NaN, so
                    // `(-8)^(1/3)` is not −2 here while `x^(1/3)` is NaN at x = −8.
                    return (Num::float(f64::NAN), None);
                }
                if let Some(root) = r.exact_root(e.denom()) {
                    return (Num::Rat(root).powi(e.numer()), None);
                }
                let k = e.floor();
                let Some(frac) = e.checked_sub(Rational::int(k)) else {
                    // Not representable: n^e stays as it is.
                    return (Num::ONE, Some((n, e)));
                };
                let c = Num::Rat(r).powi(k);
                match root_split(r, frac) {
                    Some((outside, inside)) => {
                        let rest = (!inside.is_one())
                            .then_some((Num::Rat(inside), Rational::new(1, frac.denom())));
                        match rest {
                            Some((b, Some(f))) => (c.mul(Num::Rat(outside)), Some((b, f))),
                            Some((_, None)) => (c, Some((Num::Rat(r), frac))),
                            None => (c.mul(Num::Rat(outside)), None),
                        }
                    }
                    None => (c, Some((Num::Rat(r), frac))),
                }
            }
        }
    }

    // ----- powers ----------------------------------------------------------

    /// `base ^ exp` for any exponent.
    pub fn pow(&mut self, base: Id, exp: Id) -> Id {
        match self.node(exp) {
            Node::Num(Num::Rat(r)) => {
                let r = *r;
                self.pow_rat(base, r)
            }
            Node::Num(Num::Float(f)) => {
                let f = *f;
                if let Some(b) = self.as_f64(base) {
                    return self.float(b.powf(f));
                }
                if f == 0.0 {
                    return self.one();
                }
                if f == 1.0 {
                    return base;
                }
                self.intern(Node::Pow { base, exp })
            }
            _ => {
                if self.is_one(base) {
                    return base;
                }
                if let Node::Pow { base: b, exp: e } = self.node(base).clone() {
                    // (b^e)^y = b^(e*y) is valid where b^e is defined and positive;
                    // we only merge when the inner exponent is symbolic too.
                    let ee = self.mul(&[e, exp]);
                    return self.pow(b, ee);
                }
                self.intern(Node::Pow { base, exp })
            }
        }
    }

    /// `base ^ n` for an integer `n`.
    pub fn powi(&mut self, base: Id, n: i64) -> Id {
        self.pow_rat(base, Rational::int(n))
    }

    /// `base ^ r` for an exact rational `r`.
    pub fn pow_rat(&mut self, base: Id, r: Rational) -> Id {
        if r.is_zero() {
            return self.one();
        }
        if r.is_one() {
            return base;
        }
        match self.node(base).clone() {
            Node::Num(n) => {
                let b = self.num(n);
                self.finish_mul(Num::ONE, vec![(b, r)])
            }
            Node::Mul { coeff, factors } => {
                if let Some(k) = r.as_integer() {
                    let c = coeff.powi(k);
                    let fs: Option<Vec<(Id, Rational)>> = factors
                        .iter()
                        .map(|&(b, e)| Some((b, e.checked_mul(r)?)))
                        .collect();
                    return match fs {
                        Some(fs) => self.finish_mul(c, fs),
                        // An exponent e*r past i64: the power of the whole
                        // product, with the exponent as a float (never a
                        // wrong exponent).
                        None => {
                            let f = self.float(r.to_f64());
                            self.intern(Node::Pow { base, exp: f })
                        }
                    };
                }
                if coeff.is_one() && factors.len() == 1 {
                    let (u, e) = factors[0];
                    if let Some(k) = e.as_integer() {
                        if k % 2 == 0 {
                            // (u^(2m))^r = |u|^(2m r)
                            let a = self.abs(u);
                            if let Some(er) = e.checked_mul(r) {
                                return self.pow_rat(a, er);
                            }
                        }
                    } else if let Some(er) = e.checked_mul(r) {
                        // (u^(p/q))^r with non-integer p/q: u >= 0 wherever defined
                        return self.finish_mul(Num::ONE, vec![(u, er)]);
                    }
                }
                self.finish_mul(Num::ONE, vec![(base, r)])
            }
            Node::Pow { base: b, exp } if r.is_integer() => {
                let rr = self.num(Num::Rat(r));
                let e = self.mul(&[exp, rr]);
                self.pow(b, e)
            }
            _ => self.finish_mul(Num::ONE, vec![(base, r)]),
        }
    }

    /// `base ^ (e + k)`: exact when `e + k` fits an `i64` fraction, else with
    /// the exponent as a float (`x^-9223372036854775807` differentiates to
    /// `-9223372036854775807 * x^-9.223372036854776e18`, never to a wrong power).
    pub(crate) fn pow_shifted(&mut self, base: Id, e: Rational, k: Rational) -> Id {
        match e.checked_add(k) {
            Some(r) => self.pow_rat(base, r),
            None => {
                let f = self.float(e.to_f64() + k.to_f64());
                self.pow(base, f)
            }
        }
    }

    /// `sqrt(a) = a^(1/2)`.
    pub fn sqrt(&mut self, a: Id) -> Id {
        self.pow_rat(a, Rational::HALF)
    }
}

/// `r^(p/q) = outside * inside^(1/q)` with `inside` a positive integer free of
/// `q`-th powers (found by trial division up to 2^16); `None` when the numbers
/// do not fit or `r < 0` with even `q`.
fn root_split(r: Rational, frac: Rational) -> Option<(Rational, Rational)> {
    let (p, q) = (frac.numer(), frac.denom());
    let s = r.checked_pow(p)?;
    if s.is_negative() && q % 2 == 0 {
        return None;
    }
    let qu = u32::try_from(q).ok()?;
    // s = a/b, s^(1/q) = (a b^(q-1))^(1/q) / b
    let b = s.denom();
    let m = (s.numer().unsigned_abs() as u128).checked_mul((b as u128).checked_pow(qu - 1)?)?;
    let mut m = u64::try_from(m).ok()?;
    let mut outside: u64 = 1;
    let mut d: u64 = 2;
    while d <= 65536 {
        let Some(dq) = d.checked_pow(qu) else { break };
        if dq > m {
            break;
        }
        while m % dq == 0 {
            m /= dq;
            outside = outside.checked_mul(d)?;
        }
        d += 1;
    }
    let sign = if s.is_negative() { -1 } else { 1 };
    let out = Rational::new(sign * i64::try_from(outside).ok()?, b)?;
    Some((out, Rational::int(i64::try_from(m).ok()?)))
}

/// Coefficients `1.0` and `-1.0` are the exact `1` and `-1` (a unit factor
/// prints as nothing, so it must not carry float-ness).
fn unit_coeff(c: Num) -> Num {
    if c.is_one() {
        Num::ONE
    } else if c.to_f64() == -1.0 {
        Num::MINUS_ONE
    } else {
        c
    }
}

/// The kind of a product's base as [`Ctx::rewrite_factor_powers`] reads it.
#[derive(Clone, Copy)]
enum Base {
    Num(Num),
    /// `abs(arg)`
    Abs(Id),
    Sign,
    /// `base ^ exp`
    Pow(Id, Id),
    Add,
    Other,
}
