//! Adaptive backstepping comparator with tuning functions (Krstić,
//! Kanellakopoulos and Kokotović 1995, ch. 4, Table 4.1 style).
//!
//! # Derivation
//!
//! The plant (21) is in parametric strict-feedback form with regressors
//! `φ1 = 0`, `φ2 = ψ(x1, x2)`, `φ3 = 0`, a known drift `−x3/τ` and a known
//! input gain `1/τ`:
//!
//! ```text
//! ẋ1 = x2,   ẋ2 = x3 + ψᵀθ,   ẋ3 = (u − x3)/τ.
//! ```
//!
//! One estimate θ̂ (no overparametrisation), adaptation gain `Γ = γ_ab I`,
//! error coordinates `z1 = x1`, `z2 = x2 − α1`, `z3 = x3 − α2`.
//!
//! * Step 1. `α1 = −c1 z1` (`w1 = φ1 = 0`, tuning function `τ1 = 0`).
//!   Then `ż1 = −c1 z1 + z2`.
//! * Step 2. `ż2 = x3 + ψᵀθ + c1 x2`, regressor `w2 = φ2 − ∂α1/∂x1 φ1 = ψ`,
//!   tuning function `τ2 = τ1 + w2 z2 = ψ z2`, and (α1 does not depend on θ̂)
//!
//!   ```text
//!   α2 = −z1 − c2 z2 − ψᵀθ̂ + ∂α1/∂x1 x2 = −z1 − c2 z2 − c1 x2 − ψᵀθ̂,
//!   ```
//!   so `ż2 = −z1 − c2 z2 + z3 + ψᵀθ̃` with `θ̃ = θ − θ̂`.
//! * Step 3. `ż3 = (u − x3)/τ − ∂α2/∂x1 x2 − ∂α2/∂x2 (x3 + ψᵀθ) − ∂α2/∂θ̂ θ̂̇`,
//!   with
//!
//!   ```text
//!   ∂α2/∂x1 = −1 − c1 c2 − ∂ψᵀ/∂x1 θ̂,   ∂α2/∂x2 = −c1 − c2 − ∂ψᵀ/∂x2 θ̂,
//!   ∂α2/∂θ̂ = −ψᵀ,
//!   w3 = φ3 − ∂α2/∂x1 φ1 − ∂α2/∂x2 φ2 = −∂α2/∂x2 ψ,
//!   τ3 = τ2 + w3 z3 = ψ (z2 − ∂α2/∂x2 z3),        θ̂̇ = Γ τ3,
//!   (u − x3)/τ = α3 = −z2 − c3 z3 − w3ᵀθ̂ + ∂α2/∂x1 x2 + ∂α2/∂x2 x3
//!                     + ∂α2/∂θ̂ Γ τ3
//!   ```
//!   (the extra tuning term `Σ_k ∂α_{k−1}/∂θ̂ Γ w3 z_k` of Table 4.1 vanishes
//!   because α1 does not depend on θ̂). Then `ż3 = −z2 − c3 z3 + w3ᵀθ̃`.
//!
//! With `V = ½(z1² + z2² + z3²) + ½ θ̃ᵀΓ⁻¹θ̃`,
//! `V̇ = −c1 z1² − c2 z2² − c3 z3² + θ̃ᵀ(τ3 − Γ⁻¹θ̂̇) = −c1 z1² − c2 z2² − c3 z3²`:
//! the z-system is uniformly stable, `z → 0`, so `x1 → 0`; θ̂ stays bounded.
//!
//! # Matching the I&I target dynamics
//!
//! With `θ̃ = 0`, `x1 = z1`, `z2 = ẋ1 + c1 x1` give
//! `ẍ1 = −(1 + c1 c2) x1 − (c1 + c2) ẋ1 + z3`, the I&I target
//! `ẍ1 = −k1 x1 − k2 ẋ1 + ζ` for `1 + c1 c2 = k1 = 25`, `c1 + c2 = k2 = 10`:
//! `c1 = 4`, `c2 = 6`. Then `z3 = x3 + k1 x1 + k2 x2 + ψᵀθ̂` is exactly the
//! I&I manifold coordinate ζ with θ̂ in place of θ̂ + β, and `c3 = λ = 5` gives it
//! the same nominal decay rate. Adaptation gain: `Γ = γ_ab I` with `γ_ab = 1`
//! by default (the book's wing-rock gains are not available to us; see
//! [`AdaptiveBackstepping::gamma`] and the Γ table of `iandi reproduce`).

use iandi_runtime::OdeSystem;

use super::plant::{dot5, dpsi_dx1, dpsi_dx2, plant_rhs, psi, TAU, THETA};

/// Adaptive backstepping with tuning functions for (21).
#[derive(Clone, Copy, Debug)]
pub struct AdaptiveBackstepping {
    /// Gain of step 1 (`c1 = 4` matches `k1 = 25`, `k2 = 10` with `c2 = 6`).
    pub c1: f64,
    /// Gain of step 2.
    pub c2: f64,
    /// Gain of step 3 (`c3 = λ = 5`).
    pub c3: f64,
    /// Adaptation gain: `Γ = gamma · I` (default 1).
    pub gamma: f64,
    /// Aileron time constant τ (known).
    pub tau: f64,
}

impl Default for AdaptiveBackstepping {
    fn default() -> Self {
        Self {
            c1: 4.0,
            c2: 6.0,
            c3: 5.0,
            gamma: 1.0,
            tau: TAU,
        }
    }
}

impl AdaptiveBackstepping {
    /// The error coordinates `[z1, z2, z3]` of the backstepping design.
    pub fn errors(&self, x: &[f64; 3], theta_hat: &[f64; 5]) -> [f64; 3] {
        let (x1, x2, x3) = (x[0], x[1], x[2]);
        let z2 = x2 + self.c1 * x1;
        let a2 = -x1 - self.c2 * z2 - self.c1 * x2 - dot5(&psi(x1, x2), theta_hat);
        [x1, z2, x3 - a2]
    }

    /// Control `u` and update law `θ̂̇ = Γ τ3` at state `x` and estimate `θ̂`.
    #[inline(always)]
    pub fn control_update(&self, x: &[f64; 3], theta_hat: &[f64; 5]) -> (f64, [f64; 5]) {
        let (x1, x2, x3) = (x[0], x[1], x[2]);
        let (c1, c2, c3) = (self.c1, self.c2, self.c3);
        let p = psi(x1, x2);
        let z2 = x2 + c1 * x1;
        let pth = dot5(&p, theta_hat);
        let a2 = -x1 - c2 * z2 - c1 * x2 - pth;
        let a2_x1 = -1.0 - c1 * c2 - dot5(&dpsi_dx1(x1, x2), theta_hat);
        let a2_x2 = -c1 - c2 - dot5(&dpsi_dx2(x1, x2), theta_hat);
        let z3 = x3 - a2;
        let s = z2 - a2_x2 * z3;
        let mut thd = [0.0; 5];
        for i in 0..5 {
            thd[i] = self.gamma * p[i] * s;
        }
        // α3 = −z2 − c3 z3 − w3ᵀθ̂ + ∂α2/∂x1 x2 + ∂α2/∂x2 x3 + ∂α2/∂θ̂ Γτ3,
        // w3ᵀθ̂ = −∂α2/∂x2 ψᵀθ̂,  ∂α2/∂θ̂ Γτ3 = −ψᵀθ̂̇.
        let a3 = -z2 - c3 * z3 + a2_x2 * pth + a2_x1 * x2 + a2_x2 * x3 - dot5(&p, &thd);
        (x3 + self.tau * a3, thd)
    }
}

/// Closed loop of [`AdaptiveBackstepping`] with the plant at the true θ,
/// state `[x1, x2, x3, θ̂0..θ̂4]`.
#[derive(Clone, Copy, Debug)]
pub struct BacksteppingLoop {
    /// The controller.
    pub ctrl: AdaptiveBackstepping,
    /// True parameters of the plant.
    pub theta: [f64; 5],
}

impl Default for BacksteppingLoop {
    fn default() -> Self {
        Self {
            ctrl: AdaptiveBackstepping::default(),
            theta: THETA,
        }
    }
}

impl BacksteppingLoop {
    /// Splits a closed-loop state into plant state and estimate.
    #[inline(always)]
    pub fn split(xc: &[f64; 8]) -> ([f64; 3], [f64; 5]) {
        ([xc[0], xc[1], xc[2]], [xc[3], xc[4], xc[5], xc[6], xc[7]])
    }
}

impl OdeSystem for BacksteppingLoop {
    type State = [f64; 8];
    #[inline(always)]
    fn rhs(&self, _t: f64, xc: &[f64; 8], dx: &mut [f64; 8]) {
        let (x, th) = Self::split(xc);
        let (u, thd) = self.ctrl.control_update(&x, &th);
        let f = plant_rhs(&x, u, &self.theta, self.ctrl.tau);
        dx[..3].copy_from_slice(&f);
        dx[3..].copy_from_slice(&thd);
    }
}
