iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u;
    gain k = 1.0;
    plant { der(x) = (sin(x)^2 + cos(x)^2 - 1) * u + x; }
    control u solving der(x) = -k * x;
}
fn main() {}
