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

/// The precedence of a number's LaTeX (as [`num_latex`] gives it).
fn num_prec(n: Num) -> Prec {
    match n {
        Num::Rat(r) => {
            if r.is_negative() {
                Prec::Neg
            } else {
                Prec::Atom
            }
        }
        Num::Float(f) => {
            if f < 0.0 {
                Prec::Neg
            } else {
                Prec::Atom
            }
        }
    }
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
    ///
    /// Written into one buffer, children in place (a law's LaTeX is as long
    /// as its tree, and building each level's string from its children's
    /// copied the text once per level).
    pub fn to_latex(&self, e: Id) -> String {
        let mut out = String::new();
        self.write_latex(e, &mut out);
        out
    }

    /// The precedence of `e`'s LaTeX, from its node alone.
    fn latex_prec(&self, e: Id) -> Prec {
        match self.node(e) {
            Node::Num(n) => num_prec(*n),
            Node::Sym(_) | Node::Func { .. } => Prec::Atom,
            Node::Add { .. } => Prec::Sum,
            Node::Mul { coeff, factors } => {
                if coeff.is_negative() {
                    Prec::Neg
                } else if factors.len() == 1 && coeff.is_one() {
                    Prec::Power
                } else {
                    Prec::Product
                }
            }
            Node::Pow { .. } => Prec::Power,
        }
    }

    fn write_lwrap(&self, e: Id, min: Prec, out: &mut String) {
        if self.latex_prec(e) < min {
            out.push_str("\\left(");
            self.write_latex(e, out);
            out.push_str("\\right)");
        } else {
            self.write_latex(e, out);
        }
    }

    /// `name\left(a, b\right)`.
    fn write_call(&self, name: &str, args: &[Id], out: &mut String) {
        out.push_str(name);
        out.push_str("\\left(");
        for (i, &a) in args.iter().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            self.write_latex(a, out);
        }
        out.push_str("\\right)");
    }

    fn write_latex(&self, e: Id, out: &mut String) {
        match self.node(e) {
            Node::Num(n) => out.push_str(&num_latex(*n).0),
            Node::Sym(s) => match self.sym_latex.get(&e) {
                Some(name) => out.push_str(name),
                None => out.push_str(&latex_name(s)),
            },
            Node::Add { constant, terms } => {
                for (i, &(t, c)) in terms.iter().enumerate() {
                    let neg = c.is_negative();
                    if i == 0 {
                        if neg {
                            out.push('-');
                        }
                    } else {
                        out.push_str(if neg { " - " } else { " + " });
                    }
                    self.write_product(c.abs(), &self.factors_of(t), out);
                }
                if !constant.is_zero() {
                    let (s, _) = num_latex(constant.abs());
                    out.push_str(if constant.is_negative() { " - " } else { " + " });
                    out.push_str(&s);
                }
            }
            Node::Mul { coeff, factors } => {
                if coeff.is_negative() {
                    out.push('-');
                }
                self.write_product(coeff.abs(), factors, out);
            }
            Node::Pow { base, exp } => {
                self.write_lwrap(*base, Prec::Atom, out);
                out.push_str("^{");
                self.write_latex(*exp, out);
                out.push('}');
            }
            Node::Func { func, args } => {
                let one = |pre: &str, post: &str, out: &mut String| {
                    out.push_str(pre);
                    self.write_latex(args[0], out);
                    out.push_str(post);
                };
                match func {
                    Func::Abs => one("\\left|", "\\right|", out),
                    Func::Sign => self.write_call("\\operatorname{sign}", args, out),
                    Func::Sqrt => one("\\sqrt{", "}", out),
                    Func::Exp => one("e^{", "}", out),
                    Func::Ln => self.write_call("\\ln", args, out),
                    Func::Sin => self.write_call("\\sin", args, out),
                    Func::Cos => self.write_call("\\cos", args, out),
                    Func::Tan => self.write_call("\\tan", args, out),
                    Func::Atan => self.write_call("\\arctan", args, out),
                    Func::Atan2 => self.write_call("\\operatorname{atan2}", args, out),
                    Func::Asin => self.write_call("\\arcsin", args, out),
                    Func::Acos => self.write_call("\\arccos", args, out),
                    Func::Tanh => self.write_call("\\tanh", args, out),
                    Func::Min => self.write_call("\\min", args, out),
                    Func::Max => self.write_call("\\max", args, out),
                    Func::Sat => self.write_call("\\operatorname{sat}", args, out),
                    Func::Ite(c) => {
                        let op = match c.symbol() {
                            "<=" => "\\le",
                            ">=" => "\\ge",
                            s => s,
                        };
                        out.push_str("\\begin{cases} ");
                        self.write_latex(args[2], out);
                        out.push_str(" & ");
                        self.write_latex(args[0], out);
                        out.push(' ');
                        out.push_str(op);
                        out.push(' ');
                        self.write_latex(args[1], out);
                        out.push_str(" \\\\ ");
                        self.write_latex(args[3], out);
                        out.push_str(" & \\text{otherwise} \\end{cases}");
                    }
                }
            }
        }
    }

    fn write_power(&self, b: Id, e: Rational, out: &mut String) {
        if e.is_one() {
            return self.write_lwrap(b, Prec::Product, out);
        }
        if e == Rational::HALF {
            out.push_str("\\sqrt{");
            self.write_latex(b, out);
            out.push('}');
            return;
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
                out.push_str(name);
                out.push_str("^{");
                out.push_str(&ex);
                out.push_str("}\\left(");
                self.write_latex(args[0], out);
                out.push_str("\\right)");
                return;
            }
        }
        self.write_lwrap(b, Prec::Atom, out);
        out.push_str("^{");
        out.push_str(&ex);
        out.push('}');
    }

    /// The factors of a product, each written in place and joined by a space,
    /// or by `\cdot` between a digit and a digit.
    fn write_joined(&self, coeff: Option<String>, factors: &[(Id, Rational)], out: &mut String) {
        let mut first = true;
        let mut push = |out: &mut String, write: &dyn Fn(&mut String)| {
            if first {
                first = false;
                write(out);
                return;
            }
            let prev_num = out.chars().last().is_some_and(|c| c.is_ascii_digit());
            out.push(' ');
            let at = out.len();
            write(out);
            // Between two numbers the space becomes ` \\cdot ` (rare: the
            // common path moves nothing already written).
            if prev_num && out[at..].starts_with(|c: char| c.is_ascii_digit()) {
                out.insert_str(at, "\\cdot ");
            }
        };
        if let Some(c) = coeff {
            push(out, &|o: &mut String| o.push_str(&c));
        }
        for &(b, e) in factors {
            push(out, &|o: &mut String| self.write_power(b, e, o));
        }
    }

    fn write_product(&self, coeff: Num, factors: &[(Id, Rational)], out: &mut String) {
        let (num_c, den_c) = match coeff {
            Num::Rat(r) => (
                (r.numer() != 1).then(|| r.numer().to_string()),
                (r.denom() != 1).then(|| r.denom().to_string()),
            ),
            Num::Float(f) => ((f != 1.0).then(|| num_latex(Num::float(f)).0), None),
        };
        let num: Vec<(Id, Rational)> = factors
            .iter()
            .filter(|(_, e)| !e.is_negative())
            .copied()
            .collect();
        let den: Vec<(Id, Rational)> = factors
            .iter()
            .filter(|(_, e)| e.is_negative())
            .map(|&(b, e)| (b, e.neg()))
            .collect();
        let fraction = den_c.is_some() || !den.is_empty();
        if fraction {
            out.push_str("\\frac{");
        }
        if num_c.is_none() && num.is_empty() {
            out.push('1');
        } else {
            self.write_joined(num_c, &num, out);
        }
        if fraction {
            out.push_str("}{");
            self.write_joined(den_c, &den, out);
            out.push('}');
        }
    }
}
