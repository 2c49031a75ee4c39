iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u;
    unknown theta;
    gain k = 1.0, gamma = 1.0;
    plant { der(x) = theta * x^2 + u; }
    beta theta = gamma * x^3 / 3;
    control u = -k * x - theta * x^2;
}
fn main() {}
