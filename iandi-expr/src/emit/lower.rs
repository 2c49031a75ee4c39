//! Lowering a [`Program`] to Rust tokens: fully parenthesised `f64`
//! arithmetic and method calls (see the [module docs](super) for the forms).

use super::balance::latency;
use super::cost::{CostFunction, Latency};
use super::program::{IrExpr, Program};
use crate::node::{Cmp, Func};
use crate::num::Num;
use crate::semantics::{rust_block, Rule};
use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;
use std::cell::RefCell;
use std::collections::HashMap;
use std::str::FromStr;

/// Emitted Rust: the `let` bindings and one expression per output.
#[derive(Clone, Debug)]
pub struct Code {
    /// `let __tN: f64 = ...;` statements, in order.
    pub bindings: Vec<TokenStream>,
    /// One `f64` expression per output (may use the bindings).
    pub outputs: Vec<TokenStream>,
}

impl Code {
    /// `{ let ...; [o0, o1, ...] }`: a block evaluating to an `[f64; N]` array.
    pub fn block(&self) -> TokenStream {
        let b = &self.bindings;
        let o = &self.outputs;
        quote! { { #(#b)* [#(#o),*] } }
    }

    /// `{ let ...; o0 }` for a single output (or the array block otherwise).
    pub fn scalar_block(&self) -> TokenStream {
        if self.outputs.len() != 1 {
            return self.block();
        }
        let b = &self.bindings;
        let o = &self.outputs[0];
        quote! { { #(#b)* #o } }
    }

    /// Number of bindings (common subexpressions).
    pub fn num_bindings(&self) -> usize {
        self.bindings.len()
    }
}

/// Lower an IR program to tokens.
///
/// `sign`, `min`, `max` and `sat` are written out as blocks of their rules
/// (this code names no runtime path); [`lower_program_fma`] calls them.
pub fn lower_program(p: &Program, sym: &dyn Fn(&str) -> TokenStream) -> Code {
    lower_in(p, sym, None, None, None)
}

/// [`lower_program`] with every two-term sum that has a product term
/// (`a·b ± c`, `c ± a·b`, `x.powi(2) ± c`) emitted as a fused multiply-add
/// `fma(a, b, c)` through the function at the path `fma` (a
/// `fn(f64, f64, f64) -> f64` computing `a·b + c`, e.g.
/// `::iandi_runtime::fma`, fused where the target has the instruction).
/// Where both terms are products, the one whose operands are ready later
/// (the latency model of [`super::optimize`]) is the fused one, so the
/// other's multiplication overlaps. The value is the same as
/// [`lower_program`]'s up to the rounding of the fused operation.
///
/// `sign`, `min`, `max` and `sat` call the functions of the same names at the
/// path `rules` (the runtime's re-export of [`crate::semantics::scalar`]).
pub fn lower_program_fma(
    p: &Program,
    sym: &dyn Fn(&str) -> TokenStream,
    fma: &TokenStream,
    rules: &TokenStream,
) -> Code {
    lower_in(p, sym, Some(fma), Some(rules), None)
}

/// The same program on lanes: [`lower_program_fma`]'s operations, in the same order
/// and fused the same way, on values of the type `lanes` (the runtime's `Lanes<W>`:
/// `W` independent `f64` computations side by side, each operation lane by lane).
/// Symbols (`sym`) are lane values; an operand without symbols is computed in `f64`
/// as [`lower_program_fma`] writes it (fused through `fma`) and broadcast with
/// `<lanes>::splat`; fused operations call `lanes_fma`; `sign`, `sat` and `ite` call
/// the lane methods `sign()`, `sat(lo, hi)` and `ite_lt/le/gt/ge(y, then, else)`;
/// bindings are `let __tN: <lanes> = ..;`. So lane `l` computes bit for bit what
/// [`lower_program_fma`]'s code computes on the lane-`l` values.
pub fn lower_program_lanes(
    p: &Program,
    sym: &dyn Fn(&str) -> TokenStream,
    fma: &TokenStream,
    rules: &TokenStream,
    lanes_fma: &TokenStream,
    lanes: &TokenStream,
) -> Code {
    let dialect = LaneDialect {
        ty: lanes,
        scalar_fma: fma,
        konst: RefCell::new(HashMap::new()),
    };
    lower_in(p, sym, Some(lanes_fma), Some(rules), Some(&dialect))
}

fn lower_in(
    p: &Program,
    sym: &dyn Fn(&str) -> TokenStream,
    fma: Option<&TokenStream>,
    rules: Option<&TokenStream>,
    lanes: Option<&LaneDialect>,
) -> Code {
    let mut lw = Lower {
        sym,
        fma,
        rules,
        depth: Vec::new(),
        lat: RefCell::new(HashMap::new()),
        lanes,
    };
    let ty = match lanes {
        Some(d) => d.ty.clone(),
        None => quote!(f64),
    };
    let bindings = p
        .assigns
        .iter()
        .map(|(k, v)| {
            let name = tmp_ident(*k);
            let t = lw.top(v);
            if lw.fma.is_some() {
                let d = lw.latency(v);
                if lw.depth.len() < k + 1 {
                    lw.depth.resize(k + 1, 0);
                }
                lw.depth[*k] = d;
            }
            quote! { let #name: #ty = #t; }
        })
        .collect();
    let outputs = p.outputs.iter().map(|o| lw.top(o)).collect();
    Code { bindings, outputs }
}

/// The lowering's context: symbols, the fused multiply-add (if any) and the
/// readiness of the bindings lowered so far (for choosing what to fuse).
struct Lower<'a> {
    sym: &'a dyn Fn(&str) -> TokenStream,
    fma: Option<&'a TokenStream>,
    /// The path of the rules' functions (`<runtime>::semantics`); `None`: the
    /// rules are written out as blocks.
    rules: Option<&'a TokenStream>,
    depth: Vec<u32>,
    /// The latency of each non-leaf node of the program asked so far, by
    /// address: the program is borrowed for the whole lowering, so addresses
    /// are stable, and a node's latency reads only the bindings before the
    /// one it belongs to, which are final by then. Without it, every nested
    /// two-term sum recomputed its whole subtree's latency (quadratic in the
    /// depth of a Horner chain).
    lat: RefCell<HashMap<*const IrExpr, u32>>,
    /// Lowering on lanes ([`lower_program_lanes`]); `None`: on `f64`.
    lanes: Option<&'a LaneDialect<'a>>,
}

/// What [`lower_program_lanes`] lowers with besides [`Lower`]'s fields.
struct LaneDialect<'a> {
    /// The lane type (`Lanes<W>`).
    ty: &'a TokenStream,
    /// The `f64` fused multiply-add, for operands without symbols.
    scalar_fma: &'a TokenStream,
    /// Whether a node (by address, as [`Lower::lat`]) has no symbol or binding below it.
    konst: RefCell<HashMap<*const IrExpr, bool>>,
}

impl LaneDialect<'_> {
    /// Whether `e` reads no symbol and no binding (an `f64` constant).
    fn is_const(&self, e: &IrExpr) -> bool {
        match e {
            IrExpr::Lit(_) => true,
            IrExpr::Sym(_) | IrExpr::Tmp(_) => false,
            _ => {
                let key = e as *const IrExpr;
                if let Some(&c) = self.konst.borrow().get(&key) {
                    return c;
                }
                let c = e.children().into_iter().all(|c| self.is_const(c));
                self.konst.borrow_mut().insert(key, c);
                c
            }
        }
    }
}

fn tmp_ident(k: usize) -> Ident {
    Ident::new(&format!("__t{k}"), Span::call_site())
}

fn lit_tokens(s: &str) -> TokenStream {
    TokenStream::from_str(s).unwrap_or_else(|_| quote!(f64::NAN))
}

fn f64_lit(v: f64) -> TokenStream {
    if v.is_nan() {
        return quote!(f64::NAN);
    }
    if v.is_infinite() {
        return if v > 0.0 {
            quote!(f64::INFINITY)
        } else {
            quote!(f64::NEG_INFINITY)
        };
    }
    let s = crate::print::float_text(v.abs());
    let lit = lit_tokens(&format!("{s}_f64"));
    if v < 0.0 {
        quote!(-#lit)
    } else {
        lit
    }
}

/// Tokens for a non-negative literal; returns whether the tokens are atomic.
fn num_tokens(n: Num) -> (TokenStream, bool) {
    match n {
        Num::Float(f) => (f64_lit(f), f >= 0.0 && f.is_finite() || f.is_nan()),
        Num::Rat(r) => {
            let neg = r.is_negative();
            let t = if r.is_integer() {
                f64_lit(r.numer().unsigned_abs() as f64)
            } else {
                let p = f64_lit(r.numer().unsigned_abs() as f64);
                let q = f64_lit(r.denom() as f64);
                quote!((#p / #q))
            };
            if neg {
                (quote!(-#t), false)
            } else {
                (t, true)
            }
        }
    }
}

/// Whether `e`'s tokens need no parentheses as an operand; `calls`: the rules
/// (`sign`, `min`, `max`, `sat`) are written as calls, not as blocks.
fn atomic(e: &IrExpr, calls: bool) -> bool {
    match e {
        IrExpr::Lit(Num::Float(f)) => *f >= 0.0 && f.is_finite() || f.is_nan(),
        IrExpr::Lit(Num::Rat(r)) => !r.is_negative(),
        IrExpr::Sym(_) | IrExpr::Tmp(_) => true,
        IrExpr::Powi(..) | IrExpr::Sqrt(_) | IrExpr::Powf(..) => true,
        IrExpr::Call(Func::Ite(_), _) => false,
        IrExpr::Call(Func::Sign | Func::Sat | Func::Min | Func::Max, _) => calls,
        IrExpr::Call(..) => true,
        IrExpr::Prod(n, d) => d.is_empty() && n.len() == 1 && atomic(&n[0], calls),
        _ => false,
    }
}

impl Lower<'_> {
    /// [`latency`] of `e` under the bindings lowered so far, memoised.
    fn latency(&self, e: &IrExpr) -> u32 {
        if matches!(e, IrExpr::Lit(_) | IrExpr::Sym(_) | IrExpr::Tmp(_)) {
            return Latency { depth: &self.depth }.cost(e, &[]);
        }
        let key = e as *const IrExpr;
        if let Some(&l) = self.lat.borrow().get(&key) {
            return l;
        }
        let kids: Vec<u32> = e.children().into_iter().map(|c| self.latency(c)).collect();
        let l = Latency { depth: &self.depth }.cost(e, &kids);
        self.lat.borrow_mut().insert(key, l);
        l
    }

    /// Tokens for an operand position: parenthesised unless atomic.
    fn operand(&self, e: &IrExpr) -> TokenStream {
        let t = self.top(e);
        if atomic(e, self.rules.is_some() || self.lanes.is_some()) || self.fuses(e) {
            t
        } else {
            quote!((#t))
        }
    }

    /// Tokens for an expression at top level (not parenthesised itself).
    fn top(&self, e: &IrExpr) -> TokenStream {
        if let Some(d) = self.lanes {
            if d.is_const(e) {
                // computed in f64 exactly as the scalar code writes it, then broadcast
                let scalar = Lower {
                    sym: self.sym,
                    fma: self.fma.map(|_| d.scalar_fma),
                    rules: self.rules,
                    depth: Vec::new(),
                    lat: RefCell::new(HashMap::new()),
                    lanes: None,
                };
                let v = scalar.top(e);
                let ty = d.ty;
                return quote!(#ty::splat(#v));
            }
        }
        match e {
            IrExpr::Lit(n) => num_tokens(*n).0,
            IrExpr::Sym(s) => (self.sym)(s),
            IrExpr::Tmp(k) => {
                let i = tmp_ident(*k);
                quote!(#i)
            }
            IrExpr::Neg(a) => {
                let a = self.operand(a);
                quote!(-#a)
            }
            IrExpr::Sum(parts) => self.sum_tokens(parts),
            IrExpr::Prod(num, den) => self.prod_tokens(num, den),
            IrExpr::Powi(b, k) => {
                let b = self.operand(b);
                let k = proc_macro2::Literal::i32_unsuffixed(*k);
                quote!(#b.powi(#k))
            }
            IrExpr::Sqrt(b) => {
                let b = self.operand(b);
                quote!(#b.sqrt())
            }
            IrExpr::Powf(b, x) => {
                let b = self.operand(b);
                let x = self.top(x);
                quote!(#b.powf(#x))
            }
            IrExpr::Call(f, args) => self.call_tokens(*f, args),
        }
    }

    /// `a + b - c ...` (a leading subtracted operand is negated).
    fn sum_tokens(&self, parts: &[(bool, IrExpr)]) -> TokenStream {
        if let Some(t) = self.fused(parts) {
            return t;
        }
        let mut out = TokenStream::new();
        for (i, (neg, p)) in parts.iter().enumerate() {
            let t = self.operand(p);
            match (i, neg) {
                (0, false) => out.extend(t),
                (0, true) => out.extend(quote!(-#t)),
                (_, false) => out.extend(quote!(+ #t)),
                (_, true) => out.extend(quote!(- #t)),
            }
        }
        out
    }

    /// A two-term sum with a product term as `fma(a, b, c)` (`None` without a
    /// fused multiply-add path or a product to fuse). A subtracted product is
    /// `fma(-a, b, c)`, a subtracted other term `fma(a, b, -c)` (negation is
    /// exact, so each is `±a·b ± c` with one rounding).
    fn fused(&self, parts: &[(bool, IrExpr)]) -> Option<TokenStream> {
        let fma = self.fma?;
        let f = split_by(parts, &mut |e| self.latency(e))?;
        // call arguments need no parentheses; a negated one does
        let a = if f.neg_product {
            let a = self.operand(f.a);
            quote!(-#a)
        } else {
            self.top(f.a)
        };
        let b = self.top(f.b);
        let c = if f.neg_c {
            let c = self.operand(f.c);
            quote!(-#c)
        } else {
            self.top(f.c)
        };
        Some(quote!(#fma(#a, #b, #c)))
    }

    /// Whether `e` lowers to a fused multiply-add call (atomic, like a call).
    fn fuses(&self, e: &IrExpr) -> bool {
        match e {
            IrExpr::Sum(parts) if self.fma.is_some() && parts.len() == 2 => {
                parts.iter().any(|(_, p)| factors(p).is_some())
            }
            _ => false,
        }
    }

    /// `n1 * n2`, `n / d`, `(n1 * n2) / (d1 * d2)`.
    fn prod_tokens(&self, num: &[IrExpr], den: &[IrExpr]) -> TokenStream {
        let n: Vec<TokenStream> = num.iter().map(|x| self.operand(x)).collect();
        let d: Vec<TokenStream> = den.iter().map(|x| self.operand(x)).collect();
        let numer = match self.lanes {
            Some(l) if n.is_empty() => {
                let ty = l.ty;
                quote!(#ty::splat(1.0_f64))
            }
            _ => join_mul(&n),
        };
        if d.is_empty() {
            return numer;
        }
        let numer = if n.len() > 1 { quote!((#numer)) } else { numer };
        let denom = join_mul(&d);
        if d.len() > 1 {
            quote!(#numer / (#denom))
        } else {
            quote!(#numer / #denom)
        }
    }

    /// A rule of [`crate::semantics`] on `args`: a call through the caller's
    /// path (`<runtime>::semantics::sat(v, lo, hi)`), or without one the rule
    /// written out as a block by the [`crate::semantics::Text`] machine.
    fn rule(&self, r: Rule, args: &[TokenStream]) -> TokenStream {
        match self.rules {
            Some(path) => {
                let f = Ident::new(
                    match r {
                        Rule::Sign => "sign",
                        Rule::Min => "min",
                        Rule::Max => "max",
                        Rule::Sat => "sat",
                        Rule::Powi(_) => "powi",
                    },
                    Span::call_site(),
                );
                quote!(#path::#f(#(#args),*))
            }
            None => {
                let texts: Vec<String> = args.iter().map(|a| a.to_string()).collect();
                let lit = |v: f64| f64_lit(v).to_string();
                lit_tokens(&rust_block(r, &texts, &lit))
            }
        }
    }

    /// A function call: an `f64` method on the first argument, a rule of
    /// [`crate::semantics`], or for `ite` an `if` expression.
    fn call_tokens(&self, f: Func, args: &[IrExpr]) -> TokenStream {
        // `t`: top-level tokens (method arguments); `a`: receiver position
        let calls = self.rules.is_some() || self.lanes.is_some();
        let t: Vec<TokenStream> = args.iter().map(|x| self.top(x)).collect();
        let a: Vec<TokenStream> = args
            .iter()
            .zip(&t)
            .map(|(x, tx)| {
                if atomic(x, calls) {
                    tx.clone()
                } else {
                    quote!((#tx))
                }
            })
            .collect();
        if self.lanes.is_some() {
            // the lane methods of the same meaning (every lane computed, then selected)
            match f {
                Func::Sign => {
                    let v = &a[0];
                    return quote!(#v.sign());
                }
                Func::Sat => {
                    let (v, lo, hi) = (&a[0], &t[1], &t[2]);
                    return quote!(#v.sat(#lo, #hi));
                }
                Func::Min => {
                    let (p, q) = (&a[0], &t[1]);
                    return quote!(#p.min(#q));
                }
                Func::Max => {
                    let (p, q) = (&a[0], &t[1]);
                    return quote!(#p.max(#q));
                }
                Func::Ite(c) => {
                    let m = Ident::new(
                        match c {
                            Cmp::Lt => "ite_lt",
                            Cmp::Le => "ite_le",
                            Cmp::Gt => "ite_gt",
                            Cmp::Ge => "ite_ge",
                        },
                        Span::call_site(),
                    );
                    let (x, y, th, el) = (&a[0], &t[1], &t[2], &t[3]);
                    return quote!(#x.#m(#y, #th, #el));
                }
                _ => {}
            }
        }
        match f {
            Func::Abs
            | Func::Sqrt
            | Func::Exp
            | Func::Ln
            | Func::Sin
            | Func::Cos
            | Func::Tan
            | Func::Atan
            | Func::Asin
            | Func::Acos
            | Func::Tanh => {
                // the f64 methods of the same names as the text syntax's
                let (x, m) = (&a[0], Ident::new(f.name(), Span::call_site()));
                quote!(#x.#m())
            }
            Func::Atan2 => {
                let (y, x) = (&a[0], &t[1]);
                quote!(#y.atan2(#x))
            }
            Func::Sign => self.rule(Rule::Sign, &t),
            Func::Min => self.rule(Rule::Min, &t),
            Func::Max => self.rule(Rule::Max, &t),
            Func::Sat => self.rule(Rule::Sat, &t),
            Func::Ite(c) => {
                let c = cmp_tokens(c);
                let (x, y, th, el) = (&a[0], &a[1], &t[2], &t[3]);
                quote!(if #x #c #y { #th } else { #el })
            }
        }
    }
}

fn join_mul(items: &[TokenStream]) -> TokenStream {
    let mut it = items.iter();
    let Some(first) = it.next() else {
        return quote!(1.0_f64);
    };
    let mut acc = first.clone();
    for x in it {
        acc = quote!(#acc * #x);
    }
    acc
}

fn cmp_tokens(c: Cmp) -> TokenStream {
    match c {
        Cmp::Lt => quote!(<),
        Cmp::Le => quote!(<=),
        Cmp::Gt => quote!(>),
        Cmp::Ge => quote!(>=),
    }
}

/// How the fused lowering ([`lower_program_fma`]) writes a two-term sum:
/// `fma(±a, b, ±c)` = `±a·b ± c` with one rounding. A run-time evaluator
/// of the same [`Program`] that fuses where the emitted code does takes its
/// operands from here, so both compute the same value bit for bit.
#[derive(Debug, Clone, Copy)]
pub struct FmaSplit<'e> {
    /// The first factor of the fused product.
    pub a: &'e IrExpr,
    /// The second factor.
    pub b: &'e IrExpr,
    /// Whether the product is subtracted (`-a` is passed).
    pub neg_product: bool,
    /// The other term.
    pub c: &'e IrExpr,
    /// Whether the other term is subtracted (`-c` is passed).
    pub neg_c: bool,
}

/// The fused form of the sum `parts` ([`FmaSplit`]), `None` unless it has
/// two terms and one is a product of two factors. Of two candidates the
/// one whose operands are ready first is fused (on a tie the second term),
/// readiness of the bindings given by `depth` ([`binding_latency`] of each
/// binding, in order).
pub fn fma_split<'e>(parts: &'e [(bool, IrExpr)], depth: &[u32]) -> Option<FmaSplit<'e>> {
    split_by(parts, &mut |e| latency(e, depth))
}

/// [`fma_split`] with the readiness of an operand given by `latency`.
fn split_by<'e>(
    parts: &'e [(bool, IrExpr)],
    latency: &mut dyn FnMut(&IrExpr) -> u32,
) -> Option<FmaSplit<'e>> {
    let [(n0, p0), (n1, p1)] = parts else {
        return None;
    };
    // (ready time of the fused operands, which term is fused)
    let candidates = [(1usize, p1), (0, p0)];
    let mut best: Option<(u32, usize, &IrExpr, &IrExpr)> = None;
    for (i, p) in candidates {
        let Some((a, b)) = factors(p) else { continue };
        let other = if i == 0 { p1 } else { p0 };
        let ready = latency(a).max(latency(b)).max(latency(other));
        // strictly earlier wins; on a tie the second term (fused first)
        if best.as_ref().is_none_or(|(r, ..)| ready < *r) {
            best = Some((ready, i, a, b));
        }
    }
    let (_, i, a, b) = best?;
    let (neg_product, (neg_c, c)) = if i == 0 {
        (*n0, (*n1, p1))
    } else {
        (*n1, (*n0, p0))
    };
    Some(FmaSplit {
        a,
        b,
        neg_product,
        c,
        neg_c,
    })
}

/// When a binding's value `v` is ready, given the bindings before it
/// (`depth[k]` for `__t{k}`): what [`fma_split`] reads as `depth`.
pub fn binding_latency(v: &IrExpr, depth: &[u32]) -> u32 {
    latency(v, depth)
}

/// The two factors of a product term that a fused multiply-add can take:
/// `a * b` (no denominator), or `x.powi(2)` of an atomic `x` (`x * x`).
fn factors(e: &IrExpr) -> Option<(&IrExpr, &IrExpr)> {
    match e {
        IrExpr::Prod(n, d) if d.is_empty() && n.len() == 2 => Some((&n[0], &n[1])),
        IrExpr::Powi(x, 2) if matches!(**x, IrExpr::Sym(_) | IrExpr::Tmp(_)) => Some((x, x)),
        _ => None,
    }
}
