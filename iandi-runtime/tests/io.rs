//! `write_atomic`: a write that fails keeps the previous file and leaves no
//! temporary file behind; one that succeeds replaces the file whole.

use std::path::{Path, PathBuf};

use iandi_runtime::{write_atomic, Figure, Recording};

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("iandi-io-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The names of the files in `dir`, sorted.
fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_failed_write_keeps_the_old_file_and_removes_the_temporary() {
    let dir = scratch("fail");
    let path = dir.join("data.csv");
    write_atomic(&path, |w| w.write_all(b"old\n")).unwrap();
    // The producer fails half-way: the partial content never reaches `path`.
    let e = write_atomic(&path, |w| {
        w.write_all(&[b'x'; 100_000])?;
        Err(std::io::Error::other("producer failed"))
    })
    .unwrap_err();
    assert_eq!(e.to_string(), "producer failed");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "old\n");
    assert_eq!(files(&dir), ["data.csv"]);
    // The target is a directory: the rename fails, nothing is left beside it.
    let sub = dir.join("figure.png");
    std::fs::create_dir(&sub).unwrap();
    assert!(write_atomic(&sub, |w| w.write_all(b"png")).is_err());
    assert_eq!(files(&dir), ["data.csv", "figure.png"]);
    // A path without a file name is refused before anything is created.
    assert!(write_atomic(dir.join(".."), |w| w.write_all(b"x")).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_successful_write_replaces_the_file_and_creates_directories() {
    let dir = scratch("ok");
    let path = dir.join("a/b/table.md");
    write_atomic(&path, |w| w.write_all(b"first")).unwrap();
    write_atomic(&path, |w| w.write_all(b"second, longer")).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "second, longer");
    assert_eq!(files(&dir.join("a/b")), ["table.md"]);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // An ordinary new file's permissions (the umask applies), not a temporary's 0o600.
        let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        assert_ne!(mode & 0o044, 0, "mode {mode:o}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Recordings and figures go through `write_atomic`: a figure that cannot be
/// written (its path is a directory) keeps nothing half-written, and the PNG
/// written is a PNG.
#[test]
fn recordings_and_figures_write_atomically() {
    let dir = scratch("rec");
    let mut rec = Recording::new(&["t", "x"]);
    for i in 0..100 {
        let t = i as f64 * 0.01;
        rec.push(&[t, t.sin()]).unwrap();
    }
    let csv = dir.join("rec.csv");
    rec.write_csv(&csv).unwrap();
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), rec.to_csv_string());
    let t = rec.channel("t").unwrap();
    let x = rec.channel("x").unwrap();
    let fig = Figure::new("sine").panel("x", |p| p.series("x", t, x));
    let png = dir.join("sine.png");
    fig.save(&png).unwrap();
    assert_eq!(&std::fs::read(&png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
    let svg = dir.join("sine.svg");
    fig.save(&svg).unwrap();
    assert_eq!(
        std::fs::read_to_string(&svg).unwrap(),
        fig.to_svg_string().unwrap()
    );
    std::fs::create_dir(dir.join("busy.png")).unwrap();
    let e = fig.save(dir.join("busy.png")).unwrap_err();
    assert!(matches!(e, iandi_runtime::PlotError::Io { .. }), "{e:?}");
    assert_eq!(files(&dir), ["busy.png", "rec.csv", "sine.png", "sine.svg"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A symbolic link is followed: the file it names is replaced, in its own
/// directory, and the link stays a link (a dangling one gets its file).
#[cfg(unix)]
#[test]
fn a_symlink_is_written_through_and_kept() {
    let dir = scratch("link");
    std::fs::create_dir(dir.join("data")).unwrap();
    let file = dir.join("data/run.csv");
    std::fs::write(&file, "old\n").unwrap();
    let link = dir.join("latest.csv");
    std::os::unix::fs::symlink("data/run.csv", &link).unwrap();
    write_atomic(&link, |w| w.write_all(b"new\n")).unwrap();
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "new\n");
    assert_eq!(files(&dir), ["data", "latest.csv"]);
    assert_eq!(files(&dir.join("data")), ["run.csv"]);
    // A link to a link to a file not yet there.
    let dangling = dir.join("next.csv");
    std::os::unix::fs::symlink("latest2.csv", &dangling).unwrap();
    std::os::unix::fs::symlink(dir.join("data/next.csv"), dir.join("latest2.csv")).unwrap();
    write_atomic(&dangling, |w| w.write_all(b"fresh")).unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.join("data/next.csv")).unwrap(),
        "fresh"
    );
    assert!(std::fs::symlink_metadata(&dangling)
        .unwrap()
        .file_type()
        .is_symlink());
    // A loop of links is an error, and creates nothing.
    std::os::unix::fs::symlink("loop_b", dir.join("loop_a")).unwrap();
    std::os::unix::fs::symlink("loop_a", dir.join("loop_b")).unwrap();
    let e = write_atomic(dir.join("loop_a"), |w| w.write_all(b"x")).unwrap_err();
    assert!(e.to_string().contains("levels of symbolic links"), "{e}");
    assert_eq!(
        files(&dir),
        [
            "data",
            "latest.csv",
            "latest2.csv",
            "loop_a",
            "loop_b",
            "next.csv"
        ]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A device reached through a link is written to, not replaced; `/dev/full`'s
/// ENOSPC is the error, and `/dev/null` takes anything.
#[cfg(unix)]
#[test]
fn a_device_is_written_to_and_its_error_returned() {
    if !Path::new("/dev/full").exists() || !Path::new("/dev/null").exists() {
        eprintln!("skipped: no /dev/full or /dev/null on this system");
        return;
    }
    let dir = scratch("dev");
    let full = dir.join("full.csv");
    std::os::unix::fs::symlink("/dev/full", &full).unwrap();
    let e = write_atomic(&full, |w| w.write_all(b"a,b\n1,2\n")).unwrap_err();
    assert_eq!(e.raw_os_error(), Some(28), "{e}"); // ENOSPC
    let null = dir.join("null.csv");
    std::os::unix::fs::symlink("/dev/null", &null).unwrap();
    write_atomic(&null, |w| w.write_all(&[b'x'; 100_000])).unwrap();
    for l in [&full, &null] {
        assert!(std::fs::symlink_metadata(l)
            .unwrap()
            .file_type()
            .is_symlink());
    }
    assert_eq!(files(&dir), ["full.csv", "null.csv"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A FIFO is written to (its reader gets the content), not replaced.
#[cfg(unix)]
#[test]
fn a_fifo_is_written_to() {
    let dir = scratch("fifo");
    let fifo = dir.join("pipe.csv");
    match std::process::Command::new("mkfifo").arg(&fifo).status() {
        Ok(s) if s.success() => {}
        other => {
            eprintln!("skipped: mkfifo is not available here ({other:?})");
            return;
        }
    }
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    write_atomic(&fifo, |w| w.write_all(b"t,x\n0,1\n")).unwrap();
    // Checked before the join: a replaced FIFO would leave the reader waiting.
    {
        use std::os::unix::fs::FileTypeExt;
        let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
        assert!(kind.is_fifo(), "the FIFO was replaced: {kind:?}");
    }
    assert_eq!(reader.join().unwrap(), "t,x\n0,1\n");
    assert_eq!(files(&dir), ["pipe.csv"]);
    let _ = std::fs::remove_dir_all(&dir);
}
