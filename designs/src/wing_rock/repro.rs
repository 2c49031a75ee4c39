//! The wing-rock example for the command line: scenarios, the Monte-Carlo
//! sweep, and the reproduction of Figs. 1–2 with the paper's claims.

use std::fmt::Write as _;
use std::path::Path;

use iandi_runtime::{sweep, Derivation, Figure, Line, Recording, Rng, SimError, Style};

use super::backstepping::{AdaptiveBackstepping, BacksteppingLoop};
use super::full_info::FullInformation;
use super::plant::{dot5, limit_cycle_amplitude, psi, THETA};
use super::sim::{self, Performance, RunSpec};
use super::WingRock;
use crate::registry::{
    Claim, Example, ExampleError, FigureOut, Reproduction, RunOptions, ScenarioInfo, SweepOut,
};

const NAME: &str = "wing-rock";

/// The wing-rock example (section 3, Figs. 1–2) for the registry.
#[derive(Clone, Copy, Debug, Default)]
pub struct WingRockExample;

const SCENARIOS: [(&str, &str); 5] = [
    (
        "iandi",
        "I&I design (21)-(24), x(0) = (0.4, 0, 0), theta_hat(0) = 0, 10 s",
    ),
    (
        "full-info",
        "full-information feedback linearisation with the true theta",
    ),
    (
        "backstepping",
        "adaptive backstepping with tuning functions (c = 4, 6, 5; Gamma = I)",
    ),
    ("uncontrolled", "u = 0: the wing-rock limit cycle, 60 s"),
    (
        "compare",
        "I&I, full-information and backstepping side by side (prefixes ii_, fi_, ab_)",
    ),
];

fn spec(opts: &RunOptions, t_end: f64) -> RunSpec {
    RunSpec {
        t_end: opts.t_end.unwrap_or(t_end),
        rtol: opts.rtol.unwrap_or(1e-8),
        ..RunSpec::default()
    }
}

/// The three controlled runs of Figs. 1–2 (I&I, full information, backstepping).
pub fn three_runs(spec: &RunSpec) -> Result<[Recording; 3], SimError> {
    Ok([
        sim::iandi(&WingRock::default(), spec)?,
        sim::full_information(&FullInformation::default(), spec)?,
        sim::backstepping(&BacksteppingLoop::default(), spec)?,
    ])
}

fn merged(runs: &[Recording; 3]) -> Result<Recording, SimError> {
    let base = Recording::new(&[]);
    let r = base
        .merge(&runs[0].select(&["t"]).map_err(sim::rec_err)?)
        .map_err(sim::rec_err)?;
    let r = r.merge_prefixed(&runs[0], "ii_").map_err(sim::rec_err)?;
    let r = r.merge_prefixed(&runs[1], "fi_").map_err(sim::rec_err)?;
    r.merge_prefixed(&runs[2], "ab_").map_err(sim::rec_err)
}

impl Example for WingRockExample {
    fn name(&self) -> &'static str {
        NAME
    }
    fn title(&self) -> &'static str {
        "Aircraft wing rock (section 3)"
    }
    fn derivations(&self) -> Vec<&'static Derivation> {
        vec![WingRock::derivation()]
    }
    fn scenarios(&self) -> Vec<ScenarioInfo> {
        SCENARIOS
            .iter()
            .map(|&(name, description)| ScenarioInfo { name, description })
            .collect()
    }
    fn simulate(&self, scenario: &str, opts: &RunOptions) -> Result<Recording, SimError> {
        match scenario {
            "iandi" => sim::iandi(&WingRock::default(), &spec(opts, 10.0)),
            "full-info" => sim::full_information(&FullInformation::default(), &spec(opts, 10.0)),
            "backstepping" => sim::backstepping(&BacksteppingLoop::default(), &spec(opts, 10.0)),
            "uncontrolled" => sim::uncontrolled(&spec(opts, 60.0)),
            "compare" => merged(&three_runs(&spec(opts, 10.0))?),
            other => Err(SimError::InvalidInput {
                message: format!(
                    "unknown wing-rock scenario `{other}` (valid: {})",
                    SCENARIOS.map(|s| s.0).join(", ")
                ),
            }),
        }
    }
    fn sweep(&self, runs: usize, seed: u64, progress: bool) -> Option<Result<SweepOut, SimError>> {
        Some(monte_carlo(runs, seed, progress))
    }
    fn reproduce(&self, out_dir: &Path) -> Result<Reproduction, ExampleError> {
        reproduce(out_dir)
    }
}

/// One Monte-Carlo draw: `x1(0) ∈ [−0.6, 0.6]`, `x2(0) ∈ [−0.5, 0.5]`,
/// `x3(0) = 0`, and each nonzero θ_i scaled by `1 + U(−0.2, 0.2)`.
pub fn draw(rng: &mut Rng) -> RunSpec {
    let mut theta = THETA;
    for th in theta.iter_mut() {
        *th *= 1.0 + rng.range(-0.2, 0.2);
    }
    let x0 = [rng.range(-0.6, 0.6), rng.range(-0.5, 0.5), 0.0];
    RunSpec {
        x0,
        theta,
        dt: 2e-3,
        ..RunSpec::default()
    }
}

/// Metrics of a sweep run, with a settling band of 0.008 rad (2 % of 0.4 rad)
/// for every draw so that runs are comparable.
fn sweep_metrics(rec: &Recording) -> [f64; 4] {
    let (Some(t), Some(x1), Some(u)) = (rec.channel("t"), rec.channel("x1"), rec.channel("u"))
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
    let mut metrics = vec!["x1_0".to_string(), "x2_0".to_string()];
    for c in ["ii", "fi", "ab"] {
        for m in ["settling_s", "peak_u", "ise_x1", "final_abs_x1"] {
            metrics.push(format!("{c}_{m}"));
        }
    }
    let names: Vec<&str> = metrics.iter().map(String::as_str).collect();
    let report = sweep(
        runs,
        seed,
        |_i, rng| {
            let s = draw(rng);
            let mut row = vec![s.x0[0], s.x0[1]];
            for r in three_runs(&s)?.iter() {
                row.extend_from_slice(&sweep_metrics(r));
            }
            Ok(row)
        },
        &names,
        progress,
    );
    let failed = report.len() - report.n_ok();
    let width = metrics.len();
    let rows = report
        .runs
        .into_iter()
        .map(|r| r.unwrap_or_else(|_| vec![f64::NAN; width]))
        .collect();
    Ok(SweepOut {
        metrics,
        rows,
        description: format!(
            "{runs} runs (seed {seed}, {failed} failed: rows of NaN): x1(0) ~ U(-0.6, 0.6), x2(0) ~ U(-0.5, 0.5), \
             each theta_i x (1 + U(-0.2, 0.2)); I&I (ii), full information (fi), adaptive backstepping (ab); \
             settling band 0.008 rad; {:.2} s wall time",
            report.elapsed.as_secs_f64()
        ),
    })
}

fn fmt_settling(p: &Performance) -> String {
    p.settling
        .map_or("not settled".into(), |s| format!("{s:.3} s"))
}

/// Time for `|channel|` to fall below `frac` of its largest value over the
/// first `window` seconds, for good.
fn decay_time(rec: &Recording, channel: &str, frac: f64) -> Option<f64> {
    let t = rec.channel("t")?;
    let v = rec.channel(channel)?;
    let peak = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    iandi_runtime::metrics::settling_time(t, v, 0.0, frac * peak)
        .ok()
        .flatten()
}

/// Largest relative deviation of the recorded `z` from `ż = −γψψᵀz`
/// (central differences of the record) and of the generated `off_manifold`
/// from the formula at the recorded points.
pub fn zdot_check(design: &WingRock, rec: &Recording) -> Option<(f64, f64)> {
    let t = rec.channel("t")?;
    let ch = |n: &str| rec.channel(n);
    let x = [ch("x1")?, ch("x2")?, ch("x3")?];
    let z: Vec<&[f64]> = (0..5)
        .map(|i| ch(&format!("z_{i}")))
        .collect::<Option<_>>()?;
    let u = ch("u")?;
    let (mut fd_err, mut gen_err, mut scale) = (0.0f64, 0.0f64, 0.0f64);
    for k in 1..t.len().saturating_sub(1) {
        let xs = [x[0][k], x[1][k], x[2][k]];
        let zk = [z[0][k], z[1][k], z[2][k], z[3][k], z[4][k]];
        let p = psi(xs[0], xs[1]);
        let pz = dot5(&p, &zk);
        let gen = design.off_manifold(&xs, &THETA, &zk, &[u[k]], &[], &[]);
        for i in 0..5 {
            let formula = -design.gamma * p[i] * pz;
            let fd = (z[i][k + 1] - z[i][k - 1]) / (t[k + 1] - t[k - 1]);
            scale = scale.max(formula.abs());
            fd_err = fd_err.max((fd - formula).abs());
            gen_err = gen_err.max((gen[i] - formula).abs());
        }
    }
    (scale > 0.0).then(|| (fd_err / scale, gen_err / scale))
}

fn save(
    fig: &Figure,
    out_dir: &Path,
    file: &str,
    caption: &str,
    figs: &mut Vec<FigureOut>,
) -> Result<(), ExampleError> {
    let path = out_dir.join(file);
    fig.save(&path)?;
    figs.push(FigureOut {
        path,
        caption: caption.to_string(),
    });
    Ok(())
}

/// Reproduces Figs. 1–2, the γ and Γ tables and the claims of section 3.
pub fn reproduce(out_dir: &Path) -> Result<Reproduction, ExampleError> {
    let spec = RunSpec::default();
    let runs = three_runs(&spec)?;
    let [ii, fi, ab] = &runs;
    let un = sim::uncontrolled(&RunSpec {
        t_end: 60.0,
        ..spec
    })?;
    let col = |r: &Recording, n: &str| -> Result<Vec<f64>, ExampleError> {
        r.channel(n)
            .map(<[f64]>::to_vec)
            .ok_or_else(|| format!("missing channel {n}").into())
    };
    let mut figures = Vec::new();
    let mut claims = Vec::new();
    let mut claim = |claim: &str, measured: String, pass: bool| {
        claims.push(Claim {
            example: NAME,
            claim: claim.to_string(),
            measured,
            pass,
        })
    };

    // Fig. 1: state-space trajectories.
    let style_ii = Style::color(0).width(2);
    let style_fi = Style::color(1).line(Line::Dotted).width(2);
    let style_ab = Style::color(2).line(Line::Dashed).width(2);
    let style_un = Style::rgb(120, 120, 120).width(1);
    let (ux1, ux2) = (col(&un, "x1")?, col(&un, "x2")?);
    let fig1 = Figure::new("Fig. 1: wing rock, state-space trajectory from x1(0) = 0.4 rad")
        .phase("roll angle x1 [rad]", "roll rate x2 [rad/s]", |p| {
            p.series_styled("uncontrolled (u = 0): limit cycle", &ux1, &ux2, style_un)
                .series_styled(
                    "full information",
                    &col(fi, "x1").unwrap_or_default(),
                    &col(fi, "x2").unwrap_or_default(),
                    style_fi,
                )
                .series_styled(
                    "adaptive backstepping",
                    &col(ab, "x1").unwrap_or_default(),
                    &col(ab, "x2").unwrap_or_default(),
                    style_ab,
                )
                .series_styled(
                    "I&I (proposed)",
                    &col(ii, "x1").unwrap_or_default(),
                    &col(ii, "x2").unwrap_or_default(),
                    style_ii,
                )
        })
        .trajectory3d("x1 [rad]", "x2 [rad/s]", "x3 [rad]", |p| {
            // Same colours as the phase portrait (auto styles 0, 1, 2), 10 ms spacing.
            let d = |r: &Recording, n: &str| {
                r.decimate(10)
                    .channel(n)
                    .map(<[f64]>::to_vec)
                    .unwrap_or_default()
            };
            p.series3("I&I (proposed)", &d(ii, "x1"), &d(ii, "x2"), &d(ii, "x3"))
                .series3("full information", &d(fi, "x1"), &d(fi, "x2"), &d(fi, "x3"))
                .series3(
                    "adaptive backstepping",
                    &d(ab, "x1"),
                    &d(ab, "x2"),
                    &d(ab, "x3"),
                )
        })
        .columns(2);
    save(&fig1, out_dir, "wing_rock_fig1.png", "Fig. 1: x1-x2 phase portrait (uncontrolled limit cycle grey; full information dotted, adaptive backstepping dashed, I&I solid) and the 3-D state trajectory of the three controllers", &mut figures)?;

    // Fig. 2: control effort (first 4 s: everything has settled by then).
    let cut = |r: &Recording, n: &str| -> Vec<f64> {
        let t = r.channel("t").unwrap_or(&[]);
        let v = r.channel(n).unwrap_or(&[]);
        t.iter()
            .zip(v)
            .filter(|(t, _)| **t <= 4.0)
            .map(|(_, v)| *v)
            .collect()
    };
    let fig2 = Figure::new("Fig. 2: wing rock, control input u")
        .panel("u", |p| {
            p.series_styled("full information", &cut(fi, "t"), &cut(fi, "u"), style_fi)
                .series_styled(
                    "adaptive backstepping (Gamma = I)",
                    &cut(ab, "t"),
                    &cut(ab, "u"),
                    style_ab,
                )
                .series_styled("I&I (proposed)", &cut(ii, "t"), &cut(ii, "u"), style_ii)
        })
        .panel("u (detail)", |p| {
            p.series_styled("full information", &cut(fi, "t"), &cut(fi, "u"), style_fi)
                .series_styled(
                    "adaptive backstepping",
                    &cut(ab, "t"),
                    &cut(ab, "u"),
                    style_ab,
                )
                .series_styled("I&I (proposed)", &cut(ii, "t"), &cut(ii, "u"), style_ii)
                .ylim(-13.0, 8.0)
                .no_legend()
        })
        .panel("roll angle x1 [rad]", |p| {
            p.series_styled("full information", &cut(fi, "t"), &cut(fi, "x1"), style_fi)
                .series_styled(
                    "adaptive backstepping",
                    &cut(ab, "t"),
                    &cut(ab, "x1"),
                    style_ab,
                )
                .series_styled("I&I (proposed)", &cut(ii, "t"), &cut(ii, "x1"), style_ii)
                .no_legend()
        });
    save(&fig2, out_dir, "wing_rock_fig2.png", "Fig. 2: control input u(t) (full information dotted, adaptive backstepping dashed, I&I solid), a detail without the backstepping peak, and x1(t)", &mut figures)?;

    // Table.
    let perf: Vec<Performance> = runs
        .iter()
        .map(sim::performance)
        .collect::<Result<_, _>>()?;
    let mut table = String::from(
        "| controller | settling time of x1 (2 % band: 0.008 rad) | peak abs(u) | ISE of x1 [rad^2 s] | final abs(x1) |\n|---|---|---|---|---|\n",
    );
    for (name, p) in [
        "I&I",
        "full information",
        "adaptive backstepping (Gamma = I)",
    ]
    .iter()
    .zip(&perf)
    {
        let _ = writeln!(
            table,
            "| {name} | {} | {:.3} | {:.4} | {:.1e} |",
            fmt_settling(p),
            p.peak_u,
            p.ise,
            p.final_x1
        );
    }
    // Γ table for the backstepping comparator.
    let mut gamma_table = String::from(
        "| backstepping Gamma | settling time | peak abs(u) | ISE of x1 |\n|---|---|---|---|\n",
    );
    let mut ab_settling = Vec::new();
    for g in [0.1, 1.0, 10.0, 100.0] {
        let bl = BacksteppingLoop {
            ctrl: AdaptiveBackstepping {
                gamma: g,
                ..AdaptiveBackstepping::default()
            },
            theta: THETA,
        };
        let p = sim::performance(&sim::backstepping(&bl, &spec)?)?;
        let _ = writeln!(
            gamma_table,
            "| {g} I | {} | {:.1} | {:.4} |",
            fmt_settling(&p),
            p.peak_u,
            p.ise
        );
        ab_settling.push((g, p.settling, p.peak_u));
    }
    std::fs::create_dir_all(out_dir)?;
    std::fs::write(
        out_dir.join("wing_rock_table.md"),
        format!("{table}\n{gamma_table}"),
    )?;

    // Claims.
    let t_un = col(&un, "t")?;
    let amp = limit_cycle_amplitude(&t_un, &ux1, 40.0);
    claim(
        "uncontrolled plant (u = 0) settles on the wing-rock limit cycle (DESIGN.md: about 0.6 rad from x1(0) = 0.4)",
        format!("max abs(x1) over t in [40, 60] s = {amp:.4} rad (criterion: within 0.05 of 0.6)"),
        (amp - 0.6).abs() < 0.05,
    );
    let dx = col(ii, "x1")?
        .iter()
        .zip(col(fi, "x1")?)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    claim(
        "the I&I response recovers the full-information one",
        format!(
            "max abs(x1_II - x1_FI) = {dx:.4} rad = {:.1} % of x1(0) (criterion: < 10 %); settling {} vs {}, ISE {:.4} vs {:.4}",
            100.0 * dx / 0.4, fmt_settling(&perf[0]), fmt_settling(&perf[1]), perf[0].ise, perf[1].ise
        ),
        dx < 0.04,
    );
    let th_end: [f64; 5] = core::array::from_fn(|i| {
        ii.channel(&format!("theta_hat_{i}"))
            .and_then(|c| c.last().copied())
            .unwrap_or(f64::NAN)
    });
    let tail = sim::linearised_tail_rate(&WingRock::default(), &THETA, &th_end).unwrap_or(f64::NAN);
    let faster = match (perf[0].settling, perf[2].settling) {
        (Some(a), Some(b)) => a < b,
        _ => false,
    };
    claim(
        "the I&I controller is considerably faster than adaptive backstepping",
        format!(
            "settling time (2 % band) I&I {} vs backstepping (Gamma = I) {}; backstepping over Gamma: {} (I&I peak abs(u) {:.1}; substitute data, the book's Gamma is not available; the I&I tail: the loop linearised at the final estimate, whose unexcited components stay wrong, has its slowest mode at {:.2} 1/s)",
            fmt_settling(&perf[0]), fmt_settling(&perf[2]),
            ab_settling
                .iter()
                .map(|(g, s, pu)| format!(
                    "{g}: {} (peak abs(u) {pu:.1})",
                    s.map_or("-".into(), |s| format!("{s:.2} s"))
                ))
                .collect::<Vec<_>>()
                .join(", "),
            perf[0].peak_u,
            tail
        ),
        faster,
    );
    // γ sweep.
    let mut gtab = String::new();
    let mut prev = f64::INFINITY;
    let mut monotone = true;
    for g in [1.0, 10.0, 100.0, 1000.0] {
        let r = sim::iandi(
            &WingRock {
                gamma: g,
                ..WingRock::default()
            },
            &spec,
        )?;
        let td = decay_time(&r, "psi_z", 0.1).unwrap_or(f64::INFINITY);
        let p = sim::performance(&r)?;
        monotone &= td < prev;
        prev = td;
        let _ = write!(
            gtab,
            "gamma {g}: {td:.4} s (x1 settles {}); ",
            fmt_settling(&p)
        );
    }
    claim(
        "the speed of adaptation is tied to gamma (faster decay of the perturbation psi^T z with larger gamma)",
        format!("time for abs(psi^T z) to stay below 10 % of its peak: {gtab}criterion: strictly decreasing in gamma"),
        monotone,
    );
    // Central differences with spacing h are accurate to about (s h)^2 / 6 for
    // a mode of rate s; the fastest z mode is gamma |psi|^2 <= 100 * 1.2: with
    // h = 0.1 ms that is 2.4e-5 relative. The run is the first second (z moves).
    let fine = sim::iandi(
        &WingRock::default(),
        &RunSpec {
            t_end: 1.0,
            dt: 1e-4,
            rtol: 1e-10,
            ..spec
        },
    )?;
    match zdot_check(&WingRock::default(), &fine) {
        Some((fd, gen)) => claim(
            "off-the-manifold dynamics zdot = -gamma psi psi^T z (24)",
            format!("generated off_manifold vs formula: max rel. deviation {gen:.1e} (criterion 1e-12); recorded z (central differences, 0.1 ms, first 1 s) vs formula: {fd:.1e} (criterion 1e-4)"),
            gen < 1e-12 && fd < 1e-4,
        ),
        None => claim("off-the-manifold dynamics zdot = -gamma psi psi^T z (24)", "channels missing".into(), false),
    }
    let bounded = runs.iter().all(|r| {
        r.names().iter().all(|n| {
            r.channel(n)
                .is_some_and(|c| c.iter().all(|v| v.is_finite() && v.abs() < 1e3))
        })
    });
    let x1_final = perf.iter().map(|p| p.final_x1).fold(0.0, f64::max);
    claim(
        "all closed-loop signals bounded and x1 -> 0 (three controllers)",
        format!("every recorded signal finite and below 1e3; max final abs(x1) at 10 s = {x1_final:.1e} rad (criterion < 1e-6)"),
        bounded && x1_final < 1e-6,
    );
    claim(
        "all three controllers settle within the 10 s run (table in wing_rock_table.md)",
        table.lines().skip(2).collect::<Vec<_>>().join(" "),
        perf.iter().all(|p| p.settling.is_some()),
    );
    Ok(Reproduction { figures, claims })
}
