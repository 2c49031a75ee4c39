iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u;
    unknown theta;
    gain k = 1.0;
    plant { der(x) = theta * x^2 + u; }
    control u = -k * x - est(theta) * x^2;
}
fn main() {}
