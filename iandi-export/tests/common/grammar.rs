//! Random design files from the DSL's own grammar, for the grammar fuzzer
//! (`examples/grammar_fuzz.rs`, with a time budget) and its seeded corpus
//! (`tests/grammar_corpus.rs`, in seconds).
//!
//! A design has one to three states (the last one driven by the input), a
//! scalar or two-element unknown, gains with names drawn from a list that
//! mixes ordinary names, C and Rust keywords and `<math.h>`/`<errno.h>`
//! macros, plant equations of nested expressions (powers up to 200,
//! builtins, the unknown times a regressor), optional `let`s, a β as
//! `integrate`, `potential` or an explicit expression, and a control law.
//! Many drawn designs are wrong on purpose (unknown names, bad shapes,
//! non-integrable regressors, keywords as names): the derivation must say
//! so with an error, never panic or hang.
#![allow(dead_code)]

use iandi_expr::Rng;

/// Names a gain may get: ordinary ones, C keywords, `<math.h>` and
/// `<errno.h>` macros, gcc's GNU-mode macros, Rust keywords (refused by the
/// parser) and names that differ only in case.
const GAIN_NAMES: [&str; 24] = [
    "k", "gamma", "lambda", "c1", "K", "NAN", "INFINITY", "HUGE_VAL", "M_PI", "errno", "EDOM",
    "linux", "unix", "I", "bool", "double", "int", "static", "fn", "type", "self", "k_", "_k", "x",
];

const UNARY: [&str; 11] = [
    "sin", "cos", "exp", "sqrt", "abs", "sign", "tanh", "atan", "ln", "asin", "acos",
];

fn pick<'a>(rng: &mut Rng, from: &[&'a str]) -> &'a str {
    from[rng.below(from.len() as u64) as usize]
}

fn int(rng: &mut Rng, lo: i64, hi: i64) -> i64 {
    lo + rng.below((hi - lo + 1) as u64) as i64
}

/// A random expression over `vars` and `consts`, of nesting at most `depth`.
pub fn expr(rng: &mut Rng, vars: &[String], consts: &[String], depth: u32) -> String {
    let leaf = |rng: &mut Rng| -> String {
        match rng.below(4) {
            0 if !consts.is_empty() => consts[rng.below(consts.len() as u64) as usize].clone(),
            1 => format!("{}", int(rng, 0, 5)),
            2 => format!("{:.2}", rng.range(-3.0, 3.0)),
            _ => vars[rng.below(vars.len() as u64) as usize].clone(),
        }
    };
    if depth == 0 || rng.below(5) == 0 {
        return leaf(rng);
    }
    let sub = |rng: &mut Rng| expr(rng, vars, consts, depth - 1);
    match rng.below(11) {
        0 => format!("{} + {}", sub(rng), sub(rng)),
        1 => format!("{} - {}", sub(rng), sub(rng)),
        2 => format!("{} * {}", sub(rng), sub(rng)),
        3 => format!("({}) / ({})", sub(rng), sub(rng)),
        4 => format!("-({})", sub(rng)),
        // small and large powers, of a sum too
        5 => {
            let n = if rng.below(4) == 0 {
                int(rng, 20, 200)
            } else {
                int(rng, -3, 6)
            };
            format!("({})^{n}", sub(rng))
        }
        6 => format!("{}({})", pick(rng, &UNARY), sub(rng)),
        7 => format!("sat({}, -1, 1)", sub(rng)),
        8 => {
            let f = pick(rng, &["min", "max", "atan2"]);
            format!("{f}({}, {})", sub(rng), sub(rng))
        }
        9 => format!("({})^({})", sub(rng), sub(rng)),
        _ => format!("({} + 1)^{}", sub(rng), int(rng, 2, 60)),
    }
}

/// One random design file's text.
pub fn design(rng: &mut Rng, k: u64) -> String {
    let n = int(rng, 1, 3) as usize;
    let states: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
    let q = int(rng, 1, 2) as usize;
    let ng = int(rng, 1, 3) as usize;
    let mut gains: Vec<String> = Vec::new();
    while gains.len() < ng {
        let g = pick(rng, &GAIN_NAMES).to_string();
        if !gains.contains(&g) && !states.contains(&g) {
            gains.push(g);
        }
    }
    let mut s = format!(
        "pub struct Fuzz{k};\nstate {};\ninput u;\n",
        states.join(", ")
    );
    if q == 1 {
        s.push_str("unknown theta;\n");
    } else {
        s.push_str("unknown theta[2];\n");
    }
    let decl: Vec<String> = gains
        .iter()
        .map(|g| format!("{g} = {:.2}", rng.range(0.1, 3.0)))
        .collect();
    s.push_str(&format!("gain {};\n", decl.join(", ")));
    let mut vars = states.clone();
    if rng.below(3) == 0 {
        let body = expr(rng, &states, &gains, 2);
        s.push_str(&format!("let h = {body};\n"));
        vars.push("h".into());
    }
    // the regressor of the unknown: a product of powers, sometimes a builtin
    let phi = match rng.below(4) {
        0 => format!("({} + 1)^{}", states[0], int(rng, 1, 150)),
        1 => expr(rng, &vars, &[], 2),
        2 => format!("{}^{}", states[0], int(rng, 1, 4)),
        _ => format!(
            "({} + {})^{}*({} + 1)^{}",
            states[0],
            states[n - 1],
            int(rng, 1, 40),
            states[n - 1],
            int(rng, 1, 40)
        ),
    };
    // a vector unknown enters through `dot` with a two-element regressor
    let reg = if q == 1 {
        phi.clone()
    } else {
        format!("[{phi}, {}]", expr(rng, &states, &[], 1))
    };
    let times = |what: &str| {
        if q == 1 {
            format!("{what} * {reg}")
        } else {
            format!("dot({reg}, {what})")
        }
    };
    s.push_str("plant {\n");
    for (i, x) in states.iter().enumerate() {
        let mut rhs = if i + 1 < n {
            states[i + 1].clone()
        } else {
            expr(rng, &vars, &gains, 2)
        };
        if i == 0 {
            rhs = format!("{rhs} + {}", times("theta"));
        }
        if i + 1 == n {
            rhs = format!("{rhs} + u");
        }
        s.push_str(&format!("    der({x}) = {rhs};\n"));
    }
    s.push_str("}\n");
    let g0 = &gains[0];
    let beta = match rng.below(4) {
        0 => format!("{g0} * integrate({reg}, {})", states[0]),
        1 => format!("potential(theta, {g0})"),
        2 => {
            let e = expr(rng, &states, &gains, 2);
            if q == 1 {
                e
            } else {
                format!("[{e}, {}]", expr(rng, &states, &gains, 1))
            }
        }
        _ => format!("{g0} * {}", states[0]),
    };
    s.push_str(&format!("beta theta = {beta};\n"));
    let kx = gains[gains.len() - 1].clone();
    s.push_str(&format!(
        "control u = -{kx} * {} - {};\n",
        states[n - 1],
        times("est(theta)")
    ));
    s
}

/// What one design came to.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Refused with an error (the expected end of most wrong designs).
    Refused,
    /// Derived and exported; `gcc` is whether gcc took the C (`None`: not tried).
    Exported { gcc: Option<bool> },
    /// Derived, but the C export failed (an error, not a panic).
    NoC(String),
    /// A law holds a non-finite constant.
    NonFinite(String),
    /// The derivation or the export panicked.
    Panicked(String),
}

/// Whether a law's text holds a `NaN` or `inf` token.
fn non_finite(text: &str) -> bool {
    text.split(|c: char| !c.is_ascii_alphanumeric() && c != '_')
        .any(|w| w == "NaN" || w == "inf")
}

/// Derives and exports `body`; with `gcc_dir`, writes the C there and has
/// `gcc -std=c99 -pedantic -Wall -Wextra -Werror -fsyntax-only` read it.
pub fn check(body: &str, gcc_dir: Option<&std::path::Path>) -> Outcome {
    use std::panic::{catch_unwind, AssertUnwindSafe};
    let loaded = catch_unwind(AssertUnwindSafe(|| iandi_export::load(body)));
    let model = match loaded {
        Err(p) => return Outcome::Panicked(panic_text(&p)),
        Ok(Err(_)) => return Outcome::Refused,
        Ok(Ok(m)) => m,
    };
    if let Some(l) = model.laws_text.iter().find(|l| non_finite(l)) {
        return Outcome::NonFinite(l.clone());
    }
    let exported = catch_unwind(AssertUnwindSafe(|| {
        iandi_export::c_export(&model, iandi_export::Precision::F64)
    }));
    let c = match exported {
        Err(p) => return Outcome::Panicked(panic_text(&p)),
        Ok(Err(e)) => return Outcome::NoC(e.to_string()),
        Ok(Ok(c)) => c,
    };
    let Some(dir) = gcc_dir else {
        return Outcome::Exported { gcc: None };
    };
    let _ = std::fs::remove_dir_all(dir);
    if iandi_export::write_files(dir, &c.files()).is_err() {
        return Outcome::NoC("cannot write the files".into());
    }
    let ok = std::process::Command::new("gcc")
        .current_dir(dir)
        .args([
            "-std=c99",
            "-pedantic",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-fsyntax-only",
        ])
        .arg(&c.files.source_name)
        .output()
        .is_ok_and(|o| o.status.success());
    Outcome::Exported { gcc: Some(ok) }
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "a panic without a message".into())
}
