//! What an export prints, read off a derivation: the names and sizes of the
//! controller's signals, its parameters with their defaults, and the laws as
//! optimised programs of `iandi-expr`'s code IR (the IR the `design!` macro
//! lowers to Rust: one CSE, several printers).

use iandi_design::derive::{Derived, Role};
use iandi_expr::emit::{optimize, program, Program};
use iandi_expr::Id;

/// A parameter of the controller: a known constant, a gain or a nominal.
#[derive(Clone, Debug)]
pub struct Param {
    /// The name in the design.
    pub name: String,
    /// The field name in C and Rust (the name, `_` appended where C reserves it:
    /// [`c_reserved`]).
    pub field: String,
    /// `known`, `gain` or `nominal`.
    pub role: &'static str,
    /// The default written in the design.
    pub default: f64,
}

/// An export's view of a derived design.
pub struct Model {
    /// The struct name (`WingRock`).
    pub name: String,
    /// The C prefix (`wing_rock`).
    pub prefix: String,
    /// Every state element (declaration order).
    pub states: Vec<String>,
    /// Indices into `states` of the measured ones (`y`).
    pub measured: Vec<usize>,
    /// Input elements (`u`).
    pub inputs: Vec<String>,
    /// The update state θ̂ (`theta_hat_0`, ...).
    pub hats: Vec<String>,
    /// The estimates `θ̂ + β` (`theta_est_0`, ...).
    pub ests: Vec<String>,
    /// The true values the estimates stand for (`theta_0`, `il`, ...), and the
    /// index of the state for an unmeasured state.
    pub trues: Vec<(String, Option<usize>)>,
    /// Uncertain constants (true symbol, nominal parameter).
    pub uncertain: Vec<(String, String)>,
    /// References and their declared derivatives (`ys`, `xs_dot_0`, ...).
    pub refs: Vec<String>,
    /// The parameter struct's fields.
    pub params: Vec<Param>,
    /// The derivation record's lines (`name = text    (what)`) and verdicts.
    pub laws_text: Vec<String>,
    /// β(y, r).
    pub beta: Program,
    /// u(y, est, r).
    pub control: Program,
    /// w(y, est, u, r).
    pub update: Program,
    /// f(x, u, θ, uncertain, r).
    pub plant: Program,
    /// `[f, w]` over `[x, θ̂]` with the control law for `u` (the cheapest form).
    pub closed: Program,
}

/// C's keywords (C99 to C23).
const C_KEYWORDS: [&str; 53] = [
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "_Bool",
    "_Complex",
    "_Imaginary",
    "_Alignas",
    "_Alignof",
    "_Atomic",
    "_Generic",
    "_Noreturn",
    "_Static_assert",
    "_Thread_local",
    "alignas",
    "alignof",
    "bool",
    "constexpr",
    "false",
    "nullptr",
    "static_assert",
    "thread_local",
    "true",
];

/// Object-like macros a C program that includes the export may see: from
/// `<math.h>`, `<errno.h>`, `<stdlib.h>`, `<stddef.h>`, `<stdio.h>`,
/// `<complex.h>`, `<stdbool.h>`, and gcc's GNU-mode `linux`/`unix`. A struct
/// field so named would be replaced by the preprocessor (`double NAN;`).
const C_MACROS: [&str; 24] = [
    "NAN",
    "INFINITY",
    "HUGE_VAL",
    "HUGE_VALF",
    "HUGE_VALL",
    "errno",
    "math_errhandling",
    "MATH_ERRNO",
    "MATH_ERREXCEPT",
    "NULL",
    "EXIT_SUCCESS",
    "EXIT_FAILURE",
    "RAND_MAX",
    "MB_CUR_MAX",
    "EOF",
    "BUFSIZ",
    "I",
    "complex",
    "imaginary",
    "noreturn",
    "linux",
    "unix",
    "i386",
    "typeof",
];

/// Whether a name cannot be a C identifier of ours: a keyword, a standard
/// macro, or a name the C standard reserves for the implementation
/// (`_X…`, `__…`) or for future `<errno.h>`/`<math.h>` macros (`E…` with a
/// digit or capital next, `FP_…`, `M_…` as POSIX's constants, `MATH_…`).
pub fn c_reserved(name: &str) -> bool {
    let b = name.as_bytes();
    let capital_or_digit = |i: usize| {
        b.get(i)
            .is_some_and(|c| c.is_ascii_uppercase() || c.is_ascii_digit())
    };
    C_KEYWORDS.contains(&name)
        || C_MACROS.contains(&name)
        || (b.first() == Some(&b'_') && (b.get(1) == Some(&b'_') || capital_or_digit(1)))
        || (b.first() == Some(&b'E') && capital_or_digit(1))
        || ["FP_", "M_", "MATH_"].iter().any(|p| name.starts_with(p))
}

/// The C and Rust field of each parameter: its name, or with `_` appended
/// (repeatedly, until it is free) where C reserves the name.
fn fields(names: &[&str]) -> Vec<String> {
    let mut taken: std::collections::BTreeSet<String> =
        names.iter().map(|n| n.to_string()).collect();
    names
        .iter()
        .map(|n| {
            if !c_reserved(n) {
                return n.to_string();
            }
            let mut f = format!("{n}_");
            // `NAN_` is no macro: one `_` clears every rule; more only to stay unique.
            while taken.contains(&f) {
                f.push('_');
            }
            taken.insert(f.clone());
            f
        })
        .collect()
}

/// `WingRock` → `wing_rock`.
pub fn snake(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

impl Model {
    /// The edge-sensitive rules (`sign`, `min`, `max`, `sat`, each `powi`
    /// exponent) its programs call, each once: the helper functions a printer writes.
    pub fn rules(&self) -> Vec<iandi_expr::semantics::Rule> {
        let mut all: Vec<_> = [
            &self.beta,
            &self.control,
            &self.update,
            &self.plant,
            &self.closed,
        ]
        .into_iter()
        .flat_map(iandi_expr::semantics::Rule::used_by)
        .collect();
        all.sort();
        all.dedup();
        all
    }

    /// The model of a derivation; `name` is the design's struct name.
    pub fn new(name: &str, x: &Derived) -> Model {
        let nm = &x.names;
        let names: Vec<&str> = x.parameters.iter().map(|p| p.name.as_str()).collect();
        let params = x
            .parameters
            .iter()
            .zip(fields(&names))
            .map(|(p, field)| Param {
                name: p.name.clone(),
                field,
                role: match p.role {
                    Role::Known => "known",
                    Role::Gain => "gain",
                    Role::Nominal { .. } => "nominal",
                },
                default: p.default,
            })
            .collect();
        let laws_text = x
            .laws
            .iter()
            .map(|l| format!("{} = {}    ({})", l.name, x.cx.to_text(l.id), l.what))
            .chain([
                format!("invariance: {}", x.invariance),
                format!("structure: {}", x.structure),
            ])
            .collect();
        let opt = |outs: &[Id]| optimize(&program(&x.cx, outs));
        Model {
            name: name.to_string(),
            prefix: snake(name),
            states: nm.states.iter().map(|s| s.sym.clone()).collect(),
            measured: nm
                .states
                .iter()
                .enumerate()
                .filter(|(_, s)| s.measured)
                .map(|(k, _)| k)
                .collect(),
            inputs: nm.inputs.clone(),
            hats: nm.est.iter().map(|e| e.hat.clone()).collect(),
            ests: nm.est.iter().map(|e| e.est.clone()).collect(),
            trues: nm
                .est
                .iter()
                .map(|e| (e.theta.clone(), e.state_index))
                .collect(),
            uncertain: nm.uncertain.clone(),
            refs: nm.refs.iter().map(|r| r.sym.clone()).collect(),
            params,
            laws_text,
            beta: opt(&x.beta),
            control: opt(&x.control),
            update: opt(&x.w),
            plant: opt(&x.plant),
            // The program `closed_loop_rhs` is printed from (the cheapest form of w).
            closed: iandi_design::program::closed_loop_program(x),
        }
    }

    /// Number of state elements, measured states, inputs, estimates,
    /// uncertain constants and references.
    pub fn sizes(&self) -> Sizes {
        Sizes {
            n: self.states.len(),
            ny: self.measured.len(),
            m: self.inputs.len(),
            q: self.hats.len(),
            p: self.uncertain.len(),
            nr: self.refs.len(),
        }
    }

    /// The measured state names (`y`).
    pub fn measured_names(&self) -> Vec<String> {
        self.measured
            .iter()
            .map(|&k| self.states[k].clone())
            .collect()
    }
}

/// The sizes of a model's arrays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sizes {
    pub n: usize,
    pub ny: usize,
    pub m: usize,
    pub q: usize,
    pub p: usize,
    pub nr: usize,
}
