//! The C99 export: a header and one source file per design, `<math.h>` only.
//!
//! The laws are printed by `iandi_expr::emit::c` from the programs of
//! [`Model`] (the optimised IR the `design!` expansion lowers to Rust). Every
//! function is pure: the parameter struct and the arrays come in, results go
//! out through the caller's arrays; no allocation, no globals, no state.

use crate::model::{Model, Sizes};
use crate::ExportError;
use iandi_expr::emit::c::{helpers, print_program, Dialect, Lang, Precision};
use iandi_expr::emit::Program;
use std::collections::BTreeMap;
use std::fmt::Write;

/// A generated header and source file.
#[derive(Clone, Debug)]
pub struct CFiles {
    /// `wing_rock.h`
    pub header_name: String,
    pub header: String,
    /// `wing_rock.c`
    pub source_name: String,
    pub source: String,
}

/// The signals a law reads, as C (or Rust) expressions.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Env {
    /// β: parameters, references, measured `y`.
    Y,
    /// control: + estimates `e`.
    Ye,
    /// update law: + inputs `u`.
    Yeu,
    /// plant: parameters, references, states `x`, inputs `u`, true values
    /// `theta`, uncertain `unc`.
    Plant,
    /// closed loop: plant + estimates `e`.
    Closed,
}

/// Symbol → expression for the laws of `env`; `field` prints a parameter
/// access (`p->k` in C, `p.k` in Rust).
pub(crate) fn env(
    model: &Model,
    env: Env,
    field: &dyn Fn(&str) -> String,
) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    for p in &model.params {
        m.insert(p.name.clone(), field(&p.field));
    }
    for (i, r) in model.refs.iter().enumerate() {
        m.insert(r.clone(), format!("r[{i}]"));
    }
    match env {
        Env::Y | Env::Ye | Env::Yeu => {
            for (j, s) in model.measured_names().into_iter().enumerate() {
                m.insert(s, format!("y[{j}]"));
            }
        }
        Env::Plant | Env::Closed => {
            for (k, s) in model.states.iter().enumerate() {
                m.insert(s.clone(), format!("x[{k}]"));
            }
            for (i, (t, state)) in model.trues.iter().enumerate() {
                if state.is_none() {
                    m.insert(t.clone(), format!("theta[{i}]"));
                }
            }
            for (i, (a, _)) in model.uncertain.iter().enumerate() {
                m.insert(a.clone(), format!("unc[{i}]"));
            }
        }
    }
    if matches!(env, Env::Ye | Env::Yeu | Env::Closed) {
        for (i, e) in model.ests.iter().enumerate() {
            m.insert(e.clone(), format!("e[{i}]"));
        }
    }
    if matches!(env, Env::Yeu | Env::Plant) {
        for (j, u) in model.inputs.iter().enumerate() {
            m.insert(u.clone(), format!("u[{j}]"));
        }
    }
    m
}

/// The statements computing `program`'s outputs into `out[..]`, indented.
pub(crate) fn body(
    program: &Program,
    d: Dialect,
    map: &BTreeMap<String, String>,
    out: &str,
) -> Result<String, ExportError> {
    let text = print_program(program, d, &|s: &str| map.get(s).cloned())
        .map_err(|e| ExportError::Print(e.to_string()))?;
    let mut s = String::new();
    for b in &text.bindings {
        let _ = writeln!(s, "    {b}");
    }
    for (i, o) in text.outputs.iter().enumerate() {
        let _ = writeln!(s, "    {out}[{i}] = {o};");
    }
    Ok(s)
}

/// `/* .. */` lines of text (a `*/` inside is broken up).
fn comment(lines: &[String]) -> String {
    let mut s = String::from("/*\n");
    for l in lines {
        let l = l.replace("*/", "* /");
        let l = l.trim_end();
        if l.is_empty() {
            s.push_str(" *\n");
        } else {
            let _ = writeln!(s, " * {l}");
        }
    }
    s.push_str(" */\n");
    s
}

/// The C names a parameter list is built from.
struct Sig<'a> {
    real: &'a str,
    params_ty: String,
    sz: Sizes,
    prefix: String,
}

impl Sig<'_> {
    /// `const double y[WING_ROCK_N_MEASURED]`, or nothing for a size-0 array.
    fn arr(&self, konst: bool, name: &str, size: usize, macro_: &str) -> Option<String> {
        (size > 0).then(|| {
            let c = if konst { "const " } else { "" };
            format!(
                "{c}{} {name}[{}_{macro_}]",
                self.real,
                self.prefix.to_uppercase()
            )
        })
    }

    fn list(&self, parts: Vec<Option<String>>) -> String {
        let mut all = vec![format!("const {} *p", self.params_ty)];
        all.extend(parts.into_iter().flatten());
        all.join(", ")
    }
}

/// Arguments of a call: the names whose array is not of size 0.
fn call_args(parts: &[(&str, usize)]) -> String {
    let mut all = vec!["p".to_string()];
    all.extend(
        parts
            .iter()
            .filter(|(_, n)| *n > 0)
            .map(|(a, _)| a.to_string()),
    );
    all.join(", ")
}

/// The header and source of `model` in `precision`; `note` (the f32
/// deviation report) goes into the header's comment.
pub fn c_files(
    model: &Model,
    precision: Precision,
    note: &[String],
) -> Result<CFiles, ExportError> {
    let d = Dialect {
        lang: Lang::C,
        precision,
    };
    let real = d.real();
    let pre = &model.prefix;
    let up = pre.to_uppercase();
    let sz = model.sizes();
    let sig = Sig {
        real,
        params_ty: format!("{pre}_params"),
        sz,
        prefix: pre.clone(),
    };
    let _ = sig.sz;
    let mut h = String::new();
    let mut intro = vec![
        format!(
            "{pre}.h: the I&I controller of the design `{}`, exported by `iandi export`.",
            model.name
        ),
        String::new(),
        format!("C99, <math.h> only; arithmetic in `{real}`. Pure functions: the parameters"),
        "and the arrays come in, results go out through the caller's arrays (no".into(),
        "allocation, no globals). A sampled controller, every dt:".into(),
        format!("    {pre}_control(&p, y, theta_hat, r, u);   apply u (held over dt)"),
        format!("    {pre}_step(&p, y, u, r, theta_hat, dt);  advance the update state"),
        "(arguments of size 0, e.g. r without references, are left out).".into(),
        format!("{pre}_step integrates theta_hat' = w(y, theta_hat, u, r) over dt with y, u"),
        "and r held: one step of the classical fixed-step Runge-Kutta method (RK4).".into(),
        String::new(),
    ];
    intro.extend(note.iter().cloned());
    if !note.is_empty() {
        intro.push(String::new());
    }
    intro.push(format!(
        "Signals: y = [{}]",
        model.measured_names().join(", ")
    ));
    intro.push(format!("         u = [{}]", model.inputs.join(", ")));
    intro.push(format!("         theta_hat = [{}]", model.hats.join(", ")));
    intro.push(format!(
        "         est = theta_hat + beta(y, r) = [{}]",
        model.ests.join(", ")
    ));
    intro.push(format!("         r = [{}]", model.refs.join(", ")));
    intro.push(format!(
        "         x (plant state) = [{}]",
        model.states.join(", ")
    ));
    intro.push(String::new());
    intro.push("The derivation:".into());
    intro.extend(model.laws_text.iter().map(|l| format!("  {l}")));
    h.push_str(&comment(&intro));
    let _ = writeln!(h, "#ifndef {up}_H\n#define {up}_H\n");
    for (m, v) in [
        ("N_STATE", sz.n),
        ("N_MEASURED", sz.ny),
        ("N_INPUT", sz.m),
        ("N_ESTIMATE", sz.q),
        ("N_UNCERTAIN", sz.p),
        ("N_REFERENCE", sz.nr),
        ("N_CLOSED", sz.n + sz.q),
    ] {
        let _ = writeln!(h, "#define {up}_{m} {v}");
    }
    let _ = writeln!(
        h,
        "\n/* The floating-point type of every signal and parameter. */"
    );
    let _ = writeln!(h, "typedef {real} {pre}_real;\n");
    let _ = writeln!(
        h,
        "/* Known constants, gains and nominals; {pre}_params_init sets the design's defaults. */"
    );
    let _ = writeln!(h, "typedef struct {pre}_params {{");
    if model.params.is_empty() {
        let _ = writeln!(h, "    int no_parameters;");
    }
    for p in &model.params {
        let _ = writeln!(h, "    {real} {}; /* {} */", p.field, p.role);
    }
    let _ = writeln!(h, "}} {pre}_params;\n");

    // Declarations and definitions share their signatures.
    let y = || sig.arr(true, "y", sz.ny, "N_MEASURED");
    let th = || sig.arr(true, "theta_hat", sz.q, "N_ESTIMATE");
    let r = || sig.arr(true, "r", sz.nr, "N_REFERENCE");
    let u = || sig.arr(true, "u", sz.m, "N_INPUT");
    let fns: Vec<(String, String, String)> = vec![
        (
            "The design's defaults of the parameters.".into(),
            format!("void {pre}_params_init({pre}_params *p)"),
            {
                let mut b = String::new();
                if model.params.is_empty() {
                    b.push_str("    p->no_parameters = 0;\n");
                }
                for p in &model.params {
                    let _ = writeln!(b, "    p->{} = {};", p.field, d.literal(p.default));
                }
                b
            },
        ),
        (
            "beta(y, r).".into(),
            format!(
                "void {pre}_beta({})",
                sig.list(vec![y(), r(), sig.arr(false, "beta", sz.q, "N_ESTIMATE")])
            ),
            body(&model.beta, d, &env(model, Env::Y, &|f| format!("p->{f}")), "beta")?,
        ),
        (
            "est = theta_hat + beta(y, r): the estimate every law uses.".into(),
            format!(
                "void {pre}_estimate({})",
                sig.list(vec![y(), th(), r(), sig.arr(false, "est", sz.q, "N_ESTIMATE")])
            ),
            {
                let mut b = String::new();
                if sz.q > 0 {
                    let _ = writeln!(b, "    int i;\n    {pre}_beta({});", call_args(&[("y", sz.ny), ("r", sz.nr), ("est", sz.q)]));
                    let _ = writeln!(b, "    for (i = 0; i < {up}_N_ESTIMATE; ++i) {{\n        est[i] += theta_hat[i];\n    }}");
                }
                b
            },
        ),
        (
            "The control law u(y, theta_hat, r) (input bounds applied).".into(),
            format!(
                "void {pre}_control({})",
                sig.list(vec![y(), th(), r(), sig.arr(false, "u", sz.m, "N_INPUT")])
            ),
            {
                let mut b = String::new();
                if sz.q > 0 {
                    let _ = writeln!(b, "    {real} e[{up}_N_ESTIMATE];");
                    let _ = writeln!(b, "    {pre}_estimate({});", call_args(&[("y", sz.ny), ("theta_hat", sz.q), ("r", sz.nr), ("e", sz.q)]));
                    let _ = writeln!(b, "    {{");
                    b.push_str(&indent(&body(&model.control, d, &env(model, Env::Ye, &|f| format!("p->{f}")), "u")?));
                    let _ = writeln!(b, "    }}");
                } else {
                    b.push_str(&body(&model.control, d, &env(model, Env::Ye, &|f| format!("p->{f}")), "u")?);
                }
                b
            },
        ),
        (
            "The update law w = d(theta_hat)/dt at (y, theta_hat, u, r).".into(),
            format!(
                "void {pre}_update({})",
                sig.list(vec![y(), th(), u(), r(), sig.arr(false, "w", sz.q, "N_ESTIMATE")])
            ),
            {
                let mut b = String::new();
                if sz.q > 0 {
                    let _ = writeln!(b, "    {real} e[{up}_N_ESTIMATE];");
                    let _ = writeln!(b, "    {pre}_estimate({});", call_args(&[("y", sz.ny), ("theta_hat", sz.q), ("r", sz.nr), ("e", sz.q)]));
                    let _ = writeln!(b, "    {{");
                    b.push_str(&indent(&body(&model.update, d, &env(model, Env::Yeu, &|f| format!("p->{f}")), "w")?));
                    let _ = writeln!(b, "    }}");
                }
                b
            },
        ),
        (
            "Advance theta_hat over dt with y, u and r held: one classical RK4 step.".into(),
            format!(
                "void {pre}_step({})",
                sig.list(vec![
                    y(),
                    u(),
                    r(),
                    sig.arr(false, "theta_hat", sz.q, "N_ESTIMATE"),
                    Some(format!("{real} dt")),
                ])
            ),
            step_body(model, d),
        ),
        (
            "The design model dx/dt = f(x, u, theta, unc, r); entries of theta that\n   belong to unmeasured states are not read (the state is).".into(),
            format!(
                "void {pre}_plant({})",
                sig.list(vec![
                    sig.arr(true, "x", sz.n, "N_STATE"),
                    u(),
                    sig.arr(true, "theta", sz.q, "N_ESTIMATE"),
                    sig.arr(true, "unc", sz.p, "N_UNCERTAIN"),
                    r(),
                    sig.arr(false, "dx", sz.n, "N_STATE"),
                ])
            ),
            body(&model.plant, d, &env(model, Env::Plant, &|f| format!("p->{f}")), "dx")?,
        ),
        (
            "The closed loop over xc = [x, theta_hat] with the true values theta\n   and unc: the plant model driven by the control law, and the update law.".into(),
            format!(
                "void {pre}_closed_loop({})",
                sig.list(vec![
                    sig.arr(true, "xc", sz.n + sz.q, "N_CLOSED"),
                    sig.arr(true, "theta", sz.q, "N_ESTIMATE"),
                    sig.arr(true, "unc", sz.p, "N_UNCERTAIN"),
                    r(),
                    sig.arr(false, "dxc", sz.n + sz.q, "N_CLOSED"),
                ])
            ),
            closed_body(model, d)?,
        ),
    ];
    for (doc, s, _) in &fns {
        let _ = writeln!(h, "/* {doc} */\n{s};\n");
    }
    let _ = writeln!(h, "#endif /* {up}_H */");

    let mut c = String::new();
    c.push_str(&comment(&[
        format!(
            "{pre}.c: the I&I controller of `{}` (see {pre}.h), exported by `iandi export`.",
            model.name
        ),
        "The laws are the design! expansion's programs (the same common".into(),
        "subexpressions and evaluation order), printed as C.".into(),
    ]));
    let _ = writeln!(c, "#include <math.h>\n#include \"{pre}.h\"\n");
    c.push_str(&helpers(d, &model.rules()));
    c.push('\n');
    for (_, s, b) in &fns {
        let b = mark_unused(s, b);
        let _ = writeln!(c, "{s}\n{{\n{b}}}\n");
    }
    Ok(CFiles {
        header_name: format!("{pre}.h"),
        header: h,
        source_name: format!("{pre}.c"),
        source: c,
    })
}

fn indent(s: &str) -> String {
    s.lines()
        .map(|l| {
            if l.is_empty() {
                "\n".to_string()
            } else {
                format!("    {l}\n")
            }
        })
        .collect()
}

/// The body with `(void)a;` in front for each argument `a` of the signature
/// it does not name (a law need not read every signal: -Wunused-parameter).
pub(crate) fn mark_unused(signature: &str, body: &str) -> String {
    let inner = &signature
        [signature.find('(').map_or(0, |i| i + 1)..signature.rfind(')').unwrap_or(signature.len())];
    let mut pre = String::new();
    for part in inner.split(',') {
        let decl = part.split('[').next().unwrap_or("");
        let Some(name) = decl
            .rsplit(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .find(|w| !w.is_empty())
        else {
            continue;
        };
        if !names(body, name) {
            let _ = writeln!(pre, "    (void){name};");
        }
    }
    pre + body
}

/// Whether `text` has the identifier `a` (not as part of a longer name).
pub(crate) fn names(text: &str, a: &str) -> bool {
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    text.match_indices(a).any(|(i, _)| {
        let before = text[..i].chars().last();
        let after = text[i + a.len()..].chars().next();
        !before.is_some_and(ident) && !after.is_some_and(ident)
    })
}

fn step_body(model: &Model, d: Dialect) -> String {
    let pre = &model.prefix;
    let up = pre.to_uppercase();
    let real = d.real();
    let sz = model.sizes();
    if sz.q == 0 {
        return String::new();
    }
    let upd = |th: &str, k: &str| {
        format!(
            "    {pre}_update({});\n",
            call_args(&[
                ("y", sz.ny),
                (th, sz.q),
                ("u", sz.m),
                ("r", sz.nr),
                (k, sz.q)
            ])
        )
    };
    let half = d.literal(0.5);
    let two = d.literal(2.0);
    let six = d.literal(6.0);
    let mut b = String::new();
    let _ = writeln!(b, "    {real} k1[{up}_N_ESTIMATE], k2[{up}_N_ESTIMATE], k3[{up}_N_ESTIMATE], k4[{up}_N_ESTIMATE], s[{up}_N_ESTIMATE];");
    let _ = writeln!(b, "    int i;");
    b.push_str(&upd("theta_hat", "k1"));
    let _ = writeln!(b, "    for (i = 0; i < {up}_N_ESTIMATE; ++i) {{\n        s[i] = theta_hat[i] + {half} * dt * k1[i];\n    }}");
    b.push_str(&upd("s", "k2"));
    let _ = writeln!(b, "    for (i = 0; i < {up}_N_ESTIMATE; ++i) {{\n        s[i] = theta_hat[i] + {half} * dt * k2[i];\n    }}");
    b.push_str(&upd("s", "k3"));
    let _ = writeln!(b, "    for (i = 0; i < {up}_N_ESTIMATE; ++i) {{\n        s[i] = theta_hat[i] + dt * k3[i];\n    }}");
    b.push_str(&upd("s", "k4"));
    let _ = writeln!(b, "    for (i = 0; i < {up}_N_ESTIMATE; ++i) {{\n        theta_hat[i] += dt / {six} * (k1[i] + {two} * k2[i] + {two} * k3[i] + k4[i]);\n    }}");
    b
}

fn closed_body(model: &Model, d: Dialect) -> Result<String, ExportError> {
    let pre = &model.prefix;
    let up = pre.to_uppercase();
    let real = d.real();
    let sz = model.sizes();
    let map = env(model, Env::Closed, &|f| format!("p->{f}"));
    let mut b = String::new();
    let _ = writeln!(b, "    const {real} *x = xc;");
    if sz.q > 0 {
        let _ = writeln!(b, "    const {real} *theta_hat = xc + {up}_N_STATE;");
        let _ = writeln!(b, "    {real} y[{up}_N_MEASURED], e[{up}_N_ESTIMATE];");
        for (j, &k) in model.measured.iter().enumerate() {
            let _ = writeln!(b, "    y[{j}] = x[{k}];");
        }
        let _ = writeln!(
            b,
            "    {pre}_estimate({});",
            call_args(&[("y", sz.ny), ("theta_hat", sz.q), ("r", sz.nr), ("e", sz.q)])
        );
    }
    let _ = writeln!(b, "    {{");
    b.push_str(&indent(&body(&model.closed, d, &map, "dxc")?));
    let _ = writeln!(b, "    }}");
    Ok(b)
}
