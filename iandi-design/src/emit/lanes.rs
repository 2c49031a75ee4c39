//! The closed loop on lanes: `<Name>Lanes<W>` (the parameters of `W` runs, one
//! lane a run) and `impl LaneSystem for <Name>Loop`, whose `rhs_lanes` is the
//! closed-loop program of `closed_loop_rhs` lowered on the runtime's `Lanes<W>`
//! (lane `l` computes bit for bit what `closed_loop_rhs` computes for run `l`).

use super::bodies::Bodies;
use super::gen::Gen;
use super::literal::usize_lit;
use super::methods::each;
use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

impl Gen<'_> {
    /// `<Name>Lanes<W>` and the `LaneSystem` impl of `<Name>Loop`.
    pub(super) fn lane_system(&self, b: &Bodies) -> TokenStream {
        let (loop_name, vis, krate) = (&self.loop_name, &self.vis, &self.krate);
        let lanes_name = format_ident!("{}Lanes", self.name);
        let sz = &self.sz;
        let (ln, lny, lq, lp, lr, lnc) = (&sz.ln, &sz.lny, &sz.lq, &sz.lp, &sz.lr, &sz.lnc);
        let lane = quote!(#krate::Lanes<W>);
        let doc = format!(
            " The parameters of `W` runs of [`{}`], one lane a run: what its \
             `LaneSystem::rhs_lanes` reads (gathered once when a run enters a lane).",
            self.loop_name
        );
        let fields: Vec<Ident> = self
            .x
            .parameters
            .iter()
            .map(|p| Ident::new(&p.name, p.span))
            .collect();
        let field_docs = self
            .x
            .parameters
            .iter()
            .map(|p| format!(" `{}` of each run's design.", p.name));
        let xc_x = each(sz.n, |k| quote!(xc[#k]));
        let xc_h = (0..sz.q).map(|i| {
            let i = usize_lit(sz.n + i);
            quote!(xc[#i])
        });
        let est_sum = each(sz.q, |i| quote!(theta_hat[#i] + __b[#i]));
        let measure_idx = self.measure_idx();
        let read_reference = if self.x.names.refs.is_empty() {
            quote! { let r: [#lane; 0] = []; }
        } else {
            quote! {
                let __r: [[f64; #lr]; W] = ::core::array::from_fn(|l| (runs[l].reference)(t.0[l]));
                let r: [#lane; #lr] = ::core::array::from_fn(|i| #krate::Lanes(::core::array::from_fn(|l| __r[l][i])));
            }
        };
        let (beta, closed_loop) = (&b.lanes_beta, &b.lanes_closed_loop);
        let allow = super::allow_generated();
        quote! {
            #[doc = #doc]
            #[derive(Clone, Copy, Debug)]
            #[allow(non_snake_case)]
            #vis struct #lanes_name<const W: usize> {
                #(#[doc = #field_docs] pub #fields: #lane,)*
                /// True values of the estimated quantities of each run.
                pub __theta: [#lane; #lq],
                /// True values of the uncertain constants of each run.
                pub __uncertain: [#lane; #lp],
            }

            #allow
            impl<R: Fn(f64) -> [f64; #lr]> #krate::LaneSystem<#lnc> for #loop_name<R> {
                type Params<const W: usize> = #lanes_name<W>;

                fn lane_params<const W: usize>(runs: [&Self; W]) -> #lanes_name<W> {
                    #lanes_name {
                        #(#fields: #krate::Lanes(::core::array::from_fn(|l| runs[l].design.#fields)),)*
                        __theta: ::core::array::from_fn(|i| #krate::Lanes(::core::array::from_fn(|l| runs[l].theta[i]))),
                        __uncertain: ::core::array::from_fn(|i| #krate::Lanes(::core::array::from_fn(|l| runs[l].uncertain[i]))),
                    }
                }

                #[inline]
                fn rhs_lanes<const W: usize>(__p: &#lanes_name<W>, runs: [&Self; W], t: #lane, xc: &[#lane; #lnc]) -> [#lane; #lnc] {
                    #read_reference
                    let theta = &__p.__theta;
                    let uncertain = &__p.__uncertain;
                    let x: [#lane; #ln] = [#(#xc_x),*];
                    let theta_hat: [#lane; #lq] = [#(#xc_h),*];
                    let y: [#lane; #lny] = [#(x[#measure_idx]),*];
                    let __b: [#lane; #lq] = { #beta };
                    let __e: [#lane; #lq] = [#(#est_sum),*];
                    #closed_loop
                }
            }
        }
    }
}
