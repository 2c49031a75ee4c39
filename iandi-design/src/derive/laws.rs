//! The construction as stages, each handing its result on as a value:
//! naming → plant → β and ∂β/∂y → w and Ė → manifolds → control → outputs →
//! ż → record → checks → closed-loop candidates.
//!
//! Manifolds come before the control laws (`control u solving der(s) = ..`
//! reads them) and after Ė (`der(s)` needs it); ż depends on none of the
//! control stage but is derived after it, keeping the order in which the
//! arena creates nodes (and so the expansion) as it has been.

use super::forms::shortest;
use super::record::Laws;
use super::stages::{Beta, Checks, Plant, Update};
use super::*;

impl Eng<'_> {
    /// Every stage in turn; `None` when one reported errors (in `self.errors`).
    pub(super) fn run(&mut self) -> Option<Derived> {
        self.name_symbols();
        let plant = self.plant()?;
        self.fy_est = plant.fy_est.clone();
        let plant = self.scaled_stage(plant)?;
        let beta = self.beta(&plant)?;
        self.dbeta = beta.dbeta_dy.clone();
        let update = self.update(&plant, &beta);
        self.edot = Some(update.edot.clone());
        let target = self.target(&plant.f)?;
        let d = self.d;
        let mut manifolds = self.named(&d.manifolds, true)?;
        manifolds.extend(self.target_manifolds());
        let control = self.control_laws()?;
        let outputs = self.named(&d.outputs, false)?;
        let zdot = self.zdot(&plant, &beta, &update);
        let w: Vec<Id> = update
            .w
            .iter()
            .map(|x| shortest(&mut self.cx, *x))
            .collect();
        let laws = Laws {
            plant: &plant.f,
            beta: &beta,
            w: &w,
            zdot: &zdot,
            control: &control,
            manifolds: &manifolds,
            outputs: &outputs,
        };
        let atoms = self.let_atoms();
        let mut record = self.record(&laws, &atoms);
        let after_f = plant.f.len();
        record.splice(after_f..after_f, target);
        record.extend(self.remainders(&plant, &manifolds, &control));
        let Checks {
            invariance,
            structure,
        } = self.checks(&zdot, &control)?;
        record.extend(super::record::a_laws(&structure));
        record.extend(self.take_scaled_laws());
        let symbols = self.symbols(&record, &atoms);
        let closed_update = self.closed_update(&w, &control, &atoms);
        // Last, so that the nodes of every law above are created as before.
        let integrability = self.integrability_laws();
        super::integrability::splice(&mut record, integrability);
        // The emitted ż: each entry with the factors common to its terms
        // pulled out, so the entries of a rank-one ż (γ·ψ_i·Σ_j ψ_j z_j) read
        // one shared sum and the emitted code stays linear in Q.
        let zdot = zdot.iter().map(|&z| self.cx.factor_terms(z)).collect();
        Some(Derived {
            cx: std::mem::replace(&mut self.cx, Ctx::new()),
            names: self.names.clone(),
            parameters: self.parameters(),
            plant: plant.f,
            beta: beta.beta,
            dbeta_dy: beta.dbeta_dy,
            w,
            zdot,
            control: control.u,
            bounds: control.bounds,
            manifolds,
            outputs,
            closed_update,
            laws: record,
            symbols,
            invariance,
            structure,
            target: self.target_report.take(),
        })
    }

    /// f in state order (true parameters), and its views.
    fn plant(&mut self) -> Option<Plant> {
        let n = self.names.states.len();
        let q = self.names.est.len();
        let mut f: Vec<Option<Id>> = vec![None; n];
        for eq in &self.d.plant {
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
                f[k] = Some(id);
            }
        }
        if !self.errors.is_empty() {
            return None;
        }
        let f: Vec<Id> = f.into_iter().collect::<Option<_>>()?;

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
        let to_err: Vec<(Id, Id)> = (0..q)
            .map(|i| {
                (
                    self.theta_ids[i],
                    self.cx.sub(self.est_ids[i], self.z_ids[i]),
                )
            })
            .collect();
        let fy_true: Vec<Id> = (0..n)
            .filter(|k| self.names.states[*k].measured)
            .map(|k| f[k])
            .collect();
        let fy_est: Vec<Id> = fy_true.iter().map(|x| self.cx.subs(*x, &to_est)).collect();
        let g_true: Vec<Id> = (0..q)
            .map(|i| match self.names.est[i].state_index {
                Some(k) => f[k],
                None => self.cx.int(0),
            })
            .collect();
        let g_est: Vec<Id> = g_true.iter().map(|g| self.cx.subs(*g, &to_est)).collect();
        Some(Plant {
            f,
            to_err,
            fy_true,
            fy_est,
            g_true,
            g_est,
        })
    }

    /// The values of a group-wise declaration (`beta θ = ..`, `update θ = ..`)
    /// over `init`, entry by entry of each group.
    fn per_group(&mut self, decls: &[Named], mut init: Vec<Id>) -> Vec<Id> {
        for b in decls {
            self.integ.group = Some(b.name.clone());
            let v = self.eval(&b.value, Mode::Law);
            self.integ.group = None;
            let Some(v) = v else {
                continue;
            };
            let offs: Vec<usize> = (0..init.len())
                .filter(|i| self.names.est[*i].group == b.name)
                .collect();
            for (i, id) in offs.into_iter().zip(v.flat()) {
                init[i] = id;
            }
        }
        init
    }

    /// β, ∂β/∂y, ∂β/∂r · ṙ and ∂β/∂y · f_y.
    fn beta(&mut self, plant: &Plant) -> Option<Beta> {
        let q = self.names.est.len();
        let zeros = vec![self.cx.int(0); q];
        let d = self.d;
        let beta = self.per_group(&d.betas, zeros);
        if !self.errors.is_empty() {
            return None;
        }
        let measured = self.measured_ids.clone();
        let dbeta_dy = self.cx.jacobian(&beta, &measured);
        let mut rdot = Vec::new();
        for &b in &beta {
            let mut terms = Vec::new();
            for (r, next) in self.ref_next.clone() {
                let dr = self.cx.diff(b, r);
                if !self.cx.is_zero(dr) {
                    if let Some(nx) = next {
                        terms.push(self.cx.mul(&[dr, nx]));
                    }
                }
            }
            rdot.push(self.cx.add(&terms));
        }
        let flow_est = self.along(&dbeta_dy, &plant.fy_est);
        let flow_true = self.along(&dbeta_dy, &plant.fy_true);
        Some(Beta {
            beta,
            dbeta_dy,
            rdot,
            flow_est,
            flow_true,
        })
    }

    /// `J · f` for a Jacobian `J` (rows of ∂β_i/∂y).
    fn along(&mut self, jac: &[Vec<Id>], f: &[Id]) -> Vec<Id> {
        jac.iter()
            .map(|row| {
                let terms: Vec<Id> = row
                    .iter()
                    .zip(f)
                    .map(|(d, fj)| self.cx.mul(&[*d, *fj]))
                    .collect();
                self.cx.add(&terms)
            })
            .collect()
    }

    /// The update law (the generic w unless written) and Ė.
    fn update(&mut self, plant: &Plant, beta: &Beta) -> Update {
        let q = self.names.est.len();
        let generic: Vec<Id> = (0..q)
            .map(|i| {
                let t = self.cx.sub(plant.g_est[i], beta.flow_est[i]);
                self.cx.sub(t, beta.rdot[i])
            })
            .collect();
        let d = self.d;
        let written = !d.updates.is_empty();
        let w = self.per_group(&d.updates, generic);
        let edot = if written {
            (0..q)
                .map(|i| self.cx.add(&[w[i], beta.flow_est[i], beta.rdot[i]]))
                .collect()
        } else {
            plant.g_est.clone()
        };
        Update { w, edot }
    }

    /// ż = w − g(θ) + ∂β/∂y · f_y(θ) + ∂β/∂r · ṙ at θ = E − z.
    fn zdot(&mut self, plant: &Plant, beta: &Beta, update: &Update) -> Vec<Id> {
        (0..self.names.est.len())
            .map(|i| {
                let t = self.cx.sub(update.w[i], plant.g_true[i]);
                let t = self.cx.add(&[t, beta.flow_true[i], beta.rdot[i]]);
                let t = self.cx.subs(t, &plant.to_err);
                shortest(&mut self.cx, t)
            })
            .collect()
    }

    /// Manifolds (`by_name`: through the `let` cache, as other laws read them)
    /// or outputs, flattened.
    fn named(&mut self, decls: &[Named], by_name: bool) -> Option<Vec<(String, Vec<Id>)>> {
        let mut out = Vec::new();
        for m in decls {
            let v = if by_name {
                self.name_val(&m.name, m.sp, Mode::Law)
            } else {
                self.eval(&m.value, Mode::Law)
            };
            if let Some(v) = v {
                out.push((m.name.clone(), v.flat()));
            }
        }
        self.errors.is_empty().then_some(out)
    }

    /// The folded default of a known constant, gain or nominal (NaN if none).
    fn default_of(&self, name: &str) -> f64 {
        self.c.defaults.get(name).copied().unwrap_or(f64::NAN)
    }

    /// The fields of the generated struct, with their folded defaults.
    fn parameters(&self) -> Vec<Parameter> {
        let d = self.d;
        let known = d.knowns.iter().map(|k| (k, Role::Known));
        let gains = d.gains.iter().map(|k| (k, Role::Gain));
        let mut out: Vec<Parameter> = known
            .chain(gains)
            .map(|(k, role)| Parameter {
                name: k.name.clone(),
                role,
                default: self.default_of(&k.name),
                span: k.sp.start,
            })
            .collect();
        out.extend(d.uncertain.iter().map(|u| Parameter {
            name: u.nominal.clone(),
            role: Role::Nominal { of: u.name.clone() },
            default: self.default_of(&u.nominal),
            span: u.nominal_sp.start,
        }));
        out
    }
}
