//! Helpers shared by the benches: deterministic test points and a summed rhs sweep.

use std::hint::black_box;

use iandi_runtime::OdeSystem;

/// Deterministic pseudo-random points in `[-scale, scale]` (SplitMix64), so every
/// contender of a bench sees the same inputs.
pub fn points<const N: usize>(n: usize, scale: &[f64; N], seed: u64) -> Vec<[f64; N]> {
    let mut s = seed;
    let mut next = move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..n)
        .map(|_| core::array::from_fn(|i| scale[i] * next()))
        .collect()
}

/// Evaluates the rhs at every point and sums the outputs (so no evaluation is dead code).
pub fn rhs_sum<S: OdeSystem<State = [f64; N]>, const N: usize>(sys: &S, pts: &[[f64; N]]) -> f64 {
    let mut acc = 0.0;
    let mut dx = [0.0; N];
    for p in pts {
        sys.rhs(0.0, black_box(p), &mut dx);
        acc += dx.iter().sum::<f64>();
    }
    acc
}
