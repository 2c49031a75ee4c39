//! The seeded corpus of the grammar fuzzer (`examples/grammar_fuzz.rs`): the
//! first designs of seed 1, each refused with an error or derived into laws
//! with finite constants and exported as C that gcc takes; never a panic.

mod common;

use common::grammar::{check, design, Outcome};
use common::*;
use iandi_expr::Rng;

const DESIGNS: u64 = 300;

#[test]
fn the_first_designs_of_seed_1_derive_or_are_refused_and_their_c_compiles() {
    let dir = scratch("grammar-corpus");
    let gcc = have_gcc("grammar_corpus").then_some(dir.as_path());
    let (mut refused, mut exported) = (0, 0);
    let mut bad = Vec::new();
    for k in 0..DESIGNS {
        let body = design(&mut Rng::for_run(1, k), k);
        match check(&body, gcc) {
            Outcome::Refused => refused += 1,
            Outcome::Exported { gcc: Some(false) } => {
                bad.push(format!("{k}: gcc rejected\n{body}"))
            }
            Outcome::Exported { .. } => exported += 1,
            other => bad.push(format!("{k}: {other:?}\n{body}")),
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n---\n"));
    // both ends are reached: the corpus is not all errors nor all designs
    assert!(exported >= DESIGNS / 10, "{exported} exported");
    assert!(refused >= DESIGNS / 10, "{refused} refused");
}

/// Design 1014 of seed 1 folded `(0 * x3)^-2` into a law as `inf*theta_0`:
/// now it is refused, as a division by zero.
#[test]
fn a_zero_to_a_negative_power_found_by_the_fuzzer_is_refused() {
    let body = design(&mut Rng::for_run(1, 1014), 1014);
    assert!(body.contains("(0 * x3)^-2"), "{body}");
    assert_eq!(check(&body, None), Outcome::Refused, "{body}");
}

/// What the fuzzer's longer runs found (seeds 2 and 3, 480 s each): laws that
/// held `inf` from constants that overflow only once folded through a `let`
/// (`((h + 1)^37)^2` with `h = 6^30 - 5`) or from the coefficients of an
/// expansion (`integrate(((x1 + 1)^36 + 1)^42, x1)`). Each is now refused.
#[test]
fn overflowing_constants_found_by_the_fuzzer_are_refused() {
    for (seed, k) in [
        (2, 1231),
        (2, 3153),
        (3, 7243),
        (3, 18263),
        (3, 19503),
        (3, 22421),
        (3, 39187),
    ] {
        let body = design(&mut Rng::for_run(seed, k), k);
        assert_eq!(
            check(&body, None),
            Outcome::Refused,
            "seed {seed}, design {k}:\n{body}"
        );
    }
}
