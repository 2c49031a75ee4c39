//! The timing protocol shared by the rhs timing binaries (same as `bench/peers/harness.c`).

use std::hint::black_box;
use std::time::Instant;

/// Reads `npts` points of `N` little-endian f64 each.
pub fn read_points<const N: usize>(path: &str, npts: usize) -> Result<Vec<[f64; N]>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{path}: {e}"))?;
    if bytes.len() != npts * N * 8 {
        return Err(format!(
            "{path}: {} bytes, expected {}",
            bytes.len(),
            npts * N * 8
        ));
    }
    let vals: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect();
    Ok(vals
        .chunks_exact(N)
        .map(|c| core::array::from_fn(|i| c[i]))
        .collect())
}

/// Times `reps` repetitions (after one warm-up) of `n` evaluations of `f`, cycling
/// through `pts` (a power-of-two count) and accumulating every output component;
/// returns ns per evaluation per repetition and the accumulators' sum.
pub fn time_loop<const N: usize>(
    pts: &[[f64; N]],
    n: usize,
    reps: usize,
    f: impl Fn(&[f64; N]) -> [f64; N],
) -> (Vec<f64>, f64) {
    let mask = pts.len() - 1;
    let mut acc = [0.0_f64; N];
    let mut ns = Vec::with_capacity(reps);
    for r in 0..=reps {
        let t0 = Instant::now();
        for i in 0..n {
            let out = f(&pts[i & mask]);
            for k in 0..N {
                acc[k] += out[k];
            }
        }
        let dt = t0.elapsed().as_secs_f64() * 1e9 / n as f64;
        if r > 0 {
            ns.push(dt); // r = 0: warm-up
        }
    }
    (ns, black_box(acc.iter().sum()))
}
