//! Timing harness of the scale study (issue #8, BENCHMARKS.md §5), shared by the
//! workspace bench `benches/scale.rs` (every length; writes `bench/scale/eval.json`
//! and the plot `bench/scale/scale.png`) and the non-workspace crate
//! `bench/scale/compile` (one feature per length, for the build cost of each design
//! alone; prints only).
//!
//! Protocol: 256 deterministic pseudo-random points per design; a round runs every
//! design once (warm-up, then best of 5 repetitions of `evals` evaluations, so
//! repetitions the scheduler preempted are discarded); 15 rounds; median and
//! [min–max] over the rounds. The includer declares `mod common`
//! (`benches/common/mod.rs`) at its crate root.

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use iandi_runtime::{Figure, OdeSystem};

use crate::common::{points, rhs_sum};

/// One timed case: the closed loop and its points, type-erased.
pub struct Case {
    n: usize,
    run: Box<dyn Fn() -> f64>,
    npts: usize,
    samples: Vec<f64>,
}

/// The closed loop `sys` of the design with regressor length `n` (state 3 + n).
pub fn case<S: OdeSystem<State = [f64; N]> + 'static, const N: usize>(n: usize, sys: S) -> Case {
    // x1, x2, x3 as in the wing-rock scenarios, then the estimates θ̂.
    let scale: [f64; N] = core::array::from_fn(|i| match i {
        0 => 0.5,
        1 => 1.0,
        2 => 5.0,
        _ => 1.0,
    });
    let pts = points(256, &scale, 1);
    let mut dx = [0.0; N];
    for p in &pts {
        sys.rhs(0.0, p, &mut dx);
        assert!(
            dx.iter().all(|v| v.is_finite()),
            "length {n}: non-finite rhs at {p:?}"
        );
    }
    let npts = pts.len();
    Case {
        n,
        run: Box::new(move || rhs_sum(&sys, &pts)),
        npts,
        samples: Vec::new(),
    }
}

/// θ of the closed loops: the wing-rock values (`THETA_TRUE` of
/// `bench/handwritten/src/wing_rock.rs`) for the first five entries, small
/// alternating values for the rest.
pub fn theta<const Q: usize>() -> [f64; Q] {
    const WR: [f64; 5] = [0.0, -18.59521, 0.47947, -1.97488, 0.00954708];
    core::array::from_fn(|i| {
        if i < 5 {
            WR[i]
        } else {
            0.01 * if i % 2 == 0 { 1.0 } else { -1.0 } / (i as f64)
        }
    })
}

/// The load average (1, 5, 15 min) from `/proc/loadavg`.
pub fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".to_string())
}

fn stats(v: &[f64]) -> (f64, f64, f64) {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    (s[s.len() / 2], s[0], s[s.len() - 1])
}

/// Times every case (interleaved rounds), prints the table and, given `eval_file`,
/// writes it as JSON to `dir/eval_file`; with `plot`, also draws `dir/scale.png` from
/// it and from `dir/expand.json` (and `dir/compile.json` where present).
pub fn run(cases: &mut [Case], dir: &Path, eval_file: Option<&str>, plot: bool) {
    if cases.is_empty() {
        println!("scale: no design compiled in (enable a length feature)");
        return;
    }
    let load_start = load();
    let rounds = 15;
    let reps = 5;
    // Evaluations per repetition: about 2 ms of work for each design.
    let evals: Vec<usize> = cases
        .iter()
        .map(|c| {
            let t0 = Instant::now();
            black_box((c.run)());
            let per = t0.elapsed().as_secs_f64() / c.npts as f64;
            ((2e-3 / per) as usize / c.npts).max(1)
        })
        .collect();
    for _ in 0..rounds {
        for (c, &k) in cases.iter_mut().zip(&evals) {
            black_box((c.run)());
            let mut best = f64::INFINITY;
            for _ in 0..reps {
                let t0 = Instant::now();
                for _ in 0..k {
                    black_box((c.run)());
                }
                best = best.min(t0.elapsed().as_secs_f64() / (k * c.npts) as f64);
            }
            c.samples.push(best * 1e9);
        }
    }
    let load_end = load();
    println!("scale: closed-loop rhs, ns per evaluation ({rounds} rounds, best of {reps}; load {load_start} -> {load_end})");
    println!("{:>4} {:>10} {:>10} {:>10}", "n", "median", "min", "max");
    let mut json = String::from("[\n");
    let mut ns = Vec::new();
    let mut eval = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        let (med, lo, hi) = stats(&c.samples);
        println!("{:>4} {:>10.1} {:>10.1} {:>10.1}", c.n, med, lo, hi);
        json.push_str(&format!(
            "  {{\"n\": {}, \"eval_ns_median\": {med:.2}, \"eval_ns_min\": {lo:.2}, \"eval_ns_max\": {hi:.2}, \"rounds\": {rounds}, \"load\": \"{load_start} -> {load_end}\"}}{}\n",
            c.n,
            if k + 1 < cases.len() { "," } else { "" }
        ));
        ns.push(c.n as f64);
        eval.push(med);
    }
    json.push_str("]\n");
    if let Some(file) = eval_file {
        match std::fs::write(dir.join(file), json) {
            Ok(()) => println!("wrote {}", dir.join(file).display()),
            Err(e) => eprintln!("could not write {file}: {e}"),
        }
    }
    if plot {
        draw(dir, &ns, &eval);
    }
}

/// Rows of a JSON array file in `dir` (empty when missing or malformed).
fn rows(dir: &Path, file: &str) -> Vec<serde_json::Value> {
    let Ok(text) = std::fs::read_to_string(dir.join(file)) else {
        eprintln!("no {}", dir.join(file).display());
        return Vec::new();
    };
    match serde_json::from_str::<serde_json::Value>(&text) {
        Ok(v) => v.as_array().cloned().unwrap_or_default(),
        Err(e) => {
            eprintln!("{file} does not parse: {e}");
            Vec::new()
        }
    }
}

/// Column `key` of `rows` against `n`, scaled by `k`.
fn col(rows: &[serde_json::Value], key: &str, k: f64) -> (Vec<f64>, Vec<f64>) {
    rows.iter()
        .filter_map(|r| Some((r["n"].as_f64()?, k * r[key].as_f64()?)))
        .unzip()
}

fn draw(dir: &Path, ns: &[f64], eval: &[f64]) {
    let expand = rows(dir, "expand.json");
    if expand.is_empty() {
        eprintln!("no expansion record: run the scale example first for the plot");
        return;
    }
    let compile = rows(dir, "compile.json");
    let (xn, best) = col(&expand, "best_ms", 1e-3);
    let (xc, comp) = col(&compile, "release_s", 1.0);
    let (xk, check) = col(&compile, "clippy_s", 1.0);
    let (xl, lines) = col(&expand, "lines", 1.0);
    let (xd, dag) = col(&expand, "dag", 1.0);
    // Linear growth through the largest compiled length, for the eye.
    let (n_last, e_last) = (ns[ns.len() - 1], eval[eval.len() - 1]);
    let linear: Vec<f64> = ns.iter().map(|n| e_last * n / n_last).collect();
    let fig = Figure::new("wing-rock-like designs against regressor length")
        .columns(2)
        .size(1100, 820)
        .phase("regressor length", "build cost [s]", |p| {
            p.series("expand() best (release example)", &xn, &best)
                .series("compile, release (best)", &xc, &comp)
                .series("clippy, dev (best)", &xk, &check)
        })
        .phase("regressor length", "emitted lines (prettyplease)", |p| {
            p.series("lines", &xl, &lines)
        })
        .phase("regressor length", "derived DAG nodes", |p| {
            p.series("dag nodes", &xd, &dag)
        })
        .phase(
            "regressor length",
            "closed-loop rhs eval [ns] (median)",
            |p| {
                p.series("eval", ns, eval)
                    .series("linear through the last point", ns, &linear)
            },
        );
    match fig.save(dir.join("scale.png")) {
        Ok(()) => println!("wrote {}", dir.join("scale.png").display()),
        Err(e) => eprintln!("plot failed: {e}"),
    }
}
