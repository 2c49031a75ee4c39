iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u;
    gain k = "fast";
    plant { der(x) = u; }
    control u = -k * x;
}
fn main() {}
