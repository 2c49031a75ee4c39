iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u;
    unknown theta;
    gain k = 1.0;
    reference xs;
    plant { der(x) = theta * u; }
    beta theta = (x - xs)^2 / 2;
    control u = -k * (x - xs);
}
fn main() {}
