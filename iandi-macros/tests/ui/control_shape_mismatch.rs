iandi_runtime::design! {
    pub struct Bad;
    state x[2];
    input u;
    gain k = 1.0;
    plant { der(x) = [x[1], u]; }
    control u = -k * x;
}
fn main() {}
