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
//!   for `lo > hi` or NaN bounds); `sign(v)` is branchless,
//!   `if v.is_nan() { v } else { ((v > 0.0) as i32 - (v < 0.0) as i32) as f64 }`
//!   (0 at ±0 — `+0.0` also for `-0.0`, where the interpreter keeps `-0.0`,
//!   an equal value; NaN stays NaN so a NaN state is never masked, the test
//!   compiles to a select, not a jump); `ite` is an `if`/`else` expression.
//! * Before lowering to tokens, [`emit_block`] runs [`optimize`] (common
//!   factors out of sums, monomials cancelled into sums, negation into sums,
//!   latency-ordered pairwise sums and products, a quotient `a / d` found in
//!   several products bound once); [`program_with`] shares
//!   partial sums (a sum containing all terms of another needed sum reads it)
//!   and lets symbols stand for expressions (fused closed-loop programs).
//! * [`cost`] weighs a program's operations, for callers that choose between
//!   programs computing the same thing (the macro's closed loop: update law as
//!   written or with the control substituted).
//!
//! The emitted code computes what [`crate::Ctx::eval`] computes, up to
//! rounding: `x / y^n` versus `x * y^-n`, and the rewrites above reassociate
//! sums and products (each is exact in real arithmetic).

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
    program_with(cx, &[], outputs)
}

/// [`program`] where the symbols named in `defs` stand for expressions:
/// `(name, value)` makes every occurrence of the symbol `name` read `value`,
/// which is computed once (a binding) before its first use. The values may
/// use other defined symbols (not cyclically). This fuses laws that feed each
/// other (a control law into the plant) into one straight-line program, so
/// their common subexpressions are shared.
pub fn program_with(cx: &Ctx, defs: &[(&str, Id)], outputs: &[Id]) -> Program {
    let def_of = |n: Id| -> Option<Id> {
        match cx.node(n) {
            Node::Sym(s) => defs.iter().find(|(d, _)| *d == &**s).map(|&(_, v)| v),
            _ => None,
        }
    };
    let base_kids = |n: Id| -> Vec<Id> {
        match def_of(n) {
            Some(v) => vec![v],
            None => cx.children(n),
        }
    };
    let split = shared_partial_sums(cx, outputs, &base_kids);
    // children after sharing partial sums: `A = B + rest` reads B
    let kids_of = |n: Id| -> Vec<Id> {
        match (split.get(&n), cx.node(n)) {
            (Some(&b), Node::Add { terms, .. }) => {
                let inner = add_terms(cx, b);
                let mut k = vec![b];
                k.extend(terms.iter().filter(|t| !inner.contains(t)).map(|t| t.0));
                k
            }
            _ => base_kids(n),
        }
    };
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
        if let Some(v) = def_of(n) {
            force.insert(v, ());
        }
        let kids = kids_of(n);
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
        alias: HashMap::new(),
        split,
        assigns: Vec::new(),
    };
    for &n in &order {
        let leaf = matches!(cx.node(n), Node::Num(_) | Node::Sym(_));
        if let Some(v) = def_of(n) {
            // a defined symbol reads its value (a binding unless a leaf)
            let r = b.lower_ref(v);
            b.alias.insert(n, r);
            continue;
        }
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

/// The `(term, coefficient)` list of a sum node (empty for other nodes).
fn add_terms(cx: &Ctx, n: Id) -> &[(Id, Num)] {
    match cx.node(n) {
        Node::Add { terms, .. } => terms,
        _ => &[],
    }
}

/// Partial-sum sharing: for every sum `A` reachable from `outputs`, the largest
/// other reachable sum `B` whose terms (with their coefficients) are a proper
/// subset of `A`'s, and whose constant is zero or `A`'s; `A` is then computed
/// as `B + (the remaining terms)`, so `B` is evaluated once. Ties go to the
/// earlier-created node (deterministic).
fn shared_partial_sums(cx: &Ctx, outputs: &[Id], kids: &dyn Fn(Id) -> Vec<Id>) -> HashMap<Id, Id> {
    let mut seen: HashMap<Id, ()> = HashMap::new();
    let mut sums: Vec<Id> = Vec::new();
    let mut stack: Vec<Id> = outputs.to_vec();
    while let Some(n) = stack.pop() {
        if seen.insert(n, ()).is_some() {
            continue;
        }
        if let Node::Add { terms, .. } = cx.node(n) {
            if terms.len() >= 2 {
                sums.push(n);
            }
        }
        stack.extend(kids(n));
    }
    sums.sort();
    let mut split = HashMap::new();
    for &a in &sums {
        let Node::Add {
            constant: ca,
            terms: ta,
        } = cx.node(a)
        else {
            continue;
        };
        let mut best: Option<(usize, Id)> = None;
        for &b in &sums {
            let Node::Add {
                constant: cb,
                terms: tb,
            } = cx.node(b)
            else {
                continue;
            };
            if b == a || tb.len() >= ta.len() || !(cb.is_zero() || cb == ca) {
                continue;
            }
            if best.is_some_and(|(k, _)| tb.len() <= k) {
                continue;
            }
            if tb.iter().all(|t| ta.contains(t)) {
                best = Some((tb.len(), b));
            }
        }
        if let Some((_, b)) = best {
            split.insert(a, b);
        }
    }
    split
}

struct Builder<'a> {
    cx: &'a Ctx,
    tmp: HashMap<Id, usize>,
    /// defined symbols: what they read
    alias: HashMap<Id, IrExpr>,
    /// sums computed as another (shared) sum plus the remaining terms
    split: HashMap<Id, Id>,
    assigns: Vec<(usize, IrExpr)>,
}

impl Builder<'_> {
    fn lower_ref(&self, n: Id) -> IrExpr {
        match self.tmp.get(&n) {
            Some(&k) => IrExpr::Tmp(k),
            None => match self.alias.get(&n) {
                Some(a) => a.clone(),
                None => self.lower(n),
            },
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
            Node::Sym(s) => match self.alias.get(&n) {
                Some(a) => a.clone(),
                None => IrExpr::Sym(s.to_string()),
            },
            Node::Add { constant, terms } => {
                let mut parts = Vec::with_capacity(terms.len() + 1);
                let mut constant = *constant;
                let mut inner: &[(Id, Num)] = &[];
                if let Some(&b) = self.split.get(&n) {
                    parts.push((false, self.lower_ref(b)));
                    inner = add_terms(self.cx, b);
                    if let Node::Add { constant: cb, .. } = self.cx.node(b) {
                        if !cb.is_zero() {
                            constant = Num::ZERO;
                        }
                    }
                }
                for &(t, c) in terms.iter().filter(|t| !inner.contains(t)) {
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
    let p = optimize(&program(cx, outputs));
    lower_program(&p, sym)
}

/// [`emit_block`] with symbol definitions (see [`program_with`]).
pub fn emit_block_with(
    cx: &Ctx,
    defs: &[(&str, Id)],
    outputs: &[Id],
    sym: &dyn Fn(&str) -> TokenStream,
) -> Code {
    let p = optimize(&program_with(cx, defs, outputs));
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

// ------------------------------------------------------------------ cost model

/// Weighted operation count of a program: what evaluating it once costs, in
/// units of one addition or multiplication (a division 8, `sqrt` 8, a
/// transcendental call 40, `powf` 60; `powi(k)` its square-and-multiply steps).
/// Bindings count once, however often they are read. For choosing between
/// programs that compute the same thing (never affects values); compare
/// programs after [`optimize`], which is what [`emit_block`] lowers.
pub fn cost(p: &Program) -> u32 {
    p.assigns
        .iter()
        .map(|(_, v)| v)
        .chain(&p.outputs)
        .map(expr_cost)
        .fold(0, u32::saturating_add)
}

fn expr_cost(e: &IrExpr) -> u32 {
    const DIV: u32 = 8;
    let kids =
        |xs: &mut dyn Iterator<Item = &IrExpr>| xs.map(expr_cost).fold(0, u32::saturating_add);
    let own = match e {
        IrExpr::Lit(_) | IrExpr::Sym(_) | IrExpr::Tmp(_) => 0,
        IrExpr::Neg(_) => 1,
        IrExpr::Sum(parts) => {
            let leading_minus = parts.first().is_some_and(|(n, _)| *n);
            parts.len().saturating_sub(1) as u32 + u32::from(leading_minus)
        }
        IrExpr::Prod(n, d) => {
            let muls = n.len().saturating_sub(1) + d.len().saturating_sub(1);
            muls as u32 + if d.is_empty() { 0 } else { DIV }
        }
        IrExpr::Powi(_, k) => {
            let m = k.unsigned_abs();
            let bits = 32 - m.leading_zeros();
            let steps = (bits + m.count_ones()).saturating_sub(2);
            steps + if *k < 0 { DIV } else { 0 }
        }
        IrExpr::Sqrt(_) => DIV,
        IrExpr::Powf(..) => 60,
        IrExpr::Call(f, _) => match f {
            Func::Abs => 1,
            Func::Min | Func::Max => 1,
            Func::Sat => 2,
            Func::Sign | Func::Ite(_) => 3,
            Func::Sqrt => DIV,
            _ => 40,
        },
    };
    let inner = match e {
        IrExpr::Neg(a) | IrExpr::Powi(a, _) | IrExpr::Sqrt(a) => expr_cost(a),
        IrExpr::Sum(parts) => kids(&mut parts.iter().map(|(_, x)| x)),
        IrExpr::Prod(n, d) => kids(&mut n.iter().chain(d)),
        IrExpr::Powf(b, x) => expr_cost(b).saturating_add(expr_cost(x)),
        IrExpr::Call(_, a) => kids(&mut a.iter()),
        IrExpr::Lit(_) | IrExpr::Sym(_) | IrExpr::Tmp(_) => 0,
    };
    own.saturating_add(inner)
}

// ------------------------------------------------------------------ IR rewrites

/// Rewrite a program for speed without changing what it computes beyond
/// rounding (each rule is exact in real arithmetic; see [`optimize_expr`]).
pub fn optimize(p: &Program) -> Program {
    let rewritten = Program {
        assigns: p.assigns.iter().map(|(k, v)| (*k, rewrite(v))).collect(),
        outputs: p.outputs.iter().map(rewrite).collect(),
    };
    let shared = share_quotients(rewritten);
    let mut depth: Vec<u32> = Vec::with_capacity(shared.assigns.len());
    let mut assigns = Vec::with_capacity(shared.assigns.len());
    for (k, v) in shared.assigns {
        let v = balance_all(v, &depth);
        if depth.len() < k + 1 {
            depth.resize(k + 1, 0);
        }
        depth[k] = latency(&v, &depth);
        assigns.push((k, v));
    }
    let outputs = shared
        .outputs
        .into_iter()
        .map(|o| balance_all(o, &depth))
        .collect();
    Program { assigns, outputs }
}

/// Rule 5, *shared quotients*: a quotient `a / d` (a symbol or binding over
/// one) that occurs in two or more products becomes a binding, so
/// `(t·λ1)/C` and `(t·λ2)/C` divide once. Bindings are renumbered in order.
fn share_quotients(p: Program) -> Program {
    fn atom(e: &IrExpr) -> bool {
        matches!(e, IrExpr::Sym(_) | IrExpr::Tmp(_))
    }
    fn collect(e: &IrExpr, keys: &mut Vec<((IrExpr, IrExpr), usize)>) {
        if let IrExpr::Prod(n, d) = e {
            if d.len() == 1 && atom(&d[0]) {
                for a in n.iter().filter(|a| atom(a)) {
                    let key = (a.clone(), d[0].clone());
                    match keys.iter_mut().find(|(k, _)| *k == key) {
                        Some((_, c)) => *c += 1,
                        None => keys.push((key, 1)),
                    }
                }
            }
        }
        let _ = map_children(e, &mut |c| {
            collect(c, keys);
            IrExpr::Lit(Num::ZERO)
        });
    }
    fn replace(e: &IrExpr, a: &IrExpr, d: &IrExpr, q: &IrExpr) -> IrExpr {
        let e = map_children(e, &mut |c| replace(c, a, d, q));
        match e {
            IrExpr::Prod(mut n, dd) if dd.len() == 1 && dd[0] == *d && n.contains(a) => {
                let i = n.iter().position(|x| x == a).unwrap_or(0);
                n[i] = q.clone();
                if n.len() == 1 {
                    n.pop().unwrap_or(IrExpr::Lit(Num::ONE))
                } else {
                    IrExpr::Prod(n, vec![])
                }
            }
            other => other,
        }
    }
    let mut keys = Vec::new();
    for (_, v) in &p.assigns {
        collect(v, &mut keys);
    }
    for o in &p.outputs {
        collect(o, &mut keys);
    }
    let mut assigns: Vec<(usize, IrExpr)> = p.assigns;
    let mut outputs = p.outputs;
    let mut next = assigns.iter().map(|(k, _)| k + 1).max().unwrap_or(0);
    for ((a, d), c) in keys {
        if c < 2 {
            continue;
        }
        // still there twice after the earlier replacements?
        let mut now = Vec::new();
        for v in assigns.iter().map(|(_, v)| v).chain(&outputs) {
            collect(v, &mut now);
        }
        let key = (a.clone(), d.clone());
        if now.iter().find(|(k, _)| *k == key).map_or(0, |(_, c)| *c) < 2 {
            continue;
        }
        let q = IrExpr::Tmp(next);
        // after the bindings it reads, before anything that can use it
        let pos = assigns
            .iter()
            .rposition(|(k, _)| IrExpr::Tmp(*k) == a || IrExpr::Tmp(*k) == d)
            .map_or(0, |i| i + 1);
        for (_, v) in assigns.iter_mut().skip(pos) {
            *v = replace(v, &a, &d, &q);
        }
        for o in outputs.iter_mut() {
            *o = replace(o, &a, &d, &q);
        }
        assigns.insert(pos, (next, IrExpr::Prod(vec![a], vec![d])));
        next += 1;
    }
    // renumber in order of definition
    let map: HashMap<usize, usize> = assigns
        .iter()
        .enumerate()
        .map(|(i, (k, _))| (*k, i))
        .collect();
    fn renum(e: &IrExpr, map: &HashMap<usize, usize>) -> IrExpr {
        match e {
            IrExpr::Tmp(k) => IrExpr::Tmp(map.get(k).copied().unwrap_or(*k)),
            other => map_children(other, &mut |c| renum(c, map)),
        }
    }
    Program {
        assigns: assigns
            .iter()
            .enumerate()
            .map(|(i, (_, v))| (i, renum(v, &map)))
            .collect(),
        outputs: outputs.iter().map(|o| renum(o, &map)).collect(),
    }
}

/// Rewrites, bottom up:
///
/// 1. *Common factors* (a greedy Horner scheme): in a sum, the factor (a base
///    with its smallest exponent) found in the most product terms (at least
///    two) is taken out, `a·b + a·c + d → a·(b + c) + d`, recursively in both
///    parts; it saves multiplications.
/// 2. *Cancelling a monomial into a sum*: `m·(p − x/m + q) → m·(p + q) − x` when
///    terms of the sum divide by every factor of the monomial `m` (a control
///    solved as `−rest/(1/τ)` loses a division).
/// 3. *Negation into sums*: `−(a − b) → −a + b`, `−(−a) → a` (exact).
/// 4. *Balanced evaluation order*: sums and products of three or more operands
///    are combined pairwise, always the two operands that a simple latency
///    model says are ready first (Huffman order, ties in the original order),
///    so that independent work overlaps instead of one long serial chain.
pub fn optimize_expr(e: &IrExpr, depth: &[u32]) -> IrExpr {
    balance_all(rewrite(e), depth)
}

/// Map `f` over the direct children of `e`.
fn map_children(e: &IrExpr, f: &mut dyn FnMut(&IrExpr) -> IrExpr) -> IrExpr {
    match e {
        IrExpr::Neg(a) => IrExpr::Neg(Box::new(f(a))),
        IrExpr::Sum(parts) => IrExpr::Sum(parts.iter().map(|(n, p)| (*n, f(p))).collect()),
        IrExpr::Prod(n, d) => IrExpr::Prod(
            n.iter().map(&mut *f).collect(),
            d.iter().map(&mut *f).collect(),
        ),
        IrExpr::Powi(b, k) => IrExpr::Powi(Box::new(f(b)), *k),
        IrExpr::Sqrt(b) => IrExpr::Sqrt(Box::new(f(b))),
        IrExpr::Powf(b, x) => IrExpr::Powf(Box::new(f(b)), Box::new(f(x))),
        IrExpr::Call(g, a) => IrExpr::Call(*g, a.iter().map(&mut *f).collect()),
        other => other.clone(),
    }
}

/// Rules 1–3, bottom up.
fn rewrite(e: &IrExpr) -> IrExpr {
    let e = map_children(e, &mut rewrite);
    let e = match e {
        IrExpr::Sum(parts) => factor_sum(parts),
        other => other,
    };
    let e = match e {
        IrExpr::Prod(n, d) if d.is_empty() => cancel_into_sum(n),
        other => other,
    };
    match e {
        IrExpr::Neg(a) => match *a {
            IrExpr::Neg(b) => *b,
            IrExpr::Sum(parts) => IrExpr::Sum(parts.into_iter().map(|(n, p)| (!n, p)).collect()),
            other => IrExpr::Neg(Box::new(other)),
        },
        other => other,
    }
}

/// Rule 4, bottom up.
fn balance_all(e: IrExpr, depth: &[u32]) -> IrExpr {
    let e = map_children(&e, &mut |c| balance_all(c.clone(), depth));
    balance(e, depth)
}

/// A term of a sum as a product: `(literals and non-power factors, powers)`.
/// Returns the factor list `(base, exponent)` (literals are not factors).
/// A product term: literal factors and `(base, exponent)` factors.
type Monomial = (Vec<IrExpr>, Vec<(IrExpr, i32)>);

fn monomial(e: &IrExpr) -> Option<Monomial> {
    fn push(f: &IrExpr, lits: &mut Vec<IrExpr>, fs: &mut Vec<(IrExpr, i32)>) {
        match f {
            IrExpr::Lit(_) => lits.push(f.clone()),
            IrExpr::Powi(b, k) if *k > 0 => add_factor(fs, b, *k),
            other => add_factor(fs, other, 1),
        }
    }
    let mut lits = Vec::new();
    let mut fs = Vec::new();
    match e {
        IrExpr::Prod(n, d) if d.is_empty() => n.iter().for_each(|f| push(f, &mut lits, &mut fs)),
        IrExpr::Prod(..) | IrExpr::Sum(_) | IrExpr::Neg(_) => return None,
        other => push(other, &mut lits, &mut fs),
    }
    Some((lits, fs))
}

fn add_factor(fs: &mut Vec<(IrExpr, i32)>, b: &IrExpr, k: i32) {
    match fs.iter_mut().find(|(x, _)| x == b) {
        Some((_, e)) => *e = e.saturating_add(k),
        None => fs.push((b.clone(), k)),
    }
}

fn from_monomial(lits: Vec<IrExpr>, fs: Vec<(IrExpr, i32)>) -> IrExpr {
    let mut n = lits;
    for (b, k) in fs {
        if k == 1 {
            n.push(b);
        } else if k > 1 {
            n.push(IrExpr::Powi(Box::new(b), k));
        }
    }
    match n.len() {
        0 => IrExpr::Lit(Num::ONE),
        1 => n.pop().unwrap_or(IrExpr::Lit(Num::ONE)),
        _ => IrExpr::Prod(n, vec![]),
    }
}

/// Rule 1 (greedy common-factor extraction).
fn factor_sum(parts: Vec<(bool, IrExpr)>) -> IrExpr {
    if parts.len() < 2 {
        return IrExpr::Sum(parts);
    }
    let monos: Vec<Option<Monomial>> = parts.iter().map(|(_, p)| monomial(p)).collect();
    // the base in the most terms (first seen wins ties), with its least exponent
    let mut best: Option<(IrExpr, usize, i32)> = None;
    let mut seen: Vec<&IrExpr> = Vec::new();
    for m in monos.iter().flatten() {
        for (b, _) in &m.1 {
            if seen.contains(&b) {
                continue;
            }
            seen.push(b);
            let mut count = 0;
            let mut least = i32::MAX;
            for (_, fs) in monos.iter().flatten() {
                if let Some((_, k)) = fs.iter().find(|(x, _)| x == b) {
                    count += 1;
                    least = least.min(*k);
                }
            }
            if count >= 2 && best.as_ref().is_none_or(|(_, c, _)| count > *c) {
                best = Some((b.clone(), count, least));
            }
        }
    }
    let Some((base, _, least)) = best else {
        return IrExpr::Sum(parts);
    };
    let mut inner = Vec::new();
    let mut rest = Vec::new();
    let mut at = None;
    for ((neg, p), m) in parts.into_iter().zip(monos) {
        match m {
            Some((lits, mut fs)) if fs.iter().any(|(x, _)| *x == base) => {
                at.get_or_insert(rest.len());
                for f in fs.iter_mut() {
                    if f.0 == base {
                        f.1 -= least;
                    }
                }
                inner.push((neg, from_monomial(lits, fs)));
            }
            _ => rest.push((neg, p)),
        }
    }
    let inner = factor_sum(inner);
    let factor = from_monomial(vec![], vec![(base, least)]);
    let term = IrExpr::Prod(vec![factor, inner], vec![]);
    rest.insert(at.unwrap_or(0), (false, term));
    if rest.len() == 1 {
        return rest.pop().map(|(_, t)| t).unwrap_or(IrExpr::Lit(Num::ZERO));
    }
    match factor_sum(rest) {
        IrExpr::Sum(p) => IrExpr::Sum(p),
        other => IrExpr::Sum(vec![(false, other)]),
    }
}

/// Rule 2: `m·(… ± x/m …)` with `m` a product of non-sum factors.
fn cancel_into_sum(num: Vec<IrExpr>) -> IrExpr {
    let sums: Vec<usize> = (0..num.len())
        .filter(|&i| matches!(num[i], IrExpr::Sum(_)))
        .collect();
    if sums.len() != 1 || num.len() < 2 {
        return IrExpr::Prod(num, vec![]);
    }
    let si = sums[0];
    let m: Vec<&IrExpr> = num
        .iter()
        .enumerate()
        .filter(|&(i, f)| i != si && !matches!(f, IrExpr::Lit(_)))
        .map(|(_, f)| f)
        .collect();
    let lits: Vec<IrExpr> = num
        .iter()
        .enumerate()
        .filter(|&(i, f)| i != si && matches!(f, IrExpr::Lit(_)))
        .map(|(_, f)| f.clone())
        .collect();
    let IrExpr::Sum(parts) = &num[si] else {
        return IrExpr::Prod(num, vec![]);
    };
    // literals would have to be multiplied into the cancelled terms too
    if m.is_empty() || !lits.is_empty() {
        return IrExpr::Prod(num, vec![]);
    }
    let cancels = |p: &IrExpr| -> Option<IrExpr> {
        let IrExpr::Prod(n, d) = p else { return None };
        let mut d = d.clone();
        for f in &m {
            let i = d.iter().position(|x| x == *f)?;
            d.remove(i);
        }
        let mut n = n.clone();
        Some(match (n.len(), d.len()) {
            (0, 0) => IrExpr::Lit(Num::ONE),
            (1, 0) => n.pop().unwrap_or(IrExpr::Lit(Num::ONE)),
            _ => IrExpr::Prod(n, d),
        })
    };
    let mut out = Vec::new();
    let mut rest = Vec::new();
    for (neg, p) in parts {
        match cancels(p) {
            Some(c) => out.push((*neg, c)),
            None => rest.push((*neg, p.clone())),
        }
    }
    if out.is_empty() {
        return IrExpr::Prod(num, vec![]);
    }
    if !rest.is_empty() {
        let mut n: Vec<IrExpr> = m.into_iter().cloned().collect();
        n.push(IrExpr::Sum(rest));
        out.push((false, IrExpr::Prod(n, vec![])));
    }
    IrExpr::Sum(out)
}

/// Estimated latency in cycles (for ordering only; never affects values).
fn latency(e: &IrExpr, depth: &[u32]) -> u32 {
    const ADD: u32 = 4;
    match e {
        IrExpr::Lit(_) | IrExpr::Sym(_) => 0,
        IrExpr::Tmp(k) => depth.get(*k).copied().unwrap_or(0),
        IrExpr::Neg(a) => latency(a, depth) + 1,
        IrExpr::Sum(p) => {
            let l: Vec<u32> = p.iter().map(|(_, x)| latency(x, depth)).collect();
            huffman_depth(l, ADD)
        }
        IrExpr::Prod(n, d) => {
            let ln = huffman_depth(n.iter().map(|x| latency(x, depth)).collect(), ADD);
            if d.is_empty() {
                ln
            } else {
                let ld = huffman_depth(d.iter().map(|x| latency(x, depth)).collect(), ADD);
                ln.max(ld) + 14
            }
        }
        IrExpr::Powi(b, k) => {
            let bits = 32 - k.unsigned_abs().leading_zeros();
            latency(b, depth) + ADD * bits.max(1) + if *k < 0 { 14 } else { 0 }
        }
        IrExpr::Sqrt(b) => latency(b, depth) + 18,
        IrExpr::Powf(b, x) => latency(b, depth).max(latency(x, depth)) + 60,
        IrExpr::Call(f, a) => {
            let l = a.iter().map(|x| latency(x, depth)).max().unwrap_or(0);
            l + match f {
                Func::Abs => 1,
                Func::Sign | Func::Min | Func::Max | Func::Sat | Func::Ite(_) => 4,
                _ => 40,
            }
        }
    }
}

fn huffman_depth(mut l: Vec<u32>, op: u32) -> u32 {
    if l.is_empty() {
        return 0;
    }
    l.sort_unstable();
    while l.len() > 1 {
        let a = l.remove(0);
        let b = l.remove(0);
        let c = a.max(b) + op;
        let at = l.partition_point(|&x| x <= c);
        l.insert(at, c);
    }
    l[0]
}

/// Rule 4: pairwise combination in order of readiness.
fn balance(e: IrExpr, depth: &[u32]) -> IrExpr {
    match e {
        IrExpr::Sum(parts) if parts.len() > 2 => {
            // (ready, sequence, negated, expr)
            let mut q: Vec<(u32, usize, bool, IrExpr)> = parts
                .into_iter()
                .enumerate()
                .map(|(i, (n, x))| (latency(&x, depth), i, n, x))
                .collect();
            let mut seq = q.len();
            while q.len() > 1 {
                q.sort_by_key(|t| (t.0, t.1));
                let (ra, _, na, a) = q.remove(0);
                let (rb, _, nb, b) = q.remove(0);
                let (neg, parts) = match (na, nb) {
                    (false, false) => (false, vec![(false, a), (false, b)]),
                    (false, true) => (false, vec![(false, a), (true, b)]),
                    (true, false) => (false, vec![(false, b), (true, a)]),
                    (true, true) => (true, vec![(false, a), (false, b)]),
                };
                q.push((ra.max(rb) + 4, seq, neg, IrExpr::Sum(parts)));
                seq += 1;
            }
            let (_, _, neg, x) = q.remove(0);
            if neg {
                IrExpr::Sum(vec![(true, x)])
            } else {
                x
            }
        }
        IrExpr::Prod(n, d) if n.len() > 2 || d.len() > 2 => {
            let n = balance_factors(n, depth);
            let d = balance_factors(d, depth);
            IrExpr::Prod(n, d)
        }
        other => other,
    }
}

fn balance_factors(f: Vec<IrExpr>, depth: &[u32]) -> Vec<IrExpr> {
    if f.len() <= 2 {
        return f;
    }
    let mut q: Vec<(u32, usize, IrExpr)> = f
        .into_iter()
        .enumerate()
        .map(|(i, x)| (latency(&x, depth), i, x))
        .collect();
    let mut seq = q.len();
    while q.len() > 2 {
        q.sort_by_key(|t| (t.0, t.1));
        let (ra, _, a) = q.remove(0);
        let (rb, _, b) = q.remove(0);
        q.push((ra.max(rb) + 4, seq, IrExpr::Prod(vec![a, b], vec![])));
        seq += 1;
    }
    q.sort_by_key(|t| (t.0, t.1));
    q.into_iter().map(|t| t.2).collect()
}
