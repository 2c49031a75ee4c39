//! Hand transcription of the paper's section-6 laws, written directly from
//! equations (38)–(50). The `design!` blocks in [`super::attitude`] and
//! [`super::airspeed`] must agree with these numerically (tests/flight.rs), and the
//! closed loop can run either.
//!
//! Conventions (shared with the design blocks):
//! * attitude design state: Euler angles `φ = [φ, θ, ψ]` and the body angular
//!   momentum `h = I ω` (`h_i = I_i ω`, the argument of the paper's ρ_i); ω = I⁻¹h;
//! * `M_i = ϑ_iᵀ ρ_i + (B δ_f)_i` with `ρ_i = [1, h_i]`, `β_i = γ_i ∫ρ_i dh_i =
//!   γ_i [h_i, h_i²/2]`, so `∂β_i/∂h_i = γ_i ρ_i` and `ż_i = −γ_i ρ_i ρ_iᵀ z_i` (46);
//! * `I ω̇ = S(ω) I ω + M` with `S(ω) I ω = h × ω` (38);
//! * tracking errors `φ̃ = φ − φ_d`, `ω̃ = ω − R(φ)⁻¹ φ̇_d`; the control makes
//!   `I ω̇ = I ω̇_d − R(φ)ᵀ K1 φ̃ − K2 ω̃` when `z = 0` (the paper's δ_f with
//!   κ = I⁻¹R1ᵀK1φ̃ and ⋆ the feed-forward of ω̇_d, K2 acting on ω̃), which makes
//!   `H = ½ φ̃ᵀ K1 φ̃ + ½ ω̃ᵀ I ω̃` decrease: `Ḣ = −ω̃ᵀ K2 ω̃`.

use super::aerosonde::{cross, matvec, solve3, GRAVITY};

/// Gains and known constants of the attitude design.
#[derive(Clone, Debug, PartialEq)]
pub struct AttitudeGains {
    /// Inertia matrix (known).
    pub inertia: [[f64; 3]; 3],
    /// Its inverse.
    pub inertia_inv: [[f64; 3]; 3],
    /// K1 = diag(k1) (N·m/rad).
    pub k1: [f64; 3],
    /// K2 = diag(k2) (N·m·s/rad).
    pub k2: [f64; 3],
    /// Adaptation gains γ_i.
    pub gamma: [f64; 3],
}

/// R(φ) of (38): `φ̇ = R(φ) ω`.
pub fn euler_r(phi: f64, theta: f64) -> [[f64; 3]; 3] {
    let (sp, cp) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let tt = st / ct;
    [
        [1.0, sp * tt, cp * tt],
        [0.0, cp, -sp],
        [0.0, sp / ct, cp / ct],
    ]
}

/// R(φ)⁻¹ (the paper's R1(φ)⁻¹).
pub fn euler_r_inv(phi: f64, theta: f64) -> [[f64; 3]; 3] {
    let (sp, cp) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    [[1.0, 0.0, -st], [0.0, cp, sp * ct], [0.0, -sp, cp * ct]]
}

/// d/dt R(φ)⁻¹ given φ̇, θ̇.
pub fn euler_r_inv_dot(phi: f64, theta: f64, phid: f64, thetad: f64) -> [[f64; 3]; 3] {
    let (sp, cp) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    [
        [0.0, 0.0, -ct * thetad],
        [0.0, -sp * phid, cp * ct * phid - sp * st * thetad],
        [0.0, -cp * phid, -sp * ct * phid - cp * st * thetad],
    ]
}

fn transpose(a: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut t = [[0.0; 3]; 3];
    for (i, row) in a.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            t[j][i] = *v;
        }
    }
    t
}

/// Inputs of the attitude law: measured `[φ, θ, ψ, p, q, r]`, estimator state ϑ̂
/// (6 = [ϑ_1; ϑ_2; ϑ_3], two each), references φ_d, φ̇_d, φ̈_d and the control matrix B.
#[derive(Clone, Copy, Debug)]
pub struct AttitudeIn<'a> {
    /// Euler angles.
    pub euler: [f64; 3],
    /// Body rates.
    pub omega: [f64; 3],
    /// ϑ̂.
    pub theta_hat: &'a [f64; 6],
    /// φ_d.
    pub euler_d: [f64; 3],
    /// φ̇_d.
    pub euler_d_dot: [f64; 3],
    /// φ̈_d.
    pub euler_d_ddot: [f64; 3],
    /// B (known control matrix).
    pub b: [[f64; 3]; 3],
}

/// Output of the attitude law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeOut {
    /// δ_f = [δa, δe, δr] (rad).
    pub delta: [f64; 3],
    /// ϑ̂̇ (update law (45)).
    pub theta_hat_dot: [f64; 6],
    /// Estimated aerodynamic moment `ϑ_estᵀ ρ` (N·m), for plots.
    pub moment_est: [f64; 3],
}

/// The attitude controller (39)–(45). `None` if B is singular.
pub fn attitude(g: &AttitudeGains, a: &AttitudeIn<'_>) -> Option<AttitudeOut> {
    let h = matvec(&g.inertia, &a.omega);
    let [ph, th, _] = a.euler;
    let r = euler_r(ph, th);
    let rinv = euler_r_inv(ph, th);
    let eul_dot = matvec(&r, &a.omega);
    let rinv_dot = euler_r_inv_dot(ph, th, eul_dot[0], eul_dot[1]);
    let wd = matvec(&rinv, &a.euler_d_dot);
    let t1 = matvec(&rinv_dot, &a.euler_d_dot);
    let t2 = matvec(&rinv, &a.euler_d_ddot);
    let wd_dot = [t1[0] + t2[0], t1[1] + t2[1], t1[2] + t2[2]];
    let iwd_dot = matvec(&g.inertia, &wd_dot);
    let e = [
        a.euler[0] - a.euler_d[0],
        a.euler[1] - a.euler_d[1],
        a.euler[2] - a.euler_d[2],
    ];
    let k1e = [g.k1[0] * e[0], g.k1[1] * e[1], g.k1[2] * e[2]];
    let rtk1e = matvec(&transpose(&r), &k1e);
    let hxw = cross(&h, &a.omega);
    // Desired I ω̇ and the estimated moments.
    let mut iwdot_des = [0.0; 3];
    let mut m_est = [0.0; 3];
    let mut est = [[0.0; 2]; 3];
    for i in 0..3 {
        let wt = a.omega[i] - wd[i];
        iwdot_des[i] = iwd_dot[i] - rtk1e[i] - g.k2[i] * wt;
        let beta = [g.gamma[i] * h[i], g.gamma[i] * h[i] * h[i] / 2.0];
        est[i] = [
            a.theta_hat[2 * i] + beta[0],
            a.theta_hat[2 * i + 1] + beta[1],
        ];
        m_est[i] = est[i][0] + est[i][1] * h[i];
    }
    // B δ = I ω̇_des − h×ω − ϑ_estᵀρ.
    let rhs = [
        iwdot_des[0] - hxw[0] - m_est[0],
        iwdot_des[1] - hxw[1] - m_est[1],
        iwdot_des[2] - hxw[2] - m_est[2],
    ];
    let delta = solve3(&a.b, &rhs)?;
    // (45): ϑ̂̇_i = −γ_i ρ_i [I_i ω̇ + Δ_i], the bracket = (h×ω + ϑ_estᵀρ + Bδ)_i.
    let bd = matvec(&a.b, &delta);
    let mut w = [0.0; 6];
    for i in 0..3 {
        let bracket = hxw[i] + m_est[i] + bd[i];
        w[2 * i] = -g.gamma[i] * bracket;
        w[2 * i + 1] = -g.gamma[i] * h[i] * bracket;
    }
    Some(AttitudeOut {
        delta,
        theta_hat_dot: w,
        moment_est: m_est,
    })
}

/// The off-manifold dynamics (46) of the attitude estimator: `ż_i = −γ_i ρ_i ρ_iᵀ z_i`.
pub fn attitude_zdot(g: &AttitudeGains, omega: [f64; 3], z: &[f64; 6]) -> [f64; 6] {
    let h = matvec(&g.inertia, &omega);
    let mut out = [0.0; 6];
    for i in 0..3 {
        let rho = [1.0, h[i]];
        let rz = rho[0] * z[2 * i] + rho[1] * z[2 * i + 1];
        out[2 * i] = -g.gamma[i] * rho[0] * rz;
        out[2 * i + 1] = -g.gamma[i] * rho[1] * rz;
    }
    out
}

/// Which β̃ of section 6.2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AirspeedVariant {
    /// κ(V) = k, β̃_i = γ_i ν_i³.
    Cubic,
    /// κ(V) = k V², β̃_i = γ_i ν_i.
    Linear,
}

/// Gains of the airspeed design.
#[derive(Clone, Debug, PartialEq)]
pub struct AirspeedGains {
    /// Mass (known).
    pub mass: f64,
    /// k of κ(V).
    pub k: f64,
    /// γ_i.
    pub gamma: [f64; 3],
    /// Which β̃.
    pub variant: AirspeedVariant,
}

/// Output of the airspeed law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirspeedOut {
    /// Thrust command T_x (N).
    pub thrust: f64,
    /// F̂̇.
    pub f_hat_dot: [f64; 3],
    /// F_est = F̂ + β̃(ν) (N).
    pub f_est: [f64; 3],
}

/// ε(φ, θ) of (47).
pub fn gravity_dir(phi: f64, theta: f64) -> [f64; 3] {
    let (sp, cp) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    [-st, sp * ct, cp * ct]
}

/// β̃(ν) and its (diagonal) Jacobian.
pub fn airspeed_beta(g: &AirspeedGains, nu: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let mut b = [0.0; 3];
    let mut db = [0.0; 3];
    for i in 0..3 {
        match g.variant {
            AirspeedVariant::Cubic => {
                b[i] = g.gamma[i] * nu[i].powi(3);
                db[i] = 3.0 * g.gamma[i] * nu[i] * nu[i];
            }
            AirspeedVariant::Linear => {
                b[i] = g.gamma[i] * nu[i];
                db[i] = g.gamma[i];
            }
        }
    }
    (b, db)
}

/// The airspeed controller (48)–(50) with a time-varying reference V_d (its
/// derivative enters Ė as `−m V_d V̇_d`, added to the paper's law).
#[allow(clippy::too_many_arguments)]
pub fn airspeed(
    g: &AirspeedGains,
    nu: [f64; 3],
    omega: [f64; 3],
    phi: f64,
    theta: f64,
    f_hat: &[f64; 3],
    vd: f64,
    vd_dot: f64,
) -> AirspeedOut {
    let m = g.mass;
    let v2 = nu[0] * nu[0] + nu[1] * nu[1] + nu[2] * nu[2];
    let e = 0.5 * m * (v2 - vd * vd);
    let kappa = match g.variant {
        AirspeedVariant::Cubic => g.k,
        AirspeedVariant::Linear => g.k * v2,
    };
    let (beta, dbeta) = airspeed_beta(g, nu);
    let f_est = [f_hat[0] + beta[0], f_hat[1] + beta[1], f_hat[2] + beta[2]];
    let eps = gravity_dir(phi, theta);
    let nu_f: f64 = (0..3).map(|i| nu[i] * f_est[i]).sum();
    let nu_g: f64 = (0..3).map(|i| nu[i] * m * GRAVITY * eps[i]).sum();
    let thrust = -(nu_f + nu_g + kappa * e - m * vd * vd_dot) / nu[0];
    // S(ω)ν = ν × ω.
    let sn = cross(&nu, &omega);
    let tvec = [thrust, 0.0, 0.0];
    let mut w = [0.0; 3];
    for i in 0..3 {
        w[i] = -dbeta[i] * (sn[i] + GRAVITY * eps[i] + (f_est[i] + tvec[i]) / m);
    }
    AirspeedOut {
        thrust,
        f_hat_dot: w,
        f_est,
    }
}

/// Off-manifold dynamics (50): `z̃̇ = −(1/m) ∂β̃/∂ν z̃`.
pub fn airspeed_zdot(g: &AirspeedGains, nu: [f64; 3], z: &[f64; 3]) -> [f64; 3] {
    let (_, db) = airspeed_beta(g, nu);
    [
        -db[0] * z[0] / g.mass,
        -db[1] * z[1] / g.mass,
        -db[2] * z[2] / g.mass,
    ]
}
