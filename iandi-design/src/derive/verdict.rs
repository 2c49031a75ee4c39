//! The verdicts of the checks of ż (`docs/theory.md`, "3 Checks"): whether
//! z = 0 is invariant and the structure of ż = A z, as data. The report texts
//! (the derivation snapshot, the generated `derivation()`) are their `Display`.

use iandi_expr::Id;
use std::fmt;

/// Where the numeric checks sample: every symbol (states, estimates, z, inputs,
/// references) uniform in `[-half_width·s, half_width·s]`, the magnitude `s`
/// drawn from `scales` for each symbol and point; known constants, gains and
/// nominals at their defaults times a factor uniform in `factor`; the
/// uncertain constants at their nominal values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    pub half_width: f64,
    pub scales: &'static [f64],
    pub factor: (f64, f64),
}

/// The region of every sampled check: magnitudes from 1.5 to 1500.
pub const REGION: Region = Region {
    half_width: 1.5,
    scales: &[1.0, 10.0, 100.0, 1000.0],
    factor: (0.5, 1.5),
};

impl fmt::Display for Region {
    /// `signals up to 1500 in size, constants at 0.5..1.5 x their defaults`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let top = self.scales.iter().fold(0.0f64, |a, b| a.max(*b)) * self.half_width;
        write!(
            f,
            "signals up to {top} in size, constants at {}..{} x their defaults",
            self.factor.0, self.factor.1
        )
    }
}

/// A numeric check at deterministic pseudo-random points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampled {
    pub region: Region,
    /// The generator's seed.
    pub seed: u64,
    /// Points where every checked expression was finite.
    pub points: usize,
}

/// Invariance of the manifold z = 0: ż at z = 0 (nominal values exact, the
/// control law substituted) must vanish.
#[derive(Clone, Debug, PartialEq)]
pub enum Invariance {
    /// The residual simplifies to 0.
    Symbolic,
    /// The simplifier left a residual; it vanished (`|value| ≤ tolerance·(1 + |ż|)`)
    /// at every sampled point.
    Sampled { sampling: Sampled, tolerance: f64 },
    /// Not checked: no sampled point where ż is finite (`attempts` tried).
    /// An error unless the design says `assume invariance;` (then `Assumed`).
    NotChecked { attempts: usize },
    /// Not checked (as `NotChecked`), accepted by `assume invariance;`.
    Assumed { attempts: usize },
    /// Not invariant: `zdot[entry]` at z = 0 is `residual`, `value` at a sampled point.
    Violated {
        entry: usize,
        residual: String,
        value: f64,
    },
}

/// The structure of ż in z.
#[derive(Clone, Debug, PartialEq)]
pub enum Structure {
    /// Nothing is estimated (Q = 0).
    NoEstimates,
    /// ż is not linear in z; what is known of the attractivity of z = 0.
    NotLinear(Nonlinear),
    /// ż = A z.
    Linear(Linear),
}

/// Why ż is not linear in z.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Nonlinearity {
    /// Some z_j enters with degree other than 0 or 1 (or inside a function).
    Degree { entry: usize, z: usize },
    /// The coefficient of z_j depends on z (products of z entries).
    Products { entry: usize, z: usize },
}

/// A nonlinear ż: the attractivity of z = 0, from ∂ż/∂z at z = 0 and from
/// zᵀż (both with the nominal values exact and the control law substituted,
/// as in the invariance check).
#[derive(Clone, Debug, PartialEq)]
pub struct Nonlinear {
    pub why: Nonlinearity,
    pub slope: Slope,
    pub dissipation: Dissipation,
    /// z = 0 repels (a warning at compile time).
    pub unstable: Option<Unstable>,
}

/// ∂ż/∂z at z = 0: its sign (Q = 1) or the eigenvalues of its symmetric part.
#[derive(Clone, Debug, PartialEq)]
pub enum Slope {
    /// Every entry simplifies to 0: the linearisation says nothing.
    Zero,
    /// Every entry vanishes (up to rounding) at the sampled points.
    ZeroSampled { sampling: Sampled },
    /// Q = 1: `text` is ≤ 0 (`strict`: < 0) by the signs of its factors, with
    /// gains, known constants and nominals of the signs of their defaults.
    Symbolic { text: String, strict: bool },
    /// The eigenvalues of its symmetric part (Q = 1: the value) over the
    /// sampled points.
    Sampled {
        sampling: Sampled,
        eigenvalues: EigenBounds,
    },
    /// No sampled point where it is finite.
    NotChecked,
}

/// zᵀż ≤ 0: |z| does not grow.
#[derive(Clone, Debug, PartialEq)]
pub enum Dissipation {
    /// Q = 1: ∂ż/∂z (`slope`, at every z) is ≤ 0 by the signs of its factors
    /// and ż = 0 at z = 0, so z·ż ≤ 0 for every z.
    Symbolic { slope: String },
    /// zᵀż ≤ 1e-9·|z|·|ż| at every sampled point (z sampled too).
    Sampled { sampling: Sampled },
    /// zᵀż > 0 at `positive` of the sampled points.
    Violated { sampling: Sampled, positive: usize },
    /// No sampled point where ż is finite.
    NotChecked,
}

/// Why z = 0 repels: reported as a compile-time warning.
#[derive(Clone, Debug, PartialEq)]
pub enum Unstable {
    /// Q = 1: ż's slope in z (`text`: A or ∂ż/∂z at z = 0) is > 0 by the
    /// signs of its factors.
    Symbolic { text: String },
    /// At every sampled point, some eigenvalue has a positive real part:
    /// trace(A) > 0 or, for a symmetric (or diagonally scaled symmetric) A,
    /// its largest eigenvalue > 0 (`what` says which).
    Sampled {
        sampling: Sampled,
        what: &'static str,
    },
}

/// ż = A z and what is known of A.
#[derive(Clone, Debug, PartialEq)]
pub struct Linear {
    /// `A[i][j]`, the coefficient of z_j in ż_i.
    pub a: Vec<Vec<Id>>,
    pub symmetry: Symmetry,
    /// z = 0 repels (a warning at compile time).
    pub unstable: Option<Unstable>,
}

/// Symmetry of A; for a symmetric A, its definiteness.
#[derive(Clone, Debug, PartialEq)]
pub enum Symmetry {
    /// `A[i][j] − A[j][i]` does not vanish.
    NotSymmetric,
    /// Every `A[i][j] − A[j][i]` simplifies to 0.
    Symbolic(Definiteness),
    /// `A[i][j] − A[j][i]` vanishes at the sampled points.
    Sampled(Sampled, Definiteness),
    /// Not symmetric, but A = −Γ M with Γ = diag(`gains`) > 0 (by the signs of
    /// the constants' defaults) and M symmetric (symbolic): Γ⁻¹A is symmetric,
    /// and its definiteness is that of the Lyapunov function zᵀΓ⁻¹z.
    Scaled {
        gains: Vec<String>,
        definiteness: Definiteness,
    },
}

/// Definiteness of a symmetric A, from its eigenvalues at sampled points.
#[derive(Clone, Debug, PartialEq)]
pub enum Definiteness {
    /// No sampled point where every entry of A is finite.
    NotChecked,
    /// Every eigenvalue ≤ 1e-9 · (largest |eigenvalue|) at every point.
    NegativeSemidefinite {
        sampling: Sampled,
        eigenvalues: EigenBounds,
        rank_one: Option<RankOne>,
        /// Sampled points where A was not finite (`x^x` at x < 0): the
        /// samples say nothing there.
        not_finite: usize,
    },
    /// Some eigenvalue is positive at some point.
    Indefinite {
        sampling: Sampled,
        eigenvalues: EigenBounds,
    },
}

/// The smallest and the largest eigenvalue of A over the sampled points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EigenBounds {
    pub min: f64,
    pub max: f64,
}

/// Rank one (A = −c v vᵀ, c ≥ 0): at most one eigenvalue is not (relatively) zero at every point.
#[derive(Clone, Debug, PartialEq)]
pub enum RankOne {
    /// `A[i][j] A[k][k] = A[i][k] A[k][j]` simplifies for the pivot `k`;
    /// `pivot_text` is `A[k][k]`; `proof`: what the sign rules show of the
    /// pivot, when that makes A negative semidefinite symbolically.
    Symbolic {
        pivot: usize,
        pivot_text: String,
        proof: Option<PivotSign>,
    },
    /// Only the eigenvalues say so.
    Sampled,
}

/// The sign of a rank-one A's pivot that the sign rules show (gains, known
/// constants and nominals of the signs of their defaults): A = a aᵀ / A[k][k]
/// is then negative semidefinite wherever it is defined, whatever the samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PivotSign {
    /// A[k][k] < 0.
    Negative,
    /// A[k][k] ≤ 0, which suffices for a 1×1 A.
    NonPositive,
}

impl Invariance {
    /// Whether z = 0 was found invariant (or assumed so); `NotChecked` and
    /// `Violated` are errors.
    pub fn holds(&self) -> bool {
        !matches!(
            self,
            Invariance::Violated { .. } | Invariance::NotChecked { .. }
        )
    }
}

impl fmt::Display for Invariance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Invariance::Symbolic => f.write_str(
                "symbolic: zdot simplifies to 0 at z = 0 (nominal values exact, control law substituted)",
            ),
            Invariance::Sampled { sampling, .. } => write!(
                f,
                "numeric: the simplifier did not reduce zdot at z = 0 to 0; it vanished (|value| <= 1e-8 relative to its terms) at {} deterministic random points ({})",
                sampling.points, sampling.region
            ),
            Invariance::NotChecked { attempts } => write!(
                f,
                "the invariance of z = 0 was not checked: zdot at z = 0 is not finite at any of {attempts} test points ({REGION}); check where the update law, beta and the plant are defined (ln, sqrt, a division), or write `assume invariance;` in the block to accept the design without this check"
            ),
            Invariance::Assumed { attempts } => write!(
                f,
                "assumed (`assume invariance;`), not checked: zdot at z = 0 is not finite at any of {attempts} test points"
            ),
            Invariance::Violated {
                entry,
                residual,
                value,
            } => write!(
                f,
                "the manifold z = 0 is not invariant: zdot[{entry}] at z = 0 (nominal values exact, control law substituted) is `{residual}`, which is {value:.3e} at a random test point, not 0; check the update law, beta and the plant"
            ),
        }
    }
}

impl Structure {
    /// The matrix A when ż = A z.
    pub fn a(&self) -> Option<&[Vec<Id>]> {
        match self {
            Structure::Linear(l) => Some(&l.a),
            _ => None,
        }
    }

    /// Why z = 0 repels, when it was shown to (the compile-time warning).
    pub fn unstable(&self) -> Option<&Unstable> {
        match self {
            Structure::Linear(l) => l.unstable.as_ref(),
            Structure::NotLinear(n) => n.unstable.as_ref(),
            Structure::NoEstimates => None,
        }
    }
}

impl fmt::Display for Structure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Structure::NoEstimates => f.write_str("no estimated quantities"),
            Structure::NotLinear(n) => {
                match n.why {
                    Nonlinearity::Degree { .. } => f.write_str("zdot is not linear in z")?,
                    Nonlinearity::Products { .. } => {
                        f.write_str("zdot is not linear in z (products of z entries)")?
                    }
                }
                write!(f, "{}{}", n.slope, n.dissipation)?;
                match &n.unstable {
                    Some(u) => write!(f, "; UNSTABLE: {u}"),
                    None => Ok(()),
                }
            }
            Structure::Linear(l) => {
                write!(f, "zdot = A z (linear in z){}", l.symmetry)?;
                match &l.unstable {
                    Some(u) => write!(f, "; UNSTABLE: {u}"),
                    None => Ok(()),
                }
            }
        }
    }
}

impl fmt::Display for Symmetry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Symmetry::NotSymmetric => f.write_str("; A is not symmetric"),
            Symmetry::Symbolic(d) => write!(f, "; A is symmetric (symbolic){d}"),
            Symmetry::Sampled(_, d) => write!(
                f,
                "; A is symmetric (numerically, at deterministic random points){d}"
            ),
            Symmetry::Scaled {
                gains,
                definiteness,
            } => {
                let g = gains.join(", ");
                let inv: Vec<String> = gains.iter().map(|g| format!("1/({g})")).collect();
                let inv = inv.join(", ");
                write!(
                    f,
                    "; A is not symmetric, but diag({inv}) A is (symbolic), with diag({g}) > 0 for constants of the signs of their defaults"
                )?;
                match definiteness {
                    Definiteness::NegativeSemidefinite { .. } => write!(
                        f,
                        "{definiteness}, so the Lyapunov function z^T diag({inv}) z does not grow: its derivative is 2 z^T diag({inv}) A z <= 0"
                    ),
                    _ => write!(f, "{definiteness}"),
                }
            }
        }
    }
}

impl fmt::Display for Definiteness {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Definiteness::NotChecked => Ok(()),
            Definiteness::NegativeSemidefinite {
                rank_one:
                    Some(RankOne::Symbolic {
                        pivot: k,
                        pivot_text,
                        proof: Some(sign),
                    }),
                ..
            } => {
                let rel = match sign {
                    PivotSign::Negative => "<",
                    PivotSign::NonPositive => "<=",
                };
                write!(
                    f,
                    "; negative semidefinite (symbolic): rank one, A = A[:,{k}] A[{k},:] / A[{k}][{k}] with A[{k}][{k}] = {pivot_text} {rel} 0 (by the signs of its factors, constants of the signs of their defaults)"
                )
            }
            Definiteness::NegativeSemidefinite {
                sampling,
                rank_one,
                not_finite,
                ..
            } => {
                write!(
                    f,
                    "; negative semidefinite (numerically, eigenvalues at {} points: {})",
                    sampling.points, sampling.region
                )?;
                if *not_finite > 0 {
                    write!(
                        f,
                        " but A is not finite at the other {not_finite} sampled points, where nothing is shown"
                    )?;
                }
                match rank_one {
                    Some(r) => write!(f, "{r}"),
                    None => Ok(()),
                }
            }
            Definiteness::Indefinite { .. } => {
                f.write_str("; not negative semidefinite everywhere (numerically)")
            }
        }
    }
}

impl fmt::Display for RankOne {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RankOne::Symbolic {
                pivot: k,
                pivot_text,
                ..
            } => write!(
                f,
                "; rank one (symbolic): A = A[:,{k}] A[{k},:] / A[{k}][{k}] with A[{k}][{k}] = {pivot_text} (a negative semidefinite outer product of column {k} of A with itself)"
            ),
            RankOne::Sampled => f.write_str(
                "; rank one (numerically): one eigenvalue of A is not zero at each point, the others vanish",
            ),
        }
    }
}

impl fmt::Display for Slope {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Slope::Zero => f.write_str(
                "; dzdot/dz vanishes at z = 0 (symbolic): the linearisation says nothing about attractivity",
            ),
            Slope::ZeroSampled { sampling } => write!(
                f,
                "; dzdot/dz vanishes at z = 0 (numerically, at {} points: {}): the linearisation says nothing about attractivity",
                sampling.points, sampling.region
            ),
            Slope::Symbolic { text, strict } => write!(
                f,
                "; dzdot/dz at z = 0 is {text} {} 0 (symbolic, by the signs of its factors, for constants of the signs of their defaults): the linearisation at z = 0 {}",
                if *strict { "<" } else { "<=" },
                if *strict { "contracts" } else { "does not expand" }
            ),
            Slope::Sampled {
                sampling,
                eigenvalues,
            } => {
                let verdict = if eigenvalues.max <= 0.0 {
                    "<= 0"
                } else if eigenvalues.min > 0.0 {
                    "> 0"
                } else {
                    "of both signs"
                };
                write!(
                    f,
                    "; the eigenvalues of the symmetric part of dzdot/dz at z = 0 are {verdict} (numerically, in [{:.3e}, {:.3e}] at {} points: {})",
                    eigenvalues.min, eigenvalues.max, sampling.points, sampling.region
                )
            }
            Slope::NotChecked => {
                f.write_str("; dzdot/dz at z = 0 was not finite at any test point")
            }
        }
    }
}

impl fmt::Display for Dissipation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Dissipation::Symbolic { slope } => write!(
                f,
                "; z*zdot <= 0 for every z (symbolic: dzdot/dz = {slope} <= 0 everywhere and zdot = 0 at z = 0), so |z| does not grow"
            ),
            Dissipation::Sampled { sampling } => write!(
                f,
                "; z^T zdot <= 0 (numerically, at {} points with z sampled too), evidence that |z| does not grow",
                sampling.points
            ),
            Dissipation::Violated { sampling, positive } => write!(
                f,
                "; z^T zdot > 0 at {positive} of the {} points: |z| can grow",
                sampling.points
            ),
            Dissipation::NotChecked => {
                f.write_str("; z^T zdot was not finite at any test point")
            }
        }
    }
}

impl fmt::Display for Unstable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Unstable::Symbolic { text } => write!(
                f,
                "z = 0 repels: zdot grows with z at rate {text} > 0 (symbolic, for constants of the signs of their defaults); check the sign of beta and of the gains"
            ),
            Unstable::Sampled { sampling, what } => write!(
                f,
                "z = 0 repels: {what} > 0 at every one of {} sampled points ({}); check the sign of beta and of the gains",
                sampling.points, sampling.region
            ),
        }
    }
}
