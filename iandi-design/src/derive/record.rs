//! The derivation record: every law in report order, with readable forms
//! (the control law substituted, `let` entries kept as atoms), the manifold
//! remainders, the entries of A, and the symbol table.

use super::forms::{readable_all, shortest, LetAtom};
use super::stages::{Beta, ControlLaws, Plant};
use super::verdict::Structure;
use super::*;

/// The laws the record shows, as the stages derived them.
pub(super) struct Laws<'l> {
    pub plant: &'l [Id],
    pub beta: &'l Beta,
    /// w, simplified.
    pub w: &'l [Id],
    pub zdot: &'l [Id],
    pub control: &'l ControlLaws,
    pub manifolds: &'l [(String, Vec<Id>)],
    pub outputs: &'l [(String, Vec<Id>)],
}

fn law(name: String, what: &str, id: Id) -> Law {
    Law {
        name,
        what: what.to_string(),
        id,
    }
}

/// `name[k]` for each entry of each named law.
fn entries(named: &[(String, Vec<Id>)]) -> impl Iterator<Item = (String, Id)> + '_ {
    named.iter().flat_map(|(name, vals)| {
        vals.iter()
            .enumerate()
            .map(move |(k, v)| (format!("{name}[{k}]"), *v))
    })
}

/// The entries of A (`zdot = A z`), when ż is linear in z.
pub(super) fn a_laws(structure: &Structure) -> Vec<Law> {
    let mut out = Vec::new();
    for (i, row) in structure.a().unwrap_or(&[]).iter().enumerate() {
        for (j, x) in row.iter().enumerate() {
            out.push(law(format!("A[{i}][{j}]"), "zdot = A z", *x));
        }
    }
    out
}

impl Eng<'_> {
    /// f, β, ∂β/∂y, w and ż (as written and closed), manifolds, u, outputs.
    pub(super) fn record(&mut self, l: &Laws, atoms: &[LetAtom]) -> Vec<Law> {
        let subs = &l.control.subs;
        let mut out = Vec::new();
        for (k, f) in l.plant.iter().enumerate() {
            let what = "design model f(x, u, theta) (true parameters)";
            out.push(law(format!("f[{k}]"), what, *f));
        }
        for (i, b) in l.beta.beta.iter().enumerate() {
            out.push(law(
                format!("beta[{i}]"),
                "beta (estimate = theta_hat + beta)",
                *b,
            ));
        }
        for (i, row) in l.beta.dbeta_dy.iter().enumerate() {
            for (j, d) in row.iter().enumerate() {
                let what = "partial derivative of beta w.r.t. the measured state";
                out.push(law(format!("dbeta_dy[{i}][{j}]"), what, *d));
            }
        }
        for (i, w) in l.w.iter().enumerate() {
            let what = "update law w = d/dt theta_hat (u as argument)";
            out.push(law(format!("w[{i}]"), what, *w));
        }
        // The readable forms of w and ż, together (they can run in parallel).
        let jobs: Vec<Id> = l.w.iter().chain(l.zdot).copied().collect();
        let forms = readable_all(
            &mut self.cx,
            &mut self.forms,
            &jobs,
            subs,
            atoms,
            self.threads,
        );
        let (w_closed, zdot_closed) = forms.split_at(l.w.len());
        for (i, s) in w_closed.iter().enumerate() {
            let what = "update law with the control law substituted";
            out.push(law(format!("w_closed[{i}]"), what, *s));
        }
        for (i, z) in l.zdot.iter().enumerate() {
            let s = shortest(&mut self.cx, *z);
            let what = "off-manifold dynamics dz/dt (theta = estimate - z)";
            out.push(law(format!("zdot[{i}]"), what, s));
        }
        for (i, s) in zdot_closed.iter().enumerate() {
            let what = "off-manifold dynamics with the control law substituted";
            out.push(law(format!("zdot_closed[{i}]"), what, *s));
        }
        for (name, v) in entries(l.manifolds) {
            let s = self.cx.simplify(v);
            out.push(law(name, "manifold coordinate", s));
        }
        for (j, u) in l.control.u.iter().enumerate() {
            let s = self.cx.simplify(*u);
            out.push(law(format!("u[{j}]"), "control law", s));
        }
        for (name, v) in entries(l.outputs) {
            out.push(law(name, "output", v));
        }
        out
    }

    /// ζ̇ remainder: Σ_j tot∂ζ/∂y_j (f_y(θ) − f_y(E)|nom), θ = E − z, u substituted.
    pub(super) fn remainders(
        &mut self,
        plant: &Plant,
        manifolds: &[(String, Vec<Id>)],
        control: &ControlLaws,
    ) -> Vec<Law> {
        let mut out = Vec::new();
        for (name, vals) in manifolds {
            for (k, v) in vals.iter().enumerate() {
                let mut terms = Vec::new();
                for (j, y) in self.measured_ids.clone().into_iter().enumerate() {
                    let tp = self.total_partial(*v, y, Some(j));
                    let tp = self.cx.simplify(tp);
                    let df = self.cx.sub(plant.fy_true[j], plant.fy_est[j]);
                    let df = self.cx.subs(df, &plant.to_err);
                    let df = self.cx.subs(df, &control.subs);
                    let df = shortest(&mut self.cx, df);
                    if !self.cx.is_zero(df) {
                        terms.push(self.cx.mul(&[tp, df]));
                    }
                }
                let r = self.cx.add(&terms);
                let what = "true d/dt of the manifold minus der() (perturbation, in z)";
                out.push(law(format!("{name}_remainder[{k}]"), what, r));
            }
        }
        out
    }

    /// The entries of every `let` (as the controller sees it) that are not a
    /// symbol or a number, as atoms: readable texts keep `s_0` instead of its
    /// expansion.
    pub(super) fn let_atoms(&mut self) -> Vec<LetAtom> {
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
                Val::M(m) => m
                    .iter()
                    .enumerate()
                    .flat_map(|(i, r)| {
                        let name = &name;
                        r.iter()
                            .enumerate()
                            .map(move |(j, a)| (format!("{name}_{i}_{j}"), *a))
                    })
                    .collect(),
            };
            for (sym, body) in entries {
                let trivial = self.cx.symbol_name(body).is_some() || self.cx.as_f64(body).is_some();
                if trivial || self.syms.contains_key(&sym) || self.c.kinds.contains_key(&sym) {
                    continue;
                }
                let atom = self.sym(&sym);
                out.push(LetAtom {
                    body,
                    atom,
                    name: sym,
                });
            }
        }
        out
    }

    /// The symbol table, with the `let` atoms some law of the record reads.
    pub(super) fn symbols(&self, record: &[Law], atoms: &[LetAtom]) -> Vec<(String, String)> {
        let mut symbols = self.symbols_table();
        // The symbols of the record, found in one walk over its DAG (not one
        // walk per law and atom: Q² entries of A times the atoms of `let psi`).
        let roots: Vec<Id> = record.iter().map(|l| l.id).collect();
        let read: std::collections::HashSet<Id> =
            self.cx.free_symbols_many(&roots).into_iter().collect();
        for a in atoms {
            if read.contains(&a.atom) {
                let what = format!("let: {}", self.cx.to_text(a.body));
                symbols.push((a.name.clone(), what));
            }
        }
        symbols
    }
}
