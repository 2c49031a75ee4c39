//! The Butcher tableaus as data: every order condition of the propagated and the
//! embedded solution, and the continuous extensions (dense output) of the 5(4) pairs.
//!
//! A mistyped digit in a coefficient breaks one of these conditions by far more
//! than the tolerance (the coefficients carry 16 significant digits).

use iandi_runtime::tableau::{
    dopri5_dense_weights, tsit5_dense_weights, ButcherTableau, DOPRI5, RK4, TSIT5,
};

const TOL: f64 = 1e-14;

type Vector<const S: usize> = [f64; S];

fn mat_vec<const S: usize>(a: &[[f64; S]; S], v: &Vector<S>) -> Vector<S> {
    core::array::from_fn(|i| (0..S).map(|j| a[i][j] * v[j]).sum())
}

fn mul<const S: usize>(u: &Vector<S>, v: &Vector<S>) -> Vector<S> {
    core::array::from_fn(|i| u[i] * v[i])
}

fn pow<const S: usize>(v: &Vector<S>, k: i32) -> Vector<S> {
    core::array::from_fn(|i| v[i].powi(k))
}

fn dot<const S: usize>(u: &Vector<S>, v: &Vector<S>) -> f64 {
    u.iter().zip(v).map(|(a, b)| a * b).sum()
}

/// The order conditions of an explicit Runge–Kutta method with nodes `c`, matrix `a`
/// and weights `b`, one per rooted tree up to order 5 (1, 1, 2, 4 and 9 trees), as
/// `(order, tree, Σ b Φ(tree) − 1/γ(tree))`; the weights may depend on θ, in which
/// case the right-hand side is `θ^order / γ`.
fn order_conditions<const S: usize>(
    tab: &ButcherTableau<S>,
    b: &Vector<S>,
    theta: f64,
) -> Vec<(u32, &'static str, f64)> {
    let (a, c) = (&tab.a, &tab.c);
    let one = [1.0; S];
    let ac = mat_vec(a, c);
    let ac2 = mat_vec(a, &pow(c, 2));
    let aac = mat_vec(a, &ac);
    let rows: [(u32, &str, f64, f64); 17] = [
        (1, "1", dot(b, &one), 1.0),
        (2, "c", dot(b, c), 2.0),
        (3, "c²", dot(b, &pow(c, 2)), 3.0),
        (3, "Ac", dot(b, &ac), 6.0),
        (4, "c³", dot(b, &pow(c, 3)), 4.0),
        (4, "c·Ac", dot(b, &mul(c, &ac)), 8.0),
        (4, "Ac²", dot(b, &ac2), 12.0),
        (4, "AAc", dot(b, &aac), 24.0),
        (5, "c⁴", dot(b, &pow(c, 4)), 5.0),
        (5, "c²·Ac", dot(b, &mul(&pow(c, 2), &ac)), 10.0),
        (5, "c·Ac²", dot(b, &mul(c, &ac2)), 15.0),
        (5, "c·AAc", dot(b, &mul(c, &aac)), 30.0),
        (5, "Ac·Ac", dot(b, &mul(&ac, &ac)), 20.0),
        (5, "Ac³", dot(b, &mat_vec(a, &pow(c, 3))), 20.0),
        (5, "A(c·Ac)", dot(b, &mat_vec(a, &mul(c, &ac))), 40.0),
        (5, "AAc²", dot(b, &mat_vec(a, &ac2)), 60.0),
        (5, "AAAc", dot(b, &mat_vec(a, &aac)), 120.0),
    ];
    rows.iter()
        .map(|&(p, tree, lhs, gamma)| (p, tree, lhs - theta.powi(p as i32) / gamma))
        .collect()
}

/// Largest violation of the conditions up to `order`, and the smallest violation of
/// the conditions of order `order + 1` (so that a claimed order is also not more).
fn check_order<const S: usize>(tab: &ButcherTableau<S>, b: &Vector<S>, order: u32, what: &str) {
    for (p, tree, r) in order_conditions(tab, b, 1.0) {
        if p <= order {
            assert!(
                r.abs() < TOL,
                "{} {what}: order condition {tree} (order {p}) off by {r:e}",
                tab.name
            );
        }
    }
    if order < 5 {
        let worst = order_conditions(tab, b, 1.0)
            .into_iter()
            .filter(|(p, _, _)| *p == order + 1)
            .map(|(_, _, r)| r.abs())
            .fold(0.0, f64::max);
        assert!(
            worst > 1e-6,
            "{} {what} satisfies the order {} conditions too ({worst:e})",
            tab.name,
            order + 1
        );
    }
}

fn check_tableau<const S: usize>(tab: &ButcherTableau<S>) {
    for i in 0..S {
        let row: f64 = tab.a[i].iter().sum();
        assert!(
            (row - tab.c[i]).abs() < TOL,
            "{}: row {i} of a sums to {row}, c = {}",
            tab.name,
            tab.c[i]
        );
        for j in i..S {
            assert_eq!(
                tab.a[i][j], 0.0,
                "{}: a[{i}][{j}] is not explicit",
                tab.name
            );
        }
    }
    check_order(tab, &tab.b, tab.order, "b");
    if tab.embedded_order > 0 {
        let b_hat: Vector<S> = core::array::from_fn(|i| tab.b[i] - tab.e[i]);
        check_order(tab, &b_hat, tab.embedded_order, "embedded b̂ = b − e");
    }
    if tab.fsal {
        assert_eq!(tab.c[S - 1], 1.0, "{}: FSAL needs c_S = 1", tab.name);
        assert_eq!(tab.a[S - 1], tab.b, "{}: FSAL needs a_S = b", tab.name);
        assert_eq!(tab.b[S - 1], 0.0, "{}: FSAL needs b_S = 0", tab.name);
    }
}

#[test]
fn rk4_has_order_four() {
    check_tableau(&RK4);
}

#[test]
fn dopri5_is_a_5_4_pair() {
    check_tableau(&DOPRI5);
}

#[test]
fn tsit5_is_a_5_4_pair() {
    check_tableau(&TSIT5);
}

/// The dense output `x + h Σ b_i(θ) k_i` is a continuous extension of order 4: the
/// conditions up to order 4 hold with right-hand side θ^p/γ at every θ, and at θ = 1
/// it is the step's solution.
fn check_dense<const S: usize>(tab: &ButcherTableau<S>, weights: fn(f64) -> [f64; 7]) {
    assert_eq!(S, 7);
    for k in 0..=40 {
        let theta = k as f64 / 40.0;
        let w7 = weights(theta);
        let w: Vector<S> = core::array::from_fn(|i| w7[i]);
        for (p, tree, r) in order_conditions(tab, &w, theta) {
            if p <= 4 {
                assert!(
                    r.abs() < TOL,
                    "{} dense output at θ = {theta}: condition {tree} (order {p}) off by {r:e}",
                    tab.name
                );
            }
        }
    }
    for (i, (w, b)) in weights(1.0).iter().zip(&tab.b).enumerate() {
        assert!(
            (w - b).abs() < TOL,
            "{}: b_{i}(1) = {w} but b_{i} = {b}",
            tab.name
        );
    }
    assert!(weights(0.0).iter().all(|w| *w == 0.0));
}

#[test]
fn dopri5_dense_output_is_a_fourth_order_extension() {
    check_dense(&DOPRI5, dopri5_dense_weights);
}

#[test]
fn tsit5_dense_output_is_a_fourth_order_extension() {
    check_dense(&TSIT5, tsit5_dense_weights);
}
