// Visual servoing with an uncalibrated camera (section 4, Proposition 1) as a
// `design!` block.

iandi_runtime::design! {
    /// Visual servo (section 4): image position `x`, camera angle θ unknown, scale
    /// `a` uncertain with known lower bound `a_m`; β = |s|²/2 gives the update law
    /// `θ̂̇ = sᵀ(s + ẋ* + ẍ*)` (27) and `ż = −|s|²((a/a_m) cos z − 1)`.
    pub struct VisualServo;
    state x[2];
    input u[2];
    unknown theta;
    uncertain a nominal a_m = 0.5;
    reference xs[2] order 2;
    plant { der(x) = a * rot(theta) * u; }
    let s = x - xs - der(xs);
    beta theta = norm2(s) / 2;
    control u = -rot(-est(theta)) * s / a_m;
}
