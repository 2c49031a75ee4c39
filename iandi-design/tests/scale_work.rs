//! How the derivation's symbolic work grows with the regressor length of the
//! scale study's designs (BENCHMARKS.md §5), counted (`Ctx::work`: node
//! constructions requested), not timed: the same on every machine and load.
//!
//! The derived laws hold O(n²) nodes (ż = −γψψᵀz, A = −γψψᵀ), so quadratic
//! work is the floor. Expanding the whole `solving` residual
//! `der(ζ) + (λ + ε(∂ζ/∂x2)²)ζ`, with O(n³) monomials, to read off the
//! coefficient of the input made the work cubic; this test fails on that.

#[path = "../../bench/scale/designs/source.rs"]
mod source;

/// The `design!` block of length `n`.
fn block(n: usize) -> proc_macro2::TokenStream {
    let src = source::design_src(n);
    let file: syn::File = syn::parse_str(&src).expect("generated design parses");
    file.items
        .into_iter()
        .find_map(|i| match i {
            syn::Item::Macro(m) => Some(m.mac.tokens),
            _ => None,
        })
        .expect("design! block")
}

/// The expansion of length `n`.
fn expansion(n: usize) -> syn::File {
    syn::parse2(iandi_design::expand::expand(block(n))).expect("a file")
}

fn work(n: usize) -> u64 {
    let (_, derived) = iandi_design::derive_tokens(block(n)).expect("derives");
    derived.cx.work()
}

#[test]
fn derivation_work_grows_at_most_quadratically() {
    let (w10, w40) = (work(10), work(40));
    let ratio = w40 as f64 / w10 as f64;
    // n ×4: quadratic work ×16, cubic ×64; allow the log factors of sorting
    // and the fixed part (exponent 2.16: ×20; measured ×14.3, and ×30.8 with the
    // whole residual expanded).
    assert!(
        ratio <= 20.0,
        "work {w10} at n = 10, {w40} at n = 40: ×{ratio:.1} (exponent {:.2})",
        ratio.log2() / 2.0
    );
}

/// Tokens of the expansion of length `n` that are Rust code: every item, less
/// the doc comments and the `derivation()` record (its laws are text, and their
/// total length is O(n²) like the laws themselves).
fn code_tokens(n: usize) -> usize {
    let mut count = 0;
    for mut item in expansion(n).items {
        if let syn::Item::Impl(imp) = &mut item {
            imp.items
                .retain(|i| !matches!(i, syn::ImplItem::Fn(f) if f.sig.ident == "derivation"));
        }
        count += tokens_of(quote::ToTokens::into_token_stream(item));
    }
    count
}

/// Token trees, groups counted with their contents; `#[doc]` attributes left out.
fn tokens_of(ts: proc_macro2::TokenStream) -> usize {
    let mut n = 0;
    let mut it = ts.into_iter().peekable();
    while let Some(tt) = it.next() {
        if let proc_macro2::TokenTree::Punct(p) = &tt {
            if p.as_char() == '#' {
                if let Some(proc_macro2::TokenTree::Group(g)) = it.peek() {
                    if g.stream().to_string().starts_with("doc") {
                        it.next();
                        continue;
                    }
                }
            }
        }
        n += match tt {
            proc_macro2::TokenTree::Group(g) => 1 + tokens_of(g.stream()),
            _ => 1,
        };
    }
    n
}

/// The emitted methods compute Q entries of laws that share their sums: their
/// code must grow linearly in the regressor length. `off_manifold` emitted
/// ż_i = γ·ψ_i·Σ_j ψ_j z_j with the sum written out in each of the Q entries
/// until each entry's common factors were pulled out so that the entries read
/// one sum: 45,113 code tokens at n = 40 and 130,621 at n = 80 (×2.90, exponent
/// 1.53 and growing), against 25,875 and 49,593 (×1.92) since.
#[test]
fn emitted_code_grows_linearly() {
    let (c40, c80) = (code_tokens(40), code_tokens(80));
    let ratio = c80 as f64 / c40 as f64;
    // n ×2: linear ×2 (less, with the fixed part), quadratic ×4
    assert!(
        ratio <= 2.4,
        "{c40} code tokens at n = 40, {c80} at n = 80: ×{ratio:.2} (exponent {:.2})",
        ratio.log2()
    );
}

/// The struct's doc comment shows the laws up to 32 KiB of text, then one line
/// counting the rest (n = 80 wrote 1 MiB of rustdoc); the record keeps them all.
#[test]
fn doc_comment_is_bounded() {
    let n = 40;
    let file = expansion(n);
    let docs: Vec<String> = file
        .items
        .iter()
        .find_map(|i| match i {
            syn::Item::Struct(s) => Some(&s.attrs),
            _ => None,
        })
        .expect("the design's struct")
        .iter()
        .filter_map(|a| match &a.meta {
            syn::Meta::NameValue(nv) if nv.path.is_ident("doc") => match &nv.value {
                syn::Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Str(s),
                    ..
                }) => Some(s.value()),
                _ => None,
            },
            _ => None,
        })
        .collect();
    let bytes: usize = docs.iter().map(|d| d.len() + 1).sum();
    assert!(bytes <= 33 * 1024, "{bytes} bytes of rustdoc");
    // the law lines: from the text block's start to the line counting the rest
    let start = docs
        .iter()
        .position(|d| d == " ```text")
        .expect("the text block")
        + 1;
    let shown = docs[start..]
        .iter()
        .take_while(|d| !d.starts_with(" ... and "))
        .count();
    let more = docs
        .iter()
        .find_map(|d| d.strip_prefix(" ... and "))
        .expect("the line counting the laws left out");
    let mut words = more.split_whitespace();
    let left: usize = words.next().and_then(|w| w.parse().ok()).expect("a count");
    let (_, derived) = iandi_design::derive_tokens(block(n)).expect("derives");
    let total = derived.laws.len();
    assert!(
        more.contains(&format!("more laws of {total}: Scale{n}::derivation()")),
        "{more}"
    );
    assert_eq!(shown + left, total, "shown laws and the count left out");
}
