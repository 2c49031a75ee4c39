//! Simplification, expansion, factoring of common factors and trigonometric
//! simplification. All are memoised or linear in the DAG size per call.
//!
//! The canonical constructors already fold constants, collect like terms and
//! factors and apply the `abs`/`sign` product rules (see `construct.rs`).
//! [`Ctx::simplify`] rebuilds bottom-up (so substituted or differentiated
//! expressions get those rules everywhere) and adds the Pythagorean rule
//! `c1*M*sin(u)^2 + c2*M*cos(u)^2 = c1*M + (c2 - c1)*M*cos(u)^2` (so
//! `a*sin(t)^2 + a*cos(t)^2 = a`).

use crate::arena::Ctx;
use crate::arena::FxMap;
use crate::node::{Func, Id, Node};
use crate::num::{Num, Rational};

impl Ctx {
    /// Simplify (see the module docs). Memoised; idempotent on its results.
    pub fn simplify(&mut self, e: Id) -> Id {
        if let Some(&r) = self.simplify_memo.get(&e) {
            return r;
        }
        let kids = self.children(e);
        let new: Vec<Id> = kids.iter().map(|&k| self.simplify(k)).collect();
        let mut r = if new == kids {
            e
        } else {
            self.rebuild(e, &new)
        };
        if matches!(self.node(r), Node::Add { .. }) {
            r = self.pythagoras(r);
        }
        self.simplify_memo.insert(e, r);
        r
    }

    /// The factors of a term: a product's `(base, exponent)` list, or `[(t, 1)]`.
    pub(crate) fn factors_of(&self, t: Id) -> Vec<(Id, Rational)> {
        match self.node(t) {
            Node::Mul { factors, .. } => factors.clone(),
            _ => vec![(t, Rational::ONE)],
        }
    }

    /// Apply the Pythagorean identity to a sum: for each angle `u` with both
    /// `sin(u)^(2k)` and `cos(u)^(2m)` in its terms, try rewriting every even
    /// power of `cos(u)` as powers of `1 - sin(u)^2` (and, separately, `sin`
    /// as `1 - cos^2`), expanding only the new binomials; keep a candidate
    /// when it has fewer summands (ties: smaller tree). Repeats until no
    /// candidate improves.
    fn pythagoras(&mut self, e: Id) -> Id {
        let mut cur = e;
        for _ in 0..16 {
            let angles = self.trig_square_angles(cur);
            if angles.is_empty() {
                return cur;
            }
            let score = |cx: &mut Ctx, x: Id| (cx.summands(x).len(), cx.tree_size(&[x]));
            let mut best = (cur, score(self, cur));
            for u in angles {
                for from in [Func::Cos, Func::Sin] {
                    let cand = self.rewrite_square(cur, u, from);
                    let sc = score(self, cand);
                    if sc < best.1 {
                        best = (cand, sc);
                    }
                }
            }
            if best.0 == cur {
                return cur;
            }
            cur = best.0;
        }
        cur
    }

    /// Angles `u` such that the terms of the sum `e` contain both an even power
    /// (>= 2) of `sin(u)` and one of `cos(u)`, in order of first appearance.
    fn trig_square_angles(&self, e: Id) -> Vec<Id> {
        let Node::Add { terms, .. } = self.node(e) else {
            return vec![];
        };
        let mut sins: Vec<Id> = Vec::new();
        let mut coss: Vec<Id> = Vec::new();
        for &(t, _) in terms {
            for (b, ex) in self.factors_of(t) {
                if !(ex.is_integer() && ex.numer() >= 2) {
                    continue;
                }
                if let Node::Func { func, args } = self.node(b) {
                    match func {
                        Func::Sin if !sins.contains(&args[0]) => sins.push(args[0]),
                        Func::Cos if !coss.contains(&args[0]) => coss.push(args[0]),
                        _ => {}
                    }
                }
            }
        }
        sins.into_iter().filter(|u| coss.contains(u)).collect()
    }

    /// Replace `from(u)^k` (`k >= 2`) in every term of the sum `e` by
    /// `from(u)^(k mod 2) * (1 - other(u)^2)^(k div 2)`, expanding that binomial.
    fn rewrite_square(&mut self, e: Id, u: Id, from: Func) -> Id {
        let (constant, terms) = match self.node(e) {
            Node::Add { constant, terms } => (*constant, terms.clone()),
            _ => return e,
        };
        let (f_u, other) = if from == Func::Cos {
            (self.cos(u), self.sin(u))
        } else {
            (self.sin(u), self.cos(u))
        };
        let o2 = self.powi(other, 2);
        let one = self.one();
        let binom = self.sub(one, o2);
        let k0 = self.num(constant);
        let mut pieces: Vec<(Num, Id)> = vec![(Num::ONE, k0)];
        for (t, c) in terms {
            let fs = self.factors_of(t);
            let hit = fs
                .iter()
                .position(|&(b, ex)| b == f_u && ex.is_integer() && ex.numer() >= 2);
            let Some(i) = hit else {
                pieces.push((c, t));
                continue;
            };
            let k = fs[i].1.numer();
            let mut rest = fs.clone();
            rest[i].1 = Rational::int(k % 2);
            let r = self.finish_mul(Num::ONE, rest);
            let pw = self.powi(binom, k / 2);
            let pw = self.expand(pw);
            for s in self.summands(pw) {
                let m = self.mul(&[s, r]);
                pieces.push((c, m));
            }
        }
        self.linear_combination(&pieces)
    }

    /// The summands of `e` as separate nodes (`coefficient * term` each, and the
    /// constant if nonzero).
    pub fn summands(&mut self, e: Id) -> Vec<Id> {
        if !matches!(self.node(e), Node::Add { .. }) {
            return vec![e];
        }
        match self.node(e).clone() {
            Node::Add { constant, terms } => {
                let mut out = Vec::with_capacity(terms.len() + 1);
                if !constant.is_zero() {
                    out.push(self.num(constant));
                }
                for (t, c) in terms {
                    out.push(self.scale(c, t));
                }
                out
            }
            _ => vec![e],
        }
    }

    /// Distribute products and positive integer powers over sums, everywhere
    /// (also inside function arguments). Memoised.
    pub fn expand(&mut self, e: Id) -> Id {
        if let Some(&r) = self.expand_memo.get(&e) {
            return r;
        }
        let r = match self.node(e).clone() {
            Node::Num(_) | Node::Sym(_) => e,
            Node::Add { .. } => {
                let kids = self.children(e);
                let new: Vec<Id> = kids.iter().map(|&k| self.expand(k)).collect();
                self.rebuild(e, &new)
            }
            Node::Mul { coeff, factors } => {
                self.distribute_product(coeff, &factors, &mut |cx, b| (cx.expand(b), true))
            }
            Node::Pow { base, exp } => {
                let b = self.expand(base);
                let x = self.expand(exp);
                self.pow(b, x)
            }
            Node::Func { func, args } => {
                let new: Vec<Id> = args.iter().map(|&a| self.expand(a)).collect();
                self.apply(func, &new)
            }
        };
        self.expand_memo.insert(e, r);
        // Expansion is idempotent (the proptests check it): an expanded form
        // asked again (trig_simplify expands what `shortest` expanded) is
        // found, not walked again.
        self.expand_memo.entry(r).or_insert(r);
        r
    }

    /// An upper bound, saturating at `cap`, of the terms [`expand`](Self::expand)
    /// writes for `e` or for any subexpression it expands on the way (the
    /// arguments of functions, bases, exponents): a sum has at most the terms
    /// of its parts, a product the product of its factors', `(k terms)^n` at
    /// most `C(n + k − 1, k − 1)`. Cheap (one walk of the DAG): a caller asks
    /// it before an expansion that is only worth trying when small.
    pub fn expansion_bound(&self, e: Id, cap: usize) -> usize {
        let mut memo = FxMap::default();
        let (terms, work) = self.expansion_bound_memo(e, cap, &mut memo);
        terms.max(work)
    }

    /// (terms of the expansion, largest expansion on the way), each ≤ `cap`.
    fn expansion_bound_memo(
        &self,
        e: Id,
        cap: usize,
        memo: &mut FxMap<Id, (usize, usize)>,
    ) -> (usize, usize) {
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let r = match self.node(e) {
            Node::Num(_) | Node::Sym(_) => (1, 1),
            Node::Add { terms, .. } => {
                let (mut n, mut w) = (1usize, 0usize);
                for &(t, _) in terms {
                    let (tn, tw) = self.expansion_bound_memo(t, cap, memo);
                    n = n.saturating_add(tn).min(cap);
                    w = w.max(tw);
                }
                (n, w.max(n))
            }
            Node::Mul { factors, .. } => {
                let (mut n, mut w) = (1usize, 0usize);
                for &(b, ex) in factors {
                    let (bn, bw) = self.expansion_bound_memo(b, cap, memo);
                    let f = match ex.as_integer() {
                        Some(k) if k > 0 && bn > 1 => multinomial_bound(k as u64, bn as u64, cap),
                        _ => 1,
                    };
                    n = n.saturating_mul(f).min(cap);
                    w = w.max(bw).max(n);
                }
                (n, w)
            }
            Node::Pow { base, exp } => {
                let (_, bw) = self.expansion_bound_memo(*base, cap, memo);
                let (_, xw) = self.expansion_bound_memo(*exp, cap, memo);
                (1, bw.max(xw))
            }
            Node::Func { args, .. } => {
                let w = args
                    .iter()
                    .map(|&a| self.expansion_bound_memo(a, cap, memo).1)
                    .max()
                    .unwrap_or(1);
                (1, w)
            }
        };
        memo.insert(e, r);
        r
    }

    /// [`expand`](Self::expand) only where it separates `vars`: products and
    /// positive integer powers are distributed over the sums that depend on
    /// a symbol of `vars`, and a subexpression free of them stays whole,
    /// however large its expansion would be (`(x + 1)^100 * z` stays one
    /// term). The summands of the result are monomials in `vars` times
    /// coefficients free of them (or terms where a symbol of `vars` sits in a
    /// base that is no polynomial in it): what reading off a polynomial in
    /// `vars` needs, without the cost and the cancellation of expanding the
    /// coefficients.
    pub fn expand_in(&mut self, e: Id, vars: &[Id]) -> Id {
        let mut memo = FxMap::default();
        self.expand_in_memo(e, vars, &mut memo)
    }

    fn reads_any(&self, e: Id, vars: &[Id]) -> bool {
        vars.iter().any(|&v| self.depends_on(e, v))
    }

    fn expand_in_memo(&mut self, e: Id, vars: &[Id], memo: &mut FxMap<Id, Id>) -> Id {
        if !self.reads_any(e, vars) {
            return e;
        }
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let r = match self.node(e).clone() {
            Node::Num(_) | Node::Sym(_) => e,
            Node::Add { .. } => {
                let kids = self.children(e);
                let new: Vec<Id> = kids
                    .iter()
                    .map(|&k| self.expand_in_memo(k, vars, memo))
                    .collect();
                self.rebuild(e, &new)
            }
            Node::Mul { coeff, factors } => {
                self.distribute_product(coeff, &factors, &mut |cx, b| {
                    let be = cx.expand_in_memo(b, vars, memo);
                    (be, cx.reads_any(be, vars))
                })
            }
            Node::Pow { base, exp } => {
                let b = self.expand_in_memo(base, vars, memo);
                let x = self.expand_in_memo(exp, vars, memo);
                self.pow(b, x)
            }
            Node::Func { func, args } => {
                let new: Vec<Id> = args
                    .iter()
                    .map(|&a| self.expand_in_memo(a, vars, memo))
                    .collect();
                self.apply(func, &new)
            }
        };
        memo.insert(e, r);
        r
    }

    /// `coeff · Π bᵢ^eᵢ` distributed: `base` gives each factor's base
    /// expanded and whether its sums may be split (a sum raised to a positive
    /// integer power is multiplied out; another power's summands are split
    /// only then), like terms merged after every step. The one product rule of
    /// [`expand`](Self::expand) and [`expand_in`](Self::expand_in).
    fn distribute_product(
        &mut self,
        coeff: Num,
        factors: &[(Id, Rational)],
        base: &mut dyn FnMut(&mut Self, Id) -> (Id, bool),
    ) -> Id {
        let mut acc = vec![self.num(coeff)];
        for &(b, ex) in factors {
            let (be, open) = base(self, b);
            let is_sum = open && matches!(self.node(be), Node::Add { .. });
            match ex.as_integer() {
                Some(n) if n > 0 && is_sum => {
                    let parts = self.summands(be);
                    for _ in 0..n {
                        acc = self.distribute(&acc, &parts);
                        acc = self.collect_like_terms(&acc);
                    }
                }
                _ => {
                    let p = self.pow_rat(be, ex);
                    let parts = if open { self.summands(p) } else { vec![p] };
                    acc = self.distribute(&acc, &parts);
                    acc = self.collect_like_terms(&acc);
                }
            }
        }
        self.add(&acc)
    }

    /// Merge the like terms of a list of summands (`x + 2x -> 3x`): keeps the
    /// partial products of [`expand`](Self::expand) at the size of the result,
    /// so `(x + 1)^n` costs O(n^2) products instead of 2^n.
    fn collect_like_terms(&mut self, terms: &[Id]) -> Vec<Id> {
        let sum = self.add(terms);
        self.summands(sum)
    }

    fn distribute(&mut self, a: &[Id], b: &[Id]) -> Vec<Id> {
        let mut out = Vec::with_capacity(a.len() * b.len());
        for &x in a {
            for &y in b {
                // `mul` is a function of its arguments (hash-consed nodes), so a
                // pair seen before gives the same node without rebuilding it.
                let p = match self.mul2_memo.get(&(x, y)) {
                    Some(&p) => p,
                    None => {
                        let p = self.mul(&[x, y]);
                        self.mul2_memo.insert((x, y), p);
                        p
                    }
                };
                if matches!(self.node(p), Node::Add { .. }) {
                    let s = self.summands(p);
                    out.extend(s);
                } else if !self.is_zero(p) {
                    out.push(p);
                }
            }
        }
        out
    }

    /// Pull factors common to every term of a sum out of it, recursively:
    /// `s1^2*cos(z) + s2^2*cos(z) -> cos(z)*(s1^2 + s2^2)`. Only symbolic
    /// factors with positive exponents are pulled out (numeric content stays
    /// inside: a number times a single sum is always distributed).
    ///
    /// Memoised (a shared subexpression is factored once; without the memo the
    /// walk was over the expression written out as a tree).
    pub fn factor_terms(&mut self, e: Id) -> Id {
        if let Some(&r) = self.factor_memo.get(&e) {
            return r;
        }
        let r = self.factor_terms_node(e);
        self.factor_memo.insert(e, r);
        r
    }

    fn factor_terms_node(&mut self, e: Id) -> Id {
        let kids = self.children(e);
        let new: Vec<Id> = kids.iter().map(|&k| self.factor_terms(k)).collect();
        let r = if new == kids {
            e
        } else {
            self.rebuild(e, &new)
        };
        let (constant, terms) = match self.node(r) {
            Node::Add { constant, terms } => (*constant, terms.clone()),
            _ => return r,
        };
        if !constant.is_zero() {
            return r;
        }
        let mut common: Vec<(Id, Rational)> = self
            .factors_of(terms[0].0)
            .into_iter()
            .filter(|f| !f.1.is_negative())
            .collect();
        for &(t, _) in &terms[1..] {
            let fs = self.factors_of(t);
            common = common
                .into_iter()
                .filter_map(|(b, e)| {
                    fs.iter()
                        .find(|f| f.0 == b && !f.1.is_negative())
                        .map(|f| (b, e.min(f.1)))
                })
                .collect();
            if common.is_empty() {
                return r;
            }
        }
        let common_id = self.finish_mul(Num::ONE, common.clone());
        let inv: Vec<(Id, Rational)> = common.iter().map(|&(b, e)| (b, e.neg())).collect();
        let inv_id = self.finish_mul(Num::ONE, inv);
        let mut rest = Vec::with_capacity(terms.len());
        for (t, c) in terms {
            let q = self.mul(&[t, inv_id]);
            rest.push((c, q));
        }
        let inner = self.linear_combination(&rest);
        self.mul(&[common_id, inner])
    }

    /// Trigonometric simplification: expand `sin`/`cos` of sums (angle
    /// addition), expand, rewrite `cos(u)^2 -> 1 - sin(u)^2`, expand again,
    /// pull out common factors; returns the smallest (by tree size) of that
    /// result and the plain [`Ctx::simplify`] result (ties keep the latter).
    pub fn trig_simplify(&mut self, e: Id) -> Id {
        let plain = self.simplify(e);
        let mut memo = FxMap::default();
        let a = self.expand_trig(plain, &mut memo);
        let a = self.expand(a);
        let mut memo2 = FxMap::default();
        let b = self.cos2_to_sin2(a, &mut memo2);
        let b = self.expand(b);
        let b = self.simplify(b);
        let b = self.factor_terms(b);
        let plain_f = self.factor_terms(plain);
        let mut best = plain;
        for cand in [plain_f, b] {
            if self.tree_size(&[cand]) < self.tree_size(&[best]) {
                best = cand;
            }
        }
        best
    }

    fn expand_trig(&mut self, e: Id, memo: &mut FxMap<Id, Id>) -> Id {
        // Without a `sin` or `cos` nothing below is rewritten.
        if self.meta[e.index()].trig == 0 {
            return e;
        }
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let kids = self.children(e);
        let new: Vec<Id> = kids.iter().map(|&k| self.expand_trig(k, memo)).collect();
        let r0 = if new == kids {
            e
        } else {
            self.rebuild(e, &new)
        };
        let r = match self.node(r0).clone() {
            Node::Func {
                func: f @ (Func::Sin | Func::Cos),
                args,
            } => match self.split_sum(args[0]) {
                Some((a, b)) => {
                    let (sa, ca) = (self.sin(a), self.cos(a));
                    let (sb, cb) = (self.sin(b), self.cos(b));
                    let (sa, ca) = (self.expand_trig(sa, memo), self.expand_trig(ca, memo));
                    let (sb, cb) = (self.expand_trig(sb, memo), self.expand_trig(cb, memo));
                    if f == Func::Sin {
                        let p = self.mul(&[sa, cb]);
                        let q = self.mul(&[ca, sb]);
                        self.add(&[p, q])
                    } else {
                        let p = self.mul(&[ca, cb]);
                        let q = self.mul(&[sa, sb]);
                        self.sub(p, q)
                    }
                }
                None => r0,
            },
            _ => r0,
        };
        memo.insert(e, r);
        r
    }

    /// `a + b` split of a sum with at least two symbolic terms: the first term
    /// and the rest (with the constant).
    fn split_sum(&mut self, u: Id) -> Option<(Id, Id)> {
        let (constant, terms) = match self.node(u) {
            Node::Add { constant, terms } if terms.len() >= 2 => (*constant, terms.clone()),
            _ => return None,
        };
        let first = self.scale(terms[0].1, terms[0].0);
        let k = self.num(constant);
        let mut pairs = vec![(Num::ONE, k)];
        pairs.extend(terms[1..].iter().map(|&(t, c)| (c, t)));
        let rest = self.linear_combination(&pairs);
        Some((first, rest))
    }

    fn cos2_to_sin2(&mut self, e: Id, memo: &mut FxMap<Id, Id>) -> Id {
        // Without a `cos` nothing below is rewritten (a canonical node built
        // again from its own children is itself).
        if self.meta[e.index()].trig & crate::arena::TRIG_COS == 0 {
            return e;
        }
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let r = match self.node(e).clone() {
            Node::Mul { coeff, factors } => {
                let mut parts = vec![self.num(coeff)];
                for (b, ex) in factors {
                    let nb = self.cos2_to_sin2(b, memo);
                    match (self.node(nb).clone(), ex.as_integer()) {
                        (
                            Node::Func {
                                func: Func::Cos,
                                args,
                            },
                            Some(k),
                        ) if k >= 2 => {
                            let s = self.sin(args[0]);
                            let s2 = self.powi(s, 2);
                            let one = self.one();
                            let c2 = self.sub(one, s2);
                            parts.push(self.powi(c2, k / 2));
                            if k % 2 == 1 {
                                parts.push(nb);
                            }
                        }
                        _ => parts.push(self.pow_rat(nb, ex)),
                    }
                }
                self.mul(&parts)
            }
            _ => {
                let kids = self.children(e);
                let new: Vec<Id> = kids.iter().map(|&k| self.cos2_to_sin2(k, memo)).collect();
                if new == kids {
                    e
                } else {
                    self.rebuild(e, &new)
                }
            }
        };
        memo.insert(e, r);
        r
    }
}

/// `C(n + k − 1, k − 1)`, the monomials of `(k terms)^n`, saturating at `cap`.
fn multinomial_bound(n: u64, k: u64, cap: usize) -> usize {
    let cap = cap as u64;
    // C(n + k − 1, m) with m = min(n, k − 1), built up one factor at a time:
    // every partial product is itself a binomial coefficient, so exact.
    let m = n.min(k - 1);
    let mut c: u64 = 1;
    for i in 1..=m {
        c = match c.checked_mul(n + k - i) {
            Some(v) => v / i,
            None => return cap as usize,
        };
        if c >= cap {
            return cap as usize;
        }
    }
    c.min(cap) as usize
}
