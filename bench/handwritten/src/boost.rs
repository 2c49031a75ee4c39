//! DC–DC boost converter, adaptive output-feedback I&I (paper section 5), written by hand.
//!
//! Averaged model (32): L·i̇l = −u·y + E, C·ẏ = −y/R + u·il. Only y is measured;
//! θ = (E, il), β = (λ1y, λ2y), estimates Ê = θ̂1 + λ1y, îl = θ̂2 + λ2y. Controller (36):
//!   θ̂̇1 = −(λ1/C)(u(θ̂2 + λ2y) − y/R),
//!   θ̂̇2 = −(λ2/C)(u(θ̂2 + λ2y) − y/R) + (θ̂1 + λ1y − uy)/L,
//!   u = sat[ε,1]((θ̂1 + λ1y)/y*).

/// Known constants and gains (paper values by `Default`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoostHand {
    /// Inductance (H).
    pub l: f64,
    /// Capacitance (F).
    pub c: f64,
    /// Load resistance (Ω), as known to the controller and in the plant.
    pub r: f64,
    /// β = (λ1y, λ2y).
    pub lambda1: f64,
    /// β = (λ1y, λ2y).
    pub lambda2: f64,
    /// Lower duty-ratio bound ε.
    pub eps: f64,
}

impl Default for BoostHand {
    fn default() -> Self {
        Self {
            l: 1.36e-3,
            c: 94e-6,
            r: 120.0,
            lambda1: 0.2,
            lambda2: 1.0,
            eps: 0.1,
        }
    }
}

impl BoostHand {
    /// u = sat[ε,1]((θ̂1 + λ1y)/y*) (never panics: `max`/`min`, not `clamp`).
    #[inline]
    pub fn control(&self, y: f64, th: &[f64; 2], ystar: f64) -> f64 {
        ((th[0] + self.lambda1 * y) / ystar).max(self.eps).min(1.0)
    }

    /// Update law (36) for a given u.
    #[inline]
    pub fn update(&self, y: f64, th: &[f64; 2], u: f64) -> [f64; 2] {
        let m = (u * (th[1] + self.lambda2 * y) - y / self.r) / self.c;
        [
            -self.lambda1 * m,
            -self.lambda2 * m + (th[0] + self.lambda1 * y - u * y) / self.l,
        ]
    }

    /// Closed loop `[il, y, θ̂1, θ̂2]` with the true input voltage `e` and reference `ystar`.
    #[inline]
    pub fn closed_loop_rhs(&self, xc: &[f64; 4], e: f64, ystar: f64) -> [f64; 4] {
        let (il, y) = (xc[0], xc[1]);
        let th = [xc[2], xc[3]];
        let u = self.control(y, &th, ystar);
        let yr = y / self.r;
        let m = (u * (th[1] + self.lambda2 * y) - yr) / self.c;
        [
            (e - u * y) / self.l,
            (-yr + u * il) / self.c,
            -self.lambda1 * m,
            -self.lambda2 * m + (th[0] + self.lambda1 * y - u * y) / self.l,
        ]
    }
}
