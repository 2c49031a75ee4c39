iandi_runtime::design! {
    pub struct Bad;
    state y;
    unmeasured il;
    input u;
    known L = 1.0, C = 1.0;
    gain lambda = 1.0;
    plant { der(il) = (1 - u * y) / L; der(y) = u * il / C; }
    beta il = lambda * y;
    control u = sat(il / y, 0.1, 1);
}
fn main() {}
