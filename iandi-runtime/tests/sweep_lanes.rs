//! `sweep_solve` (runs stepped side by side on lanes) gives what `sweep` over
//! `solve` gives, bit for bit: the same final states, step statistics and failures,
//! whatever order the runs end in.

use iandi_runtime::{
    solve, sweep, sweep_solve, Dopri5, LaneSystem, Lanes, OdeSystem, Pair54, Rk54, Rng, SimError,
    Solution, Tsit5,
};

/// A damped oscillator with a drawn stiffness, an optional blow-up `ẋ += c·x³` (the
/// runs with `c > 0` and a large x(0) end in a step-size underflow, or in non-finite
/// trials where the rhs is NaN beyond `nan_above`), and a plant check that
/// fails after the time `limit`. Runs differ in length, so the lanes refill in an irregular order.
struct Osc {
    k: f64,
    cubic: f64,
    limit: f64,
    nan_above: f64,
}
impl OdeSystem for Osc {
    type State = [f64; 2];
    fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
        *dx = [
            x[1],
            -self.k * x[0] - 0.2 * x[1] + self.cubic * x[0] * x[0] * x[0],
        ];
        if x[0].abs() > self.nan_above {
            dx[1] = f64::NAN;
        }
    }
    fn check(&self, t: f64, _x: &[f64; 2]) -> Result<(), String> {
        if t > self.limit {
            Err(format!("past {}", self.limit))
        } else {
            Ok(())
        }
    }
}

/// `Osc`'s parameters on lanes.
struct OscLanes<const W: usize> {
    k: Lanes<W>,
    cubic: Lanes<W>,
    nan_above: Lanes<W>,
}

/// The same right-hand side written on `Lanes`, the NaN branch lane by lane.
impl LaneSystem<2> for Osc {
    type Params<const W: usize> = OscLanes<W>;
    fn lane_params<const W: usize>(runs: [&Self; W]) -> OscLanes<W> {
        OscLanes {
            k: Lanes::from_fn(|l| runs[l].k),
            cubic: Lanes::from_fn(|l| runs[l].cubic),
            nan_above: Lanes::from_fn(|l| runs[l].nan_above),
        }
    }
    fn rhs_lanes<const W: usize>(
        p: &OscLanes<W>,
        _runs: [&Self; W],
        _t: Lanes<W>,
        x: &[Lanes<W>; 2],
    ) -> [Lanes<W>; 2] {
        let d1 = -p.k * x[0] - Lanes::splat(0.2) * x[1] + p.cubic * x[0] * x[0] * x[0];
        let nan = Lanes::splat(f64::NAN);
        [x[1], p.nan_above.ite_lt(x[0].abs(), nan, d1)]
    }
}

/// Run `i`'s system and x(0); every 17th run fails in its setup.
fn setup(i: usize, rng: &mut Rng) -> Result<(Osc, [f64; 2]), SimError> {
    let k = rng.range(0.5, 400.0);
    let mut x0 = rng.gaussian(0.0, 1.0);
    let cubic = if i % 11 == 4 { 50.0 } else { 0.0 };
    if cubic > 0.0 {
        x0 = 3.0;
    }
    let limit = if i % 13 == 6 { 1.5 } else { f64::INFINITY };
    if i % 17 == 3 {
        return Err(SimError::InvalidTolerance {
            rtol: -1.0,
            atol: 0.0,
        });
    }
    let nan_above = if i % 22 == 4 { 1e6 } else { f64::INFINITY };
    Ok((
        Osc {
            k,
            cubic,
            limit,
            nan_above,
        },
        [x0, 0.0],
    ))
}

/// The metrics: the final state, the step statistics; every 23rd run returns one too few.
fn finish(i: usize, sys: &Osc, s: &Solution<[f64; 2]>) -> Result<Vec<f64>, SimError> {
    let mut v = vec![
        sys.k,
        s.x[0],
        s.x[1],
        s.t,
        s.stats.steps as f64,
        s.stats.accepted as f64,
        s.stats.rejected as f64,
        s.stats.rhs_evals as f64,
    ];
    if i % 23 == 5 {
        v.pop();
    }
    Ok(v)
}

const NAMES: [&str; 8] = [
    "k",
    "x0",
    "x1",
    "t",
    "steps",
    "accepted",
    "rejected",
    "rhs_evals",
];

/// The same sweep, one run at a time through `solve`.
fn plain<P: Pair54 + Sync>(n: usize, t0: f64, t1: f64, m: &Rk54<P>) -> String {
    sweep(
        n,
        5,
        |i, rng| {
            let (sys, x0) = setup(i, rng)?;
            let s = solve(&sys, t0, x0, t1, m, |_, _| {})?;
            finish(i, &sys, &s)
        },
        &NAMES,
        false,
    )
    .to_csv_string()
}

fn lanes<P: Pair54 + Sync>(n: usize, t0: f64, t1: f64, m: &Rk54<P>) -> String {
    sweep_solve(n, 5, t0, t1, m, setup, finish, &NAMES, false).to_csv_string()
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

#[test]
fn lanes_match_lone_runs_bit_for_bit_with_failures() {
    let m = Dopri5::new(1e-7, 1e-9);
    let want = plain(200, 0.0, 3.0, &m);
    // the sweep exercises every ending: success, setup error, wrong width, plant check,
    // non-finite trials
    for needle in [
        "invalid tolerances",
        "returned 7 metrics",
        "past 1.5",
        "step size underflow",
        "state left the finite numbers",
    ] {
        assert!(
            want.contains(needle),
            "no run ends with {needle:?}:\n{want}"
        );
    }
    for threads in [1, 2] {
        assert_eq!(pool(threads).install(|| lanes(200, 0.0, 3.0, &m)), want);
    }
    let t = Tsit5::new(1e-6, 1e-8);
    assert_eq!(lanes(200, 0.0, 3.0, &t), plain(200, 0.0, 3.0, &t));
}

#[test]
fn lanes_match_lone_runs_on_step_budgets_and_odd_spans() {
    // a budget some runs exhaust (the stiff ones), others not
    let m = Dopri5::new(1e-8, 1e-10).with_max_steps(60);
    let want = plain(90, 0.0, 2.0, &m);
    assert!(want.contains("maximum number of steps"), "{want}");
    assert_eq!(lanes(90, 0.0, 2.0, &m), want);
    // an empty span, an invalid one, a start away from zero, no runs, one run
    let m = Dopri5::new(1e-8, 1e-10);
    for (n, t0, t1) in [
        (20, 1.0, 1.0),
        (20, 1.0, 0.5),
        (20, -2.0, 1.0),
        (0, 0.0, 1.0),
        (1, 0.0, 1.0),
    ] {
        assert_eq!(
            lanes(n, t0, t1, &m),
            plain(n, t0, t1, &m),
            "{n} runs on [{t0}, {t1}]"
        );
    }
}
