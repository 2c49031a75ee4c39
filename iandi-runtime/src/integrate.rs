//! Integrators (steppers) and the plain drivers [`solve`] and [`solve_dense`].
//!
//! The split follows diffsol / ode_solvers: a *system* ([`OdeSystem`]) says
//! what `ẋ = f(t, x)` is; a *method* ([`Rk4`], [`Dopri5`]: plain
//! configuration, `Copy`) makes a *stepper* ([`Stepper`]) that owns the stage
//! arrays (on the stack: `[S; 7]` for Dopri5) and advances one accepted step
//! at a time, never past a given stop time; *drivers* ([`solve`],
//! [`solve_dense`], [`crate::hybrid::simulate`]) loop over steps, report to an
//! observer and stop at events. Nothing is allocated per step.
//!
//! ```
//! use iandi_runtime::{solve, solve_dense, Dopri5, OdeSystem, Output, Rk4};
//!
//! /// ẋ = −x
//! struct Decay;
//! impl OdeSystem for Decay {
//!     type State = [f64; 1];
//!     fn rhs(&self, _t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
//!         dx[0] = -x[0];
//!     }
//! }
//!
//! // Adaptive Dormand–Prince 5(4); the observer sees every accepted step.
//! let mut steps = 0;
//! let sol = solve(&Decay, 0.0, [1.0], 2.0, &Dopri5::new(1e-9, 1e-12), |_t, _x| steps += 1)?;
//! assert!((sol.x[0] - (-2.0f64).exp()).abs() < 1e-8);
//! assert_eq!(sol.t, 2.0);
//! assert!(sol.stats.accepted > 0 && steps as u64 == sol.stats.accepted + 1);
//!
//! // Dense output at fixed times does not force small steps.
//! let mut samples = Vec::new();
//! let sol = solve_dense(&Decay, 0.0, [1.0], 2.0, &Dopri5::new(1e-9, 1e-12), Output::Every(0.01),
//!     |t, x| samples.push((t, x[0])))?;
//! assert_eq!(samples.len(), 201);
//! assert!(sol.stats.accepted < 100);
//!
//! // Fixed-step classical Runge–Kutta.
//! let sol = solve(&Decay, 0.0, [1.0], 2.0, &Rk4::new(0.01), |_, _| {})?;
//! assert!((sol.x[0] - (-2.0f64).exp()).abs() < 1e-9);
//! # Ok::<(), iandi_runtime::SimError>(())
//! ```

use crate::error::{first_non_finite, SimError, Stats};
use crate::system::{OdeSystem, State};
use crate::tableau::{combine, rk_stages, RK4};

pub use crate::rk54::{
    Dopri5, Dopri5Stepper, DormandPrince, Pair54, Rk54, Rk54Stepper, Tsit5, Tsit5Stepper, Tsitouras,
};

/// Default step budget of every method.
pub const DEFAULT_MAX_STEPS: u64 = 1_000_000;

/// A configured integration method: makes [`Stepper`]s for any state type.
pub trait Method {
    /// The stepper for states of type `S`.
    type Stepper<S: State>: Stepper<S>;
    /// A fresh stepper (not started).
    fn stepper<S: State>(&self) -> Self::Stepper<S>;
}

/// Advances a solution one accepted step at a time.
///
/// Protocol: [`start`](Stepper::start) at `(t, x)` (again after every
/// discontinuity: an event that changes the state or the system), then
/// [`step`](Stepper::step) until [`t`](Stepper::t) reaches the stop time.
/// Statistics accumulate over restarts.
pub trait Stepper<S: State> {
    /// (Re)starts at `(t, x)`; `t_end` is a hint for the initial step size.
    /// Validates the configuration, the state and `f(t, x)`, and runs the
    /// plant's [`check`](OdeSystem::check).
    fn start<Sys: OdeSystem<State = S>>(
        &mut self,
        sys: &Sys,
        t: f64,
        x: &S,
        t_end: f64,
    ) -> Result<(), SimError>;
    /// Takes one accepted step, never beyond `t_stop` (landing on it exactly
    /// when the step reaches it). Requires `t_stop > self.t()`.
    fn step<Sys: OdeSystem<State = S>>(&mut self, sys: &Sys, t_stop: f64) -> Result<(), SimError>;
    /// Current time.
    fn t(&self) -> f64;
    /// Current state.
    fn x(&self) -> &S;
    /// Start time of the last accepted step (equal to [`t`](Stepper::t) right after `start`).
    fn t_prev(&self) -> f64;
    /// Dense output: the solution at `t` in `[t_prev, t]` of the last step.
    /// (Outside, the interpolant is extrapolated.)
    fn interpolate(&self, t: f64, out: &mut S);
    /// Statistics so far.
    fn stats(&self) -> Stats;
}

/// The end of an integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution<S> {
    /// Final time (exactly the requested end time).
    pub t: f64,
    /// Final state.
    pub x: S,
    /// Step statistics.
    pub stats: Stats,
}

/// When [`solve_dense`] (and [`crate::hybrid::simulate_dense`]) report the solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Output<'a> {
    /// At `t0 + k·dt` for `k = 0, 1, …` while `≤ t1` (a last point within
    /// `1e-9·dt` of `t1` is reported exactly at `t1`).
    Every(f64),
    /// At the given times: sorted, inside `[t0, t1]`.
    Times(&'a [f64]),
}

/// An iterator-like cursor over output times.
#[derive(Debug, Clone)]
pub(crate) struct OutputCursor<'a> {
    out: Output<'a>,
    t0: f64,
    t1: f64,
    k: usize,
    n: usize,
}

impl<'a> OutputCursor<'a> {
    pub(crate) fn new(out: Output<'a>, t0: f64, t1: f64) -> Result<Self, SimError> {
        let n = match out {
            Output::Every(dt) => {
                if !(dt.is_finite() && dt > 0.0) {
                    return Err(SimError::InvalidStep { h: dt });
                }
                let m = ((t1 - t0) / dt + 1e-9).floor();
                if m > 1e9 {
                    return Err(SimError::InvalidInput {
                        message: format!("output spacing {dt} gives more than 1e9 samples"),
                    });
                }
                m as usize + 1
            }
            Output::Times(ts) => {
                let mut prev = t0;
                for &tt in ts {
                    if !(tt >= prev && tt <= t1) {
                        return Err(SimError::InvalidEvent { t: t0, event: tt });
                    }
                    prev = tt;
                }
                ts.len()
            }
        };
        Ok(Self {
            out,
            t0,
            t1,
            k: 0,
            n,
        })
    }

    #[inline]
    pub(crate) fn peek(&self) -> Option<f64> {
        if self.k >= self.n {
            return None;
        }
        Some(match self.out {
            Output::Every(dt) => {
                let tt = self.t0 + self.k as f64 * dt;
                if tt >= self.t1 || (self.t1 - tt) <= 1e-9 * dt {
                    self.t1
                } else {
                    tt
                }
            }
            Output::Times(ts) => ts[self.k],
        })
    }

    #[inline]
    pub(crate) fn advance(&mut self) {
        self.k += 1;
    }
}

#[inline]
pub(crate) fn validate_span(t0: f64, t1: f64) -> Result<(), SimError> {
    if t0.is_finite() && t1.is_finite() && t1 >= t0 {
        Ok(())
    } else {
        Err(SimError::InvalidSpan { t0, t1 })
    }
}

/// The first non-finite entry of `v` as an error at the state `x`: `v` is `x` itself
/// ([`SimError::NonFinite`]) or `f(t, x)` ([`SimError::NonFiniteRhs`], `in_rhs`).
#[inline]
fn check_finite<S: State>(t: f64, x: &S, v: &S, in_rhs: bool) -> Result<(), SimError> {
    let Some(index) = first_non_finite(v.as_slice()) else {
        return Ok(());
    };
    let state = x.as_slice().to_vec();
    Err(if in_rhs {
        SimError::NonFiniteRhs { t, index, state }
    } else {
        SimError::NonFinite { t, index, state }
    })
}

#[inline]
pub(crate) fn check_state<S: State>(t: f64, x: &S) -> Result<(), SimError> {
    check_finite(t, x, x, false)
}

#[inline]
pub(crate) fn check_rhs<S: State>(t: f64, x: &S, dx: &S) -> Result<(), SimError> {
    check_finite(t, x, dx, true)
}

#[inline]
pub(crate) fn check_plant<Sys: OdeSystem>(
    sys: &Sys,
    t: f64,
    x: &Sys::State,
) -> Result<(), SimError> {
    sys.check(t, x)
        .map_err(|message| SimError::Plant { t, message })
}

/// What every stepper's `start` checks and evaluates at `(t, x)`: the state is finite,
/// the plant's [`check`](OdeSystem::check) passes, and `f = f(t, x)` (one evaluation,
/// counted in `stats`) is finite.
#[inline]
pub(crate) fn start_point<Sys: OdeSystem>(
    sys: &Sys,
    t: f64,
    x: &Sys::State,
    f: &mut Sys::State,
    stats: &mut Stats,
) -> Result<(), SimError> {
    check_state(t, x)?;
    check_plant(sys, t, x)?;
    sys.rhs(t, x, f);
    stats.rhs_evals += 1;
    check_rhs(t, x, f)
}

/// `t_stop − t`, which a step requires to be positive.
#[inline]
pub(crate) fn remaining(t: f64, t_stop: f64) -> Result<f64, SimError> {
    let remaining = t_stop - t;
    if remaining.is_nan() || remaining <= 0.0 {
        return Err(SimError::InvalidSpan { t0: t, t1: t_stop });
    }
    Ok(remaining)
}

/// `Err(MaxSteps)` at `(t, x)` once `stats` has used up the step budget.
#[inline]
pub(crate) fn check_budget<S: State>(
    stats: &Stats,
    max_steps: u64,
    t: f64,
    x: &S,
) -> Result<(), SimError> {
    if stats.steps >= max_steps {
        return Err(SimError::MaxSteps {
            t,
            steps: stats.steps,
            state: x.as_slice().to_vec(),
        });
    }
    Ok(())
}

/// Remaining intervals this short are not integrated: the time jumps to the stop.
#[inline]
pub(crate) fn negligible(remaining: f64, t: f64) -> bool {
    remaining <= 4.0 * f64::EPSILON * t.abs()
}

/// The two ends of a stepper's last accepted step: where it is (`t`, `x`) and where the
/// step began (`t_old`, `x_old`), the interval of the dense output.
#[derive(Debug, Clone)]
pub(crate) struct Ends<S> {
    pub(crate) t: f64,
    pub(crate) x: S,
    pub(crate) t_old: f64,
    pub(crate) x_old: S,
}

impl<S: State> Ends<S> {
    pub(crate) fn zeros() -> Self {
        Self {
            t: 0.0,
            x: S::zeros(),
            t_old: 0.0,
            x_old: S::zeros(),
        }
    }

    /// (Re)started at `(t, x)`: an empty last step.
    #[inline]
    pub(crate) fn restart(&mut self, t: f64, x: &S) {
        *self = Self {
            t,
            x: *x,
            t_old: t,
            x_old: *x,
        };
    }

    /// A new step begins where the stepper is.
    #[inline]
    pub(crate) fn begin(&mut self) {
        self.t_old = self.t;
        self.x_old = self.x;
    }

    /// A step from where the stepper is to `(t, x)` was accepted.
    #[inline]
    pub(crate) fn advance(&mut self, t: f64, x: S) {
        self.begin();
        self.t = t;
        self.x = x;
    }
}

/// The [`Stepper`] accessors of a stepper with fields `ends: Ends<S>` and `stats: Stats`
/// (or, `ends_accessors!(ctl.stats)`, its statistics at another place).
macro_rules! ends_accessors {
    () => {
        ends_accessors!(stats);
    };
    ($($stats:ident).+) => {
        #[inline]
        fn t(&self) -> f64 {
            self.ends.t
        }
        #[inline]
        fn x(&self) -> &S {
            &self.ends.x
        }
        #[inline]
        fn t_prev(&self) -> f64 {
            self.ends.t_old
        }
        #[inline]
        fn stats(&self) -> Stats {
            self.$($stats).+
        }
    };
}
pub(crate) use ends_accessors;

// ---------------------------------------------------------------------------
// RK4
// ---------------------------------------------------------------------------

/// Fixed-step classical Runge–Kutta (order 4) with cubic Hermite dense output.
///
/// A step that would overshoot the stop time (end of span, next event) is
/// shortened to land on it. 4 right-hand-side evaluations per step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    /// Step size.
    pub h: f64,
    /// Step budget.
    pub max_steps: u64,
}

impl Rk4 {
    /// RK4 with step `h` (validated when the integration starts).
    pub fn new(h: f64) -> Self {
        Self {
            h,
            max_steps: DEFAULT_MAX_STEPS,
        }
    }
    /// With a different step budget.
    pub fn with_max_steps(mut self, max_steps: u64) -> Self {
        self.max_steps = max_steps;
        self
    }
}

/// The stepper of [`Rk4`].
#[derive(Debug, Clone)]
pub struct Rk4Stepper<S: State> {
    cfg: Rk4,
    ends: Ends<S>,
    /// `f(t, x)` at the end of the last step.
    f: S,
    /// `f(t_old, x_old)` at its start.
    f_old: S,
    k: [S; 4],
    stats: Stats,
}

impl Method for Rk4 {
    type Stepper<S: State> = Rk4Stepper<S>;
    fn stepper<S: State>(&self) -> Rk4Stepper<S> {
        Rk4Stepper {
            cfg: *self,
            ends: Ends::zeros(),
            f: S::zeros(),
            f_old: S::zeros(),
            k: [S::zeros(); 4],
            stats: Stats::default(),
        }
    }
}

impl<S: State> Stepper<S> for Rk4Stepper<S> {
    fn start<Sys: OdeSystem<State = S>>(
        &mut self,
        sys: &Sys,
        t: f64,
        x: &S,
        _t_end: f64,
    ) -> Result<(), SimError> {
        let h = self.cfg.h;
        if !(h.is_finite() && h > 0.0) {
            return Err(SimError::InvalidStep { h });
        }
        start_point(sys, t, x, &mut self.f, &mut self.stats)?;
        self.ends.restart(t, x);
        self.f_old = self.f;
        Ok(())
    }

    fn step<Sys: OdeSystem<State = S>>(&mut self, sys: &Sys, t_stop: f64) -> Result<(), SimError> {
        let t = self.ends.t;
        let remaining = remaining(t, t_stop)?;
        self.ends.begin();
        self.f_old = self.f;
        if negligible(remaining, t) {
            self.ends.t = t_stop;
            return Ok(());
        }
        check_budget(&self.stats, self.cfg.max_steps, t, &self.ends.x)?;
        let (h, t_new) = if remaining <= self.cfg.h * (1.0 + 1e-9) {
            (remaining, t_stop)
        } else {
            (self.cfg.h, t + self.cfg.h)
        };
        self.stats.steps += 1;
        self.k[0] = self.f;
        rk_stages(sys, &RK4, t, t_new, &self.ends.x, h, &mut self.k);
        let mut x_new = S::zeros();
        combine(&self.ends.x, h, &RK4.b, &self.k, &mut x_new);
        check_state(t_new, &x_new)?;
        sys.rhs(t_new, &x_new, &mut self.f);
        self.stats.rhs_evals += 4;
        check_rhs(t_new, &x_new, &self.f)?;
        self.stats.accepted += 1;
        self.ends.t = t_new;
        self.ends.x = x_new;
        check_plant(sys, t_new, &x_new)
    }

    ends_accessors!();

    fn interpolate(&self, t: f64, out: &mut S) {
        let e = &self.ends;
        let h = e.t - e.t_old;
        if h <= 0.0 {
            *out = e.x;
            return;
        }
        let th = (t - e.t_old) / h;
        let th2 = th * th;
        let th3 = th2 * th;
        let h00 = 2.0 * th3 - 3.0 * th2 + 1.0;
        let h10 = (th3 - 2.0 * th2 + th) * h;
        let h01 = -2.0 * th3 + 3.0 * th2;
        let h11 = (th3 - th2) * h;
        let (x0, f0, x1, f1) = (
            e.x_old.as_slice(),
            self.f_old.as_slice(),
            e.x.as_slice(),
            self.f.as_slice(),
        );
        for (i, o) in out.as_mut_slice().iter_mut().enumerate() {
            *o = h00 * x0[i] + h10 * f0[i] + h01 * x1[i] + h11 * f1[i];
        }
    }
}

// ---------------------------------------------------------------------------
// Drivers
// ---------------------------------------------------------------------------

/// A stepper of `method` started at `(t0, x0)` towards `t1`.
fn started<Sys: OdeSystem, M: Method>(
    sys: &Sys,
    t0: f64,
    x0: &Sys::State,
    t1: f64,
    method: &M,
) -> Result<M::Stepper<Sys::State>, SimError> {
    let mut st = method.stepper::<Sys::State>();
    st.start(sys, t0, x0, t1)?;
    Ok(st)
}

/// Integrates `sys` from `(t0, x0)` to `t1` with `method`, calling
/// `observer(t, &x)` at `t0` and after every accepted step (the last call is
/// at exactly `t1`).
pub fn solve<Sys, M>(
    sys: &Sys,
    t0: f64,
    x0: Sys::State,
    t1: f64,
    method: &M,
    mut observer: impl FnMut(f64, &Sys::State),
) -> Result<Solution<Sys::State>, SimError>
where
    Sys: OdeSystem,
    M: Method,
{
    validate_span(t0, t1)?;
    let mut st = started(sys, t0, &x0, t1, method)?;
    observer(t0, &x0);
    while st.t() < t1 {
        st.step(sys, t1)?;
        observer(st.t(), st.x());
    }
    Ok(Solution {
        t: t1,
        x: *st.x(),
        stats: st.stats(),
    })
}

/// Integrates like [`solve`] but reports the solution at the times of
/// `output` only, interpolated with the stepper's dense output (the step size
/// is not limited by the output spacing).
pub fn solve_dense<Sys, M>(
    sys: &Sys,
    t0: f64,
    x0: Sys::State,
    t1: f64,
    method: &M,
    output: Output<'_>,
    mut observer: impl FnMut(f64, &Sys::State),
) -> Result<Solution<Sys::State>, SimError>
where
    Sys: OdeSystem,
    M: Method,
{
    validate_span(t0, t1)?;
    let mut cur = OutputCursor::new(output, t0, t1)?;
    let mut st = started(sys, t0, &x0, t1, method)?;
    while let Some(tg) = cur.peek() {
        if tg > t0 {
            break;
        }
        observer(tg, &x0);
        cur.advance();
    }
    let mut buf = Sys::State::zeros();
    while st.t() < t1 {
        st.step(sys, t1)?;
        let t = st.t();
        while let Some(tg) = cur.peek() {
            if tg > t {
                break;
            }
            if tg == t {
                observer(tg, st.x());
            } else {
                st.interpolate(tg, &mut buf);
                observer(tg, &buf);
            }
            cur.advance();
        }
    }
    Ok(Solution {
        t: t1,
        x: *st.x(),
        stats: st.stats(),
    })
}
