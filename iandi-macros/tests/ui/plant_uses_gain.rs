iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u;
    gain k = 1.0;
    plant { der(x) = -k * x + u; }
    control u = -k * x;
}
fn main() {}
