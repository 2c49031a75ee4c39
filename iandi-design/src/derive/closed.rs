//! The closed-loop candidates of the update law: I&I update laws contain
//! `∂β/∂y·f(y, u, θ̂)`, in which the control often cancels (`rot(θ̂)·rot(−θ̂) = 1`
//! in the visual servo, `γ(θ̂x² + u)x² = γkx³` in Example 1). Where w reads
//! the inputs, the control law is substituted and simplified, as is and with
//! the `let` entries kept as atoms (defined as their values, so `sᵀ(s + ẋ* + ẍ*)`
//! is not expanded into a polynomial of `x` and `x*`). The emitter keeps the
//! cheapest program; all compute the same closed loop up to rounding.

use super::forms::{shortest_memo, LetAtom};
use super::stages::ControlLaws;
use super::*;

impl Eng<'_> {
    /// `w` as written first, then the substituted forms (where w reads an input).
    pub(super) fn closed_update(
        &mut self,
        w: &[Id],
        control: &ControlLaws,
        atoms: &[LetAtom],
    ) -> Vec<UpdateForm> {
        let as_written = UpdateForm {
            w: w.to_vec(),
            lets: Vec::new(),
        };
        let reads_input = w
            .iter()
            .any(|e| self.input_ids.iter().any(|u| self.cx.depends_on(*e, *u)));
        if !reads_input {
            return vec![as_written];
        }
        let u_pairs: Vec<(Id, Id)> = self
            .input_ids
            .iter()
            .copied()
            .zip(control.u.iter().copied())
            .collect();
        let closed: Vec<Id> = w.iter().map(|&e| self.cx.subs(e, &u_pairs)).collect();
        let plain: Vec<Id> = closed
            .iter()
            .map(|&e| shortest_memo(&mut self.cx, &mut self.forms, e))
            .collect();
        let mut forms = vec![
            as_written,
            UpdateForm {
                w: plain,
                lets: Vec::new(),
            },
        ];
        if !atoms.is_empty() {
            let to_atom: Vec<(Id, Id)> = atoms.iter().map(|a| (a.body, a.atom)).collect();
            let with_atoms: Vec<Id> = closed
                .iter()
                .map(|&e| {
                    let e = self.cx.subs(e, &to_atom);
                    shortest_memo(&mut self.cx, &mut self.forms, e)
                })
                .collect();
            let lets = atoms
                .iter()
                .filter(|a| with_atoms.iter().any(|&e| self.cx.depends_on(e, a.atom)))
                .map(|a| (a.name.clone(), a.body))
                .collect();
            forms.push(UpdateForm {
                w: with_atoms,
                lets,
            });
        }
        forms
    }
}
