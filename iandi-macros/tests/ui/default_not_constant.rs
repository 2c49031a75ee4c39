iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u;
    gain k1 = 2.0, k2 = 2 * k1;
    plant { der(x) = u; }
    control u = -k1 * x - k2 * x^3;
}
fn main() {}
