//! The bodies of the generated methods: every law lowered under its environment.

use super::closed_loop;
use super::env::Envs;
use super::lower::{self, Lowerer};
use crate::derive::Derived;
use proc_macro2::TokenStream;

/// The bodies of the generated methods (laws lowered under their environments).
pub(super) struct Bodies {
    pub beta: TokenStream,
    pub control: TokenStream,
    pub update: TokenStream,
    pub plant: TokenStream,
    pub zdot: TokenStream,
    pub closed_loop: TokenStream,
    /// β and the closed loop on lanes (`LaneSystem::rhs_lanes`).
    pub lanes_beta: TokenStream,
    pub lanes_closed_loop: TokenStream,
    pub manifold: TokenStream,
    pub outputs: TokenStream,
    pub bound_bindings: Vec<TokenStream>,
    pub bounds: Vec<TokenStream>,
}

impl Bodies {
    /// The bodies, or the symbols without a binding (an internal error).
    pub fn new(x: &Derived, krate: &TokenStream) -> Result<Bodies, Vec<String>> {
        let envs = Envs::new(x);
        let lo = Lowerer::new(&x.cx, krate);
        let flat = |v: &[(String, Vec<iandi_expr::Id>)]| -> Vec<iandi_expr::Id> {
            v.iter().flat_map(|(_, v)| v.iter().copied()).collect()
        };
        let beta_program = crate::program::beta_program(x);
        let beta = lo.lower(&beta_program, &envs.with_y);
        let control = lo.block(&x.control, &envs.with_ye);
        let update = lo.block(&x.w, &envs.with_yeu);
        let plant = lo.block(&x.plant, &envs.plant);
        let zdot = lo.block(&x.zdot, &envs.zdot);
        let closed_program = closed_loop::program(x);
        let closed_loop = lo.lower(&closed_program, &envs.closed);
        let lanes_beta = lo.lower_lanes(&beta_program, &envs.lanes_with_y);
        let lanes_closed_loop = lo.lower_lanes(&closed_program, &envs.lanes_closed);
        let manifold = lo.block(&flat(&x.manifolds), &envs.with_ye);
        let outputs = lo.block(&flat(&x.outputs), &envs.with_yeu);
        let missing = lo.missing();
        if !missing.is_empty() {
            return Err(missing);
        }
        let (bound_bindings, bounds) = lower::bounds(&x.cx, &x.bounds, &envs.base);
        Ok(Bodies {
            beta,
            control,
            update,
            plant,
            zdot,
            closed_loop,
            lanes_beta,
            lanes_closed_loop,
            manifold,
            outputs,
            bound_bindings,
            bounds,
        })
    }
}
