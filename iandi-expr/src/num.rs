//! Exact rationals and the numeric values stored in nodes.
//!
//! [`Rational`] is a normalised `i64` fraction with checked arithmetic; any
//! operation that would overflow returns `None`, and the callers in
//! [`Num`] then fall back to `f64` (a float is "contagious": once a value is a
//! float, results computed from it are floats).

use std::cmp::Ordering;
use std::fmt;
use std::hash::{Hash, Hasher};

/// An exact rational number `num / den` with `den > 0` and `gcd(num, den) = 1`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Rational {
    num: i64,
    den: i64,
}

fn gcd_u64(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

// Checked/contagious arithmetic with explicit names; std::ops traits would hide
// the overflow-to-float fallback behind operators.
#[allow(clippy::should_implement_trait)]
impl Rational {
    /// Zero.
    pub const ZERO: Rational = Rational { num: 0, den: 1 };
    /// One.
    pub const ONE: Rational = Rational { num: 1, den: 1 };
    /// Minus one.
    pub const MINUS_ONE: Rational = Rational { num: -1, den: 1 };
    /// One half.
    pub const HALF: Rational = Rational { num: 1, den: 2 };
    /// Minus one half.
    pub const MINUS_HALF: Rational = Rational { num: -1, den: 2 };

    /// `num / den`, normalised; `None` when `den == 0` or the result does not fit.
    pub fn new(num: i64, den: i64) -> Option<Rational> {
        Self::from_i128(num as i128, den as i128)
    }

    /// The integer `n`.
    pub fn int(n: i64) -> Rational {
        Rational { num: n, den: 1 }
    }

    fn from_i128(num: i128, den: i128) -> Option<Rational> {
        if den == 0 {
            return None;
        }
        if den == 1 {
            // An integer: nothing to reduce (the common case).
            return (num > i64::MIN as i128 && num <= i64::MAX as i128)
                .then_some(Rational::int(num as i64));
        }
        if let (Ok(n), Ok(d)) = (
            u64::try_from(num.unsigned_abs()),
            u64::try_from(den.unsigned_abs()),
        ) {
            // Both fit 64 bits: reduce with 64-bit division (the 128-bit one
            // is a library call), the same quotients.
            let g = gcd_u64(n, d).max(1);
            let (qn, qd) = ((n / g) as i128, (d / g) as i128);
            let negative = (num < 0) != (den < 0);
            return Self::normalised(if negative { -qn } else { qn }, qd);
        }
        let g = gcd(num, den).max(1);
        Self::normalised(num / g, den / g)
    }

    /// A reduced fraction with the sign moved to the numerator.
    fn normalised(mut n: i128, mut d: i128) -> Option<Rational> {
        if d < 0 {
            n = -n;
            d = -d;
        }
        // Keep away from i64::MIN so that negation never overflows.
        if n <= i64::MIN as i128 || n > i64::MAX as i128 || d > i64::MAX as i128 {
            return None;
        }
        Some(Rational {
            num: n as i64,
            den: d as i64,
        })
    }

    /// Numerator (carries the sign).
    pub fn numer(self) -> i64 {
        self.num
    }
    /// Denominator (always positive).
    pub fn denom(self) -> i64 {
        self.den
    }
    /// Whether the value is an integer.
    pub fn is_integer(self) -> bool {
        self.den == 1
    }
    /// Whether the value is zero.
    pub fn is_zero(self) -> bool {
        self.num == 0
    }
    /// Whether the value is one.
    pub fn is_one(self) -> bool {
        self.num == 1 && self.den == 1
    }
    /// Whether the value is negative.
    pub fn is_negative(self) -> bool {
        self.num < 0
    }
    /// The integer value, if this is an integer.
    pub fn as_integer(self) -> Option<i64> {
        self.is_integer().then_some(self.num)
    }
    /// Nearest `f64`.
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }
    /// Absolute value.
    pub fn abs(self) -> Rational {
        Rational {
            num: self.num.abs(),
            den: self.den,
        }
    }
    /// `-self` (never overflows: `num > i64::MIN`).
    pub fn neg(self) -> Rational {
        Rational {
            num: -self.num,
            den: self.den,
        }
    }
    /// Checked sum.
    pub fn checked_add(self, o: Rational) -> Option<Rational> {
        Self::from_i128(
            self.num as i128 * o.den as i128 + o.num as i128 * self.den as i128,
            self.den as i128 * o.den as i128,
        )
    }
    /// Checked difference.
    pub fn checked_sub(self, o: Rational) -> Option<Rational> {
        self.checked_add(o.neg())
    }
    /// Checked product.
    pub fn checked_mul(self, o: Rational) -> Option<Rational> {
        Self::from_i128(
            self.num as i128 * o.num as i128,
            self.den as i128 * o.den as i128,
        )
    }
    /// Checked quotient; `None` when dividing by zero.
    pub fn checked_div(self, o: Rational) -> Option<Rational> {
        Self::from_i128(
            self.num as i128 * o.den as i128,
            self.den as i128 * o.num as i128,
        )
    }
    /// Checked integer power (`None` for `0^negative` or overflow).
    pub fn checked_pow(self, e: i64) -> Option<Rational> {
        if e == 0 {
            return Some(Rational::ONE);
        }
        let base = if e < 0 {
            Rational::ONE.checked_div(self)?
        } else {
            self
        };
        let mut n = e.unsigned_abs();
        let mut acc = Rational::ONE;
        let mut b = base;
        while n > 0 {
            if n & 1 == 1 {
                acc = acc.checked_mul(b)?;
            }
            n >>= 1;
            if n > 0 {
                b = b.checked_mul(b)?;
            }
        }
        Some(acc)
    }
    /// Floor as an integer.
    pub fn floor(self) -> i64 {
        self.num.div_euclid(self.den)
    }
    /// Exact `q`-th root of a non-negative (or, for odd `q`, any) rational, if it exists.
    pub fn exact_root(self, q: i64) -> Option<Rational> {
        if q <= 0 {
            return None;
        }
        if q == 1 {
            return Some(self);
        }
        if self.num < 0 && q % 2 == 0 {
            return None;
        }
        let n = int_root(self.num.unsigned_abs(), q as u32)?;
        let d = int_root(self.den as u64, q as u32)?;
        let n = if self.num < 0 { -(n as i64) } else { n as i64 };
        Rational::new(n, d as i64)
    }
}

fn int_root(v: u64, q: u32) -> Option<u64> {
    if v < 2 {
        return Some(v);
    }
    let guess = (v as f64).powf(1.0 / q as f64).round() as u64;
    for c in guess.saturating_sub(1)..=guess + 1 {
        if let Some(p) = c.checked_pow(q) {
            if p == v {
                return Some(c);
            }
        }
    }
    None
}

impl PartialOrd for Rational {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Rational {
    fn cmp(&self, other: &Self) -> Ordering {
        (self.num as i128 * other.den as i128).cmp(&(other.num as i128 * self.den as i128))
    }
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

/// A numeric constant: exact rational or `f64`.
///
/// Floats compare and hash by their bit pattern (after normalising `-0.0` to
/// `0.0` and every NaN to one NaN), so they can live in the hash-consing table.
#[derive(Clone, Copy, Debug)]
pub enum Num {
    /// Exact rational.
    Rat(Rational),
    /// Floating-point literal (or the result of folding one).
    Float(f64),
}

impl PartialEq for Num {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Num::Rat(a), Num::Rat(b)) => a == b,
            (Num::Float(a), Num::Float(b)) => a.to_bits() == b.to_bits(),
            _ => false,
        }
    }
}
impl Eq for Num {}
impl Hash for Num {
    fn hash<H: Hasher>(&self, state: &mut H) {
        match self {
            Num::Rat(r) => {
                0u8.hash(state);
                r.hash(state)
            }
            Num::Float(f) => {
                1u8.hash(state);
                f.to_bits().hash(state)
            }
        }
    }
}

#[allow(clippy::should_implement_trait)]
impl Num {
    /// Exact zero.
    pub const ZERO: Num = Num::Rat(Rational::ZERO);
    /// Exact one.
    pub const ONE: Num = Num::Rat(Rational::ONE);
    /// Exact minus one.
    pub const MINUS_ONE: Num = Num::Rat(Rational::MINUS_ONE);

    /// A normalised float (`-0.0` becomes `0.0`, NaNs become one NaN).
    pub fn float(f: f64) -> Num {
        if f == 0.0 {
            Num::Float(0.0)
        } else if f.is_nan() {
            Num::Float(f64::NAN)
        } else {
            Num::Float(f)
        }
    }
    /// The value as `f64`.
    pub fn to_f64(self) -> f64 {
        match self {
            Num::Rat(r) => r.to_f64(),
            Num::Float(f) => f,
        }
    }
    /// The rational, if exact.
    pub fn as_rational(self) -> Option<Rational> {
        match self {
            Num::Rat(r) => Some(r),
            Num::Float(_) => None,
        }
    }
    /// Zero (exact or float).
    pub fn is_zero(self) -> bool {
        self.to_f64() == 0.0
    }
    /// One (exact or float).
    pub fn is_one(self) -> bool {
        self.to_f64() == 1.0
    }
    /// Strictly negative.
    pub fn is_negative(self) -> bool {
        self.to_f64() < 0.0
    }
    /// Negation.
    pub fn neg(self) -> Num {
        match self {
            Num::Rat(r) => Num::Rat(r.neg()),
            Num::Float(f) => Num::float(-f),
        }
    }
    /// Absolute value.
    pub fn abs(self) -> Num {
        if self.is_negative() {
            self.neg()
        } else {
            self
        }
    }
    fn lift(
        self,
        o: Num,
        r: impl Fn(Rational, Rational) -> Option<Rational>,
        f: impl Fn(f64, f64) -> f64,
    ) -> Num {
        if let (Num::Rat(a), Num::Rat(b)) = (self, o) {
            if let Some(v) = r(a, b) {
                return Num::Rat(v);
            }
        }
        Num::float(f(self.to_f64(), o.to_f64()))
    }
    /// Sum.
    pub fn add(self, o: Num) -> Num {
        self.lift(o, Rational::checked_add, |a, b| a + b)
    }
    /// Difference.
    pub fn sub(self, o: Num) -> Num {
        self.lift(o, Rational::checked_sub, |a, b| a - b)
    }
    /// Product.
    pub fn mul(self, o: Num) -> Num {
        self.lift(o, Rational::checked_mul, |a, b| a * b)
    }
    /// Quotient (exact division by exact zero gives the IEEE result as a float).
    pub fn div(self, o: Num) -> Num {
        self.lift(o, Rational::checked_div, |a, b| a / b)
    }
    /// Integer power.
    pub fn powi(self, e: i64) -> Num {
        if let Num::Rat(a) = self {
            if let Some(v) = a.checked_pow(e) {
                return Num::Rat(v);
            }
        }
        Num::float(self.to_f64().powf(e as f64))
    }
    /// Total order by value (exact before float on ties).
    pub fn total_cmp(self, o: Num) -> Ordering {
        match (self, o) {
            (Num::Rat(a), Num::Rat(b)) => a.cmp(&b),
            _ => self
                .to_f64()
                .total_cmp(&o.to_f64())
                .then_with(|| self.is_float().cmp(&o.is_float())),
        }
    }
    /// Whether this is a float.
    pub fn is_float(self) -> bool {
        matches!(self, Num::Float(_))
    }
}

impl From<Rational> for Num {
    fn from(r: Rational) -> Num {
        Num::Rat(r)
    }
}
