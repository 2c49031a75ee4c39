//! Canonical construction: hash-consing, flattening, ordering, folding.

use iandi_expr::{Cmp, Ctx, ExprError, Func, Node, Num, Rational};

mod common;
use common::{assert_rows, text};

#[test]
fn hash_consing_gives_one_node_per_expression() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    let y = cx.sym("y");
    let a = cx.add(&[x, y]);
    let b = cx.add(&[y, x]);
    assert_eq!(a, b);
    let n = cx.len();
    let c = cx.add(&[x, y]);
    assert_eq!(c, a);
    assert_eq!(cx.len(), n, "no new node for an existing expression");
    assert_eq!(cx.sym("x"), x);
}

#[test]
fn sums_flatten_and_collect_like_terms() {
    assert_rows(
        text,
        "
        x + (y + x) + 2*x => 4*x + y
        x - x             => 0
        2*(x + y) - 2*x   => 2*y
        1/2 + 1/3         => 5/6
        x*y + y*x         => 2*x*y
        -(x + y)          => -x - y
    ",
    );
}

#[test]
fn products_collect_exponents_and_fold_numbers() {
    assert_rows(
        text,
        "
        x*x*x           => x^3
        x^2/x^2         => 1
        x^2/x^3         => 1/x
        2*x*3           => 6*x
        0*x             => 0
        (2*x*y)^2       => 4*x^2*y^2
        sqrt(4)         => 2
        sqrt(8)         => 2*sqrt(2)
        sqrt(2)*sqrt(2) => 2
        (x^(1/2))^2     => x
        (x^2)^(1/2)     => abs(x)
        2^10            => 1024
        (2/3)^(-2)      => 9/4
    ",
    );
}

#[test]
fn floats_are_contagious_and_kept() {
    let mut cx = Ctx::new();
    assert_rows(
        text,
        "
        0.5 + 1/2  => 1.0
        2.0*x      => 2.0*x
        x + 0.25*x => 1.25*x
    ",
    );
    let f = cx.float(2.0);
    let i = cx.int(2);
    assert_ne!(f, i, "a float literal is not the exact integer");
    let z = cx.float(-0.0);
    assert_eq!(z, cx.float(0.0));
    assert!(cx.is_zero(z));
}

#[test]
fn order_does_not_depend_on_creation_order() {
    let mut a = Ctx::new();
    let mut b = Ctx::new();
    // create symbols in opposite orders
    for s in ["x2", "gamma", "x1"] {
        a.sym(s);
    }
    for s in ["x1", "gamma", "x2"] {
        b.sym(s);
    }
    let src = "x2*abs(x1)*gamma + x1 - gamma*x2^2";
    let ea = a.parse(src).unwrap();
    let eb = b.parse(src).unwrap();
    assert_eq!(a.to_text(ea), b.to_text(eb));
    assert_eq!(a.to_text(ea), "gamma*abs(x1)*x2 - gamma*x2^2 + x1");
}

/// Symbols made after nodes that use others (sorting before, between and
/// after them) must not change the order of what was built: products and
/// sums made before and after the new symbols read as in a context that made
/// every symbol first, alphabetically.
#[test]
fn symbols_made_later_keep_the_alphabetical_order() {
    let texts = |cx: &mut Ctx, early_first: bool| {
        let names = ["m", "d", "t", "a", "k", "z", "b"];
        if !early_first {
            let mut sorted = names;
            sorted.sort();
            for s in sorted {
                cx.sym(s);
            }
        }
        let first = cx.parse("t*m*sin(m + t) + m^2 - t").unwrap();
        let later = cx
            .parse("z*t*a + k*m*b + d*cos(a*z) + sin(m + t)*b")
            .unwrap();
        let product = cx.mul(&[first, later]);
        let expanded = cx.expand(product);
        [first, later, product, expanded].map(|e| cx.to_text(e))
    };
    let made_late = texts(&mut Ctx::new(), true);
    let made_first = texts(&mut Ctx::new(), false);
    assert_eq!(made_late, made_first);
    assert_eq!(made_late[0], "sin(m + t)*m*t + m^2 - t");
    assert_eq!(made_late[1], "cos(a*z)*d + a*t*z + b*k*m + b*sin(m + t)");
}

#[test]
fn abs_and_sign_canonical_forms() {
    let mut cx = Ctx::new();
    assert_rows(
        text,
        "
        sign(x)*x      => abs(x)
        sign(x)*x^3    => abs(x)*x^2
        sign(x)*abs(x) => x
        abs(x)*abs(x)  => x^2
        abs(x)^2       => x^2
        abs(x)^4       => x^4
        abs(x)^3       => abs(x)*x^2
    ",
    );
    assert_eq!(
        text(&mut cx, "sign(x)^2"),
        "sign(x)^2",
        "sign(x)^2 is 0 at 0, not 1"
    );
    assert_rows(
        text,
        "
        sign(x)^3     => sign(x)
        sign(x)^2*x   => x
        abs(-3*x)     => 3*abs(x)
        abs(x*y)      => abs(x)*abs(y)
        abs(x)*abs(y) => abs(x)*abs(y)
        sign(-2*x)    => -sign(x)
        abs(abs(x))   => abs(x)
        abs(y - x)    => abs(x - y)
        sign(0)       => 0
        sign(-1/2)    => -1
        sign(1/x)     => sign(x)         // not 1/sign(x): finite at x = 0
        sign(x^-3*y)  => sign(x)*sign(y)
    ",
    );
}

#[test]
fn function_symmetries_and_folding() {
    let mut cx = Ctx::new();
    assert_rows(
        text,
        "
        sin(-x)                          => -sin(x)
        cos(-x)                          => cos(x)
        sin(b - a)                       => -sin(a - b)
        sin(0) + cos(0) + exp(0) + ln(1) => 2
        sin(1)                           => sin(1)  // exact arguments stay exact
        exp(ln(x))                       => x
        min(y, x)                        => min(x, y)
        max(2, 3)                        => 3
        sat(5, 0, 1)                     => 1
        sat(x, 2, 1)                     => sat(x, 2, 1)  // kept: a NaN x gives NaN, not hi
        ite(1 < 2, x, y)                 => x
        ite(x < y, z, z)                 => z
    ",
    );
    let half = cx.float(0.5);
    let s = cx.sin(half);
    assert_eq!(cx.as_f64(s), Some(0.5f64.sin()));
}

#[test]
fn func_checks_arity_and_call_knows_names() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    assert!(matches!(
        cx.func(Func::Atan2, &[x]),
        Err(ExprError::Arity {
            expected: 2,
            got: 1,
            ..
        })
    ));
    assert_eq!(cx.func(Func::Sqrt, &[x]).unwrap(), cx.sqrt(x));
    assert!(matches!(
        cx.call("frobnicate", &[x]),
        Err(ExprError::UnknownFunction { .. })
    ));
    let p = cx.call("pow", &[x, x]).unwrap();
    assert!(matches!(cx.node(p), Node::Pow { .. }));
    let y = cx.sym("y");
    let one = cx.one();
    let zero = cx.zero();
    let i = cx.func(Func::Ite(Cmp::Lt), &[x, y, one, zero]).unwrap();
    assert_eq!(cx.to_text(i), "ite(x < y, 1, 0)");
}

#[test]
fn division_by_literal_zero_is_an_error() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    let z = cx.zero();
    assert_eq!(cx.div(x, z), Err(ExprError::DivisionByZero));
    let fz = cx.float(0.0);
    assert_eq!(cx.div(x, fz), Err(ExprError::DivisionByZero));
    let d = cx.sub(x, x);
    assert_eq!(cx.div(x, d), Err(ExprError::DivisionByZero));
    let two = cx.int(2);
    let h = cx.div(x, two).unwrap();
    assert_eq!(cx.to_text(h), "x/2");
}

#[test]
fn node_view_exposes_canonical_structure() {
    let mut cx = Ctx::new();
    let e = cx.parse("3*x^2*y/4").unwrap();
    match cx.node(e) {
        Node::Mul { coeff, factors } => {
            assert_eq!(*coeff, Num::Rat(Rational::new(3, 4).unwrap()));
            assert_eq!(factors.len(), 2);
            assert_eq!(factors[0].1, Rational::int(2));
        }
        other => panic!("expected a product, got {other:?}"),
    }
    let x = cx.sym("x");
    assert_eq!(cx.symbol_name(x), Some("x"));
    assert_eq!(cx.symbol_name(e), None);
    let fs = cx.free_symbols(e);
    let names: Vec<_> = fs.iter().map(|&s| cx.symbol_name(s).unwrap()).collect();
    assert_eq!(names, ["x", "y"]);
    assert!(cx.depends_on(e, x));
    let z = cx.sym("z");
    assert!(!cx.depends_on(e, z));
}

#[test]
fn rational_overflow_falls_back_to_float_without_panic() {
    let mut cx = Ctx::new();
    let big = cx.int(i64::MAX);
    let s = cx.add(&[big, big]);
    assert!(matches!(cx.node(s), Node::Num(Num::Float(_))));
    let p = cx.powi(big, 5);
    assert!(cx.as_f64(p).unwrap() > 1e90);
    let r = cx.rat(1, 0);
    assert_eq!(cx.as_f64(r), Some(f64::INFINITY));
}

#[test]
fn same_calls_give_identical_output() {
    let run = || {
        let mut cx = Ctx::new();
        let e = cx
            .parse("gamma*abs(x1)*x2^2/2 + sin(q - p)*cos(r) - sat(u, lo, hi)")
            .unwrap();
        let x2 = cx.sym("x2");
        let d = cx.diff(e, x2);
        (cx.to_text(e), cx.to_text(d), cx.to_latex(e), e, d)
    };
    assert_eq!(run(), run());
}

#[test]
fn nodes_made_on_a_copy_import_as_the_nodes_this_context_would_make() {
    let mut cx = Ctx::new();
    let shared_expr = cx.parse("sin(x)*y + 3").unwrap();
    let shared = cx.len();
    let mut copy = cx.clone();
    // On the copy: new nodes built in one order ...
    let a = copy.parse("(sin(x)*y + 3)^2 + z*cos(y) - w/7").unwrap();
    let b = copy.parse("abs(z - 1) + sin(x)*y").unwrap();
    let a_exp = copy.expand(a);
    // ... and meanwhile on the original, other nodes (ids diverge).
    let other = cx.parse("q*r + exp(z)").unwrap();
    let before = cx.len();
    let got = cx.import_many(&copy, shared, &[a, shared_expr, b, a_exp, a]);
    assert_eq!(got[1], shared_expr, "a shared node keeps its id");
    assert_eq!(got[0], got[4], "a root imported twice is one node");
    for (&mine, &theirs) in got.iter().zip(&[a, shared_expr, b, a_exp, a]) {
        assert_eq!(cx.to_text(mine), copy.to_text(theirs));
    }
    // The imported nodes are the ones this context builds for the same text
    // (found, not made again).
    assert!(cx.len() > before);
    assert_eq!(
        cx.parse("(sin(x)*y + 3)^2 + z*cos(y) - w/7").unwrap(),
        got[0]
    );
    assert_eq!(cx.parse("abs(z - 1) + sin(x)*y").unwrap(), got[2]);
    let e = cx.expand(got[0]);
    assert_eq!(e, got[3], "expanding here gives the node expanded there");
    assert_ne!(cx.to_text(other), "");
}
