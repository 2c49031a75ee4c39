//! Many runs side by side: [`Lanes`], `W` values of `f64` (one per run) that
//! every operation treats lane by lane, and [`LaneSystem`], a right-hand side
//! over lanes.
//!
//! [`sweep_solve`](crate::sweep_solve) steps `W` runs of a sweep at once: each
//! stage of the 5(4) pairs computes the `W` stage points, the `W` right-hand
//! sides and the `W` error norms with one instruction per operation where the
//! target has vector registers (two `f64` per SSE2 register, four per AVX2
//! register), while each run keeps its own time, step size and step-size
//! controller.
//!
//! Every operation of [`Lanes`] is the `f64` operation of the same name on each
//! lane, so lane `l` of a computation is bit for bit the `f64` computation on
//! the lane-`l` inputs. That is what lets a sweep over lanes give exactly the
//! results of its runs one at a time. The transcendental functions (`sin`,
//! `exp`, ...) call the `f64` ones lane by lane.
//!
//! `design!` implements [`LaneSystem`] for every closed loop it generates
//! (`<Name>Loop`); a hand-written [`OdeSystem`] can implement it too:
//!
//! ```
//! use iandi_runtime::{Lanes, LaneSystem, OdeSystem};
//!
//! /// ẋ = −a x, with the rate `a` drawn per run.
//! struct Decay(f64);
//! impl OdeSystem for Decay {
//!     type State = [f64; 1];
//!     fn rhs(&self, _t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
//!         dx[0] = -self.0 * x[0];
//!     }
//! }
//! impl LaneSystem<1> for Decay {
//!     type Params<const W: usize> = Lanes<W>;
//!     fn lane_params<const W: usize>(runs: [&Self; W]) -> Lanes<W> {
//!         Lanes::from_fn(|l| runs[l].0)
//!     }
//!     fn rhs_lanes<const W: usize>(
//!         a: &Lanes<W>,
//!         _runs: [&Self; W],
//!         _t: Lanes<W>,
//!         x: &[Lanes<W>; 1],
//!     ) -> [Lanes<W>; 1] {
//!         [-*a * x[0]]
//!     }
//! }
//! let runs = [&Decay(1.0), &Decay(2.0)];
//! let dx = Decay::rhs_lanes(&Decay::lane_params(runs), runs, Lanes::splat(0.0), &[Lanes([3.0, 3.0])]);
//! assert_eq!(dx, [Lanes([-3.0, -6.0])]);
//! ```

use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::system::OdeSystem;
use iandi_expr::semantics::{self as rules, Machine};
use iandi_expr::Cmp;

/// `W` values of `f64`, one per run; every operation works lane by lane and is
/// the `f64` operation of the same name on each lane (bit for bit).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct Lanes<const W: usize>(pub [f64; W]);

impl<const W: usize> Default for Lanes<W> {
    #[inline(always)]
    fn default() -> Self {
        Lanes([0.0; W])
    }
}

impl<const W: usize> From<f64> for Lanes<W> {
    #[inline(always)]
    fn from(v: f64) -> Self {
        Lanes([v; W])
    }
}

/// A lane-by-lane method: `f64`'s method of the same name on each lane.
macro_rules! lane_methods {
    ($($(#[$doc:meta])* $name:ident),* $(,)?) => {$(
        $(#[$doc])*
        #[inline(always)]
        #[must_use]
        pub fn $name(self) -> Self {
            self.map(f64::$name)
        }
    )*};
}

/// A lane-by-lane method of two values: `f64`'s method of the same name on each
/// pair of lanes.
macro_rules! lane_binary_methods {
    ($($(#[$doc:meta])* $name:ident),* $(,)?) => {$(
        $(#[$doc])*
        #[inline(always)]
        #[must_use]
        pub fn $name(self, other: Self) -> Self {
            self.zip(other, f64::$name)
        }
    )*};
}

impl<const W: usize> Lanes<W> {
    /// Every lane `v`.
    #[inline(always)]
    #[must_use]
    pub fn splat(v: f64) -> Self {
        Lanes([v; W])
    }

    /// Lane `l` is `f(l)`.
    #[inline(always)]
    #[must_use]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Lanes(core::array::from_fn(f))
    }

    /// `f` on each lane.
    #[inline(always)]
    #[must_use]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut out = self.0;
        for v in &mut out {
            *v = f(*v);
        }
        Lanes(out)
    }

    /// `f` on each pair of lanes.
    #[inline(always)]
    #[must_use]
    pub fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut out = self.0;
        for (v, o) in out.iter_mut().zip(other.0) {
            *v = f(*v, o);
        }
        Lanes(out)
    }

    lane_methods! {
        /// `|x|`.
        abs,
        /// `√x`.
        sqrt,
        /// `eˣ`.
        exp,
        /// `ln x`.
        ln,
        /// `sin x`.
        sin,
        /// `cos x`.
        cos,
        /// `tan x`.
        tan,
        /// `atan x`.
        atan,
        /// `asin x`.
        asin,
        /// `acos x`.
        acos,
        /// `tanh x`.
        tanh,
    }

    /// `xⁿ`: what [`f64::powi`] computes for a constant `n` (the compiler's
    /// expansion, repeated squaring from the lowest bit: `x³ = x · x²`,
    /// `x⁴ = x² · x²`; `1 / x^|n|` for `n < 0`; `1` for `n = 0`), on whole vectors.
    #[inline(always)]
    #[must_use]
    pub fn powi(self, n: i32) -> Self {
        rules::powi(&mut LaneMachine::<W>, self, n)
    }

    lane_binary_methods! {
        /// `xʸ` ([`f64::powf`] on each lane).
        powf,
        /// `atan2(self, other)` ([`f64::atan2`] on each lane).
        atan2,
    }

    /// `min` on each lane: the rule of [`crate::semantics::min`] (a NaN lane
    /// takes the other value, `-0 < +0`).
    #[inline(always)]
    #[must_use]
    pub fn min(self, other: Self) -> Self {
        rules::min(&mut LaneMachine::<W>, self, other)
    }

    /// `max` on each lane: the rule of [`crate::semantics::max`].
    #[inline(always)]
    #[must_use]
    pub fn max(self, other: Self) -> Self {
        rules::max(&mut LaneMachine::<W>, self, other)
    }

    /// The sign `−1, 0, 1` of each lane, `+0` at `±0`, a NaN lane stays NaN:
    /// the rule of [`crate::semantics::sign`].
    #[inline(always)]
    #[must_use]
    pub fn sign(self) -> Self {
        rules::sign(&mut LaneMachine::<W>, self)
    }

    /// Each lane clamped to `[lo, hi]`; a NaN lane stays NaN: the rule of
    /// [`crate::semantics::sat`] (no panic for `lo > hi`).
    #[inline(always)]
    #[must_use]
    pub fn sat(self, lo: Self, hi: Self) -> Self {
        rules::sat(&mut LaneMachine::<W>, self, lo, hi)
    }

    /// Lane by lane, `then` where `self < y`, else `other`.
    #[inline(always)]
    #[must_use]
    pub fn ite_lt(self, y: Self, then: Self, other: Self) -> Self {
        rules::ite(&mut LaneMachine::<W>, Cmp::Lt, self, y, then, other)
    }

    /// Lane by lane, `then` where `self ≤ y`, else `other`.
    #[inline(always)]
    #[must_use]
    pub fn ite_le(self, y: Self, then: Self, other: Self) -> Self {
        rules::ite(&mut LaneMachine::<W>, Cmp::Le, self, y, then, other)
    }

    /// Lane by lane, `then` where `self > y`, else `other`.
    #[inline(always)]
    #[must_use]
    pub fn ite_gt(self, y: Self, then: Self, other: Self) -> Self {
        rules::ite(&mut LaneMachine::<W>, Cmp::Gt, self, y, then, other)
    }

    /// Lane by lane, `then` where `self ≥ y`, else `other`.
    #[inline(always)]
    #[must_use]
    pub fn ite_ge(self, y: Self, then: Self, other: Self) -> Self {
        rules::ite(&mut LaneMachine::<W>, Cmp::Ge, self, y, then, other)
    }
}

/// The rules' primitives on lanes: masks are `[bool; W]`, every primitive is
/// the `f64` one on each lane (so lane `l` follows the rule bit for bit).
struct LaneMachine<const W: usize>;

impl<const W: usize> Machine for LaneMachine<W> {
    type V = Lanes<W>;
    type M = [bool; W];
    #[inline(always)]
    fn lit(&mut self, v: f64) -> Lanes<W> {
        Lanes([v; W])
    }
    #[inline(always)]
    fn mul(&mut self, a: Lanes<W>, b: Lanes<W>) -> Lanes<W> {
        a * b
    }
    #[inline(always)]
    fn div(&mut self, a: Lanes<W>, b: Lanes<W>) -> Lanes<W> {
        a / b
    }
    #[inline(always)]
    fn cmp(&mut self, c: Cmp, a: Lanes<W>, b: Lanes<W>) -> [bool; W] {
        core::array::from_fn(|l| {
            let (x, y) = (a.0[l], b.0[l]);
            match c {
                Cmp::Lt => x < y,
                Cmp::Le => x <= y,
                Cmp::Gt => x > y,
                Cmp::Ge => x >= y,
            }
        })
    }
    #[inline(always)]
    fn eq(&mut self, a: Lanes<W>, b: Lanes<W>) -> [bool; W] {
        core::array::from_fn(|l| a.0[l] == b.0[l])
    }
    #[inline(always)]
    fn is_nan(&mut self, a: Lanes<W>) -> [bool; W] {
        core::array::from_fn(|l| a.0[l].is_nan())
    }
    #[inline(always)]
    fn sign_bit(&mut self, a: Lanes<W>) -> [bool; W] {
        core::array::from_fn(|l| a.0[l].is_sign_negative())
    }
    #[inline(always)]
    fn and(&mut self, a: [bool; W], b: [bool; W]) -> [bool; W] {
        core::array::from_fn(|l| a[l] & b[l])
    }
    #[inline(always)]
    fn select(&mut self, m: [bool; W], a: Lanes<W>, b: Lanes<W>) -> Lanes<W> {
        Lanes::from_fn(|l| if m[l] { a.0[l] } else { b.0[l] })
    }
}

/// `a · b + c` lane by lane, through [`crate::fma()`]: fused (one rounding) where the
/// target has the instruction, exactly as the `f64` laws are.
#[inline(always)]
#[must_use]
pub fn fma<const W: usize>(a: Lanes<W>, b: Lanes<W>, c: Lanes<W>) -> Lanes<W> {
    let mut out = c.0;
    for ((o, x), y) in out.iter_mut().zip(a.0).zip(b.0) {
        *o = crate::fma(x, y, *o);
    }
    Lanes(out)
}

macro_rules! lane_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const W: usize> $trait for Lanes<W> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                self.zip(o, |a, b| a $op b)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const W: usize> Neg for Lanes<W> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|v| -v)
    }
}

/// A system whose right-hand side can be evaluated for `W` runs at once, one
/// lane a run: what [`sweep_solve`](crate::sweep_solve) steps.
///
/// The contract: lane `l` of [`rhs_lanes`](LaneSystem::rhs_lanes) is bit for bit
/// what `runs[l].rhs(t.0[l], x_l, ..)` writes, where `x_l` holds lane `l` of each
/// entry of `x`. [`Lanes`] makes that easy: write the scalar right-hand side with
/// `Lanes` in place of `f64`.
pub trait LaneSystem<const N: usize>: OdeSystem<State = [f64; N]> {
    /// What the right-hand side reads of `W` runs, one lane a run (their
    /// parameters), gathered once when a run enters a lane.
    type Params<const W: usize>;

    /// The parameters of `runs`, lane `l` from `runs[l]`.
    fn lane_params<const W: usize>(runs: [&Self; W]) -> Self::Params<W>;

    /// `ẋ = f(t, x)` of the `W` runs at once: lane `l` is run `runs[l]` at time
    /// `t.0[l]` (its parameters are lane `l` of `params`).
    fn rhs_lanes<const W: usize>(
        params: &Self::Params<W>,
        runs: [&Self; W],
        t: Lanes<W>,
        x: &[Lanes<W>; N],
    ) -> [Lanes<W>; N];
}

/// Lane `l` of `x`.
#[inline(always)]
pub(crate) fn lane<const W: usize, const N: usize>(x: &[Lanes<W>; N], l: usize) -> [f64; N] {
    core::array::from_fn(|i| x[i].0[l])
}
