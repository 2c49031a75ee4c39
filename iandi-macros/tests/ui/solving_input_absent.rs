iandi_runtime::design! {
    pub struct Bad;
    state x1, x2;
    input u;
    gain k = 1.0;
    plant { der(x1) = x2; der(x2) = u; }
    control u solving der(x1) = -k * x1;
}
fn main() {}
