//! Emission of Rust tokens through a small code IR.
//!
//! `graph -> Program (SSA assignments over the DAG, IR expressions) -> tokens`.
//!
//! * Every non-leaf node used more than once (counting all parents reachable
//!   from the outputs and the outputs themselves) becomes a binding
//!   `let __tN: f64 = ...;`, in dependency order, numbered in order of first
//!   need, so output is deterministic. Arguments of `sign` are bound too (the
//!   emitted `if` reads them twice).
//! * Expressions are fully parenthesised: every operand that is not atomic
//!   (literal, symbol, binding, call) is wrapped in parentheses; the top level
//!   of a binding or output is not (no `unused_parens`).
//! * Literals are explicit `f64`: integers `3.0_f64`; a non-integer rational
//!   `p/q` is emitted as `(p.0_f64 / q.0_f64)` — the correctly rounded IEEE
//!   quotient, exactly the `f64` nearest to `p/q` (for `|p|, q < 2^53`), which
//!   the compiler folds; floats use the shortest round-trip text (`0.1_f64`).
//! * Powers: `powi(n)` for integer exponents, `sqrt()` for `1/2`, `powf`
//!   otherwise; negative exponents become a division (`y / x.powi(2)`,
//!   `1.0_f64 / x.sqrt()`).
//! * Functions call `f64` methods: `sin() cos() tan() atan() asin() acos()
//!   tanh() exp() ln() abs()`, `y.atan2(x)`, `a.min(b)`, `a.max(b)`;
//!   `sat(v, lo, hi)` is `v.max(lo).min(hi)` (never `f64::clamp`, which panics
//!   for `lo > hi` or NaN bounds); `sign(v)` is
//!   `if v > 0.0 { 1.0 } else if v < 0.0 { -1.0 } else { v }` (0 at 0, NaN
//!   stays NaN); `ite` is an `if`/`else` expression.
//!
//! The emitted code computes exactly what [`crate::Ctx::eval`] computes, up to
//! the rounding of `x / y^n` versus `x * y^-n`.

use crate::arena::Ctx;
use crate::node::{Cmp, Func, Id, Node};
use crate::num::{Num, Rational};
use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;
use std::collections::HashMap;
use std::str::FromStr;

/// An IR expression (a tree; shared parts are [`IrExpr::Tmp`] references).
#[derive(Clone, Debug, PartialEq)]
pub enum IrExpr {
    /// Numeric literal.
    Lit(Num),
    /// A symbol (lowered through the caller's closure).
    Sym(String),
    /// Reference to binding `__tN`.
    Tmp(usize),
    /// Negation.
    Neg(Box<IrExpr>),
    /// `a + b - c ...` (`true` marks a subtracted operand).
    Sum(Vec<(bool, IrExpr)>),
    /// `(n1 * n2 ...) / (d1 * d2 ...)`; an empty numerator is `1.0`.
    Prod(Vec<IrExpr>, Vec<IrExpr>),
    /// `x.powi(n)`.
    Powi(Box<IrExpr>, i32),
    /// `x.sqrt()`.
    Sqrt(Box<IrExpr>),
    /// `x.powf(y)`.
    Powf(Box<IrExpr>, Box<IrExpr>),
    /// Function call (`Func::Sqrt` does not occur).
    Call(Func, Vec<IrExpr>),
}

/// A straight-line program: bindings in order, then the outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// `(N, value)` for `let __tN: f64 = value;`, in dependency order.
    pub assigns: Vec<(usize, IrExpr)>,
    /// One expression per requested output.
    pub outputs: Vec<IrExpr>,
}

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

/// Build the IR program for `outputs` (see the module docs for the CSE rule).
pub fn program(cx: &Ctx, outputs: &[Id]) -> Program {
    // use counts over the DAG
    let mut uses: HashMap<Id, usize> = HashMap::new();
    let mut order: Vec<Id> = Vec::new();
    let mut visited: HashMap<Id, ()> = HashMap::new();
    let mut force: HashMap<Id, ()> = HashMap::new();
    for &o in outputs {
        *uses.entry(o).or_insert(0) += 1;
    }
    // iterative DFS, children first; first-visit order is deterministic
    let mut stack: Vec<(Id, bool)> = outputs.iter().rev().map(|&o| (o, false)).collect();
    while let Some((n, done)) = stack.pop() {
        if done {
            order.push(n);
            continue;
        }
        if visited.insert(n, ()).is_some() {
            continue;
        }
        stack.push((n, true));
        let kids = cx.children(n);
        if let Node::Func {
            func: Func::Sign,
            args,
        } = cx.node(n)
        {
            force.insert(args[0], ());
        }
        for &k in kids.iter() {
            *uses.entry(k).or_insert(0) += 1;
        }
        for &k in kids.iter().rev() {
            if !visited.contains_key(&k) {
                stack.push((k, false));
            }
        }
    }
    let mut b = Builder {
        cx,
        tmp: HashMap::new(),
        assigns: Vec::new(),
    };
    for &n in &order {
        let leaf = matches!(cx.node(n), Node::Num(_) | Node::Sym(_));
        if !leaf && (uses.get(&n).copied().unwrap_or(0) > 1 || force.contains_key(&n)) {
            let v = b.lower(n);
            let k = b.assigns.len();
            b.assigns.push((k, v));
            b.tmp.insert(n, k);
        }
    }
    let outs = outputs.iter().map(|&o| b.lower_ref(o)).collect();
    Program {
        assigns: b.assigns,
        outputs: outs,
    }
}

struct Builder<'a> {
    cx: &'a Ctx,
    tmp: HashMap<Id, usize>,
    assigns: Vec<(usize, IrExpr)>,
}

impl Builder<'_> {
    fn lower_ref(&self, n: Id) -> IrExpr {
        match self.tmp.get(&n) {
            Some(&k) => IrExpr::Tmp(k),
            None => self.lower(n),
        }
    }

    fn power(&self, b: Id, e: Rational) -> IrExpr {
        let base = self.lower_ref(b);
        if e.is_one() {
            return base;
        }
        if e == Rational::HALF {
            return IrExpr::Sqrt(Box::new(base));
        }
        match e.as_integer() {
            Some(k) if (i32::MIN as i64..=i32::MAX as i64).contains(&k) => {
                IrExpr::Powi(Box::new(base), k as i32)
            }
            _ => IrExpr::Powf(Box::new(base), Box::new(IrExpr::Lit(Num::Rat(e)))),
        }
    }

    fn product(&self, coeff: Num, factors: &[(Id, Rational)]) -> IrExpr {
        let mut num = Vec::new();
        let mut den = Vec::new();
        if !coeff.abs().is_one() {
            num.push(IrExpr::Lit(coeff.abs()));
        }
        for &(b, e) in factors {
            if e.is_negative() {
                den.push(self.power(b, e.neg()));
            } else {
                num.push(self.power(b, e));
            }
        }
        let p = if den.is_empty() && num.len() == 1 {
            num.pop().unwrap_or(IrExpr::Lit(Num::ONE))
        } else {
            IrExpr::Prod(num, den)
        };
        if coeff.is_negative() {
            IrExpr::Neg(Box::new(p))
        } else {
            p
        }
    }

    fn lower(&self, n: Id) -> IrExpr {
        match self.cx.node(n) {
            Node::Num(v) => IrExpr::Lit(*v),
            Node::Sym(s) => IrExpr::Sym(s.to_string()),
            Node::Add { constant, terms } => {
                let mut parts = Vec::with_capacity(terms.len() + 1);
                for &(t, c) in terms {
                    let body = if c.abs().is_one() {
                        self.lower_ref(t)
                    } else {
                        match self.cx.node(t) {
                            Node::Mul { factors, .. } if !self.tmp.contains_key(&t) => {
                                self.product(c.abs(), factors)
                            }
                            _ => {
                                IrExpr::Prod(vec![IrExpr::Lit(c.abs()), self.lower_ref(t)], vec![])
                            }
                        }
                    };
                    parts.push((c.is_negative(), body));
                }
                if !constant.is_zero() {
                    parts.push((constant.is_negative(), IrExpr::Lit(constant.abs())));
                }
                IrExpr::Sum(parts)
            }
            Node::Mul { coeff, factors } => self.product(*coeff, factors),
            Node::Pow { base, exp } => IrExpr::Powf(
                Box::new(self.lower_ref(*base)),
                Box::new(self.lower_ref(*exp)),
            ),
            Node::Func { func, args } => {
                IrExpr::Call(*func, args.iter().map(|&a| self.lower_ref(a)).collect())
            }
        }
    }
}

/// Emit `outputs` as Rust tokens; `sym` maps a symbol name to an `f64`
/// expression that binds at least as tightly as a method call (a path, field
/// access, index, or parenthesised expression), e.g. `quote!(self.gamma)`.
pub fn emit_block(cx: &Ctx, outputs: &[Id], sym: &dyn Fn(&str) -> TokenStream) -> Code {
    let p = program(cx, outputs);
    lower_program(&p, sym)
}

/// Lower an IR program to tokens.
pub fn lower_program(p: &Program, sym: &dyn Fn(&str) -> TokenStream) -> Code {
    let bindings = p
        .assigns
        .iter()
        .map(|(k, v)| {
            let name = tmp_ident(*k);
            let t = top(v, sym);
            quote! { let #name: f64 = #t; }
        })
        .collect();
    let outputs = p.outputs.iter().map(|o| top(o, sym)).collect();
    Code { bindings, outputs }
}

/// Emit one expression as a block `{ let ...; value }`.
pub fn emit_expr(cx: &Ctx, e: Id, sym: &dyn Fn(&str) -> TokenStream) -> TokenStream {
    emit_block(cx, &[e], sym).scalar_block()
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

fn atomic(e: &IrExpr) -> bool {
    match e {
        IrExpr::Lit(Num::Float(f)) => *f >= 0.0 && f.is_finite() || f.is_nan(),
        IrExpr::Lit(Num::Rat(r)) => !r.is_negative(),
        IrExpr::Sym(_) | IrExpr::Tmp(_) => true,
        IrExpr::Powi(..) | IrExpr::Sqrt(_) | IrExpr::Powf(..) => true,
        IrExpr::Call(f, _) => !matches!(f, Func::Sign | Func::Ite(_)),
        IrExpr::Prod(n, d) => d.is_empty() && n.len() == 1 && atomic(&n[0]),
        _ => false,
    }
}

/// Tokens for an operand position: parenthesised unless atomic.
fn operand(e: &IrExpr, sym: &dyn Fn(&str) -> TokenStream) -> TokenStream {
    let t = top(e, sym);
    if atomic(e) {
        t
    } else {
        quote!((#t))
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

/// Tokens for an expression at top level (not parenthesised itself).
fn top(e: &IrExpr, sym: &dyn Fn(&str) -> TokenStream) -> TokenStream {
    match e {
        IrExpr::Lit(n) => num_tokens(*n).0,
        IrExpr::Sym(s) => sym(s),
        IrExpr::Tmp(k) => {
            let i = tmp_ident(*k);
            quote!(#i)
        }
        IrExpr::Neg(a) => {
            let a = operand(a, sym);
            quote!(-#a)
        }
        IrExpr::Sum(parts) => {
            let mut out = TokenStream::new();
            for (i, (neg, p)) in parts.iter().enumerate() {
                let t = operand(p, sym);
                match (i, neg) {
                    (0, false) => out.extend(t),
                    (0, true) => out.extend(quote!(-#t)),
                    (_, false) => out.extend(quote!(+ #t)),
                    (_, true) => out.extend(quote!(- #t)),
                }
            }
            out
        }
        IrExpr::Prod(num, den) => {
            let n: Vec<TokenStream> = num.iter().map(|x| operand(x, sym)).collect();
            let d: Vec<TokenStream> = den.iter().map(|x| operand(x, sym)).collect();
            let numer = join_mul(&n);
            match d.len() {
                0 => numer,
                _ => {
                    let numer = if n.len() > 1 { quote!((#numer)) } else { numer };
                    let denom = join_mul(&d);
                    if d.len() > 1 {
                        quote!(#numer / (#denom))
                    } else {
                        quote!(#numer / #denom)
                    }
                }
            }
        }
        IrExpr::Powi(b, k) => {
            let b = operand(b, sym);
            let k = proc_macro2::Literal::i32_unsuffixed(*k);
            quote!(#b.powi(#k))
        }
        IrExpr::Sqrt(b) => {
            let b = operand(b, sym);
            quote!(#b.sqrt())
        }
        IrExpr::Powf(b, x) => {
            let b = operand(b, sym);
            let x = top(x, sym);
            quote!(#b.powf(#x))
        }
        IrExpr::Call(f, args) => {
            let t: Vec<TokenStream> = args.iter().map(|x| top(x, sym)).collect();
            let a: Vec<TokenStream> = args
                .iter()
                .zip(&t)
                .map(|(x, tx)| if atomic(x) { tx.clone() } else { quote!((#tx)) })
                .collect();
            match f {
                Func::Abs => {
                    let x = &a[0];
                    quote!(#x.abs())
                }
                Func::Sign => {
                    let v = &a[0];
                    // Branchless: two compares and a subtraction (LLVM emits
                    // compare-and-mask, no jump to mispredict); the NaN test
                    // becomes a select.
                    quote!(if #v.is_nan() { #v } else { ((#v > 0.0_f64) as i32 - (#v < 0.0_f64) as i32) as f64 })
                }
                Func::Sqrt => {
                    let x = &a[0];
                    quote!(#x.sqrt())
                }
                Func::Exp => {
                    let x = &a[0];
                    quote!(#x.exp())
                }
                Func::Ln => {
                    let x = &a[0];
                    quote!(#x.ln())
                }
                Func::Sin => {
                    let x = &a[0];
                    quote!(#x.sin())
                }
                Func::Cos => {
                    let x = &a[0];
                    quote!(#x.cos())
                }
                Func::Tan => {
                    let x = &a[0];
                    quote!(#x.tan())
                }
                Func::Atan => {
                    let x = &a[0];
                    quote!(#x.atan())
                }
                Func::Asin => {
                    let x = &a[0];
                    quote!(#x.asin())
                }
                Func::Acos => {
                    let x = &a[0];
                    quote!(#x.acos())
                }
                Func::Tanh => {
                    let x = &a[0];
                    quote!(#x.tanh())
                }
                Func::Atan2 => {
                    let (y, x) = (&a[0], &t[1]);
                    quote!(#y.atan2(#x))
                }
                Func::Min => {
                    let (p, q) = (&a[0], &t[1]);
                    quote!(#p.min(#q))
                }
                Func::Max => {
                    let (p, q) = (&a[0], &t[1]);
                    quote!(#p.max(#q))
                }
                Func::Sat => {
                    let (v, lo, hi) = (&a[0], &t[1], &t[2]);
                    quote!(#v.max(#lo).min(#hi))
                }
                Func::Ite(c) => {
                    let c = cmp_tokens(*c);
                    let (x, y, th, el) = (&a[0], &a[1], &t[2], &t[3]);
                    quote!(if #x #c #y { #th } else { #el })
                }
            }
        }
    }
}
