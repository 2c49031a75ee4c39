//! Rule 4 of [`super::optimize_expr`]: sums and products of three or more
//! operands combined pairwise in order of readiness, under a simple latency
//! model (for ordering only; it never affects values).
//!
//! One bottom-up pass: each subtree is balanced and returns its latency with
//! it, so an operand's readiness is read, not recomputed from its whole
//! subtree at every level above it.

use super::cost::{CostFunction, Latency, ADD_LATENCY as ADD};
use super::program::IrExpr;

/// Rule 4, bottom up; `depth[k]` is the latency of binding `__tk`.
pub(super) fn balance_all(e: IrExpr, depth: &[u32]) -> IrExpr {
    balance_with_latency(e, depth).0
}

/// [`balance_all`] and the latency of its result (what [`latency`] of it is).
pub(super) fn balance_with_latency(e: IrExpr, depth: &[u32]) -> (IrExpr, u32) {
    let cost = |e: &IrExpr, kids: &[u32]| Latency { depth }.cost(e, kids);
    match e {
        IrExpr::Lit(_) | IrExpr::Sym(_) | IrExpr::Tmp(_) => {
            let l = cost(&e, &[]);
            (e, l)
        }
        IrExpr::Sum(parts) => {
            let parts: Vec<(bool, IrExpr, u32)> = parts
                .into_iter()
                .map(|(n, p)| {
                    let (p, l) = balance_with_latency(p, depth);
                    (n, p, l)
                })
                .collect();
            if parts.len() > 2 {
                return balance_terms(parts);
            }
            let lats: Vec<u32> = parts.iter().map(|t| t.2).collect();
            let e = IrExpr::Sum(parts.into_iter().map(|(n, p, _)| (n, p)).collect());
            let l = cost(&e, &lats);
            (e, l)
        }
        IrExpr::Prod(n, d) => {
            let mut n: Vec<(IrExpr, u32)> = n
                .into_iter()
                .map(|x| balance_with_latency(x, depth))
                .collect();
            let mut d: Vec<(IrExpr, u32)> = d
                .into_iter()
                .map(|x| balance_with_latency(x, depth))
                .collect();
            if n.len() > 2 || d.len() > 2 {
                n = balance_factors(n);
                d = balance_factors(d);
            }
            let lats: Vec<u32> = n.iter().chain(&d).map(|t| t.1).collect();
            let e = IrExpr::Prod(
                n.into_iter().map(|t| t.0).collect(),
                d.into_iter().map(|t| t.0).collect(),
            );
            let l = cost(&e, &lats);
            (e, l)
        }
        other => {
            let mut lats = Vec::new();
            let e = other.into_map_children(&mut |c| {
                let (c, l) = balance_with_latency(c, depth);
                lats.push(l);
                c
            });
            let l = cost(&e, &lats);
            (e, l)
        }
    }
}

/// Estimated latency in cycles (for ordering only; never affects values).
pub(super) fn latency(e: &IrExpr, depth: &[u32]) -> u32 {
    Latency { depth }.cost_rec(e)
}

/// A sum of three or more terms (each with its latency) as nested two-term
/// sums, the two readiest first; with the latency of the result.
fn balance_terms(parts: Vec<(bool, IrExpr, u32)>) -> (IrExpr, u32) {
    // (ready, sequence, negated, expr)
    let mut q: Vec<(u32, usize, bool, IrExpr)> = parts
        .into_iter()
        .enumerate()
        .map(|(i, (n, x, l))| (l, i, n, x))
        .collect();
    let mut seq = q.len();
    while q.len() > 1 {
        q.sort_by_key(|t| (t.0, t.1));
        let (ra, _, na, a) = q.remove(0);
        let (rb, _, nb, b) = q.remove(0);
        let (neg, parts) = match (na, nb) {
            (false, false) => (false, vec![(false, a), (false, b)]),
            (false, true) => (false, vec![(false, a), (true, b)]),
            (true, false) => (false, vec![(false, b), (true, a)]),
            (true, true) => (true, vec![(false, a), (false, b)]),
        };
        // the latency model of a two-term sum: the later operand, plus one add
        q.push((ra.max(rb) + ADD, seq, neg, IrExpr::Sum(parts)));
        seq += 1;
    }
    let (l, _, neg, x) = q.remove(0);
    if neg {
        // a one-term sum is as ready as its term
        (IrExpr::Sum(vec![(true, x)]), l)
    } else {
        (x, l)
    }
}

/// Three or more factors (each with its latency) as nested two-factor
/// products (two operands remain), with their latencies.
fn balance_factors(f: Vec<(IrExpr, u32)>) -> Vec<(IrExpr, u32)> {
    if f.len() <= 2 {
        return f;
    }
    let mut q: Vec<(u32, usize, IrExpr)> = f
        .into_iter()
        .enumerate()
        .map(|(i, (x, l))| (l, i, x))
        .collect();
    let mut seq = q.len();
    while q.len() > 2 {
        q.sort_by_key(|t| (t.0, t.1));
        let (ra, _, a) = q.remove(0);
        let (rb, _, b) = q.remove(0);
        q.push((ra.max(rb) + ADD, seq, IrExpr::Prod(vec![a, b], vec![])));
        seq += 1;
    }
    q.sort_by_key(|t| (t.0, t.1));
    q.into_iter().map(|t| (t.2, t.0)).collect()
}
