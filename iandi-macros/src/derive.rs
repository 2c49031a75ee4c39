//! The I&I engine (DESIGN.md §1) on `iandi-expr`.
//!
//! Laws are built over *atomic* estimate symbols `E_i = est(θ)_i` (printed
//! `theta_est_0`, ...); the map `E_i = θ̂_i + β_i(y, r)` is kept separately
//! (`beta`). With θ = [unknowns..., unmeasured states...] (dimension Q):
//!
//! ```text
//! w   = g(E)|nom − ∂β/∂y · f_y(y, u, E)|nom − ∂β/∂r · ṙ
//! ż   = w − g(θ) + ∂β/∂y · f_y(y, u, θ) + ∂β/∂r · ṙ,      θ = E − z, uncertain kept
//! der(e) = ∂e/∂y · f_y(y,u,E)|nom + ∂e/∂E · Ė + ∂e/∂r · ṙ,  Ė = w + ∂β/∂y f_y|nom + ∂β/∂r ṙ
//! diff(e, x) = ∂e/∂x + ∂e/∂E · ∂β/∂x                     (total partial through est)
//! ```
//!
//! `g` is the plant equation of an unmeasured state (0 for a constant parameter).

#![allow(clippy::needless_range_loop)]

use crate::ast::*;
use crate::validate::{Checked, Kind};
use iandi_expr::{Cmp, Ctx, Id};
use std::collections::BTreeMap;

/// Random points for the numeric structure checks of A (symmetry when not
/// symbolic, definiteness, rank): enough to be convincing, few enough to keep the
/// expansion fast in unoptimised proc-macro builds.
const STRUCTURE_POINTS: usize = 32;

/// A shaped value of expression ids.
#[derive(Clone, Debug)]
pub enum Val {
    S(Id),
    V(Vec<Id>),
    M(Vec<Vec<Id>>),
}

impl Val {
    pub fn flat(&self) -> Vec<Id> {
        match self {
            Val::S(a) => vec![*a],
            Val::V(v) => v.clone(),
            Val::M(m) => m.iter().flatten().copied().collect(),
        }
    }
}

/// One plant state element.
#[derive(Clone, Debug)]
pub struct StateSym {
    pub sym: String,
    pub measured: bool,
    pub decl: String,
    pub elem: usize,
}

/// One estimated element (θ_i, E_i, z_i).
#[derive(Clone, Debug)]
pub struct EstSym {
    pub group: String,
    #[allow(dead_code)]
    pub elem: usize,
    pub theta: String,
    pub est: String,
    pub hat: String,
    pub z: String,
    /// Index into the state vector when this is an unmeasured state.
    pub state_index: Option<usize>,
}

#[derive(Clone, Debug)]
pub struct RefSym {
    pub name: String,
    pub elem: usize,
    pub level: usize,
    pub order: usize,
    pub sym: String,
}

/// Symbol naming of a design.
#[derive(Clone, Debug, Default)]
pub struct Names {
    pub states: Vec<StateSym>,
    pub inputs: Vec<String>,
    pub est: Vec<EstSym>,
    /// (true symbol, nominal symbol)
    pub uncertain: Vec<(String, String)>,
    pub refs: Vec<RefSym>,
    pub knowns: Vec<String>,
    pub gains: Vec<String>,
}

impl Names {
    pub fn measured(&self) -> impl Iterator<Item = (usize, &StateSym)> {
        self.states.iter().filter(|s| s.measured).enumerate()
    }
}

/// One entry of the derivation record.
#[derive(Clone, Debug)]
pub struct Law {
    pub name: String,
    pub what: String,
    pub id: Id,
}

/// Everything the emitter needs.
pub struct Derived {
    pub cx: Ctx,
    pub names: Names,
    /// f(x, u, θ, uncertain, r): N entries, unmeasured states are their symbols.
    pub plant: Vec<Id>,
    /// β_i(y, r): Q entries.
    pub beta: Vec<Id>,
    /// w_i(y, E, u, r).
    pub w: Vec<Id>,
    /// ż_i(y, E, z, u, uncertain, r).
    pub zdot: Vec<Id>,
    /// Control law u_j(y, E, r), bounds applied.
    pub control: Vec<Id>,
    /// Manifolds (flattened entries).
    pub manifolds: Vec<(String, Vec<Id>)>,
    pub outputs: Vec<(String, Vec<Id>)>,
    /// Input bounds (lo, hi) per input element, expressions of constants.
    pub bounds: Vec<Option<(Id, Id)>>,
    /// Input bounds (lo, hi) per input element, as expressions of constants.
    pub laws: Vec<Law>,
    /// The entries of every non-trivial `let`, `(name, value)` (`s_0`, `s_1`, ..),
    /// as the readable laws keep them (the emitter may compute them as bindings).
    pub lets: Vec<(String, Id)>,
    pub symbols: Vec<(String, String)>,
    pub invariance: String,
    pub structure: String,
}

fn elem_name(base: &str, len: Option<usize>, i: usize) -> String {
    match len {
        None => base.to_string(),
        Some(_) => format!("{base}_{i}"),
    }
}

fn ref_level_name(base: &str, level: usize) -> String {
    match level {
        0 => base.to_string(),
        1 => format!("{base}_dot"),
        2 => format!("{base}_ddot"),
        k => format!("{base}_d{k}"),
    }
}

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum Mode {
    /// True plant: unknowns, unmeasured states, uncertain constants as themselves.
    Plant,
    /// Controller: est(·) atoms, nominals.
    Law,
}

struct Eng<'a> {
    d: &'a Design,
    c: &'a Checked,
    cx: Ctx,
    names: Names,
    syms: BTreeMap<String, Id>,
    let_cache: BTreeMap<(String, Mode), Val>,
    /// `let` names bound to atoms while integrating w.r.t. them (bypasses the cache).
    let_override: BTreeMap<String, Val>,
    /// (symbol id, next-level symbol id or None)
    ref_next: Vec<(Id, Option<Id>)>,
    measured_ids: Vec<Id>,
    est_ids: Vec<Id>,
    theta_ids: Vec<Id>,
    z_ids: Vec<Id>,
    input_ids: Vec<Id>,
    fy_est: Vec<Id>,
    beta: Option<Vec<Id>>,
    /// ∂β_i/∂y_j
    dbeta: Vec<Vec<Id>>,
    edot: Option<Vec<Id>>,
    /// Control laws known so far (input symbol, law), for substitution.
    u_subs: Vec<(Id, Id)>,
    errors: Vec<syn::Error>,
}

pub fn derive(d: &Design, c: &Checked) -> Result<Derived, Vec<syn::Error>> {
    let mut e = Eng::new(d, c);
    let r = e.run();
    match r {
        Some(derived) if e.errors.is_empty() => Ok(derived),
        _ => {
            if e.errors.is_empty() {
                e.errors.push(syn::Error::new(
                    proc_macro2::Span::call_site(),
                    "design! could not derive the laws (internal error)",
                ));
            }
            Err(e.errors)
        }
    }
}

/// Deterministic pseudo-random numbers (xorshift64*), for the numeric checks.
pub struct Rng(u64);
impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.max(1))
    }
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (v >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [-a, a].
    pub fn sym(&mut self, a: f64) -> f64 {
        (2.0 * self.next_f64() - 1.0) * a
    }
}

/// Numeric value of a constant default (`1.0 / 15.0`, `1e-4`): literals and
/// arithmetic only (validated before).
pub fn const_value(e: &Expr) -> Option<f64> {
    Some(match &e.kind {
        ExprKind::Int(i) => *i as f64,
        ExprKind::Float(v, _) => *v,
        ExprKind::Neg(a) => -const_value(a)?,
        ExprKind::Bin(op, a, b) => {
            let (a, b) = (const_value(a)?, const_value(b)?);
            match op {
                BinOp::Add => a + b,
                BinOp::Sub => a - b,
                BinOp::Mul => a * b,
                BinOp::Div => a / b,
                BinOp::Pow => a.powf(b),
            }
        }
        ExprKind::Call(f, _, args) if args.len() == 1 => {
            let a = const_value(&args[0])?;
            match f.as_str() {
                "sqrt" => a.sqrt(),
                "exp" => a.exp(),
                "ln" => a.ln(),
                "sin" => a.sin(),
                "cos" => a.cos(),
                "tan" => a.tan(),
                "atan" => a.atan(),
                "abs" => a.abs(),
                _ => return None,
            }
        }
        _ => return None,
    })
}

impl<'a> Eng<'a> {
    fn new(d: &'a Design, c: &'a Checked) -> Eng<'a> {
        Eng {
            d,
            c,
            cx: Ctx::new(),
            names: Names::default(),
            syms: BTreeMap::new(),
            let_cache: BTreeMap::new(),
            let_override: BTreeMap::new(),
            ref_next: Vec::new(),
            measured_ids: Vec::new(),
            est_ids: Vec::new(),
            theta_ids: Vec::new(),
            z_ids: Vec::new(),
            input_ids: Vec::new(),
            fy_est: Vec::new(),
            beta: None,
            dbeta: Vec::new(),
            edot: None,
            u_subs: Vec::new(),
            errors: Vec::new(),
        }
    }

    fn sym(&mut self, name: &str) -> Id {
        if let Some(id) = self.syms.get(name) {
            return *id;
        }
        let id = self.cx.sym(name);
        self.syms.insert(name.to_string(), id);
        id
    }

    fn err(&mut self, sp: Sp, msg: impl std::fmt::Display) {
        self.errors.push(sp.error(msg));
    }

    fn name_symbols(&mut self) {
        let d = self.d;
        let mut taken: std::collections::BTreeSet<String> = self.c.kinds.keys().cloned().collect();
        let fresh = |base: String, taken: &mut std::collections::BTreeSet<String>| {
            let mut n = base;
            while taken.contains(&n) {
                n.push('_');
            }
            taken.insert(n.clone());
            n
        };
        // States keep their names (vector elements: x_0, x_1 — clashes rejected by validate).
        for (decl, measured) in &d.states {
            for i in 0..decl.dim() {
                let sym = elem_name(&decl.name, decl.len, i);
                taken.insert(sym.clone());
                self.names.states.push(StateSym {
                    sym,
                    measured: *measured,
                    decl: decl.name.clone(),
                    elem: i,
                });
            }
        }
        for inp in &d.inputs {
            for i in 0..inp.decl.dim() {
                let s = elem_name(&inp.decl.name, inp.decl.len, i);
                taken.insert(s.clone());
                self.names.inputs.push(s);
            }
        }
        let mut groups: Vec<(String, Option<usize>)> =
            d.unknowns.iter().map(|u| (u.name.clone(), u.len)).collect();
        for (s, m) in &d.states {
            if !m {
                groups.push((s.name.clone(), s.len));
            }
        }
        let q: usize = groups.iter().map(|g| g.1.unwrap_or(1)).sum();
        let mut k = 0;
        for (g, len) in &groups {
            for i in 0..len.unwrap_or(1) {
                let theta = elem_name(g, *len, i);
                taken.insert(theta.clone());
                let state_index = self
                    .names
                    .states
                    .iter()
                    .position(|s| s.decl == *g && s.elem == i && !s.measured);
                let est = fresh(elem_name(&format!("{g}_est"), *len, i), &mut taken);
                let hat = fresh(elem_name(&format!("{g}_hat"), *len, i), &mut taken);
                let z = fresh(
                    if q == 1 {
                        "z".to_string()
                    } else {
                        format!("z_{k}")
                    },
                    &mut taken,
                );
                self.names.est.push(EstSym {
                    group: g.clone(),
                    elem: i,
                    theta,
                    est,
                    hat,
                    z,
                    state_index,
                });
                k += 1;
            }
        }
        for u in &d.uncertain {
            self.names
                .uncertain
                .push((u.name.clone(), u.nominal.clone()));
        }
        for r in &d.references {
            for level in 0..=r.order {
                for i in 0..r.decl.dim() {
                    let s = elem_name(&ref_level_name(&r.decl.name, level), r.decl.len, i);
                    let sym = if level == 0 { s } else { fresh(s, &mut taken) };
                    self.names.refs.push(RefSym {
                        name: r.decl.name.clone(),
                        elem: i,
                        level,
                        order: r.order,
                        sym,
                    });
                }
            }
        }
        self.names.knowns = d.knowns.iter().map(|k| k.name.clone()).collect();
        self.names.gains = d.gains.iter().map(|k| k.name.clone()).collect();

        // Symbol ids.
        let states = self.names.states.clone();
        for s in &states {
            let id = self.sym(&s.sym);
            if s.measured {
                self.measured_ids.push(id);
            }
        }
        for u in self.names.inputs.clone() {
            let id = self.sym(&u);
            self.input_ids.push(id);
        }
        for e in self.names.est.clone() {
            let a = self.sym(&e.est);
            let t = self.sym(&e.theta);
            let z = self.sym(&e.z);
            self.est_ids.push(a);
            self.theta_ids.push(t);
            self.z_ids.push(z);
        }
        let refs = self.names.refs.clone();
        for r in &refs {
            let id = self.sym(&r.sym);
            let next = if r.level < r.order {
                refs.iter()
                    .find(|o| o.name == r.name && o.elem == r.elem && o.level == r.level + 1)
                    .map(|o| o.sym.clone())
            } else {
                None
            };
            let next = next.map(|n| self.sym(&n));
            self.ref_next.push((id, next));
        }
    }

    fn symbols_table(&self) -> Vec<(String, String)> {
        let mut v = Vec::new();
        for s in &self.names.states {
            v.push((
                s.sym.clone(),
                format!(
                    "{} state",
                    if s.measured { "measured" } else { "unmeasured" }
                ),
            ));
        }
        for u in &self.names.inputs {
            v.push((u.clone(), "input".into()));
        }
        for e in &self.names.est {
            v.push((
                e.est.clone(),
                format!("estimate {} + beta of {}", e.hat, e.theta),
            ));
            v.push((
                e.z.clone(),
                format!("off-manifold coordinate {} - {} + beta", e.hat, e.theta),
            ));
            if e.state_index.is_none() {
                v.push((e.theta.clone(), "unknown parameter (true value)".into()));
            }
        }
        for (a, m) in &self.names.uncertain {
            v.push((
                a.clone(),
                format!("uncertain constant (true value), nominal {m}"),
            ));
        }
        for r in &self.names.refs {
            v.push((
                r.sym.clone(),
                format!("reference {} (derivative {})", r.name, r.level),
            ));
        }
        v
    }

    // ------------------------------------------------------------ evaluation

    fn num(&mut self, v: f64) -> Id {
        self.cx.float(v)
    }

    fn lift_err<T>(&mut self, sp: Sp, r: Result<T, iandi_expr::ExprError>) -> Option<T> {
        match r {
            Ok(v) => Some(v),
            Err(e) => {
                self.err(sp, format!("{e}"));
                None
            }
        }
    }

    fn scalar(&mut self, e: &Expr, mode: Mode) -> Option<Id> {
        match self.eval(e, mode)? {
            Val::S(a) => Some(a),
            _ => {
                self.err(e.sp, "expected a scalar");
                None
            }
        }
    }

    fn map1(&mut self, v: Val, f: &mut dyn FnMut(&mut Self, Id) -> Option<Id>) -> Option<Val> {
        Some(match v {
            Val::S(a) => Val::S(f(self, a)?),
            Val::V(xs) => {
                let mut out = Vec::new();
                for x in xs {
                    out.push(f(self, x)?);
                }
                Val::V(out)
            }
            Val::M(m) => {
                let mut out = Vec::new();
                for row in m {
                    let mut r = Vec::new();
                    for x in row {
                        r.push(f(self, x)?);
                    }
                    out.push(r);
                }
                Val::M(out)
            }
        })
    }

    fn zip2(&mut self, a: Val, b: Val, sp: Sp, f: &dyn Fn(&mut Ctx, Id, Id) -> Id) -> Option<Val> {
        Some(match (a, b) {
            (Val::S(x), Val::S(y)) => Val::S(f(&mut self.cx, x, y)),
            (Val::V(x), Val::V(y)) if x.len() == y.len() => Val::V(
                x.iter()
                    .zip(&y)
                    .map(|(p, q)| f(&mut self.cx, *p, *q))
                    .collect(),
            ),
            (Val::M(x), Val::M(y)) if x.len() == y.len() && x[0].len() == y[0].len() => Val::M(
                x.iter()
                    .zip(&y)
                    .map(|(r, s)| {
                        r.iter()
                            .zip(s)
                            .map(|(p, q)| f(&mut self.cx, *p, *q))
                            .collect()
                    })
                    .collect(),
            ),
            _ => {
                self.err(sp, "shape mismatch");
                return None;
            }
        })
    }

    fn name_val(&mut self, n: &str, sp: Sp, mode: Mode) -> Option<Val> {
        let kind = self.c.kinds.get(n).cloned();
        let elems = |len: Option<usize>, f: &mut dyn FnMut(usize) -> String| -> Vec<String> {
            (0..len.unwrap_or(1)).map(f).collect()
        };
        let shaped = |this: &mut Self, len: Option<usize>, names: Vec<String>| -> Val {
            let ids: Vec<Id> = names.iter().map(|s| this.sym(s)).collect();
            match len {
                None => Val::S(ids[0]),
                Some(_) => Val::V(ids),
            }
        };
        Some(match kind {
            Some(Kind::State { measured, len }) => {
                if !measured && mode == Mode::Law {
                    // Unreachable after validation; the estimate is the only thing a law can read.
                    let names: Vec<String> = self
                        .names
                        .est
                        .iter()
                        .filter(|e| e.group == n)
                        .map(|e| e.est.clone())
                        .collect();
                    return Some(shaped(self, len, names));
                }
                let names = elems(len, &mut |i| elem_name(n, len, i));
                shaped(self, len, names)
            }
            Some(Kind::Input { len }) => {
                let names: Vec<String> = self
                    .names
                    .inputs
                    .iter()
                    .skip(self.input_offset(n))
                    .take(len.unwrap_or(1))
                    .cloned()
                    .collect();
                shaped(self, len, names)
            }
            Some(Kind::Unknown { len }) => {
                let names: Vec<String> = self
                    .names
                    .est
                    .iter()
                    .filter(|e| e.group == n)
                    .map(|e| {
                        if mode == Mode::Law {
                            e.est.clone()
                        } else {
                            e.theta.clone()
                        }
                    })
                    .collect();
                shaped(self, len, names)
            }
            Some(Kind::Uncertain { nominal }) => {
                let s = if mode == Mode::Law {
                    nominal
                } else {
                    n.to_string()
                };
                Val::S(self.sym(&s))
            }
            Some(Kind::Nominal) | Some(Kind::Known) | Some(Kind::Gain) => Val::S(self.sym(n)),
            Some(Kind::Reference { len, .. }) => self.ref_val(n, len, 0, sp)?,
            Some(Kind::Let) | Some(Kind::Manifold) => {
                if let Some(v) = self.let_override.get(n) {
                    return Some(v.clone());
                }
                let key = (n.to_string(), mode);
                let cacheable = self.let_override.is_empty();
                if let Some(v) = self.let_cache.get(&key).filter(|_| cacheable) {
                    return Some(v.clone());
                }
                let body = self
                    .d
                    .lets
                    .iter()
                    .chain(&self.d.manifolds)
                    .find(|l| l.name == n)
                    .map(|l| l.value.clone())?;
                let v = self.eval(&body, mode)?;
                if cacheable {
                    self.let_cache.insert(key, v.clone());
                }
                v
            }
            _ => {
                self.err(sp, format!("`{n}` cannot be used here"));
                return None;
            }
        })
    }

    fn input_offset(&self, n: &str) -> usize {
        let mut off = 0;
        for i in &self.d.inputs {
            if i.decl.name == n {
                return off;
            }
            off += i.decl.dim();
        }
        off
    }

    fn ref_val(&mut self, n: &str, len: Option<usize>, level: usize, sp: Sp) -> Option<Val> {
        let names: Vec<String> = self
            .names
            .refs
            .iter()
            .filter(|r| r.name == n && r.level == level)
            .map(|r| r.sym.clone())
            .collect();
        if names.is_empty() {
            self.err(
                sp,
                format!("derivative {level} of reference `{n}` is not declared"),
            );
            return None;
        }
        let ids: Vec<Id> = names.iter().map(|s| self.sym(s)).collect();
        Some(match len {
            None => Val::S(ids[0]),
            Some(_) => Val::V(ids),
        })
    }

    fn eval(&mut self, e: &Expr, mode: Mode) -> Option<Val> {
        match &e.kind {
            ExprKind::Int(i) => Some(Val::S(self.cx.int(*i))),
            ExprKind::Float(v, _) => Some(Val::S(self.num(*v))),
            ExprKind::Name(n) => self.name_val(n, e.sp, mode),
            ExprKind::Neg(a) => {
                let v = self.eval(a, mode)?;
                self.map1(v, &mut |s, x| Some(s.cx.neg(x)))
            }
            ExprKind::Cmp(..) => {
                self.err(e.sp, "comparison outside `ite`");
                None
            }
            ExprKind::Bin(op, a, b) => {
                let va = self.eval(a, mode)?;
                let vb = self.eval(b, mode)?;
                self.binop(*op, va, vb, e.sp, b)
            }
            ExprKind::Index(inner, i, isp) => match self.eval(inner, mode)? {
                Val::V(v) if *i < v.len() => Some(Val::S(v[*i])),
                Val::M(m) if *i < m.len() => Some(Val::V(m[*i].clone())),
                _ => {
                    self.err(*isp, "index out of range");
                    None
                }
            },
            ExprKind::List(items) => {
                let mut vals = Vec::new();
                for it in items {
                    vals.push(self.eval(it, mode)?);
                }
                if vals.iter().all(|v| matches!(v, Val::S(_))) {
                    Some(Val::V(vals.iter().map(|v| v.flat()[0]).collect()))
                } else {
                    let mut rows = Vec::new();
                    for v in vals {
                        match v {
                            Val::V(r) => rows.push(r),
                            _ => {
                                self.err(e.sp, "bad matrix literal");
                                return None;
                            }
                        }
                    }
                    Some(Val::M(rows))
                }
            }
            ExprKind::Call(f, nsp, args) => self.call(f, *nsp, args, e.sp, mode),
        }
    }

    fn binop(&mut self, op: BinOp, a: Val, b: Val, sp: Sp, bexpr: &Expr) -> Option<Val> {
        match op {
            BinOp::Add => self.zip2(a, b, sp, &|cx, x, y| cx.add(&[x, y])),
            BinOp::Sub => self.zip2(a, b, sp, &|cx, x, y| cx.sub(x, y)),
            BinOp::Mul => match (a, b) {
                (Val::S(x), v) | (v, Val::S(x)) => {
                    self.map1(v, &mut |s, y| Some(s.cx.mul(&[x, y])))
                }
                (Val::M(m), Val::V(v)) if m[0].len() == v.len() => {
                    let mut out = Vec::new();
                    for row in &m {
                        let terms: Vec<Id> = row
                            .iter()
                            .zip(&v)
                            .map(|(p, q)| self.cx.mul(&[*p, *q]))
                            .collect();
                        out.push(self.cx.add(&terms));
                    }
                    Some(Val::V(out))
                }
                (Val::M(m), Val::M(n)) if m[0].len() == n.len() => {
                    let mut out = Vec::new();
                    for row in &m {
                        let mut r = Vec::new();
                        for j in 0..n[0].len() {
                            let terms: Vec<Id> = row
                                .iter()
                                .enumerate()
                                .map(|(k, p)| self.cx.mul(&[*p, n[k][j]]))
                                .collect();
                            r.push(self.cx.add(&terms));
                        }
                        out.push(r);
                    }
                    Some(Val::M(out))
                }
                _ => {
                    self.err(sp, "shape mismatch in `*`");
                    None
                }
            },
            BinOp::Div => {
                let Val::S(den) = b else {
                    self.err(sp, "division by a non-scalar");
                    return None;
                };
                if self.cx.is_zero(den) {
                    self.err(bexpr.sp, "division by zero");
                    return None;
                }
                self.map1(a, &mut |s, x| {
                    let r = s.cx.div(x, den);
                    s.lift_err(bexpr.sp, r)
                })
            }
            BinOp::Pow => {
                let (Val::S(x), Val::S(y)) = (a, b) else {
                    self.err(sp, "`^` needs scalars");
                    return None;
                };
                Some(Val::S(self.power(x, y)))
            }
        }
    }

    fn power(&mut self, x: Id, y: Id) -> Id {
        if let Some(v) = self.cx.as_f64(y) {
            if v.fract() == 0.0 && v.abs() <= 64.0 {
                return self.cx.powi(x, v as i64);
            }
        }
        self.cx.pow(x, y)
    }

    fn scalar_args(&mut self, args: &[Expr], mode: Mode) -> Option<Vec<Id>> {
        let mut v = Vec::new();
        for a in args {
            v.push(self.scalar(a, mode)?);
        }
        Some(v)
    }

    fn call(&mut self, f: &str, nsp: Sp, args: &[Expr], sp: Sp, mode: Mode) -> Option<Val> {
        match f {
            "est" => {
                let ExprKind::Name(g) = &args[0].kind else {
                    return None;
                };
                let len = match self.c.kinds.get(g) {
                    Some(Kind::Unknown { len }) | Some(Kind::State { len, .. }) => *len,
                    _ => None,
                };
                let names: Vec<String> = self
                    .names
                    .est
                    .iter()
                    .filter(|e| e.group == *g)
                    .map(|e| e.est.clone())
                    .collect();
                let ids: Vec<Id> = names.iter().map(|s| self.sym(s)).collect();
                if ids.is_empty() {
                    return None;
                }
                Some(match len {
                    None => Val::S(ids[0]),
                    Some(_) => Val::V(ids),
                })
            }
            "der2" => {
                let ExprKind::Name(r) = &args[0].kind else {
                    return None;
                };
                let len = match self.c.kinds.get(r) {
                    Some(Kind::Reference { len, .. }) => *len,
                    _ => None,
                };
                self.ref_val(r, len, 2, args[0].sp)
            }
            "der" => {
                if let ExprKind::Name(r) = &args[0].kind {
                    if let Some(Kind::Reference { len, .. }) = self.c.kinds.get(r).cloned() {
                        return self.ref_val(r, len, 1, args[0].sp);
                    }
                }
                let v = self.eval(&args[0], mode)?;
                self.map1(v, &mut |s, x| s.time_derivative(x, nsp))
            }
            "diff" => {
                let v = self.eval(&args[0], mode)?;
                let x = self.scalar(&args[1], Mode::Plant)?;
                let j = self.measured_ids.iter().position(|m| *m == x);
                self.map1(v, &mut |s, e| Some(s.total_partial(e, x, j)))
            }
            "integrate" => {
                let (var, back) = self.integration_var(&args[1], mode)?;
                // w.r.t. a `let h`: evaluate the integrand with `h` kept atomic.
                let v = match back {
                    Some((_, atom)) => {
                        let ExprKind::Name(h) = &args[1].kind else {
                            return None;
                        };
                        let saved = self.let_override.insert(h.clone(), Val::S(atom));
                        let v = self.eval(&args[0], mode);
                        match saved {
                            Some(old) => self.let_override.insert(h.clone(), old),
                            None => self.let_override.remove(h),
                        };
                        v?
                    }
                    None => self.eval(&args[0], mode)?,
                };
                let out = self.map1(v, &mut |s, e| {
                    if let Some((body, _)) = back {
                        s.check_through(e, body, args[0].sp)?;
                    }
                    let r = s.cx.integrate(e, var);
                    s.lift_err(args[0].sp, r)
                })?;
                match back {
                    None => Some(out),
                    Some((body, atom)) => {
                        self.map1(out, &mut |s, e| Some(s.cx.subs(e, &[(atom, body)])))
                    }
                }
            }
            "dot" => match (self.eval(&args[0], mode)?, self.eval(&args[1], mode)?) {
                (Val::V(a), Val::V(b)) if a.len() == b.len() => {
                    let terms: Vec<Id> = a
                        .iter()
                        .zip(&b)
                        .map(|(p, q)| self.cx.mul(&[*p, *q]))
                        .collect();
                    Some(Val::S(self.cx.add(&terms)))
                }
                _ => {
                    self.err(sp, "`dot` shape mismatch");
                    None
                }
            },
            "norm" | "norm2" => {
                let Val::V(a) = self.eval(&args[0], mode)? else {
                    return None;
                };
                let terms: Vec<Id> = a.iter().map(|p| self.cx.powi(*p, 2)).collect();
                let s = self.cx.add(&terms);
                Some(Val::S(if f == "norm" { self.cx.sqrt(s) } else { s }))
            }
            "transpose" => match self.eval(&args[0], mode)? {
                Val::M(m) => Some(Val::M(
                    (0..m[0].len())
                        .map(|j| m.iter().map(|r| r[j]).collect())
                        .collect(),
                )),
                _ => None,
            },
            "rot" => {
                let a = self.scalar(&args[0], mode)?;
                let c = self.cx.cos(a);
                let s = self.cx.sin(a);
                let ms = self.cx.neg(s);
                Some(Val::M(vec![vec![c, ms], vec![s, c]]))
            }
            "skew" => {
                let Val::V(w) = self.eval(&args[0], mode)? else {
                    return None;
                };
                let z = self.cx.int(0);
                let n: Vec<Id> = w.iter().map(|x| self.cx.neg(*x)).collect();
                Some(Val::M(vec![
                    vec![z, n[2], w[1]],
                    vec![w[2], z, n[0]],
                    vec![n[1], w[0], z],
                ]))
            }
            "eye" => {
                let ExprKind::Int(n) = args[0].kind else {
                    return None;
                };
                let n = n as usize;
                let (o, z) = (self.cx.int(1), self.cx.int(0));
                Some(Val::M(
                    (0..n)
                        .map(|i| (0..n).map(|j| if i == j { o } else { z }).collect())
                        .collect(),
                ))
            }
            "ite" => {
                let ExprKind::Cmp(op, a, b) = &args[0].kind else {
                    return None;
                };
                let a = self.scalar(a, mode)?;
                let b = self.scalar(b, mode)?;
                let t = self.eval(&args[1], mode)?;
                let el = self.eval(&args[2], mode)?;
                let cmp = match op {
                    CmpOp::Lt => Cmp::Lt,
                    CmpOp::Le => Cmp::Le,
                    CmpOp::Gt => Cmp::Gt,
                    CmpOp::Ge => Cmp::Ge,
                };
                self.zip2(t, el, sp, &|cx, x, y| cx.ite(cmp, a, b, x, y))
            }
            _ => {
                let a = self.scalar_args(args, mode)?;
                let cx = &mut self.cx;
                let r = match f {
                    "sqrt" => cx.sqrt(a[0]),
                    "exp" => cx.exp(a[0]),
                    "ln" => cx.ln(a[0]),
                    "sin" => cx.sin(a[0]),
                    "cos" => cx.cos(a[0]),
                    "tan" => cx.tan(a[0]),
                    "atan" => cx.atan(a[0]),
                    "asin" => cx.asin(a[0]),
                    "acos" => cx.acos(a[0]),
                    "tanh" => cx.tanh(a[0]),
                    "abs" => cx.abs(a[0]),
                    "sign" => cx.sign(a[0]),
                    "atan2" => cx.atan2(a[0], a[1]),
                    "min" => cx.min(a[0], a[1]),
                    "max" => cx.max(a[0], a[1]),
                    "sat" => cx.sat(a[0], a[1], a[2]),
                    "pow" => {
                        let (x, y) = (a[0], a[1]);
                        return Some(Val::S(self.power(x, y)));
                    }
                    _ => {
                        self.err(nsp, format!("unknown function `{f}`"));
                        return None;
                    }
                };
                Some(Val::S(r))
            }
        }
    }

    /// The integration variable: a measured state symbol, or a scalar `let`
    /// (then `Some((body, atom))`: integrate w.r.t. an atom standing for the body).
    #[allow(clippy::type_complexity)]
    fn integration_var(&mut self, e: &Expr, mode: Mode) -> Option<(Id, Option<(Id, Id)>)> {
        if let ExprKind::Name(n) = &e.kind {
            if matches!(self.c.kinds.get(n), Some(Kind::Let)) {
                let body = self.scalar(e, mode)?;
                let atom = self.sym(&format!("__let_{n}"));
                return Some((atom, Some((body, atom))));
            }
        }
        Some((self.scalar(e, Mode::Plant)?, None))
    }

    /// `integrate(e, h)`: `e` (with `h` atomic) must not depend on the states of `h`.
    fn check_through(&mut self, e: Id, body: Id, sp: Sp) -> Option<()> {
        for y in self.measured_ids.clone() {
            if self.cx.depends_on(body, y) && self.cx.depends_on(e, y) {
                let name = self.cx.symbol_name(y).unwrap_or("x").to_string();
                self.err(sp, format!("the integrand depends on `{name}` other than through the integration variable; integrate(e, h) needs e written in terms of h"));
                return None;
            }
        }
        Some(())
    }

    /// ∂e/∂x + Σ_i ∂e/∂E_i · ∂β_i/∂x (j: index of x among the measured states).
    fn total_partial(&mut self, e: Id, x: Id, j: Option<usize>) -> Id {
        let mut terms = vec![self.cx.diff(e, x)];
        if let (Some(j), false) = (j, self.dbeta.is_empty()) {
            for i in 0..self.est_ids.len() {
                let de = self.cx.diff(e, self.est_ids[i]);
                if !self.cx.is_zero(de) {
                    let t = self.cx.mul(&[de, self.dbeta[i][j]]);
                    terms.push(t);
                }
            }
        }
        self.cx.add(&terms)
    }

    /// der(e) = ∂e/∂y · f_y(E)|nom + ∂e/∂E · Ė + ∂e/∂r · ṙ.
    fn time_derivative(&mut self, e: Id, sp: Sp) -> Option<Id> {
        let mut terms = Vec::new();
        for (j, y) in self.measured_ids.clone().into_iter().enumerate() {
            let d = self.cx.diff(e, y);
            if !self.cx.is_zero(d) {
                terms.push(self.cx.mul(&[d, self.fy_est[j]]));
            }
        }
        let edot = self.edot.clone().unwrap_or_default();
        for (i, ei) in self.est_ids.clone().into_iter().enumerate() {
            let d = self.cx.diff(e, ei);
            if !self.cx.is_zero(d) {
                let Some(ed) = edot.get(i).copied() else {
                    self.err(sp, "der() of an estimate is not available here");
                    return None;
                };
                terms.push(self.cx.mul(&[d, ed]));
            }
        }
        for (r, next) in self.ref_next.clone() {
            let d = self.cx.diff(e, r);
            if !self.cx.is_zero(d) {
                match next {
                    Some(n) => terms.push(self.cx.mul(&[d, n])),
                    None => {
                        let name = self.cx.symbol_name(r).unwrap_or("?").to_string();
                        self.err(sp, format!("der() needs the derivative of `{name}`, which is beyond the declared reference order"));
                        return None;
                    }
                }
            }
        }
        for u in self.input_ids.clone() {
            if self.cx.depends_on(e, u) {
                let name = self.cx.symbol_name(u).unwrap_or("u").to_string();
                self.err(sp, format!("der() of an expression that depends on input `{name}` would need its derivative"));
                return None;
            }
        }
        Some(self.cx.add(&terms))
    }

    // ------------------------------------------------------------ the construction

    fn run(&mut self) -> Option<Derived> {
        self.name_symbols();
        let d = self.d;
        let n = self.names.states.len();
        let q = self.names.est.len();

        // Plant (true) in state order.
        let mut plant: Vec<Option<Id>> = vec![None; n];
        for eq in &d.plant {
            let Some(v) = self.eval(&eq.rhs, Mode::Plant) else {
                continue;
            };
            let idxs: Vec<usize> = self
                .names
                .states
                .iter()
                .enumerate()
                .filter(|(_, s)| s.decl == eq.state && eq.index.is_none_or(|i| i == s.elem))
                .map(|(k, _)| k)
                .collect();
            for (k, id) in idxs.into_iter().zip(v.flat()) {
                plant[k] = Some(id);
            }
        }
        if !self.errors.is_empty() {
            return None;
        }
        let plant: Vec<Id> = plant.into_iter().collect::<Option<_>>()?;

        // Substitutions θ → E, uncertain → nominal; θ → E − z.
        let mut to_est: Vec<(Id, Id)> = self
            .theta_ids
            .iter()
            .copied()
            .zip(self.est_ids.iter().copied())
            .collect();
        for (a, m) in self.names.uncertain.clone() {
            let (a, m) = (self.sym(&a), self.sym(&m));
            to_est.push((a, m));
        }
        let mut to_err = Vec::new();
        for i in 0..q {
            let ez = self.cx.sub(self.est_ids[i], self.z_ids[i]);
            to_err.push((self.theta_ids[i], ez));
        }
        let measured: Vec<usize> = (0..n).filter(|k| self.names.states[*k].measured).collect();
        let fy_true: Vec<Id> = measured.iter().map(|k| plant[*k]).collect();
        self.fy_est = fy_true.iter().map(|f| self.cx.subs(*f, &to_est)).collect();
        let g_true: Vec<Id> = (0..q)
            .map(|i| match self.names.est[i].state_index {
                Some(k) => plant[k],
                None => self.cx.int(0),
            })
            .collect();
        let g_est: Vec<Id> = g_true.iter().map(|g| self.cx.subs(*g, &to_est)).collect();

        // β and its partials.
        let mut beta: Vec<Id> = vec![self.cx.int(0); q];
        for b in &d.betas {
            let Some(v) = self.eval(&b.value, Mode::Law) else {
                continue;
            };
            let offs: Vec<usize> = (0..q)
                .filter(|i| self.names.est[*i].group == b.name)
                .collect();
            for (i, id) in offs.into_iter().zip(v.flat()) {
                beta[i] = id;
            }
        }
        if !self.errors.is_empty() {
            return None;
        }
        self.dbeta = beta
            .iter()
            .map(|b| {
                self.measured_ids
                    .clone()
                    .iter()
                    .map(|y| self.cx.diff(*b, *y))
                    .collect()
            })
            .collect();
        let mut rdot_terms = Vec::new();
        for b in beta.clone() {
            let mut terms = Vec::new();
            for (r, next) in self.ref_next.clone() {
                let dr = self.cx.diff(b, r);
                if !self.cx.is_zero(dr) {
                    if let Some(nx) = next {
                        terms.push(self.cx.mul(&[dr, nx]));
                    }
                }
            }
            rdot_terms.push(self.cx.add(&terms));
        }
        self.beta = Some(beta.clone());

        // ∂β/∂y · f_y
        let dbf = |this: &mut Self, f: &[Id]| -> Vec<Id> {
            (0..q)
                .map(|i| {
                    let terms: Vec<Id> = (0..f.len())
                        .map(|j| this.cx.mul(&[this.dbeta[i][j], f[j]]))
                        .collect();
                    this.cx.add(&terms)
                })
                .collect()
        };
        let dbf_est = dbf(self, &self.fy_est.clone());
        let dbf_true = dbf(self, &fy_true);

        // Update law.
        let mut w: Vec<Id> = (0..q)
            .map(|i| {
                let t = self.cx.sub(g_est[i], dbf_est[i]);
                self.cx.sub(t, rdot_terms[i])
            })
            .collect();
        let generic_w = d.updates.is_empty();
        for up in &d.updates {
            let Some(v) = self.eval(&up.value, Mode::Law) else {
                continue;
            };
            let offs: Vec<usize> = (0..q)
                .filter(|i| self.names.est[*i].group == up.name)
                .collect();
            for (i, id) in offs.into_iter().zip(v.flat()) {
                w[i] = id;
            }
        }
        // Ė as the controller computes it.
        let edot: Vec<Id> = if generic_w {
            g_est.clone()
        } else {
            (0..q)
                .map(|i| self.cx.add(&[w[i], dbf_est[i], rdot_terms[i]]))
                .collect()
        };
        self.edot = Some(edot);

        // Manifolds.
        let mut manifolds = Vec::new();
        for m in &d.manifolds {
            if let Some(v) = self.name_val(&m.name, m.sp, Mode::Law) {
                manifolds.push((m.name.clone(), v.flat()));
            }
        }
        if !self.errors.is_empty() {
            return None;
        }

        // Control laws.
        let mut control: Vec<Option<Id>> = vec![None; self.input_ids.len()];
        let mut bounds_out: Vec<Option<(Id, Id)>> = vec![None; self.input_ids.len()];
        for c in &d.controls {
            let off = self.input_offset(&c.input);
            let dim = d
                .inputs
                .iter()
                .find(|i| i.decl.name == c.input)
                .map(|i| i.decl.dim())
                .unwrap_or(1);
            let us: Vec<Id> = self.input_ids[off..off + dim].to_vec();
            let law: Option<Vec<Id>> = match &c.law {
                ControlLaw::Closed(e) => self.eval(e, Mode::Law).map(|v| v.flat()),
                ControlLaw::Solving { lhs, rhs } => self.solve(c, lhs, rhs, &us),
            };
            let Some(mut law) = law else { continue };
            for l in law.iter_mut() {
                *l = self.cx.subs(*l, &self.u_subs.clone());
            }
            for (k, l) in law.iter().enumerate() {
                for u in self.input_ids.clone() {
                    if self.cx.depends_on(*l, u) {
                        let name = self.cx.symbol_name(u).unwrap_or("u").to_string();
                        self.err(c.sp, format!("the control law for `{}` depends on input `{name}` (through der()); use `control {} solving ...` for an implicit law", c.input, c.input));
                        break;
                    }
                }
                let _ = k;
            }
            // Bounds.
            let bounds = d
                .inputs
                .iter()
                .find(|i| i.decl.name == c.input)
                .and_then(|i| i.bounds.clone());
            if let Some((lo, hi)) = bounds {
                let (Some(lo), Some(hi)) =
                    (self.scalar(&lo, Mode::Law), self.scalar(&hi, Mode::Law))
                else {
                    continue;
                };
                for l in law.iter_mut() {
                    // Already saturated to the same bounds (the law wrote `sat(.., lo, hi)`)?
                    let same = matches!(self.cx.node(*l), iandi_expr::Node::Func { func: iandi_expr::Func::Sat, args } if args.len() == 3 && args[1] == lo && args[2] == hi);
                    if !same {
                        *l = self.cx.sat(*l, lo, hi);
                    }
                }
                for k in 0..dim {
                    bounds_out[off + k] = Some((lo, hi));
                }
            }
            for (k, l) in law.iter().enumerate() {
                control[off + k] = Some(*l);
                self.u_subs.push((us[k], *l));
            }
        }
        if !self.errors.is_empty() {
            return None;
        }
        let control: Vec<Id> = control.into_iter().collect::<Option<_>>()?;
        let u_subs = self.u_subs.clone();

        // Outputs.
        let mut outputs = Vec::new();
        for o in &d.outputs {
            if let Some(v) = self.eval(&o.value, Mode::Law) {
                outputs.push((o.name.clone(), v.flat()));
            }
        }
        if !self.errors.is_empty() {
            return None;
        }

        // Off-manifold dynamics.
        let zdot: Vec<Id> = (0..q)
            .map(|i| {
                let t = self.cx.sub(w[i], g_true[i]);
                let t = self.cx.add(&[t, dbf_true[i], rdot_terms[i]]);
                let t = self.cx.subs(t, &to_err);
                shortest(&mut self.cx, t)
            })
            .collect();
        let w: Vec<Id> = w.iter().map(|x| shortest(&mut self.cx, *x)).collect();

        let mut laws: Vec<Law> = Vec::new();
        let mut push = |name: String, what: &str, id: Id| {
            laws.push(Law {
                name,
                what: what.to_string(),
                id,
            })
        };
        for (k, f) in plant.iter().enumerate() {
            push(
                format!("f[{k}]"),
                "design model f(x, u, theta) (true parameters)",
                *f,
            );
        }
        for (i, b) in beta.iter().enumerate() {
            push(
                format!("beta[{i}]"),
                "beta (estimate = theta_hat + beta)",
                *b,
            );
        }
        for i in 0..q {
            for j in 0..self.measured_ids.len() {
                push(
                    format!("dbeta_dy[{i}][{j}]"),
                    "partial derivative of beta w.r.t. the measured state",
                    self.dbeta[i][j],
                );
            }
        }
        let show = shortest;
        for i in 0..q {
            push(
                format!("w[{i}]"),
                "update law w = d/dt theta_hat (u as argument)",
                w[i],
            );
        }
        let atoms = self.let_atoms();
        for i in 0..q {
            let s = self.readable(w[i], &u_subs, &atoms);
            push(
                format!("w_closed[{i}]"),
                "update law with the control law substituted",
                s,
            );
        }
        for i in 0..q {
            let s = show(&mut self.cx, zdot[i]);
            push(
                format!("zdot[{i}]"),
                "off-manifold dynamics dz/dt (theta = estimate - z)",
                s,
            );
        }
        for i in 0..q {
            let s = self.readable(zdot[i], &u_subs, &atoms);
            push(
                format!("zdot_closed[{i}]"),
                "off-manifold dynamics with the control law substituted",
                s,
            );
        }
        for (name, vals) in &manifolds {
            for (k, v) in vals.iter().enumerate() {
                let s = self.cx.simplify(*v);
                push(format!("{name}[{k}]"), "manifold coordinate", s);
            }
        }
        for (j, u) in control.iter().enumerate() {
            let s = self.cx.simplify(*u);
            push(format!("u[{j}]"), "control law", s);
        }
        for (name, vals) in &outputs {
            for (k, v) in vals.iter().enumerate() {
                push(format!("{name}[{k}]"), "output", *v);
            }
        }

        // ζ̇ remainder: Σ_j tot∂ζ/∂y_j (f_y(θ) − f_y(E)|nom), θ = E − z, u substituted.
        let mut remainders = Vec::new();
        for (name, vals) in &manifolds {
            for (k, v) in vals.iter().enumerate() {
                let mut terms = Vec::new();
                for j in 0..self.measured_ids.len() {
                    let y = self.measured_ids[j];
                    let tp = self.total_partial(*v, y, Some(j));
                    let tp = self.cx.simplify(tp);
                    let df = self.cx.sub(fy_true[j], self.fy_est[j]);
                    let df = self.cx.subs(df, &to_err);
                    let df = self.cx.subs(df, &u_subs);
                    let df = show(&mut self.cx, df);
                    if !self.cx.is_zero(df) {
                        terms.push(self.cx.mul(&[tp, df]));
                    }
                }
                let r = self.cx.add(&terms);
                remainders.push((format!("{name}_remainder[{k}]"), r));
            }
        }
        for (name, r) in remainders {
            laws.push(Law {
                name,
                what: "true d/dt of the manifold minus der() (perturbation, in z)".into(),
                id: r,
            });
        }

        // Invariance and structure.
        let invariance = self.invariance(&zdot)?;
        let (structure, a) = self.structure(&zdot);
        for (i, row) in a.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                laws.push(Law {
                    name: format!("A[{i}][{j}]"),
                    what: "zdot = A z".into(),
                    id: *x,
                });
            }
        }

        let mut symbols = self.symbols_table();
        for (body, _, sym) in &atoms {
            let used = laws.iter().any(|l| {
                let a = self.syms.get(sym).copied();
                a.is_some_and(|a| self.cx.depends_on(l.id, a))
            });
            if used {
                symbols.push((sym.clone(), format!("let: {}", self.cx.to_text(*body))));
            }
        }
        Some(Derived {
            cx: std::mem::replace(&mut self.cx, Ctx::new()),
            names: self.names.clone(),
            plant,
            beta,
            w,
            zdot,
            control,
            manifolds,
            outputs,
            bounds: bounds_out,
            laws,
            lets: atoms.iter().map(|(b, _, n)| (n.clone(), *b)).collect(),
            symbols,
            invariance,
            structure,
        })
    }

    /// `(body, atom)` pairs for the entries of every `let` (as the controller sees
    /// it), so that readable derivation texts keep `s_0` instead of its expansion.
    fn let_atoms(&mut self) -> Vec<(Id, Id, String)> {
        let mut out = Vec::new();
        let lets: Vec<String> = self.d.lets.iter().map(|l| l.name.clone()).collect();
        for name in lets {
            let Some(v) = self.let_cache.get(&(name.clone(), Mode::Law)).cloned() else {
                continue;
            };
            let entries: Vec<(String, Id)> = match &v {
                Val::S(a) => vec![(name.clone(), *a)],
                Val::V(xs) => xs
                    .iter()
                    .enumerate()
                    .map(|(i, a)| (format!("{name}_{i}"), *a))
                    .collect(),
                Val::M(m) => {
                    let mut v = Vec::new();
                    for (i, r) in m.iter().enumerate() {
                        for (j, a) in r.iter().enumerate() {
                            v.push((format!("{name}_{i}_{j}"), *a));
                        }
                    }
                    v
                }
            };
            for (sym, body) in entries {
                let trivial = self.cx.symbol_name(body).is_some() || self.cx.as_f64(body).is_some();
                if trivial || self.syms.contains_key(&sym) || self.c.kinds.contains_key(&sym) {
                    continue;
                }
                let atom = self.sym(&sym);
                out.push((body, atom, sym));
            }
        }
        out
    }

    /// A readable form for the derivation text: control law substituted, `let`
    /// entries kept as atoms, the shortest of plain / expanded / trigonometric
    /// simplification.
    fn readable(&mut self, e: Id, u_subs: &[(Id, Id)], atoms: &[(Id, Id, String)]) -> Id {
        let e = self.cx.subs(e, u_subs);
        let plain = shortest(&mut self.cx, e);
        let pairs: Vec<(Id, Id)> = atoms.iter().map(|(b, a, _)| (*b, *a)).collect();
        let mut cands = vec![plain];
        if !pairs.is_empty() {
            let at = self.cx.subs(e, &pairs);
            let at = shortest(&mut self.cx, at);
            let used = atoms.iter().any(|(_, a, _)| self.cx.depends_on(at, *a));
            if used {
                cands.push(at);
            }
        }
        let n = cands.len();
        for k in 0..n {
            let t = self.cx.trig_simplify(cands[k]);
            cands.push(t);
        }
        let mut best = cands[0];
        for c in cands {
            if self.cx.to_text(c).len() < self.cx.to_text(best).len() {
                best = c;
            }
        }
        best
    }

    /// `control u solving lhs = rhs`: lhs − rhs must be affine in u.
    fn solve(&mut self, c: &Control, lhs: &Expr, rhs: &Expr, us: &[Id]) -> Option<Vec<Id>> {
        let l = self.eval(lhs, Mode::Law)?.flat();
        let r = self.eval(rhs, Mode::Law)?.flat();
        let subs = self.u_subs.clone();
        let res: Vec<Id> = l
            .iter()
            .zip(&r)
            .map(|(a, b)| {
                let x = self.cx.sub(*a, *b);
                self.cx.subs(x, &subs)
            })
            .collect();
        let m = us.len();
        if res.len() != m {
            self.err(
                lhs.sp,
                format!(
                    "solving for `{}` needs {m} equation(s), found {}",
                    c.input,
                    res.len()
                ),
            );
            return None;
        }
        if m > 3 {
            self.err(
                c.sp,
                "solving is supported for inputs of dimension at most 3",
            );
            return None;
        }
        let sp = lhs.sp.to(rhs.sp);
        let mut bmat = vec![vec![self.cx.int(0); m]; m];
        let mut rest = Vec::new();
        for (i, e) in res.iter().enumerate() {
            let e = *e;
            for (j, u) in us.iter().enumerate() {
                let uname = self.cx.symbol_name(*u).unwrap_or("u").to_string();
                match self.cx.degree(e, *u) {
                    None => {
                        self.err(sp, format!("`solving` for `{}`: the equation is not affine in `{uname}` (it appears inside a non-polynomial function such as sin, abs or a division); it must read a(x) + b(x)·{uname} = 0", c.input));
                        return None;
                    }
                    Some(dg) if dg > 1 => {
                        self.err(sp, format!("`{uname}` enters with degree {dg}; `solving` needs an input that enters affinely (degree 1)"));
                        return None;
                    }
                    _ => {}
                }
                bmat[i][j] = self.cx.coeff(e, *u, 1);
                for u2 in us {
                    if self.cx.depends_on(bmat[i][j], *u2) {
                        self.err(
                            sp,
                            format!(
                                "the coefficient of `{uname}` depends on the inputs: not affine"
                            ),
                        );
                        return None;
                    }
                }
            }
            let zero: Vec<(Id, Id)> = us.iter().map(|u| (*u, self.cx.int(0))).collect();
            let r0 = self.cx.subs(res[i], &zero);
            rest.push(self.cx.simplify(r0));
        }
        // Input appears at all?
        for (j, u) in us.iter().enumerate() {
            if res.iter().all(|e| !self.cx.depends_on(*e, *u)) {
                let uname = self.cx.symbol_name(*u).unwrap_or("u").to_string();
                let lt = self.cx.to_text(
                    l.get(j.min(l.len().saturating_sub(1)))
                        .copied()
                        .unwrap_or(res[0]),
                );
                self.err(sp, format!("input `{uname}` does not appear in this equation (its left side evaluates to `{lt}`): nothing to solve for; the input does not reach this derivative (relative degree > 1?)"));
                return None;
            }
            let _ = j;
        }
        let det = self.det(&bmat);
        let det_s = self.cx.simplify(det);
        if self.cx.is_zero(det_s) || self.numerically_zero(det_s) {
            let uname = self.cx.symbol_name(us[0]).unwrap_or("u").to_string();
            self.err(sp, format!("the coefficient of `{uname}` in der(..) - target is identically zero: the input cannot be solved for"));
            return None;
        }
        // u = −B⁻¹ rest (Cramer).
        let mut out = Vec::new();
        for j in 0..m {
            let mut bj = bmat.clone();
            for i in 0..m {
                bj[i][j] = self.cx.neg(rest[i]);
            }
            let dj = self.det(&bj);
            let r = self.cx.div(dj, det_s);
            let r = self.lift_err(sp, r)?;
            out.push(self.cx.simplify(r));
        }
        Some(out)
    }

    fn det(&mut self, b: &[Vec<Id>]) -> Id {
        match b.len() {
            1 => b[0][0],
            2 => {
                let p = self.cx.mul(&[b[0][0], b[1][1]]);
                let q = self.cx.mul(&[b[0][1], b[1][0]]);
                self.cx.sub(p, q)
            }
            _ => {
                let mut terms = Vec::new();
                for j in 0..3 {
                    let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
                    let p = self.cx.mul(&[b[1][j1], b[2][j2]]);
                    let q = self.cx.mul(&[b[1][j2], b[2][j1]]);
                    let minor = self.cx.sub(p, q);
                    terms.push(self.cx.mul(&[b[0][j], minor]));
                }
                self.cx.add(&terms)
            }
        }
    }

    /// Random environment for the numeric checks: states, estimates, z, inputs and
    /// references uniform in [-1.5, 1.5]; gains, knowns, nominals at their defaults
    /// times a factor in [0.5, 1.5]; uncertain constants at their nominal values.
    fn sample_env(&self, rng: &mut Rng) -> BTreeMap<String, f64> {
        let mut env = BTreeMap::new();
        for (name, _) in self.syms.iter() {
            env.insert(name.clone(), rng.sym(1.5));
        }
        // Constants near their defaults (same sign and scale, factor in [0.5, 1.5]):
        // an identity must not hold only because of one particular gain value.
        for k in self.d.knowns.iter().chain(&self.d.gains) {
            let f = 1.0 + 0.5 * rng.sym(1.0);
            env.insert(k.name.clone(), f * const_value(&k.value).unwrap_or(1.0));
        }
        for u in &self.d.uncertain {
            let f = 1.0 + 0.5 * rng.sym(1.0);
            let v = f * const_value(&u.value).unwrap_or(1.0);
            env.insert(u.nominal.clone(), v);
            env.insert(u.name.clone(), v);
        }
        env
    }

    fn eval_at(&self, e: Id, env: &BTreeMap<String, f64>) -> Option<f64> {
        self.cx
            .eval(e, &|n: &str| env.get(n).copied())
            .ok()
            .filter(|v| v.is_finite())
    }

    fn numerically_zero(&self, e: Id) -> bool {
        let mut rng = Rng::new(0x5eed_1234);
        let mut valid = 0;
        for _ in 0..400 {
            let env = self.sample_env(&mut rng);
            if let Some(v) = self.eval_at(e, &env) {
                valid += 1;
                if v.abs() > 1e-9 {
                    return false;
                }
            }
        }
        valid > 0
    }

    fn invariance(&mut self, zdot: &[Id]) -> Option<String> {
        let mut at_zero: Vec<(Id, Id)> = self.z_ids.iter().map(|z| (*z, self.cx.int(0))).collect();
        for (a, m) in self.names.uncertain.clone() {
            let (a, m) = (self.sym(&a), self.sym(&m));
            at_zero.push((a, m));
        }
        let mut residual = Vec::new();
        for zd in zdot {
            let r = self.cx.subs(*zd, &at_zero);
            // The closed loop: u by its law (a hand-written `update` may rely on it).
            let r = self.cx.subs(r, &self.u_subs.clone());
            let r = self.cx.simplify(r);
            let x = self.cx.expand(r);
            let x = self.cx.simplify(x);
            residual.push(x);
        }
        if residual.iter().all(|r| self.cx.is_zero(*r)) {
            return Some("symbolic: zdot simplifies to 0 at z = 0 (nominal values exact, control law substituted)".into());
        }
        let mut rng = Rng::new(0x1a1d_0001);
        let mut valid = 0usize;
        let mut tries = 0;
        while valid < 200 && tries < 2000 {
            tries += 1;
            let env = self.sample_env(&mut rng);
            let vals: Option<Vec<f64>> = residual.iter().map(|r| self.eval_at(*r, &env)).collect();
            let Some(vals) = vals else { continue };
            valid += 1;
            for (i, v) in vals.iter().enumerate() {
                let scale = 1.0 + self.eval_at(zdot[i], &env).unwrap_or(0.0).abs();
                if v.abs() > 1e-8 * scale {
                    let txt = self.cx.to_text(residual[i]);
                    let sp = self
                        .d
                        .betas
                        .first()
                        .map(|b| b.sp)
                        .or(self.d.name.as_ref().map(|n| Sp::one(n.1)))
                        .unwrap_or(Sp::one(proc_macro2::Span::call_site()));
                    let sp = self.d.updates.first().map(|u| u.sp).unwrap_or(sp);
                    self.err(
                        sp,
                        format!(
                            "the manifold z = 0 is not invariant: zdot[{i}] at z = 0 (nominal values exact, control law substituted) is `{txt}`, which is {v:.3e} at a random test point, not 0; check the update law, beta and the plant"
                        ),
                    );
                    return None;
                }
            }
        }
        if valid == 0 {
            return Some("not checked: no test point where zdot is finite".into());
        }
        Some(format!(
            "numeric: the simplifier did not reduce zdot at z = 0 to 0; it vanished (|value| <= 1e-8) at {valid} deterministic random points"
        ))
    }

    fn structure(&mut self, zdot: &[Id]) -> (String, Vec<Vec<Id>>) {
        let q = zdot.len();
        if q == 0 {
            return ("no estimated quantities".into(), vec![]);
        }
        let mut a = vec![vec![self.cx.int(0); q]; q];
        for i in 0..q {
            let e = self.cx.expand(zdot[i]);
            for j in 0..q {
                match self.cx.degree(e, self.z_ids[j]) {
                    Some(0) | Some(1) => {}
                    _ => return ("zdot is not linear in z".into(), vec![]),
                }
                let c = self.cx.coeff(e, self.z_ids[j], 1);
                let c = self.cx.simplify(c);
                for zk in self.z_ids.clone() {
                    if self.cx.depends_on(c, zk) {
                        return (
                            "zdot is not linear in z (products of z entries)".into(),
                            vec![],
                        );
                    }
                }
                a[i][j] = c;
            }
        }
        let mut sym_symbolic = true;
        let mut sym_numeric = true;
        let mut rng = Rng::new(0xa5a5_0042);
        let envs: Vec<BTreeMap<String, f64>> = (0..STRUCTURE_POINTS)
            .map(|_| self.sample_env(&mut rng))
            .collect();
        for i in 0..q {
            for j in (i + 1)..q {
                let d = self.cx.sub(a[i][j], a[j][i]);
                let d = self.cx.simplify(d);
                if !self.cx.is_zero(d) {
                    sym_symbolic = false;
                    for env in &envs {
                        if let Some(v) = self.eval_at(d, env) {
                            if v.abs()
                                > 1e-9 * (1.0 + self.eval_at(a[i][j], env).unwrap_or(0.0).abs())
                            {
                                sym_numeric = false;
                            }
                        }
                    }
                }
            }
        }
        let mut s = String::from("zdot = A z (linear in z)");
        if !(sym_symbolic || sym_numeric) {
            s.push_str("; A is not symmetric");
            return (s, a);
        }
        s.push_str(if sym_symbolic {
            "; A is symmetric (symbolic)"
        } else {
            "; A is symmetric (numerically, at deterministic random points)"
        });
        // Definiteness and rank one, numerically.
        let mut nsd = true;
        let mut rank_one = true;
        let mut valid = 0;
        for env in &envs {
            let m: Option<Vec<Vec<f64>>> = a
                .iter()
                .map(|row| row.iter().map(|x| self.eval_at(*x, env)).collect())
                .collect();
            let Some(m) = m else { continue };
            valid += 1;
            let ev = jacobi_eigenvalues(&m);
            let scale = ev.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1e-300);
            if ev.iter().any(|v| *v > 1e-9 * scale) {
                nsd = false;
            }
            let big = ev.iter().filter(|v| v.abs() > 1e-9 * scale).count();
            if big > 1 {
                rank_one = false;
            }
        }
        if valid > 0 && nsd {
            s.push_str(&format!(
                "; negative semidefinite (numerically, eigenvalues at {valid} points)"
            ));
            if rank_one {
                match self.rank_one_symbolic(&a) {
                    Some(k) => {
                        let akk = self.cx.to_text(a[k][k]);
                        s.push_str(&format!(
                            "; rank one (symbolic): A = A[:,{k}] A[{k},:] / A[{k}][{k}] with A[{k}][{k}] = {akk}, i.e. A = -c v v^T"
                        ));
                    }
                    None => s.push_str("; rank one (numerically): A = -c v v^T"),
                }
            }
        } else if valid > 0 {
            s.push_str("; not negative semidefinite everywhere (numerically)");
        }
        (s, a)
    }
}

impl Eng<'_> {
    /// A symmetric A is rank one iff A_ij A_kk = A_ik A_kj for a nonzero pivot A_kk;
    /// returns the pivot when the simplifier proves every identity.
    fn rank_one_symbolic(&mut self, a: &[Vec<Id>]) -> Option<usize> {
        let q = a.len();
        let k = (0..q).find(|k| !self.cx.is_zero(a[*k][*k]))?;
        for i in 0..q {
            for j in i..q {
                let p = self.cx.mul(&[a[i][j], a[k][k]]);
                let r = self.cx.mul(&[a[i][k], a[k][j]]);
                let d = self.cx.sub(p, r);
                if self.cx.is_zero(d) {
                    continue;
                }
                let d = self.cx.expand(d);
                let d = self.cx.simplify(d);
                if !self.cx.is_zero(d) {
                    return None;
                }
            }
        }
        Some(k)
    }
}

/// The shorter (as text) of `simplify(e)` and `simplify(expand(simplify(e)))`:
/// expansion cancels terms (Example 1's w = γkx³) but can also blow a product up.
pub fn shortest(cx: &mut Ctx, e: Id) -> Id {
    let e = cx.simplify(e);
    let x = cx.expand(e);
    let x = cx.simplify(x);
    if cx.to_text(x).len() <= cx.to_text(e).len() {
        x
    } else {
        e
    }
}

/// Eigenvalues of a small symmetric matrix (cyclic Jacobi).
pub fn jacobi_eigenvalues(m: &[Vec<f64>]) -> Vec<f64> {
    let n = m.len();
    let mut a: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| 0.5 * (m[i][j] + m[j][i])).collect())
        .collect();
    for _ in 0..60 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |j| *j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        if off < 1e-30 {
            break;
        }
        for p in 0..n {
            for q in (p + 1)..n {
                if a[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
            }
        }
    }
    (0..n).map(|i| a[i][i]).collect()
}
