//! A second printer of the code IR: C99 text (`<math.h>` only), and the same
//! expressions as `#![no_std]` Rust calling `libm`, in `double`/`f64` or
//! `float`/`f32`.
//!
//! It prints the [`Program`] that [`super::optimize`] made for the Rust tokens
//! (one CSE, one optimiser, two printers), so the exported C evaluates the
//! same operations in the same order as the generated Rust, up to the libraries'
//! rounding of the elementary functions. Forms:
//!
//! * bindings `const double tN = ...;` (Rust: `let tN: f64 = ...;`), outputs as
//!   expressions; every non-atomic operand is parenthesised (no reliance on
//!   precedence, no `- -x`);
//! * literals: the shortest round-trip text (`0.1`, `3.0`; `0.1f` in `float`),
//!   a non-integer rational `p/q` as `(p.0 / q.0)` (the correctly rounded
//!   quotient); NaN and infinities as `NAN`, `INFINITY` (C99 `<math.h>`);
//! * powers: `iandi_powi_3(x)` (`iandi_powi_m2` for `n = -2`), `sqrt`, `pow`;
//! * functions: `fabs exp log sin cos tan atan asin acos tanh atan2` (`sinf`
//!   ... in `float`); `sign`, `min`, `max` and `sat` as `iandi_sign(v)`,
//!   `iandi_min(a, b)`, `iandi_max(a, b)`, `iandi_sat(v, lo, hi)`; `ite` as
//!   `(a < b ? then : else)` (Rust: `if a < b { then } else { else }`).
//!
//! [`helpers`] writes the helper functions a program calls (`static inline`
//! in C, plain functions in Rust), each one's body printed from its rule in
//! [`crate::semantics`], so that the C and `no_std` code compute what the
//! generated Rust computes, NaN and signed zeros included (`sat(NaN, lo, hi)`
//! is NaN, `min(-0, +0)` is `-0`).

use super::program::{IrExpr, Program};
use crate::node::{Cmp, Func};
use crate::num::Num;
use crate::semantics::{helper_function, Rule, TextLang};

/// The language printed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lang {
    /// C99 with `<math.h>`.
    C,
    /// Rust without `std`: elementary functions from the `libm` crate.
    RustLibm,
}

/// The floating-point type of the printed code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// `double` / `f64`.
    F64,
    /// `float` / `f32`.
    F32,
}

/// What to print: the language and the floating-point type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dialect {
    /// The language.
    pub lang: Lang,
    /// The floating-point type.
    pub precision: Precision,
}

impl Dialect {
    /// The floating-point type's name (`double`, `float`, `f64`, `f32`).
    pub fn real(self) -> &'static str {
        match (self.lang, self.precision) {
            (Lang::C, Precision::F64) => "double",
            (Lang::C, Precision::F32) => "float",
            (Lang::RustLibm, Precision::F64) => "f64",
            (Lang::RustLibm, Precision::F32) => "f32",
        }
    }

    /// A literal of the dialect's type for `v` (finite or not).
    pub fn literal(self, v: f64) -> String {
        let (nan, inf) = match (self.lang, self.precision) {
            (Lang::C, _) => ("NAN".to_string(), "INFINITY".to_string()),
            (Lang::RustLibm, p) => {
                let t = if p == Precision::F64 { "f64" } else { "f32" };
                (format!("{t}::NAN"), format!("{t}::INFINITY"))
            }
        };
        if v.is_nan() {
            return nan;
        }
        if v.is_infinite() {
            return if v > 0.0 { inf } else { format!("-{inf}") };
        }
        let text = match self.precision {
            Precision::F64 => crate::print::float_text(v),
            Precision::F32 => {
                let s = format!("{:?}", v as f32);
                if s.contains('.') || s.contains('e') {
                    s
                } else {
                    format!("{s}.0")
                }
            }
        };
        let suffix = match (self.lang, self.precision) {
            (Lang::C, Precision::F64) => "",
            (Lang::C, Precision::F32) => "f",
            (Lang::RustLibm, Precision::F64) => "_f64",
            (Lang::RustLibm, Precision::F32) => "_f32",
        };
        format!("{text}{suffix}")
    }

    /// The name of an elementary function of one or two arguments.
    fn math(self, base: &str) -> String {
        let f = if self.precision == Precision::F32 {
            format!("{base}f")
        } else {
            base.to_string()
        };
        match self.lang {
            Lang::C => f,
            Lang::RustLibm => format!("libm::{f}"),
        }
    }
}

/// A printed program: the bindings (statements) and one expression per output.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Text {
    /// `const double tN = ...;` (C) or `let tN: f64 = ...;` (Rust), in order.
    pub bindings: Vec<String>,
    /// One expression per output (may read the bindings).
    pub outputs: Vec<String>,
}

/// Why a program cannot be printed. Every function of [`Func`] has a C99 and
/// a `libm` form (the `match` in the printer is exhaustive: a new function must
/// be given one to compile).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PrintError {
    /// A symbol the caller's map does not bind.
    #[error("symbol `{0}` has no binding in the exported function")]
    Unbound(String),
}

/// Print `p` in dialect `d`; `sym` maps a symbol to an expression that binds
/// at least as tightly as a function call (`p->k`, `y[0]`), `None` if unbound.
pub fn print_program(
    p: &Program,
    d: Dialect,
    sym: &dyn Fn(&str) -> Option<String>,
) -> Result<Text, PrintError> {
    let pr = Printer { d, sym };
    let real = d.real();
    let bindings = p
        .assigns
        .iter()
        .map(|(k, v)| {
            let t = pr.top(v)?;
            Ok(match d.lang {
                Lang::C => format!("const {real} t{k} = {t};"),
                Lang::RustLibm => format!("let t{k}: {real} = {t};"),
            })
        })
        .collect::<Result<_, PrintError>>()?;
    let outputs = p
        .outputs
        .iter()
        .map(|o| pr.top(o))
        .collect::<Result<_, _>>()?;
    Ok(Text { bindings, outputs })
}

/// The helper functions that printed code calls, for the rules it uses
/// ([`Rule::used_by`]): `static inline` C or plain Rust functions whose bodies
/// the [`crate::semantics::Text`] machine writes from the one definition of
/// each rule.
pub fn helpers(d: Dialect, rules: &[Rule]) -> String {
    let lang = match d.lang {
        Lang::C => TextLang::C,
        Lang::RustLibm => TextLang::Rust,
    };
    let literal = |v: f64| d.literal(v);
    let mut out = String::new();
    for (i, &r) in rules.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str(&helper_function(r, lang, d.real(), &literal));
    }
    out
}

struct Printer<'a> {
    d: Dialect,
    sym: &'a dyn Fn(&str) -> Option<String>,
}

fn atomic(e: &IrExpr) -> bool {
    match e {
        IrExpr::Lit(Num::Float(f)) => *f >= 0.0 && f.is_finite() || f.is_nan(),
        IrExpr::Lit(Num::Rat(r)) => !r.is_negative(),
        IrExpr::Sym(_) | IrExpr::Tmp(_) => true,
        IrExpr::Powi(..) | IrExpr::Sqrt(_) | IrExpr::Powf(..) => true,
        IrExpr::Call(f, _) => !matches!(f, Func::Ite(_)),
        IrExpr::Prod(n, d) => d.is_empty() && n.len() == 1 && atomic(&n[0]),
        _ => false,
    }
}

fn cmp_text(c: Cmp) -> &'static str {
    match c {
        Cmp::Lt => "<",
        Cmp::Le => "<=",
        Cmp::Gt => ">",
        Cmp::Ge => ">=",
    }
}

impl Printer<'_> {
    fn lit(&self, n: Num) -> String {
        match n {
            Num::Float(f) => self.d.literal(f),
            Num::Rat(r) => {
                let p = self.d.literal(r.numer().unsigned_abs() as f64);
                let t = if r.is_integer() {
                    p
                } else {
                    format!("({p} / {})", self.d.literal(r.denom() as f64))
                };
                if r.is_negative() {
                    format!("-{t}")
                } else {
                    t
                }
            }
        }
    }

    fn operand(&self, e: &IrExpr) -> Result<String, PrintError> {
        let t = self.top(e)?;
        Ok(if atomic(e) { t } else { format!("({t})") })
    }

    fn top(&self, e: &IrExpr) -> Result<String, PrintError> {
        Ok(match e {
            IrExpr::Lit(n) => self.lit(*n),
            IrExpr::Sym(s) => (self.sym)(s).ok_or_else(|| PrintError::Unbound(s.clone()))?,
            IrExpr::Tmp(k) => format!("t{k}"),
            IrExpr::Neg(a) => format!("-{}", self.operand(a)?),
            IrExpr::Sum(parts) => {
                let mut out = String::new();
                for (i, (neg, p)) in parts.iter().enumerate() {
                    let t = self.operand(p)?;
                    match (i, neg) {
                        (0, false) => out.push_str(&t),
                        (0, true) => out.push_str(&format!("-{t}")),
                        (_, false) => out.push_str(&format!(" + {t}")),
                        (_, true) => out.push_str(&format!(" - {t}")),
                    }
                }
                out
            }
            IrExpr::Prod(num, den) => {
                let n: Vec<String> = num
                    .iter()
                    .map(|x| self.operand(x))
                    .collect::<Result<_, _>>()?;
                let d: Vec<String> = den
                    .iter()
                    .map(|x| self.operand(x))
                    .collect::<Result<_, _>>()?;
                let numer = if n.is_empty() {
                    self.d.literal(1.0)
                } else {
                    n.join(" * ")
                };
                match d.len() {
                    0 => numer,
                    1 if n.len() <= 1 => format!("{numer} / {}", d[0]),
                    1 => format!("({numer}) / {}", d[0]),
                    _ if n.len() <= 1 => format!("{numer} / ({})", d.join(" * ")),
                    _ => format!("({numer}) / ({})", d.join(" * ")),
                }
            }
            IrExpr::Powi(b, k) => format!("{}({})", Rule::Powi(*k).helper_name(), self.top(b)?),
            IrExpr::Sqrt(b) => format!("{}({})", self.d.math("sqrt"), self.top(b)?),
            IrExpr::Powf(b, x) => {
                format!("{}({}, {})", self.d.math("pow"), self.top(b)?, self.top(x)?)
            }
            IrExpr::Call(f, args) => self.call(*f, args)?,
        })
    }

    fn call(&self, f: Func, args: &[IrExpr]) -> Result<String, PrintError> {
        let t: Vec<String> = args.iter().map(|x| self.top(x)).collect::<Result<_, _>>()?;
        let m = |base: &str| self.d.math(base);
        Ok(match f {
            Func::Abs => format!("{}({})", m("fabs"), t[0]),
            Func::Sqrt => format!("{}({})", m("sqrt"), t[0]),
            Func::Exp => format!("{}({})", m("exp"), t[0]),
            Func::Ln => format!("{}({})", m("log"), t[0]),
            Func::Sin => format!("{}({})", m("sin"), t[0]),
            Func::Cos => format!("{}({})", m("cos"), t[0]),
            Func::Tan => format!("{}({})", m("tan"), t[0]),
            Func::Atan => format!("{}({})", m("atan"), t[0]),
            Func::Asin => format!("{}({})", m("asin"), t[0]),
            Func::Acos => format!("{}({})", m("acos"), t[0]),
            Func::Tanh => format!("{}({})", m("tanh"), t[0]),
            Func::Atan2 => format!("{}({}, {})", m("atan2"), t[0], t[1]),
            Func::Min => format!("{}({}, {})", Rule::Min.helper_name(), t[0], t[1]),
            Func::Max => format!("{}({}, {})", Rule::Max.helper_name(), t[0], t[1]),
            Func::Sat => format!("{}({}, {}, {})", Rule::Sat.helper_name(), t[0], t[1], t[2]),
            Func::Sign => format!("{}({})", Rule::Sign.helper_name(), t[0]),
            Func::Ite(c) => {
                let (a, b) = (self.operand(&args[0])?, self.operand(&args[1])?);
                let c = cmp_text(c);
                match self.d.lang {
                    Lang::C => format!(
                        "{a} {c} {b} ? {} : {}",
                        self.operand(&args[2])?,
                        self.operand(&args[3])?
                    ),
                    Lang::RustLibm => format!("if {a} {c} {b} {{ {} }} else {{ {} }}", t[2], t[3]),
                }
            }
        })
    }
}
