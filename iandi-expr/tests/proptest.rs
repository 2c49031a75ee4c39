//! Property tests on random expressions (bounded depth):
//! derivatives agree with central differences, simplify/expand keep the value,
//! text round-trips to the same node, and emitted Rust compiled with rustc
//! evaluates to the interpreter's value.
//!
//! Each run makes at least 10,000 derivative and 10,000 rewrite checks (the
//! tests count them and assert it): 6,000 and 4,000 random cases gave about
//! 17,900 and 15,900 checks, in 0.25 s and 0.12 s in the workspace's test
//! profile (opt-level 2) on the 2-core development machine. The whole file
//! takes about 0.7 s there.

use iandi_expr::{emit, Cmp, Ctx, Func, Id, Node};
use proptest::prelude::*;
use proptest::test_runner::{TestCaseError, TestRunner};
use quote::quote;

#[derive(Clone, Debug)]
enum E {
    Var(u8),
    Int(i64),
    Rat(i64, i64),
    Float(f64),
    Add(Box<E>, Box<E>),
    Sub(Box<E>, Box<E>),
    Mul(Box<E>, Box<E>),
    Div(Box<E>, Box<E>),
    Powi(Box<E>, i64),
    Pow(Box<E>, Box<E>),
    F1(Func, Box<E>),
    F2(Func, Box<E>, Box<E>),
    Sat(Box<E>, Box<E>, Box<E>),
    Ite(Cmp, Box<E>, Box<E>, Box<E>, Box<E>),
}

/// Cases of the derivative and rewrite properties: enough for at least 10,000
/// checks of each per run (a case makes up to 3 derivative / 4 rewrite checks;
/// the tests assert the count).
const DERIVATIVE_CASES: u32 = 6_000;
const REWRITE_CASES: u32 = 4_000;

const VARS: [&str; 3] = ["x", "y", "z"];
const F1: [Func; 12] = [
    Func::Sqrt,
    Func::Exp,
    Func::Ln,
    Func::Sin,
    Func::Cos,
    Func::Tan,
    Func::Atan,
    Func::Asin,
    Func::Acos,
    Func::Tanh,
    Func::Abs,
    Func::Sign,
];
const F2: [Func; 3] = [Func::Atan2, Func::Min, Func::Max];
const CMPS: [Cmp; 4] = [Cmp::Lt, Cmp::Le, Cmp::Gt, Cmp::Ge];

fn build(cx: &mut Ctx, e: &E) -> Option<Id> {
    Some(match e {
        E::Var(i) => cx.sym(VARS[*i as usize]),
        E::Int(n) => cx.int(*n),
        E::Rat(p, q) => cx.rat(*p, *q),
        E::Float(f) => cx.float(*f),
        E::Add(a, b) => {
            let (a, b) = (build(cx, a)?, build(cx, b)?);
            cx.add(&[a, b])
        }
        E::Sub(a, b) => {
            let (a, b) = (build(cx, a)?, build(cx, b)?);
            cx.sub(a, b)
        }
        E::Mul(a, b) => {
            let (a, b) = (build(cx, a)?, build(cx, b)?);
            cx.mul(&[a, b])
        }
        E::Div(a, b) => {
            let (a, b) = (build(cx, a)?, build(cx, b)?);
            cx.div(a, b).ok()?
        }
        E::Powi(a, n) => {
            let a = build(cx, a)?;
            if cx.is_zero(a) && *n < 0 {
                return None;
            }
            cx.powi(a, *n)
        }
        E::Pow(a, b) => {
            let (a, b) = (build(cx, a)?, build(cx, b)?);
            cx.pow(a, b)
        }
        E::F1(f, a) => {
            let a = build(cx, a)?;
            cx.func(*f, &[a]).ok()?
        }
        E::F2(f, a, b) => {
            let (a, b) = (build(cx, a)?, build(cx, b)?);
            cx.func(*f, &[a, b]).ok()?
        }
        E::Sat(a, b, c) => {
            let (a, b, c) = (build(cx, a)?, build(cx, b)?, build(cx, c)?);
            cx.sat(a, b, c)
        }
        E::Ite(c, a, b, t, f) => {
            let (a, b) = (build(cx, a)?, build(cx, b)?);
            let (t, f) = (build(cx, t)?, build(cx, f)?);
            cx.ite(*c, a, b, t, f)
        }
    })
}

fn arb_expr() -> impl Strategy<Value = E> {
    let leaf = prop_oneof![
        3 => (0u8..3).prop_map(E::Var),
        1 => (-3i64..=3).prop_map(E::Int),
        1 => ((-5i64..=5), (1i64..=4)).prop_map(|(p, q)| E::Rat(p, q)),
        1 => prop_oneof![Just(0.5), Just(-1.25), Just(2.5), Just(1e-3)].prop_map(E::Float),
    ];
    leaf.prop_recursive(4, 24, 4, |inner| {
        let b = || inner.clone().prop_map(Box::new);
        prop_oneof![
            3 => (b(), b()).prop_map(|(a, c)| E::Add(a, c)),
            2 => (b(), b()).prop_map(|(a, c)| E::Sub(a, c)),
            3 => (b(), b()).prop_map(|(a, c)| E::Mul(a, c)),
            1 => (b(), b()).prop_map(|(a, c)| E::Div(a, c)),
            2 => (b(), -2i64..=4).prop_map(|(a, n)| E::Powi(a, n)),
            1 => (b(), b()).prop_map(|(a, c)| E::Pow(a, c)),
            4 => ((0usize..F1.len()), b()).prop_map(|(i, a)| E::F1(F1[i], a)),
            1 => ((0usize..F2.len()), b(), b()).prop_map(|(i, a, c)| E::F2(F2[i], a, c)),
            1 => (b(), b(), b()).prop_map(|(a, c, d)| E::Sat(a, c, d)),
            1 => ((0usize..4), b(), b(), b(), b())
                .prop_map(|(i, a, c, d, e)| E::Ite(CMPS[i], a, c, d, e)),
        ]
    })
}

fn env(p: [f64; 3]) -> impl Fn(&str) -> Option<f64> {
    move |n: &str| VARS.iter().position(|v| *v == n).map(|i| p[i])
}

/// Whether `p` is at least a margin away from every kink (abs, sign, min, max,
/// sat, ite), domain edge (ln, sqrt, asin, acos, fractional and symbolic
/// powers) and pole (tan, negative powers, atan2 at the origin) of `e`.
fn smooth_at(cx: &Ctx, e: Id, p: [f64; 3]) -> bool {
    const M: f64 = 1e-2;
    let ev = |n: Id| cx.eval(n, &env(p)).unwrap_or(f64::NAN);
    let mut stack = vec![e];
    let mut seen = std::collections::HashSet::new();
    while let Some(n) = stack.pop() {
        if !seen.insert(n) {
            continue;
        }
        stack.extend(cx.children(n));
        let ok = match cx.node(n) {
            Node::Func { func, args } => {
                let a: Vec<f64> = args.iter().map(|&x| ev(x)).collect();
                match func {
                    Func::Abs | Func::Sign => a[0].abs() > M,
                    Func::Min | Func::Max => (a[0] - a[1]).abs() > M,
                    Func::Sat => {
                        (a[0] - a[1]).abs() > M
                            && (a[0] - a[2]).abs() > M
                            && (a[1] - a[2]).abs() > M
                    }
                    Func::Ite(_) => (a[0] - a[1]).abs() > M,
                    Func::Ln => a[0] > M,
                    Func::Asin | Func::Acos => a[0].abs() < 1.0 - M,
                    Func::Tan => a[0].cos().abs() > 0.1,
                    Func::Atan2 => a[0].hypot(a[1]) > M,
                    _ => true,
                }
            }
            Node::Mul { factors, .. } => factors.iter().all(|&(b, r)| {
                let v = ev(b);
                (r.is_integer() || v > M) && (!r.is_negative() || v.abs() > 0.1)
            }),
            Node::Pow { base, .. } => ev(*base) > M,
            _ => true,
        };
        if !ok {
            return false;
        }
    }
    true
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    [-2.0f64..2.0, -2.0f64..2.0, -2.0f64..2.0]
}

/// Runs `test` on `cases` random (expression, point) pairs; returns the number
/// of checks made (each test counts its comparisons in the `usize`).
fn run_counted(
    cases: u32,
    test: impl Fn(&E, [f64; 3], &mut usize) -> Result<(), TestCaseError>,
) -> usize {
    let config = ProptestConfig {
        cases,
        max_global_rejects: cases,
        ..ProptestConfig::default()
    };
    let checks = std::cell::Cell::new(0usize);
    let mut runner = TestRunner::new(config);
    let result = runner.run(&(arb_expr(), point()), |(e, p)| {
        let mut n = 0;
        let r = test(&e, p, &mut n);
        checks.set(checks.get() + n);
        r
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    checks.get()
}

/// Central differences with h = 1e-6: truncation error h^2 |f'''| / 6 and
/// rounding error ~ eps |f| / h ~ 2e-10 |f|. Away from kinks and poles (margin
/// 1e-2, values bounded by 1e4) both are far below 1e-5 (1 + |f'| + |f|).
#[test]
fn derivatives_match_central_differences() {
    let checks = run_counted(DERIVATIVE_CASES, |e, p, n| {
        let mut cx = Ctx::new();
        let Some(f) = build(&mut cx, e) else {
            return Ok(());
        };
        let f0 = cx.eval(f, &env(p)).unwrap();
        prop_assume!(f0.is_finite() && f0.abs() < 1e4);
        prop_assume!(smooth_at(&cx, f, p));
        for (i, v) in VARS.iter().enumerate() {
            let x = cx.sym(v);
            let d = cx.diff(f, x);
            let dv = cx.eval(d, &env(p)).unwrap();
            let h = 1e-6;
            let (mut pp, mut pm) = (p, p);
            pp[i] += h;
            pm[i] -= h;
            let fd = (cx.eval(f, &env(pp)).unwrap() - cx.eval(f, &env(pm)).unwrap()) / (2.0 * h);
            if !dv.is_finite() || dv.abs() > 1e4 {
                continue;
            }
            *n += 1;
            prop_assert!(
                (dv - fd).abs() <= 1e-5 * (1.0 + dv.abs() + f0.abs()),
                "d/d{} of {} = {} at {:?}: symbolic {}, numeric {}",
                v,
                cx.to_text(f),
                cx.to_text(d),
                p,
                dv,
                fd
            );
        }
        Ok(())
    });
    eprintln!("{checks} derivative checks");
    assert!(checks >= 10_000, "only {checks} derivative checks");
}

/// Rewrites are identities: simplify, expand, trig_simplify and
/// factor_terms keep the value (relative 1e-8; expansion reorders sums).
#[test]
fn rewrites_keep_the_value() {
    let checks = run_counted(REWRITE_CASES, |e, p, n| {
        let mut cx = Ctx::new();
        let Some(f) = build(&mut cx, e) else {
            return Ok(());
        };
        let v = cx.eval(f, &env(p)).unwrap();
        prop_assume!(v.is_finite() && v.abs() < 1e6);
        let s = cx.simplify(f);
        let x = cx.expand(f);
        let t = cx.trig_simplify(f);
        let ft = cx.factor_terms(f);
        for (name, g) in [
            ("simplify", s),
            ("expand", x),
            ("trig_simplify", t),
            ("factor_terms", ft),
        ] {
            let w = cx.eval(g, &env(p)).unwrap();
            *n += 1;
            prop_assert!(
                (w - v).abs() <= 1e-8 * (1.0 + v.abs()),
                "{} changed {} into {}: {} vs {} at {:?}",
                name,
                cx.to_text(f),
                cx.to_text(g),
                v,
                w,
                p
            );
        }
        Ok(())
    });
    eprintln!("{checks} rewrite checks");
    assert!(checks >= 10_000, "only {checks} rewrite checks");
}

/// A random expression, its derivative by `x` and its expansion (`None` when
/// the expression cannot be built).
fn three_forms(cx: &mut Ctx, e: &E) -> Option<[Id; 3]> {
    let f = build(cx, e)?;
    let x = cx.sym("x");
    let d = cx.diff(f, x);
    let ex = cx.expand(f);
    Some([f, d, ex])
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, .. ProptestConfig::default() })]

    #[test]
    fn text_round_trips_to_the_same_node(e in arb_expr()) {
        let mut cx = Ctx::new();
        let Some(forms) = three_forms(&mut cx, &e) else { return Ok(()) };
        for g in forms {
            let t = cx.to_text(g);
            // The length computed without writing the text (used to pick the
            // shorter of equal forms) is the text's.
            prop_assert_eq!(cx.text_len(g), t.len(), "text_len of {}", t);
            let back = cx.parse(&t);
            prop_assert_eq!(back.clone(), Ok(g), "text {} parsed to {:?}", t, back.map(|b| cx.to_text(b)));
            let _ = cx.to_latex(g);
        }
    }

    /// A product built again from its own coefficient and factors is the same
    /// node (the trigonometric rewrites rely on it: they return a subtree
    /// without `cos` as it is instead of rebuilding it), for every product in
    /// the expression, its derivative and its expansion.
    #[test]
    fn a_product_rebuilt_from_its_factors_is_itself(e in arb_expr()) {
        let mut cx = Ctx::new();
        let Some(forms) = three_forms(&mut cx, &e) else { return Ok(()) };
        let mut stack = forms.to_vec();
        let mut seen = std::collections::HashSet::new();
        while let Some(n) = stack.pop() {
            if !seen.insert(n) {
                continue;
            }
            stack.extend(cx.children(n));
            if let Node::Mul { coeff, factors } = cx.node(n).clone() {
                let mut parts = vec![cx.num(coeff)];
                for (b, k) in factors {
                    parts.push(cx.pow_rat(b, k));
                }
                let again = cx.mul(&parts);
                prop_assert_eq!(again, n, "{} rebuilt as {}", cx.to_text(n), cx.to_text(again));
            }
        }
    }

    /// A product of two factors is built by merging their sorted factor
    /// lists (`mul_pair`); any other product sorts all its factors. Both must
    /// give the same node, operands in either order.
    #[test]
    fn a_product_of_two_is_the_product_built_by_sorting(a in arb_expr(), b in arb_expr()) {
        let mut cx = Ctx::new();
        let (Some(a), Some(b)) = (build(&mut cx, &a), build(&mut cx, &b)) else { return Ok(()) };
        let one = cx.one();
        let merged = cx.mul(&[a, b]);
        let sorted = cx.mul(&[a, b, one]);
        let swapped = cx.mul(&[b, a]);
        prop_assert_eq!(merged, sorted, "{} vs {}", cx.to_text(merged), cx.to_text(sorted));
        prop_assert_eq!(merged, swapped, "{} vs {}", cx.to_text(merged), cx.to_text(swapped));
    }

    /// `expand` records its result as its own expansion (so an expanded form
    /// asked again is not walked again): that is only right if expanding
    /// twice gives what expanding once gives. Checked in a fresh context,
    /// where the second expansion is computed, not looked up.
    #[test]
    fn expanding_an_expanded_form_changes_nothing(e in arb_expr()) {
        let mut cx = Ctx::new();
        let Some(f) = build(&mut cx, &e) else { return Ok(()) };
        let once = cx.expand(f);
        let text = cx.to_text(once);
        let mut fresh = Ctx::new();
        let g = fresh.parse(&text).expect("printed text parses");
        let twice = fresh.expand(g);
        prop_assert_eq!(fresh.to_text(twice), text);
    }
}

/// A fixed-seed generator for the compile test (deterministic, no proptest).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn expr(&mut self, depth: u32) -> E {
        if depth == 0 || self.below(4) == 0 {
            return match self.below(6) {
                0 => E::Int(self.below(7) as i64 - 3),
                1 => E::Rat(self.below(9) as i64 - 4, 1 + self.below(3) as i64),
                2 => E::Float([0.5, -1.25, 2.5][self.below(3) as usize]),
                _ => E::Var(self.below(3) as u8),
            };
        }
        let k = self.below(10);
        let i1 = self.below(F1.len() as u64) as usize;
        let i2 = self.below(F2.len() as u64) as usize;
        let ic = self.below(4) as usize;
        let n = self.below(6) as i64 - 2;
        let mut b = || Box::new(self.expr(depth - 1));
        match k {
            0 => E::Add(b(), b()),
            1 => E::Sub(b(), b()),
            2 => E::Mul(b(), b()),
            3 => E::Div(b(), b()),
            4 => E::Powi(b(), n),
            5 | 6 => E::F1(F1[i1], b()),
            7 => E::F2(F2[i2], b(), b()),
            8 => E::Sat(b(), b(), b()),
            _ => E::Ite(CMPS[ic], b(), b(), b(), b()),
        }
    }
}

fn close(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a == b || (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn emitted_rust_compiles_and_matches_the_interpreter() {
    let mut cx = Ctx::new();
    let mut rng = Lcg(0x1a2b_3c4d);
    let mut exprs: Vec<Id> = Vec::new();
    while exprs.len() < 50 {
        let e = rng.expr(4);
        if let Some(id) = build(&mut cx, &e) {
            exprs.push(id);
        }
    }
    // the paper's expressions and a few derivatives (with their piecewise parts)
    for s in [
        "z*x^3/3",
        "z*abs(x)*y^2/2",
        "z*abs(y)*y^2/3",
        "sat(x/y, 0.1, 1)",
    ] {
        exprs.push(cx.parse(s).unwrap());
    }
    let x = cx.sym("x");
    for i in 0..10 {
        let d = cx.diff(exprs[i], x);
        exprs.push(d);
    }
    let points: Vec<[f64; 3]> = vec![
        [0.3, -0.7, 1.1],
        [-1.5, 0.25, 0.0],
        [2.0, 2.0, -0.5],
        [0.0, 0.0, 0.0],
        [-0.1, 1.7, -1.9],
    ];
    let sym = |n: &str| {
        let i = proc_macro2::Ident::new(n, proc_macro2::Span::call_site());
        quote!(#i)
    };
    let mut src = String::from("#![allow(warnings)]\n");
    for (i, &e) in exprs.iter().enumerate() {
        let body = emit::emit_expr(&cx, e, &sym);
        let name = proc_macro2::Ident::new(&format!("f{i}"), proc_macro2::Span::call_site());
        src.push_str(&quote!(fn #name(x: f64, y: f64, z: f64) -> f64 #body).to_string());
        src.push('\n');
    }
    src.push_str("fn main() {\n let pts: [[f64; 3]; 5] = [");
    for p in &points {
        src.push_str(&format!("[{:?}, {:?}, {:?}],", p[0], p[1], p[2]));
    }
    src.push_str("];\n for p in pts.iter() {\n");
    for i in 0..exprs.len() {
        src.push_str(&format!(
            "  println!(\"{{:016x}}\", f{i}(p[0], p[1], p[2]).to_bits());\n"
        ));
    }
    src.push_str(" }\n}\n");

    let dir = std::env::temp_dir().join(format!("iandi_expr_emit_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("gen.rs");
    std::fs::write(&file, &src).unwrap();
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let exe = dir.join("gen_bin");
    let out = std::process::Command::new(&rustc)
        .args(["-O", "--edition", "2021", "-o"])
        .arg(&exe)
        .arg(&file)
        .output()
        .expect("rustc runs");
    assert!(
        out.status.success(),
        "generated code does not compile:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = std::process::Command::new(&exe)
        .output()
        .expect("binary runs");
    assert!(run.status.success());
    let text = String::from_utf8(run.stdout).unwrap();
    let vals: Vec<f64> = text
        .lines()
        .map(|l| f64::from_bits(u64::from_str_radix(l, 16).unwrap()))
        .collect();
    assert_eq!(vals.len(), points.len() * exprs.len());
    let mut finite = 0;
    for (k, p) in points.iter().enumerate() {
        for (i, &e) in exprs.iter().enumerate() {
            let want = cx.eval(e, &env(*p)).unwrap();
            let got = vals[k * exprs.len() + i];
            if want.is_finite() {
                finite += 1;
            }
            assert!(
                close(want, got),
                "f{i} = {} at {p:?}: interpreter {want}, compiled {got}",
                cx.to_text(e)
            );
        }
    }
    assert!(
        finite > points.len() * exprs.len() / 2,
        "mostly finite samples"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Evaluates an emission IR program (bindings, then outputs) in f64, in the
/// order the emitted Rust evaluates it.
fn eval_program(p: &emit::Program, env: &dyn Fn(&str) -> Option<f64>) -> Vec<f64> {
    fn ev(e: &emit::IrExpr, t: &[f64], env: &dyn Fn(&str) -> Option<f64>) -> f64 {
        use emit::IrExpr as I;
        match e {
            I::Lit(n) => n.to_f64(),
            I::Sym(s) => env(s).unwrap_or(f64::NAN),
            I::Tmp(k) => t[*k],
            I::Neg(a) => -ev(a, t, env),
            I::Sum(parts) => {
                let mut acc: Option<f64> = None;
                for (neg, x) in parts {
                    let v = ev(x, t, env);
                    acc = Some(match (acc, neg) {
                        (None, false) => v,
                        (None, true) => -v,
                        (Some(a), false) => a + v,
                        (Some(a), true) => a - v,
                    });
                }
                acc.unwrap_or(0.0)
            }
            I::Prod(n, d) => {
                let num = n
                    .iter()
                    .map(|x| ev(x, t, env))
                    .reduce(|a, b| a * b)
                    .unwrap_or(1.0);
                match d.iter().map(|x| ev(x, t, env)).reduce(|a, b| a * b) {
                    Some(den) => num / den,
                    None => num,
                }
            }
            I::Powi(b, k) => ev(b, t, env).powi(*k),
            I::Sqrt(b) => ev(b, t, env).sqrt(),
            I::Powf(b, x) => ev(b, t, env).powf(ev(x, t, env)),
            I::Call(f, a) => {
                let a: Vec<f64> = a.iter().map(|x| ev(x, t, env)).collect();
                iandi_expr::eval::apply_f64(*f, &a)
            }
        }
    }
    let mut t = vec![0.0; p.assigns.len()];
    for (k, v) in &p.assigns {
        t[*k] = ev(v, &t, env);
    }
    p.outputs.iter().map(|o| ev(o, &t, env)).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    /// The emission rewrites (common factors, monomials cancelled into sums,
    /// negation into sums, pairwise ordering, partial-sum sharing) keep the
    /// interpreter's value, here on random expressions, their derivatives and
    /// sums built to share terms, fused through a defined symbol.
    #[test]
    fn optimized_emission_evaluates_to_the_interpreters_value(
        a in arb_expr(), b in arb_expr(), c in arb_expr(), p in point()
    ) {
        let mut cx = Ctx::new();
        let (Some(a), Some(b), Some(c)) = (build(&mut cx, &a), build(&mut cx, &b), build(&mut cx, &c)) else {
            return Ok(())
        };
        let (x, y, z) = (cx.sym("x"), cx.sym("y"), cx.sym("z"));
        let da = cx.diff(a, x);
        // sums sharing terms, a common factor, a monomial over a sum
        let s1 = cx.add(&[a, b, x]);
        let s2 = cx.add(&[a, b, x, c, y]);
        let ya = cx.mul(&[y, a]);
        let yb = cx.mul(&[y, b]);
        let s3 = cx.add(&[ya, yb, c]);
        let zinv = cx.powi(z, -1);
        let xz = cx.mul(&[x, zinv]);
        let inner = cx.sub(a, xz);
        let m = cx.mul(&[z, inner]);
        let u = cx.sym("u");
        let uses_u = cx.add(&[u, s1]);
        let outs = [a, da, s1, s2, s3, m, uses_u];
        let want: Vec<f64> = {
            let v = cx.eval(s2, &env(p)).unwrap();
            let f = |n: &str| if n == "u" { Some(v) } else { env(p)(n) };
            outs.iter().map(|&o| cx.eval(o, &f).unwrap()).collect()
        };
        let raw = emit::program_with(&cx, &[("u", s2)], &outs);
        let opt = emit::optimize(&raw);
        let got = eval_program(&opt, &env(p));
        let plain = eval_program(&raw, &env(p));
        for i in 0..outs.len() {
            let scale = 1.0 + want[i].abs();
            prop_assume!(want[i].is_finite() && want[i].abs() < 1e6);
            prop_assert!(
                (got[i] - want[i]).abs() <= 1e-9 * scale && (plain[i] - want[i]).abs() <= 1e-9 * scale,
                "output {} ({}) at {:?}: interpreter {}, optimised {}, unoptimised {}",
                i, cx.to_text(outs[i]), p, want[i], got[i], plain[i]
            );
        }
    }
}

/// Exponents near the ends of `i64`.
fn extreme_exponent() -> impl Strategy<Value = i64> {
    prop_oneof![
        (i64::MIN + 1)..=(i64::MIN + 1000),
        (i64::MAX - 1000)..=i64::MAX,
        -1000i64..=1000,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, .. ProptestConfig::default() })]

    /// `d/dx (y * x^e) = e * y * x^(e-1)` for every `i64` exponent: the power
    /// is never dropped when `e - 1` does not fit (it was: `x^-9223372036854775807`
    /// differentiated to the constant `-9223372036854775807*y`). Checked
    /// structurally and at x = ±1, where every power is finite.
    #[test]
    fn power_rule_holds_for_every_exponent(e in extreme_exponent()) {
        let mut cx = Ctx::new();
        let (x, y) = (cx.sym("x"), cx.sym("y"));
        let p = cx.powi(x, e);
        let f = cx.mul(&[y, p]);
        let d = cx.diff(f, x);
        prop_assert_eq!(cx.depends_on(d, x), e != 0 && e != 1, "{}", cx.to_text(d));
        // At x = -1 the sign needs the exponent's parity, which `powf` (the
        // evaluator's and the generated code's choice past i32) loses.
        let points: &[f64] = if e.abs() <= 1000 { &[1.0, -1.0] } else { &[1.0] };
        for &xv in points {
            let at = |n: &str| match n { "x" => Some(xv), "y" => Some(3.0), _ => None };
            let got = cx.eval(d, &at).unwrap();
            let sign = if (e - 1).rem_euclid(2) == 0 || xv > 0.0 { 1.0 } else { -1.0 };
            let want = 3.0 * e as f64 * sign;
            prop_assert!(
                (got - want).abs() <= 1e-12 * want.abs(),
                "d/dx of {} = {} at x = {}: {} (want {})", cx.to_text(f), cx.to_text(d), xv, got, want
            );
        }
    }
}

/// Every operation recurses over the DAG's depth; the design language keeps
/// that depth within 256 levels (its `MAX_INLINED_DEPTH`). At 300 levels of
/// nested functions, powers, products and sums, the operations fit in a 512 KiB
/// stack (a sixteenth of the compiler's main thread, where `design!` runs them).
#[test]
fn deep_dags_within_the_design_limits_fit_a_small_stack() {
    let t = std::thread::Builder::new()
        .stack_size(512 << 10)
        .spawn(|| {
            let mut cx = Ctx::new();
            let (x, y) = (cx.sym("x"), cx.sym("y"));
            let mut e = x;
            for i in 0..300 {
                e = match i % 5 {
                    0 => cx.sin(e),
                    1 => {
                        let p = cx.powi(e, 2);
                        cx.add(&[p, y])
                    }
                    2 => cx.mul(&[e, y]),
                    3 => {
                        let s = cx.add(&[e, x]);
                        cx.pow(s, y)
                    }
                    _ => cx.atan(e),
                };
            }
            let d = cx.diff(e, x);
            let s = cx.simplify(d);
            let _ = cx.expand(e);
            let _ = cx.trig_simplify(e);
            let _ = cx.factor_terms(d);
            let one = cx.float(0.5);
            let r = cx.subs(s, &[(y, one)]);
            let env = |n: &str| Some(if n == "x" { 0.3 } else { 0.5 });
            let _ = cx.eval(r, &env);
            let text = cx.to_text(e);
            let _ = cx.to_latex(d);
            assert_eq!(
                cx.parse(&text).ok(),
                None,
                "deeper than the text parser's limit"
            );
            cx.dag_size(&[d])
        })
        .expect("spawn");
    assert!(t.join().expect("no overflow, no panic") > 300);
}

/// Finite constants folded into one that is not are found (`non_finite`).
#[test]
fn non_finite_numbers_are_found() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    let big = cx.float(1e300);
    let p = cx.mul(&[big, x, big]);
    let s = cx.add(&[p, x]);
    assert_eq!(cx.non_finite(&[s]), Some(p), "{}", cx.to_text(s));
    let fine = cx.mul(&[big, x]);
    assert_eq!(cx.non_finite(&[fine]), None);
    let nan = cx.float(f64::NAN);
    let q = cx.add(&[x, nan]);
    assert_eq!(cx.non_finite(&[q]), Some(q));
}

/// A non-integer power of a negative number folds as `powf` evaluates it (NaN),
/// the same value `x^(1/3)` has at x = -8; integer powers stay exact.
#[test]
fn negative_bases_fold_as_powf() {
    let mut cx = Ctx::new();
    let x = cx.sym("x");
    let m8 = cx.int(-8);
    let third = iandi_expr::Rational::new(1, 3).unwrap();
    let folded = cx.pow_rat(m8, third);
    assert!(
        cx.as_f64(folded).is_some_and(f64::is_nan),
        "{}",
        cx.to_text(folded)
    );
    let sym = cx.pow_rat(x, third);
    let at = |n: &str| (n == "x").then_some(-8.0);
    assert!(cx.eval(sym, &at).unwrap().is_nan());
    let cube = cx.powi(m8, 3);
    assert_eq!(cx.as_rational(cube), iandi_expr::Rational::new(-512, 1));
    let eight = cx.int(8);
    let two = cx.pow_rat(eight, third);
    assert_eq!(cx.as_rational(two), iandi_expr::Rational::new(2, 1));
}
