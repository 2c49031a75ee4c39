iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u;
    gain k = 1.0;
    plant { der(x) = u; }
    control u = -k * x;
    control u = -2 * k * x;
}
fn main() {}
