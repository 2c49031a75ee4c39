//! The `#![no_std]` Rust export: one module with the controller's functions
//! (those of the C export), math through the `libm` crate, no allocation.
//!
//! This is an export of the same laws (the same optimised programs, printed by
//! `iandi_expr::emit::c` in its Rust-with-libm dialect), not the `design!`
//! expansion: that code calls `f64` methods (`x.sin()`), which need `std`.

use crate::c::{env, Env};
use crate::model::Model;
use crate::ExportError;
use iandi_expr::emit::c::{helpers, print_program, Dialect, Lang, Precision};
use iandi_expr::emit::Program;
use std::fmt::Write as _;

fn body(p: &Program, d: Dialect, m: &Model, e: Env) -> Result<String, ExportError> {
    let map = env(m, e, &|f| format!("p.{f}"));
    let t = print_program(p, d, &|s: &str| map.get(s).cloned())
        .map_err(|e| ExportError::Print(e.to_string()))?;
    let mut s = String::new();
    for b in &t.bindings {
        let _ = writeln!(s, "    {b}");
    }
    let _ = writeln!(s, "    [{}]", t.outputs.join(", "));
    Ok(s)
}

/// The module's text (a file to `mod` into a `#![no_std]` crate depending on
/// `libm`).
pub fn module(m: &Model, precision: Precision) -> Result<String, ExportError> {
    let d = Dialect {
        lang: Lang::RustLibm,
        precision,
    };
    let r = d.real();
    let s = m.sizes();
    let mut o = String::new();
    let _ = writeln!(
        o,
        "//! The I&I controller of the design `{}`, exported by `iandi export --rust-no-std`:",
        m.name
    );
    let _ = writeln!(
        o,
        "//! `#![no_std]`-compatible (math through `libm`), no allocation, `{r}` arithmetic."
    );
    let _ = writeln!(
        o,
        "//! An export of the design's laws (the programs the `design!` expansion lowers),"
    );
    let _ = writeln!(
        o,
        "//! not the expansion itself. A sampled controller, every `dt`:"
    );
    let _ = writeln!(o, "//! `let u = control(&p, &y, &theta_hat, &r);` then `step(&p, &y, &u, &r, &mut theta_hat, dt);`");
    let _ = writeln!(
        o,
        "//! (`step`: one classical fixed-step RK4 step of the update law, y, u and r held)."
    );
    let _ = writeln!(o, "//!\n//! The derivation:");
    for l in &m.laws_text {
        let _ = writeln!(o, "//!     {l}");
    }
    let _ = writeln!(
        o,
        "#![allow(non_snake_case, unused_variables, unused_parens, clippy::all)]\n"
    );
    for (n, v) in [
        ("N_STATE", s.n),
        ("N_MEASURED", s.ny),
        ("N_INPUT", s.m),
        ("N_ESTIMATE", s.q),
        ("N_UNCERTAIN", s.p),
        ("N_REFERENCE", s.nr),
        ("N_CLOSED", s.n + s.q),
    ] {
        let _ = writeln!(o, "pub const {n}: usize = {v};");
    }
    let _ = writeln!(o, "\n/// Known constants, gains and nominals (`Default`: the design's values).\n#[derive(Clone, Copy, Debug, PartialEq)]\npub struct Params {{");
    for p in &m.params {
        let _ = writeln!(o, "    /// {}\n    pub {}: {r},", p.role, p.field);
    }
    let _ = writeln!(
        o,
        "}}\n\nimpl Default for Params {{\n    fn default() -> Self {{\n        Params {{"
    );
    for p in &m.params {
        let _ = writeln!(o, "            {}: {},", p.field, d.literal(p.default));
    }
    let _ = writeln!(o, "        }}\n    }}\n}}\n");
    o.push_str(&helpers(d, &m.rules()));
    let arr = |n: &str| format!("&[{r}; {n}]");
    let (y, th, u, rr, x, unc) = (
        arr("N_MEASURED"),
        arr("N_ESTIMATE"),
        arr("N_INPUT"),
        arr("N_REFERENCE"),
        arr("N_STATE"),
        arr("N_UNCERTAIN"),
    );
    let _ = writeln!(
        o,
        "\n/// β(y, r).\npub fn beta(p: &Params, y: {y}, r: {rr}) -> [{r}; N_ESTIMATE] {{\n{}}}",
        body(&m.beta, d, m, Env::Y)?
    );
    let _ = writeln!(o, "\n/// `θ̂ + β(y, r)`: the estimate every law uses.\npub fn estimate(p: &Params, y: {y}, theta_hat: {th}, r: {rr}) -> [{r}; N_ESTIMATE] {{\n    let mut e = beta(p, y, r);\n    for (e, t) in e.iter_mut().zip(theta_hat) {{\n        *e += *t;\n    }}\n    e\n}}");
    let _ = writeln!(o, "\n/// The control law `u(y, θ̂, r)` (input bounds applied).\npub fn control(p: &Params, y: {y}, theta_hat: {th}, r: {rr}) -> [{r}; N_INPUT] {{\n    let e = estimate(p, y, theta_hat, r);\n{}}}", body(&m.control, d, m, Env::Ye)?);
    let _ = writeln!(o, "\n/// The update law `w = θ̂̇`.\npub fn update(p: &Params, y: {y}, theta_hat: {th}, u: {u}, r: {rr}) -> [{r}; N_ESTIMATE] {{\n    let e = estimate(p, y, theta_hat, r);\n{}}}", body(&m.update, d, m, Env::Yeu)?);
    let half = d.literal(0.5);
    let two = d.literal(2.0);
    let six = d.literal(6.0);
    let _ = writeln!(o, "\n/// Advances θ̂ over `dt` with y, u and r held: one classical RK4 step.\npub fn step(p: &Params, y: {y}, u: {u}, r: {rr}, theta_hat: &mut [{r}; N_ESTIMATE], dt: {r}) {{\n    let at = |k: &[{r}; N_ESTIMATE], s: {r}| {{\n        let mut o = *theta_hat;\n        for (o, k) in o.iter_mut().zip(k) {{\n            *o += s * k;\n        }}\n        o\n    }};\n    let k1 = update(p, y, theta_hat, u, r);\n    let k2 = update(p, y, &at(&k1, {half} * dt), u, r);\n    let k3 = update(p, y, &at(&k2, {half} * dt), u, r);\n    let k4 = update(p, y, &at(&k3, dt), u, r);\n    for i in 0..N_ESTIMATE {{\n        theta_hat[i] += dt / {six} * (k1[i] + {two} * k2[i] + {two} * k3[i] + k4[i]);\n    }}\n}}");
    let _ = writeln!(o, "\n/// The design model `ẋ = f(x, u, θ, uncertain, r)`.\npub fn plant(p: &Params, x: {x}, u: {u}, theta: {th}, unc: {unc}, r: {rr}) -> [{r}; N_STATE] {{\n{}}}", body(&m.plant, d, m, Env::Plant)?);
    let measured: Vec<String> = m.measured.iter().map(|k| format!("x[{k}]")).collect();
    let _ = writeln!(o, "\n/// The closed loop over `xc = [x, θ̂]` with true values `theta`, `unc`.\npub fn closed_loop(p: &Params, xc: &[{r}; N_CLOSED], theta: {th}, unc: {unc}, r: {rr}) -> [{r}; N_CLOSED] {{\n    let mut x = [0.0 as {r}; N_STATE];\n    x.copy_from_slice(&xc[..N_STATE]);\n    let mut theta_hat = [0.0 as {r}; N_ESTIMATE];\n    theta_hat.copy_from_slice(&xc[N_STATE..]);\n    let e = estimate(p, &[{}], &theta_hat, r);\n{}}}", measured.join(", "), body(&m.closed, d, m, Env::Closed)?);
    Ok(o)
}
