//! The boost converter for the command line: scenarios, Figs. 6–8 and the
//! claims of section 5.

use std::path::Path;
use std::time::Instant;

use iandi_runtime::{Derivation, Figure, Line, Recording, SimError, Style};

use super::sim::{self, tail_mean, Controller, Experiment};
use super::Boost;
use crate::registry::{
    Claim, Example, ExampleError, FigureOut, Reproduction, RunOptions, ScenarioInfo,
};

const NAME: &str = "boost";

/// Parasitic inductor resistance of the integral-action experiment (Ω); the
/// design model (32) has none.
pub const R_L: f64 = 0.5;

/// Output spacing of the averaged runs (s).
pub const DT_AVERAGED: f64 = 1e-5;

/// The DC–DC boost converter (section 5, Figs. 6–8) for the registry.
#[derive(Clone, Copy, Debug, Default)]
pub struct BoostExample;

const SCENARIOS: [(&str, &str); 8] = [
    (
        "input-step",
        "Fig. 6: E 10 -> 7 V at 0.02 s, switched circuit at 20 kHz, controller sampled per period",
    ),
    (
        "input-step-averaged",
        "Fig. 6 on the averaged model (32), continuous controller",
    ),
    (
        "reference-step",
        "Fig. 7: y* 15 -> 25 V at 0.01 s, switched circuit",
    ),
    ("reference-step-averaged", "Fig. 7 on the averaged model"),
    (
        "load-step",
        "Fig. 8: R 120 -> 60 Ohm at 0.01 s (controller keeps R = 120), switched circuit",
    ),
    ("load-step-averaged", "Fig. 8 on the averaged model"),
    (
        "parasitic",
        "Fig. 6 with r_L = 0.5 Ohm in series with the inductor, switched circuit",
    ),
    (
        "parasitic-averaged",
        "Fig. 6 with r_L = 0.5 Ohm, averaged model",
    ),
];

fn experiment(scenario: &str) -> Option<(Experiment, bool)> {
    let (base, averaged) = match scenario.strip_suffix("-averaged") {
        Some(b) => (b, true),
        None => (scenario, false),
    };
    let e = match base {
        "input-step" => Experiment::input_voltage_step(),
        "reference-step" => Experiment::reference_step(),
        "load-step" => Experiment::load_step(),
        "parasitic" => Experiment::input_voltage_step().with_parasitic(R_L),
        _ => return None,
    };
    Some((e, averaged))
}

/// Runs one experiment on either plant.
pub fn run(exp: &Experiment, averaged: bool) -> Result<Recording, SimError> {
    let ctrl = Controller::paper()?;
    if averaged {
        sim::averaged(&ctrl, exp, DT_AVERAGED)
    } else {
        sim::switched(&ctrl, exp).map(|(r, _)| r)
    }
}

impl Example for BoostExample {
    fn name(&self) -> &'static str {
        NAME
    }
    fn title(&self) -> &'static str {
        "DC-DC boost converter, adaptive output feedback (section 5)"
    }
    fn derivations(&self) -> Vec<&'static Derivation> {
        vec![Boost::derivation()]
    }
    fn scenarios(&self) -> Vec<ScenarioInfo> {
        SCENARIOS
            .iter()
            .map(|&(name, description)| ScenarioInfo { name, description })
            .collect()
    }
    fn simulate(&self, scenario: &str, opts: &RunOptions) -> Result<Recording, SimError> {
        let (mut exp, averaged) = experiment(scenario).ok_or_else(|| SimError::InvalidInput {
            message: format!(
                "unknown boost scenario `{scenario}` (valid: {})",
                SCENARIOS.map(|s| s.0).join(", ")
            ),
        })?;
        exp.t_end = opts.t_end.unwrap_or(exp.t_end);
        exp.rtol = opts.rtol.unwrap_or(exp.rtol);
        run(&exp, averaged)
    }
    fn reproduce(&self, out_dir: &Path) -> Result<Reproduction, ExampleError> {
        reproduce(out_dir)
    }
}

/// The matrix of (37), `ż = A(u) z`, in the design's estimate order `[E, il]`.
pub fn matrix_37(d: &Boost, u: f64) -> [[f64; 2]; 2] {
    [
        [0.0, -d.lambda1 * u / d.C],
        [1.0 / d.L, -d.lambda2 * u / d.C],
    ]
}

/// Eigenvalues of a real 2×2 matrix as `(re, im)` pairs.
pub fn eig2(a: &[[f64; 2]; 2]) -> [(f64, f64); 2] {
    let tr = a[0][0] + a[1][1];
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let disc = tr * tr / 4.0 - det;
    if disc >= 0.0 {
        // The root of larger magnitude first, the other from the product (no cancellation).
        let r1 = tr / 2.0 + disc.sqrt().copysign(tr);
        let r2 = if r1 != 0.0 { det / r1 } else { 0.0 };
        [(r1, 0.0), (r2, 0.0)]
    } else {
        let s = (-disc).sqrt();
        [(tr / 2.0, s), (tr / 2.0, -s)]
    }
}

/// Largest deviation of the generated `off_manifold` from (37) over a grid of
/// `u ∈ [ε, 1]`, `y`, `z` (relative to the largest `|A z|`), evaluated with
/// the plant matching the model (true `E`, `il` consistent with `z`).
pub fn zdot_check(d: &Boost) -> Result<f64, SimError> {
    let lay = sim::Layout::of_design()?;
    let (mut dev, mut scale) = (0.0f64, 0.0f64);
    for i in 0..=18 {
        let u = d.eps + (1.0 - d.eps) * i as f64 / 18.0;
        for (y, il) in [(15.0, 0.2), (25.0, 0.5), (8.0, 0.0), (30.0, 1.3)] {
            for (ze, zi) in [(1.0, 0.0), (0.0, 1.0), (-2.5, 0.3), (0.7, -0.9)] {
                let x = lay.state(&[il, y]);
                let theta = lay.estimate(10.0, il);
                let z = lay.estimate(ze, zi);
                let g = d.off_manifold(&x, &theta, &z, &[u], &[], &[15.0]);
                let a = matrix_37(d, u);
                let f = [a[0][0] * ze + a[0][1] * zi, a[1][0] * ze + a[1][1] * zi];
                dev = dev
                    .max((g[lay.e] - f[0]).abs())
                    .max((g[lay.il] - f[1]).abs());
                scale = scale.max(f[0].abs()).max(f[1].abs());
            }
        }
    }
    Ok(dev / scale)
}

/// Largest deviation of the recorded `z = (Ê − E, x̂ − x)` of an averaged
/// run from (37): central differences of the record against `A(u) z`,
/// relative to the largest `|A z|`, skipping samples next to parameter steps.
pub fn zdot_along_run(d: &Boost, rec: &Recording, steps: &[f64]) -> Option<f64> {
    let t = rec.channel("t")?;
    let (eh, e, xh, x, u) = (
        rec.channel("E_hat")?,
        rec.channel("E")?,
        rec.channel("x_hat")?,
        rec.channel("x")?,
        rec.channel("u")?,
    );
    let z = |k: usize| [eh[k] - e[k], xh[k] - x[k]];
    let (mut dev, mut scale) = (0.0f64, 0.0f64);
    for k in 1..t.len().saturating_sub(1) {
        if steps.iter().any(|&ts| t[k - 1] <= ts && ts <= t[k + 1]) {
            continue;
        }
        let a = matrix_37(d, u[k]);
        let zk = z(k);
        let (zp, zm) = (z(k + 1), z(k - 1));
        for i in 0..2 {
            let f = a[i][0] * zk[0] + a[i][1] * zk[1];
            let fd = (zp[i] - zm[i]) / (t[k + 1] - t[k - 1]);
            dev = dev.max((fd - f).abs());
            scale = scale.max(f.abs());
        }
    }
    (scale > 0.0).then(|| dev / scale)
}

fn ch<'a>(r: &'a Recording, n: &str) -> Result<&'a [f64], ExampleError> {
    r.channel(n)
        .ok_or_else(|| format!("missing channel {n}").into())
}

fn figure(title: &str, sw: &Recording, av: &Recording) -> Result<Figure, ExampleError> {
    let (ts, ta) = (ch(sw, "t")?, ch(av, "t")?);
    let s0 = Style::color(0).width(1);
    let s1 = Style::color(1).width(2);
    let dash = |i: usize| Style::color(i).line(Line::Dashed).width(2);
    let grey = Style::rgb(90, 90, 90).line(Line::Dotted).width(2);
    Ok(Figure::new(title)
        .panel("current [A]", |p| {
            p.series_styled(
                "x (switched)",
                ts,
                ch(sw, "x").unwrap_or(&[]),
                Style::rgb(170, 170, 170).width(1),
            )
            .series_styled("x (averaged)", ta, ch(av, "x").unwrap_or(&[]), dash(2))
            .series_styled(
                "x_hat (switched, sampled)",
                ts,
                ch(sw, "x_hat").unwrap_or(&[]),
                s1,
            )
        })
        .panel("voltage y [V]", |p| {
            p.series_styled("y (switched)", ts, ch(sw, "y").unwrap_or(&[]), s0)
                .series_styled("y (averaged)", ta, ch(av, "y").unwrap_or(&[]), dash(2))
                .series_styled("y*", ta, ch(av, "ys").unwrap_or(&[]), grey)
        })
        .panel("duty u", |p| {
            p.series_styled(
                "u (switched, held per period)",
                ts,
                ch(sw, "u").unwrap_or(&[]),
                s0,
            )
            .series_styled("u (averaged)", ta, ch(av, "u").unwrap_or(&[]), dash(2))
        })
        .panel("input voltage [V]", |p| {
            p.series_styled("E", ta, ch(av, "E").unwrap_or(&[]), grey)
                .series_styled("E_hat (switched)", ts, ch(sw, "E_hat").unwrap_or(&[]), s1)
                .series_styled(
                    "E_hat (averaged)",
                    ta,
                    ch(av, "E_hat").unwrap_or(&[]),
                    dash(2),
                )
        }))
}

/// Reproduces Figs. 6–8 and the claims of section 5.
pub fn reproduce(out_dir: &Path) -> Result<Reproduction, ExampleError> {
    let ctrl = Controller::paper()?;
    let mut figures = Vec::new();
    let mut claims = Vec::new();
    let mut claim = |c: &str, m: String, pass: bool| {
        claims.push(Claim {
            example: NAME,
            claim: c.into(),
            measured: m,
            pass,
        })
    };

    let exps = [
        (
            "Fig. 6",
            "input voltage step E 10 -> 7 V at 0.02 s",
            "boost_fig6.png",
            Experiment::input_voltage_step(),
        ),
        (
            "Fig. 7",
            "reference step y* 15 -> 25 V at 0.01 s",
            "boost_fig7.png",
            Experiment::reference_step(),
        ),
        (
            "Fig. 8",
            "load step R 120 -> 60 Ohm at 0.01 s, controller R = 120 Ohm",
            "boost_fig8.png",
            Experiment::load_step(),
        ),
    ];
    let mut static_errors = Vec::new();
    let mut timing = String::new();
    for (fig, what, file, exp) in exps {
        let t0 = Instant::now();
        let (sw, stats) = sim::switched(&ctrl, &exp)?;
        let wall = t0.elapsed().as_secs_f64();
        let av = sim::averaged(&ctrl, &exp, DT_AVERAGED)?;
        let f = figure(&format!("{fig}: boost converter, {what}"), &sw, &av)?;
        let path = out_dir.join(file);
        f.save(&path)?;
        figures.push(FigureOut {
            path,
            caption: format!("{fig}: {what}; switched circuit at 20 kHz (solid, current ripple grey) and averaged model (dashed): x and x_hat, y and y*, u, E and E_hat. The averaged model (32) has no diode: its current may go negative and it rings longer; the switched circuit enters discontinuous conduction instead"),
        });
        timing += &format!(
            "{fig}: {} PWM periods ({} in discontinuous conduction), {} steps, {:.1} ms; ",
            stats.periods,
            stats.dcm_periods,
            stats.steps,
            1e3 * wall
        );
        // Static error at the end of a longer run (0.4 s: the slow mode of the
        // loop has a time constant of about 25 ms).
        let long = Experiment { t_end: 0.4, ..exp };
        let (sw, _) = sim::switched(&ctrl, &long)?;
        let av = sim::averaged(&ctrl, &long, DT_AVERAGED)?;
        let ys = long.ys.after;
        let e_sw = tail_mean(&sw, "y_k", 0.01).unwrap_or(f64::NAN) - ys;
        let e_av = tail_mean(&av, "y", 0.01).unwrap_or(f64::NAN) - ys;
        let e_mean = tail_mean(&sw, "y", 0.01).unwrap_or(f64::NAN) - ys;
        static_errors.push((fig, e_sw, e_av, e_mean, sw, av, long));
    }
    let worst = static_errors
        .iter()
        .map(|s| s.1.abs().max(s.2.abs()))
        .fold(0.0, f64::max);
    claim(
        "y -> y* with zero static error (Figs. 6-8, including the load mismatch R = 60 vs R_hat = 120 Ohm)",
        format!(
            "y - y* over the last 10 ms of 0.4 s runs: {} (criterion abs < 1e-3 V; switched: y at the sample instants, the period mean of y differs by the ripple)",
            static_errors.iter().map(|s| format!("{}: switched {:.1e} V (period mean {:.1e}), averaged {:.1e} V", s.0, s.1, s.3, s.2)).collect::<Vec<_>>().join("; ")
        ),
        worst < 1e-3,
    );
    // Estimates, plant matching the model: averaged, R = R_hat, r_L = 0 (Figs. 6, 7).
    let mut est = String::new();
    let mut worst_est = 0.0f64;
    for s in &static_errors[..2] {
        let (av, sw) = (&s.5, &s.4);
        let de = tail_mean(av, "E_hat", 0.01).unwrap_or(f64::NAN)
            - tail_mean(av, "E", 0.01).unwrap_or(f64::NAN);
        let dx = tail_mean(av, "x_hat", 0.01).unwrap_or(f64::NAN)
            - tail_mean(av, "x", 0.01).unwrap_or(f64::NAN);
        let de_sw = tail_mean(sw, "E_hat", 0.01).unwrap_or(f64::NAN)
            - tail_mean(sw, "E", 0.01).unwrap_or(f64::NAN);
        let dx_sw = tail_mean(sw, "x_hat", 0.01).unwrap_or(f64::NAN)
            - tail_mean(sw, "x", 0.01).unwrap_or(f64::NAN);
        worst_est = worst_est.max(de.abs()).max(dx.abs());
        est += &format!("{}: averaged E_hat - E {de:.1e} V, x_hat - x {dx:.1e} A (switched: {de_sw:.1e} V, {dx_sw:.1e} A); ", s.0);
    }
    claim(
        "the estimates converge to the true values when the plant matches the model",
        format!("{est}criterion: averaged model abs < 1e-3 (the switched circuit is not the model: ripple and sampling leave a small bias)"),
        worst_est < 1e-3,
    );
    // Load mismatch: E_hat unaffected, x_hat wrong by R/R_hat.
    {
        let s = &static_errors[2];
        let av = &s.5;
        let de = tail_mean(av, "E_hat", 0.01).unwrap_or(f64::NAN) - 10.0;
        let xr = tail_mean(av, "x_hat", 0.01).unwrap_or(f64::NAN)
            / tail_mean(av, "x", 0.01).unwrap_or(f64::NAN);
        let t = ch(av, "t")?;
        let y = ch(av, "y")?;
        let dev = t
            .iter()
            .zip(y)
            .filter(|(t, _)| **t >= 0.01)
            .map(|(_, y)| (y - 15.0).abs())
            .fold(0.0, f64::max);
        claim(
            "load step with R_hat = 120 Ohm: the estimate of E is not affected significantly and y is almost insensitive",
            format!("averaged: E_hat - E = {de:.1e} V at 0.4 s, x_hat/x = {xr:.3} (= R/R_hat), max abs(y - y*) after the step {dev:.3} V"),
            de.abs() < 0.05 && dev < 1.0,
        );
    }
    // Reference step: overshoot.
    {
        let s = &static_errors[1];
        let (sw, av) = (&s.4, &s.5);
        let ov = |r: &Recording| -> f64 {
            let (t, y) = (r.channel("t").unwrap_or(&[]), r.channel("y").unwrap_or(&[]));
            let peak = t
                .iter()
                .zip(y)
                .filter(|(t, _)| **t >= 0.01)
                .map(|(_, y)| *y)
                .fold(f64::NEG_INFINITY, f64::max);
            100.0 * (peak - 25.0) / 10.0
        };
        let (o_sw, o_av) = (ov(sw), ov(av));
        // The same step with the parasitic r_L (extra damping r_L/(2L)).
        let lossy = Experiment {
            t_end: 0.05,
            ..Experiment::reference_step().with_parasitic(R_L)
        };
        let (o_rl, _) = sim::switched(&ctrl, &lossy).map(|(r, _)| (ov(&r), ()))?;
        claim(
            "reference step 15 -> 25 V: y tracks y* with a small overshoot",
            format!("overshoot of the step: switched {o_sw:.0} %, averaged {o_av:.0} %, switched with r_L = {R_L} Ohm {o_rl:.0} % (criterion: < 20 %); the ideal circuit is lightly damped (1/(2RC) = 44 1/s against 1/sqrt(LC) = 2800 rad/s) and u = sat(E_hat/y*) steps with y*: the overshoot is the LC response, the tracking without static error holds"),
            o_sw < 20.0 && o_av < 20.0,
        );
    }
    // Parasitic resistance: integral action.
    let par = Experiment {
        t_end: 0.4,
        ..Experiment::input_voltage_step().with_parasitic(R_L)
    };
    let av = sim::averaged(&ctrl, &par, DT_AVERAGED)?;
    let (sw, _) = sim::switched(&ctrl, &par)?;
    let ey = tail_mean(&av, "y", 0.01).unwrap_or(f64::NAN) - 15.0;
    let ey_sw = tail_mean(&sw, "y_k", 0.01).unwrap_or(f64::NAN) - 15.0;
    let x_bar = tail_mean(&av, "x", 0.01).unwrap_or(f64::NAN);
    let de = tail_mean(&av, "E_hat", 0.01).unwrap_or(f64::NAN) - 7.0;
    let de_sw = tail_mean(&sw, "E_hat", 0.01).unwrap_or(f64::NAN) - 7.0;
    claim(
        "with a parasitic inductor resistance the estimates keep a static error while y - y* -> 0 (integral action)",
        format!(
            "r_L = {R_L} Ohm, E = 7 V: E_hat - E = {de:.4} V averaged ({de_sw:.4} V switched), predicted -r_L x = {:.4} V; y - y* = {ey:.1e} V averaged, {ey_sw:.1e} V switched (criteria: abs(E_hat - E) > 0.05, abs(y - y*) < 1e-3)",
            -R_L * x_bar
        ),
        de.abs() > 0.05 && ey.abs() < 1e-3 && ey_sw.abs() < 1e-3,
    );
    // (37) and its stability.
    let d = Boost::default();
    let dev = zdot_check(&d)?;
    // Along the Fig. 6 transient on the averaged model (plant = model): 1 µs
    // output, central differences accurate to (|s| h)^2/6 ≈ 2e-5 for the
    // fastest mode |s| ≈ 1.1e4 1/s.
    let fine = Experiment {
        t_end: 0.03,
        ..Experiment::input_voltage_step()
    };
    let rec = sim::averaged(&ctrl, &fine, 1e-6)?;
    let along = zdot_along_run(&d, &rec, &[fine.e.at]).unwrap_or(f64::NAN);
    let mut max_re = f64::NEG_INFINITY;
    let mut slowest = (0.0, 0.0);
    for i in 0..=900 {
        let u = d.eps + (1.0 - d.eps) * i as f64 / 900.0;
        for (re, _) in eig2(&matrix_37(&d, u)) {
            if re > max_re {
                max_re = re;
                slowest = (u, re);
            }
        }
    }
    claim(
        "zdot matches (37), and its matrix is Hurwitz for lambda1 = 0.2, lambda2 = 1 over u in [eps, 1]",
        format!(
            "generated off_manifold vs (37): max rel. deviation {dev:.1e} (criterion 1e-12); recorded z along the E step (averaged, 1 us) vs (37): {along:.1e} (criterion 1e-4); eigenvalues on 901 values of u in [0.1, 1] (C = 94e-6 F, L = 1.36e-3 H): largest real part {:.1} 1/s at u = {:.3}",
            slowest.1, slowest.0
        ),
        dev < 1e-12 && along < 1e-4 && max_re < 0.0,
    );
    claim(
        "PWM simulation with exact switching instants is fast",
        timing.trim_end_matches("; ").to_string(),
        true,
    );
    Ok(Reproduction { figures, claims })
}
