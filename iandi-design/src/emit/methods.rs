//! The inherent methods: pure array functions of the laws.

use super::bodies::Bodies;
use super::gen::Gen;
use super::literal::usize_lit;
use crate::derive::Role;
use proc_macro2::{Ident, TokenStream};
use quote::quote;

/// `[p[0], p[1], ..]` with `f(i)` for each index.
pub(super) fn each(n: usize, f: impl Fn(proc_macro2::Literal) -> TokenStream) -> Vec<TokenStream> {
    (0..n).map(|i| f(usize_lit(i))).collect()
}

impl Gen<'_> {
    /// `measure`, `beta`, `estimate`, `control(_at)`, `update(_at)`.
    pub(super) fn estimator_methods(&self, b: &Bodies) -> TokenStream {
        let Self { sz, .. } = self;
        let (ln, lny, lm, lq, lr) = (&sz.ln, &sz.lny, &sz.lm, &sz.lq, &sz.lr);
        let Bodies {
            beta,
            control,
            update,
            ..
        } = b;
        let measure_idx = self.measure_idx();
        let est_sum = each(sz.q, |i| quote!(theta_hat[#i] + __b[#i]));
        let uses_e_control = quote!(let __e: [f64; #lq] = self.estimate(y, theta_hat, r););
        quote! {
            /// The measured part `y` of the plant state.
            #[inline]
            pub fn measure(x: &[f64; #ln]) -> [f64; #lny] {
                [#(x[#measure_idx]),*]
            }

            /// β(y, r).
            #[inline]
            pub fn beta(&self, y: &[f64; #lny], r: &[f64; #lr]) -> [f64; #lq] {
                #beta
            }

            /// `θ̂ + β(y, r)`: the estimate every law uses.
            #[inline]
            pub fn estimate(&self, y: &[f64; #lny], theta_hat: &[f64; #lq], r: &[f64; #lr]) -> [f64; #lq] {
                let __b = self.beta(y, r);
                [#(#est_sum),*]
            }

            /// The control law `u(y, θ̂, r)` (input bounds applied).
            #[inline]
            pub fn control(&self, y: &[f64; #lny], theta_hat: &[f64; #lq], r: &[f64; #lr]) -> [f64; #lm] {
                #uses_e_control
                self.control_at(y, &__e, r)
            }

            /// The control law as a function of the estimate `est = θ̂ + β(y, r)`.
            #[inline]
            pub fn control_at(&self, y: &[f64; #lny], __e: &[f64; #lq], r: &[f64; #lr]) -> [f64; #lm] {
                #control
            }

            /// The update law `w = θ̂̇`.
            #[inline]
            pub fn update(&self, y: &[f64; #lny], theta_hat: &[f64; #lq], u: &[f64; #lm], r: &[f64; #lr]) -> [f64; #lq] {
                #uses_e_control
                self.update_at(y, &__e, u, r)
            }

            /// The update law as a function of the estimate `est = θ̂ + β(y, r)`.
            #[inline]
            pub fn update_at(&self, y: &[f64; #lny], __e: &[f64; #lq], u: &[f64; #lm], r: &[f64; #lr]) -> [f64; #lq] {
                #update
            }
        }
    }

    /// `plant`, `off_manifold`, `manifold_error`, `manifold`, `outputs`.
    pub(super) fn model_methods(&self, b: &Bodies) -> TokenStream {
        let Self { sz, .. } = self;
        let (ln, lny, lm, lq, lp, lr, lk, lo) = (
            &sz.ln, &sz.lny, &sz.lm, &sz.lq, &sz.lp, &sz.lr, &sz.lk, &sz.lo,
        );
        let Bodies {
            plant,
            zdot,
            manifold,
            outputs,
            ..
        } = b;
        let theta_true = self.theta_true();
        let indexed = || {
            theta_true
                .iter()
                .enumerate()
                .map(|(i, t)| (usize_lit(i), t))
        };
        let e_from_theta: Vec<TokenStream> = indexed().map(|(i, t)| quote!(#t + z[#i])).collect();
        let z_from: Vec<TokenStream> = indexed()
            .map(|(i, t)| quote!(theta_hat[#i] - #t + __b[#i]))
            .collect();
        let uses_e_control = quote!(let __e: [f64; #lq] = self.estimate(y, theta_hat, r););
        quote! {
            /// The design model `ẋ = f(x, u, θ)`; entries of `theta` that belong to
            /// unmeasured states are not used (the state itself is).
            #[inline]
            pub fn plant(&self, x: &[f64; #ln], u: &[f64; #lm], theta: &[f64; #lq], uncertain: &[f64; #lp], r: &[f64; #lr]) -> [f64; #ln] {
                #plant
            }

            /// Off-manifold dynamics `ż` at true parameters `theta` (unmeasured
            /// states: taken from `x`) and off-manifold coordinate `z`.
            #[inline]
            pub fn off_manifold(&self, x: &[f64; #ln], theta: &[f64; #lq], z: &[f64; #lq], u: &[f64; #lm], uncertain: &[f64; #lp], r: &[f64; #lr]) -> [f64; #lq] {
                let __e: [f64; #lq] = [#(#e_from_theta),*];
                #zdot
            }

            /// The off-manifold coordinate `z = θ̂ − θ + β(y, r)`.
            #[inline]
            pub fn manifold_error(&self, x: &[f64; #ln], theta_hat: &[f64; #lq], theta: &[f64; #lq], r: &[f64; #lr]) -> [f64; #lq] {
                let __b = self.beta(&Self::measure(x), r);
                [#(#z_from),*]
            }

            /// The manifold coordinates ζ(y, θ̂, r).
            #[inline]
            pub fn manifold(&self, y: &[f64; #lny], theta_hat: &[f64; #lq], r: &[f64; #lr]) -> [f64; #lk] {
                #uses_e_control
                #manifold
            }

            /// The declared outputs.
            #[inline]
            pub fn outputs(&self, y: &[f64; #lny], theta_hat: &[f64; #lq], u: &[f64; #lm], r: &[f64; #lr]) -> [f64; #lo] {
                #uses_e_control
                #outputs
            }

        }
    }

    /// `nominal_uncertain`, `input_bounds`, `closed_loop_rhs`, `closed_loop`.
    pub(super) fn loop_methods(&self, b: &Bodies) -> TokenStream {
        let Self { sz, .. } = self;
        let (ln, lm, lq, lp, lr, lnc) = (&sz.ln, &sz.lm, &sz.lq, &sz.lp, &sz.lr, &sz.lnc);
        let loop_name = &self.loop_name;
        let Bodies {
            closed_loop,
            bound_bindings,
            bounds,
            ..
        } = b;
        let xc_x = each(sz.n, |k| quote!(xc[#k]));
        let xc_h: Vec<TokenStream> = (0..sz.q)
            .map(|i| {
                let ii = usize_lit(sz.n + i);
                quote!(xc[#ii])
            })
            .collect();
        let nominals = self.x.parameters.iter();
        let nominal_vals = nominals
            .filter(|p| matches!(p.role, Role::Nominal { .. }))
            .map(|p| {
                let f = Ident::new(&p.name, p.span);
                quote!(self.#f)
            });
        quote! {
            /// The nominal values of the uncertain constants (what the controller assumes).
            #[inline]
            pub fn nominal_uncertain(&self) -> [f64; #lp] {
                [#(#nominal_vals),*]
            }

            /// Bounds `(lo, hi)` of each input (infinite where none is declared).
            #[inline]
            pub fn input_bounds(&self) -> [(f64, f64); #lm] {
                #(#bound_bindings)*
                [#(#bounds),*]
            }

            /// Closed-loop right-hand side over `xc = [x, θ̂]`.
            #[inline]
            pub fn closed_loop_rhs(&self, t: f64, xc: &[f64; #lnc], theta: &[f64; #lq], uncertain: &[f64; #lp], r: &[f64; #lr]) -> [f64; #lnc] {
                let x: [f64; #ln] = [#(#xc_x),*];
                let theta_hat: [f64; #lq] = [#(#xc_h),*];
                let y = Self::measure(&x);
                let __e = self.estimate(&y, &theta_hat, r);
                #closed_loop
            }

            /// The closed loop with true parameters `theta`, uncertain constants at
            /// their nominal values and a zero reference.
            pub fn closed_loop(self, theta: [f64; #lq]) -> #loop_name {
                #loop_name::new(self, theta)
            }
        }
    }

    /// The true value of each estimated quantity in `off_manifold`'s and
    /// `manifold_error`'s arguments: `x[k]` for an unmeasured state, else `theta[i]`.
    fn theta_true(&self) -> Vec<TokenStream> {
        let est = self.x.names.est.iter().enumerate();
        est.map(|(i, e)| match e.state_index {
            Some(k) => {
                let k = usize_lit(k);
                quote!(x[#k])
            }
            None => {
                let i = usize_lit(i);
                quote!(theta[#i])
            }
        })
        .collect()
    }
}
