//! Errors of the simulation drivers.

/// Why a simulation stopped early or could not start.
///
/// Every variant carries the numbers needed to understand the failure: the
/// time, the offending values. Nothing is allocated unless an error occurs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The state left the finite numbers at time `t`: entry `index` of
    /// `state` is NaN or infinite.
    #[error("state left the finite numbers at t = {t}: entry {index} of {state:?}")]
    NonFinite {
        /// Time of the non-finite state.
        t: f64,
        /// First non-finite entry.
        index: usize,
        /// The state containing it.
        state: Vec<f64>,
    },
    /// The right-hand side returned a non-finite entry `index` at the finite
    /// state `state` at time `t`.
    #[error("right-hand side is not finite at t = {t}: entry {index} of f(t, x) at x = {state:?}")]
    NonFiniteRhs {
        /// Time of the evaluation.
        t: f64,
        /// First non-finite entry of the derivative.
        index: usize,
        /// The (finite) state it was evaluated at.
        state: Vec<f64>,
    },
    /// The adaptive step size fell below what `t` can resolve.
    #[error("step size underflow at t = {t} (h = {h:e})")]
    StepSizeUnderflow {
        /// Time reached.
        t: f64,
        /// The rejected step size.
        h: f64,
    },
    /// The step budget was exhausted.
    #[error("maximum number of steps ({steps}) reached at t = {t}")]
    MaxSteps {
        /// Time reached.
        t: f64,
        /// Steps attempted.
        steps: u64,
    },
    /// Tolerances must be finite with `rtol > 0` and `atol >= 0`.
    #[error("invalid tolerances rtol = {rtol}, atol = {atol} (need finite rtol > 0, atol >= 0)")]
    InvalidTolerance {
        /// Relative tolerance given.
        rtol: f64,
        /// Absolute tolerance given.
        atol: f64,
    },
    /// The time span must be finite with `t1 >= t0`.
    #[error("invalid time span [{t0}, {t1}] (need finite t0 <= t1)")]
    InvalidSpan {
        /// Start time given.
        t0: f64,
        /// End time given.
        t1: f64,
    },
    /// A step size (fixed step, initial step, maximum step, output spacing)
    /// must be finite and positive.
    #[error("invalid step size {h} (need finite h > 0)")]
    InvalidStep {
        /// The step size given.
        h: f64,
    },
    /// An event time is NaN or an output time lies outside the span / is unsorted.
    #[error("invalid event or output time {event} at t = {t}")]
    InvalidEvent {
        /// Current simulation time.
        t: f64,
        /// The offending event or output time.
        event: f64,
    },
    /// More than `count` events fired at the same instant: an event handler
    /// that never consumes its event.
    #[error("{count} events at the same instant t = {t}: an event is never consumed")]
    EventLoop {
        /// The instant.
        t: f64,
        /// Events fired at it.
        count: u64,
    },
    /// The plant reported a condition it cannot continue from
    /// (see [`OdeSystem::check`](crate::OdeSystem::check)).
    #[error("plant failure at t = {t}: {message}")]
    Plant {
        /// Time of the failing check.
        t: f64,
        /// The plant's explanation.
        message: String,
    },
    /// Any other invalid argument (wrong number of values, ...).
    #[error("invalid input: {message}")]
    InvalidInput {
        /// What was wrong.
        message: String,
    },
}

impl SimError {
    /// The simulation time at which the error occurred, where there is one.
    pub fn time(&self) -> Option<f64> {
        match self {
            SimError::NonFinite { t, .. }
            | SimError::NonFiniteRhs { t, .. }
            | SimError::StepSizeUnderflow { t, .. }
            | SimError::MaxSteps { t, .. }
            | SimError::InvalidEvent { t, .. }
            | SimError::EventLoop { t, .. }
            | SimError::Plant { t, .. } => Some(*t),
            _ => None,
        }
    }
}

/// Index of the first non-finite entry of `v`, if any.
#[inline]
pub(crate) fn first_non_finite(v: &[f64]) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

/// Step statistics of one simulation (accumulated over restarts at events).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct Stats {
    /// Steps attempted (accepted + rejected).
    pub steps: u64,
    /// Steps accepted.
    pub accepted: u64,
    /// Steps rejected by the error control (or for non-finite trial values).
    pub rejected: u64,
    /// Evaluations of the right-hand side.
    pub rhs_evals: u64,
}

impl core::ops::AddAssign for Stats {
    fn add_assign(&mut self, o: Stats) {
        self.steps += o.steps;
        self.accepted += o.accepted;
        self.rejected += o.rejected;
        self.rhs_evals += o.rhs_evals;
    }
}
