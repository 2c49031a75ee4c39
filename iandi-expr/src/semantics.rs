//! What every operation of a generated program computes: the one definition
//! that every evaluator and printer reads.
//!
//! The operations whose value at the edges (NaN, ±0, ±∞) is a choice, not a
//! consequence of IEEE 754 — `sign`, `min`, `max`, `sat`, `ite` and the integer
//! power `powi` — are defined once here, as generic functions over a
//! [`Machine`]: a small set of IEEE primitives (arithmetic, ordered
//! comparisons, `is_nan`, the sign bit, and `select`). A back-end is a machine:
//!
//! * [`Ieee<f64>`] / [`Ieee<f32>`] compute values (the reference evaluator
//!   [`run_program`], the tape, the generated Rust through [`scalar`]);
//! * the runtime's lanes compute `W` values at once (masks are `[bool; W]`);
//! * the JIT's machine emits Cranelift instructions;
//! * [`Text`] prints statements, from which the C and `no_std` helper functions
//!   and the inline Rust forms are written ([`helper_function`]).
//!
//! So no back-end carries its own copy of an edge rule: it only says what a
//! comparison, a select and a multiplication are, and those are IEEE's.
//!
//! # The rules
//!
//! * `sign(v)`: `1` for `v > 0`, `-1` for `v < 0`, `+0` for `±0`, NaN for NaN.
//! * `min(a, b)` / `max(a, b)`: IEEE 754-2019 *minimumNumber* /
//!   *maximumNumber*: a NaN operand gives the other one (both NaN: NaN), and
//!   `-0 < +0` (`min(-0, +0) = -0`, `max(-0, +0) = +0` in either order), so
//!   both are commutative, as the expression core assumes when it sorts their
//!   arguments.
//! * `sat(v, lo, hi) = min(max(v, lo), hi)`, except that a NaN `v` gives NaN (a
//!   NaN law is never masked as a bound); a NaN bound is ignored; `lo > hi`
//!   gives `hi`. `sat(-0, 0, 1) = +0`.
//! * `ite(a cmp b, then, else)`: the comparison is ordered (false when either
//!   side is NaN), so a NaN condition takes `else`.
//! * `powi(x, n)`: square-and-multiply from the low bit of `|n|` (the first
//!   product `1·x` skipped, which is exact), then `1 / r` for `n < 0`;
//!   `powi(x, 0) = 1` for every `x`. This is how LLVM expands `f64::powi` for a
//!   constant exponent, so the compiled `x.powi(n)` gives the same bits.
//! * Sums fold from the left (`((a + b) - c) + d`), products are
//!   `(n1·n2·…)/(d1·d2·…)` folded from the left, an empty numerator is `1`
//!   ([`run_program`]).
//! * The elementary functions (`sin`, `exp`, …, `powf`, `atan2`) are the
//!   platform's math library; `sqrt` and `abs` are IEEE operations.

use crate::emit::{IrExpr, Program};
use crate::node::{Cmp, Func};
use crate::num::Num;
use core::marker::PhantomData;
use core::ops::{Add, Div, Mul, Neg, Sub};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The IEEE primitives a back-end provides: values `V`, masks `M`.
///
/// Every rule of this module is written with these alone. Comparisons are the
/// ordered IEEE ones (false when an operand is NaN).
pub trait Machine {
    /// A value (a number, a lane vector, a register, a printed name).
    type V: Clone;
    /// A mask (the result of a comparison).
    type M: Clone;
    /// The constant `v`.
    fn lit(&mut self, v: f64) -> Self::V;
    /// `a · b`, one rounding.
    fn mul(&mut self, a: Self::V, b: Self::V) -> Self::V;
    /// `a / b`, one rounding.
    fn div(&mut self, a: Self::V, b: Self::V) -> Self::V;
    /// `a cmp b`, ordered.
    fn cmp(&mut self, c: Cmp, a: Self::V, b: Self::V) -> Self::M;
    /// `a == b`, ordered (`-0 == +0`).
    fn eq(&mut self, a: Self::V, b: Self::V) -> Self::M;
    /// Whether `a` is NaN.
    fn is_nan(&mut self, a: Self::V) -> Self::M;
    /// Whether `a`'s sign bit is set (`-0`, negative numbers, some NaNs).
    fn sign_bit(&mut self, a: Self::V) -> Self::M;
    /// Both masks.
    fn and(&mut self, a: Self::M, b: Self::M) -> Self::M;
    /// `if m { a } else { b }`.
    fn select(&mut self, m: Self::M, a: Self::V, b: Self::V) -> Self::V;
}

/// `sign(v)`: `1`, `-1`, `+0` at `±0`, NaN for NaN.
#[inline(always)]
pub fn sign<A: Machine>(m: &mut A, v: A::V) -> A::V {
    let zero = m.lit(0.0);
    let one = m.lit(1.0);
    let minus = m.lit(-1.0);
    let pos = m.cmp(Cmp::Gt, v.clone(), zero.clone());
    let neg = m.cmp(Cmp::Lt, v.clone(), zero.clone());
    let s = m.select(neg, minus, zero);
    let s = m.select(pos, one, s);
    let nan = m.is_nan(v.clone());
    m.select(nan, v, s)
}

/// `min(a, b)`: IEEE 754-2019 minimumNumber (NaN gives the other operand;
/// `-0 < +0`).
#[inline(always)]
pub fn min<A: Machine>(m: &mut A, a: A::V, b: A::V) -> A::V {
    let less = m.cmp(Cmp::Lt, b.clone(), a.clone());
    let t = m.select(less, b.clone(), a.clone());
    let tie = m.eq(a.clone(), b.clone());
    let b_neg = m.sign_bit(b.clone());
    let zero_tie = m.and(tie, b_neg);
    let t = m.select(zero_tie, b.clone(), t);
    let a_nan = m.is_nan(a);
    m.select(a_nan, b, t)
}

/// `max(a, b)`: IEEE 754-2019 maximumNumber (NaN gives the other operand;
/// `-0 < +0`).
#[inline(always)]
pub fn max<A: Machine>(m: &mut A, a: A::V, b: A::V) -> A::V {
    let more = m.cmp(Cmp::Gt, b.clone(), a.clone());
    let t = m.select(more, b.clone(), a.clone());
    let tie = m.eq(a.clone(), b.clone());
    let a_neg = m.sign_bit(a.clone());
    let zero_tie = m.and(tie, a_neg);
    let t = m.select(zero_tie, b.clone(), t);
    let a_nan = m.is_nan(a);
    m.select(a_nan, b, t)
}

/// `sat(v, lo, hi) = min(max(v, lo), hi)`, NaN for a NaN `v`.
#[inline(always)]
pub fn sat<A: Machine>(m: &mut A, v: A::V, lo: A::V, hi: A::V) -> A::V {
    let x = max(m, v.clone(), lo);
    let y = min(m, x, hi);
    let nan = m.is_nan(v.clone());
    m.select(nan, v, y)
}

/// `if a cmp b { then } else { else_ }` (ordered: NaN takes `else_`).
#[inline(always)]
pub fn ite<A: Machine>(m: &mut A, c: Cmp, a: A::V, b: A::V, then: A::V, else_: A::V) -> A::V {
    let take = m.cmp(c, a, b);
    m.select(take, then, else_)
}

/// `x^n` for an integer `n`: square-and-multiply from the low bit, `1 / r`
/// for `n < 0`.
#[inline(always)]
pub fn powi<A: Machine>(m: &mut A, x: A::V, n: i32) -> A::V {
    let mut bits = n.unsigned_abs();
    let mut square = x;
    let mut acc: Option<A::V> = None;
    loop {
        if bits & 1 == 1 {
            acc = Some(match acc {
                None => square.clone(),
                Some(r) => m.mul(r, square.clone()),
            });
        }
        bits >>= 1;
        if bits == 0 {
            break;
        }
        square = m.mul(square.clone(), square);
    }
    let r = match acc {
        Some(r) => r,
        None => m.lit(1.0),
    };
    if n < 0 {
        let one = m.lit(1.0);
        m.div(one, r)
    } else {
        r
    }
}

/// A scalar floating-point type (`f64`, `f32`): IEEE arithmetic and the
/// platform's elementary functions.
pub trait Real:
    Copy
    + PartialOrd
    + core::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// `v` rounded to this type.
    fn from_f64(v: f64) -> Self;
    /// This value as `f64` (exact).
    fn to_f64(self) -> f64;
    /// Whether this is NaN.
    fn is_nan(self) -> bool;
    /// Whether the sign bit is set.
    fn is_sign_negative(self) -> bool;
    /// `self^e` (the math library's `pow`).
    fn powf(self, e: Self) -> Self;
    /// The one-argument function `f` (`abs sqrt exp ln sin cos tan atan asin
    /// acos tanh`), the math library's.
    fn unary(f: Func, a: Self) -> Self;
    /// `atan2(self, x)`.
    fn atan2(self, x: Self) -> Self;
}

macro_rules! real {
    ($t:ty) => {
        impl Real for $t {
            #[inline(always)]
            fn from_f64(v: f64) -> Self {
                v as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }
            #[inline(always)]
            fn is_sign_negative(self) -> bool {
                <$t>::is_sign_negative(self)
            }
            #[inline(always)]
            fn powf(self, e: Self) -> Self {
                <$t>::powf(self, e)
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                <$t>::atan2(self, x)
            }
            #[inline(always)]
            fn unary(f: Func, a: Self) -> Self {
                match f {
                    Func::Abs => a.abs(),
                    Func::Sqrt => a.sqrt(),
                    Func::Exp => a.exp(),
                    Func::Ln => a.ln(),
                    Func::Sin => a.sin(),
                    Func::Cos => a.cos(),
                    Func::Tan => a.tan(),
                    Func::Atan => a.atan(),
                    Func::Asin => a.asin(),
                    Func::Acos => a.acos(),
                    Func::Tanh => a.tanh(),
                    Func::Sign | Func::Atan2 | Func::Min | Func::Max | Func::Sat | Func::Ite(_) => {
                        unreachable!("{} is not a one-argument library function", f.name())
                    }
                }
            }
        }
    };
}
real!(f64);
real!(f32);

/// The machine of plain values of type `T`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Ieee<T>(PhantomData<T>);

impl<T> Ieee<T> {
    /// The machine.
    pub const fn new() -> Self {
        Ieee(PhantomData)
    }
}

impl<T: Real> Machine for Ieee<T> {
    type V = T;
    type M = bool;
    #[inline(always)]
    fn lit(&mut self, v: f64) -> T {
        T::from_f64(v)
    }
    #[inline(always)]
    fn mul(&mut self, a: T, b: T) -> T {
        a * b
    }
    #[inline(always)]
    fn div(&mut self, a: T, b: T) -> T {
        a / b
    }
    #[inline(always)]
    fn cmp(&mut self, c: Cmp, a: T, b: T) -> bool {
        match c {
            Cmp::Lt => a < b,
            Cmp::Le => a <= b,
            Cmp::Gt => a > b,
            Cmp::Ge => a >= b,
        }
    }
    #[inline(always)]
    fn eq(&mut self, a: T, b: T) -> bool {
        a == b
    }
    #[inline(always)]
    fn is_nan(&mut self, a: T) -> bool {
        a.is_nan()
    }
    #[inline(always)]
    fn sign_bit(&mut self, a: T) -> bool {
        a.is_sign_negative()
    }
    #[inline(always)]
    fn and(&mut self, a: bool, b: bool) -> bool {
        a & b
    }
    #[inline(always)]
    fn select(&mut self, m: bool, a: T, b: T) -> T {
        if m {
            a
        } else {
            b
        }
    }
}

/// The rules on plain values: what generated Rust calls (through the
/// runtime's `semantics` re-export) and what the evaluators compute.
pub mod scalar {
    use super::{Ieee, Real};
    use crate::node::Cmp;

    /// [`super::sign`] on values.
    #[inline(always)]
    pub fn sign<T: Real>(v: T) -> T {
        super::sign(&mut Ieee::<T>::new(), v)
    }
    /// [`super::min`] on values.
    #[inline(always)]
    pub fn min<T: Real>(a: T, b: T) -> T {
        super::min(&mut Ieee::<T>::new(), a, b)
    }
    /// [`super::max`] on values.
    #[inline(always)]
    pub fn max<T: Real>(a: T, b: T) -> T {
        super::max(&mut Ieee::<T>::new(), a, b)
    }
    /// [`super::sat`] on values.
    #[inline(always)]
    pub fn sat<T: Real>(v: T, lo: T, hi: T) -> T {
        super::sat(&mut Ieee::<T>::new(), v, lo, hi)
    }
    /// [`super::ite`] on values.
    #[inline(always)]
    pub fn ite<T: Real>(c: Cmp, a: T, b: T, then: T, else_: T) -> T {
        super::ite(&mut Ieee::<T>::new(), c, a, b, then, else_)
    }
    /// [`super::powi`] on values.
    #[inline(always)]
    pub fn powi<T: Real>(x: T, n: i32) -> T {
        super::powi(&mut Ieee::<T>::new(), x, n)
    }
}

/// `f` applied to values (`args.len() == f.arity()`).
#[inline]
pub fn apply<T: Real>(f: Func, a: &[T]) -> T {
    match f {
        Func::Sign => scalar::sign(a[0]),
        Func::Min => scalar::min(a[0], a[1]),
        Func::Max => scalar::max(a[0], a[1]),
        Func::Sat => scalar::sat(a[0], a[1], a[2]),
        Func::Ite(c) => scalar::ite(c, a[0], a[1], a[2], a[3]),
        Func::Atan2 => a[0].atan2(a[1]),
        Func::Abs
        | Func::Sqrt
        | Func::Exp
        | Func::Ln
        | Func::Sin
        | Func::Cos
        | Func::Tan
        | Func::Atan
        | Func::Asin
        | Func::Acos
        | Func::Tanh => T::unary(f, a[0]),
    }
}

/// A literal's value in `T`: floats rounded, a rational `p/q` as the quotient
/// of `p` and `q` in `T` (what the printers write).
pub fn literal<T: Real>(n: Num) -> T {
    match n {
        Num::Float(f) => T::from_f64(f),
        Num::Rat(r) if r.is_integer() => T::from_f64(r.numer() as f64),
        Num::Rat(r) => T::from_f64(r.numer() as f64) / T::from_f64(r.denom() as f64),
    }
}

fn expr<T: Real>(e: &IrExpr, env: &dyn Fn(&str) -> T, tmp: &[T]) -> T {
    let ev = |x: &IrExpr| expr(x, env, tmp);
    match e {
        IrExpr::Lit(n) => literal(*n),
        IrExpr::Sym(s) => env(s),
        IrExpr::Tmp(k) => tmp[*k],
        IrExpr::Neg(a) => -ev(a),
        IrExpr::Sum(parts) => {
            let mut it = parts.iter();
            let Some((n0, p0)) = it.next() else {
                return T::from_f64(0.0);
            };
            let mut acc = if *n0 { -ev(p0) } else { ev(p0) };
            for (neg, p) in it {
                acc = if *neg { acc - ev(p) } else { acc + ev(p) };
            }
            acc
        }
        IrExpr::Prod(num, den) => {
            let product = |xs: &[IrExpr]| {
                let mut it = xs.iter();
                let first = it.next().map_or(T::from_f64(1.0), ev);
                it.fold(first, |a, x| a * ev(x))
            };
            let n = product(num);
            if den.is_empty() {
                n
            } else {
                n / product(den)
            }
        }
        IrExpr::Powi(b, k) => scalar::powi(ev(b), *k),
        IrExpr::Sqrt(b) => T::unary(Func::Sqrt, ev(b)),
        IrExpr::Powf(b, x) => ev(b).powf(ev(x)),
        IrExpr::Call(f, args) => {
            let mut a = [T::from_f64(0.0); 4];
            for (slot, x) in a.iter_mut().zip(args) {
                *slot = ev(x);
            }
            apply(*f, &a[..args.len()])
        }
    }
}

/// The reference evaluator of the code IR: the outputs of `p` with the
/// symbols of `env` (a missing symbol is NaN), every operation in the order
/// the printers write it, without fused multiply-adds.
pub fn run_program<T: Real>(p: &Program, env: &BTreeMap<String, T>) -> Vec<T> {
    let look = |s: &str| env.get(s).copied().unwrap_or(T::from_f64(f64::NAN));
    run_program_with(p, &look)
}

/// [`run_program`] with symbols looked up by a function.
pub fn run_program_with<T: Real>(p: &Program, env: &dyn Fn(&str) -> T) -> Vec<T> {
    let mut tmp: Vec<T> = Vec::new();
    for (k, v) in &p.assigns {
        let x = expr(v, env, &tmp);
        if tmp.len() <= *k {
            tmp.resize(*k + 1, T::from_f64(f64::NAN));
        }
        tmp[*k] = x;
    }
    p.outputs.iter().map(|o| expr(o, env, &tmp)).collect()
}

/// The language a [`Text`] machine writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TextLang {
    /// C99 statements (`const double v1 = ...;`, masks as `int`).
    C,
    /// Rust statements (`let v1: f64 = ...;`, masks as `bool`).
    Rust,
}

/// A machine that writes statements: each primitive binds a fresh local and
/// returns its name. Used to print a rule as a helper function or block.
pub struct Text<'a> {
    lang: TextLang,
    real: &'static str,
    literal: &'a dyn Fn(f64) -> String,
    /// The statements written so far, in order.
    pub statements: Vec<String>,
    next: usize,
    /// Put before every local's name (`__` where the text is pasted into code
    /// whose own names it must not shadow).
    pub prefix: &'static str,
}

impl<'a> Text<'a> {
    /// A writer of `lang` over the floating-point type `real` (`double`,
    /// `f32`, ...), writing constants with `literal`.
    pub fn new(lang: TextLang, real: &'static str, literal: &'a dyn Fn(f64) -> String) -> Text<'a> {
        Text {
            lang,
            real,
            literal,
            statements: Vec::new(),
            next: 0,
            prefix: "",
        }
    }

    fn bind(&mut self, is_mask: bool, value: String) -> String {
        let name = format!(
            "{}{}{}",
            self.prefix,
            if is_mask { "m" } else { "v" },
            self.next
        );
        self.next += 1;
        let ty = match (self.lang, is_mask) {
            (TextLang::C, true) => "const int",
            (TextLang::C, false) => "const",
            (TextLang::Rust, _) => "let",
        };
        let stmt = match (self.lang, is_mask) {
            (TextLang::C, true) => format!("{ty} {name} = {value};"),
            (TextLang::C, false) => format!("{ty} {} {name} = {value};", self.real),
            (TextLang::Rust, true) => format!("{ty} {name}: bool = {value};"),
            (TextLang::Rust, false) => format!("{ty} {name}: {} = {value};", self.real),
        };
        self.statements.push(stmt);
        name
    }
}

impl Machine for Text<'_> {
    type V = String;
    type M = String;
    fn lit(&mut self, v: f64) -> String {
        (self.literal)(v)
    }
    fn mul(&mut self, a: String, b: String) -> String {
        self.bind(false, format!("{a} * {b}"))
    }
    fn div(&mut self, a: String, b: String) -> String {
        self.bind(false, format!("{a} / {b}"))
    }
    fn cmp(&mut self, c: Cmp, a: String, b: String) -> String {
        self.bind(true, format!("{a} {} {b}", c.symbol()))
    }
    fn eq(&mut self, a: String, b: String) -> String {
        self.bind(true, format!("{a} == {b}"))
    }
    fn is_nan(&mut self, a: String) -> String {
        match self.lang {
            TextLang::C => self.bind(true, format!("{a} != {a}")),
            TextLang::Rust => self.bind(true, format!("{a}.is_nan()")),
        }
    }
    fn sign_bit(&mut self, a: String) -> String {
        match self.lang {
            TextLang::C => self.bind(true, format!("signbit({a}) != 0")),
            TextLang::Rust => self.bind(true, format!("{a}.is_sign_negative()")),
        }
    }
    fn and(&mut self, a: String, b: String) -> String {
        match self.lang {
            TextLang::C => self.bind(true, format!("{a} && {b}")),
            TextLang::Rust => self.bind(true, format!("{a} & {b}")),
        }
    }
    fn select(&mut self, m: String, a: String, b: String) -> String {
        match self.lang {
            TextLang::C => self.bind(false, format!("{m} ? {a} : {b}")),
            TextLang::Rust => self.bind(false, format!("if {m} {{ {a} }} else {{ {b} }}")),
        }
    }
}

/// A rule that a printer writes as a helper function of its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Rule {
    /// `sign(v)`.
    Sign,
    /// `min(a, b)`.
    Min,
    /// `max(a, b)`.
    Max,
    /// `sat(v, lo, hi)`.
    Sat,
    /// `powi(x, n)` for this `n`.
    Powi(i32),
}

impl Rule {
    /// The helper's name: `iandi_sign`, `iandi_min`, `iandi_max`, `iandi_sat`,
    /// `iandi_powi_3`, `iandi_powi_m2` (for `n = -2`).
    pub fn helper_name(self) -> String {
        match self {
            Rule::Sign => "iandi_sign".into(),
            Rule::Min => "iandi_min".into(),
            Rule::Max => "iandi_max".into(),
            Rule::Sat => "iandi_sat".into(),
            Rule::Powi(n) if n < 0 => format!("iandi_powi_m{}", n.unsigned_abs()),
            Rule::Powi(n) => format!("iandi_powi_{n}"),
        }
    }

    /// The parameter names.
    pub fn params(self) -> &'static [&'static str] {
        match self {
            Rule::Sign => &["v"],
            Rule::Min | Rule::Max => &["a", "b"],
            Rule::Sat => &["v", "lo", "hi"],
            Rule::Powi(_) => &["x"],
        }
    }

    /// The rule written on `m`, its parameters named by [`Rule::params`].
    pub fn write<A: Machine<V = String>>(self, m: &mut A) -> String {
        let names: Vec<String> = self.params().iter().map(|p| p.to_string()).collect();
        self.write_on(m, &names)
    }

    /// The rule written on `m` with its parameters named `names`.
    pub fn write_on<A: Machine<V = String>>(self, m: &mut A, names: &[String]) -> String {
        let p = |i: usize| names[i].clone();
        match self {
            Rule::Sign => sign(m, p(0)),
            Rule::Min => min(m, p(0), p(1)),
            Rule::Max => max(m, p(0), p(1)),
            Rule::Sat => sat(m, p(0), p(1), p(2)),
            Rule::Powi(n) => powi(m, p(0), n),
        }
    }

    /// The rules a program calls, in order (each once).
    pub fn used_by(p: &Program) -> Vec<Rule> {
        fn walk(e: &IrExpr, out: &mut std::collections::BTreeSet<Rule>) {
            match e {
                IrExpr::Powi(_, n) => {
                    out.insert(Rule::Powi(*n));
                }
                IrExpr::Call(Func::Sign, _) => {
                    out.insert(Rule::Sign);
                }
                IrExpr::Call(Func::Min, _) => {
                    out.insert(Rule::Min);
                }
                IrExpr::Call(Func::Max, _) => {
                    out.insert(Rule::Max);
                }
                IrExpr::Call(Func::Sat, _) => {
                    out.insert(Rule::Sat);
                }
                _ => {}
            }
            for c in e.children() {
                walk(c, out);
            }
        }
        let mut out = std::collections::BTreeSet::new();
        for (_, v) in &p.assigns {
            walk(v, &mut out);
        }
        for o in &p.outputs {
            walk(o, &mut out);
        }
        out.into_iter().collect()
    }
}

/// The rule `r` as a helper function of `lang` over `real`: C `static inline
/// double iandi_sat(double v, double lo, double hi) { ... }` or Rust
/// `fn iandi_sat(v: f64, lo: f64, hi: f64) -> f64 { ... }`, its body written
/// by the [`Text`] machine from this module's definition.
pub fn helper_function(
    r: Rule,
    lang: TextLang,
    real: &'static str,
    literal: &dyn Fn(f64) -> String,
) -> String {
    let mut m = Text::new(lang, real, literal);
    let result = r.write(&mut m);
    let name = r.helper_name();
    let mut out = String::new();
    match lang {
        TextLang::C => {
            let params: Vec<String> = r.params().iter().map(|p| format!("{real} {p}")).collect();
            let _ = writeln!(out, "static inline {real} {name}({}) {{", params.join(", "));
            for s in &m.statements {
                let _ = writeln!(out, "    {s}");
            }
            let _ = writeln!(out, "    return {result};\n}}");
        }
        TextLang::Rust => {
            let params: Vec<String> = r.params().iter().map(|p| format!("{p}: {real}")).collect();
            let _ = writeln!(
                out,
                "#[inline]\nfn {name}({}) -> {real} {{",
                params.join(", ")
            );
            for s in &m.statements {
                let _ = writeln!(out, "    {s}");
            }
            let _ = writeln!(out, "    {result}\n}}");
        }
    }
    out
}

/// The rule `r` on the Rust expressions `args` as one Rust block expression
/// (`{ let a: f64 = ...; ...; v6 }`), for code that names no runtime path.
pub fn rust_block(r: Rule, args: &[String], literal: &dyn Fn(f64) -> String) -> String {
    let mut m = Text::new(TextLang::Rust, "f64", literal);
    m.prefix = "__";
    let mut out = String::from("{ ");
    let names: Vec<String> = r.params().iter().map(|p| format!("__{p}")).collect();
    for (p, a) in names.iter().zip(args) {
        let _ = write!(out, "let {p}: f64 = {a}; ");
    }
    let result = r.write_on(&mut m, &names);
    for s in &m.statements {
        out.push_str(s);
        out.push(' ');
    }
    out.push_str(&result);
    out.push_str(" }");
    out
}

#[cfg(test)]
mod tests {
    use super::scalar::{max, min, powi, sat, sign};

    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn edges_are_the_documented_ones() {
        let nan = f64::NAN;
        assert!(same(sign(-0.0), 0.0) && same(sign(0.0), 0.0));
        assert!(sign(nan).is_nan());
        assert!(same(sign(-3.0), -1.0) && same(sign(f64::INFINITY), 1.0));
        for (a, b) in [(-0.0, 0.0), (0.0, -0.0)] {
            assert!(same(min(a, b), -0.0));
            assert!(same(max(a, b), 0.0));
        }
        assert!(same(min(nan, 2.0), 2.0) && same(min(2.0, nan), 2.0));
        assert!(same(max(nan, 2.0), 2.0) && same(max(2.0, nan), 2.0));
        assert!(min(nan, nan).is_nan());
        assert!(sat(nan, -1.0, 2.0).is_nan());
        assert!(same(sat(-0.0, 0.0, 1.0), 0.0));
        assert!(same(1.0 / sat(-0.0, 0.0, 1.0), f64::INFINITY));
        assert!(same(sat(5.0, 3.0, 1.0), 1.0) && same(sat(-5.0, 3.0, 1.0), 1.0));
        assert!(same(sat(0.5, nan, nan), 0.5));
        assert!(same(powi(nan, 0), 1.0) && same(powi(2.0, -2), 0.25));
        assert!(same(powi(-1.5, 3), -3.375) && same(powi(0.0, -1), f64::INFINITY));
    }

    #[test]
    fn powi_is_the_compiled_powi() {
        let xs = [
            0.7,
            -1.3,
            1.0 + f64::EPSILON,
            3.1e-3,
            1e-160,
            -2.5e150,
            1.0 / 3.0,
        ];
        for &x in &xs {
            for n in -12..=12 {
                assert!(same(powi(x, n), x.powi(n)), "{x}^{n}");
            }
        }
    }

    #[test]
    fn f32_follows_the_same_rules() {
        assert_eq!(sat(-0.0f32, 0.0, 1.0).to_bits(), 0.0f32.to_bits());
        assert!(sat(f32::NAN, 0.0, 1.0).is_nan());
        assert_eq!(min(0.0f32, -0.0).to_bits(), (-0.0f32).to_bits());
    }
}
