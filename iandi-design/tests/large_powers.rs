//! Designs with large powers of affine forms derive in moments and small:
//! `integrate` keeps the factored antiderivative, A is read off ż expanded
//! in z only, and the readable forms try no expansion past their budget.
//! Before, `(x+1)^100*(y+1)^100` aborted `iandi derive` at 6.6 GB and
//! `integrate((x+1)^1000, x)` took 12 s and 1.7 GB.

use iandi_design::derive_text;
use std::time::{Duration, Instant};

fn design(name: &str, regressor: &str) -> String {
    format!(
        "pub struct {name}; state x, y; input u; unknown theta; gain k = 1.0, gamma = 1.0;
         plant {{ der(x) = theta * {regressor} + u; der(y) = -y; }}
         beta theta = gamma * integrate({regressor}, x);
         control u = -k * x - est(theta) * {regressor};"
    )
}

#[test]
fn large_powers_of_affine_forms_derive_quickly_into_short_laws() {
    for (name, regressor, beta) in [
        (
            "Product",
            "(x + 1)^100 * (y + 1)^100",
            "gamma*((x + 1)^101/101 - 1/101)*(y + 1)^100",
        ),
        (
            "Shifted",
            "(x + y + 1)^60",
            "gamma*((x + y + 1)^61/61 - (y + 1)^61/61)",
        ),
        (
            "Thousand",
            "(x + 1)^1000",
            "gamma*((x + 1)^1001/1001 - 1/1001)",
        ),
    ] {
        let start = Instant::now();
        let (_, d) = derive_text(&design(name, regressor)).unwrap_or_else(|e| {
            panic!(
                "{name}: {:?}",
                e.iter().map(|e| e.to_string()).collect::<Vec<_>>()
            )
        });
        let took = start.elapsed();
        // a generous bound (2 loaded cores, a debug build): the old cost was
        // minutes and gigabytes, today's is well under a second
        assert!(took < Duration::from_secs(30), "{name}: {took:?}");
        let law = d
            .laws
            .iter()
            .find(|l| l.name == "beta[0]")
            .unwrap_or_else(|| panic!("{name}: no beta[0]"));
        assert_eq!(d.cx.to_text(law.id), beta, "{name}");
        // exact where the expanded monomials cancelled: the form is -1 at
        // x = -2, y = 0, so beta = ((-1)^(n+1) - 1)/(n+1) = -2/(n+1)
        let v =
            d.cx.eval(law.id, &|s| match s {
                "x" => Some(-2.0),
                "y" => Some(0.0),
                "gamma" => Some(1.0),
                _ => None,
            })
            .unwrap();
        let n: f64 = if name == "Thousand" {
            1001.0
        } else if name == "Shifted" {
            61.0
        } else {
            101.0
        };
        let exact = -2.0 / n;
        assert!((v - exact).abs() <= 1e-15, "{name}: {v} against {exact}");
        let s = d.structure.to_string();
        assert!(
            s.contains("negative semidefinite (symbolic)"),
            "{name}: {s}"
        );
    }
}
