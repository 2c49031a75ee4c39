//! Adaptive flight control of a 6-DOF UAV along a flight plan (paper section 6, issue #7).
//!
//! Modules: [`aerosonde`] (truth plant), [`laws`] (hand transcription of (38)–(50)),
//! [`guidance_laws`] (path following (51)–(58) and command filters), [`plan`]
//! (section 6.4's flight plan), [`closed_loop`] (the composition).
pub mod aerosonde;
pub mod closed_loop;
pub mod guidance_laws;
pub mod laws;
pub mod plan;
