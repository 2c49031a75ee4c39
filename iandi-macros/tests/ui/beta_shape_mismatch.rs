iandi_runtime::design! {
    pub struct Bad;
    state x1, x2;
    input u;
    unknown theta[2];
    gain k = 1.0, gamma = 1.0;
    plant { der(x1) = x2; der(x2) = theta[0] * x1 + theta[1] * x2 + u; }
    beta theta = gamma * x2 * x1;
    control u = -k * x1 - x2 - est(theta)[0] * x1;
}
fn main() {}
