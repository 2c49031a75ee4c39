//! Sweeps are deterministic, parallel and summarised correctly.

use iandi_runtime::sweep::{percentile, summarize};
use iandi_runtime::{linspace, solve, sweep, Dopri5, Grid, OdeSystem, Rng, SimError};

struct Osc(f64);
impl OdeSystem for Osc {
    type State = [f64; 2];
    fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
        *dx = [x[1], -self.0 * x[0] - 0.2 * x[1]];
    }
}

fn run(i: usize, rng: &mut Rng) -> Result<Vec<f64>, SimError> {
    let k = rng.range(0.5, 4.0);
    let x0 = rng.gaussian(0.0, 1.0);
    if i % 17 == 3 {
        // some runs fail, deterministically
        return Err(SimError::InvalidTolerance {
            rtol: -1.0,
            atol: 0.0,
        });
    }
    let sol = solve(
        &Osc(k),
        0.0,
        [x0, 0.0],
        5.0,
        &Dopri5::new(1e-8, 1e-10),
        |_, _| {},
    )?;
    Ok(vec![k, x0, sol.x[0], sol.stats.accepted as f64])
}

const NAMES: [&str; 4] = ["k", "x0", "x_final", "steps"];

#[test]
fn same_seed_same_csv_regardless_of_threads() {
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let a = one.install(|| sweep(300, 7, run, &NAMES, false));
    let b = two.install(|| sweep(300, 7, run, &NAMES, true));
    assert_eq!(a.to_csv_string(), b.to_csv_string());
    let c = two.install(|| sweep(300, 8, run, &NAMES, false));
    assert_ne!(a.to_csv_string(), c.to_csv_string());
    // failures are recorded in place
    assert_eq!(
        a.failures().map(|(i, _)| i).collect::<Vec<_>>(),
        (0..300).filter(|i| i % 17 == 3).collect::<Vec<_>>()
    );
    assert_eq!(a.n_ok(), 300 - 18);
    let csv = a.to_csv_string();
    let line3 = csv.lines().nth(4).unwrap();
    assert!(
        line3.starts_with("3,0,,,,,") && line3.contains("invalid tolerances"),
        "{line3}"
    );
}

#[test]
fn per_run_generators_are_independent_and_well_distributed() {
    // identical (seed, index) → identical stream; neighbours differ
    assert_eq!(Rng::for_run(1, 5).next_u64(), Rng::for_run(1, 5).next_u64());
    assert_ne!(Rng::for_run(1, 5).next_u64(), Rng::for_run(1, 6).next_u64());
    assert_ne!(Rng::for_run(1, 5).next_u64(), Rng::for_run(2, 5).next_u64());
    let mut r = Rng::seed_from(123);
    let n = 200_000;
    let u: Vec<f64> = (0..n).map(|_| r.uniform()).collect();
    assert!(u.iter().all(|&v| (0.0..1.0).contains(&v)));
    let s = summarize("u", &u);
    assert!((s.mean - 0.5).abs() < 0.005 && (s.std - (1.0f64 / 12.0).sqrt()).abs() < 0.005);
    let g: Vec<f64> = (0..n).map(|_| r.normal()).collect();
    let s = summarize("g", &g);
    assert!(s.mean.abs() < 0.01 && (s.std - 1.0).abs() < 0.01, "{s:?}");
    assert!((s.p95 - 1.6449).abs() < 0.02, "{s:?}");
    let counts = (0..60_000).fold([0usize; 3], |mut c, _| {
        c[r.below(3) as usize] += 1;
        c
    });
    assert!(
        counts.iter().all(|&c| (19_000..21_000).contains(&c)),
        "{counts:?}"
    );
}

#[test]
fn summary_statistics_are_exact_on_small_data() {
    let s = summarize("x", &[4.0, 1.0, f64::NAN, 3.0, 2.0]);
    assert_eq!(
        (s.n, s.non_finite, s.min, s.max, s.median, s.mean),
        (4, 1, 1.0, 4.0, 2.5, 2.5)
    );
    assert!((s.std - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
    assert_eq!(percentile(&[1.0, 2.0, 3.0, 4.0, 5.0], 25.0), Some(2.0));
    assert_eq!(percentile(&[1.0, 2.0], 50.0), Some(1.5));
    assert_eq!(percentile(&[], 50.0), None);
    assert_eq!(percentile(&[1.0], 101.0), None);
    assert!(summarize("e", &[]).mean.is_nan());
}

#[test]
fn grid_sweeps_and_wrong_widths() {
    let grid = Grid::new(vec![linspace(1.0, 2.0, 3), vec![10.0, 20.0]]);
    assert_eq!(grid.len(), 6);
    assert_eq!(grid.point(0), Some(vec![1.0, 10.0]));
    assert_eq!(grid.point(1), Some(vec![1.0, 20.0]));
    assert_eq!(grid.point(5), Some(vec![2.0, 20.0]));
    assert_eq!(grid.point(6), None);
    let rep = sweep(
        grid.len(),
        0,
        |i, _| Ok(grid.point(i).unwrap_or_default()),
        &["a", "b"],
        false,
    );
    assert_eq!(rep.column("a").unwrap(), [1.0, 1.0, 1.5, 1.5, 2.0, 2.0]);
    let rep = sweep(3, 0, |_, _| Ok(vec![1.0]), &["a", "b"], false);
    assert_eq!(rep.n_ok(), 0);
    assert!(matches!(rep.runs[0], Err(SimError::InvalidInput { .. })));
    let empty = sweep(0, 0, |_, _| Ok(vec![]), &[], false);
    assert!(empty.is_empty() && empty.to_csv_string() == "run,ok,error\n");
}
