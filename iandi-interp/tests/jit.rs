//! The JIT's operations against the tape's and against the one definition of
//! each rule (`iandi_expr::semantics`), on special values: NaN,
//! ±∞, ±0, subnormals, large and ordinary numbers. `sat`, `sign`, `min`, `max`
//! and `ite` select by comparisons, whose NaN cases are the ones a native
//! `minsd`/`maxsd` or a NaN-propagating `fmin` would get wrong; the calls
//! (`sin` … `powf`) must be the std methods bit for bit; `powi` must square
//! and multiply in the tape's order.

use iandi_expr::emit::{optimize, program};
use iandi_expr::semantics::scalar as rule;
use iandi_expr::Ctx;
use iandi_interp::jit::compile_tape;
use iandi_interp::tape::{Builder, Reg};
use std::hint::black_box;

const SPECIAL: [f64; 14] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    1.0,
    -1.0,
    2.5,
    -0.75,
    1e-310,
    -1e-310,
    1e300,
    -1e300,
    0.5,
];

/// Same bits, or both NaN (the payload of a NaN is not specified).
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Every assignment of `SPECIAL` to `arity` symbols (for 3 and 4 arguments a
/// strided subset with the NaN and infinite cases of every position).
fn points(arity: usize) -> Vec<Vec<f64>> {
    let n = SPECIAL.len();
    let total = n.pow(arity as u32);
    let step = if arity <= 2 { 1 } else { 7 };
    let mut out: Vec<Vec<f64>> = (0..total)
        .step_by(step)
        .map(|mut k| {
            (0..arity)
                .map(|_| {
                    let v = SPECIAL[k % n];
                    k /= n;
                    v
                })
                .collect()
        })
        .collect();
    // each position NaN / ±∞ with ordinary others
    for pos in 0..arity {
        for special in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut p = vec![0.25; arity];
            p[pos] = special;
            out.push(p);
        }
    }
    out
}

/// The expected value at a point.
type Want<'a> = dyn Fn(&[f64]) -> f64 + 'a;

/// Compiles `text` over the symbols `a, b, c, d` (the first `arity`) to the
/// tape and to machine code, and checks both against `want` at every point.
fn check(text: &str, arity: usize, want: &dyn Fn(&[f64]) -> f64) {
    check_with(text, arity, Some(want))
}

/// The same; `want: None` compares the JIT with the tape only (where the
/// expression layer may rewrite the text, e.g. factor a sum).
fn check_with(text: &str, arity: usize, want: Option<&Want<'_>>) {
    let names = ["a", "b", "c", "d"];
    let mut cx = Ctx::new();
    let e = cx.parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
    let p = optimize(&program(&cx, &[e]));
    let mut b = Builder::new(arity);
    let out = b
        .program(&p, &mut |s| {
            names[..arity]
                .iter()
                .position(|n| *n == s)
                .map(|i| i as Reg)
        })
        .unwrap_or_else(|e| panic!("{text}: {e}"));
    let tape = b.finish();
    let code = compile_tape(&tape, arity, &out).unwrap_or_else(|e| panic!("{text}: {e}"));
    let f = code.function(0);
    let mut regs = tape.registers();
    let mut got = [0.0];
    let mut n = 0;
    for p in points(arity) {
        regs[..arity].copy_from_slice(&p);
        f.call(0.0, &[], &regs, &mut got);
        let jit = got[0];
        let mut r = regs.clone();
        tape.run(&mut r);
        let tp = r[out[0] as usize];
        assert!(same(jit, tp), "{text} at {p:?}: JIT {jit:e}, tape {tp:e}");
        if let Some(want) = want {
            let w = want(black_box(&p));
            assert!(same(jit, w), "{text} at {p:?}: JIT {jit:e}, Rust {w:e}");
        }
        n += 1;
    }
    assert!(n >= SPECIAL.len(), "{text}: {n} points");
}

#[test]
fn min_and_max_return_the_other_operand_for_nan() {
    check("min(a, b)", 2, &|v| rule::min(v[0], v[1]));
    check("max(a, b)", 2, &|v| rule::max(v[0], v[1]));
    check("min(a, b) * 2 + max(a, 1)", 2, &|v| {
        rule::min(v[0], v[1]) * 2.0 + rule::max(v[0], 1.0)
    });
}

#[test]
fn sat_propagates_a_nan_value_and_ignores_a_nan_bound() {
    check("sat(a, b, c)", 3, &|v| rule::sat(v[0], v[1], v[2]));
    check("sat(a, -1, 1)", 1, &|v| rule::sat(v[0], -1.0, 1.0));
    check("sat(a * b, -2, 3)", 2, &|v| {
        rule::sat(v[0] * v[1], -2.0, 3.0)
    });
}

#[test]
fn sign_keeps_nan_and_maps_both_zeros_to_plus_zero() {
    check("sign(a)", 1, &|v| rule::sign(v[0]));
    check("sign(a - b)", 2, &|v| rule::sign(v[0] - v[1]));
}

#[test]
fn ite_compares_ordered_so_nan_takes_the_else_branch() {
    check("ite(a < b, c, d)", 4, &|v| {
        if v[0] < v[1] {
            v[2]
        } else {
            v[3]
        }
    });
    check("ite(a <= b, c, d)", 4, &|v| {
        if v[0] <= v[1] {
            v[2]
        } else {
            v[3]
        }
    });
    check("ite(a > b, c, d)", 4, &|v| {
        if v[0] > v[1] {
            v[2]
        } else {
            v[3]
        }
    });
    check("ite(a >= b, c, d)", 4, &|v| {
        if v[0] >= v[1] {
            v[2]
        } else {
            v[3]
        }
    });
}

#[test]
fn calls_are_the_std_methods_bit_for_bit() {
    type F = fn(f64) -> f64;
    let one: [(&str, F); 11] = [
        ("exp(a)", f64::exp),
        ("ln(a)", f64::ln),
        ("sin(a)", f64::sin),
        ("cos(a)", f64::cos),
        ("tan(a)", f64::tan),
        ("atan(a)", f64::atan),
        ("asin(a)", f64::asin),
        ("acos(a)", f64::acos),
        ("tanh(a)", f64::tanh),
        ("abs(a)", f64::abs),
        ("sqrt(a)", f64::sqrt),
    ];
    for (text, f) in one {
        check(text, 1, &|v| f(v[0]));
    }
    check("atan2(a, b)", 2, &|v| v[0].atan2(v[1]));
    check("pow(a, b)", 2, &|v| v[0].powf(v[1]));
}

#[test]
fn arithmetic_and_powi_follow_the_tape_order() {
    check_with("a*b - a/b + (-a)", 2, None);
    check_with("(a + b)^2 * c - a / (b * c + 1)", 3, None);
    // a^k through the tape's square-and-multiply; both must be the same
    // sequence (the reference is the tape's own order, written out)
    check("a^2", 1, &|v| v[0] * v[0]);
    check("a^3", 1, &|v| {
        let a2 = v[0] * v[0];
        v[0] * a2
    });
    check("a^5", 1, &|v| {
        let a2 = v[0] * v[0];
        let a4 = a2 * a2;
        v[0] * a4
    });
    check("a^-3", 1, &|v| {
        let a2 = v[0] * v[0];
        1.0 / (v[0] * a2)
    });
    check("a^7", 1, &|v| {
        let a2 = v[0] * v[0];
        let a4 = a2 * a2;
        (v[0] * a2) * a4
    });
}
