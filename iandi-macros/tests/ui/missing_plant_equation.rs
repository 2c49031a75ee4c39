iandi_runtime::design! {
    pub struct Bad;
    state x1, x2;
    input u;
    gain k = 1.0;
    plant { der(x1) = x2; }
    control u = -k * x1;
}
fn main() {}
