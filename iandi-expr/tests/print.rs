//! Printing: text and LaTeX of the paper's expressions, and the emitted Rust
//! (pretty-printed with prettyplease), as reviewed insta snapshots.

use iandi_expr::{emit, latex_name, Ctx, Id};
use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;

mod common;
use common::parse_all;
use common::wing_rock::psi_and_beta;

const EXPRS: &[&str] = &[
    "gamma*x^3/3",
    "-k*x - (theta_hat + gamma*x^3/3)*x^2",
    "-gamma*abs(x1)*x2^2",
    "gamma*abs(x2)*x2^2/3",
    "x3 + k1*x1 + k2*x2 + th0 + gamma*x2",
    "-(lambda + eps*(k2 + gamma)^2)*zeta",
    "sqrt(x^2 + y^2)",
    "1/sqrt(1 - x^2)",
    "x^(3/2) + y^(-1/3)",
    "exp(-t/tau)*sin(omega*t + phi)",
    "sat(E_hat/ys, eps, 1)",
    "ite(x < 0, -x, x^2)",
    "atan2(y, x) - min(a, b) + max(a, b)",
    "sign(s)*abs(s)^3",
    "0.5*x - 1e-7*y + 2.5",
    "(a + b)^x",
    "a_m*cos(z) - 1",
];

#[test]
fn text_and_latex_snapshots() {
    let mut cx = Ctx::new();
    let mut out = String::new();
    for src in EXPRS {
        let e = cx.parse(src).unwrap();
        let t = cx.to_text(e);
        assert_eq!(cx.parse(&t).unwrap(), e, "round trip of {t}");
        out.push_str(&format!(
            "{src}\n  text:  {t}\n  latex: {}\n",
            cx.to_latex(e)
        ));
    }
    insta::assert_snapshot!(out);
}

#[test]
fn latex_names() {
    assert_eq!(latex_name("gamma"), "\\gamma");
    assert_eq!(latex_name("x1"), "x_{1}");
    assert_eq!(latex_name("k12"), "k_{12}");
    assert_eq!(latex_name("theta_hat"), "\\hat{\\theta}");
    assert_eq!(latex_name("theta[2]"), "\\theta_{2}");
    assert_eq!(latex_name("a_m"), "a_{m}");
    assert_eq!(latex_name("lambda1"), "\\lambda_{1}");
    assert_eq!(latex_name("eps"), "\\varepsilon");
    assert_eq!(latex_name("E"), "E");
    assert_eq!(latex_name("Vdc"), "\\mathrm{Vdc}");
}

#[test]
fn example1_latex() {
    let mut cx = Ctx::new();
    let e = cx.parse("gamma*x^3/3").unwrap();
    assert_eq!(cx.to_latex(e), "\\frac{\\gamma x^{3}}{3}");
    let e = cx.parse("-gamma*abs(x1)*x2^2").unwrap();
    assert_eq!(cx.to_latex(e), "-\\gamma \\left|x_{1}\\right| x_{2}^{2}");
}

#[test]
fn latex_products_put_a_cdot_between_two_numbers_only() {
    let mut cx = Ctx::new();
    let e = cx.parse("3*2^x*y").unwrap();
    let t = cx.to_latex(e);
    assert!(t.contains("3 \\cdot 2^{x}"), "{t}");
    assert!(!t.contains("\\cdot y") && t.ends_with(" y"), "{t}");
    // `2^{x}` ends in a brace, so a space (not `\\cdot`) before `7`.
    let e = cx.parse("3*2^x/(5*7^y)").unwrap();
    assert_eq!(cx.to_latex(e), "\\frac{3 \\cdot 2^{x} 7^{-y}}{5}");
}

fn sym_tokens(name: &str) -> TokenStream {
    let i = Ident::new(name, Span::call_site());
    quote!(#i)
}

fn pretty(fn_name: &str, params: &[&str], body: TokenStream, n: usize) -> String {
    let name = Ident::new(fn_name, Span::call_site());
    let ps: Vec<TokenStream> = params
        .iter()
        .map(|p| {
            let i = Ident::new(p, Span::call_site());
            quote!(#i: f64)
        })
        .collect();
    let n = proc_macro2::Literal::usize_unsuffixed(n);
    let file: syn::File = syn::parse2(quote! {
        fn #name(#(#ps),*) -> [f64; #n] #body
    })
    .expect("emitted code parses as Rust");
    prettyplease::unparse(&file)
}

#[test]
fn emitted_rust_snapshots() {
    let mut cx = Ctx::new();
    // wing-rock regressor, beta and one row of -dbeta/dx2 * psi^T
    let (_, beta) = psi_and_beta(&mut cx);
    let code = emit::emit_block(&cx, &beta, &sym_tokens);
    let a = pretty("beta", &["gamma", "x1", "x2"], code.block(), beta.len());

    let outs: Vec<Id> = parse_all(
        &mut cx,
        &[
            "sign(x - y)*(a + b)^2 + sat(u, lo, hi)",
            "sin(a + b)^2 + cos(a + b)*x^(-2) - 1/3*x",
            "ite(x < y, sqrt(x + y), (x + y)^(1/3))",
            "atan2(y, x)*exp(-(x + y)) + min(x, y) - max(x, 0.5)",
        ],
    );
    let code = emit::emit_block(&cx, &outs, &sym_tokens);
    let b = pretty(
        "misc",
        &["a", "b", "x", "y", "u", "lo", "hi"],
        code.block(),
        outs.len(),
    );
    insta::assert_snapshot!(format!("{a}\n{b}"));
}
