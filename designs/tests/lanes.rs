//! Every generated closed loop is a `LaneSystem` whose lanes compute, bit for bit,
//! what its `OdeSystem::rhs` computes for each run alone: random parameters,
//! states, times and references per lane, with exact zeros mixed in (where
//! `sign`, `abs` and the branches of `sat` and `ite` turn), on 1, 2, 4 and 8
//! lanes. And a wing-rock `sweep_solve` equals `sweep` over `solve`.

use iandi_designs::boost::{Boost, BoostTarget};
use iandi_designs::example1::{Example1, Example1Target};
use iandi_designs::flight::airspeed::{AirspeedCubic, AirspeedLinear};
use iandi_designs::flight::attitude::Attitude;
use iandi_designs::flight::guidance::{ArcGuidance, LineGuidance};
use iandi_designs::scaling::{BetaAlongX1, BetaX1, BetaX2, NoAdaptation, ScaledDesign};
use iandi_designs::visual_servo::{VisualServo, VisualServoTarget};
use iandi_designs::wing_rock::scenarios::throughput_run;
use iandi_designs::wing_rock::{WingRock, WingRockTarget};
use iandi_runtime::{
    solve, sweep, sweep_solve, Dopri5, LaneSystem, Lanes, Pair54, Rk54, Rng, Solution, Tsit5,
};

/// A value for a random test point: mostly in ±2, sometimes exactly 0 or ±1.
fn value(rng: &mut Rng) -> f64 {
    match (rng.range(0.0, 1.0) * 10.0) as u32 {
        0 => 0.0,
        1 => 1.0,
        2 => -1.0,
        _ => rng.range(-2.0, 2.0),
    }
}

/// Equal as bits, or both NaN.
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// `W` runs made by `make`, at 300 random points: lane `l` of `rhs_lanes` equals
/// `runs[l].rhs(..)` bit for bit.
fn lanes_agree<const W: usize, const N: usize, S: LaneSystem<N>>(
    name: &str,
    make: &impl Fn(&mut Rng) -> S,
) {
    let mut rng = Rng::for_run(17, W as u64);
    for trial in 0..300 {
        let owned: [S; W] = core::array::from_fn(|_| make(&mut rng));
        let runs: [&S; W] = core::array::from_fn(|l| &owned[l]);
        let params = S::lane_params(runs);
        let x: [[f64; N]; W] = core::array::from_fn(|_| core::array::from_fn(|_| value(&mut rng)));
        let t: [f64; W] = core::array::from_fn(|_| rng.range(0.0, 10.0));
        let xl: [Lanes<W>; N] = core::array::from_fn(|i| Lanes(core::array::from_fn(|l| x[l][i])));
        let got = S::rhs_lanes(&params, runs, Lanes(t), &xl);
        for l in 0..W {
            let mut want = [0.0; N];
            owned[l].rhs(t[l], &x[l], &mut want);
            for i in 0..N {
                assert!(
                    same(got[i].0[l], want[i]),
                    "{name}, {W} lanes, point {trial}, lane {l}, entry {i}: lanes {} against {}",
                    got[i].0[l],
                    want[i]
                );
            }
        }
    }
}

/// [`lanes_agree`] on 1, 2, 4 and 8 lanes.
fn check<const N: usize, S: LaneSystem<N>>(name: &str, make: impl Fn(&mut Rng) -> S) {
    lanes_agree::<1, N, S>(name, &make);
    lanes_agree::<2, N, S>(name, &make);
    lanes_agree::<4, N, S>(name, &make);
    lanes_agree::<8, N, S>(name, &make);
}

/// θ of each entry in ±2 (exact zeros mixed in).
fn theta<const Q: usize>(rng: &mut Rng) -> [f64; Q] {
    core::array::from_fn(|_| value(rng))
}

/// The design's default gains, each scaled by a factor in [0.5, 1.5] per run
/// (so lanes differ in every parameter, not only in θ).
macro_rules! drawn {
    ($ty:ty, $rng:expr, $($field:ident),*) => {{
        let mut d = <$ty>::default();
        $( d.$field *= $rng.range(0.5, 1.5); )*
        d
    }};
}

#[test]
fn every_paper_closed_loop_computes_on_lanes_what_it_computes_alone() {
    check("Example1", |r| drawn!(Example1, r, k).closed_loop(theta(r)));
    check("Example1Target", |r| {
        Example1Target::default().closed_loop(theta(r))
    });
    check("WingRock", |r| {
        drawn!(WingRock, r, k1, k2, gamma, lambda, eps, tau).closed_loop(theta(r))
    });
    check("WingRockTarget", |r| {
        WingRockTarget::default().closed_loop(theta(r))
    });
    check("VisualServo", |r| {
        VisualServo::default().closed_loop(theta(r))
    });
    check("VisualServoTarget", |r| {
        VisualServoTarget::default().closed_loop(theta(r))
    });
    check("Boost", |r| {
        let v = r.range(20.0, 60.0);
        Boost::default()
            .closed_loop(theta(r))
            .with_reference(move |_t: f64| [v])
    });
    check("BoostTarget", |r| {
        let v = r.range(20.0, 60.0);
        BoostTarget::default()
            .closed_loop(theta(r))
            .with_reference(move |_t: f64| [v])
    });
    check("AirspeedCubic", |r| {
        AirspeedCubic::default().closed_loop(theta(r))
    });
    check("AirspeedLinear", |r| {
        AirspeedLinear::default().closed_loop(theta(r))
    });
    check("Attitude", |r| Attitude::default().closed_loop(theta(r)));
    check("BetaX1", |r| BetaX1::default().closed_loop(theta(r)));
    check("BetaX2", |r| BetaX2::default().closed_loop(theta(r)));
    check("BetaAlongX1", |r| {
        BetaAlongX1::default().closed_loop(theta(r))
    });
    check("NoAdaptation", |r| {
        NoAdaptation::default().closed_loop(theta(r))
    });
    check("ScaledDesign", |r| {
        ScaledDesign::default().closed_loop(theta(r))
    });
}

#[test]
fn closed_loops_with_references_read_each_lanes_reference_at_its_own_time() {
    // each run's reference depends on its own drawn offset and on t
    check("LineGuidance", |r| {
        let off = r.range(-1.0, 1.0);
        LineGuidance::default()
            .closed_loop(theta(r))
            .with_reference(move |t: f64| [1.0 + off, -0.5, off * t, 100.0 + t, 25.0, 24.0 + off])
    });
    check("ArcGuidance", |r| {
        let off = r.range(-1.0, 1.0);
        ArcGuidance::default()
            .closed_loop(theta(r))
            .with_reference(move |t: f64| [off, 2.0, 150.0 + off, 100.0 - t, 25.0, 24.0, 1.0])
    });
}

/// `sweep_solve` of `n` runs of the throughput sweep on `method` against `sweep` over
/// `solve`: the same CSV (final state and step statistics of every run).
fn sweep_agrees<P: Pair54 + Sync>(n: usize, seed: u64, method: &Rk54<P>) {
    let names = ["x1", "x2", "steps", "rejected"];
    let metrics = |s: &Solution<[f64; 8]>| {
        vec![
            s.x[0],
            s.x[1],
            s.stats.steps as f64,
            s.stats.rejected as f64,
        ]
    };
    let lanes = sweep_solve(
        n,
        seed,
        0.0,
        10.0,
        method,
        |_i, rng| Ok(throughput_run(rng)),
        |_i, _sys, s| Ok(metrics(s)),
        &names,
        false,
    );
    let lone = sweep(
        n,
        seed,
        |_i, rng| {
            let (sys, x0) = throughput_run(rng);
            Ok(metrics(&solve(&sys, 0.0, x0, 10.0, method, |_, _| {})?))
        },
        &names,
        false,
    );
    assert_eq!(lanes.n_ok(), n);
    assert_eq!(lanes.to_csv_string(), lone.to_csv_string());
}

#[test]
fn a_wing_rock_sweep_on_lanes_is_the_sweep_of_lone_runs() {
    sweep_agrees(70, 3, &Dopri5::new(1e-8, 1e-10));
    sweep_agrees(33, 4, &Tsit5::new(1e-6, 1e-9));
}
