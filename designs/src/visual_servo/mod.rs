//! Visual servoing of a planar two-link robot with an uncalibrated fixed camera
//! (section 4 of the paper, Proposition 1; issue #6).
//!
//! - [`robot`]: the simulation plant — the arm `q̇ = 𝒥(q)⁻¹u` and the camera
//!   map (25), with the geometry we chose (the paper gives none).
//! - [`reference`]: set point and circular references with analytic derivatives.
//! - [`laws`]: a hand transcription of (27), the comparator for the generated laws.
//! - [`asymptote`]: the error system (29) and the limit angle of `z`.
//! - [`loops`]: robot and image-model closed loops.

pub mod asymptote;
pub mod laws;
pub mod loops;
pub mod reference;
pub mod robot;
pub mod sim;
pub mod example;
pub mod figures;

pub use example::VisualServoExample;
