//! The hybrid driver stops exactly at events; sampled and switched systems.

use iandi_runtime::{
    simulate, simulate_dense, Controlled, Dopri5, Hybrid, OdeSystem, Output, Periodic, Rk4,
    Schedule, Scheduled, SimError, Zoh, MAX_EVENTS_PER_INSTANT,
};

/// ẋ = u − x with `u` changed by events; logs the event times it saw.
#[derive(Default)]
struct Logger {
    u: f64,
    schedule: Schedule<f64>,
    fired: Vec<(f64, f64)>,
}
impl OdeSystem for Logger {
    type State = [f64; 1];
    fn rhs(&self, _t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
        dx[0] = self.u - x[0];
    }
}
impl Hybrid for Logger {
    fn next_event(&self, _t: f64) -> Option<f64> {
        self.schedule.next_time()
    }
    fn on_event(&mut self, t: f64, _x: &mut [f64; 1]) {
        if let Some((te, u)) = self.schedule.pop_due(t) {
            self.fired.push((te, t));
            self.u = *u;
        }
    }
}

fn run_logger(events: Vec<(f64, f64)>, method_dopri: bool) -> (Logger, Vec<f64>, f64) {
    let mut sys = Logger {
        schedule: Schedule::new(events).unwrap(),
        ..Default::default()
    };
    let mut ts = Vec::new();
    let sol = if method_dopri {
        simulate(
            &mut sys,
            0.0,
            [0.0],
            1.0,
            &Dopri5::new(1e-10, 1e-12),
            |_, t, _| ts.push(t),
        )
    } else {
        simulate(&mut sys, 0.0, [0.0], 1.0, &Rk4::new(0.07), |_, t, _| {
            ts.push(t)
        })
    }
    .unwrap();
    (sys, ts, sol.x[0])
}

#[test]
fn events_fire_exactly_and_are_never_stepped_across() {
    // Two events at the same instant, one at t0, one at t_end, one before t0.
    let events = vec![
        (0.3, 2.0),
        (1.0, 5.0),
        (0.3, 3.0),
        (0.0, 1.0),
        (-1.0, 0.5),
        (0.7, 0.0),
    ];
    for dopri in [true, false] {
        let (sys, ts, x_end) = run_logger(events.clone(), dopri);
        let fired: Vec<(f64, f64)> = sys.fired.clone();
        // due times are passed exactly; the pre-t0 event fires at t0
        assert_eq!(
            fired,
            vec![
                (-1.0, 0.0),
                (0.0, 0.0),
                (0.3, 0.3),
                (0.3, 0.3),
                (0.7, 0.7),
                (1.0, 1.0)
            ]
        );
        // same-time events keep their given order: 2 then 3, so u = 3 after 0.3
        // and the event at t_end fired before returning
        assert_eq!(sys.u, 5.0);
        // the observer saw every event instant exactly, twice (before/after)
        for te in [0.3, 0.7, 1.0] {
            assert!(
                ts.iter().filter(|&&t| t == te).count() >= 2,
                "{te} in {ts:?}"
            );
        }
        // times never decrease; no step crosses an event
        for w in ts.windows(2) {
            assert!(w[1] >= w[0]);
            for te in [0.3, 0.7] {
                assert!(!(w[0] < te && w[1] > te), "step {w:?} crosses {te}");
            }
        }
        // piecewise exact solution: u = 1 on [0,0.3), 3 on [0.3,0.7), 0 on [0.7,1]
        let e = |s: f64| (-s).exp();
        let x03 = 1.0 - e(0.3);
        let x07 = 3.0 + (x03 - 3.0) * e(0.4);
        let x10 = x07 * e(0.3);
        let tol = if dopri { 1e-9 } else { 1e-6 };
        assert!((x_end - x10).abs() < tol, "{x_end} vs {x10}");
    }
}

#[test]
fn dense_samples_are_right_continuous_at_events() {
    let schedule = Schedule::new([(0.5, 1.0), (1.0, 2.0)]).unwrap();
    let mut sys = Scheduled::new(
        Logger::default(),
        schedule,
        |s: &mut Logger, _t, _x: &mut [f64; 1], u: &f64| s.u = *u,
    );
    let mut samples = Vec::new();
    simulate_dense(
        &mut sys,
        0.0,
        [0.0],
        1.0,
        &Dopri5::new(1e-10, 1e-12),
        Output::Every(0.25),
        |s, t, x| samples.push((t, s.system().u, x[0])),
    )
    .unwrap();
    let ts: Vec<f64> = samples.iter().map(|s| s.0).collect();
    assert_eq!(ts, [0.0, 0.25, 0.5, 0.75, 1.0]);
    let us: Vec<f64> = samples.iter().map(|s| s.1).collect();
    assert_eq!(us, [0.0, 0.0, 1.0, 1.0, 2.0]);
    let exact = 1.0 - (-0.25f64).exp();
    assert!((samples[3].2 - exact).abs() < 1e-9);
}

/// An event handler that never consumes its event.
struct Stuck;
impl OdeSystem for Stuck {
    type State = [f64; 1];
    fn rhs(&self, _t: f64, _x: &[f64; 1], dx: &mut [f64; 1]) {
        dx[0] = 0.0;
    }
}
impl Hybrid for Stuck {
    fn next_event(&self, _t: f64) -> Option<f64> {
        Some(0.5)
    }
    fn on_event(&mut self, _t: f64, _x: &mut [f64; 1]) {}
}

#[test]
fn bad_events_are_errors() {
    let e = simulate(&mut Stuck, 0.0, [0.0], 1.0, &Rk4::new(0.1), |_, _, _| {}).unwrap_err();
    assert_eq!(
        e,
        SimError::EventLoop {
            t: 0.5,
            count: MAX_EVENTS_PER_INSTANT
        }
    );
    assert!(matches!(
        Schedule::new([(f64::NAN, ())]),
        Err(SimError::InvalidEvent { .. })
    ));
    assert!(matches!(
        Periodic::new(0.0, 0.0),
        Err(SimError::InvalidStep { .. })
    ));
    assert!(matches!(
        Periodic::new(0.0, f64::NAN),
        Err(SimError::InvalidStep { .. })
    ));
    let e = simulate(&mut Stuck, 1.0, [0.0], 0.0, &Rk4::new(0.1), |_, _, _| {}).unwrap_err();
    assert!(matches!(e, SimError::InvalidSpan { .. }));
}

/// RC low-pass behind a PWM switch with proportional duty: ẋ = (s·V − x)/τ.
struct Pwm {
    on: bool,
    off_at: Option<f64>,
    clock: Periodic,
    duties: Vec<(f64, f64)>,
    offs: Vec<f64>,
}
const V: f64 = 10.0;
const TAU: f64 = 2e-4;
const PERIOD: f64 = 50e-6;
fn duty(x: f64) -> f64 {
    (0.5 + 0.3 * (4.0 - x)).clamp(0.0, 1.0)
}
impl OdeSystem for Pwm {
    type State = [f64; 1];
    fn rhs(&self, _t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
        dx[0] = (if self.on { V } else { 0.0 } - x[0]) / TAU;
    }
}
impl Hybrid for Pwm {
    fn next_event(&self, _t: f64) -> Option<f64> {
        let p = self.clock.next_time();
        Some(self.off_at.map_or(p, |o| o.min(p)))
    }
    fn on_event(&mut self, t: f64, x: &mut [f64; 1]) {
        if self.off_at.is_some_and(|o| o <= t) {
            self.on = false;
            self.off_at = None;
            self.offs.push(t);
        } else if self.clock.pop_due(t) {
            let d = duty(x[0]);
            self.duties.push((t, d));
            self.on = true;
            self.off_at = Some(t + d * PERIOD);
        }
    }
}

#[test]
fn pwm_switching_matches_the_analytic_solution() {
    let n_periods = 100;
    let t_end = n_periods as f64 * PERIOD;
    for (name, exact_tol) in [("dopri5", 1e-9), ("rk4", 1e-7)] {
        let mut pwm = Pwm {
            on: false,
            off_at: None,
            clock: Periodic::new(0.0, PERIOD).unwrap(),
            duties: vec![],
            offs: vec![],
        };
        let mut period_starts = Vec::new();
        let sol = if name == "dopri5" {
            simulate(
                &mut pwm,
                0.0,
                [0.0],
                t_end,
                &Dopri5::new(1e-11, 1e-12),
                |s, t, x| {
                    if s.on && s.duties.last().is_some_and(|d| d.0 == t) {
                        period_starts.push(x[0]);
                    }
                },
            )
        } else {
            simulate(
                &mut pwm,
                0.0,
                [0.0],
                t_end,
                &Rk4::new(PERIOD / 50.0),
                |s, t, x| {
                    if s.on && s.duties.last().is_some_and(|d| d.0 == t) {
                        period_starts.push(x[0]);
                    }
                },
            )
        }
        .unwrap();
        // Exact recursion over one period: on for d·T, off for (1−d)·T.
        let mut x = 0.0;
        let mut worst: f64 = 0.0;
        assert!(pwm.duties.len() >= n_periods && period_starts.len() >= n_periods);
        for (k, (&(tk, d), &start)) in pwm
            .duties
            .iter()
            .zip(&period_starts)
            .enumerate()
            .take(n_periods)
        {
            assert_eq!(tk, PERIOD * k as f64, "period start {k}");
            assert!((d - duty(x)).abs() < 1e-6, "duty {k}: {d} vs {}", duty(x));
            worst = worst.max((start - x).abs());
            let x_on = V + (x - V) * (-d * PERIOD / TAU).exp();
            x = x_on * (-(1.0 - d) * PERIOD / TAU).exp();
        }
        worst = worst.max((sol.x[0] - x).abs());
        assert!(worst < exact_tol, "{name}: worst deviation {worst}");
        // switch-off instants are exactly t_k + d_k·T (duties strictly inside (0, 1) here)
        for (off, (tk, d)) in pwm.offs.iter().zip(&pwm.duties) {
            assert_eq!(*off, tk + d * PERIOD);
        }
        assert!(x > 3.0 && x < 5.0, "settles near the reference: {x}");
    }
}

/// Scalar plant ẋ = a x + u with an adaptive estimate of `a`; `Zoh` holds u.
struct Plant {
    a: f64,
}
impl Controlled for Plant {
    type State = [f64; 2]; // [x, â] (â integrated continuously)
    type Input = f64;
    fn rhs_u(&self, _t: f64, x: &[f64; 2], u: &f64, dx: &mut [f64; 2]) {
        dx[0] = self.a * x[0] + u;
        dx[1] = 0.0;
    }
}

#[test]
fn zero_order_hold_holds_between_samples() {
    let period = 0.05;
    // discrete estimator map: the controller writes â at the samples
    let mut zoh = Zoh::new(
        Plant { a: 1.0 },
        |_t: f64, x: &mut [f64; 2]| {
            x[1] += 0.5 * x[0] * x[0] * period;
            -(2.0 + x[1]) * x[0]
        },
        0.0,
        0.0,
        period,
    )
    .unwrap();
    let mut held = Vec::new();
    let sol = simulate(
        &mut zoh,
        0.0,
        [1.0, 0.0],
        2.0,
        &Dopri5::new(1e-10, 1e-12),
        |s, t, x| held.push((t, s.u, x[0])),
    )
    .unwrap();
    assert_eq!(zoh.samples(), 41);
    // u is constant between consecutive sample instants
    for w in held.windows(2) {
        let k0 = (w[0].0 / period + 1e-9).floor();
        let k1 = (w[1].0 / period - 1e-9).floor();
        if k0 == k1 && w[0].0 != w[1].0 {
            assert_eq!(w[0].1, w[1].1, "u changed inside a period at {:?}", w);
        }
    }
    // exact discretisation check: between samples x(t) = e^{a s}x_k + (e^{a s}−1)/a·u_k
    let mut x = 1.0f64;
    let mut ahat = 0.0f64;
    for _ in 0..40 {
        ahat += 0.5 * x * x * period;
        let u = -(2.0 + ahat) * x;
        x = (period).exp() * x + ((period).exp() - 1.0) * u;
    }
    assert!((sol.x[0] - x).abs() < 1e-9, "{} vs {x}", sol.x[0]);
    assert!(sol.x[0].abs() < 0.1, "the sampled loop converges");
}
