//! The paper's examples (issues #5–#7): each a short `design!` block, its
//! comparators and simulation plants, its scenarios and its reproduction.
#![forbid(unsafe_code)]

pub mod boost;
pub mod example1;
pub mod flight;
pub mod registry;
pub mod visual_servo;
pub mod wing_rock;

pub use registry::{examples, Example};
