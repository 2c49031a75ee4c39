// Example 1 (section 2 of the paper, eqs. 14–20) as a `design!` block.

iandi_runtime::design! {
    /// Example 1 (section 2): `ẋ = θx² + u` with θ unknown, β = γx³/3,
    /// control `u = −kx − θ̂_est x²` (17).
    pub struct Example1;
    state x;
    input u;
    unknown theta;
    gain k = 1.0, gamma = 1.0;
    plant { der(x) = theta * x^2 + u; }
    beta theta = gamma * x^3 / 3;
    control u = -k * x - est(theta) * x^2;
}
