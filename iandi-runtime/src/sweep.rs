//! Parameter sweeps: Monte-Carlo or grid, in parallel with rayon, with
//! deterministic per-run random numbers, a progress bar, summary statistics
//! and a CSV of per-run results.
//!
//! Run `i` gets its own generator [`Rng::for_run`]`(seed, i)`, so results do
//! not depend on the number of threads or the order runs are scheduled in.
//!
//! ```
//! use iandi_runtime::{solve, sweep, Dopri5, OdeSystem};
//!
//! struct Decay(f64);
//! impl OdeSystem for Decay {
//!     type State = [f64; 1];
//!     fn rhs(&self, _t: f64, x: &[f64; 1], dx: &mut [f64; 1]) { dx[0] = -self.0 * x[0]; }
//! }
//! // 200 runs with a decay rate drawn uniformly in [1, 2]
//! let report = sweep(200, 42, |_i, rng| {
//!     let a = rng.range(1.0, 2.0);
//!     let sol = solve(&Decay(a), 0.0, [1.0], 1.0, &Dopri5::new(1e-8, 1e-10), |_, _| {})?;
//!     Ok(vec![a, sol.x[0]])
//! }, &["rate", "x_final"], false);
//! assert_eq!(report.n_ok(), 200);
//! let s = &report.summary()[1];
//! assert!(s.min > (-2.0f64).exp() - 1e-6 && s.max < (-1.0f64).exp() + 1e-6);
//! assert!(report.to_csv_string().starts_with("run,ok,rate,x_final,error\n0,1,"));
//! ```

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::Path;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use crate::error::SimError;
use crate::record::{csv_field, write_file, write_number, RecordError};

pub use iandi_expr::rng::{splitmix64, Rng};

/// Summary statistics of one metric over the successful runs (non-finite
/// values are left out and counted in `non_finite`).
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Metric name.
    pub name: String,
    /// Number of finite values.
    pub n: usize,
    /// Number of non-finite values left out.
    pub non_finite: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (`n − 1`; 0 for one value).
    pub std: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Median.
    pub median: f64,
    /// 5th percentile.
    pub p05: f64,
    /// 95th percentile.
    pub p95: f64,
}

/// Percentile `p ∈ [0, 100]` of sorted data, linear interpolation between
/// order statistics (`None` if empty or `p` out of range).
pub fn percentile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() || !(0.0..=100.0).contains(&p) {
        return None;
    }
    let pos = p / 100.0 * (sorted.len() - 1) as f64;
    let i = pos.floor() as usize;
    let frac = pos - i as f64;
    let a = sorted[i];
    let b = sorted[(i + 1).min(sorted.len() - 1)];
    Some(a + frac * (b - a))
}

/// Summary statistics of `values` (NaN everywhere if none is finite).
pub fn summarize(name: &str, values: &[f64]) -> Summary {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let nan = f64::NAN;
    let mean = if n > 0 {
        v.iter().sum::<f64>() / n as f64
    } else {
        nan
    };
    let std = match n {
        0 => nan,
        1 => 0.0,
        _ => (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt(),
    };
    Summary {
        name: name.to_string(),
        n,
        non_finite: values.len() - n,
        mean,
        std,
        min: v.first().copied().unwrap_or(nan),
        max: v.last().copied().unwrap_or(nan),
        median: percentile(&v, 50.0).unwrap_or(nan),
        p05: percentile(&v, 5.0).unwrap_or(nan),
        p95: percentile(&v, 95.0).unwrap_or(nan),
    }
}

/// Per-run results of a [`sweep`].
#[derive(Debug, Clone)]
pub struct SweepReport {
    /// Metric names (columns).
    pub names: Vec<String>,
    /// One entry per run, in run order: the metrics, or why the run failed.
    pub runs: Vec<Result<Vec<f64>, SimError>>,
    /// The sweep seed.
    pub seed: u64,
    /// Wall-clock time of the sweep.
    pub elapsed: Duration,
}

impl SweepReport {
    /// Number of runs.
    pub fn len(&self) -> usize {
        self.runs.len()
    }
    /// Whether there were no runs.
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }
    /// Number of successful runs.
    pub fn n_ok(&self) -> usize {
        self.runs.iter().filter(|r| r.is_ok()).count()
    }
    /// The failed runs with their errors.
    pub fn failures(&self) -> impl Iterator<Item = (usize, &SimError)> {
        self.runs
            .iter()
            .enumerate()
            .filter_map(|(i, r)| r.as_ref().err().map(|e| (i, e)))
    }
    /// Values of metric `name` over the successful runs, in run order.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.names.iter().position(|n| n == name)?;
        Some(
            self.runs
                .iter()
                .filter_map(|r| r.as_ref().ok().map(|v| v[j]))
                .collect(),
        )
    }
    /// Summary statistics of every metric.
    pub fn summary(&self) -> Vec<Summary> {
        self.names
            .iter()
            .map(|n| summarize(n, &self.column(n).unwrap_or_default()))
            .collect()
    }
    /// A plain-text table of [`summary`](SweepReport::summary).
    pub fn summary_table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} runs ({} ok, {} failed), seed {}, {:.3} s",
            self.len(),
            self.n_ok(),
            self.len() - self.n_ok(),
            self.seed,
            self.elapsed.as_secs_f64()
        );
        let _ = writeln!(
            s,
            "{:<20} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}",
            "metric", "mean", "std", "min", "p05", "median", "p95", "max"
        );
        for m in self.summary() {
            let _ = writeln!(
                s,
                "{:<20} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e}",
                m.name, m.mean, m.std, m.min, m.p05, m.median, m.p95, m.max
            );
        }
        s
    }
    /// CSV: `run,ok,<metrics...>,error`; failed runs have empty metrics and
    /// the error message.
    pub fn to_csv_string(&self) -> String {
        let mut s = String::from("run,ok");
        for n in &self.names {
            s.push(',');
            s.push_str(&csv_field(n));
        }
        s.push_str(",error\n");
        for (i, r) in self.runs.iter().enumerate() {
            let _ = write!(s, "{i},");
            match r {
                Ok(v) => {
                    s.push('1');
                    for x in v {
                        s.push(',');
                        write_number(&mut s, *x);
                    }
                    s.push_str(",\n");
                }
                Err(e) => {
                    s.push('0');
                    for _ in &self.names {
                        s.push(',');
                    }
                    s.push(',');
                    s.push_str(&csv_field(&e.to_string()));
                    s.push('\n');
                }
            }
        }
        s
    }
    /// Writes [`to_csv_string`](SweepReport::to_csv_string) to `path`.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), RecordError> {
        write_file(path.as_ref(), &self.to_csv_string())
    }
}

/// Runs `run(index, rng)` for `index in 0..n_runs` in parallel (rayon) and
/// collects the metrics named `metric_names`.
///
/// `rng` is [`Rng::for_run`]`(seed, index)`. A run returning the wrong number
/// of values is recorded as a failed run. The progress bar (on stderr) is
/// shown only if `progress` is set and stderr is a terminal.
pub fn sweep<F>(
    n_runs: usize,
    seed: u64,
    run: F,
    metric_names: &[&str],
    progress: bool,
) -> SweepReport
where
    F: Fn(usize, &mut Rng) -> Result<Vec<f64>, SimError> + Sync,
{
    let start = Instant::now();
    let pb = progress_bar(n_runs, progress);
    let width = metric_names.len();
    let runs: Vec<Result<Vec<f64>, SimError>> = (0..n_runs)
        .into_par_iter()
        .map(|i| {
            let mut rng = Rng::for_run(seed, i as u64);
            let r = run(i, &mut rng).and_then(|v| checked_width(i, v, width));
            pb.inc(1);
            r
        })
        .collect();
    pb.finish_and_clear();
    SweepReport {
        names: metric_names.iter().map(|s| s.to_string()).collect(),
        runs,
        seed,
        elapsed: start.elapsed(),
    }
}

/// Runs per rayon task in [`sweep_solve`]: enough that the lanes of a task stay
/// full most of the time, few enough that the tasks balance over the cores.
const LANE_CHUNK: usize = 32;

/// Runs stepped side by side on each thread in [`sweep_solve`]: one vector register
/// of `f64` (four with AVX, e.g. `-C target-cpu=native` on x86-64 since Sandy Bridge).
#[cfg(target_feature = "avx")]
pub const SWEEP_LANES: usize = 4;
/// Runs stepped side by side on each thread in [`sweep_solve`]: one vector register
/// of `f64` (two with SSE2, the baseline of x86-64).
#[cfg(not(target_feature = "avx"))]
pub const SWEEP_LANES: usize = 2;

/// A [`sweep`] whose runs are all `solve(&sys, t0, x0, t1, method, |_, _| {})` on a
/// 5(4) pair ([`Dopri5`](crate::Dopri5), [`Tsit5`](crate::Tsit5)), run
/// [`SWEEP_LANES`] at a time on each thread, one [`Lanes`](crate::Lanes) lane a run
/// ([`LaneSystem`](crate::LaneSystem)): the same results bit for bit as [`sweep`] with that closure, in
/// less time (BENCHMARKS.md, section 5, has the wing-rock numbers).
///
/// Each stage of the method computes the stage points, the right-hand sides and the
/// error norms of the runs together, with one vector instruction per operation where
/// the target has them; each run keeps its own time, step size and controller, so
/// runs that need more steps simply take more. Every closed loop `design!`
/// generates (`<Name>Loop`) is a [`LaneSystem`](crate::LaneSystem).
///
/// `setup(index, rng)` draws run `index`'s system and initial state from
/// [`Rng::for_run`]`(seed, index)`; `finish(index, &sys, &solution)` makes its metrics.
/// A run whose setup fails, whose integration fails, or whose `finish` returns the
/// wrong number of values is recorded as failed, as in [`sweep`].
///
/// ```
/// use iandi_runtime::{solve, sweep, sweep_solve, Dopri5, Lanes, LaneSystem, OdeSystem};
///
/// struct Decay(f64);
/// impl OdeSystem for Decay {
///     type State = [f64; 1];
///     fn rhs(&self, _t: f64, x: &[f64; 1], dx: &mut [f64; 1]) { dx[0] = -self.0 * x[0]; }
/// }
/// impl LaneSystem<1> for Decay {
///     type Params<const W: usize> = Lanes<W>;
///     fn lane_params<const W: usize>(runs: [&Self; W]) -> Lanes<W> {
///         Lanes::from_fn(|l| runs[l].0)
///     }
///     fn rhs_lanes<const W: usize>(a: &Lanes<W>, _: [&Self; W], _t: Lanes<W>,
///                                  x: &[Lanes<W>; 1]) -> [Lanes<W>; 1] {
///         [-*a * x[0]]
///     }
/// }
/// let m = Dopri5::new(1e-8, 1e-10);
/// let fast = sweep_solve(100, 42, 0.0, 1.0, &m,
///     |_i, rng| Ok((Decay(rng.range(1.0, 2.0)), [1.0])),
///     |_i, sys, sol| Ok(vec![sys.0, sol.x[0]]), &["rate", "x_final"], false);
/// let plain = sweep(100, 42, |_i, rng| {
///     let sys = Decay(rng.range(1.0, 2.0));
///     let sol = solve(&sys, 0.0, [1.0], 1.0, &m, |_, _| {})?;
///     Ok(vec![sys.0, sol.x[0]])
/// }, &["rate", "x_final"], false);
/// assert_eq!(fast.to_csv_string(), plain.to_csv_string());
/// ```
#[allow(clippy::too_many_arguments)]
pub fn sweep_solve<const N: usize, Sys, P, Setup, Finish>(
    n_runs: usize,
    seed: u64,
    t0: f64,
    t1: f64,
    method: &crate::Rk54<P>,
    setup: Setup,
    finish: Finish,
    metric_names: &[&str],
    progress: bool,
) -> SweepReport
where
    Sys: crate::LaneSystem<N>,
    P: crate::Pair54 + Sync,
    Setup: Fn(usize, &mut Rng) -> Result<(Sys, [f64; N]), SimError> + Sync,
    Finish: Fn(usize, &Sys, &crate::Solution<[f64; N]>) -> Result<Vec<f64>, SimError> + Sync,
{
    let start = Instant::now();
    let pb = progress_bar(n_runs, progress);
    let width = metric_names.len();
    let n_chunks = n_runs.div_ceil(LANE_CHUNK);
    let chunks: Vec<Vec<Result<Vec<f64>, SimError>>> = (0..n_chunks)
        .into_par_iter()
        .map(|c| {
            let lo = c * LANE_CHUNK;
            let hi = (lo + LANE_CHUNK).min(n_runs);
            let mut out: Vec<Option<Result<Vec<f64>, SimError>>> = vec![None; hi - lo];
            let mut failed_setup = Vec::new();
            let jobs = (lo..hi).filter_map(|i| {
                let mut rng = Rng::for_run(seed, i as u64);
                match setup(i, &mut rng) {
                    Ok((sys, x0)) => Some((i, sys, x0)),
                    Err(e) => {
                        failed_setup.push((i, e));
                        None
                    }
                }
            });
            crate::rk54::solve_lanes::<SWEEP_LANES, N, _, _, _, _>(
                method,
                t0,
                t1,
                jobs,
                |i, sys, sol| {
                    let r = sol
                        .and_then(|sol| finish(i, sys, &sol))
                        .and_then(|v| checked_width(i, v, width));
                    out[i - lo] = Some(r);
                    pb.inc(1);
                },
            );
            for (i, e) in failed_setup {
                out[i - lo] = Some(Err(e));
                pb.inc(1);
            }
            out.into_iter()
                .map(|r| r.expect("every run of a chunk ends"))
                .collect()
        })
        .collect();
    pb.finish_and_clear();
    SweepReport {
        names: metric_names.iter().map(|s| s.to_string()).collect(),
        runs: chunks.into_iter().flatten().collect(),
        seed,
        elapsed: start.elapsed(),
    }
}

/// `v` if it has `width` values, else the error of a run with the wrong number of metrics.
fn checked_width(i: usize, v: Vec<f64>, width: usize) -> Result<Vec<f64>, SimError> {
    if v.len() == width {
        Ok(v)
    } else {
        Err(SimError::InvalidInput {
            message: format!("run {i} returned {} metrics, expected {width}", v.len()),
        })
    }
}

/// The progress bar of a sweep (hidden unless `progress` and stderr is a terminal).
fn progress_bar(n_runs: usize, progress: bool) -> ProgressBar {
    if progress && std::io::stderr().is_terminal() {
        let pb = ProgressBar::with_draw_target(Some(n_runs as u64), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} runs ({per_sec}, eta {eta})",
        ) {
            pb.set_style(style);
        }
        pb
    } else {
        ProgressBar::hidden()
    }
}

/// A Cartesian grid of parameter values: point `i` of `len()` (last axis
/// varies fastest). Use it inside a [`sweep`] closure: `grid.point(i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    axes: Vec<Vec<f64>>,
}

impl Grid {
    /// A grid over the given axes.
    pub fn new(axes: Vec<Vec<f64>>) -> Self {
        Self { axes }
    }
    /// Number of points (0 if any axis is empty or there are no axes).
    pub fn len(&self) -> usize {
        if self.axes.is_empty() {
            return 0;
        }
        self.axes.iter().map(|a| a.len()).product()
    }
    /// Whether the grid has no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Point `i` (one value per axis).
    pub fn point(&self, i: usize) -> Option<Vec<f64>> {
        if i >= self.len() {
            return None;
        }
        let mut rem = i;
        let mut p = vec![0.0; self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            p[k] = a[rem % a.len()];
            rem /= a.len();
        }
        Some(p)
    }
}

/// `n` evenly spaced values from `a` to `b` inclusive (`[a]` for `n == 1`).
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![a],
        _ => (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect(),
    }
}

/// A Monte-Carlo sweep of a design's closed loop over distributions of θ, x(0)
/// (and θ̂(0)), with a summary a designer reads: how many runs converged, and
/// the worst case.
///
/// A run *converges* when, at the end time, every entry of the channels named
/// by [`converge`](DesignSweep::converge) (default: the plant states) is within
/// the tolerance of zero, and every state is finite. Run `i` draws θ, x(0) and
/// θ̂(0), in that order, from [`Rng::for_run`]`(seed, i)`.
///
/// ```
/// use iandi_runtime::{design, DesignSweep, Simulation};
///
/// design! {
///     pub struct Scalar;
///     state x;
///     input u;
///     unknown theta;
///     gain k = 1.0, gamma = 1.0;
///     plant { der(x) = theta * x^2 + u; }
///     beta theta = gamma * x^3 / 3;
///     control u = -k * x - est(theta) * x^2;
/// }
///
/// let design = Scalar::default();
/// let sweep = DesignSweep::new(Simulation::new(&design))
///     .theta(|rng| [rng.range(-2.0, 2.0)])
///     .x0(|rng| [rng.range(-1.0, 1.0)])
///     .converge(&["x"], 1e-2)
///     .run(200, 7, 10.0);
/// let s = sweep.summary();
/// assert_eq!((s.runs, s.failed), (200, 0));
/// assert_eq!(s.converged, 200);
/// assert!(s.worst.as_ref().expect("one run at least").error < 1e-2);
/// println!("{s}");
/// // per-run rows: theta, x0, theta_hat0, final_error, peak_u, final_z
/// assert!(sweep.report.to_csv_string().starts_with("run,ok,theta,x0_x,final_error"));
/// ```
pub struct DesignSweep<'d, D: crate::Design, R = fn(f64) -> <D as crate::Design>::Reference> {
    sim: crate::Simulation<'d, D, R>,
    theta: Draw<'d, D::Estimate>,
    x0: Draw<'d, D::State>,
    theta_hat0: Draw<'d, D::Estimate>,
    channels: Vec<String>,
    tolerance: f64,
}

type Draw<'d, S> = Option<Box<dyn Fn(&mut Rng) -> S + Sync + 'd>>;

/// What a [`DesignSweep`] found: its per-run rows and the tolerance.
#[derive(Debug, Clone)]
pub struct DesignSweepReport {
    /// Per run: θ, x(0), θ̂(0) as drawn (`theta`, `x0_<state>`, `theta_hat0_<θ>`),
    /// then `final_error` (the largest |entry| of the convergence channels at
    /// the end), `peak_u` (the largest |u| at the accepted steps) and `final_z`
    /// (the largest |z_i| at the end).
    pub report: SweepReport,
    /// The convergence tolerance.
    pub tolerance: f64,
    /// The channels convergence was judged on.
    pub channels: Vec<String>,
    /// Names of the drawn quantities, in row order (the first columns of `report`).
    pub drawn: Vec<String>,
}

/// The worst run of a sweep: the largest final error (or a failure).
#[derive(Debug, Clone, PartialEq)]
pub struct WorstCase {
    /// The run's index (its generator is `Rng::for_run(seed, run)`).
    pub run: usize,
    /// The drawn values (names: [`DesignSweepReport::drawn`]).
    pub drawn: Vec<f64>,
    /// Its final error (the largest |entry| of the convergence channels).
    pub error: f64,
}

/// The summary of a [`DesignSweep`].
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSweepSummary {
    /// Number of runs.
    pub runs: usize,
    /// Runs that stopped with an error (non-finite state, step limit, ...).
    pub failed: usize,
    /// Runs whose final error is within the tolerance.
    pub converged: usize,
    /// `converged / runs` (0 for no runs).
    pub convergence_rate: f64,
    /// The tolerance.
    pub tolerance: f64,
    /// The successful run with the largest final error (`None` if every run failed).
    pub worst: Option<WorstCase>,
    /// The first failed run and its error message.
    pub first_failure: Option<(usize, String)>,
    /// Statistics of `final_error`, `peak_u` and `final_z` over the successful runs.
    pub metrics: Vec<Summary>,
}

impl core::fmt::Display for DesignSweepSummary {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        writeln!(
            f,
            "{} runs: {} converged (|error| <= {:e} at the end), {} did not, {} failed; convergence rate {:.1} %",
            self.runs,
            self.converged,
            self.tolerance,
            self.runs - self.failed - self.converged,
            self.failed,
            100.0 * self.convergence_rate
        )?;
        if let Some(w) = &self.worst {
            writeln!(
                f,
                "worst run {}: final error {:.3e}, drawn {:?}",
                w.run, w.error, w.drawn
            )?;
        }
        if let Some((i, e)) = &self.first_failure {
            writeln!(f, "first failure: run {i}: {e}")?;
        }
        for m in &self.metrics {
            writeln!(
                f,
                "{:<12} mean {:.3e}  median {:.3e}  p95 {:.3e}  max {:.3e}",
                m.name, m.mean, m.median, m.p95, m.max
            )?;
        }
        Ok(())
    }
}

impl<'d, D, R> DesignSweep<'d, D, R>
where
    D: crate::Design + Sync,
    D::State: Sync,
    D::Estimate: Sync,
    D::Uncertain: Sync,
    R: Fn(f64) -> D::Reference + Clone + Sync,
{
    /// A sweep of the simulation `sim` (its θ, x(0), θ̂(0), reference, uncertain
    /// constants and tolerances are used for everything not drawn).
    pub fn new(sim: crate::Simulation<'d, D, R>) -> Self {
        DesignSweep {
            sim,
            theta: None,
            x0: None,
            theta_hat0: None,
            channels: D::STATE_NAMES.iter().map(|s| s.to_string()).collect(),
            tolerance: 1e-3,
        }
    }
    /// Draws the true θ of each run.
    pub fn theta(mut self, draw: impl Fn(&mut Rng) -> D::Estimate + Sync + 'd) -> Self {
        self.theta = Some(Box::new(draw));
        self
    }
    /// Draws x(0) of each run.
    pub fn x0(mut self, draw: impl Fn(&mut Rng) -> D::State + Sync + 'd) -> Self {
        self.x0 = Some(Box::new(draw));
        self
    }
    /// Draws θ̂(0) of each run.
    pub fn theta_hat0(mut self, draw: impl Fn(&mut Rng) -> D::Estimate + Sync + 'd) -> Self {
        self.theta_hat0 = Some(Box::new(draw));
        self
    }
    /// Judges convergence on these channels of the simulation's recording
    /// (names of [`Simulation::channels`](crate::Simulation::channels)) with
    /// tolerance `tol` (default: the plant states, 1e-3).
    pub fn converge(mut self, channels: &[&str], tol: f64) -> Self {
        self.channels = channels.iter().map(|s| s.to_string()).collect();
        self.tolerance = tol;
        self
    }

    /// Runs `n_runs` simulations to `t_end` in parallel (see [`sweep`]).
    /// A convergence channel that is not a channel of the design makes every
    /// run fail with [`SimError::InvalidInput`] naming it.
    pub fn run(&self, n_runs: usize, seed: u64, t_end: f64) -> DesignSweepReport {
        let names = crate::Simulation::<D, R>::channels();
        let index: Result<Vec<usize>, String> = self
            .channels
            .iter()
            .map(|c| {
                names
                    .iter()
                    .position(|n| n == c)
                    .ok_or_else(|| format!("no channel `{c}` (channels: {})", names.join(", ")))
            })
            .collect();
        let mut drawn: Vec<String> = Vec::new();
        if self.theta.is_some() {
            drawn.extend(D::ESTIMATE_NAMES.iter().map(|s| s.to_string()));
        }
        if self.x0.is_some() {
            drawn.extend(D::STATE_NAMES.iter().map(|s| format!("x0_{s}")));
        }
        if self.theta_hat0.is_some() {
            drawn.extend(D::ESTIMATE_NAMES.iter().map(|s| format!("theta_hat0_{s}")));
        }
        let mut metric_names: Vec<&str> = drawn.iter().map(String::as_str).collect();
        metric_names.extend(["final_error", "peak_u", "final_z"]);
        let report = sweep(
            n_runs,
            seed,
            |_i, rng| {
                let index = index
                    .as_ref()
                    .map_err(|m| SimError::InvalidInput { message: m.clone() })?;
                let mut sim = self.sim.clone();
                let mut row = Vec::with_capacity(drawn.len() + 3);
                if let Some(f) = &self.theta {
                    let theta = f(rng);
                    row.extend_from_slice(crate::State::as_slice(&theta));
                    sim = sim.theta(theta);
                }
                if let Some(f) = &self.x0 {
                    let x0 = f(rng);
                    row.extend_from_slice(crate::State::as_slice(&x0));
                    sim = sim.x0(x0);
                }
                if let Some(f) = &self.theta_hat0 {
                    let h = f(rng);
                    row.extend_from_slice(crate::State::as_slice(&h));
                    sim = sim.theta_hat0(h);
                }
                let fin = sim.run_final(t_end)?;
                let values = crate::simulate::sample_row(&fin.sample);
                let error = index
                    .iter()
                    .map(|&k| values[k].abs())
                    .fold(0.0_f64, |a, v| if v.is_nan() { f64::NAN } else { a.max(v) });
                let z = crate::State::as_slice(&fin.sample.z)
                    .iter()
                    .fold(0.0_f64, |a, v| a.max(v.abs()));
                row.extend([error, fin.peak_input, z]);
                Ok(row)
            },
            &metric_names,
            false,
        );
        DesignSweepReport {
            report,
            tolerance: self.tolerance,
            channels: self.channels.clone(),
            drawn,
        }
    }
}

impl DesignSweepReport {
    /// Convergence rate, worst case and metric statistics.
    pub fn summary(&self) -> DesignSweepSummary {
        let runs = self.report.len();
        let k = self.drawn.len();
        let mut converged = 0;
        let mut worst: Option<WorstCase> = None;
        for (i, r) in self.report.runs.iter().enumerate() {
            let Ok(v) = r else { continue };
            let error = v[k];
            if error <= self.tolerance {
                converged += 1;
            }
            // NaN (a non-finite signal at the end) is the worst.
            let worse = match &worst {
                None => true,
                Some(w) => error.is_nan() && !w.error.is_nan() || error > w.error,
            };
            if worse {
                worst = Some(WorstCase {
                    run: i,
                    drawn: v[..k].to_vec(),
                    error,
                });
            }
        }
        let first_failure = self
            .report
            .failures()
            .next()
            .map(|(i, e)| (i, e.to_string()));
        let metrics = ["final_error", "peak_u", "final_z"]
            .iter()
            .map(|n| summarize(n, &self.report.column(n).unwrap_or_default()))
            .collect();
        DesignSweepSummary {
            runs,
            failed: runs - self.report.n_ok(),
            converged,
            convergence_rate: if runs == 0 {
                0.0
            } else {
                converged as f64 / runs as f64
            },
            tolerance: self.tolerance,
            worst,
            first_failure,
            metrics,
        }
    }
}
