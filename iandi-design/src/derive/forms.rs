//! Choosing among equal forms of an expression for the derivation record and
//! the closed-loop candidates: the shorter text wins (ties keep the first).
//!
//! Not `iandi_expr::emit::form_cost` (operation count of one expression's
//! code, then text length): chosen entry by entry, it prefers the expanded
//! entries of the flight attitude update law (40 vs 44 operations each), but
//! the factored entries share their brackets, so the emitted `update_at`
//! costs 82 operations with them and 194 with the expanded ones. Text length
//! keeps the shared structure here; a cost model for this choice would have to
//! weigh the entries of a law together.

use iandi_expr::{Ctx, Id};
use std::collections::HashMap;

/// An entry of a `let` kept as an atom in readable texts: its value (`body`),
/// the atom's symbol and the atom's name (`s_0`).
#[derive(Clone, Debug)]
pub struct LetAtom {
    pub body: Id,
    pub atom: Id,
    pub name: String,
}

/// The shorter (as text) of `simplify(e)` and `simplify(expand(simplify(e)))`:
/// expansion cancels terms (Example 1's w = γkx³) but can also blow a product up.
pub fn shortest(cx: &mut Ctx, e: Id) -> Id {
    shortest_len(cx, e).0
}

/// The most terms (an upper bound, [`Ctx::expansion_bound`]) an expansion
/// tried as a shorter readable form may have.
pub const EXPANSION_BUDGET: usize = 4096;

/// [`shortest`] and the length of its text (each form's length is computed once).
fn shortest_len(cx: &mut Ctx, e: Id) -> (Id, usize) {
    let e = cx.simplify(e);
    let le = cx.text_len(e);
    // The expanded form is a candidate only; one of more terms than this
    // (`(x + 1)^1000`, `(x + 1)^100 (y + 1)^100`) is not tried at all.
    if cx.expansion_bound(e, EXPANSION_BUDGET) >= EXPANSION_BUDGET {
        return (e, le);
    }
    let x = cx.expand(e);
    let x = cx.simplify(x);
    if x == e {
        return (e, le);
    }
    let lx = cx.text_len(x);
    if lx <= le {
        (x, lx)
    } else {
        (e, le)
    }
}

/// The [`shortest`] forms found so far, by input: the record's readable forms
/// and the closed-loop candidates ask for the same ones, and a form found on a
/// worker's copy of the context ([`readable_all`]) is not in this context's
/// own memo tables.
#[derive(Clone, Debug, Default)]
pub struct FormMemo {
    map: HashMap<Id, (Id, usize)>,
    /// The entries in the order they were added (imported in that order, so
    /// node creation stays deterministic).
    log: Vec<(Id, Id, usize)>,
}

/// [`shortest`] through `memo`.
pub fn shortest_memo(cx: &mut Ctx, memo: &mut FormMemo, e: Id) -> Id {
    shortest_len_memo(cx, memo, e).0
}

fn shortest_len_memo(cx: &mut Ctx, memo: &mut FormMemo, e: Id) -> (Id, usize) {
    if let Some(&r) = memo.map.get(&e) {
        return r;
    }
    let r = shortest_len(cx, e);
    memo.map.insert(e, r);
    memo.log.push((e, r.0, r.1));
    r
}

/// A readable form for the derivation text of `e` (the control law already
/// substituted): `let` entries kept as atoms, the shortest of plain / with
/// atoms / trigonometric simplification of either.
fn readable_substituted(cx: &mut Ctx, memo: &mut FormMemo, e: Id, atoms: &[LetAtom]) -> Id {
    let plain = shortest_len_memo(cx, memo, e);
    let pairs: Vec<(Id, Id)> = atoms.iter().map(|a| (a.body, a.atom)).collect();
    let mut cands = vec![plain];
    if !pairs.is_empty() {
        let at = cx.subs(e, &pairs);
        let at = shortest_len_memo(cx, memo, at);
        if atoms.iter().any(|a| cx.depends_on(at.0, a.atom)) {
            cands.push(at);
        }
    }
    let n = cands.len();
    for k in 0..n {
        // trig_simplify expands: past the budget it is not tried either
        if cx.expansion_bound(cands[k].0, EXPANSION_BUDGET) >= EXPANSION_BUDGET {
            continue;
        }
        let t = cx.trig_simplify(cands[k].0);
        let len = if t == cands[k].0 {
            cands[k].1
        } else {
            cx.text_len(t)
        };
        cands.push((t, len));
    }
    // The first of the shortest.
    let mut best = cands[0];
    for c in cands {
        if c.1 < best.1 {
            best = c;
        }
    }
    best.0
}

/// Below this much text in all (the inputs' lengths together), [`readable_all`]
/// stays on one thread: a worker costs a copy of the context.
const PARALLEL_MIN_TEXT: usize = 4000;

/// The readable form of every entry of `jobs` with `subs` applied (the
/// control law), in order, on up to `threads` threads.
///
/// Each form is a function of its input alone (the context's memo tables only
/// save work, and canonical forms do not depend on the order nodes were made
/// in), so the result is the same for any number of threads. A worker runs on
/// a copy of the context and its results are copied back
/// ([`Ctx::import_many`]), in chunk order, with the [`shortest`] forms it found
/// (into `memo`).
pub fn readable_all(
    cx: &mut Ctx,
    memo: &mut FormMemo,
    jobs: &[Id],
    subs: &[(Id, Id)],
    atoms: &[LetAtom],
    threads: usize,
) -> Vec<Id> {
    let jobs: Vec<Id> = jobs.iter().map(|&e| cx.subs(e, subs)).collect();
    let weights: Vec<usize> = jobs.iter().map(|&e| cx.text_len(e)).collect();
    let chunks = split(&weights, threads);
    if chunks.len() < 2 || weights.iter().sum::<usize>() < PARALLEL_MIN_TEXT {
        return jobs
            .iter()
            .map(|&e| readable_substituted(cx, memo, e, atoms))
            .collect();
    }
    // The workers take the first chunks, this thread the last (it has the
    // rest of the derivation to do afterwards anyway).
    let (last, rest) = chunks.split_last().expect("two chunks");
    let shared = cx.len();
    let work_before = cx.work();
    let copies: Vec<(Ctx, FormMemo)> = rest
        .iter()
        .map(|_| {
            let mut m = memo.clone();
            m.log.clear();
            (cx.clone(), m)
        })
        .collect();
    let jobs = &jobs;
    std::thread::scope(|scope| {
        let workers: Vec<_> = rest
            .iter()
            .zip(copies)
            .map(|(range, (mut wcx, mut wmemo))| {
                let part = &jobs[range.clone()];
                scope.spawn(move || {
                    let out: Vec<Id> = part
                        .iter()
                        .map(|&e| readable_substituted(&mut wcx, &mut wmemo, e, atoms))
                        .collect();
                    (wcx, wmemo, out)
                })
            })
            .collect();
        let mine: Vec<Id> = jobs[last.clone()]
            .iter()
            .map(|&e| readable_substituted(cx, memo, e, atoms))
            .collect();
        let mut out = Vec::with_capacity(jobs.len());
        for worker in workers {
            let (wcx, wmemo, part) = match worker.join() {
                Ok(r) => r,
                Err(panic) => std::panic::resume_unwind(panic),
            };
            let mut roots = part.clone();
            for &(k, v, _) in &wmemo.log {
                roots.extend([k, v]);
            }
            let here = cx.import_many(&wcx, shared, &roots);
            out.extend_from_slice(&here[..part.len()]);
            for (i, &(_, _, len)) in wmemo.log.iter().enumerate() {
                let (k, v) = (here[part.len() + 2 * i], here[part.len() + 2 * i + 1]);
                if let std::collections::hash_map::Entry::Vacant(slot) = memo.map.entry(k) {
                    slot.insert((v, len));
                    memo.log.push((k, v, len));
                }
            }
            cx.add_work(wcx.work() - work_before);
        }
        out.extend(mine);
        out
    })
}

/// Contiguous chunks of `weights` (neighbouring entries share subexpressions,
/// so they stay on one thread), at most `threads`, none empty, each cut at the
/// entry boundary nearest to the next multiple of total / threads.
fn split(weights: &[usize], threads: usize) -> Vec<std::ops::Range<usize>> {
    let n = weights.len();
    let t = threads.clamp(1, n.max(1));
    let total: usize = weights.iter().sum();
    let mut out = Vec::with_capacity(t);
    let mut start = 0;
    // prefix[i] = sum of weights[..i], times t (targets are total * k).
    let mut prefix = 0;
    for (i, w) in weights.iter().enumerate() {
        let before = prefix;
        prefix += w * t;
        let k = out.len() + 1;
        if k >= t || prefix < total * k {
            continue;
        }
        // The target lies in entry i (or before it, when one heavy entry
        // passed two targets): cut before it when that is nearer (and leaves
        // the chunk non-empty), else after it, as long as every chunk still
        // to come gets an entry.
        let target = total * k;
        let cut = if i > start && target.saturating_sub(before) < prefix - target {
            i
        } else {
            i + 1
        };
        if n - cut >= t - k {
            out.push(start..cut);
            start = cut;
        }
    }
    if start < n {
        out.push(start..n);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::split;

    #[test]
    fn split_covers_every_entry_once_in_order() {
        for (w, t) in [
            (vec![5, 5, 5, 5], 2),
            (vec![100, 1, 1, 1], 2),
            (vec![1, 1, 1, 100], 3),
            (vec![3], 4),
            (vec![0, 0, 0], 2),
            (vec![10, 20, 30, 40, 50, 60], 4),
        ] {
            let chunks = split(&w, t);
            assert!(chunks.len() <= t && !chunks.is_empty());
            let mut next = 0;
            for c in &chunks {
                assert_eq!(c.start, next, "{w:?} {t}: {chunks:?}");
                assert!(c.end > c.start, "{w:?} {t}: {chunks:?}");
                next = c.end;
            }
            assert_eq!(next, w.len());
        }
        assert_eq!(split(&[5, 5, 5, 5], 2), vec![0..2, 2..4]);
        assert_eq!(split(&[100, 1, 1, 1], 2), vec![0..1, 1..4]);
        // The cut nearest the half: before the 4th entry (30 of 61), not after (45).
        assert_eq!(split(&[10, 10, 10, 15, 16], 2), vec![0..3, 3..5]);
        // One heavy entry passes two targets: the next entry starts a chunk.
        assert_eq!(split(&[1, 100, 1, 1], 3), vec![0..1, 1..2, 2..4]);
    }
}
