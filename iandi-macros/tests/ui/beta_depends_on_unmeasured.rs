iandi_runtime::design! {
    pub struct Bad;
    state y;
    unmeasured il;
    input u;
    known L = 1.0, C = 1.0;
    gain k = 1.0;
    plant { der(il) = -u * y / L; der(y) = u * il / C; }
    beta il = k * il;
    control u = 0.5;
}
fn main() {}
