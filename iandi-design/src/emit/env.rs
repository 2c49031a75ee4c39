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

/// The tokens generated code reads a slot through; a parameter is the field of
/// the same name of `params` (`self`, or `__p` on lanes).
fn slot_tokens(x: &Derived, s: Slot, params: &TokenStream) -> TokenStream {
    match s {
        Slot::Param(i) => {
            let f = Ident::new(&x.parameters[i].name, Span::call_site());
            quote!(#params.#f)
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

/// Every symbol of `l`, parameters read from `params`.
fn env(x: &Derived, l: &Layout, params: &TokenStream) -> Env {
    l.iter()
        .map(|(name, &s)| (name.clone(), slot_tokens(x, s, params)))
        .collect()
}

impl Envs {
    pub fn new(x: &Derived) -> Envs {
        let l = Layouts::new(x);
        // the lane right-hand side reads the runs' parameters from `__p: <Name>Lanes<W>`
        let (own, lanes) = (quote!(self), quote!(__p));
        let env = |l: &Layout, params: &TokenStream| env(x, l, params);
        Envs {
            base: env(&l.base, &own),
            with_y: env(&l.with_y, &own),
            with_ye: env(&l.with_ye, &own),
            with_yeu: env(&l.with_yeu, &own),
            plant: env(&l.plant, &own),
            zdot: env(&l.zdot, &own),
            closed: env(&l.closed, &own),
            lanes_with_y: env(&l.with_y, &lanes),
            lanes_closed: env(&l.closed, &lanes),
        }
    }
}
