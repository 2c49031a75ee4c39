//! Emission: the code IR, CSE bindings, literal and call forms.

use iandi_expr::emit::{self, CostFunction, IrExpr};
use iandi_expr::Ctx;
use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;

fn sym(name: &str) -> TokenStream {
    let i = Ident::new(name, Span::call_site());
    quote!(#i)
}

fn emit_text(src: &[&str]) -> (String, usize) {
    let mut cx = Ctx::new();
    let outs: Vec<_> = src.iter().map(|s| cx.parse(s).unwrap()).collect();
    let code = emit::emit_block(&cx, &outs, &sym);
    (code.block().to_string(), code.num_bindings())
}

#[test]
fn shared_subexpressions_become_bindings() {
    let mut cx = Ctx::new();
    let a = cx.parse("sin(x + y)*z + sin(x + y)^2").unwrap();
    let b = cx.parse("cos(x + y)").unwrap();
    let code = emit::emit_block(&cx, &[a, b], &sym);
    let binds: Vec<String> = code.bindings.iter().map(|t| t.to_string()).collect();
    assert_eq!(
        binds,
        [
            "let __t0 : f64 = x + y ;",
            "let __t1 : f64 = __t0 . sin () ;"
        ]
    );
    // sin(x+y)·z + sin(x+y)² with the common factor taken out
    assert_eq!(code.outputs[0].to_string(), "__t1 * (z + __t1)");
    assert_eq!(code.outputs[1].to_string(), "__t0 . cos ()");
    let p = emit::program(&cx, &[a, b]);
    assert_eq!(p.assigns.len(), 2);
    assert_eq!(
        p.outputs[1],
        IrExpr::Call(iandi_expr::Func::Cos, vec![IrExpr::Tmp(0)])
    );
}

#[test]
fn literals_are_explicit_f64() {
    let (t, _) = emit_text(&["3*x + 1/3 - 0.25*y + 2"]);
    assert_eq!(
        t,
        "{ [((7.0_f64 / 3.0_f64) + (3.0_f64 * x)) - (0.25_f64 * y)] }"
    );
    let (t, _) = emit_text(&["-x", "-2", "1e-9"]);
    assert_eq!(t, "{ [- x , - 2.0_f64 , 1e-9_f64] }");
}

#[test]
fn powers_use_powi_sqrt_powf() {
    let (t, _) = emit_text(&["x^3", "x^(-2)*y", "sqrt(x)", "x^(1/3)", "x^y", "1/sqrt(x)"]);
    assert_eq!(
        t,
        "{ [x . powi (3) , y / x . powi (2) , x . sqrt () , x . powf ((1.0_f64 / 3.0_f64)) , x . powf (y) , 1.0_f64 / x . sqrt ()] }"
    );
}

#[test]
fn sign_sat_min_max_ite_never_panic_forms() {
    let (t, n) = emit_text(&["sign(x - y)", "sat(u, lo, hi)", "ite(x <= y, a, b)"]);
    assert!(!t.contains("clamp"), "{t}");
    assert!(!t.contains("signum"), "{t}");
    // Without a runtime path the rules of `iandi_expr::semantics` are written
    // out as blocks: `sat` keeps a NaN (a NaN law must not read as the lower
    // bound), `sign` keeps a NaN and gives +0 for ±0.
    assert!(
        t.contains("let __v : f64 = u ; let __lo : f64 = lo ; let __hi : f64 = hi ;"),
        "{t}"
    );
    assert!(t.contains("let __m16 : bool = __v . is_nan () ; let __v17 : f64 = if __m16 { __v } else { __v15 }"), "{t}");
    assert!(
        t.contains(
            "let __v : f64 = __t0 ; let __m0 : bool = __v > 0.0_f64 ; let __m1 : bool = __v < 0.0_f64 ; let __v2 : f64 = if __m1 { - 1.0_f64 } else { 0.0_f64 }"
        ),
        "{t}"
    );
    assert!(
        t.contains(
            "let __m4 : bool = __v . is_nan () ; let __v5 : f64 = if __m4 { __v } else { __v3 }"
        ),
        "{t}"
    );
    assert!(t.contains("if x <= y { a } else { b }"), "{t}");
    assert_eq!(n, 1, "the sign argument is bound once");
}

#[test]
fn functions_are_f64_methods() {
    let (t, _) = emit_text(&["exp(x) + ln(x) + tan(x) + atan(x) + asin(x) + acos(x) + tanh(x) + abs(x) + atan2(y, x) + min(x, y)"]);
    for m in [
        "exp ()",
        "ln ()",
        "tan ()",
        "atan ()",
        "asin ()",
        "acos ()",
        "tanh ()",
        "abs ()",
        "y . atan2 (x)",
        // `min` is the rule (NaN ignored, −0 below +0), not `f64::min`
        "let __a : f64 = x ; let __b : f64 = y ; let __m0 : bool = __b < __a ;",
    ] {
        assert!(t.contains(m), "{m} missing in {t}");
    }
    assert!(!t.contains(". min ("), "{t}");
}

#[test]
fn emission_is_deterministic() {
    let run = || {
        let mut cx = Ctx::new();
        let e = cx
            .parse("sin(a*x + b)^2*cos(a*x + b) + (a*x + b)^3 + exp(a*x)")
            .unwrap();
        let x = cx.sym("x");
        let d = cx.diff(e, x);
        emit::emit_block(&cx, &[e, d], &sym).block().to_string()
    };
    assert_eq!(run(), run());
}

#[test]
fn scalar_block_and_emit_expr() {
    let mut cx = Ctx::new();
    let e = cx.parse("(x + 1)^2 + sin(x + 1)").unwrap();
    let t = emit::emit_expr(&cx, e, &sym).to_string();
    assert_eq!(
        t,
        "{ let __t0 : f64 = x + 1.0_f64 ; __t0 . sin () + __t0 . powi (2) }"
    );
}

#[test]
fn common_factors_are_taken_out_of_sums() {
    // the wing-rock |psi|^2 gamma: gamma + gamma x^2 + gamma x^2 y^2 + gamma y^2 + gamma y^4
    let (t, _) = emit_text(&["g + g*x^2 + g*x^2*y^2 + g*y^2 + g*y^4 + k"]);
    assert_eq!(t.matches("g").count(), 1, "{t}");
    assert!(
        !t.contains("powi (4)") || t.matches('*').count() <= 3,
        "{t}"
    );
}

#[test]
fn a_monomial_cancels_into_the_sum_it_multiplies() {
    // u solved as -rest/(1/tau): -(a + b - x/tau)*tau -> x - tau*(a + b)
    let (t, _) = emit_text(&["-(a + b - x/tau)*tau"]);
    assert!(!t.contains('/'), "{t}");
    assert_eq!(t, "{ [x - (tau * (a + b))] }");
}

#[test]
fn sums_reuse_a_shared_partial_sum() {
    let mut cx = Ctx::new();
    let s = cx.parse("a*x + b*y + c").unwrap();
    let z = cx.parse("a*x + b*y + c + k*x + m*y").unwrap();
    let w = cx.parse("q*(a*x + b*y + c)").unwrap();
    let code = emit::emit_block(&cx, &[z, w, s], &sym);
    let binds: Vec<String> = code.bindings.iter().map(|t| t.to_string()).collect();
    assert_eq!(binds.len(), 1, "{binds:?}");
    for t in ["(a * x)", "(b * y)", "c"] {
        assert!(binds[0].contains(t), "{binds:?}");
    }
    assert!(
        code.outputs[0].to_string().contains("__t0"),
        "{}",
        code.outputs[0]
    );
    assert_eq!(code.outputs[2].to_string(), "__t0");
}

#[test]
fn defined_symbols_are_computed_once_before_use() {
    let mut cx = Ctx::new();
    let u = cx.parse("x + sin(y)").unwrap();
    let p = cx.parse("(u - x)/t").unwrap();
    let q = cx.parse("u*u + y").unwrap();
    let code = emit::emit_block_with(&cx, &[("u", u)], &[p, q], &sym);
    let text = code.block().to_string();
    assert!(!text.contains(" u "), "{text}");
    assert_eq!(text.matches("sin").count(), 1, "{text}");
    let binds: Vec<String> = code.bindings.iter().map(|t| t.to_string()).collect();
    assert_eq!(
        binds.last().map(String::as_str),
        Some("let __t0 : f64 = x + y . sin () ;")
    );
}

#[test]
fn sums_are_combined_pairwise_not_in_one_chain() {
    let (t, _) = emit_text(&["a + b + c + d"]);
    assert_eq!(t, "{ [(a + b) + (c + d)] }");
}

#[test]
fn a_quotient_used_twice_divides_once() {
    // the boost update law: (t*l1)/C and (t*l2)/C + e/L
    let (t, n) = emit_text(&["t*l1/C", "t*l2/C + e/L"]);
    assert_eq!(n, 1, "{t}");
    assert_eq!(t.matches("/ C").count(), 1, "{t}");
    assert!(t.contains("let __t0 : f64 = t / C ;"), "{t}");
}

#[test]
fn cost_counts_operations_with_weights_and_bindings_once() {
    let cost = |src: &[&str]| {
        let mut cx = Ctx::new();
        let outs: Vec<_> = src.iter().map(|s| cx.parse(s).unwrap()).collect();
        emit::cost(&emit::optimize(&emit::program(&cx, &outs)))
    };
    assert_eq!(cost(&["x"]), 0);
    assert_eq!(cost(&["a + b"]), 1);
    assert_eq!(cost(&["a*b + c"]), 2);
    assert_eq!(cost(&["-a"]), 1);
    // a division weighs 8, a transcendental call 40
    assert_eq!(cost(&["a/b"]), 8);
    assert_eq!(cost(&["sin(x)"]), 40);
    // square and multiply: x^2 one product, x^3 two, x^4 two
    assert_eq!(cost(&["x^2"]), 1);
    assert_eq!(cost(&["x^3"]), 2);
    assert_eq!(cost(&["x^4"]), 2);
    // a shared subexpression is bound and paid for once
    assert_eq!(cost(&["sin(x + y)", "cos(x + y)"]), 1 + 40 + 40);
    // what the closed-loop emitter compares: the update law of Example 1 with u
    // as written costs more than with the control substituted (γkx³)
    let mut cx = Ctx::new();
    let u = cx.parse("-k*x - th*x^2").unwrap();
    let w = cx.parse("-g*(th*x^2 + u)*x^2").unwrap();
    let w_closed = cx.parse("g*k*x^3").unwrap();
    let as_written = emit::optimize(&emit::program_with(&cx, &[("u", u)], &[w]));
    let substituted = emit::optimize(&emit::program(&cx, &[w_closed]));
    assert!(emit::cost(&substituted) < emit::cost(&as_written));
}

#[test]
fn cost_of_expressions_is_the_cost_of_their_emitted_code() {
    let mut cx = Ctx::new();
    let e = cx.parse("sin(x + y)*cos(x + y)").unwrap();
    let p = emit::optimize(&emit::program(&cx, &[e]));
    assert_eq!(emit::cost_of_expr(&cx, e), emit::cost(&p));
    assert_eq!(emit::cost_of_expr(&cx, e), 1 + 40 + 40 + 1);
    // several roots share their bindings
    let a = cx.parse("sin(x + y)").unwrap();
    assert_eq!(emit::cost_of(&cx, &[e, a]), emit::cost_of_expr(&cx, e));
    // a custom cost function over the same IR: count the nodes
    struct Nodes;
    impl CostFunction for Nodes {
        type Cost = usize;
        fn cost(&mut self, _: &IrExpr, children: &[usize]) -> usize {
            1 + children.iter().sum::<usize>()
        }
        fn zero(&mut self) -> usize {
            0
        }
        fn both(&mut self, a: usize, b: usize) -> usize {
            a + b
        }
    }
    let s = cx.parse("a*b + c").unwrap();
    assert_eq!(emit::cost_of_with(&mut Nodes, &cx, &[s]), 5);
}

#[test]
fn form_cost_prefers_cheaper_code_then_shorter_text() {
    let mut cx = Ctx::new();
    // the expanded form is cheaper to evaluate
    let factored = cx.parse("(x + 1)^2 - x^2").unwrap();
    let expanded = cx.expand(factored);
    assert_eq!(cx.to_text(expanded), "2*x + 1");
    assert!(emit::form_cost(&cx, expanded) < emit::form_cost(&cx, factored));
    // equally cheap code (the optimiser factors the expanded form back):
    // the shorter text wins
    let f = cx.parse("g*(a + b + c)").unwrap();
    let x = cx.expand(f);
    assert_eq!(emit::cost_of_expr(&cx, f), emit::cost_of_expr(&cx, x));
    assert!(emit::form_cost(&cx, f) < emit::form_cost(&cx, x));
}

#[test]
fn sat_of_nan_is_nan_in_eval_and_a_non_atomic_argument_is_evaluated_once() {
    let mut cx = Ctx::new();
    let e = cx.parse("sat(x / y, -1, 1)").unwrap();
    let at = |x: f64, y: f64| {
        cx.eval(e, &|n: &str| match n {
            "x" => Some(x),
            "y" => Some(y),
            _ => None,
        })
        .unwrap()
    };
    assert!(at(0.0, 0.0).is_nan());
    assert_eq!(at(5.0, 1.0), 1.0);
    assert_eq!(at(-5.0, 1.0), -1.0);
    assert_eq!(at(f64::INFINITY, 1.0), 1.0);
    let (t, _) = emit_text(&["sat(x / y, -1, 1)"]);
    assert!(t.contains("let __v : f64 = x / y ;"), "{t}");
    assert_eq!(t.matches("x / y").count(), 1, "{t}");
    assert!(t.contains("if __m16 { __v } else { __v15 }"), "{t}");
}

#[test]
fn two_term_sums_with_a_product_become_fused_multiply_adds() {
    let fma = quote!(rt::fma);
    let text = |src: &str| {
        let mut cx = Ctx::new();
        let e = cx.parse(src).unwrap();
        let p = emit::optimize(&emit::program(&cx, &[e]));
        emit::lower_program_fma(&p, &sym, &fma, &quote!(rt::semantics)).outputs[0].to_string()
    };
    assert_eq!(text("a*b + c"), "rt :: fma (a , b , c)");
    // a subtracted product, a subtracted addend: negated operands (exact)
    assert_eq!(text("c - a*b"), "rt :: fma (- a , b , c)");
    assert_eq!(text("a*b - c"), "rt :: fma (a , b , - c)");
    // a square of an atom is x * x
    assert_eq!(text("x^2 + c"), "rt :: fma (x , x , c)");
    // nested: the inner sum is the addend of the outer fma
    assert_eq!(
        text("a*b + (c*d + e)*f"),
        "rt :: fma (rt :: fma (c , d , e) , f , a * b)"
    );
    // no product, a quotient, three terms before balancing: nothing to fuse
    assert_eq!(text("a + b"), "a + b");
    assert_eq!(text("a/b + c"), "(a / b) + c");
    // without the path the same program lowers to plain arithmetic
    let mut cx = Ctx::new();
    let e = cx.parse("a*b + c").unwrap();
    let p = emit::optimize(&emit::program(&cx, &[e]));
    assert_eq!(
        emit::lower_program(&p, &sym).outputs[0].to_string(),
        "(a * b) + c"
    );
}

#[test]
fn a_control_read_once_cancels_through_the_plant() {
    // the closed loop's der(x3) = (u - x3)/tau with u = x3 - tau*(a + b*y): the x3 pair
    // cancels and the division by tau goes (u itself is not needed any more)
    let mut cx = Ctx::new();
    let u = cx.parse("x3 - tau*(a + b*y)").unwrap();
    let p = cx.parse("(u - x3)/tau").unwrap();
    let code = emit::emit_block_with(&cx, &[("u", u)], &[p], &sym);
    let text = code.block().to_string();
    assert_eq!(code.num_bindings(), 0, "{text}");
    assert!(
        !text.contains('/') && !text.contains("tau") && !text.contains("x3"),
        "{text}"
    );
    // u read twice: kept as a binding, nothing spliced
    let q = cx.parse("u*u").unwrap();
    let code = emit::emit_block_with(&cx, &[("u", u)], &[p, q], &sym);
    assert_eq!(code.num_bindings(), 1, "{}", code.block());
    assert!(
        code.block().to_string().contains("/ tau"),
        "{}",
        code.block()
    );
}
