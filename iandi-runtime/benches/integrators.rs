//! Integrator throughput: `cargo bench -p iandi-runtime --bench integrators`.
//!
//! Prints the step statistics of each case once, then criterion timings;
//! steps/s = accepted steps / time per run.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use iandi_runtime::{
    simulate, solve, solve_dense, Dopri5, Hybrid, OdeSystem, Output, Periodic, Rk4,
};

/// Van der Pol, μ = 1.
struct VdP;
impl OdeSystem for VdP {
    type State = [f64; 2];
    #[inline]
    fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
        dx[0] = x[1];
        dx[1] = (1.0 - x[0] * x[0]) * x[1] - x[0];
    }
}

/// Switched boost converter (C = 94 µF, L = 1.36 mH, R = 120 Ω, E = 10 V) at
/// 20 kHz, duty from a proportional law around the steady duty for 15 V:
/// every period has a turn-on and a turn-off instant.
struct Boost {
    on: bool,
    off_at: Option<f64>,
    clock: Periodic,
}
const C: f64 = 94e-6;
const L: f64 = 1.36e-3;
const R: f64 = 120.0;
const E: f64 = 10.0;
const YREF: f64 = 15.0;
impl OdeSystem for Boost {
    type State = [f64; 2]; // [v_C, i_L]
    #[inline]
    fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
        let (v, i) = (x[0], x[1]);
        if self.on {
            dx[0] = -v / (R * C);
            dx[1] = E / L;
        } else {
            dx[0] = (i - v / R) / C;
            dx[1] = (E - v) / L;
        }
    }
}
impl Hybrid for Boost {
    fn next_event(&self, _t: f64) -> Option<f64> {
        let p = self.clock.next_time();
        Some(self.off_at.map_or(p, |o| o.min(p)))
    }
    fn on_event(&mut self, t: f64, x: &mut [f64; 2]) {
        if self.off_at.is_some_and(|o| o <= t) {
            self.on = false;
            self.off_at = None;
        } else if self.clock.pop_due(t) {
            let d = (1.0 - E / YREF + 0.02 * (YREF - x[0])).clamp(0.05, 0.9);
            self.on = true;
            self.off_at = Some(t + d * self.clock.period());
        }
    }
}

fn boost() -> Boost {
    Boost {
        on: false,
        off_at: None,
        clock: Periodic::new(0.0, 1.0 / 20e3).expect("period"),
    }
}

fn report() {
    let m = Dopri5::new(1e-8, 1e-8);
    let s = solve(&VdP, 0.0, [2.0, 0.0], 10.0, &m, |_, _| {})
        .expect("vdp")
        .stats;
    eprintln!("vdp mu=1 10 s dopri5 rtol=atol=1e-8: {s:?}");
    let s = solve(&VdP, 0.0, [2.0, 0.0], 10.0, &Rk4::new(1e-3), |_, _| {})
        .expect("vdp")
        .stats;
    eprintln!("vdp mu=1 10 s rk4 h=1e-3: {s:?}");
    let mut b = boost();
    let sol = simulate(
        &mut b,
        0.0,
        [0.0, 0.0],
        0.04,
        &Dopri5::new(1e-6, 1e-8),
        |_, _, _| {},
    )
    .expect("boost");
    eprintln!(
        "boost PWM 0.04 s @ 20 kHz dopri5 rtol 1e-6: {:?}, periods {}, final v = {:.3} V",
        sol.stats,
        b.clock.count(),
        sol.x[0]
    );
}

fn benches(c: &mut Criterion) {
    report();
    let m = Dopri5::new(1e-8, 1e-8);
    c.bench_function("dopri5 vdp mu=1 10s rtol 1e-8", |b| {
        b.iter(|| solve(&VdP, 0.0, black_box([2.0, 0.0]), 10.0, &m, |_, _| {}).expect("vdp"))
    });
    c.bench_function("dopri5 vdp mu=1 10s rtol 1e-8 dense 1 ms", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            solve_dense(
                &VdP,
                0.0,
                black_box([2.0, 0.0]),
                10.0,
                &m,
                Output::Every(1e-3),
                |_, x| acc += x[0],
            )
            .expect("vdp");
            acc
        })
    });
    c.bench_function("rk4 vdp mu=1 10s h 1e-3", |b| {
        b.iter(|| {
            solve(
                &VdP,
                0.0,
                black_box([2.0, 0.0]),
                10.0,
                &Rk4::new(1e-3),
                |_, _| {},
            )
            .expect("vdp")
        })
    });
    let mb = Dopri5::new(1e-6, 1e-8);
    c.bench_function("boost pwm 0.04s 20kHz dopri5 rtol 1e-6", |b| {
        b.iter(|| {
            let mut sys = boost();
            simulate(
                &mut sys,
                0.0,
                black_box([0.0, 0.0]),
                0.04,
                &mb,
                |_, _, _| {},
            )
            .expect("boost")
        })
    });
}

criterion_group! {
    name = integrators;
    config = Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = benches
}
criterion_main!(integrators);
