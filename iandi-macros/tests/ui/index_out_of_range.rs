iandi_runtime::design! {
    pub struct Bad;
    state x[2];
    input u[2];
    gain k = 1.0;
    plant { der(x) = u; }
    control u = [-k * x[0], -k * x[2]];
}
fn main() {}
