//! Generated controllers against hand-written Rust for the same laws (issue #8).
//!
//! Every group times the generated code (`design!` expansions in `iandi-designs`)
//! and an independent hand-written implementation of the paper's equations in the
//! same run, so the ratio is what matters. The hand-written wing-rock and boost
//! baselines live in `bench/handwritten/src` (dependency-free modules, written from
//! the paper, shared with the peer comparison of `bench/peers`); Example 1 and the
//! visual servo baselines are written below.
//!
//! Run: `cargo bench --bench paper` (or `-- wing_rock` for one group).

mod common;

use common::{points, rhs_sum};
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use iandi_designs::boost::Boost;
use iandi_designs::example1::Example1;
use iandi_designs::visual_servo::VisualServo;
use iandi_designs::wing_rock::scenarios::throughput_run;
use iandi_designs::wing_rock::WingRock;
use iandi_runtime::{solve, Dop853, Dopri5, Method, OdeSystem, Tsit5};

#[path = "../bench/handwritten/src/wing_rock.rs"]
#[allow(dead_code)]
mod wing_rock_hand;

#[path = "../bench/handwritten/src/boost.rs"]
#[allow(dead_code)]
mod boost_hand;

use boost_hand::BoostHand;
use wing_rock_hand::{WingRockHand, THETA_TRUE};

/// A throughput group `$name` timing [`rhs_sum`] over `$pts` for each
/// `"label" => system` (a macro, not a function over `&dyn OdeSystem`, so that
/// every system's rhs stays statically dispatched as in its own loop).
macro_rules! rhs_group {
    ($c:expr, $name:expr, $pts:expr, { $($label:literal => $sys:expr),* $(,)? }) => {{
        let mut g = $c.benchmark_group($name);
        g.throughput(Throughput::Elements($pts.len() as u64));
        $(g.bench_function($label, |bch| bch.iter(|| rhs_sum(&$sys, &$pts)));)*
        g.finish();
    }};
}

fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den.max(1e-300)).sqrt()
}

// ---------------------------------------------------------------- wing rock

struct WingRockHandLoop(WingRockHand);
impl OdeSystem for WingRockHandLoop {
    type State = [f64; 8];
    #[inline]
    fn rhs(&self, _t: f64, x: &[f64; 8], dx: &mut [f64; 8]) {
        *dx = self.0.closed_loop_rhs(x, &THETA_TRUE);
    }
}

fn wing_rock(c: &mut Criterion) {
    let gen = WingRock::default();
    let gen_loop = gen.closed_loop(THETA_TRUE);
    let hand = WingRockHand::default();
    let hand_loop = WingRockHandLoop(hand);
    let pts = points(256, &[0.5, 1.0, 5.0, 20.0, 20.0, 5.0, 5.0, 1.0], 1);
    // Same numbers before timing: a faster wrong rhs is no result.
    for p in &pts {
        let mut a = [0.0; 8];
        let mut b = [0.0; 8];
        gen_loop.rhs(0.0, p, &mut a);
        hand_loop.rhs(0.0, p, &mut b);
        assert!(
            rel_err(&a, &b) < 1e-12,
            "generated and hand-written rhs differ at {p:?}"
        );
    }

    let mut g = c.benchmark_group("wing_rock/control_update");
    g.throughput(Throughput::Elements(pts.len() as u64));
    g.bench_function("generated", |bch| {
        bch.iter(|| {
            let mut acc = 0.0;
            for p in &pts {
                let y = [p[0], p[1], p[2]];
                let th = [p[3], p[4], p[5], p[6], p[7]];
                let u = gen.control(black_box(&y), black_box(&th), &[]);
                let w = gen.update(&y, &th, &u, &[]);
                acc += u[0] + w[0] + w[1] + w[2] + w[3] + w[4];
            }
            acc
        })
    });
    g.bench_function("hand-written", |bch| {
        bch.iter(|| {
            let mut acc = 0.0;
            for p in &pts {
                let y = [p[0], p[1], p[2]];
                let th = [p[3], p[4], p[5], p[6], p[7]];
                let (u, w) = hand.control_update(black_box(&y), black_box(&th));
                acc += u + w[0] + w[1] + w[2] + w[3] + w[4];
            }
            acc
        })
    });
    g.finish();

    rhs_group!(c, "wing_rock/closed_loop_rhs", pts, {
        "generated" => gen_loop,
        "hand-written" => hand_loop,
    });

    let x0 = [0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let method = Dopri5::new(1e-8, 1e-10);
    let mut g = c.benchmark_group("wing_rock/simulate_10s_rtol1e-8");
    g.bench_function("generated", |bch| {
        bch.iter(|| solve(black_box(&gen_loop), 0.0, x0, 10.0, &method, |_, _| {}).map(|s| s.x[0]))
    });
    g.bench_function("hand-written", |bch| {
        bch.iter(|| solve(black_box(&hand_loop), 0.0, x0, 10.0, &method, |_, _| {}).map(|s| s.x[0]))
    });
    // The same run on Tsit5 (same controller and error norm, other coefficients).
    let tsit5 = Tsit5::new(1e-8, 1e-10);
    g.bench_function("generated-tsit5", |bch| {
        bch.iter(|| solve(black_box(&gen_loop), 0.0, x0, 10.0, &tsit5, |_, _| {}).map(|s| s.x[0]))
    });
    g.bench_function("hand-written-tsit5", |bch| {
        bch.iter(|| solve(black_box(&hand_loop), 0.0, x0, 10.0, &tsit5, |_, _| {}).map(|s| s.x[0]))
    });
    // Dop853 (order 8) at the same tolerances; only the final state is read, so without
    // its dense output.
    let dop853 = Dop853::new(1e-8, 1e-10).without_dense_output();
    g.bench_function("generated-dop853", |bch| {
        bch.iter(|| solve(black_box(&gen_loop), 0.0, x0, 10.0, &dop853, |_, _| {}).map(|s| s.x[0]))
    });
    g.bench_function("hand-written-dop853", |bch| {
        bch.iter(|| solve(black_box(&hand_loop), 0.0, x0, 10.0, &dop853, |_, _| {}).map(|s| s.x[0]))
    });
    g.finish();
}

// ------------------------------------------------------------------- boost

/// The generated closed loop orders its state `[y, il, E_hat, il_hat]`; the
/// hand-written one `[il, y, theta_hat_1, theta_hat_2]`.
struct BoostHandLoop(BoostHand, f64, f64);
impl OdeSystem for BoostHandLoop {
    type State = [f64; 4];
    #[inline]
    fn rhs(&self, _t: f64, x: &[f64; 4], dx: &mut [f64; 4]) {
        let h = self
            .0
            .closed_loop_rhs(&[x[1], x[0], x[2], x[3]], self.1, self.2);
        *dx = [h[1], h[0], h[2], h[3]];
    }
}

fn boost(c: &mut Criterion) {
    let e = 10.0;
    // Reference as a closure (inlined, like the hand-written constant); the `fn`-pointer
    // form (the loop's default field type) is timed as its own row.
    let mut gen_fn_loop = Boost::default().closed_loop([e, 0.0]);
    gen_fn_loop.reference = |_t| [15.0];
    let gen_loop = gen_fn_loop.with_reference(|_t| [15.0]);
    let hand_loop = BoostHandLoop(BoostHand::default(), e, 15.0);
    let pts: Vec<[f64; 4]> = points(256, &[10.0, 1.0, 4.0, 4.0], 2)
        .into_iter()
        .map(|p| [15.0 + p[0], 1.5 + p[1], p[2], p[3]])
        .collect();
    for p in &pts {
        let mut a = [0.0; 4];
        let mut b = [0.0; 4];
        gen_loop.rhs(0.0, p, &mut a);
        hand_loop.rhs(0.0, p, &mut b);
        assert!(
            rel_err(&a, &b) < 1e-12,
            "boost rhs differ at {p:?}: {a:?} vs {b:?}"
        );
        gen_fn_loop.rhs(0.0, p, &mut b);
        assert_eq!(
            a, b,
            "boost loop with closure and fn reference differ at {p:?}"
        );
    }
    rhs_group!(c, "boost/closed_loop_rhs", pts, {
        "generated" => gen_loop,
        "hand-written" => hand_loop,
        "generated-fn-reference" => gen_fn_loop,
    });

    let x0 = [0.0, 0.0, 0.0, 0.0];
    let method = Dopri5::new(1e-8, 1e-10);
    let mut g = c.benchmark_group("boost/simulate_40ms_averaged_rtol1e-8");
    g.bench_function("generated", |bch| {
        bch.iter(|| solve(black_box(&gen_loop), 0.0, x0, 0.04, &method, |_, _| {}).map(|s| s.x[0]))
    });
    g.bench_function("hand-written", |bch| {
        bch.iter(|| solve(black_box(&hand_loop), 0.0, x0, 0.04, &method, |_, _| {}).map(|s| s.x[0]))
    });
    g.finish();
}

// --------------------------------------------------------------- example 1

/// Example 1 by hand from (14), (17)-(19): u = -kx - (θ̂ + γx³/3)x², w = γkx³.
struct Example1Hand {
    k: f64,
    gamma: f64,
    theta: f64,
}
impl OdeSystem for Example1Hand {
    type State = [f64; 2];
    #[inline]
    fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
        let (xx, th) = (x[0], x[1]);
        let x2 = xx * xx;
        let u = -self.k * xx - (th + self.gamma * x2 * xx / 3.0) * x2;
        *dx = [self.theta * x2 + u, self.gamma * self.k * x2 * xx];
    }
}

// ------------------------------------------------------------ visual servo

/// Visual servo (26)-(27) by hand: s = x - x* - x*', u = -e^{-J(θ̂+|s|²/2)} s / a_m,
/// θ̂' = sᵀ(s + x*' + x*''), plant ẋ = a e^{Jθ} u.
#[derive(Clone, Copy)]
struct VisualServoHand {
    a_m: f64,
    a: f64,
    theta: f64,
    r: [f64; 6],
}
impl VisualServoHand {
    /// The closed-loop rhs at reference `r`.
    #[inline]
    fn laws(&self, x: &[f64; 3], r: &[f64; 6]) -> [f64; 3] {
        let s = [x[0] - r[0] - r[2], x[1] - r[1] - r[3]];
        let est = x[2] + 0.5 * (s[0] * s[0] + s[1] * s[1]);
        let (se, ce) = est.sin_cos();
        // e^{-J est} s = [c s0 + s s1, -s s0 + c s1]
        let u = [
            -(ce * s[0] + se * s[1]) / self.a_m,
            -(-se * s[0] + ce * s[1]) / self.a_m,
        ];
        let (st, ct) = self.theta.sin_cos();
        let w = s[0] * (s[0] + r[2] + r[4]) + s[1] * (s[1] + r[3] + r[5]);
        [
            self.a * (ct * u[0] - st * u[1]),
            self.a * (st * u[0] + ct * u[1]),
            w,
        ]
    }
}
impl OdeSystem for VisualServoHand {
    type State = [f64; 3];
    #[inline]
    fn rhs(&self, _t: f64, x: &[f64; 3], dx: &mut [f64; 3]) {
        *dx = self.laws(x, &self.r);
    }
}

/// The same hand-written laws, reading the reference through a `fn` pointer per
/// evaluation as the generated `VisualServoLoop` must (its `reference` field): the
/// like-for-like baseline of the generated loop row.
struct VisualServoHandFnRef {
    hand: VisualServoHand,
    reference: fn(f64) -> [f64; 6],
}
impl OdeSystem for VisualServoHandFnRef {
    type State = [f64; 3];
    #[inline]
    fn rhs(&self, t: f64, x: &[f64; 3], dx: &mut [f64; 3]) {
        let r = (self.reference)(t);
        *dx = self.hand.laws(x, &r);
    }
}

const VS_REF: [f64; 6] = [0.1, 0.1, 0.01, -0.02, 0.003, 0.001];

fn small_designs(c: &mut Criterion) {
    let gen = Example1::default().closed_loop([2.0]);
    let hand = Example1Hand {
        k: 1.0,
        gamma: 1.0,
        theta: 2.0,
    };
    let pts = points(256, &[2.0, 3.0], 3);
    for p in &pts {
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        gen.rhs(0.0, p, &mut a);
        hand.rhs(0.0, p, &mut b);
        assert!(rel_err(&a, &b) < 1e-12, "example1 rhs differ at {p:?}");
    }
    rhs_group!(c, "example1/closed_loop_rhs", pts, {
        "generated" => gen,
        "hand-written" => hand,
    });

    // The loop's reference as a closure (inlined, like the hand-written constant) and,
    // below, as the default `fn` pointer (an indirect call per evaluation).
    let mut gen_fn = VisualServo::default().closed_loop([1.0]);
    gen_fn.uncertain = [0.7];
    gen_fn.reference = |_t| VS_REF;
    let gen = gen_fn.with_reference(|_t| VS_REF);
    let hand = VisualServoHand {
        a_m: 0.5,
        a: 0.7,
        theta: 1.0,
        r: VS_REF,
    };
    let pts = points(256, &[0.5, 0.5, 3.0], 4);
    for p in &pts {
        let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
        gen.rhs(0.0, p, &mut a);
        hand.rhs(0.0, p, &mut b);
        assert!(
            rel_err(&a, &b) < 1e-12,
            "visual servo rhs differ at {p:?}: {a:?} {b:?}"
        );
    }
    // Like with like for the `fn`-pointer form too: the hand-written laws reading the
    // same `fn`-pointer reference (row "hand-written-fn-reference" against
    // "generated-fn-reference").
    let hand_fn = VisualServoHandFnRef {
        hand,
        reference: |_t| VS_REF,
    };
    let design = VisualServo::default();
    for p in &pts {
        let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
        hand_fn.rhs(0.0, p, &mut a);
        hand.rhs(0.0, p, &mut b);
        assert_eq!(a, b, "hand-written rhs with and without the fn reference");
        let m = design.closed_loop_rhs(0.0, p, &gen.theta, &gen.uncertain, &VS_REF);
        gen.rhs(0.0, p, &mut a);
        assert_eq!(m, a, "generated method and loop differ at {p:?}");
        gen_fn.rhs(0.0, p, &mut b);
        assert_eq!(
            a, b,
            "generated loop with closure and fn reference differ at {p:?}"
        );
    }
    rhs_group!(c, "visual_servo/closed_loop_rhs", pts, {
        "generated" => gen,
        "hand-written" => hand,
        "generated-fn-reference" => gen_fn,
        "hand-written-fn-reference" => hand_fn,
    });
}

// ------------------------------------------------------------------- sweep

/// Sweep throughput: `n` 10 s wing-rock I&I runs at rtol 1e-8 with random initial
/// conditions and θ perturbations, in parallel on every core (rayon).
fn sweep(c: &mut Criterion) {
    let mut g = c.benchmark_group("wing_rock/sweep_runs");
    g.sample_size(10);
    let n = 1000usize;
    g.throughput(Throughput::Elements(n as u64));
    g.bench_with_input(BenchmarkId::new("generated", n), &n, |bch, &n| {
        bch.iter(|| black_box(sweep_runs(n, &Dopri5::new(1e-8, 1e-10))))
    });
    // The same runs (same seeds, same draws) on Dop853; only final states are read.
    g.bench_with_input(BenchmarkId::new("generated-dop853", n), &n, |bch, &n| {
        bch.iter(|| {
            black_box(sweep_runs(
                n,
                &Dop853::new(1e-8, 1e-10).without_dense_output(),
            ))
        })
    });
    // The same runs through `sweep_solve`: four runs per thread side by side on
    // lanes (the same results bit for bit, checked here).
    let m = Dopri5::new(1e-8, 1e-10);
    assert_eq!(
        sweep_runs(64, &m).to_csv_string(),
        sweep_runs_lanes(64, &m).to_csv_string()
    );
    g.bench_with_input(BenchmarkId::new("generated-lanes", n), &n, |bch, &n| {
        bch.iter(|| black_box(sweep_runs_lanes(n, &m)))
    });
    // Tsit5 (fewer rhs evaluations at the same tolerances), alone and in lanes.
    let t5 = Tsit5::new(1e-8, 1e-10);
    g.bench_with_input(BenchmarkId::new("generated-tsit5", n), &n, |bch, &n| {
        bch.iter(|| black_box(sweep_runs(n, &t5)))
    });
    g.bench_with_input(
        BenchmarkId::new("generated-tsit5-lanes", n),
        &n,
        |bch, &n| bch.iter(|| black_box(sweep_runs_lanes(n, &t5))),
    );
    g.finish();
}

/// [`sweep_runs`] through `sweep_solve` (runs side by side on lanes).
fn sweep_runs_lanes<P: iandi_runtime::Pair54 + Sync>(
    n: usize,
    method: &iandi_runtime::Rk54<P>,
) -> iandi_runtime::SweepReport {
    iandi_runtime::sweep_solve(
        n,
        7,
        0.0,
        10.0,
        method,
        |_i, rng| Ok(throughput_run(rng)),
        |_i, _sys, s| Ok(vec![s.x[0].abs()]),
        &["final_abs_x1"],
        false,
    )
}

/// `n` 10 s wing-rock runs on `method`: θ within ±20 % of the true values, random x(0).
fn sweep_runs<M: Method + Sync>(n: usize, method: &M) -> iandi_runtime::SweepReport {
    iandi_runtime::sweep(
        n,
        7,
        |_i, rng| {
            let (sys, x0) = throughput_run(rng);
            let s = solve(&sys, 0.0, x0, 10.0, method, |_, _| {})?;
            Ok(vec![s.x[0].abs()])
        },
        &["final_abs_x1"],
        false,
    )
}

criterion_group!(benches, wing_rock, boost, small_designs, sweep);
criterion_main!(benches);
