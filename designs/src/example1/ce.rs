//! The certainty-equivalence comparator of Example 1 (section 2):
//! `u = −k x − θ̂ x²`, `θ̂̇ = γ x³`, from `V = ½x² + (θ̂ − θ)²/(2γ)`,
//! `V̇ = −k x²`. It stabilises `x = 0` but says nothing about `θ̂ − θ` except
//! that it converges to a constant.

use iandi_runtime::OdeSystem;

/// Certainty-equivalence adaptive controller for `ẋ = θ x² + u`, closed with the
/// plant at the true θ; state `[x, θ̂]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CertaintyEquivalence {
    /// Feedback gain `k > 0` (same as the I&I design's).
    pub k: f64,
    /// Adaptation gain `γ > 0` (same as the I&I design's).
    pub gamma: f64,
    /// True parameter θ of the plant.
    pub theta: f64,
}

impl CertaintyEquivalence {
    /// The control law `u = −k x − θ̂ x²`.
    #[inline(always)]
    pub fn control(&self, x: f64, theta_hat: f64) -> f64 {
        -self.k * x - theta_hat * x * x
    }
    /// The update law `θ̂̇ = γ x³`.
    #[inline(always)]
    pub fn update(&self, x: f64) -> f64 {
        self.gamma * x * x * x
    }
}

impl OdeSystem for CertaintyEquivalence {
    type State = [f64; 2];
    #[inline(always)]
    fn rhs(&self, _t: f64, s: &[f64; 2], dx: &mut [f64; 2]) {
        let (x, th) = (s[0], s[1]);
        dx[0] = self.theta * x * x + self.control(x, th);
        dx[1] = self.update(x);
    }
}
