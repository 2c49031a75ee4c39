// DC–DC boost converter with output feedback (section 5, Proposition 2) as a
// `design!` block.

iandi_runtime::design! {
    /// Boost converter (section 5): output voltage `y` measured, inductor current
    /// `il` unmeasured, input voltage `E` unknown; β = [λ1 y, λ2 y] gives the
    /// update law (36) and `ż = [[0, −λ1u/C], [1/L, −λ2u/C]] z` (37).
    pub struct Boost;
    state y;
    unmeasured il;
    input u in [eps, 1];
    unknown E;
    known L = 1.36e-3, C = 94e-6, R = 120.0;
    gain lambda1 = 0.2, lambda2 = 1.0, eps = 0.1;
    reference ys;
    plant {
        der(il) = (E - u * y) / L;
        der(y) = (-y / R + u * il) / C;
    }
    beta E = lambda1 * y;
    beta il = lambda2 * y;
    control u = sat(est(E) / ys, eps, 1);
}
