//! Hand-written baselines of the paper's closed loops (issue #8).
//!
//! Written from the paper's equations (sections 3 and 5), independently of
//! iandi's generated code; checked against `bench/peers/reference_rhs.json`
//! by `bench/peers/bench.py`.
#![forbid(unsafe_code)]

pub mod boost;
pub mod timing;
pub mod wing_rock;
