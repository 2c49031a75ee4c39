//! The pipeline runs outside the compiler: the derivation of a block body given
//! as text (as the command line reads a user's file) is the derivation the macro
//! makes of the same block's tokens.

mod common;

use iandi_design::{derive_text, derive_tokens, derive_tokens_with};

/// The text between the braces of the first `design! { ... }` in a source file.
fn block_body(src: &str) -> &str {
    let start = src.find("design! {").expect("a design! block") + "design! {".len();
    let end = src.rfind('}').expect("closing brace");
    &src[start..end]
}

fn law_texts(d: &iandi_design::derive::Derived) -> Vec<(String, String)> {
    d.laws
        .iter()
        .map(|l| (l.name.clone(), d.cx.to_text(l.id)))
        .collect()
}

#[test]
fn text_and_tokens_derive_the_same_laws_for_every_paper_design() {
    for (name, path) in common::PAPER {
        let src = std::fs::read_to_string(common::workspace_root().join(path)).expect("file");
        let (_, from_text) =
            derive_text(block_body(&src)).unwrap_or_else(|e| panic!("{name}: {}", e[0]));
        let (_, from_tokens) = derive_tokens(common::design_tokens(path))
            .unwrap_or_else(|e| panic!("{name}: {}", e[0]));
        assert_eq!(law_texts(&from_text), law_texts(&from_tokens), "{name}");
        assert_eq!(from_text.invariance, from_tokens.invariance, "{name}");
    }
}

#[test]
fn example1_laws_from_text_are_the_papers() {
    let path = common::PAPER[0].1;
    let src = std::fs::read_to_string(common::workspace_root().join(path)).expect("file");
    let (design, derived) = derive_text(block_body(&src))
        .map_err(|e| e[0].to_string())
        .unwrap();
    assert_eq!(
        design.name.as_ref().map(|(n, _)| n.as_str()),
        Some("Example1")
    );
    let laws = law_texts(&derived);
    let law = |n: &str| {
        laws.iter()
            .find(|(name, _)| name == n)
            .map(|(_, t)| t.as_str())
    };
    // eqs. (18) and (20) of the survey: w = γkx³ in closed loop, ż = −γx⁴z.
    assert_eq!(law("w_closed[0]"), Some("gamma*k*x^3"));
    assert_eq!(law("zdot[0]"), Some("-gamma*x^4*z"));
}

#[test]
fn text_errors_are_reported_not_panicked() {
    let errs = derive_text("pub struct D; state x; plant { der(x) = (x + ; }")
        .map(|_| ())
        .unwrap_err();
    assert!(!errs.is_empty());
    let errs = derive_text("pub struct D; state x; input u; plant { der(x) = y + u; }")
        .map(|_| ())
        .unwrap_err();
    assert!(
        errs.iter().any(|e| e.to_string().contains('y')),
        "{:?}",
        errs.iter().map(|e| e.to_string()).collect::<Vec<_>>()
    );
}

/// Every text a derivation hands on: the record, the symbol table, the
/// closed-loop candidates of the update law and the control law.
fn everything(d: &iandi_design::derive::Derived) -> Vec<String> {
    let mut out: Vec<String> = law_texts(d)
        .into_iter()
        .map(|(n, t)| format!("{n} = {t}"))
        .collect();
    out.extend(d.symbols.iter().map(|(n, w)| format!("symbol {n}: {w}")));
    for (k, f) in d.closed_update.iter().enumerate() {
        for (i, w) in f.w.iter().enumerate() {
            out.push(format!("closed_update[{k}].w[{i}] = {}", d.cx.to_text(*w)));
        }
        for (n, v) in &f.lets {
            out.push(format!("closed_update[{k}].let {n} = {}", d.cx.to_text(*v)));
        }
    }
    out.extend(
        d.control
            .iter()
            .map(|u| format!("u = {}", d.cx.to_text(*u))),
    );
    out
}

#[test]
fn the_record_is_the_same_on_one_thread_and_on_four() {
    let files = common::PAPER.iter().map(|(_, p)| *p).chain([
        "designs/src/flight/design/attitude.rs",
        "designs/src/flight/design/airspeed.rs",
        "designs/src/flight/design/guidance.rs",
    ]);
    let mut parallel_ran = false;
    for path in files {
        let src = std::fs::read_to_string(common::workspace_root().join(path)).expect("file");
        for body in iandi_design_blocks(&src) {
            let tokens: proc_macro2::TokenStream = body.parse().expect("tokens");
            let (_, one) = derive_tokens_with(tokens.clone(), 1)
                .unwrap_or_else(|e| panic!("{path}: {}", e[0]));
            let (_, four) =
                derive_tokens_with(tokens, 4).unwrap_or_else(|e| panic!("{path}: {}", e[0]));
            assert_eq!(everything(&one), everything(&four), "{path}");
            assert_eq!(one.invariance, four.invariance, "{path}");
            // The workers' nodes are copied back without their intermediate
            // ones: a different arena means the parallel path ran.
            parallel_ran |= one.cx.len() != four.cx.len();
        }
    }
    assert!(
        parallel_ran,
        "no design was large enough to use the workers"
    );
}

/// The bodies of every `design! { ... }` block of a source file (brace
/// matching on the text; the design files have no braces in strings).
fn iandi_design_blocks(src: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = src;
    while let Some(at) = rest.find("design! {") {
        let body = &rest[at + "design! {".len()..];
        let mut depth = 1;
        let mut end = 0;
        for (i, ch) in body.char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => depth -= 1,
                _ => {}
            }
            if depth == 0 {
                end = i;
                break;
            }
        }
        out.push(&body[..end]);
        rest = &body[end..];
    }
    out
}
