//! End-to-end tests of the commands on a user's design file (`iandi derive |
//! simulate | sweep FILE`): the reports, the runs, the errors and exit codes,
//! and that nothing is written on failure.

use std::path::{Path, PathBuf};
use std::process::Command;

fn iandi(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_iandi"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run iandi");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A scratch directory of this test (removed first).
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("iandi-cli-file-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p.display().to_string()
}

const WING_ROCK: &str = "designs/src/wing_rock/design.rs";
const WR_THETA: &str =
    "theta_0=0,theta_1=-18.59521,theta_2=0.47947,theta_3=-1.97488,theta_4=0.00954708";

const EXAMPLE1_BODY: &str = "
    pub struct Example1;
    state x;
    input u;
    unknown theta;
    gain k = 1.0, gamma = 1.0;
    plant { der(x) = theta * x^2 + u; }
    beta theta = gamma * x^3 / 3;
    control u = -k * x - est(theta) * x^2;
";

#[test]
fn derive_of_a_paper_design_file_is_the_built_in_report() {
    for (file, example) in [
        (WING_ROCK, "wing-rock"),
        ("designs/src/boost/design.rs", "boost"),
        ("designs/src/visual_servo/design.rs", "visual-servo"),
    ] {
        for flag in [None, Some("--latex")] {
            let mut a = vec!["derive", file];
            let mut b = vec!["derive", example];
            a.extend(flag);
            b.extend(flag);
            let (ca, from_file, ea) = iandi(&a);
            let (cb, built_in, _) = iandi(&b);
            assert_eq!((ca, cb), (0, 0), "{ea}");
            // LaTeX: the same document but for its title (the example's title, the file's path).
            let untitled = |doc: &str| -> String {
                doc.lines()
                    .filter(|l| !l.starts_with("\\title{"))
                    .collect::<Vec<_>>()
                    .join("\n")
            };
            assert_eq!(untitled(&from_file), untitled(&built_in), "{file} {flag:?}");
        }
        let (_, jf, _) = iandi(&["derive", file, "--json"]);
        let (_, jb, _) = iandi(&["derive", example, "--json"]);
        let jf: serde_json::Value = serde_json::from_str(&jf).expect("json");
        let jb: serde_json::Value = serde_json::from_str(&jb).expect("json");
        assert_eq!(jf["designs"], jb["designs"], "{file}");
        assert_eq!(jf["file"], file);
    }
}

#[test]
fn every_paper_design_file_derives() {
    for (file, designs) in [
        ("designs/src/example1/design.rs", &["Example1"][..]),
        ("designs/src/flight/design/attitude.rs", &["Attitude"]),
        (
            "designs/src/flight/design/airspeed.rs",
            &["AirspeedCubic", "AirspeedLinear"],
        ),
        (
            "designs/src/flight/design/guidance.rs",
            &["LineGuidance", "ArcGuidance"],
        ),
    ] {
        let (code, out, err) = iandi(&["derive", file]);
        assert_eq!(code, 0, "{file}: {err}");
        for d in designs {
            assert!(out.contains(&format!("design {d}\n")), "{file}: {out}");
        }
        let (code, out, err) = iandi(&["derive", file, "--design", designs[0]]);
        assert_eq!(code, 0, "{err}");
        assert_eq!(
            out.matches("\ndesign ").count() + out.starts_with("design ") as usize,
            1
        );
    }
}

#[test]
fn a_block_body_file_derives_and_simulates() {
    let d = scratch("body");
    let f = write(&d, "ex1.iandi", EXAMPLE1_BODY);
    let (code, out, err) = iandi(&["derive", &f]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("w_closed[0] = gamma*k*x^3"), "{out}");
    assert!(out.contains("zdot[0] = -gamma*x^4*z"), "{out}");
    let csv = d.join("run.csv");
    let (code, out, err) = iandi(&[
        "simulate",
        &f,
        "--theta",
        "theta=1",
        "--x0",
        "x=1",
        "--t-end",
        "5",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("wrote"), "{out}");
    let text = std::fs::read_to_string(&csv).expect("csv");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x,theta_hat,theta_est,z,u"));
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(last[0], 5.0);
    assert!(last[1].abs() < 0.05, "x(5) = {}", last[1]);
    // θ̂ + β − θ = z
    assert!((last[3] - 1.0 - last[4]).abs() < 1e-9, "{last:?}");
    // no temporary file left beside the CSV
    let left: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
    assert_eq!(left.len(), 2, "{left:?}");
}

#[test]
fn simulate_a_paper_design_file_names_its_channels() {
    let d = scratch("wing");
    let csv = d.join("wr.csv");
    let (code, out, err) = iandi(&[
        "simulate",
        WING_ROCK,
        "--theta",
        WR_THETA,
        "--x0",
        "x1=0.4,x2=0,x3=0",
        "--method",
        "tsit5",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("1001 samples"), "{out}");
    let text = std::fs::read_to_string(&csv).expect("csv");
    let header = text.lines().next().unwrap();
    let mut want = vec!["t", "x1", "x2", "x3"];
    let hats: Vec<String> = (0..5).map(|i| format!("theta_hat_{i}")).collect();
    let ests: Vec<String> = (0..5).map(|i| format!("theta_est_{i}")).collect();
    let zs: Vec<String> = (0..5).map(|i| format!("z_{i}")).collect();
    want.extend(hats.iter().map(String::as_str));
    want.extend(ests.iter().map(String::as_str));
    want.extend(zs.iter().map(String::as_str));
    want.push("u");
    assert_eq!(header, want.join(","));
    // the run settles: the roll angle is back at 0 after 10 s
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(last[1].abs() < 1e-3, "x1(10) = {}", last[1]);
}

#[test]
fn a_reference_is_an_expression_of_t_with_its_derivatives_derived() {
    let d = scratch("reference");
    let f = write(
        &d,
        "track.iandi",
        "pub struct Track;
         state x; input u; unknown theta; reference ys order 1;
         gain k = 5.0, gamma = 1.0;
         plant { der(x) = theta * x^2 + u; }
         beta theta = gamma * x^3 / 3;
         control u = der(ys) - k * (x - ys) - est(theta) * x^2;",
    );
    let csv = d.join("track.csv");
    let (code, _, err) = iandi(&[
        "simulate",
        &f,
        "--theta",
        "theta=0.5",
        "--x0",
        "x=0",
        "--reference",
        "ys=sin(t)",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&csv).expect("csv");
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((last[1] - 10f64.sin()).abs() < 0.05, "x(10) = {}", last[1]);
    let (code, _, err) = iandi(&[
        "simulate",
        &f,
        "--theta",
        "theta=0.5",
        "--x0",
        "x=0",
        "--reference",
        "yz=t",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("`yz` is not a reference") && err.contains("ys"),
        "{err}"
    );
}

#[test]
fn sweep_draws_ranges_per_run() {
    let d = scratch("sweep");
    let csv = d.join("sweep.csv");
    let (code, out, err) = iandi(&[
        "sweep",
        WING_ROCK,
        "--runs",
        "40",
        "--seed",
        "3",
        "--theta",
        WR_THETA,
        "--x0",
        "x1=0.2..0.4,x2=0,x3=0",
        "--set",
        "gamma=50..150",
        "--quiet",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("40 runs (40 ok, 0 failed)"), "{out}");
    let text = std::fs::read_to_string(&csv).expect("csv");
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("run,ok,gamma,x1,x1_final"), "{header}");
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 40);
    for r in &rows {
        let gamma: f64 = r[2].parse().unwrap();
        let x1: f64 = r[3].parse().unwrap();
        assert!(
            (50.0..=150.0).contains(&gamma) && (0.2..=0.4).contains(&x1),
            "{r:?}"
        );
    }
    // the same seed draws the same runs
    let (_, again, _) = iandi(&[
        "sweep",
        WING_ROCK,
        "--runs",
        "40",
        "--seed",
        "3",
        "--theta",
        WR_THETA,
        "--x0",
        "x1=0.2..0.4,x2=0,x3=0",
        "--set",
        "gamma=50..150",
        "--quiet",
    ]);
    let table = |s: &str| {
        s.lines()
            .filter(|l| l.starts_with("gamma"))
            .map(String::from)
            .collect::<Vec<_>>()
    };
    assert_eq!(table(&out), table(&again));
}

#[test]
fn design_errors_are_rendered_like_rustc_with_exit_2() {
    let d = scratch("errors");
    let f = write(
        &d,
        "bad.rs",
        "use iandi::design;\n\ndesign! {\n    pub struct Bad;\n    state x;\n    input u;\n    plant { der(x) = y + u; }\n}\n",
    );
    let (code, _, err) = iandi(&["derive", &f]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("error"), "{err}");
    assert!(err.contains(&format!("{f}:7:22")), "{err}");
    assert!(err.contains("plant { der(x) = y + u; }"), "{err}");
    assert!(err.contains('^'), "{err}");
    // a file that is not Rust
    let f = write(&d, "broken.rs", "design! { pub struct B; state x; ");
    let (code, _, err) = iandi(&["derive", &f]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("broken.rs:1:"), "{err}");
}

#[test]
fn bad_files_and_flags_are_clear_errors() {
    let d = scratch("bad-input");
    let (code, _, err) = iandi(&["derive", "no/such/file.rs"]);
    assert_eq!(code, 4, "{err}");
    let none = write(&d, "none.rs", "fn main() {}\n");
    let (code, _, err) = iandi(&["derive", &none]);
    assert_eq!(code, 2);
    assert!(err.contains("no design! block"), "{err}");
    let two = "designs/src/flight/design/airspeed.rs";
    let (code, _, err) = iandi(&["simulate", two, "--x0", "nu_0=1"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--design") && err.contains("AirspeedCubic, AirspeedLinear"),
        "{err}"
    );
    let (code, _, err) = iandi(&["derive", two, "--design", "AirspeedCubc"]);
    assert_eq!(code, 2);
    assert!(err.contains("did you mean `AirspeedCubic`"), "{err}");

    let csv = d.join("out.csv");
    let c = csv.to_str().unwrap();
    let f = write(&d, "ex1.iandi", EXAMPLE1_BODY);
    for (args, needle) in [
        (vec!["--theta", "theta", "--x0", "x=1"], "is not NAME=VALUE"),
        (
            vec!["--theta", "theta=abc", "--x0", "x=1"],
            "`abc` is not a number",
        ),
        (vec!["--theta", "theta=inf", "--x0", "x=1"], "finite"),
        (vec!["--theta", "theta=NaN", "--x0", "x=1"], "finite"),
        (vec!["--x0", "x=1"], "missing theta: theta"),
        (vec!["--theta", "theta=1"], "missing x0: x"),
        (
            vec!["--theta", "thetta=1", "--x0", "x=1"],
            "did you mean `theta`",
        ),
        (
            vec!["--theta", "theta=1", "--x0", "x=1", "--set", "gama=2"],
            "did you mean `gamma`",
        ),
        (
            vec!["--theta", "theta=1..2", "--x0", "x=1"],
            "ranges are for `iandi sweep`",
        ),
        (
            vec!["--theta", "theta=1", "--x0", "x=1", "--method", "euler"],
            "dopri5, tsit5, rk4",
        ),
    ] {
        let mut a = vec!["simulate", f.as_str(), "--csv", c];
        a.extend(args.iter().copied());
        let (code, _, err) = iandi(&a);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!csv.exists(), "{args:?} wrote the CSV");
    }
    // a diverging run (θ = 1, x(0) = 10 without the estimator catching up) fails with exit 3
    // and writes nothing either
    let (code, _, err) = iandi(&[
        "simulate", &f, "--theta", "theta=1", "--x0", "x=10", "--set", "k=-5", "--csv", c,
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(!csv.exists());
    let only_the_inputs: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
    assert_eq!(only_the_inputs.len(), 2, "{only_the_inputs:?}");
    // flags of a design file only given for a built-in example
    let (code, _, err) = iandi(&["simulate", "wing-rock", "--method", "rk4"]);
    assert_eq!(code, 2);
    assert!(err.contains("--method applies to a design file"), "{err}");
}

#[test]
fn the_watch_diff_says_which_laws_changed() {
    use iandi_cli::derived::{diff, Record};
    let rec = |body: &str| {
        let (design, derived) = iandi_design::derive_text(body)
            .map_err(|e| e[0].to_string())
            .unwrap();
        Record::new(
            design.name.as_ref().map(|(n, _)| n.as_str()).unwrap_or("D"),
            &derived,
            false,
        )
    };
    let old = rec(EXAMPLE1_BODY);
    assert!(diff(&old, &old).is_empty());
    let new =
        rec(&EXAMPLE1_BODY.replace("beta theta = gamma * x^3 / 3;", "beta theta = gamma * x^3;"));
    let d = diff(&old, &new);
    assert!(
        d.iter()
            .any(|l| l.starts_with("~ beta[0]: gamma*x^3/3 -> gamma*x^3")),
        "{d:?}"
    );
    assert!(
        d.iter().all(|l| !l.starts_with('+') && !l.starts_with('-')),
        "{d:?}"
    );
    let with_output = rec(&format!("{EXAMPLE1_BODY} output e = x;"));
    let d = diff(&old, &with_output);
    assert!(d.iter().any(|l| l.starts_with("+ ")), "{d:?}");
    assert!(diff(&with_output, &old).iter().any(|l| l.starts_with("- ")));
}

/// A FIFO as the design file: read to its end when someone writes it, and an
/// i/o error (exit 4) rather than a hang when no one does.
#[cfg(unix)]
#[test]
fn a_fifo_design_file_is_read_or_refused_never_a_hang() {
    let dir = scratch("fifo");
    let fifo = dir.join("ex1.iandi");
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success());
    let path = fifo.to_str().unwrap().to_string();

    // A writer blocked in open() before iandi starts: the body arrives whole.
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::write(&fifo, EXAMPLE1_BODY).expect("write FIFO"))
    };
    std::thread::sleep(std::time::Duration::from_millis(200));
    let (code, out, err) = iandi(&["derive", &path]);
    writer.join().unwrap();
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("theta"), "{out}");

    // No writer: refused after the wait, well inside a generous bound.
    let started = std::time::Instant::now();
    let (code, _, err) = iandi(&["derive", &path]);
    let took = started.elapsed();
    assert_eq!(code, 4, "{err}");
    assert!(err.contains("FIFO"), "{err}");
    assert!(took < std::time::Duration::from_secs(30), "{took:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A note that goes with an error (where the unknown enters the plant) is
/// shown as a label of that error, never as `error: note: …`, and is not
/// counted among the errors.
#[test]
fn notes_are_labels_of_their_error_not_errors() {
    let d = scratch("notes");
    let f = write(
        &d,
        "nopot.iandi",
        "pub struct NoPotential;
         state x1, x2;
         input u;
         unknown theta;
         gain k = 2.0, gamma = 1.0;
         plant { der(x1) = x2 + theta * x2; der(x2) = u + theta * x1^2; }
         beta theta = potential(theta, gamma);
         control u = -k * x2 - x1 - est(theta) * x1^2;",
    );
    let (code, _, err) = iandi(&["derive", &f]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no β has ∂β/∂y = ΓFᵀ"), "{err}");
    assert!(
        err.contains("note: `theta` enters the equation of `x1` here"),
        "{err}"
    );
    assert!(!err.contains("error: note"), "{err}");
    let heads = err
        .lines()
        .filter(|l| l.starts_with("error") || l.starts_with("iandi: error"))
        .count();
    assert!(
        err.contains(&format!("{heads} error")),
        "{heads} heads:\n{err}"
    );
    assert_eq!(heads, 1, "{err}");
}

/// Every missing value is named in one message: the unknowns and the
/// initial states together (before, only the first flag's were).
#[test]
fn all_missing_values_are_listed_at_once() {
    let (code, _, err) = iandi(&["simulate", WING_ROCK, "--x0", "x1=0.4"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("missing theta: "), "{err}");
    assert!(err.contains("missing x0: x2, x3"), "{err}");
}
