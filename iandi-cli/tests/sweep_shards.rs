//! Sweeps beyond one machine: `--shard K/N`, `--parquet`, `iandi sweep merge`.
//! Four shard processes merged give the file of one unsharded run, byte for
//! byte; a missing or repeated shard is an error naming it; pandas (pyarrow)
//! reads the table.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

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
    let d = std::env::temp_dir().join(format!("iandi-cli-shards-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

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

/// Runs `base` unsharded and as 4 shard processes (in parallel), each with
/// `--parquet`; returns (unsharded file, the 4 parts).
fn sharded(d: &Path, base: &[&str]) -> (PathBuf, Vec<PathBuf>) {
    let whole = d.join("whole.parquet");
    let mut a = base.to_vec();
    a.extend(["--parquet", whole.to_str().unwrap()]);
    let (code, _, err) = iandi(&a);
    assert_eq!(code, 0, "{err}");
    let parts: Vec<PathBuf> = (0..4)
        .map(|k| d.join(format!("part-{k}.parquet")))
        .collect();
    let children: Vec<_> = parts
        .iter()
        .enumerate()
        .map(|(k, p)| {
            Command::new(env!("CARGO_BIN_EXE_iandi"))
                .args(base)
                .args([
                    "--shard",
                    &format!("{k}/4"),
                    "--parquet",
                    p.to_str().unwrap(),
                ])
                .output()
        })
        .collect();
    for c in children {
        let c = c.expect("run a shard");
        assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    }
    (whole, parts)
}

fn merge(parts: &[&Path], out: &Path) -> (i32, String, String) {
    let mut a = vec!["sweep", "merge"];
    a.extend(parts.iter().map(|p| p.to_str().unwrap()));
    a.extend(["-o", out.to_str().unwrap()]);
    iandi(&a)
}

#[test]
fn four_shards_merged_are_the_unsharded_sweep_of_a_builtin_example() {
    let d = scratch("builtin");
    let base = [
        "sweep",
        "wing-rock",
        "--runs",
        "10",
        "--seed",
        "9",
        "--set",
        "gamma=50..150",
        "--quiet",
    ];
    let (whole, parts) = sharded(&d, &base);
    let merged = d.join("merged.parquet");
    let refs: Vec<&Path> = parts.iter().map(PathBuf::as_path).collect();
    let (code, out, err) = merge(&refs, &merged);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("merged 4 parts: 10 runs"), "{out}");
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(&whole).unwrap()
    );
    // the order the parts are given in does not matter
    let reversed: Vec<&Path> = refs.iter().rev().copied().collect();
    let again = d.join("again.parquet");
    assert_eq!(merge(&reversed, &again).0, 0);
    assert_eq!(
        std::fs::read(&again).unwrap(),
        std::fs::read(&whole).unwrap()
    );
    // the CSV of a shard numbers its runs as the whole sweep does
    let csv = d.join("s1.csv");
    let mut a = base.to_vec();
    a.extend(["--shard", "1/4", "--csv", csv.to_str().unwrap()]);
    assert_eq!(iandi(&a).0, 0);
    let whole_csv = d.join("whole.csv");
    let mut a = base.to_vec();
    a.extend(["--csv", whole_csv.to_str().unwrap()]);
    assert_eq!(iandi(&a).0, 0);
    let part = std::fs::read_to_string(&csv).unwrap();
    let all = std::fs::read_to_string(&whole_csv).unwrap();
    // shard 1 of 4 of 10 runs: runs 2..5
    let rows: Vec<&str> = all.lines().skip(3).take(3).collect();
    assert_eq!(part.lines().skip(1).collect::<Vec<_>>(), rows);
}

#[test]
fn shards_of_a_design_file_sweep_merge_and_a_lost_shard_reruns_alone() {
    let d = scratch("file");
    let f = d.join("ex1.iandi");
    std::fs::write(&f, EXAMPLE1_BODY).unwrap();
    let base = [
        "sweep",
        f.to_str().unwrap(),
        "--runs",
        "21",
        "--seed",
        "4",
        "--theta",
        "theta=1..3",
        "--x0",
        "x=-1..1",
        "--t-end",
        "2",
        "--quiet",
    ];
    let (whole, parts) = sharded(&d, &base);
    let refs: Vec<&Path> = parts.iter().map(PathBuf::as_path).collect();
    let merged = d.join("merged.parquet");
    assert_eq!(merge(&refs, &merged).0, 0);
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(&whole).unwrap()
    );

    // a missing shard: the error names it, nothing is written
    let out = d.join("incomplete.parquet");
    let (code, _, err) = merge(&[refs[0], refs[1], refs[3]], &out);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("missing shard 2/4"), "{err}");
    assert!(!out.exists());
    // a shard given twice: named with both files
    let copy = d.join("copy-of-1.parquet");
    std::fs::copy(&parts[1], &copy).unwrap();
    let (code, _, err) = merge(&[refs[0], refs[1], &copy, refs[2], refs[3]], &out);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("shard 1/4 is given twice"), "{err}");
    assert!(err.contains("copy-of-1.parquet"), "{err}");
    // a part of another sweep (another seed)
    let other = d.join("other.parquet");
    let mut a = base.to_vec();
    a[5] = "5";
    a.extend(["--shard", "2/4", "--parquet", other.to_str().unwrap()]);
    assert_eq!(iandi(&a).0, 0);
    let (code, _, err) = merge(&[refs[0], refs[1], &other, refs[3]], &out);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not parts of one sweep"), "{err}");
    // a part integrated to another final time: same runs, other numbers
    let longer = d.join("longer.parquet");
    let mut a = base.to_vec();
    a[11] = "3";
    a.extend(["--shard", "2/4", "--parquet", longer.to_str().unwrap()]);
    assert_eq!(iandi(&a).0, 0);
    let (code, _, err) = merge(&[refs[0], refs[1], &longer, refs[3]], &out);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("settings t_end=2 "), "{err}");
    assert!(err.contains("t_end=3 "), "{err}");
    assert!(!out.exists());

    // the lost shard rerun alone completes the set
    std::fs::remove_file(&parts[2]).unwrap();
    let mut a = base.to_vec();
    a.extend(["--shard", "2/4", "--parquet", parts[2].to_str().unwrap()]);
    assert_eq!(iandi(&a).0, 0);
    let rerun = d.join("rerun.parquet");
    assert_eq!(merge(&refs, &rerun).0, 0);
    assert_eq!(
        std::fs::read(&rerun).unwrap(),
        std::fs::read(&whole).unwrap()
    );
}

#[test]
fn shard_and_merge_usage_errors() {
    for (shard, needle) in [
        ("4/4", "does not exist"),
        ("1/0", "at least 1"),
        ("a/4", "is not K/N"),
        ("3", "is not K/N"),
    ] {
        let (code, _, err) = iandi(&["sweep", "wing-rock", "--runs", "4", "--shard", shard]);
        assert_eq!(code, 2, "{shard}: {err}");
        assert!(err.contains(needle), "{shard}: {err}");
    }
    let d = scratch("usage");
    let (code, _, err) = iandi(&[
        "sweep",
        "merge",
        "-o",
        d.join("x.parquet").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    let junk = d.join("junk.parquet");
    std::fs::write(&junk, "not parquet").unwrap();
    let (code, _, err) = merge(&[&junk], &d.join("x.parquet"));
    assert_ne!(code, 0, "{err}");
    assert!(err.contains("junk.parquet"), "{err}");
}

/// The venv's python with pandas and pyarrow, or None (with the reason
/// printed) when pip cannot install them (no network).
fn pandas() -> Option<PathBuf> {
    static PY: OnceLock<Option<PathBuf>> = OnceLock::new();
    PY.get_or_init(|| {
        let venv = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
            .join("..")
            .join("pandas-venv");
        let py = venv.join("bin").join("python");
        let ready = |py: &Path| {
            Command::new(py)
                .args(["-c", "import pandas, pyarrow"])
                .output()
                .is_ok_and(|o| o.status.success())
        };
        if ready(&py) {
            return Some(py);
        }
        let made = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .output();
        if !made.is_ok_and(|o| o.status.success()) {
            eprintln!("SKIPPED pandas test: python3 -m venv failed (python3 with venv is needed)");
            return None;
        }
        let pip = Command::new(venv.join("bin").join("pip"))
            .args(["install", "-q", "pandas", "pyarrow"])
            .output();
        match pip {
            Ok(o) if o.status.success() && ready(&py) => Some(py),
            Ok(o) => {
                eprintln!(
                    "SKIPPED pandas test: pip could not install pandas, pyarrow (no network?):\n{}",
                    String::from_utf8_lossy(&o.stderr)
                );
                None
            }
            Err(e) => {
                eprintln!("SKIPPED pandas test: pip did not run: {e}");
                None
            }
        }
    })
    .clone()
}

const READ: &str = r#"
import sys, json
import pandas as pd, pyarrow.parquet as pq
df = pd.read_parquet(sys.argv[1])
meta = pq.read_metadata(sys.argv[1]).metadata
print(json.dumps({
    "columns": list(df.columns),
    "dtypes": [str(t) for t in df.dtypes],
    "run": df["run"].tolist(),
    "status": df["status"].tolist(),
    "first": {c: (None if pd.isna(df[c][0]) else float(df[c][0])) for c in df.columns[1:-1]},
    "failed_nulls": [bool(df[df.status != "ok"][c].isna().all()) for c in df.columns[1:-1]],
    "ok_values": [bool(df[df.status == "ok"][c].notna().all()) for c in df.columns[1:-1]],
    "shard": meta[b"iandi.shard"].decode(),
    "seed": meta[b"iandi.seed"].decode(),
}))
"#;

#[test]
fn pandas_reads_the_table_with_failed_runs_as_nulls() {
    let Some(py) = pandas() else { return };
    let d = scratch("pandas");
    let f = d.join("ex1.iandi");
    std::fs::write(&f, EXAMPLE1_BODY).unwrap();
    let pq = d.join("t.parquet");
    let csv = d.join("t.csv");
    // k < 0 with a large x(0) diverges in some runs (fixed-step rk4 leaves the
    // finite numbers at once): failed runs are rows too
    let (code, _, err) = iandi(&[
        "sweep",
        f.to_str().unwrap(),
        "--runs",
        "12",
        "--seed",
        "2",
        "--theta",
        "theta=1",
        "--x0",
        "x=0.5..10",
        "--set",
        "k=-5..1",
        "--t-end",
        "2",
        "--method",
        "rk4",
        "--quiet",
        "--parquet",
        pq.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let script = d.join("read.py");
    std::fs::write(&script, READ).unwrap();
    let o = Command::new(&py)
        .arg(&script)
        .arg(&pq)
        .output()
        .expect("python runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    let cols: Vec<&str> = v["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    assert_eq!(cols.first(), Some(&"run"));
    assert_eq!(cols.last(), Some(&"status"));
    assert!(
        cols.contains(&"k") && cols.contains(&"x") && cols.contains(&"u_peak"),
        "{cols:?}"
    );
    assert_eq!(v["dtypes"][0], "int64");
    assert_eq!(v["dtypes"][1], "float64");
    let runs: Vec<u64> = v["run"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_u64().unwrap())
        .collect();
    assert_eq!(runs, (0..12).collect::<Vec<_>>());
    assert_eq!(v["shard"], "0/1");
    assert_eq!(v["seed"], "2");
    // the table says what the CSV says: same status per run, same first row
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let first: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    for (name, cell) in header.iter().zip(&first).skip(2) {
        if *name == "error" {
            continue;
        }
        let from_pq = &v["first"][*name];
        if cell.is_empty() {
            assert!(from_pq.is_null(), "{name}");
        } else {
            let x: f64 = cell.parse().unwrap();
            assert_eq!(from_pq.as_f64().unwrap().to_bits(), x.to_bits(), "{name}");
        }
    }
    let status = v["status"].as_array().unwrap();
    for (line, s) in text.lines().skip(1).zip(status) {
        let ok = line.split(',').nth(1) == Some("1");
        assert_eq!(ok, s == "ok", "{line} vs {s}");
        if !ok {
            assert!(s.as_str().unwrap().contains("finite"), "{s}");
        }
    }
    let failed = status.iter().filter(|s| *s != "ok").count();
    assert!(
        failed > 0 && failed < 12,
        "{failed} of 12 runs failed: the test needs both"
    );
    // a failed run's values are nulls, an ok run's are all there
    assert!(v["failed_nulls"]
        .as_array()
        .unwrap()
        .iter()
        .all(|b| b == true));
    assert!(v["ok_values"].as_array().unwrap().iter().all(|b| b == true));
}
