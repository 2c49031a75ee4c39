//! The wing-rock scenarios as data, and the Monte-Carlo sweep over initial
//! conditions and θ.

use iandi_runtime::{Recording, Rng, SimError};

use super::backstepping::BacksteppingLoop;
use super::full_info::FullInformation;
use super::plant::THETA;
use super::sim::{self, channels as ch, Setup};
use super::WingRock;
use crate::contract::{
    design_params, run_indices, Flag, Param, Run, Scenario, Sweep, SweepOptions, SweepOut,
    SweepPart, Values,
};

/// `--set` values of the I&I design: its known `tau` and its gains.
fn set_params() -> Vec<Param> {
    crate::set_params!(WingRock::default(); tau, k1, k2, gamma, lambda, eps)
}

/// The I&I design under `v`.
pub fn design(v: &Values) -> WingRock {
    crate::with_set!(v, WingRock::default(); tau, k1, k2, gamma, lambda, eps)
}

/// The values a scenario takes: the I&I design's `--set` (when it runs it),
/// `--theta theta_0..theta_4` (the plant's), `--x0 x1, x2, x3`, and
/// `--theta-hat theta_hat_0..` (when an estimator runs).
fn params(iandi: bool, estimator: bool) -> Vec<Param> {
    let s = Setup::default();
    let set = if iandi { set_params() } else { Vec::new() };
    let hat: &[f64] = if estimator { &s.theta_hat0 } else { &[] };
    design_params::<WingRock>(set, &s.theta, &s.x0, hat)
}

/// The set-up under `v` (θ, x(0), θ̂(0); `base` where `v` has none).
pub fn setup(base: Setup, v: &Values) -> Setup {
    Setup {
        theta: v.apply(Flag::Theta, &WingRock::ESTIMATE_NAMES, base.theta),
        x0: v.apply(Flag::X0, &WingRock::STATE_NAMES, base.x0),
        theta_hat0: v.apply(Flag::ThetaHat, &WingRock::THETA_HAT_NAMES, base.theta_hat0),
        ..base
    }
}

/// The scenarios; `iandi` is the default.
pub fn scenarios() -> Vec<Scenario> {
    let base = Setup::default();
    let on = move |run: &Run, v: &Values| setup(base.with_run(*run), v);
    let fig = base.run;
    vec![
        Scenario::with_params(
            "iandi",
            "I&I design (21)-(24), x(0) = (0.4, 0, 0), theta_hat(0) = 0, 10 s",
            fig,
            params(true, true),
            move |run, v| sim::iandi(&design(v), &on(run, v)),
        ),
        Scenario::with_params(
            "full-info",
            "full-information feedback linearisation with the true theta",
            fig,
            params(false, false),
            move |run, v| sim::full_information(&FullInformation::default(), &on(run, v)),
        ),
        Scenario::with_params(
            "backstepping",
            "adaptive backstepping with tuning functions (c = 4, 6, 5; Gamma = I)",
            fig,
            params(false, true),
            move |run, v| sim::backstepping(&BacksteppingLoop::default(), &on(run, v)),
        ),
        Scenario::with_params(
            "uncontrolled",
            "u = 0: the wing-rock limit cycle, 60 s",
            fig.until(60.0),
            params(false, false),
            move |run, v| sim::uncontrolled(&on(run, v)),
        ),
        Scenario::with_params(
            "compare",
            "I&I, full-information and backstepping side by side (prefixes ii_, fi_, ab_)",
            fig,
            params(true, true),
            move |run, v| merged(&three_runs_with(&design(v), &on(run, v))?),
        ),
    ]
}

/// The three controlled runs of Figs. 1–2 (I&I, full information, backstepping).
pub fn three_runs(setup: &Setup) -> Result<[Recording; 3], SimError> {
    three_runs_with(&WingRock::default(), setup)
}

/// [`three_runs`] with the I&I design `ii`.
pub fn three_runs_with(ii: &WingRock, setup: &Setup) -> Result<[Recording; 3], SimError> {
    Ok([
        sim::iandi(ii, setup)?,
        sim::full_information(&FullInformation::default(), setup)?,
        sim::backstepping(&BacksteppingLoop::default(), setup)?,
    ])
}

fn merged(runs: &[Recording; 3]) -> Result<Recording, SimError> {
    let base = Recording::new(&[]);
    let r = base.merge(&runs[0].select(&[ch::T])?)?;
    let r = r.merge_prefixed(&runs[0], "ii_")?;
    let r = r.merge_prefixed(&runs[1], "fi_")?;
    Ok(r.merge_prefixed(&runs[2], "ab_")?)
}

/// The sweep of `iandi sweep wing-rock`: [`monte_carlo`].
pub const SWEEP: Sweep = Sweep::new(
    "x1(0), x2(0) and each theta_i; I&I, full information and backstepping per draw",
    set_params,
    monte_carlo_part,
);

/// One run of the throughput sweep (`benches/paper.rs`, `examples/sweep_lanes.rs`):
/// the I&I closed loop with each θ_i scaled by `1 + U(−0.2, 0.2)`, and its initial
/// state `x1(0) ∈ [−0.6, 0.6]`, `x2(0) ∈ [−0.5, 0.5]`, the rest zero.
pub fn throughput_run(rng: &mut Rng) -> (super::WingRockLoop, [f64; 8]) {
    let s = draw(rng);
    let x0 = [s.x0[0], s.x0[1], s.x0[2], 0.0, 0.0, 0.0, 0.0, 0.0];
    (WingRock::default().closed_loop(s.theta), x0)
}

/// One Monte-Carlo draw: `x1(0) ∈ [−0.6, 0.6]`, `x2(0) ∈ [−0.5, 0.5]`,
/// `x3(0) = 0`, and each nonzero θ_i scaled by `1 + U(−0.2, 0.2)`.
pub fn draw(rng: &mut Rng) -> Setup {
    let mut theta = THETA;
    for th in theta.iter_mut() {
        *th *= 1.0 + rng.range(-0.2, 0.2);
    }
    let x0 = [rng.range(-0.6, 0.6), rng.range(-0.5, 0.5), 0.0];
    Setup {
        x0,
        theta,
        dt: 2e-3,
        ..Setup::default()
    }
}

/// Metrics of a sweep run, with a settling band of 0.008 rad (2 % of 0.4 rad)
/// for every draw so that runs are comparable.
fn sweep_metrics(rec: &Recording) -> [f64; 4] {
    let (Ok(t), Ok(x1), Ok(u)) = (rec.require(ch::T), rec.require(ch::X1), rec.require(ch::U))
    else {
        return [f64::NAN; 4];
    };
    let m = iandi_runtime::metrics::settling_time(t, x1, 0.0, 0.02 * 0.4)
        .ok()
        .flatten();
    [
        m.unwrap_or(f64::NAN),
        iandi_runtime::metrics::peak_abs(t, u).unwrap_or(f64::NAN),
        iandi_runtime::metrics::ise(t, x1).unwrap_or(f64::NAN),
        x1.last().map_or(f64::NAN, |v| v.abs()),
    ]
}

/// Monte-Carlo sweep over initial conditions and θ (see [`draw`]), all three
/// controllers per draw, in parallel (the runtime's `sweep`: run `i` draws
/// from `Rng::for_run(seed, i)`). `runs = 0` returns the empty table at once.
pub fn monte_carlo(runs: usize, seed: u64, progress: bool) -> Result<SweepOut, SimError> {
    let opts = SweepOptions {
        runs,
        seed,
        progress,
    };
    monte_carlo_part(&opts, &SweepPart::all(&set_params()))
}

/// The runs of `part.shard` of [`monte_carlo`], the I&I design's gains from
/// `part.values` (run `i`'s, see [`PerRun::values`](crate::contract::PerRun::values)).
pub fn monte_carlo_part(o: &SweepOptions, part: &SweepPart) -> Result<SweepOut, SimError> {
    let (runs, seed) = (o.runs, o.seed);
    let mut metrics = vec!["x1_0".to_string(), "x2_0".to_string()];
    for c in ["ii", "fi", "ab"] {
        for m in ["settling_s", "peak_u", "ise_x1", "final_abs_x1"] {
            metrics.push(format!("{c}_{m}"));
        }
    }
    let names: Vec<&str> = metrics.iter().map(String::as_str).collect();
    let indices = part.shard.indices(runs);
    let first = indices.start;
    let report = run_indices(
        indices,
        seed,
        |i, rng| {
            let s = draw(rng);
            let ii = design(&part.values.values(seed, i).0);
            let mut row = vec![s.x0[0], s.x0[1]];
            for r in three_runs_with(&ii, &s)?.iter() {
                row.extend_from_slice(&sweep_metrics(r));
            }
            Ok(row)
        },
        &names,
        o.progress,
    );
    let failed = report.len() - report.n_ok();
    let elapsed = report.elapsed.as_secs_f64();
    let description = format!(
        "{runs} runs (seed {seed}, {failed} failed: rows of NaN): x1(0) ~ U(-0.6, 0.6), x2(0) ~ U(-0.5, 0.5), \
         each theta_i x (1 + U(-0.2, 0.2)); I&I (ii), full information (fi), adaptive backstepping (ab); \
         settling band 0.008 rad; {elapsed:.2} s wall time"
    );
    Ok(SweepOut::from_report(metrics, report, first, description))
}
