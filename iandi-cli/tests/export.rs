//! `iandi export` end to end: what it writes, what it says, its exit codes.

use std::path::PathBuf;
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

fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("cli-export")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn c_export_of_a_builtin_design_writes_header_and_source() {
    let dir = scratch("c");
    let out = dir.join("boost-c");
    let (code, stdout, err) = iandi(&["export", "boost", "--c", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("wrote boost.h and boost.c"), "{stdout}");
    let h = std::fs::read_to_string(out.join("boost.h")).unwrap();
    assert!(
        h.contains("void boost_control(const boost_params *p"),
        "{h}"
    );
    assert!(h.contains("RK4"), "the step's method is named");
    assert!(std::fs::read_to_string(out.join("boost.c"))
        .unwrap()
        .contains("#include <math.h>"));
}

#[test]
fn float_export_reports_the_deviation() {
    let dir = scratch("f32");
    let (code, stdout, err) = iandi(&[
        "export",
        "wing-rock",
        "--c",
        dir.join("w").to_str().unwrap(),
        "--precision",
        "f32",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("largest deviation of this float controller"),
        "{stdout}"
    );
    assert!(stdout.contains("control u:"), "{stdout}");
}

#[test]
fn a_user_file_is_exported_and_a_file_with_several_blocks_needs_a_struct() {
    let dir = scratch("file");
    let file = dir.join("d.rs");
    std::fs::write(
        &file,
        "iandi::design! {\n pub struct Scalar;\n state x;\n input u;\n unknown theta;\n gain k = 2.0, gamma = 1.0;\n plant { der(x) = theta * sin(x) + u; }\n beta theta = -gamma * cos(x);\n control u = -k * x - est(theta) * sin(x);\n}\n",
    )
    .unwrap();
    let (code, stdout, err) = iandi(&[
        "export",
        file.to_str().unwrap(),
        "--rust-no-std",
        dir.join("rs").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("wrote scalar.rs"), "{stdout}");
    let airspeed = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../designs/src/flight/design/airspeed.rs"
    );
    let (code, _, err) = iandi(&["export", airspeed, "--c", dir.join("a").to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("AirspeedCubic") && err.contains("AirspeedLinear"),
        "{err}"
    );
    let picked = format!("{airspeed}:AirspeedLinear");
    let (code, _, err) = iandi(&["export", &picked, "--c", dir.join("a").to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(dir.join("a/airspeed_linear.h").is_file());
}

#[test]
fn an_unwritable_target_is_exit_4_with_nothing_half_written() {
    let dir = scratch("unwritable");
    let blocker = dir.join("a-file");
    std::fs::write(&blocker, "not a folder").unwrap();
    let target = blocker.join("c");
    let (code, _, err) = iandi(&["export", "boost", "--c", target.to_str().unwrap()]);
    assert_eq!(code, 4, "{err}");
    assert!(err.contains("cannot write"), "{err}");
    // Nothing beside the blocker: no temporary folder, no partial export.
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("a-file")], "{left:?}");
    assert_eq!(std::fs::read_to_string(&blocker).unwrap(), "not a folder");
    let (code, _, err) = iandi(&[
        "export",
        "boost",
        "--fmu",
        blocker.join("b.fmu").to_str().unwrap(),
    ]);
    assert_eq!(code, 4, "{err}");
}

#[test]
fn an_fmu_of_a_design_with_references_names_the_inputs_that_carry_them() {
    if Command::new("gcc").arg("--version").output().is_err() {
        eprintln!("SKIPPED: gcc is not installed (it builds the FMU's binary)");
        return;
    }
    let dir = scratch("fmu");
    let fmu = dir.join("vs.fmu");
    let (code, stdout, err) = iandi(&[
        "export",
        "visual-servo",
        "--fmu",
        fmu.to_str().unwrap(),
        "--model",
        "closed-loop",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("visual_servo_closed_loop"), "{stdout}");
    assert!(err.contains("references (xs_0, xs_1, xs_dot_0"), "{err}");
    assert!(err.contains("`xs_ddot_1`"), "{err}");
    assert!(std::fs::metadata(&fmu).unwrap().len() > 1000);
}

#[test]
fn an_unknown_design_is_a_usage_error() {
    let (code, _, err) = iandi(&["export", "no-such", "--c", "x"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("wing-rock"), "{err}");
    let (code, _, err) = iandi(&["export", "boost"]);
    assert_eq!(code, 2, "a target is required: {err}");
}

/// What `export` says on standard output follows the other commands' rule: a
/// closed pipe is a quiet success, a full device is exit 4 with a message,
/// never a panic (exit 101).
#[cfg(target_os = "linux")]
#[test]
fn export_reports_on_stdout_without_panicking() {
    let dir = scratch("stdout");
    let fmu = dir.join("ex1.fmu");
    for flag in ["--c", "--rust-no-std", "--fmu"] {
        let target = if flag == "--fmu" {
            fmu.clone()
        } else {
            dir.join(flag.trim_start_matches('-'))
        };
        let target = target.to_str().unwrap();
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_iandi"))
            .args(["export", "example1", flag, target])
            .stdout(full)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(4), "{flag}: {err}");
        assert!(err.contains("standard output"), "{flag}: {err}");
        assert!(!err.contains("panicked"), "{flag}: {err}");

        let mut child = Command::new(env!("CARGO_BIN_EXE_iandi"))
            .args(["export", "example1", flag, target])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{flag}: {err}");
        assert!(!err.contains("panicked"), "{flag}: {err}");
    }
}

/// A C export into a folder where one of its files is a directory fails
/// before anything is written: the other file keeps its old content and no
/// temporary folder is left. An FMU written through a symbolic link replaces
/// the file the link leads to and leaves the link a link.
#[cfg(unix)]
#[test]
fn an_export_fails_whole_and_writes_through_links() {
    let dir = scratch("whole");
    let out = dir.join("c");
    std::fs::create_dir_all(out.join("boost.c")).unwrap();
    std::fs::write(out.join("boost.h"), "old header").unwrap();
    let (code, _, err) = iandi(&["export", "boost", "--c", out.to_str().unwrap()]);
    assert_eq!(code, 4, "{err}");
    assert!(err.contains("a directory"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("boost.h")).unwrap(),
        "old header"
    );
    let mut left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    left.sort();
    assert_eq!(left, ["boost.c", "boost.h"], "{left:?}");

    let real = dir.join("real.fmu");
    std::fs::write(&real, "old").unwrap();
    let link = dir.join("link.fmu");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let (code, _, err) = iandi(&["export", "example1", "--fmu", link.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(&std::fs::read(&real).unwrap()[..2], b"PK");
}
