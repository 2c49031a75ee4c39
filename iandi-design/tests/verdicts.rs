//! The verdicts of the checks of ż as data: the paper designs, a design whose
//! invariance only holds numerically, one without estimates, and one whose
//! update law breaks invariance.

mod common;

use iandi_design::derive::verdict::*;
use iandi_design::derive::Derived;
use iandi_design::{derive_text, derive_tokens};

fn paper(name: &str) -> Derived {
    let (_, path) = common::PAPER.iter().find(|(n, _)| *n == name).unwrap();
    derive_tokens(common::design_tokens(path))
        .map(|(_, d)| d)
        .map_err(|_| ())
        .expect("derives")
}

fn design(src: &str) -> Result<Derived, Vec<syn::Error>> {
    derive_text(src).map(|(_, d)| d)
}

/// The definiteness of a symmetric A, or `None` for any other structure.
fn definiteness(s: &Structure) -> Option<&Definiteness> {
    match s {
        Structure::Linear(Linear {
            symmetry: Symmetry::Symbolic(d) | Symmetry::Sampled(_, d),
            ..
        }) => Some(d),
        _ => None,
    }
}

#[test]
fn paper_designs_are_invariant_symbolically() {
    for (name, _) in common::PAPER {
        assert_eq!(paper(name).invariance, Invariance::Symbolic, "{name}");
    }
}

#[test]
fn example1_and_wing_rock_have_a_rank_one_negative_semidefinite_a() {
    for (name, pivot_text) in [("example1", "-gamma*x^4"), ("wing_rock", "-gamma")] {
        let x = paper(name);
        let Some(Definiteness::NegativeSemidefinite {
            sampling,
            eigenvalues,
            rank_one:
                Some(RankOne::Symbolic {
                    pivot: 0,
                    pivot_text: p,
                    proof,
                }),
            not_finite: 0,
        }) = definiteness(&x.structure)
        else {
            panic!("{name}: {:?}", x.structure);
        };
        assert_eq!(p, pivot_text, "{name}");
        // the pivot's sign is shown (-gamma < 0; -gamma*x^4 <= 0 for a 1x1 A):
        // the verdict is symbolic, and says so
        assert!(proof.is_some(), "{name}");
        let text = x.structure.to_string();
        assert!(text.contains("negative semidefinite (symbolic)"), "{text}");
        assert!(!text.contains("(numerically"), "{text}");
        assert_eq!(sampling.points, 32, "{name}");
        assert_eq!(sampling.region, REGION);
        assert!(
            eigenvalues.max <= 1e-9 * eigenvalues.min.abs().max(1.0),
            "{name}"
        );
        assert!(matches!(
            x.structure,
            Structure::Linear(Linear {
                symmetry: Symmetry::Symbolic(_),
                ..
            })
        ));
    }
}

#[test]
fn boost_a_is_not_symmetric_and_visual_servo_not_linear() {
    let boost = paper("boost").structure;
    let Structure::Linear(l) = &boost else {
        panic!("{boost:?}")
    };
    assert_eq!(l.symmetry, Symmetry::NotSymmetric);
    assert_eq!(l.a.len(), 2);
    let vs = paper("visual_servo").structure;
    assert!(
        matches!(
            vs,
            Structure::NotLinear(Nonlinear {
                why: Nonlinearity::Degree { .. },
                ..
            })
        ),
        "{vs:?}"
    );
}

#[test]
fn a_law_the_simplifier_cannot_reduce_is_checked_at_sampled_points() {
    let x = design(
        "pub struct Ex1Tanh;
        state x;
        input u;
        unknown theta;
        gain k = 2.0, gamma = 1.5;
        plant { der(x) = theta * x^2 + u; }
        beta theta = gamma * x^3 / 3;
        update theta = gamma * k * x^3 * tanh(x) * (exp(2 * x) + 1) / (exp(2 * x) - 1);
        control u = -k * x - est(theta) * x^2;",
    )
    .map_err(|_| ())
    .expect("derives");
    let Invariance::Sampled {
        sampling,
        tolerance,
    } = x.invariance
    else {
        panic!("{:?}", x.invariance)
    };
    assert_eq!(sampling.points, 200);
    assert_eq!(sampling.region, REGION);
    assert_eq!(tolerance, 1e-8);
}

#[test]
fn no_estimates_no_structure() {
    let x = design(
        "pub struct Planar;
        state x[2];
        input u[2];
        known b = 0.5;
        gain k = 2.0;
        plant { der(x) = [[1, b], [0, 2]] * u; }
        manifold s = x;
        control u solving der(s) = -k * s;",
    )
    .map_err(|_| ())
    .expect("derives");
    assert_eq!(x.structure, Structure::NoEstimates);
    assert!(x.structure.a().is_none());
}

#[test]
fn a_violated_invariance_is_an_error_at_the_update_law() {
    let errs = design(
        "pub struct Bad;
        state x;
        input u;
        unknown theta;
        gain k = 2.0, gamma = 1.0;
        plant { der(x) = theta * x^2 + u; }
        beta theta = gamma * x^3 / 3;
        update theta = gamma * x^3;
        control u = -k * x - est(theta) * x^2;",
    )
    .err()
    .expect("not invariant");
    assert_eq!(errs.len(), 1);
    assert!(
        errs[0]
            .to_string()
            .starts_with("the manifold z = 0 is not invariant: zdot[0] at z = 0"),
        "{}",
        errs[0]
    );
}

/// Example 1 with the update law `update`.
fn example1_with_update(update: &str) -> Result<Derived, Vec<syn::Error>> {
    design(&format!(
        "pub struct Ex1;
        state x;
        input u;
        unknown theta;
        gain k = 2.0, gamma = 1.5;
        plant {{ der(x) = theta * x^2 + u; }}
        beta theta = gamma * x^3 / 3;
        update theta = {update};
        control u = -k * x - est(theta) * x^2;"
    ))
}

#[test]
fn breaks_away_from_the_unit_box_are_found() {
    // Each agrees with the invariant law gamma*k*x^3 for |x| <= 1.5: the
    // check samples signals up to 1500 in size.
    for update in [
        "sat(gamma*k*x^3, -10, 10)",
        "gamma*k*x^3 + ite(x > 1000, x, 0)",
        "gamma*k*x^3 + max(x - 10, 0)",
        "gamma*k*x^3 + ln(x - 100)",
    ] {
        let errs = example1_with_update(update)
            .err()
            .unwrap_or_else(|| panic!("{update}: accepted"));
        assert!(
            errs[0]
                .to_string()
                .starts_with("the manifold z = 0 is not invariant"),
            "{update}: {}",
            errs[0]
        );
    }
    assert_eq!(
        example1_with_update("gamma*k*x^3")
            .map(|d| d.invariance)
            .ok(),
        Some(Invariance::Symbolic)
    );
}

#[test]
fn an_invariance_that_cannot_be_checked_is_an_error_unless_assumed() {
    let law = "gamma*k*x^3 + ln(-1 - x^2)";
    let errs = example1_with_update(law).err().expect("an error");
    let msg = errs[0].to_string();
    assert!(msg.contains("was not checked"), "{msg}");
    assert!(msg.contains("`assume invariance;`"), "{msg}");
    let assumed = design(&format!(
        "pub struct Ex1;
        state x;
        input u;
        unknown theta;
        gain k = 2.0, gamma = 1.5;
        plant {{ der(x) = theta * x^2 + u; }}
        beta theta = gamma * x^3 / 3;
        update theta = {law};
        control u = -k * x - est(theta) * x^2;
        assume invariance;"
    ))
    .map_err(|_| ())
    .expect("derives");
    assert!(
        matches!(assumed.invariance, Invariance::Assumed { attempts: 2000 }),
        "{:?}",
        assumed.invariance
    );
    assert!(assumed.invariance.to_string().starts_with("assumed"));
}

#[test]
fn a_nonlinear_zdot_gets_an_attractivity_verdict() {
    // xdot = u - e^theta x, zdot = gamma x^2 (e^(theta_est - z) - e^theta_est).
    let x = design(
        "pub struct Expo;
        state x;
        input u;
        unknown theta;
        gain k = 1.0, gamma = 2.0;
        plant { der(x) = u - exp(theta) * x; }
        beta theta = -gamma * x^2 / 2;
        control u = -k * x + exp(est(theta)) * x;",
    )
    .map_err(|_| ())
    .expect("derives");
    let Structure::NotLinear(n) = &x.structure else {
        panic!("{:?}", x.structure)
    };
    let Slope::Symbolic { text, strict } = &n.slope else {
        panic!("{:?}", n.slope)
    };
    assert!(!strict, "x^2 vanishes at x = 0");
    assert!(
        text.contains("gamma") && text.contains("exp(theta_est)"),
        "{text}"
    );
    let Dissipation::Symbolic { slope } = &n.dissipation else {
        panic!("{:?}", n.dissipation)
    };
    assert!(slope.contains("exp(theta_est - z)"), "{slope}");
    assert!(n.unstable.is_none());
    let text = x.structure.to_string();
    assert!(text.contains("z*zdot <= 0 for every z (symbolic"), "{text}");
}

#[test]
fn per_unknown_gains_give_a_scaled_symmetric_a_and_its_lyapunov_function() {
    // Mass-spring-damper with unknown stiffness and damping, one gain each:
    // A = -diag(g1, g2) phi phi^T with phi = (x1, x2).
    let x = design(
        "pub struct Msd;
        state x1, x2;
        input u;
        unknown ks, cd;
        gain k1 = 1.0, k2 = 2.0, g1 = 3.0, g2 = 5.0;
        plant { der(x1) = x2; der(x2) = u - ks * x1 - cd * x2; }
        beta ks = -g1 * x1 * x2;
        beta cd = -g2 * x2^2 / 2;
        control u = -k1 * x1 - k2 * x2 + est(ks) * x1 + est(cd) * x2;",
    )
    .map_err(|_| ())
    .expect("derives");
    let Structure::Linear(Linear {
        symmetry: Symmetry::Scaled {
            gains,
            definiteness,
        },
        unstable: None,
        ..
    }) = &x.structure
    else {
        panic!("{}", x.structure)
    };
    assert_eq!(gains, &["g1", "g2"]);
    assert!(
        matches!(definiteness, Definiteness::NegativeSemidefinite { .. }),
        "{definiteness:?}"
    );
    let text = x.structure.to_string();
    assert!(
        text.contains("the Lyapunov function z^T diag(1/(g1), 1/(g2)) z"),
        "{text}"
    );
    assert!(!text.contains("not symmetric;"), "{text}");
}

#[test]
fn an_unstable_design_is_flagged() {
    // beta = gamma/x: zdot = +gamma z.
    let x = design(
        "pub struct Unstable;
        state x;
        input u;
        unknown theta;
        gain k = 2.0, gamma = 1.5;
        plant { der(x) = theta * x^2 + u; }
        beta theta = gamma / x;
        control u = -k * x - est(theta) * x^2;",
    )
    .map_err(|_| ())
    .expect("derives");
    let Some(Unstable::Symbolic { text }) = x.structure.unstable() else {
        panic!("{}", x.structure)
    };
    assert_eq!(text, "gamma");
    assert!(x.structure.to_string().contains("UNSTABLE: z = 0 repels"));
    // A = gamma (2 + sin x) > 0: sin has no sign, the sampled points show it.
    let x = design(
        "pub struct Unstable2;
        state x;
        input u;
        unknown theta;
        gain k = 2.0, gamma = 1.5;
        plant { der(x) = theta + u; }
        beta theta = -gamma * (2 * x - cos(x));
        control u = -k * x - est(theta);",
    )
    .map_err(|_| ())
    .expect("derives");
    let Some(Unstable::Sampled { sampling, what }) = x.structure.unstable() else {
        panic!("{}", x.structure)
    };
    assert_eq!(sampling.points, 32);
    assert_eq!(*what, "the largest eigenvalue of A (of its symmetric form)");
    // Example 1 is not flagged.
    assert!(paper("example1").structure.unstable().is_none());
}

#[test]
fn verdicts_name_no_placeholder_symbols() {
    // A rank-one verdict said "A = -c v v^T", where c may be a user's name.
    for (name, _) in common::PAPER {
        let s = paper(name).structure.to_string();
        assert!(!s.contains("-c v v^T"), "{name}: {s}");
    }
}

/// β = γ∫(x+1)^n dx gives A = −γ(x+1)^{2n}, ≤ 0 everywhere: the verdict is
/// the sign rules' proof, not the samples (which, expanded, said "not
/// negative semidefinite everywhere" for n = 10…200).
#[test]
fn a_power_regressor_is_negative_semidefinite_by_its_signs() {
    for n in [10, 100] {
        let src = format!(
            "pub struct Power; state x; input u; unknown theta; gain k = 1.0, gamma = 1.0;
             plant {{ der(x) = theta * (x + 1)^{n} + u; }}
             beta theta = gamma * integrate((x + 1)^{n}, x);
             control u = -k * x - est(theta) * (x + 1)^{n};"
        );
        let d = design(&src).unwrap_or_else(|e| panic!("{n}: {e:?}"));
        let text = d.structure.to_string();
        assert!(
            text.contains("negative semidefinite (symbolic)"),
            "{n}: {text}"
        );
        assert!(text.contains("<= 0"), "{n}: {text}");
    }
}

/// A = -gamma*x^x is finite only for x > 0 (and at negative integers; it is
/// +gamma at x = -1): the sampled verdict says at how many points it could
/// not look, instead of a plain "negative semidefinite".
#[test]
fn a_sampled_verdict_says_where_a_was_not_finite() {
    let d = design(
        "pub struct SelfPower; state x; input u; unknown theta; gain k = 1.0, gamma = 1.0;
         plant { der(x) = theta * x^x + u; }
         beta theta = gamma * x;
         control u = -k * x - est(theta) * x^x;",
    )
    .unwrap_or_else(|e| panic!("{:?}", e.iter().map(|e| e.to_string()).collect::<Vec<_>>()));
    let s = d.structure.to_string();
    assert!(s.contains("-gamma*x^x"), "{s}");
    assert!(s.contains("negative semidefinite (numerically"), "{s}");
    assert!(s.contains("but A is not finite at the other"), "{s}");
    let Some(Definiteness::NegativeSemidefinite {
        not_finite,
        sampling,
        ..
    }) = definiteness(&d.structure)
    else {
        panic!("{s}");
    };
    assert!(*not_finite > 0 && sampling.points + not_finite == 32, "{s}");
}
