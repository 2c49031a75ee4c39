//! The checks of ż (`docs/theory.md`, "3 Checks"): invariance of z = 0, the
//! structure of A (or, for a nonlinear ż, the attractivity of z = 0) and
//! whether z = 0 repels, as verdicts (`verdict.rs`).

use super::numeric::{eval_at, eval_matrix, jacobi_eigenvalues, sample_env, Env};
use super::sign::{sign_of, Sign};
use super::stages::{Checks, ControlLaws};
use super::verdict::*;
use super::*;
use iandi_expr::Rng;

/// Random points for the numeric structure checks of A (symmetry when not
/// symbolic, definiteness, rank): enough to be convincing, few enough to keep the
/// expansion fast in unoptimised proc-macro builds.
const STRUCTURE_POINTS: usize = 32;
const STRUCTURE_SEED: u64 = 0xa5a5_0042;
const INVARIANCE_SEED: u64 = 0x1a1d_0001;
/// Points (finite ones) and attempts of the sampled invariance check.
const INVARIANCE_POINTS: usize = 200;
const INVARIANCE_ATTEMPTS: usize = 2000;
const INVARIANCE_TOLERANCE: f64 = 1e-8;
/// Points of the attractivity checks of a nonlinear ż.
const ATTRACTIVITY_POINTS: usize = 200;
const ATTRACTIVITY_SEED: u64 = 0xa77a_0001;

impl Eng<'_> {
    /// Both checks; a violated invariance is an error at the update law (or β).
    pub(super) fn checks(&mut self, zdot: &[Id], control: &ControlLaws) -> Option<Checks> {
        let mut invariance = self.invariance(zdot, &control.subs);
        if let (Invariance::NotChecked { attempts }, Some(_)) =
            (&invariance, self.d.assume_invariance)
        {
            invariance = Invariance::Assumed {
                attempts: *attempts,
            };
        }
        if !invariance.holds() {
            let d = self.d;
            let sp = d
                .betas
                .first()
                .map(|b| b.sp)
                .or(d.name.as_ref().map(|n| Sp::one(n.1)))
                .unwrap_or(Sp::one(proc_macro2::Span::call_site()));
            let sp = d.updates.first().map(|u| u.sp).unwrap_or(sp);
            self.err(sp, &invariance);
            return None;
        }
        let structure = self.structure(zdot, &control.subs);
        Some(Checks {
            invariance,
            structure,
        })
    }

    fn sample(&self, rng: &mut Rng) -> Env {
        sample_env(self.syms.keys(), self.d, &self.c.defaults, REGION, rng)
    }

    /// The sign of a design constant (gain, known, nominal): its default's.
    fn constant_sign(&self) -> impl Fn(&str) -> Option<Sign> + '_ {
        |n: &str| {
            let v = self.c.defaults.get(n)?;
            if *v > 0.0 {
                Some(Sign::Pos)
            } else if *v < 0.0 {
                Some(Sign::Neg)
            } else {
                None
            }
        }
    }

    fn sign(&self, e: Id) -> Option<Sign> {
        sign_of(&self.cx, e, &self.constant_sign())
    }

    /// ż in the closed loop at the nominal values: the uncertain constants at
    /// their nominals, u by its law (z kept).
    fn zdot_nominal(&mut self, zdot: &[Id], u_subs: &[(Id, Id)]) -> Vec<Id> {
        let mut nominal: Vec<(Id, Id)> = Vec::new();
        for (a, m) in self.names.uncertain.clone() {
            let (a, m) = (self.sym(&a), self.sym(&m));
            nominal.push((a, m));
        }
        zdot.iter()
            .map(|zd| {
                let r = self.cx.subs(*zd, &nominal);
                let r = self.cx.subs(r, u_subs);
                self.cx.simplify(r)
            })
            .collect()
    }

    /// ż at z = 0 (nominal values exact, u by its law: a hand-written `update`
    /// may rely on it), expanded and simplified.
    fn invariance_residual(&mut self, zdot: &[Id], u_subs: &[(Id, Id)]) -> Vec<Id> {
        let mut at_zero: Vec<(Id, Id)> = self.z_ids.iter().map(|z| (*z, self.cx.int(0))).collect();
        for (a, m) in self.names.uncertain.clone() {
            let (a, m) = (self.sym(&a), self.sym(&m));
            at_zero.push((a, m));
        }
        zdot.iter()
            .map(|zd| {
                let r = self.cx.subs(*zd, &at_zero);
                let r = self.cx.subs(r, u_subs);
                let r = self.cx.simplify(r);
                let x = self.cx.expand(r);
                self.cx.simplify(x)
            })
            .collect()
    }

    fn invariance(&mut self, zdot: &[Id], u_subs: &[(Id, Id)]) -> Invariance {
        let residual = self.invariance_residual(zdot, u_subs);
        if residual.iter().all(|r| self.cx.is_zero(*r)) {
            return Invariance::Symbolic;
        }
        let mut rng = Rng::seed_from(INVARIANCE_SEED);
        let mut valid = 0usize;
        let mut tries = 0;
        while valid < INVARIANCE_POINTS && tries < INVARIANCE_ATTEMPTS {
            tries += 1;
            let env = self.sample(&mut rng);
            let vals: Option<Vec<f64>> = residual
                .iter()
                .map(|r| eval_at(&self.cx, *r, &env))
                .collect();
            let Some(vals) = vals else { continue };
            valid += 1;
            for (i, v) in vals.iter().enumerate() {
                // Relative to the size of the residual's terms: terms that
                // cancel at |x| = 1000 leave a rounding error of their size.
                let scale = 1.0 + self.magnitude(residual[i], &env);
                if v.abs() > INVARIANCE_TOLERANCE * scale {
                    return Invariance::Violated {
                        entry: i,
                        residual: self.cx.to_text(residual[i]),
                        value: *v,
                    };
                }
            }
        }
        if valid == 0 {
            return Invariance::NotChecked { attempts: tries };
        }
        Invariance::Sampled {
            sampling: Sampled {
                region: REGION,
                seed: INVARIANCE_SEED,
                points: valid,
            },
            tolerance: INVARIANCE_TOLERANCE,
        }
    }

    /// The size of the terms of `e` at `env`, the scale of its rounding
    /// error: Σ |c|·size(term) for a sum, |k|·Π size(base)^e for a product
    /// (|base|^e for a negative exponent), |value| for anything else (0 where
    /// it is not finite).
    fn magnitude(&self, e: Id, env: &Env) -> f64 {
        self.magnitude_at(e, env, 0)
    }

    fn magnitude_at(&self, e: Id, env: &Env, depth: usize) -> f64 {
        let value = || eval_at(&self.cx, e, env).map_or(0.0, f64::abs);
        if depth > 64 {
            return value();
        }
        match self.cx.node(e) {
            iandi_expr::Node::Add { constant, terms } => {
                constant.to_f64().abs()
                    + terms
                        .iter()
                        .map(|(t, c)| c.to_f64().abs() * self.magnitude_at(*t, env, depth + 1))
                        .sum::<f64>()
            }
            iandi_expr::Node::Mul { coeff, factors } => {
                let mut m = coeff.to_f64().abs();
                for (b, ex) in factors {
                    let ex = ex.to_f64();
                    let base = if ex > 0.0 {
                        self.magnitude_at(*b, env, depth + 1)
                    } else {
                        eval_at(&self.cx, *b, env).map_or(0.0, f64::abs)
                    };
                    m *= base.powf(ex);
                }
                if m.is_finite() {
                    m
                } else {
                    value()
                }
            }
            _ => value(),
        }
    }

    /// `A[i][j]`: the coefficient of z_j in ż_i expanded in z, or why ż is
    /// not linear in z.
    ///
    /// One pass over the summands of each expanded ż_i buckets them by their
    /// power of each z_j: the same degrees and coefficients as
    /// `Ctx::degree(ż_i, z_j)` and `Ctx::coeff(ż_i, z_j, 1)` for every j, which
    /// scan every summand once per z_j (O(Q²) per row, O(Q³) for A).
    fn linear_part(&mut self, zdot: &[Id]) -> Result<Vec<Vec<Id>>, Nonlinearity> {
        let z_ids = self.z_ids.clone();
        let q = z_ids.len();
        let z_index: std::collections::HashMap<Id, usize> =
            z_ids.iter().enumerate().map(|(j, z)| (*z, j)).collect();
        // The z_j read by a base (through any depth), by base.
        let mut z_in: std::collections::HashMap<Id, Vec<usize>> = Default::default();
        let mut a = Vec::with_capacity(zdot.len());
        for (i, zd) in zdot.iter().enumerate() {
            // Expanded in z only: a coefficient free of z stays as derived
            // (-gamma*(x + 1)^20, not 21 monomials that cancel where x + 1 is
            // small and hide its sign).
            let ex = self.cx.expand_in(*zd, &z_ids);
            let terms = self.cx.summands(ex);
            // Per z_j: not a polynomial (negative, fractional power, inside a
            // base), the degree, and the summands of degree one.
            let mut not_poly = vec![false; q];
            let mut degree = vec![0i64; q];
            let mut ones: Vec<Vec<Id>> = vec![Vec::new(); q];
            for &t in &terms {
                let factors: Vec<(Id, iandi_expr::Rational)> = match self.cx.node(t) {
                    iandi_expr::Node::Mul { factors, .. } => factors.clone(),
                    iandi_expr::Node::Num(_) => Vec::new(),
                    _ => vec![(t, iandi_expr::Rational::ONE)],
                };
                let mut power: Vec<(usize, i64)> = Vec::new();
                for (b, ex) in factors {
                    if let Some(&j) = z_index.get(&b) {
                        match ex.as_integer() {
                            Some(k) if k >= 0 => power.push((j, k)),
                            _ => not_poly[j] = true,
                        }
                        continue;
                    }
                    let inside = z_in.entry(b).or_insert_with(|| {
                        let mut v: Vec<usize> = self
                            .cx
                            .free_symbols(b)
                            .iter()
                            .filter_map(|s| z_index.get(s).copied())
                            .collect();
                        v.sort_unstable();
                        v
                    });
                    for &j in inside.iter() {
                        not_poly[j] = true;
                    }
                }
                for (j, k) in power {
                    degree[j] = degree[j].max(k);
                    if k == 1 {
                        ones[j].push(t);
                    }
                }
            }
            let mut row = Vec::with_capacity(q);
            for (j, zj) in z_ids.iter().enumerate() {
                if not_poly[j] || degree[j] > 1 {
                    return Err(Nonlinearity::Degree { entry: i, z: j });
                }
                let inv = self.cx.powi(*zj, -1);
                let acc: Vec<Id> = ones[j].iter().map(|&t| self.cx.mul(&[t, inv])).collect();
                let c = self.cx.add(&acc);
                let c = self.cx.simplify(c);
                if self
                    .cx
                    .free_symbols(c)
                    .iter()
                    .any(|s| z_index.contains_key(s))
                {
                    return Err(Nonlinearity::Products { entry: i, z: j });
                }
                row.push(c);
            }
            a.push(row);
        }
        Ok(a)
    }

    fn structure(&mut self, zdot: &[Id], u_subs: &[(Id, Id)]) -> Structure {
        if zdot.is_empty() {
            return Structure::NoEstimates;
        }
        let a = match self.linear_part(zdot) {
            Ok(a) => a,
            Err(why) => return Structure::NotLinear(self.nonlinear(why, zdot, u_subs)),
        };
        let mut rng = Rng::seed_from(STRUCTURE_SEED);
        let envs: Vec<Env> = (0..STRUCTURE_POINTS)
            .map(|_| self.sample(&mut rng))
            .collect();
        let (symmetry, s) = match self.symmetry(&a, &envs) {
            None => match self.scaled(&a) {
                Some((gains, s)) => {
                    let definiteness = self.definiteness(&s, &envs);
                    let gains = gains.iter().map(|g| self.cx.to_text(*g)).collect();
                    (
                        Symmetry::Scaled {
                            gains,
                            definiteness,
                        },
                        Some(s),
                    )
                }
                None => (Symmetry::NotSymmetric, None),
            },
            Some(None) => (
                Symmetry::Symbolic(self.definiteness(&a, &envs)),
                Some(a.clone()),
            ),
            Some(Some(sampled)) => (
                Symmetry::Sampled(sampled, self.definiteness(&a, &envs)),
                Some(a.clone()),
            ),
        };
        let unstable = self.repels(&a, s.as_deref(), &envs);
        Structure::Linear(Linear {
            a,
            symmetry,
            unstable,
        })
    }

    /// `A = −Γ M` with `Γ = diag(γ_i)`, γ_i > 0 and M symmetric (symbolic):
    /// γ_i is the constant factor of A_ii (negated), and every
    /// `A_ij/γ_i − A_ji/γ_j` must simplify to 0. Returns Γ and `Γ⁻¹A`.
    fn scaled(&mut self, a: &[Vec<Id>]) -> Option<(Vec<Id>, Vec<Vec<Id>>)> {
        let q = a.len();
        let mut gains = Vec::with_capacity(q);
        for (i, row) in a.iter().enumerate() {
            let c = self.constant_factor(row[i]);
            let g = self.cx.neg(c);
            let g = self.cx.simplify(g);
            if self.sign(g) != Some(Sign::Pos) {
                return None;
            }
            gains.push(g);
        }
        let mut s = vec![Vec::with_capacity(q); q];
        for (i, row) in a.iter().enumerate() {
            for aij in row {
                let v = self.cx.div(*aij, gains[i]).ok()?;
                s[i].push(self.cx.simplify(v));
            }
        }
        let pairs: Vec<(usize, usize)> = (0..q)
            .flat_map(|i| ((i + 1)..q).map(move |j| (i, j)))
            .collect();
        for (i, j) in pairs {
            let d = self.cx.sub(s[i][j], s[j][i]);
            let d = self.cx.expand(d);
            let d = self.cx.simplify(d);
            if !self.cx.is_zero(d) {
                return None;
            }
        }
        Some((gains, s))
    }

    /// The factor of `e` made of numbers and design constants (gains, knowns,
    /// nominals): the coefficient and the constant bases of a product.
    fn constant_factor(&mut self, e: Id) -> Id {
        let iandi_expr::Node::Mul { coeff, factors } = self.cx.node(e).clone() else {
            return if self.is_constant(e) {
                e
            } else {
                self.cx.int(1)
            };
        };
        let mut parts = vec![self.cx.num(coeff)];
        for (b, ex) in factors {
            if self.is_constant(b) {
                let ex = self.cx.rat(ex.numer(), ex.denom());
                parts.push(self.cx.pow(b, ex));
            }
        }
        self.cx.mul(&parts)
    }

    /// Whether `e` reads design constants only (no signal).
    fn is_constant(&self, e: Id) -> bool {
        self.cx.free_symbols(e).iter().all(|s| {
            self.cx
                .symbol_name(*s)
                .is_some_and(|n| self.c.defaults.contains_key(n))
        })
    }

    /// Whether z = 0 repels for `ż = A z`: Q = 1 and A > 0 by its factors'
    /// signs, or at every sampled point the largest eigenvalue of the
    /// symmetric `s` (A or Γ⁻¹A, the same inertia) is > 0, or trace(A) > 0.
    fn repels(&mut self, a: &[Vec<Id>], s: Option<&[Vec<Id>]>, envs: &[Env]) -> Option<Unstable> {
        if a.len() == 1 && self.sign(a[0][0]) == Some(Sign::Pos) {
            return Some(Unstable::Symbolic {
                text: self.cx.to_text(a[0][0]),
            });
        }
        self.repels_sampled(a, s, envs, STRUCTURE_SEED)
    }

    fn repels_sampled(
        &mut self,
        a: &[Vec<Id>],
        s: Option<&[Vec<Id>]>,
        envs: &[Env],
        seed: u64,
    ) -> Option<Unstable> {
        let mut valid = 0;
        for env in envs {
            let eval = |m: &[Vec<Id>]| eval_matrix(&self.cx, m, env);
            let repelling = match s {
                Some(s) => {
                    let Some(m) = eval(s) else { continue };
                    let ev = jacobi_eigenvalues(&m);
                    let scale = ev.iter().fold(0.0f64, |s, v| s.max(v.abs()));
                    ev.iter().any(|v| *v > 1e-9 * scale)
                }
                None => {
                    let Some(m) = eval(a) else { continue };
                    let tr: f64 = (0..m.len()).map(|i| m[i][i]).sum();
                    let scale: f64 = (0..m.len()).map(|i| m[i][i].abs()).sum();
                    tr > 1e-9 * scale
                }
            };
            if !repelling {
                return None;
            }
            valid += 1;
        }
        (valid > 0).then_some(Unstable::Sampled {
            sampling: Sampled {
                region: REGION,
                seed,
                points: valid,
            },
            what: if s.is_some() {
                "the largest eigenvalue of A (of its symmetric form)"
            } else {
                "trace(A)"
            },
        })
    }

    /// A nonlinear ż: the slope ∂ż/∂z at z = 0 and zᵀż, with the nominal
    /// values exact and the control law substituted.
    fn nonlinear(&mut self, why: Nonlinearity, zdot: &[Id], u_subs: &[(Id, Id)]) -> Nonlinear {
        let closed = self.zdot_nominal(zdot, u_subs);
        let z_ids = self.z_ids.clone();
        let jac = self.cx.jacobian(&closed, &z_ids);
        let at_zero: Vec<(Id, Id)> = z_ids.iter().map(|z| (*z, self.cx.int(0))).collect();
        let j0: Vec<Vec<Id>> = jac
            .iter()
            .map(|row| {
                row.iter()
                    .map(|x| {
                        let x = self.cx.subs(*x, &at_zero);
                        self.cx.simplify(x)
                    })
                    .collect()
            })
            .collect();
        let mut rng = Rng::seed_from(ATTRACTIVITY_SEED);
        let envs: Vec<Env> = (0..ATTRACTIVITY_POINTS)
            .map(|_| self.sample(&mut rng))
            .collect();
        let q = z_ids.len();
        let mut unstable = None;
        let slope = if j0.iter().flatten().all(|x| self.cx.is_zero(*x)) {
            Slope::Zero
        } else {
            let sign = if q == 1 { self.sign(j0[0][0]) } else { None };
            match sign {
                Some(s) if s.nonpositive() => Slope::Symbolic {
                    text: self.cx.to_text(j0[0][0]),
                    strict: s == Sign::Neg,
                },
                _ => {
                    if sign == Some(Sign::Pos) {
                        unstable = Some(Unstable::Symbolic {
                            text: self.cx.to_text(j0[0][0]),
                        });
                    }
                    self.slope_sampled(&j0, &envs)
                }
            }
        };
        if unstable.is_none() && !matches!(slope, Slope::Zero | Slope::ZeroSampled { .. }) {
            unstable = self
                .repels_sampled(&j0, None, &envs, ATTRACTIVITY_SEED)
                .map(|u| match u {
                    Unstable::Sampled { sampling, .. } => Unstable::Sampled {
                        sampling,
                        what: "trace(dzdot/dz) at z = 0",
                    },
                    u => u,
                });
        }
        let dissipation = self.dissipation(&closed, &jac, &envs);
        if unstable.is_none() {
            if let Dissipation::Violated { sampling, positive } = &dissipation {
                if *positive == sampling.points {
                    unstable = Some(Unstable::Sampled {
                        sampling: *sampling,
                        what: "z^T zdot",
                    });
                }
            }
        }
        Nonlinear {
            why,
            slope,
            dissipation,
            unstable,
        }
    }

    /// The eigenvalues of the symmetric part of `j` over `envs`; an entry
    /// within 1e-9 of the size of its terms counts as 0 (rounding).
    fn slope_sampled(&self, j: &[Vec<Id>], envs: &[Env]) -> Slope {
        let mut valid = 0;
        let mut zero = true;
        let mut bounds = EigenBounds {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        };
        for env in envs {
            let m: Option<Vec<Vec<f64>>> = j
                .iter()
                .map(|row| {
                    row.iter()
                        .map(|x| {
                            let v = eval_at(&self.cx, *x, env)?;
                            let size = v.abs() + self.magnitude(*x, env);
                            Some(if v.abs() <= 1e-9 * size { 0.0 } else { v })
                        })
                        .collect()
                })
                .collect();
            let Some(m) = m else { continue };
            valid += 1;
            zero &= m.iter().flatten().all(|v| *v == 0.0);
            for v in jacobi_eigenvalues(&m) {
                bounds.min = bounds.min.min(v);
                bounds.max = bounds.max.max(v);
            }
        }
        if valid == 0 {
            return Slope::NotChecked;
        }
        let sampling = Sampled {
            region: REGION,
            seed: ATTRACTIVITY_SEED,
            points: valid,
        };
        if zero {
            return Slope::ZeroSampled { sampling };
        }
        Slope::Sampled {
            sampling,
            eigenvalues: bounds,
        }
    }

    /// zᵀż ≤ 0: symbolic for Q = 1 when ∂ż/∂z ≤ 0 at every z (ż(0) = 0 is the
    /// invariance just checked), else at the sampled points (z sampled too).
    fn dissipation(&mut self, closed: &[Id], jac: &[Vec<Id>], envs: &[Env]) -> Dissipation {
        if closed.len() == 1 {
            let d = self.cx.simplify(jac[0][0]);
            if self.sign(d).is_some_and(Sign::nonpositive) {
                return Dissipation::Symbolic {
                    slope: self.cx.to_text(d),
                };
            }
        }
        let z_names: Vec<String> = self
            .z_ids
            .iter()
            .map(|z| self.cx.symbol_name(*z).unwrap_or("z").to_string())
            .collect();
        let (mut valid, mut positive) = (0, 0);
        for env in envs {
            let zd: Option<Vec<f64>> = closed.iter().map(|e| eval_at(&self.cx, *e, env)).collect();
            let Some(zd) = zd else { continue };
            let z: Vec<f64> = z_names
                .iter()
                .map(|n| env.get(n).copied().unwrap_or(0.0))
                .collect();
            valid += 1;
            let dot: f64 = z.iter().zip(&zd).map(|(a, b)| a * b).sum();
            let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if dot > 1e-9 * norm(&z) * norm(&zd) {
                positive += 1;
            }
        }
        if valid == 0 {
            return Dissipation::NotChecked;
        }
        let sampling = Sampled {
            region: REGION,
            seed: ATTRACTIVITY_SEED,
            points: valid,
        };
        if positive == 0 {
            Dissipation::Sampled { sampling }
        } else {
            Dissipation::Violated { sampling, positive }
        }
    }

    /// `None`: not symmetric; `Some(None)`: symmetric (symbolic);
    /// `Some(Some(s))`: symmetric at the sampled points `s`.
    fn symmetry(&mut self, a: &[Vec<Id>], envs: &[Env]) -> Option<Option<Sampled>> {
        let mut symbolic = true;
        let mut numeric = true;
        let mut finite = vec![true; envs.len()];
        for (i, row) in a.iter().enumerate() {
            for (j, aij) in row.iter().enumerate().skip(i + 1) {
                let d = self.cx.sub(*aij, a[j][i]);
                let d = self.cx.simplify(d);
                if self.cx.is_zero(d) {
                    continue;
                }
                symbolic = false;
                for (k, env) in envs.iter().enumerate() {
                    let Some(v) = eval_at(&self.cx, d, env) else {
                        finite[k] = false;
                        continue;
                    };
                    let scale = 1.0 + eval_at(&self.cx, *aij, env).unwrap_or(0.0).abs();
                    if v.abs() > 1e-9 * scale {
                        numeric = false;
                    }
                }
            }
        }
        match (symbolic, numeric) {
            (true, _) => Some(None),
            (false, true) => Some(Some(Sampled {
                region: REGION,
                seed: STRUCTURE_SEED,
                points: finite.iter().filter(|f| **f).count(),
            })),
            (false, false) => None,
        }
    }

    /// Definiteness and rank one of a symmetric A, from its eigenvalues.
    fn definiteness(&mut self, a: &[Vec<Id>], envs: &[Env]) -> Definiteness {
        let mut nsd = true;
        let mut rank_one = true;
        let mut valid = 0;
        let mut bounds = EigenBounds {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        };
        for env in envs {
            let Some(m) = eval_matrix(&self.cx, a, env) else {
                continue;
            };
            valid += 1;
            let ev = jacobi_eigenvalues(&m);
            let scale = ev.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1e-300);
            for v in &ev {
                bounds.min = bounds.min.min(*v);
                bounds.max = bounds.max.max(*v);
            }
            if ev.iter().any(|v| *v > 1e-9 * scale) {
                nsd = false;
            }
            if ev.iter().filter(|v| v.abs() > 1e-9 * scale).count() > 1 {
                rank_one = false;
            }
        }
        // A symbolic rank one with a pivot of a shown sign is a proof, which
        // outranks the samples (their rounding can make a large A look
        // indefinite, and they may miss where A is positive).
        let symbolic = if rank_one {
            self.rank_one_symbolic(a).map(|k| {
                let proof = match self.sign(a[k][k]) {
                    Some(Sign::Neg) => Some(PivotSign::Negative),
                    Some(s) if a.len() == 1 && s.nonpositive() => Some(PivotSign::NonPositive),
                    _ => None,
                };
                RankOne::Symbolic {
                    pivot: k,
                    pivot_text: self.cx.to_text(a[k][k]),
                    proof,
                }
            })
        } else {
            None
        };
        let proven = matches!(symbolic, Some(RankOne::Symbolic { proof: Some(_), .. }));
        if valid == 0 && !proven {
            return Definiteness::NotChecked;
        }
        let sampling = Sampled {
            region: REGION,
            seed: STRUCTURE_SEED,
            points: valid,
        };
        if !nsd && !proven {
            return Definiteness::Indefinite {
                sampling,
                eigenvalues: bounds,
            };
        }
        let rank_one = rank_one.then(|| symbolic.unwrap_or(RankOne::Sampled));
        Definiteness::NegativeSemidefinite {
            sampling,
            eigenvalues: bounds,
            rank_one,
            not_finite: envs.len() - valid,
        }
    }

    /// A symmetric A is rank one iff A_ij A_kk = A_ik A_kj for a nonzero pivot A_kk;
    /// returns the pivot when the simplifier proves every identity.
    fn rank_one_symbolic(&mut self, a: &[Vec<Id>]) -> Option<usize> {
        let q = a.len();
        let k = (0..q).find(|k| !self.cx.is_zero(a[*k][*k]))?;
        for i in 0..q {
            for j in i..q {
                let p = self.cx.mul(&[a[i][j], a[k][k]]);
                let r = self.cx.mul(&[a[i][k], a[k][j]]);
                let d = self.cx.sub(p, r);
                if self.cx.is_zero(d) {
                    continue;
                }
                let d = self.cx.expand(d);
                let d = self.cx.simplify(d);
                if !self.cx.is_zero(d) {
                    return None;
                }
            }
        }
        Some(k)
    }
}
