//! Derivatives: the table (checked numerically for every function), the
//! chain-rule walk (memoised, no swell), gradients and Jacobians, the paper's
//! Example 1.

use iandi_expr::{Ctx, Id};

fn env(x: f64, y: f64) -> impl Fn(&str) -> Option<f64> {
    move |n: &str| match n {
        "x" => Some(x),
        "y" => Some(y),
        _ => None,
    }
}

/// Central difference with h = 1e-6: truncation error ~ h^2 |f'''| / 6 ~ 1e-12,
/// rounding ~ eps |f| / h ~ 1e-10 for |f| ~ 1, so 1e-6 relative is a safe bar.
fn check(src: &str, at: (f64, f64)) {
    let mut cx = Ctx::new();
    let e = cx.parse(src).unwrap();
    let x = cx.sym("x");
    let d = cx.diff(e, x);
    let h = 1e-6;
    let fp = cx.eval(e, &env(at.0 + h, at.1)).unwrap();
    let fm = cx.eval(e, &env(at.0 - h, at.1)).unwrap();
    let fd = (fp - fm) / (2.0 * h);
    let sym = cx.eval(d, &env(at.0, at.1)).unwrap();
    assert!(
        (sym - fd).abs() <= 1e-6 * (1.0 + sym.abs()),
        "d/dx {src} = {} : symbolic {sym}, numeric {fd}",
        cx.to_text(d)
    );
}

#[test]
fn every_table_entry_agrees_with_central_differences() {
    let at = (0.37, 1.3);
    for src in [
        "x^3*y - 2*x",
        "sqrt(x)",
        "x^(1/3)",
        "exp(2*x)",
        "ln(x)",
        "sin(x*y)",
        "cos(x^2)",
        "tan(x)",
        "atan(x*y)",
        "atan2(y, x)",
        "atan2(x, y)",
        "asin(x)",
        "acos(x)",
        "tanh(3*x)",
        "abs(x - 1)",
        "sign(x)*y",
        "min(x, y)",
        "min(x, 0.1)",
        "max(x, y^2)",
        "sat(x, -1, 1)",
        "sat(y, x, 1)",
        "sat(2, -1, x)",
        "ite(x < y, x^2, -x)",
        "ite(x > y, x^2, -x)",
        "x^y",
        "y^x",
        "x^x",
        "1/(1 + x^2)",
    ] {
        check(src, at);
    }
}

#[test]
fn example1_beta_derivative() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    let beta = cx.parse("gamma*x^3/3").unwrap();
    let d = cx.diff(beta, x);
    assert_eq!(cx.to_text(d), "gamma*x^2");
    assert_eq!(d, cx.parse("gamma*x^2").unwrap());
}

#[test]
fn abs_sign_and_piecewise_rules() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    let cases = [
        ("abs(x)", "sign(x)"),
        ("sign(x)", "0"),
        ("abs(x)*x", "2*abs(x)"),
        ("abs(x)*x^2/3", "abs(x)*x"),
        ("min(x, y)", "ite(x <= y, 1, 0)"),
        ("max(x, y)", "ite(x >= y, 1, 0)"),
        (
            "sat(x, lo, hi)",
            "ite(max(lo, x) <= hi, ite(x >= lo, 1, 0), 0)",
        ),
        (
            "ite(y < 0, x^2, 3*x)",
            "2*x*ite(y < 0, 1, 0) + 3*ite(y < 0, 0, 1)",
        ),
        ("tan(x)", "1/cos(x)^2"),
        ("atan2(y, x)", "-y/(x^2 + y^2)"),
    ];
    for (src, want) in cases {
        let e = cx.parse(src).unwrap();
        let d = cx.diff(e, x);
        assert_eq!(cx.to_text(d), want, "d/dx {src}");
    }
}

#[test]
fn memoised_walk_has_no_exponential_swell() {
    // f_{k+1} = sin(f_k) * f_k: as a tree the derivative doubles each level;
    // on the DAG it grows linearly.
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    let mut f = x;
    for _ in 0..40 {
        let s = cx.sin(f);
        f = cx.mul(&[s, f]);
    }
    let before = cx.len();
    let t0 = std::time::Instant::now();
    let d = cx.diff(f, x);
    let dt = t0.elapsed();
    let created = cx.len() - before;
    assert!(created < 40 * 40, "created {created} nodes");
    assert!(cx.dag_size(&[d]) < 2000);
    assert!(
        cx.tree_size(&[d]) > 1u64 << 30,
        "the tree form would be huge"
    );
    assert!(dt.as_millis() < 500, "took {dt:?}");
    let v = cx.eval(d, &|_| Some(0.3)).unwrap();
    assert!(v.is_finite());
}

#[test]
fn gradient_and_jacobian() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    let y = cx.sym("y");
    let f = cx.parse("x^2*y + sin(y)").unwrap();
    let g = cx.gradient(f, &[x, y]);
    let gt: Vec<String> = g.iter().map(|&e| cx.to_text(e)).collect();
    assert_eq!(gt, ["2*x*y", "x^2 + cos(y)"]);
    let f2 = cx.parse("x*y").unwrap();
    let j: Vec<Vec<Id>> = cx.jacobian(&[f, f2], &[x, y]);
    assert_eq!(j.len(), 2);
    assert_eq!(j[0], g);
    assert_eq!(j[1], vec![y, x]);
}

#[test]
fn derivative_with_respect_to_absent_symbol_is_zero() {
    let mut cx = Ctx::new();
    let z = cx.sym("z");
    let e = cx.parse("x^2 + sin(y)").unwrap();
    let d = cx.diff(e, z);
    assert!(cx.is_zero(d));
}
