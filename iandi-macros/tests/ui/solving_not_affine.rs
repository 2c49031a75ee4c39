iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u;
    gain k = 1.0;
    plant { der(x) = sin(u) + x; }
    control u solving der(x) = -k * x;
}
fn main() {}
