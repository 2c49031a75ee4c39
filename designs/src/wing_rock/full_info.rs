//! Full-information comparator: feedback linearisation with the *true* θ.
//!
//! The same target dynamics as the I&I design with `z ≡ 0`: the manifold
//! coordinate `ζ = x3 + k1 x1 + k2 x2 + ψᵀθ` (θ known), and `u` chosen so that
//!
//! ```text
//! ζ̇ = (u − x3)/τ + δ1 x2 + δ2 (x3 + ψᵀθ) = −σ ζ,
//! δ1 = k1 + ∂ψᵀ/∂x1 θ,   δ2 = k2 + ∂ψᵀ/∂x2 θ,   σ = λ + ε δ2²,
//! u  = x3 + τ (−σ ζ − δ1 x2 − δ2 (x3 + ψᵀθ)),
//! ```
//!
//! so that `ẍ1 = −k1 x1 − k2 ẋ1 + ζ` with `ζ → 0` (the (23) system at `z = 0`).
//! Gains: those of the I&I design, `k1 = 25`, `k2 = 10`, `λ = 5`, `ε = 1e-4`.

use iandi_runtime::OdeSystem;

use super::plant::{dot5, dpsi_dx1, dpsi_dx2, plant_rhs, psi, TAU, THETA};

/// The full-information (known-θ) feedback-linearising controller.
#[derive(Clone, Copy, Debug)]
pub struct FullInformation {
    /// Target stiffness `k1`.
    pub k1: f64,
    /// Target damping `k2`.
    pub k2: f64,
    /// Manifold attraction rate λ.
    pub lambda: f64,
    /// Damping weight ε of `σ = λ + ε δ2²`.
    pub eps: f64,
    /// Aileron time constant τ (known).
    pub tau: f64,
    /// The parameters, known to this controller and used by the plant.
    pub theta: [f64; 5],
}

impl Default for FullInformation {
    fn default() -> Self {
        Self {
            k1: 25.0,
            k2: 10.0,
            lambda: 5.0,
            eps: 1e-4,
            tau: TAU,
            theta: THETA,
        }
    }
}

impl FullInformation {
    /// The manifold coordinate `ζ = x3 + k1 x1 + k2 x2 + ψᵀθ`.
    pub fn zeta(&self, x: &[f64; 3]) -> f64 {
        x[2] + self.k1 * x[0] + self.k2 * x[1] + dot5(&psi(x[0], x[1]), &self.theta)
    }

    /// The control law `u(x)`.
    #[inline(always)]
    pub fn control(&self, x: &[f64; 3]) -> f64 {
        let (x1, x2, x3) = (x[0], x[1], x[2]);
        let p = psi(x1, x2);
        let zeta = x3 + self.k1 * x1 + self.k2 * x2 + dot5(&p, &self.theta);
        let d1 = self.k1 + dot5(&dpsi_dx1(x1, x2), &self.theta);
        let d2 = self.k2 + dot5(&dpsi_dx2(x1, x2), &self.theta);
        let sigma = self.lambda + self.eps * d2 * d2;
        let x2dot = x3 + dot5(&p, &self.theta);
        x3 + self.tau * (-sigma * zeta - d1 * x2 - d2 * x2dot)
    }
}

impl OdeSystem for FullInformation {
    type State = [f64; 3];
    #[inline(always)]
    fn rhs(&self, _t: f64, x: &[f64; 3], dx: &mut [f64; 3]) {
        *dx = plant_rhs(x, self.control(x), &self.theta, self.tau);
    }
}
