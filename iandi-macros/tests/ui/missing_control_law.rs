iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u, v;
    gain k = 1.0;
    plant { der(x) = u + v; }
    control u = -k * x;
}
fn main() {}
