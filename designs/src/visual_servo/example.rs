//! `visual-servo` in the command line: scenarios, simulation and the
//! reproduction of section 4 (figures and claims).

use std::path::Path;

use iandi_runtime::{Derivation, Recording, SimError};

use super::asymptote::{limit_angle, LimitAngle};
use super::figures;
use super::laws::ServoController;
use super::sim::{scenario, scenarios, simulate_image, simulate_robot, Scenario};
use crate::registry::{
    Claim, Example, ExampleError, FigureOut, Reproduction, RunOptions, ScenarioInfo,
};

const NAME: &str = "visual-servo";

/// Section 4: visual servoing of a planar two-link robot with an uncalibrated
/// fixed camera (Proposition 1).
#[derive(Clone, Copy, Debug, Default)]
pub struct VisualServoExample;

/// The controller the simulations run, with nominal scale `a_m`.
pub fn controller(a_m: f64) -> impl ServoController + Copy {
    super::laws::HandProposition1 { a_m }
}

fn last(rec: &Recording, name: &str) -> f64 {
    rec.channel(name)
        .and_then(|c| c.last().copied())
        .unwrap_or(f64::NAN)
}

/// Value of channel `name` at the first sample with `t >= t0`.
fn at(rec: &Recording, name: &str, t0: f64) -> f64 {
    match (rec.time(), rec.channel(name)) {
        (Some(t), Some(c)) => t
            .iter()
            .position(|&x| x >= t0 - 1e-9)
            .map_or(f64::NAN, |i| c[i]),
        _ => f64::NAN,
    }
}

/// Largest value of channel `name` over `t >= t0`.
fn max_after(rec: &Recording, name: &str, t0: f64) -> f64 {
    match (rec.time(), rec.channel(name)) {
        (Some(t), Some(c)) => t
            .iter()
            .zip(c)
            .filter(|(t, _)| **t >= t0 - 1e-9)
            .map(|(_, v)| *v)
            .fold(f64::NEG_INFINITY, f64::max),
        _ => f64::NAN,
    }
}

/// Largest image-plane distance between two recordings on the same time grid.
pub fn max_image_gap(a: &Recording, b: &Recording) -> f64 {
    let (Some(a1), Some(a2), Some(b1), Some(b2)) = (
        a.channel("x1"),
        a.channel("x2"),
        b.channel("x1"),
        b.channel("x2"),
    ) else {
        return f64::NAN;
    };
    if a1.len() != b1.len() {
        return f64::INFINITY;
    }
    (0..a1.len())
        .map(|i| (a1[i] - b1[i]).hypot(a2[i] - b2[i]))
        .fold(0.0, f64::max)
}

fn run(sc: &Scenario) -> Result<Recording, SimError> {
    simulate_robot(sc, controller(sc.a_m), None, None)
}

fn get(name: &str) -> Result<Scenario, ExampleError> {
    scenario(name).ok_or_else(|| format!("no scenario `{name}`").into())
}

impl Example for VisualServoExample {
    fn name(&self) -> &'static str {
        NAME
    }

    fn title(&self) -> &'static str {
        "Visual servoing of a two-link robot, uncalibrated camera (section 4)"
    }

    fn derivations(&self) -> Vec<&'static Derivation> {
        Vec::new()
    }

    fn scenarios(&self) -> Vec<ScenarioInfo> {
        scenarios()
            .into_iter()
            .map(|s| ScenarioInfo {
                name: s.name,
                description: s.description,
            })
            .collect()
    }

    fn simulate(&self, name: &str, opts: &RunOptions) -> Result<Recording, SimError> {
        let sc = scenario(name).ok_or_else(|| SimError::InvalidInput {
            message: format!("visual-servo has no scenario `{name}`"),
        })?;
        simulate_robot(&sc, controller(sc.a_m), opts.rtol, opts.t_end)
    }

    fn reproduce(&self, out_dir: &Path) -> Result<Reproduction, ExampleError> {
        let (set_sc, mis_sc, nom_sc, sing_sc) = (
            get("setpoint")?,
            get("track-mismatch")?,
            get("track-nominal")?,
            get("singular")?,
        );
        let set = run(&set_sc)?;
        let set_image = simulate_image(&set_sc, controller(set_sc.a_m), None, None)?;
        let mis = run(&mis_sc)?;
        let mis_image = simulate_image(&mis_sc, controller(mis_sc.a_m), None, None)?;
        let nom = run(&nom_sc)?;

        let mut out = Reproduction::default();
        let mut fig = |file: &str, caption: &str| {
            out.figures.push(FigureOut {
                path: out_dir.join(file),
                caption: caption.to_string(),
            });
            out_dir.join(file)
        };
        figures::fig4(
            &set,
            10.0,
            &fig(
                "visual_servo_fig4.png",
                "Fig. 4: x1(t), x2(t) -> 0.1 (robot + camera)",
            ),
        )?;
        figures::image_plane(
            &set,
            &mis,
            &fig(
                "visual_servo_image_plane.png",
                "image-plane trajectories: set point and circle tracking",
            ),
        )?;
        figures::estimate(
            &set,
            10.0,
            &fig(
                "visual_servo_estimate.png",
                "set point: theta_hat + beta vs the true theta, and z",
            ),
        )?;
        figures::tracking(
            &mis,
            &nom,
            &fig(
                "visual_servo_tracking.png",
                "tracking: |x - x* - w| -> 0 for (29) with z_inf = -arccos(a_m/a) (not as printed); z -> -arccos(a_m/a); a = a_m: z -> 0, error -> 0 slowly",
            ),
        )?;
        figures::robot_snapshots(
            &set,
            &set_sc,
            &[0.0, 0.5, 1.0, 2.0, 4.0, 20.0],
            &fig(
                "visual_servo_robot.png",
                "robot configurations at t = 0, 0.5, 1, 2, 4, 20 s (set point)",
            ),
        )?;

        let claim = |claim: String, measured: String, pass: bool| Claim {
            example: NAME,
            claim,
            measured,
            pass,
        };
        let e_end = last(&set, "e_norm");
        out.claims.push(claim(
            "Fig. 4: x1, x2 -> x* = (0.1, 0.1) despite theta = 1 rad, theta_hat(0) = 0, a = 0.7 vs a_m = 0.5".into(),
            format!(
                "|x~| = {:.3e} at t = {} s, {:.3e} at t = 5 s (x(0) = ({:.3}, {:.3}))",
                e_end,
                set_sc.t_end,
                at(&set, "e_norm", 5.0),
                at(&set, "x1", 0.0),
                at(&set, "x2", 0.0)
            ),
            e_end < 1e-6,
        ));
        let gap = max_image_gap(&set, &set_image).max(max_image_gap(&mis, &mis_image));
        out.claims.push(claim(
            "the robot loop q' = J(q)^-1 u with camera (25) realises the image model (26) x' = a e^{J theta} u".into(),
            format!("max |x_robot - x_image| = {gap:.2e} over the set-point and tracking runs"),
            gap < 1e-6,
        ));
        let (a, a_m) = (mis_sc.camera.a, mis_sc.a_m);
        let (ew_end, ew_100) = (last(&mis, "e_minus_w"), at(&mis, "e_minus_w", 100.0));
        out.claims.push(claim(
            "(28): tracking with a != a_m, |x~ - w| -> 0 with w the solution of (29), w(0) = x~(0)".into(),
            format!(
                "|x~ - w| = {ew_100:.2e} at t = 100 s, {ew_end:.2e} at t = {} s (|x~| = {:.3e}); w uses z_inf = -arccos(a_m/a)",
                mis_sc.t_end,
                last(&mis, "e_norm")
            ),
            ew_end < 1e-5 && ew_end < 1e-2 * ew_100,
        ));
        let ewp = max_after(&mis, "e_minus_w_printed", mis_sc.t_end - 50.0);
        out.claims.push(claim(
            "(29) as printed, with e^{-J arccos(a_m/a)}".into(),
            format!(
                "|x~ - w_printed| stays at {ewp:.3e} over the last 50 s: the printed sign of arccos is the unstable equilibrium of z"
            ),
            ewp < 1e-3,
        ));
        let z_end = last(&mis, "z");
        let z_stable = limit_angle(a, a_m, LimitAngle::Stable);
        let dz = super::robot::wrap_angle(z_end - z_stable);
        out.claims.push(claim(
            "proof sketch: z -> arccos(a_m/a) (mod 2 pi); here the attracting root is -arccos(a_m/a)".into(),
            format!(
                "z({}) = {z_end:.6} rad, -arccos(a_m/a) = {z_stable:.6} rad (difference {dz:.1e}); +arccos(a_m/a) = {:.6} rad",
                mis_sc.t_end,
                -z_stable
            ),
            dz.abs() < 1e-4,
        ));
        let (en_100, en_end) = (
            max_after(&nom, "e_norm", 100.0),
            max_after(&nom, "e_norm", nom_sc.t_end - 20.0),
        );
        let (zn_100, zn_end) = (at(&nom, "z", 100.0), last(&nom, "z"));
        out.claims.push(claim(
            "a = a_m: x~ -> 0 while tracking (z -> 0)".into(),
            format!(
                "max |x~| after 100 s: {en_100:.3e}, over the last 20 s: {en_end:.3e}; z: {zn_100:.4} -> {zn_end:.4} rad (z' = |s|^2 (1 - cos z) ~ |s|^2 z^2/2: algebraic, slow convergence)"
            ),
            en_end < 0.5 * en_100 && zn_end.abs() < 0.5 * zn_100.abs(),
        ));
        let singular = run(&sing_sc);
        let (pass, measured) = match &singular {
            Err(SimError::Plant { t, message }) => {
                (true, format!("stopped at t = {t:.4} s: {message}"))
            }
            Err(e) => (false, format!("other error: {e}")),
            Ok(_) => (false, "no error: the run completed".to_string()),
        };
        out.claims.push(claim(
            "near-singular robot Jacobian (set point outside the workspace) is an error with time and configuration".into(),
            measured,
            pass,
        ));
        Ok(out)
    }
}
