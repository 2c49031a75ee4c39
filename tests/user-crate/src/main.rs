//! A user's design with only `iandi` in Cargo.toml: `iandi::design!` finds
//! the runtime through the facade, no `crate = ...;` item.

iandi::design! {
    /// The nonlinearly parameterised plant `ẋ = u − e^θ x`.
    pub struct ExpParam;
    state x;
    input u;
    unknown theta;
    gain k = 1.0, gamma = 1.0;
    plant { der(x) = u - exp(theta) * x; }
    beta theta = -gamma * x^2 / 2;
    control u = -k * x + exp(est(theta)) * x;
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let d = ExpParam::derivation();
    println!("{}", d.get("w[0]").ok_or("no w[0]")?.text);
    let design = ExpParam::default();
    let rec = iandi::Simulation::new(&design)
        .theta([1.0])
        .x0([1.0])
        .run(10.0)?;
    let x = rec.require("x")?;
    println!("x(10) = {:.3e}", x[x.len() - 1]);
    println!("channels: {}", rec.names().join(","));
    // 50 runs with θ drawn per run, on lanes and one at a time: the same table
    let m = iandi::Dopri5::new(1e-8, 1e-10);
    let setup = |_i: usize, rng: &mut iandi::Rng| {
        let lp = ExpParam::default().closed_loop([rng.range(-1.0, 1.0)]);
        Ok((lp, [rng.range(-2.0, 2.0), 0.0]))
    };
    let lanes = iandi::sweep_solve(
        50,
        9,
        0.0,
        5.0,
        &m,
        setup,
        |_i, _lp, s| Ok(vec![s.x[0], s.x[1]]),
        &["x", "theta_hat"],
        false,
    );
    let lone = iandi::sweep(
        50,
        9,
        |i, rng| {
            let (lp, x0) = setup(i, rng)?;
            let s = iandi::solve(&lp, 0.0, x0, 5.0, &m, |_, _| {})?;
            Ok(vec![s.x[0], s.x[1]])
        },
        &["x", "theta_hat"],
        false,
    );
    let same = lanes.to_csv_string() == lone.to_csv_string();
    println!(
        "lanes: {} runs, same as one at a time: {same}",
        lanes.n_ok()
    );
    Ok(())
}
