//! End-to-end tests of the `iandi` binary: what a user types, what they get back.

use std::process::Command;

fn iandi(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_iandi"))
        .args(args)
        .output()
        .expect("run iandi");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn names() -> Vec<&'static str> {
    iandi_designs::examples().iter().map(|e| e.name()).collect()
}

#[test]
fn list_names_every_example_and_scenario() {
    let (code, out, _) = iandi(&["list"]);
    assert_eq!(code, 0);
    for ex in iandi_designs::examples() {
        assert!(out.contains(ex.name()), "{out}");
        for sc in ex.scenarios() {
            assert!(out.contains(sc.name), "missing scenario {}: {out}", sc.name);
        }
    }
}

#[test]
fn unknown_design_is_a_usage_error_listing_valid_ones() {
    let (code, _, err) = iandi(&["derive", "no-such-design"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("unknown design `no-such-design`"), "{err}");
    for n in names() {
        assert!(err.contains(n), "{err}");
    }
}

#[test]
fn unknown_scenario_lists_valid_ones() {
    let Some(ex) = iandi_designs::examples().into_iter().next() else {
        return;
    };
    let (code, _, err) = iandi(&["simulate", ex.name(), "--scenario", "nope"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("unknown scenario `nope`"), "{err}");
    for sc in ex.scenarios() {
        assert!(err.contains(sc.name), "{err}");
    }
}

/// Every example: an unknown scenario is exit code 2 with the full list, in
/// order, the default first (the message of `UnknownScenario`).
#[test]
fn unknown_scenario_of_every_example_lists_all_its_scenarios() {
    for ex in iandi_designs::examples() {
        let (code, _, err) = iandi(&["simulate", ex.name(), "--scenario", "no-such"]);
        assert_eq!(code, 2, "{err}");
        let valid: Vec<_> = ex.scenarios().iter().map(|s| s.name).collect();
        let expected = format!(
            "iandi: unknown scenario `no-such` for `{}`; valid scenarios: {}",
            ex.name(),
            valid.join(", ")
        );
        assert_eq!(err.trim_end(), expected);
    }
}

/// Whether an example has a sweep is known without running one.
#[test]
fn examples_without_a_sweep_are_usage_errors_naming_those_with_one() {
    let with: Vec<_> = iandi_cli::names_with_sweep();
    assert_eq!(with, ["wing-rock", "visual-servo", "flight"]);
    let (code, _, err) = iandi(&["sweep", "example1", "--runs", "4"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("example `example1` has no sweep; examples with sweeps: wing-rock, visual-servo, flight"),
        "{err}"
    );
}

#[test]
fn invalid_numbers_name_the_flag() {
    let (code, _, err) = iandi(&["simulate", "wing-rock", "--rtol", "-1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--rtol"), "{err}");
    let (code, _, err) = iandi(&["simulate", "wing-rock", "--t-end", "abc"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--t-end"), "{err}");
    let (code, _, err) = iandi(&["sweep", "wing-rock", "--runs", "0"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--runs"), "{err}");
}

#[test]
fn derive_prints_text_latex_and_json() {
    for ex in iandi_designs::examples() {
        let (code, text, err) = iandi(&["derive", ex.name()]);
        assert_eq!(code, 0, "{err}");
        for d in ex.derivations() {
            assert!(text.contains(d.design), "{text}");
            for law in d.laws {
                assert!(text.contains(law.text), "{} missing in {text}", law.name);
            }
        }
        let (code, latex, _) = iandi(&["derive", ex.name(), "--latex"]);
        assert_eq!(code, 0);
        for d in ex.derivations() {
            for law in d.laws {
                assert!(latex.contains(law.latex));
            }
        }
        let (code, json, _) = iandi(&["derive", ex.name(), "--json"]);
        assert_eq!(code, 0);
        let v: serde_json::Value = serde_json::from_str(&json).expect("valid JSON");
        assert_eq!(v["example"], ex.name());
        assert_eq!(
            v["designs"].as_array().map(|a| a.len()),
            Some(ex.derivations().len())
        );
    }
}

#[test]
fn simulate_writes_csv_and_plot() {
    let Some(ex) = iandi_designs::examples().into_iter().next() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("iandi-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let png = dir.join("run.png");
    let (code, out, err) = iandi(&[
        "simulate",
        ex.name(),
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}\n{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.starts_with('t'), "{header}");
    assert!(text.lines().count() > 10);
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failing_simulation_exits_3_and_says_when() {
    let (code, _, err) = iandi(&["simulate", "visual-servo", "--scenario", "singular"]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("simulation failed"), "{err}");
    assert!(err.contains("t = "), "the error must say when: {err}");
    assert!(err.contains("singular"), "{err}");
}

#[test]
fn sweep_prints_statistics_and_writes_csv() {
    let dir = std::env::temp_dir().join(format!("iandi-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sweep = |csv: &std::path::Path| {
        let csv = csv.to_str().unwrap();
        let args = [
            "sweep",
            "wing-rock",
            "--runs",
            "16",
            "--seed",
            "7",
            "--quiet",
            "--csv",
            csv,
        ];
        iandi(&args)
    };
    let csv = dir.join("sweep.csv");
    let (code, out, err) = sweep(&csv);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("16 runs in"), "{out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(
        text.lines().count(),
        17,
        "header + one row per run:\n{text}"
    );
    // Deterministic: the same seed gives the same per-run results.
    let again = dir.join("again.csv");
    assert_eq!(sweep(&again).0, 0);
    assert_eq!(text, std::fs::read_to_string(&again).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn reproduce_writes_summary_and_figures() {
    let dir = std::env::temp_dir().join(format!("iandi-repro-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let (code, out, err) = iandi(&["reproduce", "--out", d, "--only", "example1"]);
    assert_eq!(code, 0, "{out}\n{err}");
    let summary = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(summary.contains("| example1 |"), "{summary}");
    assert!(summary.contains("## Figures"), "{summary}");
    let figures: Vec<_> = std::fs::read_dir(dir.join("example1"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            e.path()
                .extension()
                .is_some_and(|x| x == "png" || x == "svg")
        })
        .collect();
    assert!(!figures.is_empty(), "no figure written");
    let (code, _, err) = iandi(&["reproduce", "--out", d, "--only", "nope"]);
    assert_eq!(code, 2, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--strict` turns claims that were not reproduced into exit code 5. Example 1's claims
/// all hold; the boost converter's "small overshoot" claim does not (89 % on the averaged
/// plant, reported in the summary), so only the second run fails.
#[test]
fn reproduce_strict_fails_on_claims_not_reproduced() {
    let dir = std::env::temp_dir().join(format!("iandi-strict-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let (code, out, err) = iandi(&["reproduce", "--out", d, "--only", "example1", "--strict"]);
    assert_eq!(code, 0, "{out}\n{err}");
    let (code, out, err) = iandi(&["reproduce", "--out", d, "--only", "boost", "--strict"]);
    assert_eq!(code, 5, "{out}\n{err}");
    assert!(err.contains("claims not reproduced"), "{err}");
    let summary = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(summary.contains("| boost |"), "{summary}");
    // without --strict the same run reports and succeeds
    let (code, _, err) = iandi(&["reproduce", "--out", d, "--only", "boost"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("not reproduced"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

// ---------------------------------------------------------------------------
// Hostile command lines (issue #16): no aborts, no panics, the right exit code.
// ---------------------------------------------------------------------------

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("iandi-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The names of the entries of `dir`, sorted.
fn entries(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// `iandi args` run by bash after `setup` (e.g. a `ulimit`), exit code and stderr.
#[cfg(unix)]
fn iandi_under(setup: &str, args: &[&str]) -> (i32, String, String) {
    let out = Command::new("bash")
        .arg("-c")
        .arg(format!("{setup}; exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_iandi"))
        .args(args)
        .output()
        .expect("run bash");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A span that no recording could hold is refused before anything is allocated
/// (under a 4 GB address-space limit), naming the limit: exit code 2. (Visual
/// servoing coarsens its output spacing instead and runs into its step budget.)
#[cfg(unix)]
#[test]
fn a_huge_t_end_is_refused_naming_the_limit() {
    for ex in iandi_designs::examples() {
        if ex.name() == "visual-servo" {
            continue;
        }
        for t_end in ["1e12", "1e7"] {
            let (code, _, err) = iandi_under(
                "ulimit -v 4000000",
                &["simulate", ex.name(), "--t-end", t_end],
            );
            assert_eq!(code, 2, "{} --t-end {t_end}: {err}", ex.name());
            assert!(
                err.contains("exceeds the limit of 50000000 values"),
                "{err}"
            );
            assert!(err.contains("--t-end"), "{err}");
        }
    }
}

#[test]
fn too_many_sweep_runs_are_refused_naming_the_limit() {
    let (code, _, err) = iandi(&["sweep", "wing-rock", "--runs", "1000000000"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("limit of 1000000 runs"), "{err}");
}

#[test]
fn tolerances_outside_their_range_are_usage_errors() {
    for rtol in ["1.2", "0.5", "1e-15", "inf", "nan"] {
        let (code, _, err) = iandi(&["simulate", "example1", "--rtol", rtol]);
        assert_eq!(code, 2, "--rtol {rtol}: {err}");
        assert!(err.contains("--rtol"), "{err}");
    }
    let (code, _, err) = iandi(&["simulate", "example1", "--rtol", "1.2"]);
    assert!(err.contains("outside [1e-14, 0.1]"), "{code} {err}");
    let (code, _, err) = iandi(&["simulate", "example1", "--rtol", "0.1", "--t-end", "1"]);
    assert_eq!(code, 0, "{err}");
}

/// A reader that goes away (`| head`) ends the output quietly: exit code 0, no panic.
#[test]
fn a_closed_stdout_pipe_is_not_a_panic() {
    for args in [&["derive", "flight", "--json"][..], &["list"][..]] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_iandi"))
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("run iandi");
        // Close the read end before the child writes anything.
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
        assert!(err.is_empty(), "{args:?}: {err}");
    }
}

/// Any other failure to write standard output is exit code 4 with a message.
#[cfg(target_os = "linux")]
#[test]
fn a_full_stdout_is_an_io_error() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_iandi"))
        .arg("list")
        .stdout(full)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(4), "{err}");
    assert!(err.contains("standard output"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// `--help` and `--version` that cannot be written are an error too, not a
/// silent exit 0; a closed pipe stays a quiet success.
#[cfg(target_os = "linux")]
#[test]
fn help_into_a_full_stdout_is_an_io_error() {
    for args in [
        &["--help"][..],
        &["--version"][..],
        &["sweep", "merge", "--help"][..],
    ] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_iandi"))
            .args(args)
            .stdout(full)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(4), "{args:?}: {err}");
        assert!(err.contains("standard output"), "{args:?}: {err}");
        let (code, text, err) = iandi(args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(text.contains("iandi"), "{args:?}: {text}");
    }
}

/// A figure whose path is taken by a directory is a file error (4), not a failed
/// simulation (3), and the message is `Display` text, not a `Debug` chain.
#[test]
fn reproduce_into_a_blocked_figure_path_is_a_file_error() {
    let dir = scratch("blocked");
    std::fs::create_dir_all(dir.join("example1/example1.png")).unwrap();
    let d = dir.to_str().unwrap();
    let (code, _, err) = iandi(&["reproduce", "--out", d, "--only", "example1"]);
    assert_eq!(code, 4, "{err}");
    assert!(err.contains("example1.png"), "{err}");
    assert!(!err.contains("Error(") && !err.contains("Os {"), "{err}");
    assert_eq!(entries(&dir.join("example1")), ["example1.png"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Under a file-size limit the writes fail cleanly: exit code 4, the previous CSV and
/// PNG intact byte for byte, no temporary file left beside them.
#[cfg(unix)]
#[test]
fn a_failed_write_keeps_the_previous_file() {
    let dir = scratch("ulimit");
    let csv = dir.join("run.csv");
    let png = dir.join("run.png");
    let (c, p) = (csv.to_str().unwrap(), png.to_str().unwrap());
    let (code, _, err) = iandi(&[
        "simulate", "example1", "--t-end", "1", "--csv", c, "--plot", p,
    ]);
    assert_eq!(code, 0, "{err}");
    let (old_csv, old_png) = (std::fs::read(&csv).unwrap(), std::fs::read(&png).unwrap());
    // ulimit -f counts 1024-byte blocks: 64 KiB, less than either new file.
    let (code, _, err) = iandi_under(
        "ulimit -f 64",
        &["simulate", "example1", "--t-end", "20", "--csv", c],
    );
    assert_eq!(code, 4, "{err}");
    assert!(
        err.contains("run.csv") && err.contains("File too large"),
        "{err}"
    );
    let (code, _, err) = iandi_under(
        "ulimit -f 64",
        &["simulate", "example1", "--t-end", "20", "--plot", p],
    );
    assert_eq!(code, 4, "{err}");
    assert!(err.contains("run.png"), "{err}");
    assert_eq!(std::fs::read(&csv).unwrap(), old_csv);
    assert_eq!(std::fs::read(&png).unwrap(), old_png);
    assert_eq!(entries(&dir), ["run.csv", "run.png"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sweep_csv_creates_missing_directories() {
    let dir = scratch("sweepdir");
    let csv = dir.join("a/b/sweep.csv");
    let (code, out, err) = iandi(&[
        "sweep",
        "wing-rock",
        "--runs",
        "2",
        "--quiet",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 3);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run that ends before `--t-end` says where and why.
#[test]
fn an_early_end_is_explained() {
    let (code, out, err) = iandi(&[
        "simulate",
        "flight",
        "--scenario",
        "climb",
        "--t-end",
        "500",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("the recording ends at t = 17.7 s, before t_end = 500 s: flight plan completed at t = 15.7 s"),
        "{out}"
    );
    // A run to its end time says nothing of the kind.
    let (code, out, _) = iandi(&["simulate", "example1"]);
    assert_eq!(code, 0);
    assert!(!out.contains("before t_end"), "{out}");
}

/// Names and paths echoed back have their control characters escaped.
#[test]
fn echoed_user_text_is_escaped() {
    let (code, _, err) = iandi(&["simulate", "example1", "--scenario", "\u{1b}[31mred"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("unknown scenario `\\u{1b}[31mred`"), "{err}");
    assert!(!err.contains('\u{1b}'), "{err:?}");
    let (code, _, err) = iandi(&["derive", "x\u{7}\ny"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("unknown design `x\\u{7}\\ny`"), "{err:?}");
    let (code, _, err) = iandi(&["simulate", "example1", "--t-end", "\u{1b}"]);
    assert_eq!(code, 2, "{err}");
    assert!(!err.contains('\u{1b}'), "{err:?}");
}
