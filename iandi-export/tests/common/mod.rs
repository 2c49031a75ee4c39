//! Shared by the export tests: the paper's designs (export model and generated
//! Rust side by side), gcc, scratch folders, the C driver.
#![allow(dead_code)]

pub mod grammar;

use iandi_export::{builtin, load, Model};
use iandi_runtime::{Design, State};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Where a test may write (a folder of its own under the target directory).
pub fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("iandi-export")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch folder");
    d
}

/// Whether `gcc` runs; prints why a test is skipped if not.
pub fn have_gcc(test: &str) -> bool {
    let ok = Command::new("gcc")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        eprintln!("SKIPPED {test}: gcc is not installed (the C export is checked with gcc -std=c99 -pedantic)");
    }
    ok
}

/// The strict flags every exported file must pass.
pub const STRICT: [&str; 6] = [
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-pedantic",
    "-O2",
];

/// `gcc STRICT sources -o out -lm` in `dir`; panics with gcc's output on failure.
pub fn gcc(dir: &Path, sources: &[&str], out: &str, extra: &[&str]) -> PathBuf {
    let o = Command::new("gcc")
        .current_dir(dir)
        .args(STRICT)
        .args(extra)
        .args(sources)
        .args(["-o", out, "-lm"])
        .output()
        .expect("gcc runs");
    assert!(
        o.status.success(),
        "gcc failed in {}:\n{}",
        dir.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    dir.join(out)
}

/// Runs `exe` with `input` on stdin (through a file beside it: no pipe to
/// fill); its stdout as numbers, one row per line.
pub fn run_rows(exe: &Path, input: &str) -> Vec<Vec<f64>> {
    let file = exe.with_extension("in");
    std::fs::write(&file, input).expect("input file");
    let out = Command::new(exe)
        .stdin(std::fs::File::open(&file).expect("input"))
        .output()
        .expect("driver runs");
    assert!(
        out.status.success(),
        "driver failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .expect("utf8")
        .lines()
        .map(|l| {
            l.split_whitespace()
                .map(|t| t.parse::<f64>().expect("number"))
                .collect()
        })
        .collect()
}

/// A paper design: its built-in name and the generated Rust's laws as a
/// function of one point (see [`rust_row`]).
pub struct Paper {
    pub name: &'static str,
    pub rust: fn(&[f64], &Model) -> Vec<f64>,
}

/// The paper's designs (every `design!` block of the designs crate).
pub fn paper() -> Vec<Paper> {
    use iandi_designs::{boost, example1, flight, visual_servo, wing_rock};
    vec![
        Paper {
            name: "example1",
            rust: rust_row::<example1::Example1>,
        },
        Paper {
            name: "wing-rock",
            rust: rust_row::<wing_rock::WingRock>,
        },
        Paper {
            name: "visual-servo",
            rust: rust_row::<visual_servo::VisualServo>,
        },
        Paper {
            name: "boost",
            rust: rust_row::<boost::Boost>,
        },
        Paper {
            name: "flight-attitude",
            rust: rust_row::<flight::attitude::Attitude>,
        },
        Paper {
            name: "flight-airspeed-cubic",
            rust: rust_row::<flight::airspeed::AirspeedCubic>,
        },
        Paper {
            name: "flight-airspeed-linear",
            rust: rust_row::<flight::airspeed::AirspeedLinear>,
        },
        Paper {
            name: "flight-line-guidance",
            rust: rust_row::<flight::guidance::LineGuidance>,
        },
        Paper {
            name: "flight-arc-guidance",
            rust: rust_row::<flight::guidance::ArcGuidance>,
        },
    ]
}

pub fn model(name: &str) -> Model {
    load(&builtin(name).expect("built-in")).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Numbers one point holds: `y, θ̂, u, r, x, θ, unc`.
pub fn point_len(m: &Model) -> usize {
    let s = m.sizes();
    s.ny + s.q + s.m + s.nr + s.n + s.q + s.p
}

/// What the driver prints for one point: `est, u = control, w = update(u
/// given), plant dx, closed-loop dxc, θ̂ after one step of 1e-3 s`.
pub fn rust_row<D: Design + Default>(pt: &[f64], m: &Model) -> Vec<f64> {
    let s = m.sizes();
    let mut at = 0;
    let mut take = |n: usize| {
        let v = &pt[at..at + n];
        at += n;
        v.to_vec()
    };
    let (y, th, u, r, x, theta, unc) = (
        take(s.ny),
        take(s.q),
        take(s.m),
        take(s.nr),
        take(s.n),
        take(s.q),
        take(s.p),
    );
    let d = D::default();
    let y_ = D::Measured::from_slice(&y).expect("y");
    let th_ = D::Estimate::from_slice(&th).expect("th");
    let u_ = D::Input::from_slice(&u).expect("u");
    let r_ = D::Reference::from_slice(&r).expect("r");
    let x_ = D::State::from_slice(&x).expect("x");
    let theta_ = D::Estimate::from_slice(&theta).expect("theta");
    let unc_ = D::Uncertain::from_slice(&unc).expect("unc");
    let mut out = Vec::new();
    out.extend_from_slice(d.estimate(&y_, &th_, &r_).as_slice());
    out.extend_from_slice(d.control(&y_, &th_, &r_).as_slice());
    out.extend_from_slice(d.update(&y_, &th_, &u_, &r_).as_slice());
    out.extend_from_slice(d.plant(&x_, &u_, &theta_, &unc_, &r_).as_slice());
    let mut xc = x.clone();
    xc.extend(&th);
    let xc_ = D::Closed::from_slice(&xc).expect("xc");
    out.extend_from_slice(d.closed_loop_rhs(0.0, &xc_, &theta_, &unc_, &r_).as_slice());
    out.extend_from_slice(rk4_hat(&d, &y_, &th_, &u_, &r_, 1e-3).as_slice());
    out
}

/// θ̂ after one classical RK4 step of the generated update law, y, u, r held
/// (the exported `NAME_step`).
pub fn rk4_hat<D: Design>(
    d: &D,
    y: &D::Measured,
    th: &D::Estimate,
    u: &D::Input,
    r: &D::Reference,
    h: f64,
) -> D::Estimate {
    let f = |t: &D::Estimate| d.update(y, t, u, r);
    let add = |a: &D::Estimate, k: &D::Estimate, s: f64| {
        let mut o = *a;
        for (o, k) in o.as_mut_slice().iter_mut().zip(k.as_slice()) {
            *o += s * k;
        }
        o
    };
    let k1 = f(th);
    let k2 = f(&add(th, &k1, 0.5 * h));
    let k3 = f(&add(th, &k2, 0.5 * h));
    let k4 = f(&add(th, &k3, h));
    let mut o = *th;
    for i in 0..o.as_slice().len() {
        let (a, b, c, e) = (
            k1.as_slice()[i],
            k2.as_slice()[i],
            k3.as_slice()[i],
            k4.as_slice()[i],
        );
        o.as_mut_slice()[i] += h / 6.0 * (a + 2.0 * b + 2.0 * c + e);
    }
    o
}

/// A C driver for `m`: reads points (see [`point_len`]) from stdin, prints
/// [`rust_row`]'s numbers computed by the exported C, `%.17g`.
pub fn driver(m: &Model) -> String {
    let s = m.sizes();
    let pre = &m.prefix;
    let up = pre.to_uppercase();
    let arr = |name: &str, n: usize| {
        if n > 0 {
            format!("    {pre}_real {name}[{n}];\n")
        } else {
            String::new()
        }
    };
    let args = |names: &[(&str, usize)]| {
        let mut a = vec!["&p".to_string()];
        a.extend(
            names
                .iter()
                .filter(|(_, n)| *n > 0)
                .map(|(x, _)| x.to_string()),
        );
        a.join(", ")
    };
    let mut c = format!("#include <stdio.h>\n#include \"{pre}.h\"\n\nstatic int get({pre}_real *v, int n) {{\n    int i;\n    double d;\n    for (i = 0; i < n; ++i) {{\n        if (scanf(\"%lf\", &d) != 1) {{\n            return 0;\n        }}\n        v[i] = ({pre}_real)d;\n    }}\n    return 1;\n}}\n\nstatic void put(const {pre}_real *v, int n) {{\n    int i;\n    for (i = 0; i < n; ++i) {{\n        printf(\"%.17g \", (double)v[i]);\n    }}\n}}\n\nint main(void)\n{{\n    {pre}_params p;\n");
    for (n, k) in [
        ("y", s.ny),
        ("th", s.q),
        ("u", s.m),
        ("r", s.nr),
        ("x", s.n),
        ("theta", s.q),
        ("unc", s.p),
        ("est", s.q),
        ("uc", s.m),
        ("w", s.q),
        ("dx", s.n),
        ("xc", s.n + s.q),
        ("dxc", s.n + s.q),
    ] {
        c.push_str(&arr(n, k));
    }
    c.push_str(&format!(
        "    int i;\n    {pre}_params_init(&p);\n    for (;;) {{\n"
    ));
    for (n, k) in [
        ("y", s.ny),
        ("th", s.q),
        ("u", s.m),
        ("r", s.nr),
        ("x", s.n),
        ("theta", s.q),
        ("unc", s.p),
    ] {
        if k > 0 {
            c.push_str(&format!(
                "        if (!get({n}, {k})) {{\n            return 0;\n        }}\n"
            ));
        }
    }
    c.push_str(&format!(
        "        {pre}_estimate({});\n",
        args(&[("y", s.ny), ("th", s.q), ("r", s.nr), ("est", s.q)])
    ));
    c.push_str(&format!(
        "        {pre}_control({});\n",
        args(&[("y", s.ny), ("th", s.q), ("r", s.nr), ("uc", s.m)])
    ));
    c.push_str(&format!(
        "        {pre}_update({});\n",
        args(&[
            ("y", s.ny),
            ("th", s.q),
            ("u", s.m),
            ("r", s.nr),
            ("w", s.q)
        ])
    ));
    let put = |a: &str, n: usize| {
        if n > 0 {
            format!("        put({a}, {n});\n")
        } else {
            String::new()
        }
    };
    c.push_str(&(put("est", s.q) + &put("uc", s.m) + &put("w", s.q)));
    c.push_str(&format!(
        "        {pre}_plant({});\n",
        args(&[
            ("x", s.n),
            ("u", s.m),
            ("theta", s.q),
            ("unc", s.p),
            ("r", s.nr),
            ("dx", s.n)
        ])
    ));
    c.push_str(&put("dx", s.n));
    c.push_str(&format!(
        "        for (i = 0; i < {up}_N_STATE; ++i) {{\n            xc[i] = x[i];\n        }}\n"
    ));
    if s.q > 0 {
        c.push_str(&format!("        for (i = 0; i < {up}_N_ESTIMATE; ++i) {{\n            xc[{up}_N_STATE + i] = th[i];\n        }}\n"));
    }
    c.push_str(&format!(
        "        {pre}_closed_loop({});\n",
        args(&[
            ("xc", s.n + s.q),
            ("theta", s.q),
            ("unc", s.p),
            ("r", s.nr),
            ("dxc", s.n + s.q)
        ])
    ));
    c.push_str(&put("dxc", s.n + s.q));
    c.push_str(&format!(
        "        {pre}_step({}, 1e-3);\n",
        args(&[("y", s.ny), ("u", s.m), ("r", s.nr), ("th", s.q)])
    ));
    c.push_str(&put("th", s.q));
    c.push_str("        printf(\"\\n\");\n    }\n}\n");
    c
}
