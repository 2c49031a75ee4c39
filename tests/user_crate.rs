//! A user's crate outside the workspace (`tests/user-crate/`, a path
//! dependency on the facade and nothing else) builds and runs: `design!` finds
//! the runtime from the user's manifest, and its closed loop sweeps on lanes. Debug build, offline, in its own
//! target directory under this workspace's `target/`.

use std::process::Command;

#[test]
fn a_crate_depending_only_on_the_facade_builds_and_runs() {
    let root = env!("CARGO_MANIFEST_DIR");
    let manifest = format!("{root}/tests/user-crate/Cargo.toml");
    let target = format!("{}/user-crate", env!("CARGO_TARGET_TMPDIR"));
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["run", "--quiet", "--offline", "--manifest-path", &manifest])
        .env("CARGO_TARGET_DIR", &target)
        .env(
            "CARGO_BUILD_JOBS",
            std::env::var("CARGO_BUILD_JOBS").unwrap_or("2".into()),
        )
        .output()
        .expect("cargo runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    let mut lines = stdout.lines();
    let w = lines.next().unwrap_or_default();
    assert!(
        w.contains("gamma") && w.contains("exp(theta_est)"),
        "{stdout}"
    );
    let x_final: f64 = lines
        .next()
        .and_then(|l| l.strip_prefix("x(10) = "))
        .and_then(|v| v.parse().ok())
        .expect("x(10) line");
    assert!(x_final.abs() < 1e-3, "{stdout}");
    assert_eq!(
        lines.next(),
        Some("channels: t,x,theta_hat,theta_est,z,u"),
        "{stdout}"
    );
    // the design's closed loop is a LaneSystem through the facade's paths
    assert_eq!(
        lines.next(),
        Some("lanes: 50 runs, same as one at a time: true"),
        "{stdout}"
    );
}
