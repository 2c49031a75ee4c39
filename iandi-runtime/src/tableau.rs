//! Butcher tableaus as data.
//!
//! An explicit Runge–Kutta method with `S` stages is the data
//! `(c, A, b, e)`; [`rk_stages`] evaluates the stages of any of them, so the
//! steppers in [`crate::integrate`] differ only in step-size control and dense
//! output.

use crate::system::{OdeSystem, State};

/// An explicit Runge–Kutta method with `S` stages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ButcherTableau<const S: usize> {
    /// Name, for reports.
    pub name: &'static str,
    /// Nodes `c_i`.
    pub c: [f64; S],
    /// Strictly lower-triangular coefficients `a_ij`.
    pub a: [[f64; S]; S],
    /// Weights `b_i` of the propagated solution.
    pub b: [f64; S],
    /// Error weights `b_i - b̂_i` of the embedded method (all zero if none).
    pub e: [f64; S],
    /// Order of the propagated solution.
    pub order: u32,
    /// Order of the embedded solution (0 if none).
    pub embedded_order: u32,
    /// First same as last: the last stage is `f(t + h, x_new)`.
    pub fsal: bool,
}

/// The classical fourth-order Runge–Kutta method.
pub const RK4: ButcherTableau<4> = ButcherTableau {
    name: "RK4",
    c: [0.0, 0.5, 0.5, 1.0],
    a: [
        [0.0, 0.0, 0.0, 0.0],
        [0.5, 0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ],
    b: [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    e: [0.0; 4],
    order: 4,
    embedded_order: 0,
    fsal: false,
};

/// Dormand–Prince 5(4) (Hairer, Nørsett & Wanner, *Solving ODE I*, table 5.2).
pub const DOPRI5: ButcherTableau<7> = ButcherTableau {
    name: "Dopri5",
    c: [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0],
    a: [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
            0.0,
        ],
    ],
    b: [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ],
    e: [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ],
    order: 5,
    embedded_order: 4,
    fsal: true,
};

/// Coefficients `d_i` of Hairer's fourth-order continuous extension of Dopri5.
const DOPRI5_D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// Weights `b_i(θ)` of the fourth-order dense output of Dopri5:
/// `x(t + θh) = x + h Σ b_i(θ) k_i`, with `b_i(1) = b_i`.
///
/// This is Hairer's `CONTD5` written as weights:
/// `b_i(θ) = θ b_i + θ(1−θ)(δ_i1 − b_i) + θ²(1−θ)(2b_i − δ_i1 − δ_i7) + θ²(1−θ)² d_i`.
#[inline]
pub fn dopri5_dense_weights(theta: f64) -> [f64; 7] {
    let th1 = 1.0 - theta;
    let p1 = theta * th1;
    let p2 = theta * p1;
    let p3 = p2 * th1;
    let mut w = [0.0; 7];
    for (i, wi) in w.iter_mut().enumerate() {
        let b = DOPRI5.b[i];
        let d1 = if i == 0 { 1.0 } else { 0.0 };
        let d7 = if i == 6 { 1.0 } else { 0.0 };
        *wi = theta * b + p1 * (d1 - b) + p2 * (2.0 * b - d1 - d7) + p3 * DOPRI5_D[i];
    }
    w
}

/// Evaluates stages `2..S` of an explicit Runge–Kutta step of size `h` from
/// `(t, x)`; `k[0]` must already hold `f(t, x)`. Stages with `c_i = 1` are
/// evaluated at `t_new` (which the caller sets to exactly the stop time when a
/// step is shortened to land on it).
///
/// Returns the point of the last stage (for FSAL methods, the new solution).
#[inline(always)]
pub fn rk_stages<Sys: OdeSystem, const S: usize>(
    sys: &Sys,
    tab: &ButcherTableau<S>,
    t: f64,
    t_new: f64,
    x: &Sys::State,
    h: f64,
    k: &mut [Sys::State; S],
) -> Sys::State {
    let mut xi = *x;
    for i in 1..S {
        xi = *x;
        {
            let xs = xi.as_mut_slice();
            for (j, kj) in k.iter().enumerate().take(i) {
                let a = tab.a[i][j];
                if a != 0.0 {
                    let ha = h * a;
                    for (xv, kv) in xs.iter_mut().zip(kj.as_slice()) {
                        *xv += ha * kv;
                    }
                }
            }
        }
        let ti = if tab.c[i] == 1.0 {
            t_new
        } else {
            t + tab.c[i] * h
        };
        let (_, rest) = k.split_at_mut(i);
        sys.rhs(ti, &xi, &mut rest[0]);
    }
    xi
}

/// `x + h Σ w_i k_i` into `out`.
#[inline(always)]
pub fn combine<St: State, const S: usize>(x: &St, h: f64, w: &[f64; S], k: &[St; S], out: &mut St) {
    *out = *x;
    let os = out.as_mut_slice();
    for (wi, ki) in w.iter().zip(k.iter()) {
        if *wi != 0.0 {
            let hw = h * wi;
            for (o, kv) in os.iter_mut().zip(ki.as_slice()) {
                *o += hw * kv;
            }
        }
    }
}
