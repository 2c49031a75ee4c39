iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u;
    gain k = 1.0;
    plant { der(x) = u; }
    control u = -k * sat(x, 1);
}
fn main() {}
