//! Rewriting a [`Program`] for speed: the algebraic rules of [`super::rewrite`]
//! per expression, quotients shared across the program, then the evaluation
//! order of [`super::balance`].

use super::balance::{balance_all, balance_with_latency};
use super::program::{IrExpr, Program};
use super::rewrite::rewrite;
use std::collections::HashMap;

/// Rewrite a program for speed without changing what it computes beyond
/// rounding (each rule is exact in real arithmetic; see [`optimize_expr`]).
pub fn optimize(p: &Program) -> Program {
    let rewritten = Program {
        assigns: p.assigns.iter().map(|(k, v)| (*k, rewrite(v))).collect(),
        outputs: p.outputs.iter().map(rewrite).collect(),
    };
    let shared = share_quotients(cancel_through_bindings(rewritten));
    let mut depth: Vec<u32> = Vec::with_capacity(shared.assigns.len());
    let mut assigns = Vec::with_capacity(shared.assigns.len());
    for (k, v) in shared.assigns {
        let (v, l) = balance_with_latency(v, &depth);
        if depth.len() < k + 1 {
            depth.resize(k + 1, 0);
        }
        depth[k] = l;
        assigns.push((k, v));
    }
    let outputs = shared
        .outputs
        .into_iter()
        .map(|o| balance_all(o, &depth))
        .collect();
    Program { assigns, outputs }
}

/// Rewrites, bottom up:
///
/// 1. *Common factors* (a greedy Horner scheme): in a sum, the factor (a base
///    with its smallest exponent) found in the most product terms (at least
///    two) is taken out, `a·b + a·c + d → a·(b + c) + d`, recursively in both
///    parts; it saves multiplications.
/// 2. *Cancelling a monomial into a sum*: `m·(p − x/m + q) → m·(p + q) − x` when
///    terms of the sum divide by every factor of the monomial `m` (a control
///    solved as `−rest/(1/τ)` loses a division).
/// 3. *Negation into sums*: `−(a − b) → −a + b`, `−(−a) → a` (exact).
/// 4. *Balanced evaluation order*: sums and products of three or more operands
///    are combined pairwise, always the two operands that a simple latency
///    model says are ready first (Huffman order, ties in the original order),
///    so that independent work overlaps instead of one long serial chain.
pub fn optimize_expr(e: &IrExpr, depth: &[u32]) -> IrExpr {
    balance_all(rewrite(e), depth)
}

/// `(dividend, divisor)` of a shared quotient, with its number of occurrences.
type QuotientCounts = Vec<((IrExpr, IrExpr), usize)>;

/// Rule 5, *shared quotients*: a quotient `a / d` (a symbol or binding over
/// one) that occurs in two or more products becomes a binding, so
/// `(t·λ1)/C` and `(t·λ2)/C` divide once. Bindings are renumbered in order.
fn share_quotients(p: Program) -> Program {
    let keys = count_quotients(&p);
    let mut assigns: Vec<(usize, IrExpr)> = p.assigns;
    let mut outputs = p.outputs;
    let mut next = assigns.iter().map(|(k, _)| k + 1).max().unwrap_or(0);
    for ((a, d), c) in keys {
        if c < 2 {
            continue;
        }
        // still there twice after the earlier replacements?
        let mut now = Vec::new();
        for v in assigns.iter().map(|(_, v)| v).chain(&outputs) {
            collect_quotients(v, &mut now);
        }
        let key = (a.clone(), d.clone());
        if now.iter().find(|(k, _)| *k == key).map_or(0, |(_, c)| *c) < 2 {
            continue;
        }
        let q = IrExpr::Tmp(next);
        // after the bindings it reads, before anything that can use it
        let pos = assigns
            .iter()
            .rposition(|(k, _)| IrExpr::Tmp(*k) == a || IrExpr::Tmp(*k) == d)
            .map_or(0, |i| i + 1);
        for (_, v) in assigns.iter_mut().skip(pos) {
            *v = replace_quotient(v, &a, &d, &q);
        }
        for o in outputs.iter_mut() {
            *o = replace_quotient(o, &a, &d, &q);
        }
        assigns.insert(pos, (next, IrExpr::Prod(vec![a], vec![d])));
        next += 1;
    }
    renumber(&assigns, &outputs)
}

fn atom(e: &IrExpr) -> bool {
    matches!(e, IrExpr::Sym(_) | IrExpr::Tmp(_))
}

/// Quotient occurrences over the whole program, in order of first occurrence.
fn count_quotients(p: &Program) -> QuotientCounts {
    let mut keys = Vec::new();
    for e in p.exprs() {
        collect_quotients(e, &mut keys);
    }
    keys
}

/// Count the quotients `a / d` (atoms over one atom) in `e`, bottom up.
fn collect_quotients(e: &IrExpr, keys: &mut QuotientCounts) {
    if let IrExpr::Prod(n, d) = e {
        if d.len() == 1 && atom(&d[0]) {
            for a in n.iter().filter(|a| atom(a)) {
                let key = (a.clone(), d[0].clone());
                match keys.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, c)) => *c += 1,
                    None => keys.push((key, 1)),
                }
            }
        }
    }
    for c in e.children() {
        collect_quotients(c, keys);
    }
}

/// `e` with every product `(… a …) / d` reading `q` for `a / d`.
fn replace_quotient(e: &IrExpr, a: &IrExpr, d: &IrExpr, q: &IrExpr) -> IrExpr {
    let e = e.map_children(&mut |c| replace_quotient(c, a, d, q));
    match e {
        IrExpr::Prod(mut n, dd) if dd.len() == 1 && dd[0] == *d && n.contains(a) => {
            let i = n.iter().position(|x| x == a).unwrap_or(0);
            n[i] = q.clone();
            if n.len() == 1 {
                n.pop().unwrap_or(IrExpr::Lit(crate::num::Num::ONE))
            } else {
                IrExpr::Prod(n, vec![])
            }
        }
        other => other,
    }
}

/// Bindings renumbered in order of definition.
fn renumber(assigns: &[(usize, IrExpr)], outputs: &[IrExpr]) -> Program {
    let map: HashMap<usize, usize> = assigns
        .iter()
        .enumerate()
        .map(|(i, (k, _))| (*k, i))
        .collect();
    fn renum(e: &IrExpr, map: &HashMap<usize, usize>) -> IrExpr {
        match e {
            IrExpr::Tmp(k) => IrExpr::Tmp(map.get(k).copied().unwrap_or(*k)),
            other => other.map_children(&mut |c| renum(c, map)),
        }
    }
    Program {
        assigns: assigns
            .iter()
            .enumerate()
            .map(|(i, (_, v))| (i, renum(v, &map)))
            .collect(),
        outputs: outputs.iter().map(|o| renum(o, &map)).collect(),
    }
}

/// Rule 6, *cancelling through a binding*: a binding read exactly once, as a
/// term of a sum, whose value is itself a sum with a term that the reading
/// sum cancels, is spliced into it and the pair dropped (`(x − τ·A) − x →
/// −τ·A`); a quotient whose numerator is then a sum of terms that all have
/// every factor of the denominator loses the division (`(−τ·A)/τ → −A`).
/// Both are exact in real arithmetic. The closed loop's plant
/// `(u − x₃)/τ` with a control `u = x₃ − τ·(…)` saves two subtractions, a
/// multiplication and the division (the last link of its longest chain).
/// Bindings no longer read are dropped; the rest are renumbered in order.
fn cancel_through_bindings(p: Program) -> Program {
    let mut uses: HashMap<usize, usize> = HashMap::new();
    for e in p.exprs() {
        count_tmps(e, &mut uses);
    }
    // bindings first, in order, so a spliced value is always its rewritten one
    let mut values: HashMap<usize, IrExpr> = HashMap::new();
    let mut spliced: Vec<usize> = Vec::new();
    let go = |e: &IrExpr, values: &HashMap<usize, IrExpr>, spliced: &mut Vec<usize>| {
        let out = splice(e, &uses, values, spliced);
        if out != *e {
            rewrite(&out)
        } else {
            out
        }
    };
    let mut assigns: Vec<(usize, IrExpr)> = Vec::with_capacity(p.assigns.len());
    for (k, v) in &p.assigns {
        let v = go(v, &values, &mut spliced);
        values.insert(*k, v.clone());
        assigns.push((*k, v));
    }
    let outputs: Vec<IrExpr> = p
        .outputs
        .iter()
        .map(|o| go(o, &values, &mut spliced))
        .collect();
    if spliced.is_empty() {
        return Program { assigns, outputs };
    }
    // drop the spliced bindings (read once, and that read is gone)
    let assigns: Vec<(usize, IrExpr)> = assigns
        .into_iter()
        .filter(|(k, _)| !spliced.contains(k))
        .collect();
    renumber(&assigns, &outputs)
}

fn count_tmps(e: &IrExpr, uses: &mut HashMap<usize, usize>) {
    if let IrExpr::Tmp(k) = e {
        *uses.entry(*k).or_insert(0) += 1;
    }
    for c in e.children() {
        count_tmps(c, uses);
    }
}

/// Rule 6 bottom up over `e`; `spliced` collects the bindings read no more.
fn splice(
    e: &IrExpr,
    uses: &HashMap<usize, usize>,
    values: &HashMap<usize, IrExpr>,
    spliced: &mut Vec<usize>,
) -> IrExpr {
    let e = e.map_children(&mut |c| splice(c, uses, values, spliced));
    match e {
        IrExpr::Sum(parts) => splice_sum(parts, uses, values, spliced),
        IrExpr::Prod(n, d) if n.len() == 1 && !d.is_empty() => match cancel_quotient(&n[0], &d) {
            Some(q) => q,
            None => IrExpr::Prod(n, d),
        },
        other => other,
    }
}

/// A sum with a once-read binding of a sum spliced in, if a pair cancels.
fn splice_sum(
    parts: Vec<(bool, IrExpr)>,
    uses: &HashMap<usize, usize>,
    values: &HashMap<usize, IrExpr>,
    spliced: &mut Vec<usize>,
) -> IrExpr {
    for (i, (neg, p)) in parts.iter().enumerate() {
        let IrExpr::Tmp(k) = p else { continue };
        if uses.get(k) != Some(&1) || spliced.contains(k) {
            continue;
        }
        let Some(IrExpr::Sum(inner)) = values.get(k) else {
            continue;
        };
        let mut all: Vec<(bool, IrExpr)> = parts
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, t)| t.clone())
            .collect();
        all.extend(inner.iter().map(|(n, t)| (n ^ neg, t.clone())));
        let before = all.len();
        let kept = cancel_pairs(all);
        if kept.len() < before {
            spliced.push(*k);
            return match kept.len() {
                0 => IrExpr::Lit(crate::num::Num::ZERO),
                1 if !kept[0].0 => kept
                    .into_iter()
                    .next()
                    .map_or(IrExpr::Lit(crate::num::Num::ZERO), |t| t.1),
                _ => IrExpr::Sum(kept),
            };
        }
    }
    IrExpr::Sum(parts)
}

/// The terms with every pair `+x`, `−x` removed.
fn cancel_pairs(mut all: Vec<(bool, IrExpr)>) -> Vec<(bool, IrExpr)> {
    let mut i = 0;
    while i < all.len() {
        let j = (i + 1..all.len()).find(|&j| all[j].0 != all[i].0 && all[j].1 == all[i].1);
        match j {
            Some(j) => {
                all.remove(j);
                all.remove(i);
            }
            None => i += 1,
        }
    }
    all
}

/// `(Σ ±d·tᵢ) / d → Σ ±tᵢ` when every term has every factor of `d`.
fn cancel_quotient(num: &IrExpr, den: &[IrExpr]) -> Option<IrExpr> {
    let IrExpr::Sum(parts) = num else { return None };
    let mut out = Vec::with_capacity(parts.len());
    for (neg, t) in parts {
        let IrExpr::Prod(n, d) = t else { return None };
        let mut n = n.clone();
        for f in den {
            let i = n.iter().position(|x| x == f)?;
            n.remove(i);
        }
        let t = match (n.len(), d.is_empty()) {
            (0, true) => IrExpr::Lit(crate::num::Num::ONE),
            (1, true) => n.pop()?,
            _ => IrExpr::Prod(n, d.clone()),
        };
        // a negated sum: its terms negated (exact)
        match (neg, t) {
            (true, IrExpr::Sum(inner)) => out.extend(inner.into_iter().map(|(m, x)| (!m, x))),
            (neg, t) => out.push((*neg, t)),
        }
    }
    Some(match out.len() {
        1 if !out[0].0 => out.pop()?.1,
        _ => IrExpr::Sum(out),
    })
}
