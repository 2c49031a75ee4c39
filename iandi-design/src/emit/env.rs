//! The environments of the generated methods: which tokens each symbol of a
//! law reads (`self.k`, `y[0]`, `__e[1]`, `u[0]`, `x[2]`, `theta[0]`, `z[0]`, `r[0]`),
//! printed from the slots of [`crate::program::Layouts`] (the layout run-time
//! evaluators read too).

use super::literal::usize_lit;
use crate::derive::Derived;
use crate::program::{Layout, Layouts, Slot};
use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;
use std::collections::BTreeMap;

/// Symbol name → tokens.
pub(super) type Env = BTreeMap<String, TokenStream>;

pub(super) struct Envs {
    /// Parameters (`self.k`) and references (`r[i]`).
    pub base: Env,
    /// + measured states `y[j]` (β).
    pub with_y: Env,
    /// + estimates `__e[i]` (control, manifolds).
    pub with_ye: Env,
    /// + inputs `u[j]` (update law, outputs).
    pub with_yeu: Env,
    /// Parameters, references, states `x[k]`, inputs, `theta[i]`, `uncertain[i]` (plant).
    pub plant: Env,
    /// + estimates `__e[i]` and `z[i]` (off-manifold dynamics).
    pub zdot: Env,
    /// + estimates `__e[i]` (closed loop).
    pub closed: Env,
    /// [`Envs::with_y`] on lanes: parameters read `__p.k` (`<Name>Lanes`).
    pub lanes_with_y: Env,
    /// [`Envs::closed`] on lanes.
    pub lanes_closed: Env,
}

/// The tokens generated code reads a slot through.
fn slot_tokens(x: &Derived, s: Slot) -> TokenStream {
    match s {
        Slot::Param(i) => {
            let f = Ident::new(&x.parameters[i].name, Span::call_site());
            quote!(self.#f)
        }
        Slot::Ref(i) => index(quote!(r), i),
        Slot::Measured(j) => index(quote!(y), j),
        Slot::Estimate(i) => index(quote!(__e), i),
        Slot::Input(j) => index(quote!(u), j),
        Slot::State(k) => index(quote!(x), k),
        Slot::Theta(i) => index(quote!(theta), i),
        Slot::Uncertain(i) => index(quote!(uncertain), i),
        Slot::Z(i) => index(quote!(z), i),
    }
}

fn index(array: TokenStream, i: usize) -> TokenStream {
    let i = usize_lit(i);
    quote!(#array[#i])
}

fn env(x: &Derived, l: &Layout) -> Env {
    l.iter()
        .map(|(name, &s)| (name.clone(), slot_tokens(x, s)))
        .collect()
}

/// [`env`] of the lane right-hand side: a parameter is the field of the same name of
/// `__p`, the runs' parameters on lanes; every other slot reads as in [`env`].
fn lane_env(x: &Derived, l: &Layout) -> Env {
    l.iter()
        .map(|(name, &s)| {
            let t = match s {
                Slot::Param(i) => {
                    let f = Ident::new(&x.parameters[i].name, Span::call_site());
                    quote!(__p.#f)
                }
                other => slot_tokens(x, other),
            };
            (name.clone(), t)
        })
        .collect()
}

impl Envs {
    pub fn new(x: &Derived) -> Envs {
        let l = Layouts::new(x);
        Envs {
            base: env(x, &l.base),
            with_y: env(x, &l.with_y),
            with_ye: env(x, &l.with_ye),
            with_yeu: env(x, &l.with_yeu),
            plant: env(x, &l.plant),
            zdot: env(x, &l.zdot),
            closed: env(x, &l.closed),
            lanes_with_y: lane_env(x, &l.with_y),
            lanes_closed: lane_env(x, &l.closed),
        }
    }
}
