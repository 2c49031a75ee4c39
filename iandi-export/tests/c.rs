//! The C99 export: it compiles under `gcc -std=c99 -Wall -Wextra -Werror
//! -pedantic` and computes what the generated Rust computes, at 1000 random
//! points per paper design; the documented C program runs.

mod common;

use common::*;
use iandi_export::{c_export, write_files, Precision};
use iandi_expr::Rng;

/// |a − b| ≤ 1e-12 · max(|a|, |b|) (both NaN, or equal infinities, agree).
fn agree(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

#[test]
fn every_paper_design_compiles_strictly_and_equals_the_generated_rust() {
    if !have_gcc("c::every_paper_design_compiles_strictly_and_equals_the_generated_rust") {
        return;
    }
    for d in paper() {
        let m = model(d.name);
        let dir = scratch(&format!("c-{}", d.name));
        let export = c_export(&m, Precision::F64).expect("export");
        let mut files = export.files();
        files.push(("driver.c".into(), driver(&m)));
        write_files(&dir, &files).expect("write");
        let exe = gcc(
            &dir,
            &[&format!("{}.c", m.prefix), "driver.c"],
            "driver",
            &[],
        );
        let mut rng = Rng::seed_from(1000);
        let n = point_len(&m);
        let points: Vec<Vec<f64>> = (0..1000)
            .map(|_| (0..n).map(|_| rng.range(-2.0, 2.0)).collect())
            .collect();
        let input: String = points
            .iter()
            .map(|p| {
                p.iter()
                    .map(|v| format!("{v:e}"))
                    .collect::<Vec<_>>()
                    .join(" ")
                    + "\n"
            })
            .collect();
        let rows = run_rows(&exe, &input);
        assert_eq!(rows.len(), points.len(), "{}", d.name);
        let (mut worst, mut compared) = (0.0f64, 0usize);
        for (p, c) in points.iter().zip(&rows) {
            let r = (d.rust)(p, &m);
            assert_eq!(c.len(), r.len(), "{}", d.name);
            for (k, (a, b)) in c.iter().zip(&r).enumerate() {
                assert!(
                    agree(*a, *b),
                    "{} at {p:?}, entry {k}: C {a:e}, Rust {b:e}",
                    d.name
                );
                if a.is_finite() && *b != 0.0 {
                    worst = worst.max((a - b).abs() / b.abs());
                }
                compared += 1;
            }
        }
        eprintln!(
            "{}: {compared} values at 1000 points, largest relative difference {worst:e}",
            d.name
        );
    }
}

/// The generated Rust's sampled loop: the design model at the true θ
/// integrated by RK4 (10 substeps per sample), the controller sampled every
/// `dt` (control, then `rk4_hat` for θ̂ with y, u, r held).
fn rust_sampled_loop<D: iandi_runtime::Design + Default>(
    x0: &[f64],
    theta: &[f64],
    dt: f64,
    samples: usize,
) -> Vec<Vec<f64>> {
    use iandi_runtime::State;
    let d = D::default();
    let mut x = D::State::from_slice(x0).unwrap();
    let theta = D::Estimate::from_slice(theta).unwrap();
    let mut th = D::Estimate::zeros();
    let (unc, r) = (D::Uncertain::zeros(), D::Reference::zeros());
    let mut out = Vec::new();
    for _ in 0..samples {
        let y = D::measure(&x);
        let u = d.control(&y, &th, &r);
        th = rk4_hat(&d, &y, &th, &u, &r, dt);
        let h = dt / 10.0;
        for _ in 0..10 {
            let f = |x: &D::State| d.plant(x, &u, &theta, &unc, &r);
            let add = |a: &D::State, k: &D::State, s: f64| {
                let mut o = *a;
                for (o, k) in o.as_mut_slice().iter_mut().zip(k.as_slice()) {
                    *o += s * k;
                }
                o
            };
            let k1 = f(&x);
            let k2 = f(&add(&x, &k1, 0.5 * h));
            let k3 = f(&add(&x, &k2, 0.5 * h));
            let k4 = f(&add(&x, &k3, h));
            for i in 0..x.as_slice().len() {
                let (a, b, c, e) = (
                    k1.as_slice()[i],
                    k2.as_slice()[i],
                    k3.as_slice()[i],
                    k4.as_slice()[i],
                );
                x.as_mut_slice()[i] += h / 6.0 * (a + 2.0 * b + 2.0 * c + e);
            }
        }
        let mut row = x.as_slice().to_vec();
        row.extend_from_slice(th.as_slice());
        row.extend_from_slice(u.as_slice());
        out.push(row);
    }
    out
}

#[test]
fn a_sampled_wing_rock_loop_driven_by_the_c_controller_follows_the_rust_one() {
    if !have_gcc("c::a_sampled_wing_rock_loop_driven_by_the_c_controller_follows_the_rust_one") {
        return;
    }
    let m = model("wing-rock");
    let dir = scratch("c-sampled-wing-rock");
    let export = c_export(&m, Precision::F64).expect("export");
    // The same loop in C: the exported plant model, control and step.
    let main = r#"#include <stdio.h>
#include "wing_rock.h"

static void rk4(const wing_rock_params *p, double x[3], const double u[1], const double theta[5], double h)
{
    double k1[3], k2[3], k3[3], k4[3], s[3];
    int i;
    wing_rock_plant(p, x, u, theta, k1);
    for (i = 0; i < 3; ++i) { s[i] = x[i] + 0.5 * h * k1[i]; }
    wing_rock_plant(p, s, u, theta, k2);
    for (i = 0; i < 3; ++i) { s[i] = x[i] + 0.5 * h * k2[i]; }
    wing_rock_plant(p, s, u, theta, k3);
    for (i = 0; i < 3; ++i) { s[i] = x[i] + h * k3[i]; }
    wing_rock_plant(p, s, u, theta, k4);
    for (i = 0; i < 3; ++i) { x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]); }
}

int main(void)
{
    wing_rock_params p;
    double x[3] = {0.4, 0.0, 0.0}, th[5] = {0.0, 0.0, 0.0, 0.0, 0.0}, u[1];
    const double theta[5] = {0.0, -18.59521, 0.47947, -1.97488, 0.00954708};
    const double dt = 1e-3;
    int k, j;
    wing_rock_params_init(&p);
    for (k = 0; k < 5000; ++k) {
        double y[3];
        y[0] = x[0]; y[1] = x[1]; y[2] = x[2];
        wing_rock_control(&p, y, th, u);
        wing_rock_step(&p, y, u, th, dt);
        for (j = 0; j < 10; ++j) { rk4(&p, x, u, theta, dt / 10.0); }
        for (j = 0; j < 3; ++j) { printf("%.17g ", x[j]); }
        for (j = 0; j < 5; ++j) { printf("%.17g ", th[j]); }
        printf("%.17g\n", u[0]);
    }
    return 0;
}
"#;
    let mut files = export.files();
    files.push(("main.c".into(), main.into()));
    write_files(&dir, &files).expect("write");
    let exe = gcc(&dir, &["wing_rock.c", "main.c"], "loop", &[]);
    let c = run_rows(&exe, "");
    let theta = [0.0, -18.59521, 0.47947, -1.97488, 0.00954708];
    let rust = rust_sampled_loop::<iandi_designs::wing_rock::WingRock>(
        &[0.4, 0.0, 0.0],
        &theta,
        1e-3,
        5000,
    );
    assert_eq!(c.len(), rust.len());
    let mut worst = 0.0f64;
    for (k, (a, b)) in c.iter().zip(&rust).enumerate() {
        for (i, (a, b)) in a.iter().zip(b).enumerate() {
            let e = (a - b).abs() / b.abs().max(1.0);
            worst = worst.max(e);
            assert!(e <= 1e-9, "sample {k}, entry {i}: C {a}, Rust {b}");
        }
    }
    // The loop did something: the roll angle went from 0.4 rad to near 0.
    assert!(rust[4999][0].abs() < 0.05, "x1(5 s) = {}", rust[4999][0]);
    eprintln!("sampled wing rock, 5000 samples: largest |C - Rust| / max(1, |Rust|) = {worst:e}");
}

/// The guide's C program (docs/guide.md, section 9), verbatim.
fn guide_program() -> String {
    let guide = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/guide.md"))
        .expect("guide");
    let sec = &guide[guide.find("## 9.").expect("section 9")..];
    let start = sec.find("```c\n").expect("a C block") + 5;
    let end = start + sec[start..].find("```").expect("end of block");
    sec[start..end].to_string()
}

#[test]
fn the_guides_c_program_runs_the_exported_boost_controller() {
    if !have_gcc("c::the_guides_c_program_runs_the_exported_boost_controller") {
        return;
    }
    let m = model("boost");
    let dir = scratch("c-guide");
    let mut files = c_export(&m, Precision::F64).expect("export").files();
    let program = guide_program();
    assert!(
        program.lines().count() <= 12,
        "the guide's program is short"
    );
    files.push(("main.c".into(), program));
    write_files(&dir, &files).expect("write");
    let exe = gcc(&dir, &["main.c", "boost.c"], "guide", &[]);
    let out = std::process::Command::new(&exe).output().expect("runs");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    // The same loop on the generated Rust.
    let d = iandi_designs::boost::Boost::default();
    let (y, ys) = ([15.0], [15.0]);
    let mut th = [0.0; 2];
    let mut u = [0.0];
    for _ in 0..2000 {
        u = d.control(&y, &th, &ys);
        th = rk4_hat(&d, &y, &th, &u, &ys, 5e-5);
    }
    assert_eq!(
        text.trim(),
        format!("u = {:.6}, E_hat = {:.6}", u[0], th[0]),
        "{text}"
    );
}

#[test]
fn float_export_compiles_strictly_reports_its_deviation_and_computes_in_float() {
    if !have_gcc("c::float_export_compiles_strictly_reports_its_deviation_and_computes_in_float") {
        return;
    }
    for name in ["boost", "wing-rock", "flight-attitude"] {
        let m = model(name);
        let dir = scratch(&format!("c-f32-{name}"));
        let export = c_export(&m, Precision::F32).expect("export");
        let dev = export
            .deviation
            .as_ref()
            .expect("float exports measure their deviation");
        assert!(
            export
                .files
                .header
                .contains("float precision: largest deviation"),
            "{name}"
        );
        assert!(
            export.files.source.contains("f;") || export.files.source.contains("f)"),
            "{name}: float literals"
        );
        assert!(
            !export.files.source.contains("double"),
            "{name}: no double in float code"
        );
        // float carries about 7 digits: the deviation is small against the largest value.
        for (d, big) in dev.control.iter().chain(&dev.update) {
            assert!(
                d.is_finite() && *d <= 1e-3 * big.max(1.0),
                "{name}: deviation {d} of values up to {big}"
            );
        }
        let mut files = export.files();
        files.push(("driver.c".into(), driver(&m)));
        write_files(&dir, &files).expect("write");
        let exe = gcc(
            &dir,
            &[&format!("{}.c", m.prefix), "driver.c"],
            "driver",
            &[],
        );
        // The float C's control law equals the float interpreter of the same program.
        let s = m.sizes();
        let mut rng = Rng::seed_from(32);
        let pts: Vec<Vec<f64>> = (0..200)
            .map(|_| (0..point_len(&m)).map(|_| rng.range(-1.0, 1.0)).collect())
            .collect();
        let input: String = pts
            .iter()
            .map(|p| {
                p.iter()
                    .map(|v| format!("{v:e}"))
                    .collect::<Vec<_>>()
                    .join(" ")
                    + "\n"
            })
            .collect();
        let rows = run_rows(&exe, &input);
        for (p, row) in pts.iter().zip(&rows) {
            let y = &p[..s.ny];
            let th = &p[s.ny..s.ny + s.q];
            let r = &p[s.ny + s.q + s.m..s.ny + s.q + s.m + s.nr];
            let (u32_, _) = iandi_export::precision::laws::<f32>(&m, y, th, r);
            for (j, u) in u32_.iter().enumerate() {
                let c = row[s.q + j];
                assert!(
                    (c - u).abs() <= 1e-5 * u.abs().max(1.0),
                    "{name}: float C u {c}, float interpreter {u}"
                );
            }
        }
    }
}

#[test]
fn the_export_is_deterministic() {
    for name in ["boost", "flight-attitude"] {
        let a = c_export(&model(name), Precision::F64).unwrap().files();
        let b = c_export(&model(name), Precision::F64).unwrap().files();
        assert_eq!(a, b, "{name}");
    }
}

/// Parameters named as C keywords, `<math.h>`/`<errno.h>`/`<complex.h>`
/// macros, reserved identifiers or gcc's GNU-mode `linux` get fields of their
/// own, the export compiles under the strict flags and under `-std=gnu99`
/// with those headers included first, and computes with the right values.
#[test]
fn parameters_named_as_c_macros_export_c_that_gcc_accepts() {
    if !have_gcc("c::parameters_named_as_c_macros_export_c_that_gcc_accepts") {
        return;
    }
    let names = [
        "NAN", "NAN_", "INFINITY", "HUGE_VAL", "M_PI", "errno", "EDOM", "FP_NAN", "linux", "unix",
        "I", "NULL", "bool", "complex", "EOF",
    ];
    let gains: Vec<String> = names
        .iter()
        .enumerate()
        .map(|(i, n)| format!("{n} = {}.0", i + 1))
        .collect();
    let body = format!(
        "pub struct Reserved;\nstate x;\ninput u;\nunknown theta;\ngain {};\n\
         plant {{ der(x) = theta * x^2 + u; }}\nbeta theta = NAN * x^3 / 3;\n\
         control u = -({}) * x - est(theta) * x^2;\n",
        gains.join(", "),
        names.join(" + ")
    );
    let m = iandi_export::load(&body).expect("the design derives");
    let fields: Vec<(&str, &str)> = m
        .params
        .iter()
        .map(|p| (p.name.as_str(), p.field.as_str()))
        .collect();
    for (name, field) in [
        ("NAN", "NAN__"),
        ("NAN_", "NAN_"),
        ("M_PI", "M_PI_"),
        ("errno", "errno_"),
        ("EDOM", "EDOM_"),
        ("linux", "linux_"),
        ("I", "I_"),
        ("bool", "bool_"),
    ] {
        assert!(fields.contains(&(name, field)), "{name}: {fields:?}");
    }
    let dir = scratch("c-reserved-names");
    let export = c_export(&m, Precision::F64).expect("export");
    let mut files = export.files();
    files.push((
        "driver.c".into(),
        format!(
            "#include <errno.h>\n#include <complex.h>\n#include <stdbool.h>\n#include <stdlib.h>\n{}",
            driver(&m)
        ),
    ));
    write_files(&dir, &files).expect("write");
    let sources = [format!("{}.c", m.prefix), "driver.c".to_string()];
    let sources: Vec<&str> = sources.iter().map(String::as_str).collect();
    // y, θ̂, u, x, θ
    let (x, th) = (0.5, 0.25);
    let input = format!("{x} {th} 0.1 {x} 1.0\n");
    let total: f64 = (1..=names.len()).map(|i| i as f64).sum();
    let est = th + x * x * x / 3.0;
    for std in ["-std=c99", "-std=gnu99"] {
        let exe = gcc(&dir, &sources, "driver", &[std]);
        let rows = run_rows(&exe, &input);
        assert!(agree(rows[0][0], est), "{std}: est {}", rows[0][0]);
        let u = -total * x - est * x * x;
        assert!(agree(rows[0][1], u), "{std}: u {} against {u}", rows[0][1]);
    }
}
