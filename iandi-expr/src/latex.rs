//! LaTeX rendering: greek names as macros (`gamma -> \gamma`), trailing digits
//! and `_suffix` as subscripts (`x1 -> x_{1}`, `theta_hat` -> `\hat{\theta}`),
//! `\frac` for denominators, `\left|x\right|`, `\sqrt{}`, `\operatorname{sign}`,
//! `\operatorname{sat}`, `e^{x}`, and `cases` for `ite`.

use crate::arena::Ctx;
use crate::node::{Func, Id, Node};
use crate::num::{Num, Rational};
use crate::print::Prec;

const GREEK: &[&str] = &[
    "alpha",
    "beta",
    "gamma",
    "delta",
    "epsilon",
    "varepsilon",
    "zeta",
    "eta",
    "theta",
    "vartheta",
    "iota",
    "kappa",
    "lambda",
    "mu",
    "nu",
    "xi",
    "pi",
    "rho",
    "sigma",
    "tau",
    "upsilon",
    "phi",
    "varphi",
    "chi",
    "psi",
    "omega",
    "Gamma",
    "Delta",
    "Theta",
    "Lambda",
    "Xi",
    "Pi",
    "Sigma",
    "Upsilon",
    "Phi",
    "Psi",
    "Omega",
];

/// LaTeX for a symbol name.
pub fn latex_name(name: &str) -> String {
    let base_of = |s: &str| -> String {
        let s = match s {
            "eps" => "varepsilon",
            "lam" => "lambda",
            other => other,
        };
        if GREEK.contains(&s) {
            format!("\\{s}")
        } else if s.chars().count() > 1 {
            format!("\\mathrm{{{s}}}")
        } else {
            s.to_string()
        }
    };
    // index suffix theta[0] -> theta_{0}
    if let Some(i) = name.find('[') {
        let idx: String = name[i..]
            .chars()
            .filter(|c| c.is_ascii_digit() || *c == ']')
            .collect::<String>()
            .replace(']', ",");
        let idx = idx.trim_end_matches(',');
        return format!("{}_{{{}}}", latex_name(&name[..i]), idx);
    }
    if let Some((head, tail)) = name.split_once('_') {
        let h = latex_name(head);
        return match tail {
            "hat" => format!("\\hat{{{h}}}"),
            "dot" => format!("\\dot{{{h}}}"),
            "ddot" => format!("\\ddot{{{h}}}"),
            "bar" => format!("\\bar{{{h}}}"),
            "tilde" => format!("\\tilde{{{h}}}"),
            "star" => format!("{h}^{{*}}"),
            _ => format!("{h}_{{{}}}", latex_name(tail)),
        };
    }
    let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    if digits > 0 && digits < name.len() {
        let (h, d) = name.split_at(name.len() - digits);
        return format!("{}_{{{d}}}", base_of(h));
    }
    base_of(name)
}

fn num_latex(n: Num) -> (String, Prec) {
    match n {
        Num::Rat(r) if r.is_integer() => (
            r.to_string(),
            if r.is_negative() {
                Prec::Neg
            } else {
                Prec::Atom
            },
        ),
        Num::Rat(r) => {
            let s = format!("\\frac{{{}}}{{{}}}", r.numer().abs(), r.denom());
            if r.is_negative() {
                (format!("-{s}"), Prec::Neg)
            } else {
                (s, Prec::Atom)
            }
        }
        Num::Float(f) => {
            let s = crate::print::float_text(f);
            let s = if let Some((m, e)) = s.split_once('e') {
                format!("{m} \\cdot 10^{{{e}}}")
            } else {
                s
            };
            (s, if f < 0.0 { Prec::Neg } else { Prec::Atom })
        }
    }
}

impl Ctx {
    /// LaTeX for `e` (math mode, without delimiters).
    pub fn to_latex(&self, e: Id) -> String {
        self.latex(e).0
    }

    fn lwrap(&self, e: Id, min: Prec) -> String {
        let (s, p) = self.latex(e);
        if p < min {
            format!("\\left({s}\\right)")
        } else {
            s
        }
    }

    fn latex(&self, e: Id) -> (String, Prec) {
        match self.node(e) {
            Node::Num(n) => num_latex(*n),
            Node::Sym(s) => (latex_name(s), Prec::Atom),
            Node::Add { constant, terms } => {
                let mut out = String::new();
                for &(t, c) in terms {
                    let neg = c.is_negative();
                    let body = self.product_latex(c.abs(), &self.factors_of(t));
                    if out.is_empty() {
                        if neg {
                            out.push('-');
                        }
                    } else {
                        out.push_str(if neg { " - " } else { " + " });
                    }
                    out.push_str(&body);
                }
                if !constant.is_zero() {
                    let (s, _) = num_latex(constant.abs());
                    out.push_str(if constant.is_negative() { " - " } else { " + " });
                    out.push_str(&s);
                }
                (out, Prec::Sum)
            }
            Node::Mul { coeff, factors } => {
                let body = self.product_latex(coeff.abs(), factors);
                if coeff.is_negative() {
                    (format!("-{body}"), Prec::Neg)
                } else {
                    let p = if factors.len() == 1 && coeff.is_one() {
                        Prec::Power
                    } else {
                        Prec::Product
                    };
                    (body, p)
                }
            }
            Node::Pow { base, exp } => (
                format!(
                    "{}^{{{}}}",
                    self.lwrap(*base, Prec::Atom),
                    self.latex(*exp).0
                ),
                Prec::Power,
            ),
            Node::Func { func, args } => {
                let a: Vec<String> = args.iter().map(|&x| self.latex(x).0).collect();
                let paren =
                    |name: &str, a: &[String]| format!("{name}\\left({}\\right)", a.join(", "));
                let s = match func {
                    Func::Abs => format!("\\left|{}\\right|", a[0]),
                    Func::Sign => paren("\\operatorname{sign}", &a),
                    Func::Sqrt => format!("\\sqrt{{{}}}", a[0]),
                    Func::Exp => format!("e^{{{}}}", a[0]),
                    Func::Ln => paren("\\ln", &a),
                    Func::Sin => paren("\\sin", &a),
                    Func::Cos => paren("\\cos", &a),
                    Func::Tan => paren("\\tan", &a),
                    Func::Atan => paren("\\arctan", &a),
                    Func::Atan2 => paren("\\operatorname{atan2}", &a),
                    Func::Asin => paren("\\arcsin", &a),
                    Func::Acos => paren("\\arccos", &a),
                    Func::Tanh => paren("\\tanh", &a),
                    Func::Min => paren("\\min", &a),
                    Func::Max => paren("\\max", &a),
                    Func::Sat => paren("\\operatorname{sat}", &a),
                    Func::Ite(c) => {
                        let op = match c.symbol() {
                            "<=" => "\\le",
                            ">=" => "\\ge",
                            s => s,
                        };
                        format!(
                            "\\begin{{cases}} {} & {} {} {} \\\\ {} & \\text{{otherwise}} \\end{{cases}}",
                            a[2], a[0], op, a[1], a[3]
                        )
                    }
                };
                (s, Prec::Atom)
            }
        }
    }

    fn power_latex(&self, b: Id, e: Rational) -> String {
        if e.is_one() {
            return self.lwrap(b, Prec::Product);
        }
        if e == Rational::HALF {
            return format!("\\sqrt{{{}}}", self.latex(b).0);
        }
        let ex = if e.is_integer() {
            e.to_string()
        } else {
            format!("{}/{}", e.numer(), e.denom())
        };
        // sin(x)^2 -> \sin^{2}\left(x\right)
        if let Node::Func { func, args } = self.node(b) {
            if e.is_integer()
                && !e.is_negative()
                && matches!(func, Func::Sin | Func::Cos | Func::Tan | Func::Tanh)
            {
                let name = match func {
                    Func::Sin => "\\sin",
                    Func::Cos => "\\cos",
                    Func::Tan => "\\tan",
                    _ => "\\tanh",
                };
                return format!("{name}^{{{ex}}}\\left({}\\right)", self.latex(args[0]).0);
            }
        }
        format!("{}^{{{ex}}}", self.lwrap(b, Prec::Atom))
    }

    fn product_latex(&self, coeff: Num, factors: &[(Id, Rational)]) -> String {
        let mut num: Vec<String> = Vec::new();
        let mut den: Vec<String> = Vec::new();
        match coeff {
            Num::Rat(r) => {
                if r.numer() != 1 {
                    num.push(r.numer().to_string());
                }
                if r.denom() != 1 {
                    den.push(r.denom().to_string());
                }
            }
            Num::Float(f) => {
                if f != 1.0 {
                    num.push(num_latex(Num::float(f)).0);
                }
            }
        }
        for &(b, e) in factors {
            if e.is_negative() {
                den.push(self.power_latex(b, e.neg()));
            } else {
                num.push(self.power_latex(b, e));
            }
        }
        let join = |v: &[String]| {
            let mut s = String::new();
            for (i, x) in v.iter().enumerate() {
                if i > 0 {
                    let prev_num = v[i - 1].chars().last().is_some_and(|c| c.is_ascii_digit());
                    let next_num = x.chars().next().is_some_and(|c| c.is_ascii_digit());
                    s.push_str(if prev_num && next_num {
                        " \\cdot "
                    } else {
                        " "
                    });
                }
                s.push_str(x);
            }
            s
        };
        let n = if num.is_empty() {
            "1".to_string()
        } else {
            join(&num)
        };
        if den.is_empty() {
            n
        } else {
            format!("\\frac{{{n}}}{{{}}}", join(&den))
        }
    }
}
