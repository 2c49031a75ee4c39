//! What iandi's generated controllers run on (see issue #4).
//!
//! - [`system`]: the [`State`] / [`OdeSystem`] seam.
//! - [`integrate`]: [`Rk4`], [`Dopri5`], [`Tsit5`] (the 5(4) pairs in [`rk54`],
//!   Butcher tableaus in [`tableau`]),
//!   drivers [`solve`] and [`solve_dense`].
//! - [`hybrid`]: events that stop the integrator exactly ([`Hybrid`],
//!   [`simulate()`], [`Schedule`], [`Periodic`], [`Scheduled`], [`Zoh`]).
//! - [`record`]: [`Recording`] with named channels and CSV export;
//!   [`metrics`]: settling time, overshoot, IAE, ISE, peak, final error.
//! - [`plot`]: [`Figure`]s (SVG/PNG) for papers.
//! - [`io`]: [`write_atomic`], how every file is written (a failed write keeps
//!   the previous file).
//! - [`sweep`](mod@sweep): parallel Monte-Carlo / grid runs with deterministic seeds;
//!   [`DesignSweep`]: a design's closed loop over distributions of θ and x(0).
//! - [`simulate`](mod@simulate): [`Simulation`], any design's closed loop into a
//!   [`Recording`] named by the design.
//! - [`report`]: the printers of a [`Derivation`] (text, JSON, LaTeX).
//! - [`dop853`]: [`Dop853`], the order-8 method for tight tolerances.
//! - [`lanes`]: [`Lanes`] and [`LaneSystem`], many runs stepped side by side
//!   (what [`sweep_solve`] runs on).
//!
//! - [`fma()`]: the fused multiply-add the generated laws are emitted with.
//!
//! Generated code (from [`design!`]) names only paths re-exported here.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod adaptive;
pub mod design;
pub mod dop853;
pub mod error;
mod fma;
pub mod hybrid;
pub mod integrate;
pub mod io;
pub mod lanes;
pub mod metrics;
pub mod plot;
pub mod plot_channels;
pub mod record;
pub mod report;
pub mod rk54;
pub mod simulate;
pub mod sweep;
pub mod system;
pub mod tableau;

/// What `sign`, `min`, `max`, `sat`, `ite` and `powi` compute (NaN, ±0,
/// `lo > hi`): the rules of `iandi_expr::semantics`, which generated code calls
/// and every evaluator and exporter follows.
pub mod semantics {
    pub use iandi_expr::semantics::scalar::*;
}
#[allow(unused_imports)]
pub use design::*;
pub use dop853::{Dop853, Dop853Stepper};
pub use error::{SimError, Stats};
pub use fma::{fma, FUSED as FMA_FUSED};
pub use hybrid::{
    simulate, simulate_dense, Controlled, Hybrid, Periodic, Schedule, Scheduled, Zoh,
    MAX_EVENTS_PER_INSTANT,
};
pub use iandi_macros::design;
pub use integrate::{
    solve, solve_dense, Dopri5, Dopri5Stepper, DormandPrince, Method, Output, Pair54, Rk4,
    Rk4Stepper, Rk54, Rk54Stepper, Solution, Stepper, Tsit5, Tsit5Stepper, Tsitouras,
    DEFAULT_MAX_STEPS,
};
pub use io::write_atomic;
pub use lanes::{LaneSystem, Lanes};
pub use metrics::MetricError;
pub use plot::{Figure, Line, Panel, PlotError, Series3, Style};
pub use record::{RecordError, Recording, MAX_VALUES};
pub use simulate::{DesignLoop, Final, Sample, Simulation};
pub use sweep::{
    linspace, sweep, sweep_solve, DesignSweep, DesignSweepReport, DesignSweepSummary, Grid, Rng,
    Summary, SweepReport, WorstCase, SWEEP_LANES,
};
pub use system::{OdeSystem, State};
pub use tableau::ButcherTableau;
