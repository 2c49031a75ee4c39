iandi_runtime::design! {
    pub struct Bad;
    state x;
    input u;
    gain k = 1.0;
    reference xs order 1;
    plant { der(x) = u; }
    control u = der2(xs) + der(xs) - k * (x - xs);
}
fn main() {}
