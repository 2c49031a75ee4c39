iandi_runtime::design! {
    pub struct Bad;
    state x1, x2;
    input u;
    unknown theta[2];
    gain k = 1.0, gamma = 1.0;
    let psi = [x1, x2, x1 * x2];
    plant { der(x1) = x2; der(x2) = dot(psi, theta) + u; }
    beta theta = gamma * [x1, x2];
    control u = -k * x1 - x2;
}
fn main() {}
