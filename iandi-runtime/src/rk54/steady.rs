//! The steady part of [`super::solve_lanes`]: while every lane holds a run in the
//! middle of its span, the runs' plans and step-size controllers are computed from
//! arrays, side by side, instead of through each run's stepper. A lane that needs
//! more than that — a step that lands on `t1`, the end of its run, its step budget,
//! a step-size underflow, a non-finite trial, a failed plant check — hands every
//! run back to the full path with its stepper written back, exactly as the full
//! path would have left it.
//!
//! Each lane's plan is [`Rk54Stepper::plan`](super::Rk54Stepper::plan)'s arithmetic, operation for operation,
//! and its controller is the stepper's own ([`Controller::judge`]), so a run takes the same steps
//! and reaches the same values as when it runs alone (checked bit for bit by
//! `designs/tests/lanes.rs` and `iandi-runtime/tests/sweep_lanes.rs`).

use super::{advance, error_norm_lanes, lane_refs, Controller, Lane, Pair54, Rk54, Trial, Verdict};
use crate::error::SimError;
use crate::integrate::{check_plant, negligible};
use crate::lanes::{self, LaneSystem, Lanes};
use crate::tableau::rk_stages_lanes;

/// The runs of the `W` lanes: the fields of their [`Rk54Stepper`](super::Rk54Stepper)s that a step in
/// mid-span reads and writes.
struct Runs<const W: usize> {
    t: [f64; W],
    /// Step size, `FACOLD`, last rejection and statistics of each run.
    ctl: [Controller; W],
    /// The last step was accepted (the run's `remaining` is to be recomputed).
    moved: [bool; W],
}

/// Whether the runs in `slots` can take steady steps: every lane holds a run, and
/// none has a non-finite trial pending (its next step-size underflow reports it).
pub(super) fn ready<Sys: LaneSystem<N>, P: Pair54, const W: usize, const N: usize>(
    slots: &[Option<Lane<Sys, P>>; W],
) -> bool {
    slots
        .iter()
        .all(|s| s.as_ref().is_some_and(|lane| lane.st.non_finite.is_none()))
}

/// Steps the runs in `slots` (all occupied: [`ready`]) until one needs the full
/// path, then writes their steppers back; a run whose plant check failed is handed
/// to `done` and its slot emptied. `x` and `k[0]` are the runs' states and first
/// stages on lanes, as [`super::solve_lanes`] keeps them.
#[allow(clippy::too_many_arguments)]
pub(super) fn run<const W: usize, const N: usize, Sys, P, F>(
    method: &Rk54<P>,
    t1: f64,
    slots: &mut [Option<Lane<Sys, P>>; W],
    params: &Sys::Params<W>,
    x_out: &mut [Lanes<W>; N],
    k_out: &mut [[Lanes<W>; N]; 7],
    done: &mut F,
) where
    Sys: LaneSystem<N>,
    P: Pair54,
    F: FnMut(usize, &Sys, Result<crate::integrate::Solution<[f64; N]>, SimError>),
{
    let Some(lanes_now) = lane_refs(slots, &core::array::from_fn(|l| l)) else {
        return;
    };
    // Local copies: the stages stay in registers and on the stack, not behind the
    // caller's references (which cost the stage points 10 % more instructions).
    let (mut x, mut k) = (*x_out, *k_out);
    let mut r = Runs {
        t: lanes_now.map(|lane| lane.st.ends.t),
        ctl: lanes_now.map(|lane| lane.st.ctl),
        moved: lanes_now.map(|lane| lane.remaining.is_none()),
    };
    let mut non_finite: [Option<(f64, [f64; N])>; W] = [None; W];
    let mut failed: [Option<SimError>; W] = core::array::from_fn(|_| None);
    let systems = lanes_now.map(|lane| &lane.sys);
    let cfg = *method;
    loop {
        // Rk54Stepper::begin_step and ::plan, short of their rare branches.
        let (mut h, mut t_new) = ([0.0; W], [0.0; W]);
        let mut plain = true;
        for l in 0..W {
            let (t, remaining) = (r.t[l], t1 - r.t[l]);
            let h_prop = r.ctl[l].h.min(cfg.hmax);
            // the run is at (or past) its end: begin_step's checks
            let end = remaining.is_nan() || remaining <= 0.0 || negligible(remaining, t);
            // anything else than a plain step: plan's budget, truncation and underflow
            // (a NaN fails every comparison and takes the full path too)
            plain &= !end
                && r.ctl[l].stats.steps < cfg.max_steps
                && 1.01 * h_prop < remaining
                && h_prop > 10.0 * f64::EPSILON * t.abs().max(f64::MIN_POSITIVE);
            (h[l], t_new[l]) = (h_prop, t + h_prop);
        }
        if !plain {
            break;
        }
        for c in &mut r.ctl {
            c.stats.steps += 1;
        }
        let hl = Lanes(h);
        let x_new = rk_stages_lanes(
            params,
            systems,
            &P::TABLEAU,
            Lanes(r.t),
            Lanes(t_new),
            &x,
            hl,
            &mut k,
        );
        let (err2, finite) = error_norm_lanes(method, hl, &x, &x_new, &k);
        // Rk54Stepper::control, lane by lane (the same Controller::judge).
        let mut stop = false;
        for l in 0..W {
            let trial = Trial {
                t: r.t[l],
                h: h[l],
                h_prop: h[l],
                t_new: t_new[l],
                truncated: false,
            };
            let verdict = r.ctl[l].judge::<[f64; N], P>(&cfg, &trial, err2[l], finite[l]);
            r.moved[l] = verdict == Verdict::Accepted;
            match verdict {
                Verdict::Accepted => {
                    r.t[l] = t_new[l];
                    let x_l = lanes::lane(&x_new, l);
                    if let Err(e) = check_plant(systems[l], t_new[l], &x_l) {
                        failed[l] = Some(e);
                        stop = true;
                    }
                }
                Verdict::Rejected => {}
                Verdict::NonFinite => {
                    non_finite[l] = Some((t_new[l], lanes::lane(&x_new, l)));
                    stop = true;
                }
            }
        }
        advance(&r.moved, &mut x, &mut k, &x_new);
        if stop {
            break;
        }
    }
    (*x_out, *k_out) = (x, k);
    // Write the steppers back as the full path leaves them.
    for (l, slot) in slots.iter_mut().enumerate() {
        let Some(lane) = slot.as_mut() else { continue };
        lane.st.ends.t = r.t[l];
        lane.st.ends.x = lanes::lane(&x, l);
        lane.st.ctl = r.ctl[l];
        lane.st.non_finite = non_finite[l];
        lane.remaining = if r.moved[l] { None } else { Some(t1 - r.t[l]) };
        if let Some(e) = failed[l].take() {
            if let Some(gone) = slot.take() {
                done(gone.idx, &gone.sys, Err(e));
            }
        }
    }
}
