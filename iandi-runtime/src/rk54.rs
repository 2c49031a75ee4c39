//! Adaptive explicit Runge–Kutta pairs of orders 5(4) with seven FSAL stages:
//! [`Dopri5`] (Dormand–Prince) and [`Tsit5`] (Tsitouras).
//!
//! Both share everything but their coefficients (a [`Pair54`]): Hairer's PI
//! step-size control, the automatic initial step, the error norm, the
//! non-finite handling and the free fourth-order dense output, so a method is
//! one zero-sized type, not a second stepper.

use core::marker::PhantomData;

use crate::adaptive;
use crate::error::{SimError, Stats};
use crate::integrate::{
    check_budget, check_plant, ends_accessors, negligible, remaining, start_point, validate_span,
    Ends, Method, Solution, Stepper,
};
use crate::lanes::{self, LaneSystem, Lanes};
use crate::system::{OdeSystem, State};
use crate::tableau::{
    combine, dopri5_dense_weights, rk_stages7, rk_stages_lanes, tsit5_dense_weights,
    ButcherTableau, DOPRI5, TSIT5,
};
use crate::DEFAULT_MAX_STEPS;

mod steady;

/// `ln(1e-4)`: the floor of Hairer's `FACOLD`.
const LN_FACOLD_MIN: f64 = -9.210_340_371_976_182;

/// `Σ v_i` in four interleaved partial sums, `(s0 + s1) + (s2 + s3)`: a dependency
/// chain of about `len/4 + 2` additions instead of `len` (and one vector add per chunk).
/// On [`Lanes`], the same sums lane by lane.
#[inline(always)]
fn sum4<T: Copy + core::ops::Add<Output = T>>(v: &[T], zero: T) -> T {
    let mut acc = [zero; 4];
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for (a, x) in acc.iter_mut().zip(c) {
            *a = *a + *x;
        }
    }
    for (a, x) in acc.iter_mut().zip(rest) {
        *a = *a + *x;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// The coefficients of a seven-stage FSAL pair of orders 5(4) with a
/// fourth-order continuous extension that needs no extra stages.
pub trait Pair54: Copy + Clone + core::fmt::Debug + PartialEq + Default + 'static {
    /// Name, for reports and error messages (the tableau's).
    const NAME: &'static str = Self::TABLEAU.name;
    /// The tableau: `b` propagates (order 5), `e = b − b̂` estimates the error,
    /// the last row of `a` equals `b` and `c_7 = 1` (FSAL).
    const TABLEAU: ButcherTableau<7>;
    /// Weights `b_i(θ)` of the dense output, `x(t + θh) = x + h Σ b_i(θ) k_i`.
    fn dense_weights(theta: f64) -> [f64; 7];
}

/// A zero-sized [`Pair54`] named `$ty` with tableau `$tableau` and dense output `$dense`.
macro_rules! pair54 {
    ($(#[$doc:meta])* $ty:ident = $tableau:path, $dense:path) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
        pub struct $ty;

        impl Pair54 for $ty {
            const TABLEAU: ButcherTableau<7> = $tableau;
            #[inline(always)]
            fn dense_weights(theta: f64) -> [f64; 7] {
                $dense(theta)
            }
        }
    };
}

pair54! {
    /// Dormand–Prince 5(4) coefficients with Shampine's dense output (Hairer's `DOPRI5`).
    DormandPrince = DOPRI5, dopri5_dense_weights
}

pair54! {
    /// Tsitouras 5(4) coefficients (Ch. Tsitouras, *Runge–Kutta pairs of order
    /// 5(4) satisfying only the first column simplifying assumption*, Comput. Math.
    /// Appl. 62, 2011) with their dense output.
    Tsitouras = TSIT5, tsit5_dense_weights
}

/// An adaptive 5(4) FSAL pair `P`: Hairer's PI step-size control, automatic
/// initial step, fourth-order dense output. Use it as [`Dopri5`] or [`Tsit5`].
///
/// Error norm: RMS of `err_i / (atol + rtol·max(|x_i|, |x_new,i|))`; a step is
/// accepted when it is `≤ 1`. About 6 right-hand-side evaluations per step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk54<P: Pair54> {
    /// Relative tolerance (`> 0`).
    pub rtol: f64,
    /// Absolute tolerance (`≥ 0`).
    pub atol: f64,
    /// Initial step; `None`: chosen automatically (Hairer's `HINIT`).
    pub h0: Option<f64>,
    /// Largest step (`f64::INFINITY`: unbounded).
    pub hmax: f64,
    /// Step budget (attempted steps).
    pub max_steps: u64,
    /// Safety factor of the step-size controller.
    pub safety: f64,
    /// PI stabilisation exponent β (Hairer: 0.04; 0 gives the plain I controller).
    pub beta: f64,
    /// Smallest factor by which a step may shrink.
    pub fac_min: f64,
    /// Largest factor by which a step may grow.
    pub fac_max: f64,
    pair: PhantomData<P>,
}

/// Adaptive Dormand–Prince 5(4) (Hairer's `DOPRI5`): the default method.
pub type Dopri5 = Rk54<DormandPrince>;
/// Adaptive Tsitouras 5(4) (`Tsit5`): the same controller and cost per step
/// as [`Dopri5`], other coefficients (on the 10 s wing-rock run of
/// `BENCHMARKS.md` it needs 3236 rhs evaluations where Dopri5 needs 3656).
pub type Tsit5 = Rk54<Tsitouras>;
/// The stepper of [`Dopri5`].
pub type Dopri5Stepper<S> = Rk54Stepper<S, DormandPrince>;
/// The stepper of [`Tsit5`].
pub type Tsit5Stepper<S> = Rk54Stepper<S, Tsitouras>;

impl<P: Pair54> Rk54<P> {
    /// The method with the given tolerances and Hairer's defaults otherwise.
    pub fn new(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            h0: None,
            hmax: f64::INFINITY,
            max_steps: DEFAULT_MAX_STEPS,
            safety: 0.9,
            beta: 0.04,
            fac_min: 0.2,
            fac_max: 10.0,
            pair: PhantomData,
        }
    }
    /// With a given initial step.
    pub fn with_h0(mut self, h0: f64) -> Self {
        self.h0 = Some(h0);
        self
    }
    /// With a largest step.
    pub fn with_hmax(mut self, hmax: f64) -> Self {
        self.hmax = hmax;
        self
    }
    /// With a different step budget.
    pub fn with_max_steps(mut self, max_steps: u64) -> Self {
        self.max_steps = max_steps;
        self
    }

    fn validate(&self) -> Result<(), SimError> {
        adaptive::validate(
            P::NAME,
            self.rtol,
            self.atol,
            self.h0,
            self.hmax,
            self.safety,
            self.beta,
            self.fac_min,
            self.fac_max,
        )
    }
}

/// The stepper of [`Rk54`] (see [`Dopri5Stepper`], [`Tsit5Stepper`]).
#[derive(Debug, Clone)]
pub struct Rk54Stepper<S: State, P: Pair54> {
    cfg: Rk54<P>,
    ends: Ends<S>,
    h_used: f64,
    /// The step-size controller: the proposed next step (0: not yet chosen), Hairer's
    /// `FACOLD` as a logarithm, the last rejection, the statistics.
    ctl: Controller,
    k: [S; 7],
    /// `k[6]` holds `f(t, x)` and must move to `k[0]` before the next step.
    fsal_pending: bool,
    /// The last trial was rejected for non-finite values (time and point of the trial end).
    non_finite: Option<(f64, S)>,
}

impl<P: Pair54> Method for Rk54<P> {
    type Stepper<S: State> = Rk54Stepper<S, P>;
    fn stepper<S: State>(&self) -> Rk54Stepper<S, P> {
        Rk54Stepper {
            cfg: *self,
            ends: Ends::zeros(),
            h_used: 0.0,
            ctl: Controller {
                h: 0.0,
                ln_facold: LN_FACOLD_MIN,
                last_rejected: false,
                stats: Stats::default(),
            },
            k: [S::zeros(); 7],
            fsal_pending: false,
            non_finite: None,
        }
    }
}

impl<S: State, P: Pair54> Rk54Stepper<S, P> {
    /// Hairer's `HINIT`: initial step from f(t, x) and one Euler step.
    fn initial_step<Sys: OdeSystem<State = S>>(&mut self, sys: &Sys, t: f64, t_end: f64) -> f64 {
        let tol = (self.cfg.rtol, self.cfg.atol);
        let (x, f0) = (&self.ends.x, &self.k[0]);
        adaptive::initial_step(
            sys,
            t,
            t_end,
            x,
            f0,
            tol,
            self.cfg.hmax,
            5,
            &mut self.ctl.stats,
        )
    }
}

/// One trial step of a [`Rk54Stepper`]: where it starts, its size and end.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Trial {
    t: f64,
    h: f64,
    h_prop: f64,
    t_new: f64,
    truncated: bool,
}

impl<S: State, P: Pair54> Rk54Stepper<S, P> {
    /// The start of [`Stepper::step`]: the FSAL move, and the jump over a negligible
    /// remainder (`None`: the step is done). `Some(t_stop − t)` otherwise.
    #[inline(always)]
    pub(crate) fn begin_step(&mut self, t_stop: f64) -> Result<Option<f64>, SimError> {
        let remaining = remaining(self.ends.t, t_stop)?;
        if self.fsal_pending {
            self.k[0] = self.k[6];
            self.fsal_pending = false;
        }
        if negligible(remaining, self.ends.t) {
            self.ends.begin();
            self.h_used = 0.0;
            self.ends.t = t_stop;
            return Ok(None);
        }
        Ok(Some(remaining))
    }

    /// The next trial towards `t_stop` (`remaining` ahead): the step budget, the
    /// proposed step shortened to land on `t_stop`, the step-size underflow.
    #[inline(always)]
    pub(crate) fn plan<Sys: OdeSystem<State = S>>(
        &mut self,
        sys: &Sys,
        remaining: f64,
        t_stop: f64,
    ) -> Result<Trial, SimError> {
        let cfg = &self.cfg;
        let t = self.ends.t;
        check_budget(&self.ctl.stats, cfg.max_steps, t, &self.ends.x)?;
        let h_prop = self.ctl.h.min(cfg.hmax);
        let (h, t_new, truncated) = if 1.01 * h_prop >= remaining {
            (remaining, t_stop, true)
        } else {
            (h_prop, t + h_prop, false)
        };
        if !truncated && h <= 10.0 * f64::EPSILON * t.abs().max(f64::MIN_POSITIVE) {
            return Err(self.underflow(sys, t, h));
        }
        self.ctl.stats.steps += 1;
        Ok(Trial {
            t,
            h,
            h_prop,
            t_new,
            truncated,
        })
    }

    #[cold]
    #[inline(never)]
    fn underflow<Sys: OdeSystem<State = S>>(&mut self, sys: &Sys, t: f64, h: f64) -> SimError {
        match self.non_finite.take() {
            Some((tn, xs)) => adaptive::non_finite_error(sys, tn, &xs),
            None => SimError::StepSizeUnderflow {
                t,
                h,
                state: self.ends.x.as_slice().to_vec(),
            },
        }
    }

    /// The error estimate of a trial whose stages are in `k` and whose end point is
    /// `x_new`, and the step-size controller: `Some(result)` when the trial is
    /// accepted (the stepper has advanced; `result` is the plant's check), `None` when
    /// it is rejected (a smaller step is proposed).
    #[inline(always)]
    pub(crate) fn judge<Sys: OdeSystem<State = S>>(
        &mut self,
        sys: &Sys,
        trial: &Trial,
        x_new: S,
    ) -> Option<Result<(), SimError>> {
        let (err2, finite) = self.error_norm(trial.h, &x_new);
        self.decide(sys, trial, x_new, err2, finite)
    }

    /// `(Σ (err_i / sc_i)², finite)` of a trial of size `h` whose stages are in `k`
    /// and whose end point is `x_new` (`finite`: `x_new` and its `f` are finite).
    #[inline(always)]
    fn error_norm(&self, h: f64, x_new: &S) -> (f64, bool) {
        let cfg = self.cfg;
        // Error estimate and finiteness, branch-free so that the loop vectorises: the
        // whole step is one dependency chain, and this sits on it. The sum of squares is
        // summed in four partial sums (not DIM sequential additions).
        let mut r2 = S::zeros();
        let mut finite = true;
        {
            let x = self.ends.x.as_slice();
            let xn = x_new.as_slice();
            let k6 = self.k[6].as_slice();
            let err_i = |i: usize| {
                let mut e = 0.0;
                for (j, ej) in P::TABLEAU.e.iter().enumerate() {
                    if *ej != 0.0 {
                        e = crate::fma(*ej, self.k[j].as_slice()[i], e);
                    }
                }
                e * h
            };
            let scale = |i: usize| cfg.atol + cfg.rtol * x[i].abs().max(xn[i].abs());
            if cfg.atol > 0.0 {
                // sc ≥ atol > 0 wherever x_new is finite (and where it is not, the trial
                // is rejected below whatever err is): no per-entry selects.
                for (i, ri) in r2.as_mut_slice().iter_mut().enumerate() {
                    let r = err_i(i) / scale(i);
                    *ri = r * r;
                    finite &= xn[i].is_finite() & k6[i].is_finite();
                }
            } else {
                for (i, ri) in r2.as_mut_slice().iter_mut().enumerate() {
                    let e = err_i(i);
                    let sc = scale(i);
                    // sc = 0 (atol = 0 and a zero entry): exact zero error counts as
                    // zero, any other error as infinitely large.
                    let r = if sc > 0.0 { e / sc } else { e * f64::INFINITY };
                    let r = if e == 0.0 { 0.0 } else { r };
                    *ri = r * r;
                    finite &= xn[i].is_finite() & k6[i].is_finite();
                }
            }
        }
        (sum4(r2.as_slice(), 0.0), finite)
    }

    /// The step-size controller on a trial's error norm `err2` ([`Self::error_norm`]):
    /// what [`Self::judge`] returns.
    #[inline(always)]
    pub(crate) fn decide<Sys: OdeSystem<State = S>>(
        &mut self,
        sys: &Sys,
        trial: &Trial,
        x_new: S,
        err2: f64,
        finite: bool,
    ) -> Option<Result<(), SimError>> {
        match self.control(trial, err2, finite) {
            Verdict::NonFinite => {
                self.non_finite = Some((trial.t_new, x_new));
                None
            }
            Verdict::Rejected => {
                self.non_finite = None;
                None
            }
            Verdict::Accepted => {
                self.non_finite = None;
                self.ends.advance(trial.t_new, x_new);
                self.h_used = trial.h;
                self.fsal_pending = true;
                Some(check_plant(sys, trial.t_new, &x_new))
            }
        }
    }

    /// Hairer's PI controller on a trial's error norm `err2`: the next step size and
    /// the step statistics (the caller moves the stepper on an acceptance).
    #[inline(always)]
    pub(crate) fn control(&mut self, trial: &Trial, err2: f64, finite: bool) -> Verdict {
        self.ctl.judge::<S, P>(&self.cfg, trial, err2, finite)
    }
}

/// The state of the step-size controller of one run: the proposed next step, Hairer's
/// `FACOLD` (as a logarithm), whether the last trial was rejected, and the statistics.
/// [`Rk54Stepper::control`] and the lanes' steady steps both run [`Controller::judge`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Controller {
    pub(crate) h: f64,
    pub(crate) ln_facold: f64,
    pub(crate) last_rejected: bool,
    pub(crate) stats: Stats,
}

impl Controller {
    /// Hairer's PI controller on the error norm `err2` of `trial` (`finite`: its
    /// values are finite): the next step size and the statistics.
    #[inline(always)]
    pub(crate) fn judge<S: State, P: Pair54>(
        &mut self,
        cfg: &Rk54<P>,
        trial: &Trial,
        err2: f64,
        finite: bool,
    ) -> Verdict {
        let Trial {
            h,
            h_prop,
            truncated,
            ..
        } = *trial;
        let expo1 = 0.2 - cfg.beta * 0.75;
        let inv_n = 1.0 / S::DIM.max(1) as f64;
        self.stats.rhs_evals += 6;
        if !finite {
            self.stats.rejected += 1;
            self.h = h * 0.1;
            self.last_rejected = true;
            return Verdict::NonFinite;
        }
        // h_new = h / fac, fac = err^expo1 / facold^beta / safety, clamped to
        // [1/fac_max, 1/fac_min]. Evaluated as the growth factor 1/fac with one ln and
        // one exp (ln err = ½ ln(err²/n): no sqrt, no powf, no division on the step's
        // dependency chain; two powf calls were 15 % of a 10 s wing-rock run).
        let ln_err = 0.5 * (err2 * inv_n).ln();
        if ln_err <= 0.0 {
            let grow = (cfg.safety * (cfg.beta * self.ln_facold - expo1 * ln_err).exp())
                .clamp(cfg.fac_min, cfg.fac_max);
            let mut hnew = h * grow;
            self.ln_facold = ln_err.max(LN_FACOLD_MIN);
            if self.last_rejected {
                hnew = hnew.min(h);
            }
            if truncated && hnew > h {
                hnew = hnew.max(h_prop);
            }
            self.h = hnew.min(cfg.hmax);
            self.last_rejected = false;
            self.stats.accepted += 1;
            return Verdict::Accepted;
        }
        self.stats.rejected += 1;
        self.h = h * (cfg.safety * (-expo1 * ln_err).exp()).max(cfg.fac_min);
        self.last_rejected = true;
        Verdict::Rejected
    }
}

/// What [`Rk54Stepper::control`] made of a trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// Accepted: the stepper moves to the trial's end.
    Accepted,
    /// Rejected for its error: a smaller step is proposed.
    Rejected,
    /// Rejected for non-finite values: a step ten times smaller is proposed.
    NonFinite,
}

impl<S: State, P: Pair54> Stepper<S> for Rk54Stepper<S, P> {
    fn start<Sys: OdeSystem<State = S>>(
        &mut self,
        sys: &Sys,
        t: f64,
        x: &S,
        t_end: f64,
    ) -> Result<(), SimError> {
        self.cfg.validate()?;
        start_point(sys, t, x, &mut self.k[0], &mut self.ctl.stats)?;
        self.fsal_pending = false;
        self.ends.restart(t, x);
        self.h_used = 0.0;
        self.ctl.last_rejected = false;
        self.non_finite = None;
        if self.ctl.h.is_nan() || self.ctl.h <= 0.0 {
            self.ctl.h = match self.cfg.h0 {
                Some(h0) => h0.min(self.cfg.hmax),
                None => self.initial_step(sys, t, t_end),
            };
        }
        Ok(())
    }

    fn step<Sys: OdeSystem<State = S>>(&mut self, sys: &Sys, t_stop: f64) -> Result<(), SimError> {
        let Some(remaining) = self.begin_step(t_stop)? else {
            return Ok(());
        };
        loop {
            let trial = self.plan(sys, remaining, t_stop)?;
            let x_new = rk_stages7(
                sys,
                &P::TABLEAU,
                trial.t,
                trial.t_new,
                &self.ends.x,
                trial.h,
                &mut self.k,
            );
            if let Some(done) = self.judge(sys, &trial, x_new) {
                return done;
            }
        }
    }

    ends_accessors!(ctl.stats);

    fn interpolate(&self, t: f64, out: &mut S) {
        let h = self.h_used;
        if h <= 0.0 {
            *out = self.ends.x;
            return;
        }
        // Before the next step, k[0] is f(t_old, x_old) and k[6] is f(t, x).
        let w = P::dense_weights((t - self.ends.t_old) / h);
        combine(&self.ends.x_old, h, &w, &self.k, out);
    }
}

/// One run of a [`solve_lanes`] queue: its index, system and stepper, and the time
/// left to its stop while a step is begun but not yet accepted. The stepper keeps
/// the run's time, step size, controller state and statistics, and its `x`; its
/// stages and the previous step's end (the dense output) are not kept: the lanes
/// hold the stages.
struct Lane<Sys: OdeSystem, P: Pair54> {
    idx: usize,
    sys: Sys,
    st: Rk54Stepper<Sys::State, P>,
    remaining: Option<f64>,
}

/// What a lane does next.
enum Next {
    Trial(Trial),
    Finished(Result<(), SimError>),
}

/// Runs `jobs` (each `(index, system, x(t0))`, all from `t0` to `t1`) on `method`, `W`
/// at a time, one lane a run ([`LaneSystem`]): the stage points, right-hand sides and
/// error norms of the `W` trial steps are computed on [`Lanes`], the step-size
/// controller of each run on its own. Hands `done(index, &system, result)` exactly
/// what `solve(&system, t0, x0, t1, method, |_, _| {})` returns for that run: each lane
/// takes the same steps with the same arithmetic as a lone run. A lane whose run ends
/// takes the next job; runs end in any order. While fewer than `W` runs are left, the
/// empty lanes repeat a running one and their results are dropped.
pub(crate) fn solve_lanes<const W: usize, const N: usize, Sys, P, I, F>(
    method: &Rk54<P>,
    t0: f64,
    t1: f64,
    mut jobs: I,
    mut done: F,
) where
    Sys: LaneSystem<N>,
    P: Pair54,
    I: Iterator<Item = (usize, Sys, [f64; N])>,
    F: FnMut(usize, &Sys, Result<Solution<[f64; N]>, SimError>),
{
    let mut slots: [Option<Lane<Sys, P>>; W] = core::array::from_fn(|_| None);
    let mut params: Option<Sys::Params<W>> = None;
    // Where each lane's run is (`x`) and the stages of its trial (`k[j][i]`: entry `i`
    // of stage `j`; `k[0]` is `f` at `x`), kept on lanes between trials. A lane's
    // stepper keeps its time, step size, controller and statistics, and its `x` (for
    // errors and the solution) is written on each acceptance; its `k` is not used.
    let mut x = [Lanes::splat(0.0); N];
    let mut k = [[Lanes::splat(0.0); N]; 7];
    loop {
        // While every lane is in mid-span, the runs step without their steppers.
        if let Some(p) = params.as_ref() {
            if steady::ready(&slots) {
                steady::run(method, t1, &mut slots, p, &mut x, &mut k, &mut done);
            }
        }
        let mut trials: [Option<Trial>; W] = [None; W];
        let mut entered = false;
        for (l, (slot, trial)) in slots.iter_mut().zip(trials.iter_mut()).enumerate() {
            let before = slot.as_ref().map(|lane| lane.idx);
            *trial = next_trial(slot, method, t0, t1, &mut jobs, &mut done);
            if let Some(lane) = slot.as_ref() {
                if Some(lane.idx) != before {
                    // a new run: its start point and f there into lane `l`
                    entered = true;
                    for i in 0..N {
                        x[i].0[l] = lane.st.ends.x[i];
                        k[0][i].0[l] = lane.st.k[0][i];
                    }
                }
            }
        }
        let Some(first) = trials.iter().position(Option::is_some) else {
            return;
        };
        // An empty lane (no trial) computes a copy of lane `first`.
        let mut src = [first; W];
        let (mut t, mut t_new, mut h) = ([0.0; W], [0.0; W], [0.0; W]);
        for l in 0..W {
            let Some(tr) = trials[l].or(trials[first]) else {
                return;
            };
            if trials[l].is_some() {
                src[l] = l;
            } else {
                for i in 0..N {
                    x[i].0[l] = x[i].0[first];
                    k[0][i].0[l] = k[0][i].0[first];
                }
            }
            (t[l], t_new[l], h[l]) = (tr.t, tr.t_new, tr.h);
        }
        let Some(runs) = lane_refs(&slots, &src) else {
            return;
        };
        let sys = runs.map(|lane| &lane.sys);
        if entered || params.is_none() {
            params = Some(Sys::lane_params(sys));
        }
        let Some(p) = params.as_ref() else {
            return;
        };
        let h = Lanes(h);
        let x_new = rk_stages_lanes(p, sys, &P::TABLEAU, Lanes(t), Lanes(t_new), &x, h, &mut k);
        let (err2, finite) = error_norm_lanes(method, h, &x, &x_new, &k);
        let mut accepted = [false; W];
        for l in 0..W {
            let Some(trial) = trials[l] else { continue };
            let Some(lane) = slots[l].as_mut() else {
                continue;
            };
            let st = &mut lane.st;
            let checked = match st.control(&trial, err2[l], finite[l]) {
                Verdict::NonFinite => {
                    st.non_finite = Some((trial.t_new, lanes::lane(&x_new, l)));
                    continue;
                }
                Verdict::Rejected => {
                    st.non_finite = None;
                    continue;
                }
                Verdict::Accepted => {
                    st.non_finite = None;
                    st.ends.t = trial.t_new;
                    st.ends.x = lanes::lane(&x_new, l);
                    accepted[l] = true;
                    lane.remaining = None;
                    check_plant(&lane.sys, trial.t_new, &st.ends.x)
                }
            };
            if let Err(e) = checked {
                if let Some(gone) = slots[l].take() {
                    done(gone.idx, &gone.sys, Err(e));
                }
            }
        }
        advance(&accepted, &mut x, &mut k, &x_new);
    }
}

/// The lanes in `accepted` move to their trial's end `x_new`, and `f` there (the last
/// stage) becomes the next trial's first (FSAL). Usually every lane is accepted: then
/// whole vectors move (a lane written alone and then read in a vector stalls the load).
#[inline(always)]
fn advance<const W: usize, const N: usize>(
    accepted: &[bool; W],
    x: &mut [Lanes<W>; N],
    k: &mut [[Lanes<W>; N]; 7],
    x_new: &[Lanes<W>; N],
) {
    if accepted.iter().all(|&a| a) {
        *x = *x_new;
        k[0] = k[6];
    } else {
        for l in (0..W).filter(|&l| accepted[l]) {
            for i in 0..N {
                x[i].0[l] = x_new[i].0[l];
                k[0][i].0[l] = k[6][i].0[l];
            }
        }
    }
}

/// The lane of each `src[l]`, or `None` if one is empty.
#[inline(always)]
fn lane_refs<'s, const W: usize, Sys: OdeSystem, P: Pair54>(
    slots: &'s [Option<Lane<Sys, P>>; W],
    src: &[usize; W],
) -> Option<[&'s Lane<Sys, P>; W]> {
    let mut out: [Option<&Lane<Sys, P>>; W] = [None; W];
    for (o, &s) in out.iter_mut().zip(src) {
        *o = Some(slots[s].as_ref()?);
    }
    Some(out.map(|o| o.expect("filled above")))
}

/// [`Rk54Stepper::error_norm`] of `W` trials at once (sizes `h`, from `x` to `x_new`,
/// stages `k`): lane `l` of each result is bit for bit that of lane `l` alone.
#[inline(always)]
fn error_norm_lanes<const W: usize, const N: usize, P: Pair54>(
    method: &Rk54<P>,
    h: Lanes<W>,
    x: &[Lanes<W>; N],
    x_new: &[Lanes<W>; N],
    k: &[[Lanes<W>; N]; 7],
) -> ([f64; W], [bool; W]) {
    let (atol, rtol) = (method.atol, method.rtol);
    let (atol_l, rtol_l) = (Lanes::splat(atol), Lanes::splat(rtol));
    let zero = Lanes::splat(0.0);
    let mut nonfinite = zero;
    let mut r2 = [zero; N];
    for (i, ri) in r2.iter_mut().enumerate() {
        let mut e = zero;
        for (j, ej) in P::TABLEAU.e.iter().enumerate() {
            if *ej != 0.0 {
                e = lanes::fma(Lanes::splat(*ej), k[j][i], e);
            }
        }
        let e = e * h;
        let sc = atol_l + rtol_l * x[i].abs().max(x_new[i].abs());
        let r = if atol > 0.0 {
            e / sc
        } else {
            Lanes::from_fn(|l| {
                let (e, sc) = (e.0[l], sc.0[l]);
                let r = if sc > 0.0 { e / sc } else { e * f64::INFINITY };
                if e == 0.0 {
                    0.0
                } else {
                    r
                }
            })
        };
        *ri = r * r;
        // `v · 0` is 0 for a finite `v` and NaN otherwise: the sum stays 0 exactly
        // where every entry of the lane is finite
        nonfinite = nonfinite + x_new[i] * zero + k[6][i] * zero;
    }
    let finite = nonfinite.0.map(|v| v == 0.0);
    (sum4(&r2, zero).0, finite)
}

/// The next trial of the lane in `slot`, filling it from `jobs` while it is empty and
/// handing every run that ends (reached `t1`, or failed) to `done`. `None`: the lane is
/// empty and so is `jobs`.
#[inline(always)]
fn next_trial<Sys, P, I, F>(
    slot: &mut Option<Lane<Sys, P>>,
    method: &Rk54<P>,
    t0: f64,
    t1: f64,
    jobs: &mut I,
    done: &mut F,
) -> Option<Trial>
where
    Sys: OdeSystem,
    P: Pair54,
    I: Iterator<Item = (usize, Sys, Sys::State)>,
    F: FnMut(usize, &Sys, Result<Solution<Sys::State>, SimError>),
{
    loop {
        let Some(lane) = slot.as_mut() else {
            // What `solve` does before its first step.
            let (idx, sys, x0) = jobs.next()?;
            let mut st = method.stepper::<Sys::State>();
            match validate_span(t0, t1).and_then(|()| st.start(&sys, t0, &x0, t1)) {
                Ok(()) => {
                    *slot = Some(Lane {
                        idx,
                        sys,
                        st,
                        remaining: None,
                    })
                }
                Err(e) => done(idx, &sys, Err(e)),
            }
            continue;
        };
        let next = match lane.remaining {
            Some(remaining) => match lane.st.plan(&lane.sys, remaining, t1) {
                Ok(trial) => Next::Trial(trial),
                Err(e) => Next::Finished(Err(e)),
            },
            None if lane.st.t() < t1 => match lane.st.begin_step(t1) {
                Ok(None) => continue,
                Ok(Some(remaining)) => {
                    lane.remaining = Some(remaining);
                    continue;
                }
                Err(e) => Next::Finished(Err(e)),
            },
            None => Next::Finished(Ok(())),
        };
        match next {
            Next::Trial(trial) => return Some(trial),
            Next::Finished(result) => {
                if let Some(l) = slot.take() {
                    let result = result.map(|()| Solution {
                        t: t1,
                        x: *l.st.x(),
                        stats: l.st.stats(),
                    });
                    done(l.idx, &l.sys, result);
                }
            }
        }
    }
}
