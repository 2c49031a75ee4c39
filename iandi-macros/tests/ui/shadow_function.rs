iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u;
    gain sin = 1.0;
    plant { der(x) = u; }
    control u = -x;
}
fn main() {}
