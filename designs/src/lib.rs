//! The paper's examples (issues #5–#7).
#![forbid(unsafe_code)]
