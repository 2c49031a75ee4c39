//! Integration of the regressor class; errors for everything else.

use iandi_expr::{Ctx, ExprError};

mod common;
use common::assert_rows;
use common::wing_rock::psi_and_beta;

fn integ(cx: &mut Ctx, s: &str, v: &str) -> Result<String, ExprError> {
    let e = cx.parse(s)?;
    let v = cx.sym(v);
    let i = cx.integrate(e, v)?;
    Ok(cx.to_text(i))
}

/// `∫ s dx` from 0, as text.
fn in_x(cx: &mut Ctx, s: &str) -> String {
    integ(cx, s, "x").unwrap()
}

#[test]
fn wing_rock_beta() {
    let mut cx = Ctx::new();
    let (_, beta) = psi_and_beta(&mut cx);
    let beta: Vec<String> = beta.iter().map(|&b| cx.to_text(b)).collect();
    assert_eq!(
        beta,
        [
            "gamma*x2",
            "gamma*x1*x2",
            "gamma*x2^2/2",
            "gamma*abs(x1)*x2^2/2",
            "gamma*abs(x2)*x2^2/3"
        ]
    );
}

#[test]
fn example1_beta() {
    let mut cx = Ctx::new();
    assert_eq!(in_x(&mut cx, "gamma*x^2"), "gamma*x^3/3");
}

#[test]
fn polynomials_and_free_factors() {
    assert_rows(
        in_x,
        "
        3*x^2 + 2*x + 1 => x + x^2 + x^3
        a*(x + b)^2     => -a*(b^3/3 - (b + x)^3/3)  // a power of an affine form stays factored
        sqrt(x)         => 2*x^(3/2)/3
        1/sqrt(x)       => 2*sqrt(x)  // convergent at 0: n > -1
        sin(y)          => x*sin(y)
    ",
    );
}

#[test]
fn abs_and_sign_times_powers() {
    assert_rows(
        in_x,
        "
        abs(x)      => abs(x)*x/2
        abs(x)*x^2  => abs(x)*x^3/4
        sign(x)     => abs(x)
        sign(x)*x^3 => abs(x)*x^3/4  // sign(x)*x^3 is canonically |x|*x^2
        k*abs(y)*x  => k*x^2*abs(y)/2
    ",
    );
}

#[test]
fn trig_and_exp_of_affine_arguments_vanish_at_zero() {
    assert_rows(
        in_x,
        "
        cos(x)       => sin(x)
        sin(x)       => -cos(x) + 1
        exp(2*x)     => exp(2*x)/2 - 1/2
        cos(a*x + b) => (sin(a*x + b) - sin(b))/a
    ",
    );
}

#[test]
fn integrals_differentiate_back_and_vanish_at_zero() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    for src in [
        "abs(x)*x^3 + 2*x - 5",
        "sign(x)*x^2*k",
        "abs(x)*(x + 1)^2",
        "sin(3*x - 1)*q + exp(-x/2)",
        "cos(2*x + c)",
    ] {
        let e = cx.parse(src).unwrap();
        let i = cx.integrate(e, x).unwrap();
        let d = cx.diff(i, x);
        for &xv in &[-1.7, -0.3, 0.45, 2.2] {
            let env = |n: &str| match n {
                "x" => Some(xv),
                "k" => Some(1.3),
                "q" => Some(-0.7),
                "c" => Some(0.2),
                _ => None,
            };
            let a = cx.eval(e, &env).unwrap();
            let b = cx.eval(d, &env).unwrap();
            assert!((a - b).abs() < 1e-12 * (1.0 + a.abs()), "{src}: {a} vs {b}");
        }
        let at0 = cx
            .eval(i, &|n| match n {
                "x" => Some(0.0),
                _ => Some(0.9),
            })
            .unwrap();
        assert!(at0.abs() < 1e-15, "{src}: integral at 0 is {at0}");
    }
}

#[test]
fn out_of_class_terms_are_errors_naming_the_term() {
    let mut cx = Ctx::new();
    for (src, term) in [
        ("x + 1/x", "1/x"),
        ("tan(x)", "tan(x)"),
        ("x*sin(x)", "sin(x)*x"),
        ("abs(x + 1)", "abs(x + 1)"),
        ("sin(x^2)", "sin(x^2)"),
        ("abs(x)*sign(x)*y + exp(x)*x", "exp(x)*x"),
        ("x^(-3/2)", "1/x^(3/2)"),
    ] {
        match integ(&mut cx, src, "x") {
            Err(ExprError::NotIntegrable { term: t, var }) => {
                assert_eq!(t, term, "{src}");
                assert_eq!(var, "x");
            }
            other => panic!("{src}: expected NotIntegrable, got {other:?}"),
        }
    }
    let e = cx.parse("x").unwrap();
    let s = cx.parse("x + 1").unwrap();
    assert!(matches!(
        cx.integrate(e, s),
        Err(ExprError::NotASymbol { .. })
    ));
}

/// `∫_0^x (x + 1)^n dx` stays `((x + 1)^(n+1) − 1)/(n+1)`: exact where the
/// expanded monomials cancel (n = 40 at x = −2 was −2.0 for −2/41; n = 200
/// at x = −0.5 was −1.8e16), as small as its input (n = 1000 was 1.7 GB),
/// and a free factor, a scale and a shift of the form are kept.
#[test]
fn powers_of_affine_forms_keep_their_factored_antiderivative() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    for (n, at, exact) in [
        (40, -2.0, -2.0 / 41.0),
        (200, -0.5, (0.5f64.powi(201) - 1.0) / 201.0),
        (200, -2.0, -2.0 / 201.0),
        (1000, -1.5, ((-0.5f64).powi(1001) - 1.0) / 1001.0),
    ] {
        let e = cx.parse(&format!("(x + 1)^{n}")).unwrap();
        let i = cx.integrate(e, x).unwrap();
        let text = cx.to_text(i);
        assert!(text.len() < 40, "n = {n}: {text}");
        let v = cx
            .eval(i, &|s| (s == "x").then_some(at))
            .expect("evaluates");
        assert!(
            (v - exact).abs() <= 1e-14 * exact.abs(),
            "n = {n} at x = {at}: {v} against {exact}"
        );
    }
    assert_rows(
        in_x,
        "
        (x + 1)^3        => (x + 1)^4/4 - 1/4
        k*(2*x - 3)^5    => k*((2*x - 3)^6/6 - 243/2)/2
        (y + x)^(1/2)    => 2*(x + y)^(3/2)/3 - 2*y^(3/2)/3
        (x + 1)^-3       => -1/(2*(x + 1)^2) + 1/2
        (x + 1)^2*sin(y) => ((x + 1)^3/3 - 1/3)*sin(y)
    ",
    );
    // the product of two such powers in the design: one term each way
    let e = cx.parse("theta*(x+1)^100*(y+1)^100").unwrap();
    let i = cx.integrate(e, x).unwrap();
    assert!(cx.to_text(i).len() < 80, "{}", cx.to_text(i));
    // x^-1 of a shifted form, and a form that vanishes at 0 with n < -1,
    // are out of the class: no wrong answer
    for src in ["1/(x + 1)", "(2*x)^-2"] {
        assert!(integ(&mut cx, src, "x").is_err(), "{src}");
    }
}
