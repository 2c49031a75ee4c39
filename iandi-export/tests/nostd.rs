//! The no_std Rust export: the boost and wing-rock controllers compile in a
//! `#![no_std]` library crate (math through `libm`, no `alloc`), and give the
//! generated Rust's values. The scratch crate lives under the target
//! directory and builds offline (`libm` is in the workspace's lock).

mod common;

use common::*;
use iandi_export::nostd::module;
use iandi_export::Precision;
use iandi_expr::Rng;
use std::process::Command;

const DESIGNS: [&str; 2] = ["boost", "wing-rock"];

#[test]
fn boost_and_wing_rock_build_in_a_no_std_crate_and_equal_the_generated_rust() {
    let root = scratch("nostd-crate");
    let libm_version = "0.2";
    std::fs::create_dir_all(root.join("src")).unwrap();
    std::fs::create_dir_all(root.join("examples")).unwrap();
    std::fs::write(
        root.join("Cargo.toml"),
        format!("[package]\nname = \"iandi-nostd-check\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n[dependencies]\nlibm = \"{libm_version}\"\n\n[workspace]\n"),
    )
    .unwrap();
    // Warnings are errors: a user's `-D warnings` build must take the module as is
    // (no helper that the design never calls).
    let mut lib = String::from("#![no_std]\n#![forbid(unsafe_code)]\n#![deny(warnings)]\n");
    for name in DESIGNS {
        let m = model(name);
        std::fs::write(
            root.join("src").join(format!("{}.rs", m.prefix)),
            module(&m, Precision::F64).expect("module"),
        )
        .unwrap();
        lib.push_str(&format!("pub mod {};\n", m.prefix));
    }
    std::fs::write(root.join("src/lib.rs"), lib).unwrap();
    // A std program over the no_std library: one line of numbers per point.
    std::fs::write(
        root.join("examples/eval.rs"),
        r#"use iandi_nostd_check::{boost, wing_rock};
use std::io::BufRead;
fn main() {
    for line in std::io::stdin().lock().lines() {
        let v: Vec<f64> = line.unwrap().split_whitespace().map(|t| t.parse().unwrap()).collect();
        let mut out: Vec<f64> = Vec::new();
        // boost: y, theta_hat[2], u, ys
        let p = boost::Params::default();
        let (y, th, u, r) = ([v[0]], [v[1], v[2]], [v[3]], [v[4]]);
        out.extend(boost::estimate(&p, &y, &th, &r));
        out.extend(boost::control(&p, &y, &th, &r));
        out.extend(boost::update(&p, &y, &th, &u, &r));
        let mut th2 = th;
        boost::step(&p, &y, &u, &r, &mut th2, 1e-3);
        out.extend(th2);
        // wing rock: x[3], theta_hat[5], u
        let p = wing_rock::Params::default();
        let (x, th, u) = ([v[5], v[6], v[7]], [v[8], v[9], v[10], v[11], v[12]], [v[13]]);
        out.extend(wing_rock::estimate(&p, &x, &th, &[]));
        out.extend(wing_rock::control(&p, &x, &th, &[]));
        out.extend(wing_rock::update(&p, &x, &th, &u, &[]));
        let mut th2 = th;
        wing_rock::step(&p, &x, &u, &[], &mut th2, 1e-3);
        out.extend(th2);
        let s: Vec<String> = out.iter().map(|x| format!("{x:e}")).collect();
        println!("{}", s.join(" "));
    }
}
"#,
    )
    .unwrap();
    let target = root.join("target");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let build = Command::new(&cargo)
        .current_dir(&root)
        .args([
            "build",
            "--offline",
            "--quiet",
            "--lib",
            "--examples",
            "--target-dir",
        ])
        .arg(&target)
        .env_remove("RUSTFLAGS")
        .output()
        .expect("cargo runs");
    assert!(
        build.status.success(),
        "the no_std crate does not build:\n{}",
        String::from_utf8_lossy(&build.stderr)
    );
    let mut rng = Rng::seed_from(4);
    let pts: Vec<Vec<f64>> = (0..1000)
        .map(|_| {
            let mut p: Vec<f64> = (0..14).map(|_| rng.range(-2.0, 2.0)).collect();
            p[4] = rng.range(5.0, 30.0); // y* of the boost converter
            p
        })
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
    let rows = run_rows(&target.join("debug/examples/eval"), &input);
    let _ = std::fs::remove_dir_all(&target);
    assert_eq!(rows.len(), pts.len());
    let b = iandi_designs::boost::Boost::default();
    let w = iandi_designs::wing_rock::WingRock::default();
    let mut worst = 0.0f64;
    for (v, row) in pts.iter().zip(&rows) {
        let (y, th, u, r) = ([v[0]], [v[1], v[2]], [v[3]], [v[4]]);
        let mut expect: Vec<f64> = Vec::new();
        expect.extend(b.estimate(&y, &th, &r));
        expect.extend(b.control(&y, &th, &r));
        expect.extend(b.update(&y, &th, &u, &r));
        expect.extend(rk4_hat(&b, &y, &th, &u, &r, 1e-3));
        let (x, th, u) = (
            [v[5], v[6], v[7]],
            [v[8], v[9], v[10], v[11], v[12]],
            [v[13]],
        );
        expect.extend(w.estimate(&x, &th, &[]));
        expect.extend(w.control(&x, &th, &[]));
        expect.extend(w.update(&x, &th, &u, &[]));
        expect.extend(rk4_hat(&w, &x, &th, &u, &[], 1e-3));
        assert_eq!(row.len(), expect.len());
        for (k, (a, e)) in row.iter().zip(&expect).enumerate() {
            let d = (a - e).abs() / e.abs().max(1.0);
            worst = worst.max(d);
            // `{:e}` prints the shortest text that reads back to the same f64.
            assert!(
                d <= 1e-12,
                "entry {k} at {v:?}: no_std {a}, generated Rust {e}"
            );
        }
    }
    eprintln!("no_std export: 1000 points, largest |no_std - Rust| / max(1, |Rust|) = {worst:e}");
}
