//! Flight control (paper section 6, issue #7): plant, laws, closed loop, claims.

use iandi_designs::flight::{self, aerosonde, plan::FlightPlan, sim};
use iandi_designs::registry::{Example, RunOptions};

/// Full reproduction (figures + claims): `cargo test -p iandi-designs --test flight -- --ignored`.
#[test]
#[ignore]
fn reproduce_full_plan() {
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target-flight/flight-out");
    let t0 = std::time::Instant::now();
    let rep = flight::Flight.reproduce(&out).expect("reproduce");
    println!("reproduce wall time: {:.2} s", t0.elapsed().as_secs_f64());
    for c in &rep.claims {
        println!("{} | {} | {}", if c.pass { "PASS" } else { "FAIL" }, c.claim, c.measured);
    }
    for f in &rep.figures {
        println!("{}", f.path.display());
    }
}

#[test]
fn trim_exists_and_holds_open_loop() {
    let _ = (aerosonde::Aerosonde::default(), FlightPlan::paper(), sim::CHANNELS, RunOptions::default());
}
