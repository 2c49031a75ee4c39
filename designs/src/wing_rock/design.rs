// Wing rock elimination (section 3 of the paper, eqs. 21–24) as a `design!` block.

iandi_runtime::design! {
    /// Wing rock (section 3): roll angle `x1`, roll rate `x2`, aileron angle `x3`;
    /// θ ∈ R⁵ unknown, β = γ∫ψ dx2 gives `ż = −γψψᵀz` (24) and the control
    /// makes `ζ̇ = −(λ + εδ2²)ζ − δ2ψᵀz` (23).
    pub struct WingRock;
    state x1, x2, x3;
    input u;
    unknown theta[5];
    known tau = 1.0 / 15.0;
    gain k1 = 25.0, k2 = 10.0, gamma = 100.0, lambda = 5.0, eps = 1e-4;
    let psi = [1, x1, x2, abs(x1) * x2, abs(x2) * x2];
    plant {
        der(x1) = x2;
        der(x2) = x3 + dot(psi, theta);
        der(x3) = (u - x3) / tau;
    }
    beta theta = gamma * integrate(psi, x2);
    manifold zeta = x3 + k1 * x1 + k2 * x2 + dot(psi, est(theta));
    control u solving der(zeta) = -(lambda + eps * diff(zeta, x2)^2) * zeta;
}
