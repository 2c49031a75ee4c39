//! Butcher tableaus as data.
//!
//! An explicit Runge–Kutta method with `S` stages is the data
//! `(c, A, b, e)`; [`rk_stages`] evaluates the stages of any of them, so the
//! steppers in [`crate::integrate`] differ only in step-size control and dense
//! output.

use crate::lanes::{LaneSystem, Lanes};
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
        DOPRI5_B,
    ],
    b: DOPRI5_B,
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

/// The weights of Dormand–Prince 5(4), also the last row of `a` (FSAL).
const DOPRI5_B: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];

/// Tsitouras 5(4) (Ch. Tsitouras, *Runge–Kutta pairs of order 5(4) satisfying
/// only the first column simplifying assumption*, Comput. Math. Appl. 62, 2011;
/// the coefficients as tabulated there, to 16 digits). FSAL: the last row of
/// `a` is `b`.
#[allow(clippy::excessive_precision)] // the published digits, kept as given
pub const TSIT5: ButcherTableau<7> = ButcherTableau {
    name: "Tsit5",
    c: [0.0, 0.161, 0.327, 0.9, 0.980_025_540_904_509_7, 1.0, 1.0],
    a: [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.161, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [
            -0.008_480_655_492_356_989,
            0.335_480_655_492_357,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            2.897_153_057_105_493,
            -6.359_448_489_975_075,
            4.362_295_432_869_581_5,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            5.325_864_828_439_257,
            -11.748_883_564_062_828,
            7.495_539_342_889_836_5,
            -0.092_495_066_361_755_25,
            0.0,
            0.0,
            0.0,
        ],
        [
            5.861_455_442_946_42,
            -12.920_969_317_847_11,
            8.159_367_898_576_159,
            -0.071_584_973_281_401,
            -0.028_269_050_394_068_383,
            0.0,
            0.0,
        ],
        TSIT5_B,
    ],
    b: TSIT5_B,
    e: [
        -0.001_780_011_052_225_777_14,
        -0.000_816_434_459_656_746_9,
        0.007_880_878_010_261_995,
        -0.144_711_007_173_262_9,
        0.582_357_165_452_555_2,
        -0.458_082_105_929_186_97,
        1.0 / 66.0,
    ],
    order: 5,
    embedded_order: 4,
    fsal: true,
};

/// The weights of Tsitouras 5(4), also the last row of `a` (FSAL).
const TSIT5_B: [f64; 7] = [
    0.096_460_766_818_065_23,
    0.01,
    0.479_889_650_414_499_6,
    1.379_008_574_103_742,
    -3.290_069_515_436_081,
    2.324_710_524_099_774,
    0.0,
];

/// Weights `b_i(θ)` of the fourth-order dense output of Tsit5 (Tsitouras 2011,
/// the interpolant in factored form), with `b_i(1) = b_i`.
#[allow(clippy::excessive_precision)] // the published digits, kept as given
#[inline]
pub fn tsit5_dense_weights(theta: f64) -> [f64; 7] {
    let t = theta;
    let t2 = t * t;
    [
        -1.053_088_497_729_021_6
            * t
            * (t - 1.329_989_018_975_141_2)
            * (t2 - 1.436_402_854_171_635_1 * t + 0.713_981_691_707_420_9),
        0.1017 * t2 * (t2 - 2.196_656_833_824_975_4 * t + 1.294_985_250_737_463_1),
        2.490_627_285_651_252_8 * t2 * (t2 - 2.385_356_454_720_616_6 * t + 1.578_034_682_080_924_9),
        -16.548_102_889_244_903
            * (t - 1.217_129_272_955_332_4)
            * (t - 0.616_204_060_378_000_9)
            * t2,
        47.379_521_962_819_28 * (t - 1.203_071_208_372_362_6) * (t - 0.658_047_292_653_547_4) * t2,
        -34.870_657_861_496_61 * (t - 1.2) * (t - 2.0 / 3.0) * t2,
        2.5 * (t - 1.0) * (t - 0.6) * t2,
    ]
}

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
                        *xv = crate::fma(ha, *kv, *xv);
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
                *o = crate::fma(hw, *kv, *o);
            }
        }
    }
}

/// [`rk_stages`] of a seven-stage method with the six stages written out (not a loop),
/// so that every coefficient is a constant after inlining even where the compiler
/// does not unroll a loop around six inlined right-hand sides; the same arithmetic.
#[inline(always)]
pub(crate) fn rk_stages7<Sys: OdeSystem>(
    sys: &Sys,
    tab: &ButcherTableau<7>,
    t: f64,
    t_new: f64,
    x: &Sys::State,
    h: f64,
    k: &mut [Sys::State; 7],
) -> Sys::State {
    let mut xi: Sys::State;
    macro_rules! stages {
        ($($i:literal)*) => {$(
            xi = stage_point::<Sys::State, 7>(tab, $i, x, h, k);
            let ti = if tab.c[$i] == 1.0 { t_new } else { t + tab.c[$i] * h };
            sys.rhs(ti, &xi, &mut k[$i]);
        )*};
    }
    stages!(1 2 3 4 5 6);
    xi
}

/// [`rk_stages`] of `W` independent steps of a seven-stage method at once, one lane a
/// run ([`LaneSystem`]): each run has its own `t`, `x`, `h` and stages `k` (entry `i`
/// of stage `j` is `k[j][i]`, `k[0]` given). Lane `l` computes exactly what
/// [`rk_stages`] computes for run `l` alone. The six stages are written out (not a
/// loop) so that every coefficient is a constant after inlining.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rk_stages_lanes<const W: usize, const N: usize, Sys: LaneSystem<N>>(
    params: &Sys::Params<W>,
    runs: [&Sys; W],
    tab: &ButcherTableau<7>,
    t: Lanes<W>,
    t_new: Lanes<W>,
    x: &[Lanes<W>; N],
    h: Lanes<W>,
    k: &mut [[Lanes<W>; N]; 7],
) -> [Lanes<W>; N] {
    let mut xi: [Lanes<W>; N];
    macro_rules! stages {
        ($($i:literal)*) => {$(
            xi = *x;
            for (j, kj) in k.iter().enumerate().take($i) {
                let a = tab.a[$i][j];
                if a != 0.0 {
                    let ha = h * Lanes::splat(a);
                    for (xv, kv) in xi.iter_mut().zip(kj) {
                        *xv = crate::lanes::fma(ha, *kv, *xv);
                    }
                }
            }
            let ti = if tab.c[$i] == 1.0 { t_new } else { t + Lanes::splat(tab.c[$i]) * h };
            k[$i] = Sys::rhs_lanes(params, runs, ti, &xi);
        )*};
    }
    stages!(1 2 3 4 5 6);
    xi
}

/// `x + h Σ_{j<i} a_ij k_j`, the point of stage `i`.
#[inline(always)]
fn stage_point<St: State, const S: usize>(
    tab: &ButcherTableau<S>,
    i: usize,
    x: &St,
    h: f64,
    k: &[St; S],
) -> St {
    let mut xi = *x;
    let xs = xi.as_mut_slice();
    for (j, kj) in k.iter().enumerate().take(i) {
        let a = tab.a[i][j];
        if a != 0.0 {
            let ha = h * a;
            for (xv, kv) in xs.iter_mut().zip(kj.as_slice()) {
                *xv = crate::fma(ha, *kv, *xv);
            }
        }
    }
    xi
}
