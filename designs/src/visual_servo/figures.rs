//! The figures of section 4 from simulated [`Recording`]s (PNG via the runtime's
//! [`Figure`]).

use std::path::Path;

use iandi_runtime::plot::{Figure, Line, PlotError, Style};
use iandi_runtime::Recording;

use super::robot::TwoLinkArm;
use super::sim::Scenario;

fn ch<'a>(rec: &'a Recording, name: &str) -> &'a [f64] {
    rec.channel(name).unwrap_or(&[])
}

/// Samples of `rec` with `t <= t_max` (the recordings are sorted in time).
fn upto(rec: &Recording, t_max: f64) -> usize {
    ch(rec, "t")
        .iter()
        .take_while(|&&t| t <= t_max + 1e-9)
        .count()
}

fn log10(v: &[f64]) -> Vec<f64> {
    v.iter()
        .map(|x| if *x > 0.0 { x.log10() } else { f64::NAN })
        .collect()
}

fn marker(i: usize) -> Style {
    Style::color(i).line(Line::Markers).width(3)
}

/// Fig. 4: `x1(t)`, `x2(t)` for the set point `x* = (0.1, 0.1)`.
pub fn fig4(rec: &Recording, t_max: f64, path: &Path) -> Result<(), PlotError> {
    let n = upto(rec, t_max);
    let t = &ch(rec, "t")[..n];
    let xs = ch(rec, "xs1").first().copied().unwrap_or(0.1);
    let ys = ch(rec, "xs2").first().copied().unwrap_or(0.1);
    Figure::new("Fig. 4: normalised image output, set point x* = (0.1, 0.1) (robot + camera)")
        .panel("x1 (image)", |p| {
            p.series("x1(t)", t, &ch(rec, "x1")[..n])
                .hline("x1* = 0.1", xs)
        })
        .panel("x2 (image)", |p| {
            p.series("x2(t)", t, &ch(rec, "x2")[..n])
                .hline("x2* = 0.1", ys)
        })
        .save(path)
}

/// Image-plane trajectories `x2` against `x1`, with the references marked:
/// the set point, and the circle (first 20 s and the last reference period).
pub fn image_plane(set: &Recording, track: &Recording, path: &Path) -> Result<(), PlotError> {
    let x0 = [ch(set, "x1")[0], ch(set, "x2")[0]];
    let xs = [ch(set, "xs1")[0], ch(set, "xs2")[0]];
    let n0 = upto(track, 20.0);
    let t = ch(track, "t");
    let t_end = t.last().copied().unwrap_or(0.0);
    // one period of the 2 rad/s circle at the end of the run
    let i1 = t.len() - (t.len() - upto(track, t_end - core::f64::consts::PI)).max(1);
    let tail = |c: &str| &ch(track, c)[i1..];
    Figure::new("Image-plane trajectories (robot + camera)")
        .columns(2)
        .trajectory2d("x1 (image)", "x2 (image)", |p| {
            p.title("set point (Fig. 4 scenario)")
                .series_styled("x(t)", ch(set, "x1"), ch(set, "x2"), Style::color(0))
                .series_styled("x(0)", &x0[..1], &x0[1..], marker(6))
                .series_styled("x* = (0.1, 0.1)", &xs[..1], &xs[1..], marker(1).width(5))
        })
        .trajectory2d("x1 (image)", "x2 (image)", |p| {
            p.title("tracking a circle, a = 0.7, a_m = 0.5")
                .series_styled(
                    "x(t), 0-20 s",
                    &ch(track, "x1")[..n0],
                    &ch(track, "x2")[..n0],
                    Style::color(0).width(1),
                )
                .series_styled(
                    &format!(
                        "x(t), last period (t > {:.0} s)",
                        t_end - core::f64::consts::PI
                    ),
                    tail("x1"),
                    tail("x2"),
                    Style::color(2).width(3),
                )
                .series_styled(
                    "x*(t)",
                    tail("xs1"),
                    tail("xs2"),
                    Style::color(1).line(Line::Dashed),
                )
        })
        .save(path)
}

/// The estimate `θ_hat + β` against the true `θ`, and `z`, for the set point.
pub fn estimate(set: &Recording, set_t: f64, path: &Path) -> Result<(), PlotError> {
    let n = upto(set, set_t);
    let t = &ch(set, "t")[..n];
    let theta = ch(set, "theta").first().copied().unwrap_or(1.0);
    let z_lim = ch(set, "z_limit").first().copied().unwrap_or(0.0);
    Figure::new("Set point: camera-angle estimate θ_hat + β(s) vs the true θ = 1 rad")
        .panel("angle [rad]", |p| {
            p.series(
                "θ_hat + β(s) (used by the law)",
                t,
                &ch(set, "theta_est")[..n],
            )
            .series("θ_hat", t, &ch(set, "theta_hat")[..n])
            .hline("θ = 1 rad", theta)
            .ylim(-0.1, 1.1)
        })
        .panel("z = θ_hat − θ + β [rad]", |p| {
            p.series("z", t, &ch(set, "z")[..n])
                .hline("−arccos(a_m/a)", z_lim)
                .ylim(-1.1, 0.0)
        })
        .save(path)
}

/// Tracking errors on a log scale and `z`: for `a ≠ a_m`, `|x̃|` and
/// `|x̃ − w|` with `w` of (29) for the stable limit angle and as printed; for
/// `a = a_m`, `|x̃|` and `z → 0`.
pub fn tracking(mismatch: &Recording, nominal: &Recording, path: &Path) -> Result<(), PlotError> {
    let t = ch(mismatch, "t");
    let tn = ch(nominal, "t");
    let z_lim = ch(mismatch, "z_limit").first().copied().unwrap_or(0.0);
    Figure::new("Tracking a circle (radius 0.1, 2 rad/s): error vs the solution w of (29)")
        .size(900, 1000)
        .panel("log10, a = 0.7 ≠ a_m", |p| {
            p.series("|x − x*|", t, &log10(ch(mismatch, "e_norm")))
                .series(
                    "|x − x* − w|, z∞ = −arccos(a_m/a)",
                    t,
                    &log10(ch(mismatch, "e_minus_w")),
                )
                .series(
                    "|x − x* − w|, (29) as printed",
                    t,
                    &log10(ch(mismatch, "e_minus_w_printed")),
                )
                .ylim(-8.0, 2.5)
        })
        .panel("z, a ≠ a_m [rad]", |p| {
            p.series("z = θ_hat − θ + β", t, ch(mismatch, "z"))
                .hline("−arccos(a_m/a)", z_lim)
                .ylim(z_lim - 0.25, z_lim + 0.1)
        })
        .panel("log10, a = a_m = 0.5", |p| {
            p.series("|x − x*|", tn, &log10(ch(nominal, "e_norm")))
                .ylim(-2.5, -0.5)
        })
        .panel("z, a = a_m [rad]", |p| {
            p.series("z = θ_hat − θ + β", tn, ch(nominal, "z"))
                .hline("0", 0.0)
                .ylim(-1.05, 0.3)
        })
        .save(path)
}

/// Robot configuration snapshots (links drawn at several instants) and the
/// tip path in the robot plane.
pub fn robot_snapshots(
    rec: &Recording,
    sc: &Scenario,
    times: &[f64],
    path: &Path,
) -> Result<(), PlotError> {
    let arm: TwoLinkArm = sc.arm;
    let t = ch(rec, "t");
    let (q1, q2) = (ch(rec, "q1"), ch(rec, "q2"));
    let k_star = sc.camera.to_plane(&sc.reference.position(0.0));
    let axis = sc.camera.plane_offset;
    // the upper part of the reach circle (the motion stays in y > 0)
    let (r_max, n) = (arm.reach().1, 61);
    let circle: (Vec<f64>, Vec<f64>) = (0..n)
        .map(|i| {
            let a = -0.1 + i as f64 * (core::f64::consts::PI + 0.2) / (n - 1) as f64;
            (r_max * a.cos(), r_max * a.sin())
        })
        .unzip();
    let mut shots = Vec::new();
    for &ts in times {
        if let Some(i) = t.iter().position(|&x| x >= ts - 1e-9) {
            let q = [q1[i], q2[i]];
            let (e, k) = (arm.elbow(&q), arm.forward(&q));
            shots.push((
                format!("t = {} s", t[i]),
                [0.0, e[0], k[0]],
                [0.0, e[1], k[1]],
            ));
        }
    }
    Figure::new("Two-link robot, set point: configurations at several instants")
        .size(1000, 620)
        .trajectory2d("robot x [m]", "robot y [m]", |mut p| {
            p = p
                .series_styled(
                    "reach |k| = l1 + l2",
                    &circle.0,
                    &circle.1,
                    Style::rgb(170, 170, 170).line(Line::Dotted).width(1),
                )
                .series_styled(
                    "tip path k(q(t))",
                    ch(rec, "k1"),
                    ch(rec, "k2"),
                    Style::rgb(120, 120, 120).width(1),
                );
            for (i, (name, xs, ys)) in shots.iter().enumerate() {
                let c = [0, 2, 4, 3, 5, 1][i % 6];
                p = p.series_styled(name, xs, ys, Style::color(c).width(3));
            }
            p.series_styled(
                "k* (target)",
                &[k_star[0]],
                &[k_star[1]],
                marker(1).width(5),
            )
            .series_styled("optical axis (theta_1)", &[axis[0]], &[axis[1]], marker(6))
        })
        .save(path)
}
