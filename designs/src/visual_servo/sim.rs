//! The scenarios of section 4 and their simulation into [`Recording`]s.

use iandi_runtime::{solve_dense, Dopri5, Output, Recording, SimError};

use super::asymptote::{limit_angle, LimitAngle};
use super::laws::{s_of, ServoController};
use super::loops::{ImageLoop, RobotLoop, N_LOOP};
use super::reference::Reference;
use super::robot::{wrap_angle, Camera, TwoLinkArm};

/// One simulation set-up: plant, reference, initial condition, horizon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scenario {
    /// Command-line name.
    pub name: &'static str,
    /// What it shows.
    pub description: &'static str,
    /// The reference `x*(t)`.
    pub reference: Reference,
    /// The arm.
    pub arm: TwoLinkArm,
    /// The camera with the *true* `a`, `θ`.
    pub camera: Camera,
    /// Nominal scale `a_m` of the controller.
    pub a_m: f64,
    /// Initial joint angles (rad).
    pub q0: [f64; 2],
    /// Initial estimate `θ̂(0)` (rad).
    pub theta_hat0: f64,
    /// Final time (s).
    pub t_end: f64,
    /// Output spacing of the recording (s).
    pub dt_out: f64,
    /// Relative tolerance of Dopri5.
    pub rtol: f64,
}

/// Absolute tolerance used with every scenario's `rtol`.
pub const ATOL: f64 = 1e-12;

/// The circle of the tracking scenarios: radius 0.1 around `(0.1, 0.1)` at 2 rad/s.
///
/// The adaptation speed is `|s|²`, of the order `|ẋ*|²` once the transient is
/// over; this circle (`|ẋ*| = 0.2`) lets `z` settle within a few hundred
/// seconds. The slow circle of [`SLOW_CIRCLE`] shows the same laws on a time
/// scale of 10⁴ s.
pub const CIRCLE: Reference = Reference::Circle {
    center: [0.1, 0.1],
    radius: 0.1,
    omega: 2.0,
    phase: 0.0,
};

/// A slowly moving reference: radius 0.05 at 0.2 rad/s (`|ẋ*| = 0.01`).
pub const SLOW_CIRCLE: Reference = Reference::Circle {
    center: [0.1, 0.1],
    radius: 0.05,
    omega: 0.2,
    phase: 0.0,
};

const BASE: Scenario = Scenario {
    name: "setpoint",
    description: "Fig. 4: set point x* = (0.1, 0.1), theta = 1 rad, theta_hat(0) = 0, a = 0.7, a_m = 0.5, q(0) = (1.3, -1.3) rad",
    reference: Reference::FIG4,
    arm: TwoLinkArm::PAPER,
    camera: Camera::PAPER,
    a_m: 0.5,
    q0: [1.3, -1.3],
    theta_hat0: 0.0,
    t_end: 20.0,
    dt_out: 0.01,
    rtol: 1e-9,
};

/// All scenarios; the first (Fig. 4) is the default.
pub fn scenarios() -> Vec<Scenario> {
    let nominal_cam = Camera {
        a: 0.5,
        ..Camera::PAPER
    };
    vec![
        BASE,
        Scenario {
            name: "track-mismatch",
            description: "tracking a circle (radius 0.1, 2 rad/s) with a = 0.7 != a_m = 0.5: x~ -> w of (29), z -> -arccos(a_m/a)",
            reference: CIRCLE,
            t_end: 600.0,
            dt_out: 0.05,
            ..BASE
        },
        Scenario {
            name: "track-nominal",
            description: "tracking the same circle with a = a_m = 0.5: z -> 0 and x~ -> 0 (slowly: z' ~ |s|^2 z^2 / 2)",
            reference: CIRCLE,
            camera: nominal_cam,
            t_end: 600.0,
            dt_out: 0.05,
            ..BASE
        },
        Scenario {
            name: "track-slow",
            description: "a slowly moving circle (radius 0.05, 0.2 rad/s), a = 0.7: bounded small error, adaptation on a 1e4 s scale",
            reference: SLOW_CIRCLE,
            t_end: 200.0,
            dt_out: 0.05,
            ..BASE
        },
        Scenario {
            name: "singular",
            description: "a set point outside the workspace image: the arm stretches to q2 -> 0 and the run stops with a near-singular Jacobian error",
            reference: Reference::SetPoint(Camera::PAPER.image(&UNREACHABLE_PLANE)),
            t_end: 20.0,
            ..BASE
        },
    ]
}

/// A robot-plane point outside the 1 m reach; its image is the set point of
/// the `singular` scenario.
pub const UNREACHABLE_PLANE: [f64; 2] = [0.0, 1.3];

/// The scenario called `name`.
pub fn scenario(name: &str) -> Option<Scenario> {
    scenarios().into_iter().find(|s| s.name == name)
}

/// Channels of the image-plane part of a recording (both loops).
pub const IMAGE_CHANNELS: [&str; 21] = [
    "t",
    "x1",
    "x2",
    "xs1",
    "xs2",
    "e1",
    "e2",
    "e_norm",
    "u1",
    "u2",
    "theta_hat",
    "theta_est",
    "theta",
    "z",
    "z_limit",
    "w1",
    "w2",
    "e_minus_w",
    "e_minus_w_printed",
    "s_norm",
    "zdot_paper",
];

/// Extra channels of the robot loop.
pub const ROBOT_CHANNELS: [&str; 5] = ["q1", "q2", "k1", "k2", "det_j"];

fn image_row<C: ServoController>(
    sc: &Scenario,
    ctrl: &C,
    t: f64,
    x: [f64; 2],
    y: &[f64; N_LOOP],
) -> [f64; 21] {
    let r = sc.reference.eval(t);
    let (th, a, a_m) = (y[2], sc.camera.a, ctrl.nominal_scale());
    let u = ctrl.control(&x, th, &r);
    let est = ctrl.estimate(&x, th, &r);
    let z = wrap_angle(est - sc.camera.theta);
    let e = [x[0] - r[0], x[1] - r[1]];
    let s = s_of(&x, &r);
    let s2 = s[0] * s[0] + s[1] * s[1];
    [
        t,
        x[0],
        x[1],
        r[0],
        r[1],
        e[0],
        e[1],
        e[0].hypot(e[1]),
        u[0],
        u[1],
        th,
        est,
        sc.camera.theta,
        z,
        limit_angle(a, a_m, LimitAngle::Stable),
        y[3],
        y[4],
        (e[0] - y[3]).hypot(e[1] - y[4]),
        (e[0] - y[5]).hypot(e[1] - y[6]),
        s2.sqrt(),
        -s2 * ((a / a_m) * z.cos() - 1.0),
    ]
}

/// Most samples a recording gets: a very long `t_end` from the command line
/// coarsens the output spacing instead of exhausting memory.
pub const MAX_SAMPLES: f64 = 2e6;

fn output_spacing(dt_out: f64, t1: f64) -> f64 {
    if t1.is_finite() && t1 > 0.0 {
        dt_out.max(t1 / MAX_SAMPLES)
    } else {
        dt_out
    }
}

fn tolerances(sc: &Scenario, rtol: Option<f64>, t_end: Option<f64>) -> (Dopri5, f64) {
    let rtol = rtol.unwrap_or(sc.rtol);
    (
        Dopri5::new(rtol, ATOL).with_max_steps(2_000_000),
        t_end.unwrap_or(sc.t_end),
    )
}

/// Simulates the robot (the real plant) under `ctrl`; the recording has
/// [`IMAGE_CHANNELS`] then [`ROBOT_CHANNELS`].
///
/// `SimError::Plant` when the arm reaches a near-singular configuration.
pub fn simulate_robot<C: ServoController>(
    sc: &Scenario,
    ctrl: C,
    rtol: Option<f64>,
    t_end: Option<f64>,
) -> Result<Recording, SimError> {
    let lp = RobotLoop::new(sc.arm, sc.camera, ctrl, sc.reference);
    let y0 = lp.initial(sc.q0, sc.theta_hat0);
    let (method, t1) = tolerances(sc, rtol, t_end);
    let mut names: Vec<&str> = IMAGE_CHANNELS.to_vec();
    names.extend(ROBOT_CHANNELS);
    let mut rec = Recording::new(&names);
    let dt = output_spacing(sc.dt_out, t1);
    rec.reserve((t1 / dt) as usize + 2);
    let mut row = Vec::with_capacity(names.len());
    solve_dense(&lp, 0.0, y0, t1, &method, Output::Every(dt), |t, y| {
        let q = [y[0], y[1]];
        let k = sc.arm.forward(&q);
        row.clear();
        row.extend(image_row(sc, &lp.controller, t, sc.camera.image(&k), y));
        row.extend([q[0], q[1], k[0], k[1], sc.arm.jacobian_det(&q)]);
        // the width is fixed by construction
        let _ = rec.push(&row);
    })?;
    Ok(rec)
}

/// Simulates the image model (26) `ẋ = a e^{Jθ} u` from the robot's initial
/// image point under `ctrl`; the recording has [`IMAGE_CHANNELS`].
pub fn simulate_image<C: ServoController>(
    sc: &Scenario,
    ctrl: C,
    rtol: Option<f64>,
    t_end: Option<f64>,
) -> Result<Recording, SimError> {
    let lp = ImageLoop {
        camera: sc.camera,
        controller: ctrl,
        reference: sc.reference,
    };
    let x0 = sc.camera.image(&sc.arm.forward(&sc.q0));
    let y0 = lp.initial(x0, sc.theta_hat0);
    let (method, t1) = tolerances(sc, rtol, t_end);
    let mut rec = Recording::new(&IMAGE_CHANNELS);
    let dt = output_spacing(sc.dt_out, t1);
    rec.reserve((t1 / dt) as usize + 2);
    solve_dense(&lp, 0.0, y0, t1, &method, Output::Every(dt), |t, y| {
        let _ = rec.push(&image_row(sc, &lp.controller, t, [y[0], y[1]], y));
    })?;
    Ok(rec)
}
