//! The C99 / no_std-Rust printer of the code IR (`emit::c`): the forms it
//! prints for each construct, in both precisions.

use iandi_expr::emit::c::{helpers, print_program, Dialect, Lang, Precision, PrintError};
use iandi_expr::emit::{optimize, program};
use iandi_expr::semantics::Rule;
use iandi_expr::{Cmp, Ctx};

const C64: Dialect = Dialect {
    lang: Lang::C,
    precision: Precision::F64,
};
const C32: Dialect = Dialect {
    lang: Lang::C,
    precision: Precision::F32,
};
const R64: Dialect = Dialect {
    lang: Lang::RustLibm,
    precision: Precision::F64,
};

fn text(cx: &Ctx, e: iandi_expr::Id, d: Dialect) -> String {
    let p = optimize(&program(cx, &[e]));
    let t = print_program(&p, d, &|s: &str| Some(format!("p->{s}"))).expect("prints");
    let mut all = t.bindings.join(" ");
    if !all.is_empty() {
        all.push(' ');
    }
    all + &t.outputs[0]
}

#[test]
fn functions_literals_and_powers_have_their_c_forms() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    let y = cx.sym("y");
    let s = cx.sin(x);
    assert_eq!(text(&cx, s, C64), "sin(p->x)");
    assert_eq!(text(&cx, s, C32), "sinf(p->x)");
    assert_eq!(text(&cx, s, R64), "libm::sin(p->x)");
    let a = cx.atan2(y, x);
    assert_eq!(text(&cx, a, C64), "atan2(p->y, p->x)");
    let lo = cx.float(0.1);
    let hi = cx.int(1);
    let sat = cx.sat(x, lo, hi);
    // `sat` is the helper of the one rule (NaN kept), not fmin/fmax
    assert_eq!(text(&cx, sat, C64), "iandi_sat(p->x, 0.1, 1.0)");
    assert_eq!(text(&cx, sat, C32), "iandi_sat(p->x, 0.1f, 1.0f)");
    let third = cx.rat(1, 3);
    let e = cx.mul(&[third, x]);
    assert!(
        text(&cx, e, C64).contains("(1.0 / 3.0)"),
        "{}",
        text(&cx, e, C64)
    );
    let x3 = cx.powi(x, 3);
    // one helper per exponent: the multiplication chain of the one `powi` rule
    assert_eq!(text(&cx, x3, C64), "iandi_powi_3(p->x)");
    let ab = cx.abs(x);
    assert_eq!(text(&cx, ab, C64), "fabs(p->x)");
    let ln = cx.ln(x);
    assert_eq!(text(&cx, ln, C64), "log(p->x)");
}

#[test]
fn sign_and_ite_are_helpers_and_conditionals() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    let y = cx.sym("y");
    let sg = cx.sign(x);
    assert!(text(&cx, sg, C64).contains("iandi_sign(p->x)"));
    let zero = cx.int(0);
    let one = cx.int(1);
    let ite = cx.ite(Cmp::Lt, x, zero, y, one);
    assert_eq!(text(&cx, ite, C64), "p->x < 0.0 ? p->y : 1.0");
    assert_eq!(
        text(&cx, ite, R64),
        "if p->x < 0.0_f64 { p->y } else { 1.0_f64 }"
    );
    // Only the helpers asked for are written, in both languages and precisions.
    let h = helpers(C64, &[Rule::Powi(-3), Rule::Sat]);
    assert!(
        h.contains("static inline double iandi_powi_m3(double x)"),
        "{h}"
    );
    assert!(h.contains("static inline double iandi_sat(double v, double lo, double hi)"));
    assert!(!h.contains("iandi_sign"), "{h}");
    assert!(helpers(C32, &[Rule::Sign]).contains("static inline float iandi_sign(float v)"));
    assert!(helpers(R64, &[Rule::Powi(2)]).contains("fn iandi_powi_2(x: f64) -> f64"));
    assert_eq!(helpers(C64, &[]), "");
}

#[test]
fn negation_is_parenthesised_and_shared_terms_are_bound() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    let y = cx.sym("y");
    let s = cx.add(&[x, y]);
    let sn = cx.sin(s);
    let cs = cx.cos(s);
    let e = cx.mul(&[sn, cs]);
    let p = optimize(&program(&cx, &[e]));
    let t = print_program(&p, C64, &|s: &str| Some(s.to_string())).unwrap();
    assert_eq!(t.bindings.len(), 1, "x + y is bound once: {t:?}");
    assert!(t.bindings[0].starts_with("const double t0 = "), "{t:?}");
    let n = cx.neg(s);
    let m = cx.mul(&[n, x]);
    let out = text(&cx, m, C64);
    assert!(!out.contains("--"), "{out}");
}

#[test]
fn an_unbound_symbol_is_an_error_naming_it() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    let k = cx.sym("k");
    let e = cx.mul(&[x, k]);
    let p = optimize(&program(&cx, &[e]));
    let err = print_program(&p, C64, &|s: &str| (s == "x").then(|| "x".to_string())).unwrap_err();
    assert_eq!(err, PrintError::Unbound("k".into()));
    assert!(err.to_string().contains("`k`"));
}
