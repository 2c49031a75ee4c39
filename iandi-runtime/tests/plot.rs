//! Plot smoke tests: files are written, non-empty and valid; non-finite data
//! does not crash. Set `IANDI_PLOT_DIR` to keep the figures for inspection.

use iandi_runtime::plot::{Figure, Line, PlotError, Style};

fn out_dir(name: &str) -> std::path::PathBuf {
    match std::env::var_os("IANDI_PLOT_DIR") {
        Some(d) => std::path::PathBuf::from(d),
        None => {
            std::env::temp_dir().join(format!("iandi-plot-tests-{}-{name}", std::process::id()))
        }
    }
}

fn signals() -> (Vec<f64>, Vec<[f64; 3]>) {
    let t: Vec<f64> = (0..=2000).map(|i| i as f64 * 5e-3).collect();
    let ys = t
        .iter()
        .map(|&t| {
            let e = (-0.6 * t).exp();
            [
                0.4 * e * (3.0 * t).cos(),
                0.4 * (-0.9 * t).exp() * (3.0 * t).cos(),
                0.4 * (-1.5 * t).exp(),
            ]
        })
        .collect();
    (t, ys)
}

fn assert_png(path: &std::path::Path) {
    let bytes = std::fs::read(path).unwrap();
    assert!(
        bytes.len() > 1000,
        "{} is {} bytes",
        path.display(),
        bytes.len()
    );
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
}

fn assert_svg(path: &std::path::Path) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    assert!(text.contains("<text"), "labels are drawn");
}

#[test]
fn stacked_time_histories_png_and_svg() {
    let dir = out_dir("time");
    let (t, ys) = signals();
    let col = |k: usize| ys.iter().map(|y| y[k]).collect::<Vec<f64>>();
    let (a, b, c) = (col(0), col(1), col(2));
    let u: Vec<f64> = a.iter().map(|v| -25.0 * v).collect();
    let fig = Figure::new("Wing rock: roll angle and control (three controllers)")
        .panel("roll angle x1 [rad]", |p| {
            p.series("I&I", &t, &a)
                .series("certainty equivalence", &t, &b)
                .series("backstepping", &t, &c)
                .hline("x1 = 0", 0.0)
        })
        .panel("aileron command u [rad]", |p| {
            p.series_styled("I&I", &t, &u, Style::color(0).line(Line::Solid))
        });
    for ext in ["png", "svg"] {
        let path = dir.join(format!("time.{ext}"));
        fig.save(&path).unwrap();
        if ext == "png" {
            assert_png(&path)
        } else {
            assert_svg(&path)
        }
    }
    let svg = fig.to_svg_string().unwrap();
    for label in [
        "roll angle x1 [rad]",
        "time [s]",
        "backstepping",
        "certainty equivalence",
    ] {
        assert!(svg.contains(label), "missing {label}");
    }
}

#[test]
fn phase_trajectories_and_3d() {
    let dir = out_dir("xy");
    let th: Vec<f64> = (0..=1500).map(|i| i as f64 * 0.01).collect();
    let x: Vec<f64> = th.iter().map(|t| (-0.1 * t).exp() * t.cos()).collect();
    let y: Vec<f64> = th
        .iter()
        .map(|t| (-0.1 * t).exp() * t.sin() * 0.5)
        .collect();
    let z: Vec<f64> = th.iter().map(|t| 0.1 * t).collect();
    let x2: Vec<f64> = x.iter().map(|v| 0.7 * v).collect();
    Figure::new("Phase portrait")
        .phase("x1 [rad]", "x2 [rad/s]", |p| {
            p.series("from x1 = 1", &x, &y)
                .series("from x1 = 0.7", &x2, &y)
        })
        .save(dir.join("phase.png"))
        .unwrap();
    assert_png(&dir.join("phase.png"));
    Figure::new("Camera-plane trajectory")
        .trajectory2d("x [m]", "y [m]", |p| p.series("end effector", &x, &y))
        .save(dir.join("traj2d.png"))
        .unwrap();
    assert_png(&dir.join("traj2d.png"));
    Figure::new("Flight path")
        .trajectory3d("north [m]", "east [m]", "altitude [m]", |p| {
            p.series3("aircraft", &x, &y, &z)
        })
        .save(dir.join("traj3d.png"))
        .unwrap();
    assert_png(&dir.join("traj3d.png"));
    Figure::new("Flight path projections")
        .columns(3)
        .projections(
            ["north [m]", "east [m]", "altitude [m]"],
            &[("aircraft", &x, &y, &z)],
        )
        .save(dir.join("proj.svg"))
        .unwrap();
    assert_svg(&dir.join("proj.svg"));
}

#[test]
fn non_finite_and_degenerate_data_do_not_crash() {
    let dir = out_dir("bad");
    let t = [0.0, 1.0, 2.0, 3.0, f64::NAN, 5.0];
    let y = [1.0, f64::INFINITY, 2.0, f64::NAN, 3.0, 3.0];
    let fig = Figure::new("bad data")
        .panel("y [-]", |p| p.series("gappy", &t, &y))
        .panel("constant [-]", |p| p.series("c", &[0.0, 1.0], &[2.0, 2.0]))
        .panel("empty [-]", |p| p.series("none", &[], &[]))
        .panel("mismatched [-]", |p| {
            p.series("m", &[0.0, 1.0, 2.0], &[1.0])
        });
    fig.save(dir.join("bad.png")).unwrap();
    assert_png(&dir.join("bad.png"));
    assert!(matches!(
        fig.save(dir.join("bad.jpg")),
        Err(PlotError::Format(_))
    ));
    assert!(matches!(
        Figure::new("x").save(dir.join("e.svg")),
        Err(PlotError::Empty(_))
    ));
}
