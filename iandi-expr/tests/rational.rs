//! Exact rational arithmetic against a reference written here in 128-bit
//! integers: the library reduces small fractions with 64-bit division and
//! integers without any, and must give the same value, the same reduced
//! form and the same overflow (`None`) as the plain 128-bit computation.

use iandi_expr::Rational;
use proptest::prelude::*;

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// `num / den` reduced, denominator positive, numerator kept above
/// `i64::MIN` (so negation never overflows); `None` for a zero denominator
/// or a result that does not fit.
fn reference(num: i128, den: i128) -> Option<(i64, i64)> {
    if den == 0 {
        return None;
    }
    let g = gcd(num, den).max(1);
    let (mut n, mut d) = (num / g, den / g);
    if d < 0 {
        (n, d) = (-n, -d);
    }
    let fits = n > i64::MIN as i128 && n <= i64::MAX as i128 && d <= i64::MAX as i128;
    fits.then_some((n as i64, d as i64))
}

fn parts(r: Option<Rational>) -> Option<(i64, i64)> {
    r.map(|r| (r.numer(), r.denom()))
}

/// Numerators and denominators small, medium and near the ends of `i64`.
fn int() -> impl Strategy<Value = i64> {
    prop_oneof![
        -12i64..=12,
        -100_000i64..=100_000,
        any::<i64>(),
        (i64::MAX - 4)..=i64::MAX,
        (i64::MIN + 1)..=(i64::MIN + 4),
        Just(i64::MIN),
    ]
}

fn rational() -> impl Strategy<Value = Rational> {
    (int(), int()).prop_filter_map("a fraction that fits", |(n, d)| Rational::new(n, d))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20_000, .. ProptestConfig::default() })]

    #[test]
    fn a_fraction_is_reduced_as_in_128_bits(n in int(), d in int()) {
        prop_assert_eq!(parts(Rational::new(n, d)), reference(n as i128, d as i128));
    }

    #[test]
    fn arithmetic_is_the_128_bit_arithmetic(a in rational(), b in rational()) {
        let (an, ad) = (a.numer() as i128, a.denom() as i128);
        let (bn, bd) = (b.numer() as i128, b.denom() as i128);
        prop_assert_eq!(parts(a.checked_add(b)), reference(an * bd + bn * ad, ad * bd));
        prop_assert_eq!(parts(a.checked_sub(b)), reference(an * bd - bn * ad, ad * bd));
        prop_assert_eq!(parts(a.checked_mul(b)), reference(an * bn, ad * bd));
        prop_assert_eq!(parts(a.checked_div(b)), reference(an * bd, ad * bn));
    }
}

#[test]
fn the_ends_of_the_range() {
    // i64::MIN is kept out (its negation overflows); i64::MAX and its
    // negation fit.
    assert_eq!(parts(Rational::new(i64::MIN, 1)), None);
    assert_eq!(parts(Rational::new(i64::MIN, 2)), Some((i64::MIN / 2, 1)));
    assert_eq!(parts(Rational::new(i64::MAX, -1)), Some((-i64::MAX, 1)));
    assert_eq!(parts(Rational::new(i64::MIN, -1)), None);
    assert_eq!(parts(Rational::new(6, -4)), Some((-3, 2)));
    assert_eq!(parts(Rational::new(0, -7)), Some((0, 1)));
    assert_eq!(parts(Rational::new(1, 0)), None);
    let big = Rational::int(i64::MAX);
    assert_eq!(parts(big.checked_add(Rational::ONE)), None);
    assert_eq!(parts(big.neg().checked_sub(Rational::ONE)), None);
    assert_eq!(
        parts(big.checked_mul(Rational::MINUS_ONE)),
        Some((-i64::MAX, 1))
    );
}
