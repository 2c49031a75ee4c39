//! How far the `float` controller is from the `double` one: the laws run by
//! the IR interpreter in both types at the points of a trajectory.
//!
//! The trajectory is the paper's scenario for the designs that have one here
//! ([`scenario`]: the design's own closed loop from the paper's initial state
//! with the paper's true parameters, integrated in `f64` by fixed-step RK4),
//! else 1000 points drawn uniformly from `[-1, 1]` for every measured signal,
//! update state and reference (seed 15). At each point the `f32` laws read
//! the point rounded to `f32`.

use crate::model::Model;
use iandi_expr::semantics::{run_program as run, Real};
use iandi_expr::Rng;
use std::collections::BTreeMap;

/// A documented trajectory: initial state and true values by name, constant
/// references, span and step.
pub struct Scenario {
    pub what: &'static str,
    pub x0: &'static [(&'static str, f64)],
    pub theta: &'static [(&'static str, f64)],
    pub r: &'static [(&'static str, f64)],
    pub t_end: f64,
    pub dt: f64,
}

/// The paper's scenario of a built-in design (by struct name), where one is kept.
pub fn scenario(name: &str) -> Option<Scenario> {
    match name {
        "Example1" => Some(Scenario {
            what: "Example 1 (section 2): x(0) = 1, theta = 2, theta_hat(0) = 0, 10 s",
            x0: &[("x", 1.0)],
            theta: &[("theta", 2.0)],
            r: &[],
            t_end: 10.0,
            dt: 1e-3,
        }),
        "WingRock" => Some(Scenario {
            what: "wing rock (Figs. 1-2): x(0) = [0.4, 0, 0], the paper's theta, theta_hat(0) = 0, 10 s",
            x0: &[("x1", 0.4), ("x2", 0.0), ("x3", 0.0)],
            theta: &[
                ("theta_0", 0.0),
                ("theta_1", -18.59521),
                ("theta_2", 0.47947),
                ("theta_3", -1.97488),
                ("theta_4", 0.00954708),
            ],
            r: &[],
            t_end: 10.0,
            dt: 1e-4,
        }),
        "Boost" => Some(Scenario {
            what: "boost (Fig. 6 set-up, averaged model): E = 10 V, y* = 15 V, y(0) = 10 V, il(0) = 0, theta_hat(0) = 0, 0.05 s",
            x0: &[("y", 10.0), ("il", 0.0)],
            theta: &[("E", 10.0)],
            r: &[("ys", 15.0)],
            t_end: 0.05,
            dt: 1e-6,
        }),
        _ => None,
    }
}

/// The largest deviations of the `f32` laws from the `f64` ones.
#[derive(Clone, Debug)]
pub struct Deviation {
    /// Where they were measured.
    pub along: String,
    /// Points evaluated.
    pub points: usize,
    /// Per input: largest |u32 − u64| and the largest |u64|.
    pub control: Vec<(f64, f64)>,
    /// Per update-state entry: largest |w32 − w64| and the largest |w64|.
    pub update: Vec<(f64, f64)>,
}

impl Deviation {
    /// The report's lines (for the header and the command line).
    pub fn lines(&self, m: &Model) -> Vec<String> {
        let mut out = vec![
            "float precision: largest deviation of this float controller from the double one,"
                .into(),
            format!(
                "measured by `iandi export` at {} points along {}:",
                self.points, self.along
            ),
        ];
        for (name, (d, big)) in m.inputs.iter().zip(&self.control) {
            out.push(format!(
                "  control {name}: {d:.3e} (largest |{name}| {big:.3e})"
            ));
        }
        for (name, (d, big)) in m.hats.iter().zip(&self.update) {
            out.push(format!(
                "  update d({name})/dt: {d:.3e} (largest |w| {big:.3e})"
            ));
        }
        out
    }
}

fn env<T: Real>(m: &Model, y: &[f64], e: &[f64], u: &[f64], r: &[f64]) -> BTreeMap<String, T> {
    let mut env = BTreeMap::new();
    for p in &m.params {
        env.insert(p.name.clone(), T::from_f64(p.default));
    }
    let groups = [
        (m.measured_names(), y),
        (m.ests.clone(), e),
        (m.inputs.clone(), u),
        (m.refs.clone(), r),
    ];
    for (names, vals) in groups {
        for (n, v) in names.iter().zip(vals) {
            env.insert(n.clone(), T::from_f64(*v));
        }
    }
    env
}

/// `(u, w)` of the laws in type `T` at `(y, θ̂, r)` (every input rounded to `T`).
pub fn laws<T: Real>(m: &Model, y: &[f64], th: &[f64], r: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let r64 = |v: &[f64]| -> Vec<f64> { v.iter().map(|x| T::from_f64(*x).to_f64()).collect() };
    let (y, th, r) = (r64(y), r64(th), r64(r));
    let b: Vec<T> = run(&m.beta, &env::<T>(m, &y, &[], &[], &r));
    let e: Vec<f64> = th
        .iter()
        .zip(&b)
        .map(|(t, b)| T::from_f64(*t).add(*b).to_f64())
        .collect();
    let u: Vec<f64> = run::<T>(&m.control, &env::<T>(m, &y, &e, &[], &r))
        .into_iter()
        .map(Real::to_f64)
        .collect();
    let w = run::<T>(&m.update, &env::<T>(m, &y, &e, &u, &r))
        .into_iter()
        .map(Real::to_f64)
        .collect();
    (u, w)
}

/// The closed loop's right-hand side in `f64` over `xc = [x, θ̂]`.
pub fn closed_rhs(m: &Model, xc: &[f64], theta: &[f64], unc: &[f64], r: &[f64]) -> Vec<f64> {
    let n = m.states.len();
    let (x, th) = xc.split_at(n);
    let y: Vec<f64> = m.measured.iter().map(|&k| x[k]).collect();
    let b = run::<f64>(&m.beta, &env::<f64>(m, &y, &[], &[], r));
    let e: Vec<f64> = th.iter().zip(&b).map(|(t, b)| t + b).collect();
    let mut env = env::<f64>(m, &[], &e, &[], r);
    for (s, v) in m.states.iter().zip(x) {
        env.insert(s.clone(), *v);
    }
    for ((t, state), v) in m.trues.iter().zip(theta) {
        if state.is_none() {
            env.insert(t.clone(), *v);
        }
    }
    for ((a, _), v) in m.uncertain.iter().zip(unc) {
        env.insert(a.clone(), *v);
    }
    run::<f64>(&m.closed, &env)
}

fn by_name(names: &[String], vals: &[(&str, f64)]) -> Vec<f64> {
    names
        .iter()
        .map(|n| vals.iter().find(|(k, _)| k == n).map_or(0.0, |(_, v)| *v))
        .collect()
}

/// One point of the study: measured `y`, update state θ̂, references `r`.
pub type Point = (Vec<f64>, Vec<f64>, Vec<f64>);

/// The points of the deviation study for `m`, and what they are.
pub fn points(m: &Model) -> (String, Vec<Point>) {
    let sz = m.sizes();
    if let Some(s) = scenario(&m.name) {
        let trues: Vec<String> = m.trues.iter().map(|(t, _)| t.clone()).collect();
        let theta = by_name(&trues, s.theta);
        let r = by_name(&m.refs, s.r);
        let unc: Vec<f64> = m
            .uncertain
            .iter()
            .map(|(_, nom)| {
                m.params
                    .iter()
                    .find(|p| &p.name == nom)
                    .map_or(0.0, |p| p.default)
            })
            .collect();
        let mut xc = by_name(&m.states, s.x0);
        xc.extend(std::iter::repeat_n(0.0, sz.q));
        let steps = (s.t_end / s.dt).round() as usize;
        let every = (steps / 1000).max(1);
        let mut pts = Vec::new();
        let f = |x: &[f64]| closed_rhs(m, x, &theta, &unc, &r);
        for k in 0..=steps {
            if k % every == 0 {
                let y: Vec<f64> = m.measured.iter().map(|&i| xc[i]).collect();
                pts.push((y, xc[sz.n..].to_vec(), r.clone()));
            }
            if k == steps {
                break;
            }
            xc = rk4(&f, &xc, s.dt);
        }
        return (format!("{} (RK4, dt = {:e} s)", s.what, s.dt), pts);
    }
    let mut rng = Rng::seed_from(15);
    let mut draw = |n: usize| -> Vec<f64> { (0..n).map(|_| rng.range(-1.0, 1.0)).collect() };
    let pts = (0..1000)
        .map(|_| (draw(sz.ny), draw(sz.q), draw(sz.nr)))
        .collect();
    (
        "points drawn uniformly from [-1, 1] for y, theta_hat and r (seed 15)".into(),
        pts,
    )
}

/// One classical RK4 step of `f` over `h`.
pub fn rk4(f: &dyn Fn(&[f64]) -> Vec<f64>, x: &[f64], h: f64) -> Vec<f64> {
    let add = |a: &[f64], k: &[f64], s: f64| -> Vec<f64> {
        a.iter().zip(k).map(|(a, k)| a + s * k).collect()
    };
    let k1 = f(x);
    let k2 = f(&add(x, &k1, 0.5 * h));
    let k3 = f(&add(x, &k2, 0.5 * h));
    let k4 = f(&add(x, &k3, h));
    (0..x.len())
        .map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        .collect()
}

/// The deviation of the `f32` laws from the `f64` ones along [`points`]
/// (points where the `f64` laws are not finite are skipped).
pub fn deviation(m: &Model) -> Deviation {
    let (along, pts) = points(m);
    let sz = m.sizes();
    let mut control = vec![(0.0f64, 0.0f64); sz.m];
    let mut update = vec![(0.0f64, 0.0f64); sz.q];
    let mut used = 0;
    for (y, th, r) in &pts {
        let (u64_, w64) = laws::<f64>(m, y, th, r);
        if u64_.iter().chain(&w64).any(|v| !v.is_finite()) {
            continue;
        }
        let (u32_, w32) = laws::<f32>(m, y, th, r);
        used += 1;
        for (acc, (a, b)) in control.iter_mut().zip(u64_.iter().zip(&u32_)) {
            acc.0 = acc.0.max((a - b).abs());
            acc.1 = acc.1.max(a.abs());
        }
        for (acc, (a, b)) in update.iter_mut().zip(w64.iter().zip(&w32)) {
            acc.0 = acc.0.max((a - b).abs());
            acc.1 = acc.1.max(a.abs());
        }
    }
    Deviation {
        along,
        points: used,
        control,
        update,
    }
}
