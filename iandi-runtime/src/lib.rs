//! What iandi's generated controllers run on (see issue #4).
//!
//! Generated code (from [`design!`]) names only paths re-exported here.
#![forbid(unsafe_code)]

pub mod design;
pub mod system;

pub use design::*;
pub use iandi_macros::design;
pub use system::{OdeSystem, State};
