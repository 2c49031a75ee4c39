iandi_runtime::design! {
    /// Example 1 with a hand-written update law that forgot the factor k
    /// (paper (18): w = gamma k x^3).
    pub struct Bad;
    state x;
    input u;
    unknown theta;
    gain k = 2.0, gamma = 1.0;
    plant { der(x) = theta * x^2 + u; }
    beta theta = gamma * x^3 / 3;
    update theta = gamma * x^3;
    control u = -k * x - est(theta) * x^2;
}
fn main() {}
