//! Image-plane references `x*(t)` with their analytic derivatives.
//!
//! The design declares `reference xs[2] order 2;`, so the controller reads the
//! reference vector `r = [x*1, x*2, ẋ*1, ẋ*2, ẍ*1, ẍ*2]` (the `xs`, `der(xs)`,
//! `der2(xs)` of the design block, in that order).

/// A reference trajectory in the image plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reference {
    /// A constant set point (Fig. 4: `x* = (0.1, 0.1)`).
    SetPoint([f64; 2]),
    /// `x*(t) = c + ρ (cos(ωt + φ), sin(ωt + φ))`.
    Circle {
        /// Centre `c`.
        center: [f64; 2],
        /// Radius `ρ`.
        radius: f64,
        /// Angular rate `ω` (rad/s).
        omega: f64,
        /// Phase `φ` at `t = 0` (rad).
        phase: f64,
    },
}

impl Reference {
    /// The paper's set point `x* = (0.1, 0.1)`.
    pub const FIG4: Reference = Reference::SetPoint([0.1, 0.1]);

    /// `x*(t)`.
    pub fn position(&self, t: f64) -> [f64; 2] {
        let r = self.eval(t);
        [r[0], r[1]]
    }

    /// `ẋ*(t)`.
    pub fn velocity(&self, t: f64) -> [f64; 2] {
        let r = self.eval(t);
        [r[2], r[3]]
    }

    /// The reference vector `[x*, ẋ*, ẍ*]` at time `t`.
    pub fn eval(&self, t: f64) -> [f64; 6] {
        match *self {
            Reference::SetPoint(p) => [p[0], p[1], 0.0, 0.0, 0.0, 0.0],
            Reference::Circle {
                center,
                radius,
                omega,
                phase,
            } => {
                let (s, c) = (omega * t + phase).sin_cos();
                let (rw, rw2) = (radius * omega, radius * omega * omega);
                [
                    center[0] + radius * c,
                    center[1] + radius * s,
                    -rw * s,
                    rw * c,
                    -rw2 * c,
                    -rw2 * s,
                ]
            }
        }
    }

    /// `sup_t |ẋ*(t)|`.
    pub fn max_speed(&self) -> f64 {
        match *self {
            Reference::SetPoint(_) => 0.0,
            Reference::Circle { radius, omega, .. } => (radius * omega).abs(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_derivatives_match_finite_differences() {
        let r = Reference::Circle {
            center: [0.1, 0.1],
            radius: 0.05,
            omega: 0.2,
            phase: 0.3,
        };
        let h = 1e-5;
        for &t in &[0.0, 1.7, 12.0] {
            let (p, m, c) = (r.eval(t + h), r.eval(t - h), r.eval(t));
            for i in 0..4 {
                let fd = (p[i] - m[i]) / (2.0 * h);
                assert!((fd - c[i + 2]).abs() < 1e-9, "component {i} at t = {t}");
            }
        }
        assert_eq!(Reference::FIG4.eval(3.0), [0.1, 0.1, 0.0, 0.0, 0.0, 0.0]);
    }
}
