iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u;
    uncertain b nominal b_m = 2.0;
    gain k = 1.0;
    plant { der(x) = b * u; }
    control u = -k * x / b;
}
fn main() {}
