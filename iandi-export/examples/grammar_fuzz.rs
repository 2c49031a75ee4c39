//! The grammar fuzzer of design files: random designs from the DSL's own
//! grammar (`tests/common/grammar.rs`) through the derivation and the C export,
//! gcc reading every C file; counts what each came to and prints every panic,
//! non-finite law, failed export and rejected C with its design.
//!
//! ```sh
//! cargo build --release -p iandi-export --example grammar_fuzz
//! (ulimit -v 4000000; timeout 3600 target/release/examples/grammar_fuzz SEED SECONDS [MAX])
//! ```
//!
//! It stops after SECONDS (default 60) or MAX designs. Before each design it
//! writes its index and text to `target/grammar_fuzz.SEED.current` (so one that hangs or
//! exhausts memory under the limits is known). The corpus test
//! (`tests/grammar_corpus.rs`) runs a few hundred of the same designs in CI.

#[path = "../tests/common/grammar.rs"]
mod grammar;

use grammar::Outcome;
use std::time::{Duration, Instant};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seed: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let budget = Duration::from_secs(args.get(2).and_then(|s| s.parse().ok()).unwrap_or(60));
    let max: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(u64::MAX);
    // panics are counted and printed below, not by the default hook
    std::panic::set_hook(Box::new(|_| {}));
    let dir = std::env::temp_dir().join(format!("iandi-grammar-fuzz-{}", std::process::id()));
    let marker = std::path::PathBuf::from(format!("target/grammar_fuzz.{seed}.current"));
    let start = Instant::now();
    let (mut refused, mut exported, mut gcc_ok) = (0u64, 0u64, 0u64);
    let mut bad: Vec<(u64, String, String)> = Vec::new();
    let mut slowest = (Duration::ZERO, 0u64);
    let mut k = 0u64;
    while start.elapsed() < budget && k < max {
        let mut rng = iandi_expr::Rng::for_run(seed, k);
        let body = grammar::design(&mut rng, k);
        let _ = std::fs::write(&marker, format!("seed {seed} design {k}\n{body}"));
        let t = Instant::now();
        let outcome = grammar::check(&body, Some(&dir));
        let took = t.elapsed();
        if took > slowest.0 {
            slowest = (took, k);
        }
        match outcome {
            Outcome::Refused => refused += 1,
            Outcome::Exported { gcc } => {
                exported += 1;
                match gcc {
                    Some(true) | None => gcc_ok += 1,
                    Some(false) => bad.push((k, "gcc rejected the C".into(), body)),
                }
            }
            Outcome::NoC(e) => bad.push((k, format!("no C: {e}"), body)),
            Outcome::NonFinite(l) => bad.push((k, format!("non-finite law: {l}"), body)),
            Outcome::Panicked(p) => bad.push((k, format!("panic: {p}"), body)),
        }
        k += 1;
    }
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(&marker);
    for (k, what, body) in &bad {
        println!("--- design {k} (seed {seed}): {what}\n{body}");
    }
    println!(
        "seed {seed}: {k} designs in {:.1} s: {refused} refused with an error, {exported} derived and exported ({gcc_ok} taken by gcc), {} findings; slowest design {k_slow} at {:.3} s",
        start.elapsed().as_secs_f64(),
        bad.len(),
        slowest.0.as_secs_f64(),
        k_slow = slowest.1,
    );
}
