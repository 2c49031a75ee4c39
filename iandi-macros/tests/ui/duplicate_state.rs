iandi_runtime::design! {
    pub struct Bad;
    state x, x;
    input u;
    gain k = 1.0;
    plant { der(x) = u; }
    control u = -k * x;
}
fn main() {}
