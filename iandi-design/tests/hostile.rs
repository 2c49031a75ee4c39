//! Hostile designs (issue #16): the shapes that crashed the compiler, took
//! quadratic memory or folded to NaN come back as spanned errors or as code,
//! each within a stack, time and memory budget.
//!
//! Each case expands in its own thread with a small stack ([`STACK`], an
//! eighth of the compiler's 8 MiB main thread, on which `design!` runs), must
//! return within [`SECONDS`], and its thread's peak heap (counted by the
//! allocator below) must stay under the case's budget. A stack overflow aborts
//! the test binary: that is a failure too.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::time::Duration;

/// Stack of the expansion thread: an eighth of the compiler's main thread (the
/// cases at the limits need about 0.5 MiB in the test profile, 2 MiB unoptimised).
const STACK: usize = 1 << 20;
/// Time limit of one case (they take milliseconds; CI machines are slow).
const SECONDS: u64 = 60;

// ------------------------------------------------------------ heap counting

thread_local! {
    static NOW: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn track(delta: isize) {
    let _ = NOW.try_with(|now| {
        let n = now.get() + delta;
        now.set(n);
        let _ = PEAK.try_with(|p| p.set(p.get().max(n)));
    });
}

/// The system allocator, counting each thread's live bytes and their peak.
struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        track(l.size() as isize);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        track(-(l.size() as isize));
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        track(new as isize - l.size() as isize);
        unsafe { System.realloc(p, l, new) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

// ------------------------------------------------------------ running a case

/// What one expansion gave: `Ok` or the error messages, and the peak heap of
/// its thread in bytes.
struct Outcome {
    result: Result<(), Vec<String>>,
    peak: usize,
}

/// Expands `src` (the tokens inside `design! { }`) on a thread with [`STACK`]
/// bytes of stack; panics if no result comes within [`SECONDS`].
fn expand(src: String) -> Outcome {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::Builder::new()
        .stack_size(STACK)
        .spawn(move || {
            let tokens: proc_macro2::TokenStream = src.parse().expect("the case lexes");
            let result = iandi_design::try_expand(tokens)
                .map(|_| ())
                .map_err(|es| es.iter().map(|e| e.to_string()).collect());
            let peak = PEAK.with(|p| p.get()).max(0) as usize;
            let _ = tx.send(Outcome { result, peak });
        })
        .expect("spawn");
    rx.recv_timeout(Duration::from_secs(SECONDS))
        .unwrap_or_else(|_| panic!("no result within {SECONDS} s (or the expansion panicked)"))
}

/// Expands and checks the heap budget (MiB).
fn expand_within(src: String, mib: usize) -> Result<(), Vec<String>> {
    let o = expand(src);
    assert!(
        o.peak <= mib << 20,
        "peak heap {} MiB over the budget of {mib} MiB",
        o.peak >> 20
    );
    o.result
}

fn expect_ok(src: String, mib: usize) {
    if let Err(e) = expand_within(src, mib) {
        panic!("expected code, got {e:?}");
    }
}

fn expect_error(src: String, mib: usize, needle: &str) {
    match expand_within(src, mib) {
        Ok(()) => panic!("expected an error containing {needle:?}, got code"),
        Err(e) => assert!(
            e.iter().any(|m| m.contains(needle)),
            "expected an error containing {needle:?}, got {e:?}"
        ),
    }
}

// ------------------------------------------------------------ the designs

/// A valid design around `law` (a scalar law in `x` and `est(theta)`), with
/// `extra` items before the plant.
fn design(extra: &str, law: &str) -> String {
    format!(
        "pub struct D;
         state x;
         input u;
         unknown theta;
         gain gamma = 1.0;
         {extra}
         plant {{ der(x) = theta * x^2 + u; }}
         beta theta = gamma * x^3 / 3;
         control u = -x - est(theta) * x^2 + {law};"
    )
}

fn parens(n: usize) -> String {
    format!("{}x{}", "(".repeat(n), ")".repeat(n))
}

fn long_sum(n: usize) -> String {
    (0..n)
        .map(|i| format!("{i}.5*x"))
        .collect::<Vec<_>>()
        .join(" + ")
}

/// The chain: `let a{i} = {i}.5*x^2 + sin(x) - a{i-1};`.
fn let_chain(n: usize) -> String {
    let mut s = String::from("let a0 = x;\n");
    for i in 1..n {
        s.push_str(&format!("let a{i} = {i}.5*x^2 + sin(x) - a{};\n", i - 1));
    }
    s
}

/// `n` lets, each reading the one at half its index (a shallow tree of lets).
fn let_tree(n: usize) -> String {
    let mut s = String::from("let a0 = x;\n");
    for i in 1..n {
        s.push_str(&format!("let a{i} = {i}.5*x^2 + sin(x) - a{};\n", i / 2));
    }
    s
}

/// `let a{i} = sin(a{i-1});`: the expression DAG as deep as the chain.
fn sin_chain(n: usize) -> String {
    let mut s = String::from("let a0 = x;\n");
    for i in 1..n {
        s.push_str(&format!("let a{i} = sin(a{});\n", i - 1));
    }
    s
}

// ------------------------------------------------------------ the cases

#[test]
fn deep_nesting_is_a_spanned_error_not_a_crash() {
    expect_ok(design("", &parens(120)), 16);
    // 10,000 crashed rustc (stack overflow inside the macro).
    expect_error(design("", &parens(10_000)), 16, "nested too deeply");
    expect_error(design("", &parens(150)), 16, "nested too deeply");
    expect_error(
        design("", &format!("{}x", "-".repeat(1000))),
        16,
        "nested too deeply",
    );
    expect_error(
        design("", &vec!["x"; 1000].join("^")),
        16,
        "nested too deeply",
    );
    expect_error(
        design("", &vec!["x"; 1000].join("/")),
        16,
        "nested too deeply",
    );
}

#[test]
fn long_sums_expand_and_past_the_size_limit_are_errors() {
    // 20,000 terms (269 KB) crashed rustc; a long sum is stored balanced now.
    expect_ok(design("", &long_sum(20_000)), 128);
    expect_ok(design("", &vec!["x"; 5_000].join("*")), 128);
    expect_error(design("", &long_sum(40_000)), 256, "too large");
}

#[test]
fn let_chains_stay_linear_in_memory_and_bounded_in_depth() {
    // 4,000 such lets took 1.1 GB: what validation handed on grew with every
    // let. The chain is limited in depth; the tree of lets is not.
    let small = expand(design(&let_tree(1_000), "a999"));
    let large = expand(design(&let_tree(4_000), "a3999"));
    assert!(small.result.is_ok() && large.result.is_ok());
    assert!(
        large.peak < 8 * small.peak.max(1 << 20),
        "peak heap {} KiB for 4,000 lets vs {} KiB for 1,000: not linear",
        large.peak >> 10,
        small.peak >> 10
    );
    assert!(large.peak < 64 << 20, "{} MiB", large.peak >> 20);
    expect_ok(design(&let_chain(240), "a239"), 32);
    expect_error(design(&let_chain(4_000), "a3999"), 64, "through `let`s");
    expect_error(design(&let_tree(4_097), "a0"), 256, "too many `let`s");
    expect_ok(design(&sin_chain(240), "a239"), 64);
    expect_error(design(&sin_chain(300), "a299"), 64, "through `let`s");
}

#[test]
fn huge_exponents_are_errors() {
    for (law, needle) in [
        (
            "x^-9223372036854775807",
            "the exponent `-9223372036854775807` is too large",
        ),
        ("x^2000", "too large"),
        ("pow(x, 5000)", "too large"),
        ("2^3^2^5 * x", "the exponent `3^(2^5)`"),
    ] {
        expect_error(design("", law), 16, needle);
    }
    // Large but allowed: expanded in milliseconds.
    expect_ok(design("", "(x + 1)^64"), 64);
    expect_ok(design("", "((x^1000)^1000)^1000"), 16);
}

#[test]
fn non_finite_constants_are_errors_naming_the_term() {
    for (law, needle) in [
        ("(-1)^0.5 * x", "`(-1)^0.5` is not a real number"),
        ("0^-1 * x", "`0^(-1)` is infinite"),
        ("10^400*0 * x", "`10^400` is infinite"),
        ("ln(0) * x", "`ln(0)` is infinite"),
        ("acos(2) * x", "`acos(2)` is NaN"),
        ("sqrt(-1) * x", "`sqrt(-1)` is NaN"),
        ("exp(1000) * x", "`exp(1000)` is infinite"),
        ("(-8)^(1/3) * x", "write `-(8^(1/3))`"),
        ("x / (1 - 1)", "division by zero"),
        ("x^(1/0)", "division by zero"),
        // folds to 0 only after lowering (found by the grammar fuzzer: a law
        // held inf*theta)
        (
            "(0 * x)^-2 * x",
            "division by zero: `0` to a negative power",
        ),
    ] {
        expect_error(design("", law), 16, needle);
    }
    // A negative base with an integer exponent is a real number.
    expect_ok(design("", "(-8)^3 * x + (-2)^(6/3) * x"), 16);
}

#[test]
fn reversed_bounds_unused_unknowns_and_bad_names_are_errors() {
    let src = design("", "x").replace("input u;", "input u in [1, -1];");
    expect_error(src, 16, "the bounds of input `u` are reversed");
    expect_error(design("", "sat(x, 1, -1)"), 16, "needs lo ≤ hi");
    let src = design("unknown phi;\nbeta phi = 0;", "x");
    expect_error(src, 16, "`phi` appears nowhere in the plant");
    let src = design("", "x").replace("pub struct D;", "pub struct f64;");
    expect_error(src, 16, "`f64` cannot name a design");
    let src = design("state v[2];", "v[-1]").replace(
        "der(x) = theta * x^2 + u;",
        "der(x) = theta * x^2 + u; der(v) = [v[1], 0];",
    );
    expect_error(src, 16, "an index must be a non-negative integer literal");
    let src = design("", "x").replace("gain gamma", "gain r#fn");
    expect_error(src, 16, "`fn` is a Rust keyword");
    // A raw identifier that is no keyword is the plain name.
    let src = design("", "r#gamma * x");
    expect_ok(src, 16);
}

/// The table of `BENCHMARKS.md` ("Memory against the number of lets"): the
/// issue's chain of `n` lets, for each `n` of `IANDI_LETS` (comma-separated),
/// with the peak heap of the expansion thread:
/// `cargo test --release -p iandi-design --test hostile -- --ignored --nocapture lets_peak_heap`.
#[test]
#[ignore]
fn lets_peak_heap() {
    let ns = std::env::var("IANDI_LETS").unwrap_or_else(|_| "100,250,1000,4000,25000".into());
    for n in ns
        .split(',')
        .map(|s| s.trim().parse::<usize>().expect("a number"))
    {
        let t0 = std::time::Instant::now();
        let o = expand(design(&let_chain(n), &format!("a{}", n - 1)));
        let what = match &o.result {
            Ok(()) => "code".to_string(),
            Err(e) => format!("error: {}", e[0].chars().take(60).collect::<String>()),
        };
        println!(
            "{n:>6} lets: peak heap {:>7.1} MiB, {:>6.3} s, {what}",
            o.peak as f64 / (1 << 20) as f64,
            t0.elapsed().as_secs_f64()
        );
    }
}

// ------------------------------------------------------------ the fuzz

use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, .. ProptestConfig::default() })]

    /// The shapes above, combined at random sizes around the limits: the
    /// expansion returns code or errors (never panics, never overflows its
    /// 1 MiB stack) within the time limit and 256 MiB of heap.
    #[test]
    fn hostile_shapes_never_panic_and_stay_in_budget(
        nest in 0usize..200,
        sum in 1usize..3_000,
        chain in 1usize..400,
        tree in 1usize..600,
        exponent in prop::sample::select(vec![
            "2", "-1", "64", "1024", "1025", "-9223372036854775807", "0.5", "(1/3)", "gamma",
        ]),
        constant in prop::sample::select(vec![
            "1", "ln(0)", "(-1)^0.5", "0^-1", "10^400*0", "2^3^2^5", "acos(2)",
            "sqrt(-1)", "(-8)^(1/3)", "(1/0)", "exp(709)", "exp(710)", "sat(1, 2, -2)",
        ]),
    ) {
        let mut lets = let_chain(chain);
        for i in 0..tree {
            lets.push_str(&format!("let b{i} = {i}.25*x - sin(b{});\n", i / 2).replace("sin(b0)", "x"));
        }
        let law = format!(
            "{} + {} + a{} * {constant} + x^{exponent} + b{}",
            parens(nest),
            long_sum(sum),
            chain - 1,
            tree - 1
        );
        let o = expand(design(&lets, &law));
        prop_assert!(o.peak <= 256 << 20, "peak heap {} MiB", o.peak >> 20);
    }
}
