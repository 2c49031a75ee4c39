//! Numeric helpers of the derivation: the sampling environment (drawn from the
//! workspace generator `iandi_expr::Rng`), evaluation at a point, and a small
//! symmetric eigensolver.

use super::verdict::Region;
use crate::ast::*;
use iandi_expr::{Ctx, Id, Rng};
use std::collections::BTreeMap;

/// Values of the symbols at one sampled point.
pub type Env = BTreeMap<String, f64>;

/// Matrices up to this size take cyclic Jacobi; larger ones Householder and QL.
const JACOBI_MAX: usize = 8;

/// Eigenvalues of a symmetric matrix (of its symmetric part `(m + mᵀ)/2`):
/// cyclic Jacobi up to [`JACOBI_MAX`] rows, above that a Householder reduction
/// to tridiagonal form and the implicit QL iteration.
///
/// Cyclic Jacobi costs about 4n³ operations per sweep and takes several sweeps
/// (and the checks solve one matrix per sampled point): with Q = 80 estimates
/// it was most of the expansion. The reduction costs 4n³/3 once and QL O(n²);
/// both are backward stable (errors of the order of n·ε·‖A‖), which is the scale
/// the checks compare eigenvalues at (`1e-9` times the largest).
pub fn jacobi_eigenvalues(m: &[Vec<f64>]) -> Vec<f64> {
    if m.len() > JACOBI_MAX {
        return tridiagonal_eigenvalues(m);
    }
    cyclic_jacobi(m)
}

/// Householder reduction to tridiagonal form (`tred2` without the vectors),
/// then the implicit QL iteration with Wilkinson shifts (`tqli`); eigenvalues
/// in no particular order (NaN where QL does not converge in 60 iterations).
fn tridiagonal_eigenvalues(m: &[Vec<f64>]) -> Vec<f64> {
    let n = m.len();
    // Row-major copy of the symmetric part.
    let mut a = vec![0.0f64; n * n];
    for i in 0..n {
        for j in 0..n {
            a[i * n + j] = 0.5 * (m[i][j] + m[j][i]);
        }
    }
    let mut d = vec![0.0f64; n];
    let mut e = vec![0.0f64; n];
    for i in (1..n).rev() {
        let l = i - 1;
        let mut h = 0.0;
        if l > 0 {
            let scale: f64 = (0..=l).map(|k| a[i * n + k].abs()).sum();
            if scale == 0.0 {
                e[i] = a[i * n + l];
            } else {
                for k in 0..=l {
                    a[i * n + k] /= scale;
                    h += a[i * n + k] * a[i * n + k];
                }
                let f = a[i * n + l];
                let g = if f >= 0.0 { -h.sqrt() } else { h.sqrt() };
                e[i] = scale * g;
                h -= f * g;
                a[i * n + l] = f - g;
                // Rows j <= l and row i are disjoint: the loops below run over
                // slices (one bounds check a row, not one an element), with
                // every sum in the same order as the indexed loops.
                let (upper, lower) = a.split_at_mut(i * n);
                let row_i = &lower[..=l];
                let mut f = 0.0;
                for j in 0..=l {
                    let row_j = &upper[j * n..=j * n + j];
                    let mut g = 0.0;
                    for (x, y) in row_j.iter().zip(&row_i[..=j]) {
                        g += x * y;
                    }
                    // Column j below the diagonal, rows j + 1 ..= l (none for j = l).
                    let below = upper.get((j + 1) * n + j..).unwrap_or(&[]);
                    let column = below.iter().step_by(n);
                    for (x, y) in column.zip(&row_i[j + 1..=l]) {
                        g += x * y;
                    }
                    e[j] = g / h;
                    f += e[j] * row_i[j];
                }
                let hh = f / (h + h);
                for j in 0..=l {
                    let f = row_i[j];
                    let g = e[j] - hh * f;
                    e[j] = g;
                    let row_j = &mut upper[j * n..=j * n + j];
                    for ((x, ek), y) in row_j.iter_mut().zip(&e[..=j]).zip(&row_i[..=j]) {
                        *x -= f * ek + g * y;
                    }
                }
            }
        } else {
            e[i] = a[i * n + l];
        }
        d[i] = h;
    }
    for i in 0..n {
        d[i] = a[i * n + i];
    }
    // QL on the tridiagonal matrix: diagonal d, off-diagonal e[1..] (shifted down).
    for i in 1..n {
        e[i - 1] = e[i];
    }
    if n > 0 {
        e[n - 1] = 0.0;
    }
    for l in 0..n {
        let mut iter = 0;
        loop {
            let mut mm = l;
            while mm + 1 < n {
                let dd = d[mm].abs() + d[mm + 1].abs();
                if e[mm].abs() <= f64::EPSILON * dd {
                    break;
                }
                mm += 1;
            }
            if mm == l {
                break;
            }
            iter += 1;
            if iter > 60 {
                d[l] = f64::NAN;
                break;
            }
            let mut g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            let mut r = g.hypot(1.0);
            g = d[mm] - d[l] + e[l] / (g + r.copysign(g));
            let (mut s, mut c, mut p) = (1.0f64, 1.0f64, 0.0f64);
            let mut underflow = false;
            let mut i = mm;
            while i > l {
                i -= 1;
                let f = s * e[i];
                let b = c * e[i];
                r = f.hypot(g);
                e[i + 1] = r;
                if r == 0.0 {
                    d[i + 1] -= p;
                    e[mm] = 0.0;
                    underflow = true;
                    break;
                }
                s = f / r;
                c = g / r;
                g = d[i + 1] - p;
                r = (d[i] - g) * s + 2.0 * c * b;
                p = s * r;
                d[i + 1] = g + p;
                g = c * r - b;
            }
            if underflow {
                continue;
            }
            d[l] -= p;
            e[l] = g;
            e[mm] = 0.0;
        }
    }
    d
}

/// Eigenvalues of a small symmetric matrix (cyclic Jacobi).
fn cyclic_jacobi(m: &[Vec<f64>]) -> Vec<f64> {
    let n = m.len();
    let mut a: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| 0.5 * (m[i][j] + m[j][i])).collect())
        .collect();
    for _ in 0..60 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |j| *j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        if off < 1e-30 {
            break;
        }
        for p in 0..n {
            for q in (p + 1)..n {
                if a[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in a.iter_mut() {
                    let (akp, akq) = (row[p], row[q]);
                    row[p] = c * akp - s * akq;
                    row[q] = s * akp + c * akq;
                }
                let (upper, lower) = a.split_at_mut(q);
                for (apk, aqk) in upper[p].iter_mut().zip(lower[0].iter_mut()) {
                    let (x, y) = (*apk, *aqk);
                    *apk = c * x - s * y;
                    *aqk = s * x + c * y;
                }
            }
        }
    }
    (0..n).map(|i| a[i][i]).collect()
}

/// A random point of `region` for the numeric checks: every symbol of `symbols`
/// uniform in `[-half_width·s, half_width·s]`, with the magnitude `s` drawn
/// for each symbol and point from `region.scales` (a break at |x| = 3 or at
/// x > 1000 must be met, not only the unit box); known constants and gains at their
/// defaults times a factor in `region.factor` (an identity must not hold only
/// because of one particular gain value); uncertain constants at their nominal
/// values (same factor).
pub fn sample_env<'a>(
    symbols: impl Iterator<Item = &'a String>,
    d: &Design,
    defaults: &BTreeMap<String, f64>,
    region: Region,
    rng: &mut Rng,
) -> Env {
    let mut env = BTreeMap::new();
    for name in symbols {
        let s = region.scales[rng.below(region.scales.len() as u64) as usize];
        env.insert(name.clone(), rng.symmetric(region.half_width * s));
    }
    let (lo, hi) = region.factor;
    let default = |name: &str| defaults.get(name).copied().unwrap_or(1.0);
    let factor = |rng: &mut Rng| 0.5 * (lo + hi) + 0.5 * (hi - lo) * rng.symmetric(1.0);
    for k in d.knowns.iter().chain(&d.gains) {
        let f = factor(rng);
        env.insert(k.name.clone(), f * default(&k.name));
    }
    for u in &d.uncertain {
        let v = factor(rng) * default(&u.nominal);
        env.insert(u.nominal.clone(), v);
        env.insert(u.name.clone(), v);
    }
    env
}

/// The value of `e` at `env`, when finite.
pub fn eval_at(cx: &Ctx, e: Id, env: &Env) -> Option<f64> {
    cx.eval(e, &|n: &str| env.get(n).copied())
        .ok()
        .filter(|v| v.is_finite())
}

/// The entries of `m` at `env`, when every one is finite: [`eval_at`] of each,
/// with the subexpressions the entries share (ψ_i in `A = −γψψᵀ`) evaluated once.
pub fn eval_matrix(cx: &Ctx, m: &[Vec<Id>], env: &Env) -> Option<Vec<Vec<f64>>> {
    let flat: Vec<Id> = m.iter().flatten().copied().collect();
    let vals = cx.eval_many(&flat, &|n: &str| env.get(n).copied()).ok()?;
    if !vals.iter().all(|v| v.is_finite()) {
        return None;
    }
    let mut it = vals.into_iter();
    Some(
        m.iter()
            .map(|row| it.by_ref().take(row.len()).collect())
            .collect(),
    )
}

/// Signals in [−1.5, 1.5], constants at 0.5..1.5 × their defaults: where
/// [`numerically_zero`] tests identities with an absolute tolerance (at the
/// magnitudes of [`REGION`](super::verdict::REGION), rounding alone exceeds it: e^x1·e^x2 − e^(x1+x2)
/// at x ≈ 150).
pub const ZERO_TEST_REGION: Region = Region {
    half_width: 1.5,
    scales: &[1.0],
    factor: (0.5, 1.5),
};

/// Whether `e` vanishes (|value| ≤ 1e-9) at 400 points of [`ZERO_TEST_REGION`] (and is
/// finite at one at least).
pub fn numerically_zero<'a>(
    cx: &Ctx,
    e: Id,
    symbols: impl Iterator<Item = &'a String> + Clone,
    d: &Design,
    defaults: &BTreeMap<String, f64>,
) -> bool {
    let mut rng = Rng::seed_from(0x5eed_1234);
    let mut valid = 0;
    for _ in 0..400 {
        let env = sample_env(symbols.clone(), d, defaults, ZERO_TEST_REGION, &mut rng);
        if let Some(v) = eval_at(cx, e, &env) {
            valid += 1;
            if v.abs() > 1e-9 {
                return false;
            }
        }
    }
    valid > 0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(mut v: Vec<f64>) -> Vec<f64> {
        v.sort_by(f64::total_cmp);
        v
    }

    /// Householder + QL agrees with cyclic Jacobi on random symmetric matrices
    /// and on rank-one ones (−γψψᵀ, the A of the scale designs), above and
    /// at the size where the method changes.
    #[test]
    fn tridiagonal_agrees_with_jacobi() {
        let mut rng = Rng::seed_from(7);
        for n in [JACOBI_MAX, JACOBI_MAX + 1, 13, 24, 40] {
            for rank_one in [false, true] {
                let psi: Vec<f64> = (0..n).map(|_| rng.symmetric(3.0)).collect();
                let mut m = vec![vec![0.0; n]; n];
                for i in 0..n {
                    for j in 0..n {
                        m[i][j] = if rank_one {
                            -100.0 * psi[i] * psi[j]
                        } else {
                            rng.symmetric(10.0)
                        };
                    }
                }
                let a = sorted(cyclic_jacobi(&m));
                let b = sorted(tridiagonal_eigenvalues(&m));
                let scale = a.iter().fold(0.0f64, |s, v| s.max(v.abs()));
                for (x, y) in a.iter().zip(&b) {
                    assert!((x - y).abs() <= 1e-11 * scale, "n = {n}: {a:?} vs {b:?}");
                }
                if rank_one {
                    // One eigenvalue −100|ψ|², the others zero at the checks' scale.
                    let big = b.iter().filter(|v| v.abs() > 1e-9 * scale).count();
                    assert_eq!(big, 1, "n = {n}: {b:?}");
                    let norm2: f64 = psi.iter().map(|p| p * p).sum();
                    assert!((b[0] + 100.0 * norm2).abs() <= 1e-12 * scale);
                }
            }
        }
    }
}
