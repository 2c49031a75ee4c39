//! Path-following guidance (51)–(58) and the second-order command filters that
//! turn its commands into the smooth references φ_d, φ̇_d, φ̈_d the attitude law
//! needs. The laws λ_s, λ_c, γ are also `design!` blocks ([`super::guidance`]);
//! [`lambda_gamma`] is their hand transcription (equal in tests/flight.rs) and the
//! loop runs the generated ones through [`guidance_with`].
//!
//! What [`guidance_with`] adds to the paper's laws (each needed on this plant):
//!
//! * **Climb-rate limit**: γ is clipped to ±asin(12 m/s / V1) — the plan's "climb
//!   at 12 m/s"; the paper's γ = −atan(k_h(h − h_d)) has no rate limit.
//! * **θ and ψ from (52) and (56)** with the measured v, w, φ: θ_c = γ + atan((v sφ +
//!   w cφ)/u), ψ_c = λ − atan((v cφ − w sφ)/(V1 cos γ)).
//! * **Roll**: φ = s·atan(G/cos α), G = V2²/(g c) on arcs (the paper's coordinated
//!   turn), 0 on lines; inverted sectors fly φ = π (+ s·atan(G/cos α) on the
//!   inverted arc, i.e. ≈ 137° for the left turn of sector 5). Plus a **bank-to-turn
//!   correction** `sat(k_φ(λ_d − λ), ±20°)` (λ the measured course of (56)), faded
//!   out while the bank is more than 60° from its nominal orientation (during the
//!   180° roll the sign of the lift, hence of the turn a bank produces, changes).
//!   Without it the course is steered by the rudder alone (skid-to-turn through
//!   sideslip), which leaves a steady offset on arcs.
//! * **Inverted flight**: the yaw channel follows the coordinated-turn rate
//!   g tan φ / V2 (valid for negative lift, tan(π + δ) = tan δ) instead of the
//!   course command (share [`GuidanceGains::inverted_yaw_share`] = 0), so that the
//!   course is steered by bank only; with the paper's ψ command the rudder-driven
//!   sideslip and the inverted dihedral effect (C_ℓβ β with gravity along −y_body)
//!   gave a growing lateral oscillation (investigated: it saturated the ailerons
//!   after ≈ 5 s of inverted flight).
//! * **Yaw-rate feed-forward** into the ψ filter (s V2/c on arcs): a second-order
//!   filter alone lags a ramp by 2ζ/ω_n s (≈ 10° on the 200 m arc), which became
//!   a steady ≈ 8 m path error.

use super::aerosonde::GRAVITY;
use super::plan::{wrap, Roll, Segment};
use core::f64::consts::{FRAC_PI_2, PI};

/// Guidance gains.
#[derive(Clone, Debug, PartialEq)]
pub struct GuidanceGains {
    /// k_p of λ_s (1/m); on arcs `k_p / (2c)` multiplies e_c (1/m²) so that both
    /// laws have the same slope `k_p` per metre of path error.
    pub kp: f64,
    /// k_h of γ = −atan(k_h (h − h_d)) (1/m).
    pub kh: f64,
    /// Bank-to-turn feedback (rad of roll per rad of course error, and its limit):
    /// `φ_c = φ_turn + sat(k_φ·(λ_d − λ), ±φ_corr_max)`; our addition, see [`guidance`].
    pub k_phi: f64,
    /// Limit of the bank-to-turn correction (rad).
    pub phi_corr_max: f64,
    /// Share of the course error given to the yaw channel in inverted flight
    /// (1 = the paper's (56) with λ_d; 0 = pure bank-to-turn).
    pub inverted_yaw_share: f64,
    /// Climb/descent-rate limit (m/s): γ is clipped to ±asin(rate/V1) (the plan's
    /// "climb at 12 m/s"); not in the paper's law, which has no rate limit.
    pub max_climb_rate: f64,
}

impl Default for GuidanceGains {
    fn default() -> Self {
        Self {
            kp: 0.01,
            kh: 0.02,
            k_phi: 4.0,
            phi_corr_max: 0.35,
            inverted_yaw_share: 0.0,
            max_climb_rate: 12.0,
        }
    }
}

/// Measured signals the guidance uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuidanceIn {
    /// North, east (m).
    pub pos: [f64; 2],
    /// Altitude (m).
    pub h: f64,
    /// Body velocity (m/s).
    pub nu: [f64; 3],
    /// Roll angle (rad).
    pub phi: f64,
    /// Pitch angle (rad).
    pub theta: f64,
    /// Yaw angle (rad).
    pub psi: f64,
    /// Angle of attack (rad) (for the coordinated-turn roll).
    pub alpha: f64,
}

/// What the guidance commands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuidanceOut {
    /// Course command λ_d (rad), wrapped.
    pub lambda: f64,
    /// Flight-path-angle command γ_d (rad).
    pub gamma: f64,
    /// Roll command (rad).
    pub phi: f64,
    /// Pitch command from (52): θ_c = γ_d + atan((v sφ + w cφ)/u).
    pub theta: f64,
    /// Yaw command from (56): ψ_c = λ_d − atan((v cφ − w sφ)/(V1 cos γ)), wrapped.
    pub psi: f64,
    /// Path error (m): cross-track on lines, r − c on arcs.
    pub path_error: f64,
    /// Feed-forward rate of the yaw command on an arc, `s V2 / c` (rad/s); 0 on lines.
    pub psi_rate: f64,
}

/// Line parameters `(a, b, c)` of (57) for a line segment, travelled along `(b, −a)`.
pub fn line_coefficients(p0: [f64; 2], chi: f64) -> [f64; 3] {
    let a = -chi.sin();
    let b = chi.cos();
    [a, b, -(a * p0[0] + b * p0[1])]
}

/// `V1` of (52) and `V2` of (56) from measured signals.
pub fn speeds(m: &GuidanceIn) -> (f64, f64) {
    let [u, v, w] = m.nu;
    let (sp, cp) = m.phi.sin_cos();
    let a1 = v * sp + w * cp;
    let b1 = v * cp - w * sp;
    let v1 = (u * u + a1 * a1).sqrt();
    let gamma = m.theta - (a1 / u).atan();
    (v1, ((v1 * gamma.cos()).powi(2) + b1 * b1).sqrt())
}

/// The paper's laws for λ (λ_s of (57) on lines, λ_c of (58) on arcs) and
/// γ = −atan(k_h(h − h_d)), hand-transcribed: `[λ, γ]`. atan2 chooses the branch
/// (direction of travel) that the paper writes as the "+π" variant; on arcs the
/// gain `k_p/(2c)` multiplies e_c.
pub fn lambda_gamma(g: &GuidanceGains, seg: &Segment, hd: f64, pos: [f64; 2], h: f64) -> [f64; 2] {
    let (x, y) = (pos[0], pos[1]);
    let lambda = match *seg {
        Segment::Line { p0, chi, .. } => {
            let [a, b, c] = line_coefficients(p0, chi);
            let es = a * x + b * y + c;
            (-a).atan2(b) - (g.kp * es).atan()
        }
        Segment::Arc {
            center,
            radius,
            dir,
            ..
        } => {
            let dx = x - center[0];
            let dy = y - center[1];
            let ec = dx * dx + dy * dy - radius * radius;
            let kc = g.kp / (2.0 * radius);
            dy.atan2(dx) + dir.signum() * (FRAC_PI_2 + (kc * ec).atan())
        }
    };
    [lambda, -(g.kh * (h - hd)).atan()]
}

/// Path following (51)–(58) with the hand-transcribed λ, γ laws.
pub fn guidance(
    g: &GuidanceGains,
    seg: &Segment,
    roll: Roll,
    hd: f64,
    m: &GuidanceIn,
) -> GuidanceOut {
    let lg = lambda_gamma(g, seg, hd, m.pos, m.h);
    guidance_with(g, seg, roll, m, lg)
}

/// Path following given the laws' `[λ, γ]` (hand-written or generated): adds the
/// climb-rate limit on γ, θ from (52), ψ from (56), the roll program (coordinated
/// turn, bank-to-turn correction, inverted flight) and the yaw-rate feed-forward.
pub fn guidance_with(
    g: &GuidanceGains,
    seg: &Segment,
    roll: Roll,
    m: &GuidanceIn,
    lg: [f64; 2],
) -> GuidanceOut {
    let [u, v, w] = m.nu;
    let (sp, cp) = m.phi.sin_cos();
    let a1 = v * sp + w * cp;
    let b1 = v * cp - w * sp;
    let v1 = (u * u + a1 * a1).sqrt();
    let lambda = lg[0];
    let turn = match *seg {
        Segment::Line { .. } => None,
        Segment::Arc { radius, dir, .. } => Some((radius, dir.signum())),
    };
    // Altitude hold with the climb-rate limit.
    let gmax = (g.max_climb_rate / v1.max(1.0)).clamp(0.0, 1.0).asin();
    let gamma = lg[1].clamp(-gmax, gmax);
    let theta = gamma + (a1 / u).atan();
    let v2 = ((v1 * gamma.cos()).powi(2) + b1 * b1).sqrt();
    // Measured course λ from (56) (with the measured γ of (52)).
    let gamma_meas = m.theta - (a1 / u).atan();
    let lambda_meas = m.psi + (b1 / (v1 * gamma_meas.cos())).atan();
    // Active only near the nominal roll orientation (the sign of the lift, hence
    // of the turn a bank produces, is undefined during the 180° roll).
    let phi_nom = match roll {
        Roll::Upright => 0.0,
        Roll::Inverted => PI,
    };
    // 1 while the bank is within 60° of the nominal orientation, fading to 0 at 90°.
    let gate = ((FRAC_PI_2 - wrap(m.phi - phi_nom).abs()) / (PI / 6.0)).clamp(0.0, 1.0);
    let corr = gate * (g.k_phi * wrap(lambda - lambda_meas)).clamp(-g.phi_corr_max, g.phi_corr_max);
    // (56) solved for ψ with the commanded course; in inverted flight only a share
    // of the course error is given to the yaw channel (see the module docs).
    let share = match roll {
        Roll::Upright => 1.0,
        Roll::Inverted => g.inverted_yaw_share,
    };
    let lambda_eff = lambda_meas + share * wrap(lambda - lambda_meas);
    let psi = wrap(lambda_eff - (b1 / (v1 * gamma.cos())).atan());
    // Roll: coordinated turn φ = atan(G / cos α), G = V²/(g c), on arcs.
    let phi = match (turn, roll) {
        (None, Roll::Upright) => corr,
        (None, Roll::Inverted) => PI + corr,
        (Some((c, s)), Roll::Upright) => {
            s * (v2 * v2 / (GRAVITY * c) / m.alpha.cos()).atan() + corr
        }
        (Some((c, s)), Roll::Inverted) => {
            PI + s * (v2 * v2 / (GRAVITY * c) / m.alpha.cos()).atan() + corr
        }
    };
    GuidanceOut {
        lambda: wrap(lambda),
        gamma,
        phi,
        theta,
        psi,
        path_error: seg.path_error(m.pos),
        psi_rate: match roll {
            Roll::Upright => turn.map_or(0.0, |(c, s)| s * v2 / c),
            // Coordinated-turn rate g tan φ / V of the bank actually flown (valid for
            // negative lift too: tan(π + δ) = tan δ), so that the yaw channel follows
            // the turn the bank produces instead of resisting it.
            Roll::Inverted => GRAVITY * m.phi.tan().clamp(-2.0, 2.0) / v2.max(1.0),
        },
    }
}

/// Second-order command filter `ẍ = ω_n²(x_c − x) + 2ζω_n(ẋ_c − ẋ)`: state
/// `[x, ẋ]`, output `(x, ẋ, ẍ)`. Gives a reference with two bounded derivatives
/// from a non-smooth command; `ẋ_c` is a feed-forward rate of the command (the
/// turn rate on arcs, zero otherwise) so that a ramp is followed without lag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandFilter {
    /// Natural frequency (rad/s).
    pub wn: f64,
    /// Damping ratio.
    pub zeta: f64,
}

impl CommandFilter {
    /// `(x, ẋ, ẍ)` for filter state `s` and command `xc`.
    pub fn output(&self, s: [f64; 2], xc: f64, xc_dot: f64) -> [f64; 3] {
        let acc = self.wn * self.wn * (xc - s[0]) + 2.0 * self.zeta * self.wn * (xc_dot - s[1]);
        [s[0], s[1], acc]
    }
}
