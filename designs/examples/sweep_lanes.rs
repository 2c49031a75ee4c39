//! The wing-rock sweep of `benches/paper.rs` (10 s runs at rtol 1e-8, θ within ±20 %,
//! random x(0)) on one thread: `sweep` over `solve` against `sweep_solve` (the runs
//! side by side on lanes), interleaved, with the time per run of each round.
//!
//! `RAYON_NUM_THREADS=1 cargo run --release -p iandi-designs --example sweep_lanes -- 3000`
//! (add `RUSTFLAGS="-C target-cpu=native"` for four lanes on AVX). Under
//! `valgrind --tool=callgrind`, pass `plain N` or `lanes N` to run one of the two.

use iandi_designs::wing_rock::scenarios::throughput_run as draw;
use iandi_runtime::{solve, sweep, sweep_solve, Dopri5, SweepReport, SWEEP_LANES};
use std::time::Instant;

fn run(lanes: bool, n: usize) -> SweepReport {
    let m = Dopri5::new(1e-8, 1e-10);
    if lanes {
        sweep_solve(
            n,
            7,
            0.0,
            10.0,
            &m,
            |_i, rng| Ok(draw(rng)),
            |_i, _sys, s| Ok(vec![s.x[0].abs()]),
            &["final_abs_x1"],
            false,
        )
    } else {
        sweep(
            n,
            7,
            |_i, rng| {
                let (sys, x0) = draw(rng);
                let s = solve(&sys, 0.0, x0, 10.0, &m, |_, _| {})?;
                Ok(vec![s.x[0].abs()])
            },
            &["final_abs_x1"],
            false,
        )
    }
}

/// Microseconds per run of one sweep of `n` runs.
fn timed(lanes: bool, n: usize) -> f64 {
    let t = Instant::now();
    let r = run(lanes, n);
    assert_eq!(r.n_ok(), n);
    t.elapsed().as_secs_f64() / n as f64 * 1e6
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [mode, n] => {
            let n: usize = n.parse().expect("a number of runs");
            println!("{mode}: {:.1} µs/run", timed(mode == "lanes", n));
        }
        _ => {
            let n: usize = args
                .first()
                .map_or(3000, |a| a.parse().expect("a number of runs"));
            assert_eq!(
                run(false, 64).to_csv_string(),
                run(true, 64).to_csv_string()
            );
            println!("{SWEEP_LANES} lanes; µs per run, {n} runs per sweep:");
            for round in 1..=3 {
                let (a, b) = (timed(false, n), timed(true, n));
                println!(
                    "round {round}: sweep over solve {a:.1}, sweep_solve {b:.1}, ratio {:.3}",
                    b / a
                );
            }
        }
    }
}
