//! Lowering laws to tokens under an environment (symbol → tokens).

use super::env::Env;
use iandi_expr::emit::{emit_block_fma, lower_program_fma, lower_program_lanes, Code, Program};
use iandi_expr::{Ctx, Id};
use proc_macro2::TokenStream;
use quote::quote;
use std::cell::RefCell;

/// Lowers programs over one arena, collecting the symbols no environment binds
/// (an internal error: they are emitted as NaN and reported).
pub(super) struct Lowerer<'a> {
    cx: &'a Ctx,
    /// The runtime's fused multiply-add (`<runtime>::fma`).
    fma: TokenStream,
    /// The runtime's re-export of the rules (`<runtime>::semantics`).
    rules: TokenStream,
    /// Its lane form (`<runtime>::lanes::fma`) and the lane type (`<runtime>::Lanes::<W>`).
    lanes_fma: TokenStream,
    lanes: TokenStream,
    missing: RefCell<Vec<String>>,
}

impl<'a> Lowerer<'a> {
    pub fn new(cx: &'a Ctx, krate: &TokenStream) -> Lowerer<'a> {
        Lowerer {
            cx,
            fma: quote!(#krate::fma),
            rules: quote!(#krate::semantics),
            lanes_fma: quote!(#krate::lanes::fma),
            lanes: quote!(#krate::Lanes::<W>),
            missing: RefCell::new(Vec::new()),
        }
    }

    fn sym(&self, env: &Env, name: &str) -> TokenStream {
        match env.get(name) {
            Some(t) => t.clone(),
            None => {
                self.missing.borrow_mut().push(name.to_string());
                quote!(::core::f64::NAN)
            }
        }
    }

    /// `bindings; [outs]` for `outs` under `env` (CSE'd by the expression emitter).
    pub fn block(&self, outs: &[Id], env: &Env) -> TokenStream {
        let code = emit_block_fma(
            self.cx,
            outs,
            &|name: &str| self.sym(env, name),
            &self.fma,
            &self.rules,
        );
        array(&code)
    }

    /// `bindings; [outputs]` for a program under `env`.
    pub fn lower(&self, program: &Program, env: &Env) -> TokenStream {
        let code = lower_program_fma(
            program,
            &|name: &str| self.sym(env, name),
            &self.fma,
            &self.rules,
        );
        array(&code)
    }

    /// [`Lowerer::lower`] on lanes (`Lanes::<W>` of the runtime, `W` a const
    /// generic in scope): lane `l` computes what the `f64` code computes.
    pub fn lower_lanes(&self, program: &Program, env: &Env) -> TokenStream {
        let code = lower_program_lanes(
            program,
            &|name: &str| self.sym(env, name),
            &self.fma,
            &self.rules,
            &self.lanes_fma,
            &self.lanes,
        );
        array(&code)
    }

    /// The symbols no environment bound so far.
    pub fn missing(&self) -> Vec<String> {
        self.missing.borrow().clone()
    }
}

fn array(code: &Code) -> TokenStream {
    let bindings = &code.bindings;
    let outputs = &code.outputs;
    quote! { #(#bindings)* [#(#outputs),*] }
}

/// The input bounds (expressions of constants, under `base`): the bindings
/// and one `(lo, hi)` per input element (infinite where none is declared).
pub(super) fn bounds(
    cx: &Ctx,
    bounds: &[Option<(Id, Id)>],
    base: &Env,
) -> (Vec<TokenStream>, Vec<TokenStream>) {
    let ids: Vec<Id> = bounds
        .iter()
        .flatten()
        .flat_map(|(lo, hi)| [*lo, *hi])
        .collect();
    let code = iandi_expr::emit::emit_block(cx, &ids, &|name: &str| {
        base.get(name)
            .cloned()
            .unwrap_or_else(|| quote!(::core::f64::NAN))
    });
    let mut outs = code.outputs.iter();
    let pairs = bounds
        .iter()
        .map(|b| {
            let pair = match b {
                Some(_) => outs.next().cloned().zip(outs.next().cloned()),
                None => None,
            };
            match pair {
                Some((lo, hi)) => quote!((#lo, #hi)),
                None => quote!((::core::f64::NEG_INFINITY, ::core::f64::INFINITY)),
            }
        })
        .collect();
    (code.bindings, pairs)
}
