//! Adaptive flight control of a 6-DOF UAV along a flight plan (paper section 6,
//! issue #7): guidance → attitude + airspeed → actuators → Aerosonde plant.
//!
//! * [`aerosonde`]: the truth plant (Beard & McLain's Aerosonde, full nonlinear
//!   aerodynamics with stall blend, actuator lags and limits), trim by Newton.
//! * [`attitude`], [`airspeed`], [`guidance`]: the paper's designs as `design!`
//!   blocks (design model = the paper's simplified one).
//! * [`laws`], [`guidance_laws`]: hand transcriptions of the same laws (the
//!   reference the generated code is checked against) and the parts of the
//!   guidance that are not laws of the paper (command filters, roll program).
//! * [`plan`]: section 6.4's flight plan as lines and arcs; [`closed_loop`]: the
//!   composition; [`sim`]: the hybrid simulation (Dopri5 + 50 Hz mission manager).
//!
//! Gains (defaults of [`closed_loop::FlightLoop::new`]): attitude K1 = J ω_a²,
//! K2 = 2ζ_a ω_a J per axis (ω_a = 8 rad/s, ζ_a = 0.9), γ_i = 100; airspeed
//! (cubic) k = 1 s⁻¹, γ = (5·10⁻³, 0.5, 0.5), (linear) k = 1/42² , γ_i = 20; guidance
//! k_p = 0.01 m⁻¹, k_h = 0.02 m⁻¹, climb-rate limit 12 m/s, bank-to-turn k_φ = 4
//! (±20°); command filters (ω_n, ζ) = (3.5, 1) roll, (2, 1) pitch, (2.5, 1) yaw, (0.6, 1) airspeed.
//! The controller runs in continuous time on measured signals only (position,
//! body velocity, Euler angles, body rates, air data from the body velocity);
//! estimates start at zero in the sense that θ̂ + β(y) = 0 at t = 0.
//!
//! Findings (see also [`guidance_laws`]):
//!
//! * The design model's moments `ϑ_iᵀ[1, h_i]` with *constant* ϑ_i miss most of
//!   the true moment (C_ℓβ β, C_mα α, … change with the manoeuvre), so the I&I
//!   estimator must act as a fast disturbance observer: with γ_i = 5 the roll
//!   error in the 60° turns reached 30°, with γ_i = 100 (estimator rate ≈ 100 s⁻¹
//!   for small h) it is < 0.1° after the transient. This is the paper's design; the
//!   gain is the only change.
//! * The cubic airspeed design adapts a force component only where its velocity
//!   component is non-zero (∂β̃_i/∂ν_i = 3γ_iν_i²): with one γ for all axes the Z
//!   estimate never moved and w·Z (w ≈ ±3.7 m/s in the climb and inverted) left a
//!   1.2 m/s airspeed error; γ = (5·10⁻³, 0.5, 0.5) fixes it. Y and Z are still not
//!   identified (not needed: only νᵀF enters Ė).
//! * The inverted turn (sector 5, roll ≈ 137°) needs ≈ 13–17° of elevator (C_m0 >
//!   0, a large static margin and α ≈ −5°) of the ±25° available; it works with the
//!   bank-only lateral guidance described in [`guidance_laws`].
//! * Robustness ([`monte_carlo`], `iandi sweep flight`): with the 13 aerodynamic
//!   stability coefficients scaled by 1 + U(−0.3, 0.3) and τ ~ U(30, 80) ms, 100
//!   flights (seed 7): sectors 1–3 as claimed in 99, the whole plan as claimed in
//!   90, control lost after the 180° roll in 7. The failures start when the
//!   elevator saturates in inverted flight: the controller does not know the
//!   limit, the estimator attributes the missing moment to ϑ and winds up. With
//!   the limit known to the controller ([`closed_loop::FlightLoop::command_limit`],
//!   the update law then sees the clipped command) the failing draws we checked
//!   no longer lose control, but the inverted path error stays large (≈ 60–190 m).

pub mod aerosonde;
pub mod airspeed;
pub mod attitude;
pub mod closed_loop;
pub mod generated;
pub mod guidance;
pub mod guidance_laws;
pub mod laws;
pub mod plan;
pub mod sim;

use std::path::Path;

use crate::registry::{
    Claim, Example, ExampleError, FigureOut, Reproduction, RunOptions, ScenarioInfo, SweepOut,
};
use closed_loop::FlightLoop;
use iandi_runtime::{sweep, Derivation, Figure, Recording, Rng, SimError, Style};
use laws::AirspeedVariant;
use plan::FlightPlan;

/// The flight-control example (`iandi ... flight`).
#[derive(Clone, Copy, Debug, Default)]
pub struct Flight;

/// A scenario: which sectors, which airspeed design.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Name.
    pub name: &'static str,
    /// What it shows.
    pub description: &'static str,
    /// Sectors of the paper plan flown.
    pub sectors: core::ops::Range<usize>,
    /// Airspeed design.
    pub variant: AirspeedVariant,
}

/// All scenarios; the first is the default.
pub fn scenarios() -> Vec<Scenario> {
    let s = |name, description, sectors, variant| Scenario {
        name,
        description,
        sectors,
        variant,
    };
    use AirspeedVariant::{Cubic, Linear};
    vec![
        s(
            "plan",
            "section 6.4's whole flight plan (Fig. 10), beta = gamma nu^3",
            0..9,
            Cubic,
        ),
        s(
            "plan-linear",
            "whole plan with the second airspeed design (beta = gamma nu, kappa = k V^2)",
            0..9,
            Linear,
        ),
        s(
            "climb",
            "sector 1: climb 30 -> 60 m at 12 m/s from 26 m/s",
            0..1,
            Cubic,
        ),
        s(
            "accelerate",
            "sector 2: accelerate 26 -> 42 m/s at 60 m",
            1..2,
            Cubic,
        ),
        s(
            "turn",
            "sector 3: 180 deg turn, R = 200 m, roll about 43 deg",
            2..3,
            Cubic,
        ),
        s(
            "roll",
            "sector 4: 180 deg roll to inverted flight on a line",
            3..4,
            Cubic,
        ),
        s(
            "inverted-turn",
            "sectors 4-5: roll, then 180 deg inverted turn, R = 200 m, roll about 137 deg",
            3..5,
            Cubic,
        ),
        s(
            "figure-eight",
            "sector 7: two 270 deg turns, R = 110 m, roll about 60 deg",
            6..8,
            Cubic,
        ),
    ]
}

/// Nominal duration of a plan: path length over the mean reference airspeed, +15 %.
pub fn nominal_duration(plan: &FlightPlan) -> f64 {
    let mut t = 0.0;
    let mut v_prev = plan.v0;
    for s in &plan.sectors {
        let len = match s.segment {
            plan::Segment::Line { length, .. } => length,
            plan::Segment::Arc { radius, sweep, .. } => radius * sweep,
        };
        t += len / (0.5 * (v_prev + s.vd));
        v_prev = s.vd;
    }
    1.15 * t + 2.0
}

/// Builds the loop of a scenario.
pub fn scenario_loop(sc: &Scenario) -> Option<FlightLoop> {
    let plan = FlightPlan::paper_sectors(sc.sectors.clone())?;
    Some(FlightLoop::new(plan, sc.variant))
}

/// Runs a scenario by name.
pub fn run_scenario(name: &str, opts: &RunOptions) -> Result<sim::FlightRun, SimError> {
    let sc = scenarios()
        .into_iter()
        .find(|s| s.name == name)
        .ok_or(SimError::InvalidSpan {
            t0: 0.0,
            t1: f64::NAN,
        })?;
    let lp = scenario_loop(&sc).ok_or(SimError::InvalidSpan {
        t0: 0.0,
        t1: f64::NAN,
    })?;
    let t_end = opts.t_end.unwrap_or_else(|| nominal_duration(&lp.plan));
    sim::fly(lp, t_end, opts.rtol.unwrap_or(1e-6), 0.05)
}

impl Example for Flight {
    fn name(&self) -> &'static str {
        "flight"
    }
    fn title(&self) -> &'static str {
        "Adaptive flight control of a 6-DOF UAV along a flight plan (section 6)"
    }
    fn derivations(&self) -> Vec<&'static Derivation> {
        generated::derivations()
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
    fn simulate(&self, scenario: &str, opts: &RunOptions) -> Result<Recording, SimError> {
        run_scenario(scenario, opts).map(|r| r.recording)
    }
    fn sweep(&self, runs: usize, seed: u64, progress: bool) -> Option<Result<SweepOut, SimError>> {
        Some(monte_carlo(runs, seed, progress))
    }
    fn reproduce(&self, out_dir: &Path) -> Result<Reproduction, ExampleError> {
        reproduce(out_dir)
    }
}

/// Aerodynamic coefficients perturbed in [`monte_carlo`] (never read by the
/// controller): lift, drag, pitching-moment and lateral stability derivatives.
pub fn perturb_airframe(a: &mut aerosonde::Aerosonde, rng: &mut Rng, rel: f64) {
    let coeffs: [&mut f64; 13] = [
        &mut a.c_l0,
        &mut a.c_l_alpha,
        &mut a.c_d_p,
        &mut a.c_m0,
        &mut a.c_m_alpha,
        &mut a.c_m_q,
        &mut a.c_y_beta,
        &mut a.c_ell_beta,
        &mut a.c_ell_p,
        &mut a.c_ell_r,
        &mut a.c_n_beta,
        &mut a.c_n_p,
        &mut a.c_n_r,
    ];
    for c in coeffs {
        *c *= 1.0 + rng.range(-rel, rel);
    }
}

/// Metric names of [`monte_carlo`]: worst sector values after the transient,
/// separately for sectors 1–3 (upright, before the 180° roll) and 4–8 (the roll,
/// inverted flight and the rest of the plan).
pub const SWEEP_METRICS: [&str; 9] = [
    "tau_surface_s",
    "completed",
    "s1_3_max_airspeed_err_mps",
    "s1_3_max_attitude_err_deg",
    "s1_3_max_final_path_err_m",
    "s4_8_max_airspeed_err_mps",
    "s4_8_max_attitude_err_deg",
    "s4_8_max_final_altitude_err_m",
    "s4_8_max_path_err_m",
];

/// Monte-Carlo sweep of the whole plan: the 13 aerodynamic stability
/// coefficients of [`perturb_airframe`] each scaled by `1 + U(−0.3, 0.3)` and the
/// surface time constant drawn from U(0.03, 0.08) s; the controller (gains,
/// known inertia and control derivatives) is unchanged. Per run: the worst
/// sector values of the claims (after the 8 s transient), see [`SWEEP_METRICS`].
pub fn monte_carlo(runs: usize, seed: u64, progress: bool) -> Result<SweepOut, SimError> {
    let report = sweep(
        runs,
        seed,
        |_i, rng| {
            let sc = &scenarios()[0];
            let mut lp = scenario_loop(sc).ok_or(SimError::InvalidSpan {
                t0: 0.0,
                t1: f64::NAN,
            })?;
            perturb_airframe(&mut lp.plant.airframe, rng, 0.3);
            lp.plant.actuators.tau_surface = rng.range(0.03, 0.08);
            let t_end = nominal_duration(&lp.plan);
            let tau = lp.plant.actuators.tau_surface;
            let n = lp.plan.sectors.len();
            let run = sim::fly(lp, t_end, 1e-6, 0.05)?;
            let st = sector_stats(&run.recording, TRANSIENT);
            let worst = |lo: usize, hi: usize, f: &dyn Fn(&SectorStats) -> f64| {
                st.iter()
                    .filter(|s| s.index >= lo && s.index < hi.min(n))
                    .map(f)
                    .fold(0.0_f64, f64::max)
            };
            Ok(vec![
                tau,
                if run.completed_at.is_some() { 1.0 } else { 0.0 },
                worst(0, 3, &|s| s.airspeed),
                worst(0, 3, &|s| s.attitude.to_degrees()),
                worst(0, 3, &|s| s.path_final),
                worst(3, n, &|s| s.airspeed),
                worst(3, n, &|s| s.attitude.to_degrees()),
                worst(3, n, &|s| s.altitude_final),
                worst(3, n, &|s| s.path_max),
            ])
        },
        &SWEEP_METRICS,
        progress,
    );
    let failed = report.len() - report.n_ok();
    let rows = report
        .runs
        .into_iter()
        .map(|r| r.unwrap_or_else(|_| vec![f64::NAN; SWEEP_METRICS.len()]))
        .collect();
    Ok(SweepOut {
        metrics: SWEEP_METRICS.iter().map(|s| s.to_string()).collect(),
        rows,
        description: format!(
            "{runs} flights of the whole plan (seed {seed}, {failed} failed: rows of NaN): 13 aerodynamic \
             stability coefficients x (1 + U(-0.3, 0.3)), surface lag tau ~ U(0.03, 0.08) s; worst sector \
             values after the {TRANSIENT} s transient; {:.2} s wall time",
            report.elapsed.as_secs_f64()
        ),
    })
}

/// Per-sector statistics of a flight recording (after a transient).
#[derive(Clone, Debug, PartialEq)]
pub struct SectorStats {
    /// Sector index in the plan flown.
    pub index: usize,
    /// Transient excluded from the tracking maxima (s).
    pub transient: f64,
    /// Start and end time (s).
    pub span: (f64, f64),
    /// Max |V − V_d| after the transient (m/s).
    pub airspeed: f64,
    /// Max attitude error (|φ̃|, |θ̃|, |ψ̃| max) after the transient (rad).
    pub attitude: f64,
    /// Mean |h − h_d| over the last 3 s of the sector (m).
    pub altitude_final: f64,
    /// Max |path error| in the sector (m).
    pub path_max: f64,
    /// Max |path error| over the last 3 s of the sector (m).
    pub path_final: f64,
}

/// Statistics per sector; `transient` seconds after each switch are excluded
/// from the tracking maxima.
pub fn sector_stats(rec: &Recording, transient: f64) -> Vec<SectorStats> {
    let get = |n: &str| rec.channel(n).unwrap_or(&[]);
    let (t, sec) = (get("t"), get("sector"));
    let (ev, eh, ep) = (get("e_v"), get("e_h"), get("path_error"));
    let att = [get("e_phi"), get("e_theta"), get("e_psi")];
    let mut out: Vec<SectorStats> = Vec::new();
    let mut start = 0;
    for i in 1..=t.len() {
        if i < t.len() && sec[i] == sec[start] {
            continue;
        }
        let (t0, t1) = (t[start], t[i - 1]);
        // Short sectors (the 180° roll, ≈ 10 s): shorten the transient so that the
        // last 3 s are still assessed.
        let transient = transient.min((t1 - t0 - 3.0).max(0.0));
        let mut st = SectorStats {
            index: sec[start] as usize,
            transient,
            span: (t0, t1),
            airspeed: 0.0,
            attitude: 0.0,
            altitude_final: 0.0,
            path_max: 0.0,
            path_final: 0.0,
        };
        let mut nfin = 0usize;
        for k in start..i {
            st.path_max = st.path_max.max(ep[k].abs());
            if t[k] >= t0 + transient {
                st.airspeed = st.airspeed.max(ev[k].abs());
                for a in &att {
                    st.attitude = st.attitude.max(a[k].abs());
                }
            }
            if t[k] >= t1 - 3.0 {
                st.altitude_final += eh[k].abs();
                st.path_final = st.path_final.max(ep[k].abs());
                nfin += 1;
            }
        }
        st.altitude_final /= nfin.max(1) as f64;
        out.push(st);
        start = i;
    }
    out
}

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_degrees()).collect()
}

/// Writes Fig. 10 and the tracking/estimate figures for a recording.
pub fn figures(
    rec: &Recording,
    plan: &FlightPlan,
    out_dir: &Path,
    tag: &str,
) -> Result<Vec<FigureOut>, ExampleError> {
    let get = |n: &str| rec.channel(n).map(|c| c.to_vec()).unwrap_or_default();
    let t = get("t");
    let path = plan.polyline(60);
    let (pn, pe, ph): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        path.iter().map(|p| p[0]).collect(),
        path.iter().map(|p| p[1]).collect(),
        path.iter().map(|p| p[2]).collect(),
    );
    let (n, e, h) = (get("pn"), get("pe"), get("h"));
    let mut figs = Vec::new();

    let f10 = out_dir.join(format!("fig10_trajectory{tag}.png"));
    Figure::new("Fig. 10: trajectory of the aircraft (flown) and the planned path")
        .columns(2)
        .trajectory3d("east [m]", "north [m]", "altitude [m]", |p| {
            p.series3("planned path", &pe, &pn, &ph)
                .series3("flown", &e, &n, &h)
                .series3("ground track", &e, &n, &vec![0.0; e.len()])
        })
        .trajectory2d("east [m]", "north [m]", |p| {
            p.series_styled("planned path", &pe, &pn, Style::color(0))
                .series_styled("flown", &e, &n, Style::color(1))
                .title("top view")
        })
        .save(&f10)?;
    figs.push(FigureOut {
        path: f10,
        caption: "Fig. 10: 3-D trajectory and top view, planned path vs flown".into(),
    });

    let ft = out_dir.join(format!("flight_tracking{tag}.png"));
    Figure::new("Tracking errors along the flight plan")
        .panel("V - V_d [m/s]", |p| {
            p.series("airspeed error", &t, &get("e_v"))
        })
        .panel("attitude error [deg]", |p| {
            p.series("roll", &t, &deg(&get("e_phi")))
                .series("pitch", &t, &deg(&get("e_theta")))
                .series("yaw", &t, &deg(&get("e_psi")))
        })
        .panel("h - h_d [m]", |p| {
            p.series("altitude error", &t, &get("e_h"))
        })
        .panel("path error [m]", |p| {
            p.series("cross-track / radial", &t, &get("path_error"))
        })
        .panel("sector (7 = 7a, 8 = 7b, 9 = run-out)", |p| {
            let sec: Vec<f64> = get("sector").iter().map(|s| s + 1.0).collect();
            p.series("active sector", &t, &sec).no_legend()
        })
        .save(&ft)?;
    figs.push(FigureOut {
        path: ft,
        caption: "airspeed, attitude, altitude and path errors".into(),
    });

    let fa = out_dir.join(format!("flight_attitude{tag}.png"));
    Figure::new("Attitude and airspeed: references and responses")
        .panel("roll [deg]", |p| {
            p.series("phi_d", &t, &deg(&get("phi_d")))
                .series("phi", &t, &deg(&get("phi")))
        })
        .panel("pitch [deg]", |p| {
            p.series("theta_d", &t, &deg(&get("theta_d")))
                .series("theta", &t, &deg(&get("theta")))
        })
        .panel("airspeed [m/s]", |p| {
            p.series("V_d", &t, &get("vd")).series("V", &t, &get("va"))
        })
        .panel("altitude [m]", |p| {
            p.series("h_d", &t, &get("hd")).series("h", &t, &get("h"))
        })
        .panel("surfaces [deg]", |p| {
            p.series("aileron", &t, &deg(&get("da")))
                .series("elevator", &t, &deg(&get("de")))
                .series("rudder", &t, &deg(&get("dr")))
        })
        .panel("thrust [N]", |p| p.series("thrust", &t, &get("thrust")))
        .save(&fa)?;
    figs.push(FigureOut {
        path: fa,
        caption: "references and responses, actuator positions".into(),
    });

    let fe = out_dir.join(format!("flight_estimates{tag}.png"));
    Figure::new("Estimated aerodynamic moments and forces (estimates start at zero)")
        .panel("L [N m]", |p| {
            p.series("estimate", &t, &get("m_est_l")).series(
                "true (unknown part)",
                &t,
                &get("m_true_l"),
            )
        })
        .panel("M [N m]", |p| {
            p.series("estimate", &t, &get("m_est_m")).series(
                "true (unknown part)",
                &t,
                &get("m_true_m"),
            )
        })
        .panel("N [N m]", |p| {
            p.series("estimate", &t, &get("m_est_n")).series(
                "true (unknown part)",
                &t,
                &get("m_true_n"),
            )
        })
        .panel("X [N]", |p| {
            p.series("estimate", &t, &get("f_est_x"))
                .series("true", &t, &get("f_true_x"))
        })
        .panel("Y [N]", |p| {
            p.series("estimate", &t, &get("f_est_y"))
                .series("true", &t, &get("f_true_y"))
        })
        .panel("Z [N]", |p| {
            p.series("estimate", &t, &get("f_est_z"))
                .series("true", &t, &get("f_true_z"))
        })
        .save(&fe)?;
    figs.push(FigureOut {
        path: fe,
        caption: "estimated moments (vartheta_est^T rho) and forces (F_hat + beta) vs the plant's"
            .into(),
    });
    Ok(figs)
}

/// Transient excluded after each sector switch in the claims (s).
pub const TRANSIENT: f64 = 8.0;

/// Runs the full plan with both airspeed designs, writes the figures, checks the claims.
pub fn reproduce(out_dir: &Path) -> Result<Reproduction, ExampleError> {
    std::fs::create_dir_all(out_dir)?;
    let mut rep = Reproduction::default();
    for (name, tag) in [("plan", ""), ("plan-linear", "_linear")] {
        let sc = scenarios()
            .into_iter()
            .find(|s| s.name == name)
            .ok_or("scenario missing")?;
        let lp = scenario_loop(&sc).ok_or("plan missing")?;
        let plan = lp.plan.clone();
        let run = sim::fly(lp, nominal_duration(&plan), 1e-6, 0.05)?;
        run.recording
            .write_csv(out_dir.join(format!("flight_{name}.csv")))?;
        let mut figs = figures(&run.recording, &plan, out_dir, tag)?;
        for f in &mut figs {
            f.caption = format!("[{name}] {}", f.caption);
        }
        rep.figures.extend(figs);
        rep.claims.extend(claims(&run.recording, &plan, name));
    }
    Ok(rep)
}

/// The paper's claims checked on one recording of the plan.
pub fn claims(rec: &Recording, plan: &FlightPlan, scenario: &str) -> Vec<Claim> {
    let stats = sector_stats(rec, TRANSIENT);
    let mut out = Vec::new();
    let label = |i: usize| plan.sectors.get(i).map_or("end", |s| s.name);
    for st in &stats {
        if st.index >= plan.sectors.len() || st.span.1 - st.span.0 < 5.0 {
            continue;
        }
        let tr = st.transient;
        let name = label(st.index);
        out.push(Claim {
            example: "flight",
            claim: format!(
                "[{scenario}] sector {name}: airspeed and attitude errors -> 0 after {tr:.1} s"
            ),
            measured: format!(
                "max |V - V_d| = {:.2} m/s, max attitude error = {:.3} deg (t = {:.0}-{:.0} s)",
                st.airspeed,
                st.attitude.to_degrees(),
                st.span.0 + tr,
                st.span.1
            ),
            pass: st.airspeed < 1.0 && st.attitude.to_degrees() < 3.0,
        });
        out.push(Claim {
            example: "flight",
            claim: format!("[{scenario}] sector {name}: altitude error -> 0, path error bounded and decaying"),
            measured: format!(
                "mean |h - h_d| (last 3 s) = {:.2} m, max |path error| = {:.1} m, last 3 s = {:.1} m",
                st.altitude_final, st.path_max, st.path_final
            ),
            pass: st.altitude_final < 1.0 && st.path_final < 5.0,
        });
    }
    let get = |n: &str| rec.channel(n).unwrap_or(&[]);
    let t = get("t");
    let rms_err = |est: &str, tru: &str| -> (f64, f64) {
        let (e, r) = (get(est), get(tru));
        let (mut se, mut sr, mut n) = (0.0, 0.0, 0usize);
        for k in 0..t.len().min(e.len()).min(r.len()) {
            if t[k] >= TRANSIENT {
                se += (e[k] - r[k]).powi(2);
                sr += r[k].powi(2);
                n += 1;
            }
        }
        let n = n.max(1) as f64;
        ((se / n).sqrt(), (sr / n).sqrt())
    };
    let mut parts = Vec::new();
    let mut worst = 0.0_f64;
    for (est, tru, lbl) in [
        ("m_est_l", "m_true_l", "L"),
        ("m_est_m", "m_true_m", "M"),
        ("m_est_n", "m_true_n", "N"),
        ("f_est_x", "f_true_x", "X"),
    ] {
        let (e, r) = rms_err(est, tru);
        worst = worst.max(e / r.max(1e-9));
        parts.push(format!("{lbl}: {e:.2} of {r:.1}"));
    }
    out.push(Claim {
        example: "flight",
        claim: format!(
            "[{scenario}] asymptotic estimates of the aerodynamic moments and the drag force"
        ),
        measured: format!(
            "RMS(estimate - true) of RMS(true) after {TRANSIENT} s: {}",
            parts.join(", ")
        ),
        pass: worst < 0.2,
    });
    let state_max = [
        "vt1_0", "vt1_1", "vt2_0", "vt2_1", "vt3_0", "vt3_1", "fhat_x", "fhat_y", "fhat_z",
    ]
    .iter()
    .filter_map(|n| rec.channel(n))
    .flat_map(|c| c.iter().map(|v| v.abs()))
    .fold(0.0_f64, f64::max);
    out.push(Claim {
        example: "flight",
        claim: format!("[{scenario}] estimates bounded"),
        measured: format!("max |estimator state| (theta_hat, F_hat) = {state_max:.1}"),
        pass: state_max.is_finite() && state_max < 1e4,
    });
    out
}
