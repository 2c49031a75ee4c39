//! Adapters between the `design!`-generated laws and the composed loop: they
//! build each design's measured vector `y` and reference vector `r` (in the
//! generated `*_NAMES` order) from the loop's signals, and configure the designs
//! with the loop's gains, so that the loop can run the generated code
//! ([`super::closed_loop::LawSource::Generated`]).

use super::airspeed::{AirspeedCubic, AirspeedLinear};
use super::attitude::Attitude;
use super::guidance::{ArcGuidance, LineGuidance};
use super::laws::{AirspeedGains, AirspeedVariant, AttitudeGains};
use iandi_runtime::Derivation;

/// The attitude design configured with the loop's gains and the plant's known
/// constants (inertia, control derivatives).
pub fn attitude_design(g: &AttitudeGains, a: &super::aerosonde::Aerosonde) -> Attitude {
    Attitude {
        jx: a.jx,
        jy: a.jy,
        jz: a.jz,
        jxz: a.jxz,
        b: a.b,
        c: a.c,
        cla: a.c_ell_da,
        clr: a.c_ell_dr,
        cme: a.c_m_de,
        cna: a.c_n_da,
        cnr: a.c_n_dr,
        k1a: g.k1[0],
        k1b: g.k1[1],
        k1c: g.k1[2],
        k2a: g.k2[0],
        k2b: g.k2[1],
        k2c: g.k2[2],
        g1: g.gamma[0],
        g2: g.gamma[1],
        g3: g.gamma[2],
    }
}

/// The airspeed designs configured with the loop's gains.
pub fn airspeed_cubic(g: &AirspeedGains) -> AirspeedCubic {
    AirspeedCubic {
        m: g.mass,
        g: super::aerosonde::GRAVITY,
        k: g.k,
        g1: g.gamma[0],
        g2: g.gamma[1],
        g3: g.gamma[2],
    }
}

/// See [`airspeed_cubic`].
pub fn airspeed_linear(g: &AirspeedGains) -> AirspeedLinear {
    AirspeedLinear {
        m: g.mass,
        g: super::aerosonde::GRAVITY,
        k: g.k,
        g1: g.gamma[0],
        g2: g.gamma[1],
        g3: g.gamma[2],
    }
}

/// Attitude: `y = [φ, θ, ψ, h]`, `r = [φ_d, φ̇_d, φ̈_d, q̄S]` (the generated order).
///
/// `limit`: optional surface-command limit known to the controller (rad); the
/// command is clipped and the update law sees the clipped command (anti-windup).
/// `None` (the default of the loop) is the paper's design, which does not know
/// the actuators' limits.
pub fn attitude_step(
    d: &Attitude,
    y: &[f64; 6],
    theta_hat: &[f64; 6],
    r: &[f64; 10],
    limit: Option<f64>,
) -> ([f64; 3], [f64; 6], [f64; 3]) {
    let mut u = d.control(y, theta_hat, r);
    if let Some(l) = limit {
        for v in u.iter_mut() {
            *v = v.clamp(-l, l);
        }
    }
    let w = d.update(y, theta_hat, &u, r);
    let m = d.outputs(y, theta_hat, &u, r);
    (u, w, m)
}

/// Airspeed: `y = ν`, `r = [ω, φ, θ, V_d, V̇_d]`.
pub fn airspeed_step(
    variant: AirspeedVariant,
    g: &AirspeedGains,
    y: &[f64; 3],
    f_hat: &[f64; 3],
    r: &[f64; 7],
) -> (f64, [f64; 3], [f64; 3]) {
    match variant {
        AirspeedVariant::Cubic => {
            let d = airspeed_cubic(g);
            let u = d.control(y, f_hat, r);
            (u[0], d.update(y, f_hat, &u, r), d.estimate(y, f_hat, r))
        }
        AirspeedVariant::Linear => {
            let d = airspeed_linear(g);
            let u = d.control(y, f_hat, r);
            (u[0], d.update(y, f_hat, &u, r), d.estimate(y, f_hat, r))
        }
    }
}

/// Line guidance (57): `(λ, γ)` for `y = [x, y, h]`, `r = [a, b, c, h_d, V1, V2]`.
pub fn line_lambda_gamma(kp: f64, kh: f64, y: &[f64; 3], r: &[f64; 6]) -> [f64; 2] {
    LineGuidance { kp, kh }.control(y, &[], r)
}

/// Arc guidance (58): `(λ, γ)` for `y = [x, y, h]`, `r = [a, b, c, dir, h_d, V1, V2]`.
pub fn arc_lambda_gamma(kp: f64, kh: f64, y: &[f64; 3], r: &[f64; 7]) -> [f64; 2] {
    ArcGuidance { kp, kh }.control(y, &[], r)
}

/// The derivations of the flight designs (attitude, both airspeed designs, both
/// guidance laws).
pub fn derivations() -> Vec<&'static Derivation> {
    vec![
        Attitude::derivation(),
        AirspeedCubic::derivation(),
        AirspeedLinear::derivation(),
        LineGuidance::derivation(),
        ArcGuidance::derivation(),
    ]
}
