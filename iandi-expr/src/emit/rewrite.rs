//! Rules 1–3 of [`super::optimize_expr`]: common factors out of sums,
//! monomials cancelled into sums, negation into sums.
//!
//! The rules run on a hash-consed copy of the expression ([`Pool`]): every
//! distinct subtree is one small integer, so comparing two factors, finding a
//! base among a term's factors and counting bases over a sum's terms are
//! constant-time lookups instead of deep tree comparisons, and a subtree that
//! occurs several times is rewritten once. The result is the tree the rules
//! give on the tree itself (the rules are functions of the structure only).

use super::program::IrExpr;
use crate::arena::FxMap;
use crate::node::Func;
use crate::num::Num;

/// Rules 1–3, bottom up.
pub(super) fn rewrite(e: &IrExpr) -> IrExpr {
    let mut pool = Pool::default();
    let id = pool.add_ir(e);
    let r = pool.rewrite(id);
    pool.tree(r)
}

/// A hash-consed expression node: [`IrExpr`] with operands as [`Pool`] ids.
#[derive(Clone, PartialEq, Eq, Hash)]
enum N {
    Lit(Num),
    Sym(String),
    Tmp(usize),
    Neg(u32),
    Sum(Vec<(bool, u32)>),
    Prod(Vec<u32>, Vec<u32>),
    Powi(u32, i32),
    Sqrt(u32),
    Powf(u32, u32),
    Call(Func, Vec<u32>),
}

/// Distinct nodes (structurally equal trees have one id) and the rewrite of
/// each node rewritten so far.
#[derive(Default)]
struct Pool {
    nodes: Vec<N>,
    ids: FxMap<N, u32>,
    rewritten: FxMap<u32, u32>,
}

/// A product term: literal factors and `(base, exponent)` factors.
type Monomial = (Vec<u32>, Vec<(u32, i32)>);

impl Pool {
    fn intern(&mut self, n: N) -> u32 {
        if let Some(&id) = self.ids.get(&n) {
            return id;
        }
        let id = self.nodes.len() as u32;
        self.nodes.push(n.clone());
        self.ids.insert(n, id);
        id
    }

    fn node(&self, id: u32) -> &N {
        &self.nodes[id as usize]
    }

    fn add_ir(&mut self, e: &IrExpr) -> u32 {
        let n = match e {
            IrExpr::Lit(v) => N::Lit(*v),
            IrExpr::Sym(s) => N::Sym(s.clone()),
            IrExpr::Tmp(k) => N::Tmp(*k),
            IrExpr::Neg(a) => N::Neg(self.add_ir(a)),
            IrExpr::Sum(parts) => N::Sum(parts.iter().map(|(n, p)| (*n, self.add_ir(p))).collect()),
            IrExpr::Prod(n, d) => N::Prod(
                n.iter().map(|x| self.add_ir(x)).collect(),
                d.iter().map(|x| self.add_ir(x)).collect(),
            ),
            IrExpr::Powi(b, k) => N::Powi(self.add_ir(b), *k),
            IrExpr::Sqrt(b) => N::Sqrt(self.add_ir(b)),
            IrExpr::Powf(b, x) => N::Powf(self.add_ir(b), self.add_ir(x)),
            IrExpr::Call(f, a) => N::Call(*f, a.iter().map(|x| self.add_ir(x)).collect()),
        };
        self.intern(n)
    }

    fn tree(&self, id: u32) -> IrExpr {
        let b = |x: u32| Box::new(self.tree(x));
        let v = |xs: &[u32]| xs.iter().map(|&x| self.tree(x)).collect::<Vec<_>>();
        match self.node(id) {
            N::Lit(v) => IrExpr::Lit(*v),
            N::Sym(s) => IrExpr::Sym(s.clone()),
            N::Tmp(k) => IrExpr::Tmp(*k),
            N::Neg(a) => IrExpr::Neg(b(*a)),
            N::Sum(parts) => IrExpr::Sum(parts.iter().map(|&(n, p)| (n, self.tree(p))).collect()),
            N::Prod(n, d) => IrExpr::Prod(v(n), v(d)),
            N::Powi(x, k) => IrExpr::Powi(b(*x), *k),
            N::Sqrt(x) => IrExpr::Sqrt(b(*x)),
            N::Powf(x, y) => IrExpr::Powf(b(*x), b(*y)),
            N::Call(f, a) => IrExpr::Call(*f, v(a)),
        }
    }

    fn lit(&mut self, v: Num) -> u32 {
        self.intern(N::Lit(v))
    }

    fn sum(&mut self, parts: Vec<(bool, u32)>) -> u32 {
        self.intern(N::Sum(parts))
    }

    fn prod(&mut self, n: Vec<u32>, d: Vec<u32>) -> u32 {
        self.intern(N::Prod(n, d))
    }

    /// Rules 1–3 at `id` and below (memoised: a pure function of the tree).
    fn rewrite(&mut self, id: u32) -> u32 {
        if let Some(&r) = self.rewritten.get(&id) {
            return r;
        }
        let r = self.rewrite_node(id);
        self.rewritten.insert(id, r);
        r
    }

    fn rewrite_node(&mut self, id: u32) -> u32 {
        // the operands first
        let e = match self.node(id).clone() {
            N::Lit(_) | N::Sym(_) | N::Tmp(_) => id,
            N::Neg(a) => {
                let a = self.rewrite(a);
                self.intern(N::Neg(a))
            }
            N::Sum(parts) => {
                let parts = parts
                    .into_iter()
                    .map(|(n, p)| (n, self.rewrite(p)))
                    .collect();
                self.sum(parts)
            }
            N::Prod(n, d) => {
                let n = n.into_iter().map(|x| self.rewrite(x)).collect();
                let d = d.into_iter().map(|x| self.rewrite(x)).collect();
                self.prod(n, d)
            }
            N::Powi(b, k) => {
                let b = self.rewrite(b);
                self.intern(N::Powi(b, k))
            }
            N::Sqrt(b) => {
                let b = self.rewrite(b);
                self.intern(N::Sqrt(b))
            }
            N::Powf(b, x) => {
                let (b, x) = (self.rewrite(b), self.rewrite(x));
                self.intern(N::Powf(b, x))
            }
            N::Call(f, a) => {
                let a = a.into_iter().map(|x| self.rewrite(x)).collect();
                self.intern(N::Call(f, a))
            }
        };
        let e = match self.node(e).clone() {
            N::Sum(parts) => self.factor_sum(parts),
            _ => e,
        };
        let e = match self.node(e).clone() {
            N::Prod(n, d) if d.is_empty() => self.cancel_into_sum(n),
            _ => e,
        };
        match self.node(e) {
            N::Neg(a) => match self.node(*a).clone() {
                N::Neg(b) => b,
                N::Sum(parts) => {
                    let parts = parts.into_iter().map(|(n, p)| (!n, p)).collect();
                    self.sum(parts)
                }
                _ => e,
            },
            _ => e,
        }
    }

    /// A term of a sum as a product (`None` for sums, quotients and negations).
    fn monomial(&self, e: u32) -> Option<Monomial> {
        let mut lits = Vec::new();
        let mut fs = Vec::new();
        let mut push = |f: u32| match self.node(f) {
            N::Lit(_) => lits.push(f),
            N::Powi(b, k) if *k > 0 => add_factor(&mut fs, *b, *k),
            _ => add_factor(&mut fs, f, 1),
        };
        match self.node(e) {
            N::Prod(n, d) if d.is_empty() => n.iter().for_each(|&f| push(f)),
            N::Prod(..) | N::Sum(_) | N::Neg(_) => return None,
            _ => push(e),
        }
        Some((lits, fs))
    }

    fn build_monomial(&mut self, lits: Vec<u32>, fs: Vec<(u32, i32)>) -> u32 {
        let mut n = lits;
        for (b, k) in fs {
            if k == 1 {
                n.push(b);
            } else if k > 1 {
                n.push(self.intern(N::Powi(b, k)));
            }
        }
        match n.len() {
            0 => self.lit(Num::ONE),
            1 => n[0],
            _ => self.prod(n, vec![]),
        }
    }

    /// Rule 1 (greedy common-factor extraction).
    fn factor_sum(&mut self, parts: Vec<(bool, u32)>) -> u32 {
        if parts.len() < 2 {
            return self.sum(parts);
        }
        let monos: Vec<Option<Monomial>> = parts.iter().map(|&(_, p)| self.monomial(p)).collect();
        let Some((base, least)) = most_common_base(&monos) else {
            return self.sum(parts);
        };
        let mut inner = Vec::new();
        let mut rest = Vec::new();
        let mut at = None;
        for ((neg, p), m) in parts.into_iter().zip(monos) {
            match m {
                Some((lits, mut fs)) if fs.iter().any(|&(x, _)| x == base) => {
                    at.get_or_insert(rest.len());
                    for f in fs.iter_mut() {
                        if f.0 == base {
                            f.1 -= least;
                        }
                    }
                    inner.push((neg, self.build_monomial(lits, fs)));
                }
                _ => rest.push((neg, p)),
            }
        }
        let inner = self.factor_sum(inner);
        let factor = self.build_monomial(vec![], vec![(base, least)]);
        let term = self.prod(vec![factor, inner], vec![]);
        rest.insert(at.unwrap_or(0), (false, term));
        if rest.len() == 1 {
            return rest[0].1;
        }
        let r = self.factor_sum(rest);
        match self.node(r) {
            N::Sum(_) => r,
            _ => self.sum(vec![(false, r)]),
        }
    }

    /// Rule 2: `m·(… ± x/m …)` with `m` a product of non-sum factors.
    fn cancel_into_sum(&mut self, num: Vec<u32>) -> u32 {
        let sums: Vec<usize> = (0..num.len())
            .filter(|&i| matches!(self.node(num[i]), N::Sum(_)))
            .collect();
        if sums.len() != 1 || num.len() < 2 {
            return self.prod(num, vec![]);
        }
        let si = sums[0];
        let others = || num.iter().enumerate().filter(move |&(i, _)| i != si);
        let m: Vec<u32> = others()
            .filter(|(_, &f)| !matches!(self.node(f), N::Lit(_)))
            .map(|(_, &f)| f)
            .collect();
        let has_lits = others().any(|(_, &f)| matches!(self.node(f), N::Lit(_)));
        let N::Sum(parts) = self.node(num[si]).clone() else {
            return self.prod(num, vec![]);
        };
        // literals would have to be multiplied into the cancelled terms too
        if m.is_empty() || has_lits {
            return self.prod(num, vec![]);
        }
        let mut out = Vec::new();
        let mut rest = Vec::new();
        for (neg, p) in parts {
            match self.cancel_monomial(p, &m) {
                Some(c) => out.push((neg, c)),
                None => rest.push((neg, p)),
            }
        }
        if out.is_empty() {
            return self.prod(num, vec![]);
        }
        if !rest.is_empty() {
            let mut n = m;
            n.push(self.sum(rest));
            out.push((false, self.prod(n, vec![])));
        }
        self.sum(out)
    }

    /// `p · m` when the quotient `p` has every factor of `m` in its denominator.
    fn cancel_monomial(&mut self, p: u32, m: &[u32]) -> Option<u32> {
        let N::Prod(n, d) = self.node(p) else {
            return None;
        };
        let mut d = d.clone();
        for f in m {
            let i = d.iter().position(|x| x == f)?;
            d.remove(i);
        }
        let n = n.clone();
        Some(match (n.len(), d.len()) {
            (0, 0) => self.lit(Num::ONE),
            (1, 0) => n[0],
            _ => self.prod(n, d),
        })
    }
}

fn add_factor(fs: &mut Vec<(u32, i32)>, b: u32, k: i32) {
    match fs.iter_mut().find(|(x, _)| *x == b) {
        Some((_, e)) => *e = e.saturating_add(k),
        None => fs.push((b, k)),
    }
}

/// The base found in the most terms (at least two; first seen wins ties),
/// with its least exponent among them: one pass over the terms' factors
/// (a term lists each base once), counted by base.
fn most_common_base(monos: &[Option<Monomial>]) -> Option<(u32, i32)> {
    // base -> (terms containing it, least exponent); bases in order first seen
    let mut count: FxMap<u32, (usize, i32)> = FxMap::default();
    let mut order: Vec<u32> = Vec::new();
    for m in monos.iter().flatten() {
        for &(b, k) in &m.1 {
            let c = count.entry(b).or_insert_with(|| {
                order.push(b);
                (0, i32::MAX)
            });
            c.0 += 1;
            c.1 = c.1.min(k);
        }
    }
    let mut best: Option<(u32, usize, i32)> = None;
    for b in order {
        let (c, least) = count[&b];
        if c >= 2 && best.is_none_or(|(_, bc, _)| c > bc) {
            best = Some((b, c, least));
        }
    }
    best.map(|(b, _, least)| (b, least))
}
