//! The four paper designs compiled through `design!` (the same files the designs
//! crate compiles), and a deterministic random source, for the tests that evaluate
//! the generated laws: `paper_laws.rs` and `closed_loop.rs`.
#![allow(dead_code)]

pub mod ex1 {
    include!("../../../designs/src/example1/design.rs");
}
pub mod wr {
    include!("../../../designs/src/wing_rock/design.rs");
}
pub mod bo {
    include!("../../../designs/src/boost/design.rs");
}
pub mod vs {
    include!("../../../designs/src/visual_servo/design.rs");
}

/// Deterministic uniform numbers in [-a, a] (a 64-bit LCG, top 53 bits).
pub struct Rng(pub u64);
impl Rng {
    pub fn f(&mut self, a: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * a
    }
}
