//! Visual servoing of a planar two-link robot with an uncalibrated fixed camera
//! (section 4 of the paper, Proposition 1; issue #6).
//!
//! - [`VisualServo`] (in `design.rs`): the `design!` block of (26)–(27); the
//!   simulations run the laws it generates.
//! - [`robot`]: the simulation plant — the arm `q̇ = 𝒥(q)⁻¹u` and the camera
//!   map (25), with the geometry we chose (the paper gives none).
//! - [`reference`]: set point and circular references with analytic derivatives.
//! - [`laws`]: a hand transcription of (27), the comparator for the generated laws.
//! - [`asymptote`]: the error system (29) and the limit angle of `z`.
//! - [`loops`]: robot and image-model closed loops.
//! - [`sim`]: the scenarios; [`figures`], [`example`]: `iandi reproduce`.
//!
//! Finding: the paper's limit angle has the wrong sign. `ż = −|s|²((a/a_m) cos z − 1)`
//! (derived by the macro, checked here numerically) is attracted by
//! `z = −arccos(a_m/a)`; `+arccos(a_m/a)`, used in (29) and the proof sketch, is
//! its unstable equilibrium. With the sign corrected, (28) holds to 1e-7 on the
//! robot; as printed it does not (see [`asymptote`]).

mod design;

pub mod asymptote;
pub mod example;
pub mod figures;
pub mod laws;
pub mod loops;
pub mod reference;
pub mod robot;
pub mod sim;
pub mod sweep;

pub use design::*;
pub use example::VisualServoExample;
