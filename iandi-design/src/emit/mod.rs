//! Code generation: the API of docs/ARCHITECTURE.md §3 (struct, consts, pure
//! array methods, `Design` impl, `<Name>Loop` and its `LaneSystem` impl,
//! `&'static Derivation`).
//!
//! The emitter only chooses and prints: the laws, the closed-loop candidates
//! and the verdicts come from [`Derived`]. Bodies come from the expression
//! emitter (`iandi_expr::emit`, CSE'd, fully parenthesised). Everything
//! iterates over `Vec`s and `BTreeMap`s: the output is deterministic.

mod bodies;
mod closed_loop;
mod consts;
mod derivation;
mod design_impl;
mod env;
mod fields;
mod gen;
mod lanes;
mod literal;
mod lower;
mod methods;

use crate::ast::Design;
use crate::derive::Derived;
use bodies::Bodies;
use gen::Gen;
use proc_macro2::TokenStream;
use quote::quote;

/// The generated code of a derived design.
pub fn emit(d: &Design, x: &Derived) -> TokenStream {
    let g = Gen::new(d, x);
    let bodies = match Bodies::new(x, &g.krate) {
        Ok(b) => b,
        Err(missing) => {
            let msg = format!(
                "design! internal error: symbols without a binding in generated code: {}",
                missing.join(", ")
            );
            return syn::Error::new(g.name_span, msg).to_compile_error();
        }
    };
    let derivation = g.derivation();
    let ty = g.struct_and_default(&derivation.docs);
    let consts = g.consts();
    let estimator = g.estimator_methods(&bodies);
    let model = g.model_methods(&bodies);
    let loop_methods = g.loop_methods(&bodies);
    let design_impl = g.design_impl();
    let loop_type = g.loop_type();
    let lane_system = g.lane_system(&bodies);
    let name = &g.name;
    let derivation_fn = &derivation.function;
    let warning = unstable_warning(d, x);
    let allow = allow_generated();
    quote! {
        #ty

        #allow
        impl #name {
            #warning
            #consts
            #derivation_fn
            #estimator
            #model
            #loop_methods
        }

        #design_impl
        #loop_type
        #lane_system
    }
}

/// The lints generated impls are exempt from (the laws are printed mechanically:
/// symbol names as written, every operand parenthesised, arguments a method may not read).
fn allow_generated() -> TokenStream {
    quote! {
        #[allow(
            non_snake_case,
            unused_variables,
            unused_parens,
            clippy::all,
            clippy::pedantic,
            clippy::nursery
        )]
    }
}

/// A design whose z = 0 repels compiles with a warning at its first β (stable
/// proc macros cannot warn: the well-known use of a `#[deprecated]` item,
/// through `proc_macro_warning`, inside the type's `impl`).
fn unstable_warning(d: &Design, x: &Derived) -> Option<TokenStream> {
    let why = x.structure.unstable()?;
    let span = d
        .betas
        .first()
        .map(|b| b.sp.start)
        .or(d.name.as_ref().map(|n| n.1))
        .unwrap_or_else(proc_macro2::Span::call_site);
    let w = proc_macro_warning::FormattedWarning::new_deprecated(
        "__iandi_unstable",
        format!("design! warning: {why}"),
        span,
    );
    Some(quote!(#w))
}
