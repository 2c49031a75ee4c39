//! Lowering the AST to `iandi-expr` expressions (plant and law modes), the
//! builtin calls, total partials and time derivatives.

use super::*;
use crate::builtin::{power, Builtin};
use crate::naming::let_atom_name;

impl Eng<'_> {
    // ------------------------------------------------------------ evaluation

    pub(super) fn num(&mut self, v: f64) -> Id {
        self.cx.float(v)
    }

    pub(super) fn lift_err<T>(&mut self, sp: Sp, r: Result<T, iandi_expr::ExprError>) -> Option<T> {
        match r {
            Ok(v) => Some(v),
            Err(e) => {
                self.err(sp, format!("{e}"));
                None
            }
        }
    }

    pub(super) fn scalar(&mut self, e: &Expr, mode: Mode) -> Option<Id> {
        match self.eval(e, mode)? {
            Val::S(a) => Some(a),
            _ => {
                self.err(e.sp, "expected a scalar");
                None
            }
        }
    }

    pub(super) fn map1(
        &mut self,
        v: Val,
        f: &mut dyn FnMut(&mut Self, Id) -> Option<Id>,
    ) -> Option<Val> {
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

    pub(super) fn zip2(
        &mut self,
        a: Val,
        b: Val,
        sp: Sp,
        f: &dyn Fn(&mut Ctx, Id, Id) -> Id,
    ) -> Option<Val> {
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

    pub(super) fn name_val(&mut self, n: &str, sp: Sp, mode: Mode) -> Option<Val> {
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
            Some(Kind::Target { len }) => {
                let names = elems(len, &mut |i| elem_name(n, len, i));
                shaped(self, len, names)
            }
            Some(Kind::Let) | Some(Kind::Manifold) => {
                if let Some(v) = self.target_defs.get(n) {
                    return Some(v.clone());
                }
                if let Some(v) = self.let_override.get(n) {
                    return Some(v.clone());
                }
                let key = (n.to_string(), mode);
                let cacheable = self.let_override.is_empty();
                if let Some(v) = self.let_cache.get(&key).filter(|_| cacheable) {
                    return Some(v.clone());
                }
                let body: &Expr = self.definitions.get(n)?;
                let v = self.eval(body, mode)?;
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

    pub(super) fn input_offset(&self, n: &str) -> usize {
        let mut off = 0;
        for i in &self.d.inputs {
            if i.decl.name == n {
                return off;
            }
            off += i.decl.dim();
        }
        off
    }

    pub(super) fn ref_val(
        &mut self,
        n: &str,
        len: Option<usize>,
        level: usize,
        sp: Sp,
    ) -> Option<Val> {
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

    pub(super) fn eval(&mut self, e: &Expr, mode: Mode) -> Option<Val> {
        match &e.kind {
            ExprKind::Int(i) => Some(Val::S(self.cx.int(*i))),
            ExprKind::Float(v) => Some(Val::S(self.num(*v))),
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
            ExprKind::Call(f, nsp, args) => self.call(*f, *nsp, args, e.sp, mode),
            ExprKind::UnknownCall(f, nsp, _) => {
                // Unreachable after validation.
                self.err(*nsp, format!("unknown function `{f}`"));
                None
            }
        }
    }

    /// `a op b`, or an error at `sp` when the result holds a non-finite
    /// constant: constants that overflow `f64` only once folded (through a
    /// `let`, `((h + 1)^37)^2` with `h = 6^30`) are refused like the literal
    /// ones the validator refuses, never folded into a law as `inf`.
    pub(super) fn binop(&mut self, op: BinOp, a: Val, b: Val, sp: Sp, bexpr: &Expr) -> Option<Val> {
        let v = self.binop_folded(op, a, b, sp, bexpr)?;
        let non_finite = match &v {
            Val::S(x) => vec![*x],
            Val::V(xs) => xs.clone(),
            Val::M(rows) => rows.iter().flatten().copied().collect(),
        }
        .into_iter()
        .find_map(|x| self.cx.as_f64(x).filter(|c| !c.is_finite()));
        if let Some(c) = non_finite {
            self.err(
                sp,
                format!("this expression folds to the constant {c}: its constants overflow f64"),
            );
            return None;
        }
        Some(v)
    }

    fn binop_folded(&mut self, op: BinOp, a: Val, b: Val, sp: Sp, bexpr: &Expr) -> Option<Val> {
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
                // 0^-n is 1/0: the same error as a division by zero, never an
                // inf folded into a law
                if self.cx.is_zero(x) && self.cx.as_f64(y).is_some_and(|v| v < 0.0) {
                    self.err(sp, "division by zero: `0` to a negative power");
                    return None;
                }
                Some(Val::S(power(&mut self.cx, x, y)))
            }
        }
    }

    pub(super) fn scalar_args(&mut self, args: &[Expr], mode: Mode) -> Option<Vec<Id>> {
        let mut v = Vec::new();
        for a in args {
            v.push(self.scalar(a, mode)?);
        }
        Some(v)
    }

    pub(super) fn call(
        &mut self,
        f: Builtin,
        nsp: Sp,
        args: &[Expr],
        sp: Sp,
        mode: Mode,
    ) -> Option<Val> {
        match f {
            Builtin::Est => self.call_est(&args[0]),
            Builtin::Der2 => {
                let ExprKind::Name(r) = &args[0].kind else {
                    return None;
                };
                let len = match self.c.kinds.get(r) {
                    Some(Kind::Reference { len, .. }) => *len,
                    _ => None,
                };
                self.ref_val(r, len, 2, args[0].sp)
            }
            Builtin::Der => {
                if let ExprKind::Name(r) = &args[0].kind {
                    if let Some(Kind::Reference { len, .. }) = self.c.kinds.get(r).cloned() {
                        return self.ref_val(r, len, 1, args[0].sp);
                    }
                }
                let v = self.eval(&args[0], mode)?;
                self.map1(v, &mut |s, x| s.time_derivative(x, nsp))
            }
            Builtin::Diff => {
                let v = self.eval(&args[0], mode)?;
                let x = self.scalar(&args[1], Mode::Plant)?;
                let j = self.measured_ids.iter().position(|m| *m == x);
                self.map1(v, &mut |s, e| Some(s.total_partial(e, x, j)))
            }
            Builtin::Integrate => self.call_integrate(args, mode),
            Builtin::Potential => self.call_potential(args, sp),
            Builtin::Scaled => self.call_scaled(args, sp),
            Builtin::Ite => self.call_ite(args, sp, mode),
            Builtin::Eye => {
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
            Builtin::Dot
            | Builtin::Norm
            | Builtin::Norm2
            | Builtin::Transpose
            | Builtin::Rot
            | Builtin::Skew => self.call_linear_algebra(f, args, sp, mode),
            _ => {
                let a = self.scalar_args(args, mode)?;
                match f.apply(&mut self.cx, &a) {
                    Some(r) => self.lift_err(nsp, r).map(Val::S),
                    None => {
                        self.err(nsp, format!("unknown function `{}`", f.name()));
                        None
                    }
                }
            }
        }
    }

    /// `est(theta)`: the estimate symbols of the group.
    fn call_est(&mut self, arg: &Expr) -> Option<Val> {
        let ExprKind::Name(g) = &arg.kind else {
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

    /// `integrate(e, x)` w.r.t. a measured state, or w.r.t. a `let h` (the
    /// integrand evaluated with `h` kept atomic).
    fn call_integrate(&mut self, args: &[Expr], mode: Mode) -> Option<Val> {
        let (var, back) = self.integration_var(&args[1], mode)?;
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
            Some((body, atom)) => self.map1(out, &mut |s, e| Some(s.cx.subs(e, &[(atom, body)]))),
        }
    }

    /// `ite(a cmp b, then, else)`, entrywise over the branches.
    fn call_ite(&mut self, args: &[Expr], sp: Sp, mode: Mode) -> Option<Val> {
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

    /// `dot`, `norm`, `norm2`, `transpose`, `rot`, `skew`.
    fn call_linear_algebra(
        &mut self,
        f: Builtin,
        args: &[Expr],
        sp: Sp,
        mode: Mode,
    ) -> Option<Val> {
        match f {
            Builtin::Dot => match (self.eval(&args[0], mode)?, self.eval(&args[1], mode)?) {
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
            Builtin::Norm | Builtin::Norm2 => {
                let Val::V(a) = self.eval(&args[0], mode)? else {
                    return None;
                };
                let terms: Vec<Id> = a.iter().map(|p| self.cx.powi(*p, 2)).collect();
                let s = self.cx.add(&terms);
                Some(Val::S(if f == Builtin::Norm {
                    self.cx.sqrt(s)
                } else {
                    s
                }))
            }
            Builtin::Transpose => match self.eval(&args[0], mode)? {
                Val::M(m) => Some(Val::M(
                    (0..m[0].len())
                        .map(|j| m.iter().map(|r| r[j]).collect())
                        .collect(),
                )),
                _ => None,
            },
            Builtin::Rot => {
                let a = self.scalar(&args[0], mode)?;
                let c = self.cx.cos(a);
                let s = self.cx.sin(a);
                let ms = self.cx.neg(s);
                Some(Val::M(vec![vec![c, ms], vec![s, c]]))
            }
            _ => {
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
        }
    }

    /// The integration variable: a measured state symbol, or a scalar `let`
    /// (then `Some((body, atom))`: integrate w.r.t. an atom standing for the body).
    #[allow(clippy::type_complexity)]
    pub(super) fn integration_var(
        &mut self,
        e: &Expr,
        mode: Mode,
    ) -> Option<(Id, Option<(Id, Id)>)> {
        if let ExprKind::Name(n) = &e.kind {
            if matches!(self.c.kinds.get(n), Some(Kind::Let)) {
                let body = self.scalar(e, mode)?;
                let atom = self.sym(&let_atom_name(n));
                return Some((atom, Some((body, atom))));
            }
        }
        Some((self.scalar(e, Mode::Plant)?, None))
    }

    /// `integrate(e, h)`: `e` (with `h` atomic) must not depend on the states of `h`.
    pub(super) fn check_through(&mut self, e: Id, body: Id, sp: Sp) -> Option<()> {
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
    pub(super) fn total_partial(&mut self, e: Id, x: Id, j: Option<usize>) -> Id {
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
    pub(super) fn time_derivative(&mut self, e: Id, sp: Sp) -> Option<Id> {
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
}
