iandi_runtime::design! {
    pub struct Bad;
    state x1, x2;
    input u;
    unknown theta;
    gain k = 1.0, gamma = 1.0;
    plant { der(x1) = x2; der(x2) = theta / x2 + u; }
    beta theta = gamma * integrate(1 / x2, x2);
    control u = -k * x1 - x2 - est(theta) / x2;
}
fn main() {}
