//! Writing files so that a failure cannot destroy what was there.
//!
//! [`write_atomic`] is how the runtime (recordings, figures, sweep tables) and
//! the command line write every file: the content goes to a temporary file
//! beside the target, which replaces the target by a rename only once it is
//! complete and flushed to disk. A failed write (disk full, file-size limit,
//! an error of the code producing the content) leaves the previous file as it
//! was and removes the temporary file.
//!
//! Only a regular file (or a path where nothing is yet) is replaced. A
//! symbolic link is followed and the file it names is replaced, the link
//! kept; a FIFO, a terminal, a device or standard output (`/dev/stdout`,
//! `/dev/fd/N`) is written to in place, and an error of that write (`ENOSPC`
//! from `/dev/full`, a closed pipe) is returned.
//!
//! ```
//! use std::io::Write;
//! # let dir = std::env::temp_dir().join(format!("iandi-io-doc-{}", std::process::id()));
//! let path = dir.join("sub/table.csv");
//! iandi_runtime::write_atomic(&path, |w| writeln!(w, "a,b\n1,2"))?;
//! assert_eq!(std::fs::read_to_string(&path)?, "a,b\n1,2\n");
//! // A failure inside the closure keeps the old content.
//! let failed = iandi_runtime::write_atomic(&path, |w| {
//!     w.write_all(b"partial")?;
//!     Err(std::io::Error::other("the producer failed"))
//! });
//! assert!(failed.is_err());
//! assert_eq!(std::fs::read_to_string(&path)?, "a,b\n1,2\n");
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), std::io::Error>(())
//! ```

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Symbolic links followed before giving up (Linux's own limit).
const MAX_LINKS: usize = 40;

/// Where a write goes once the links are followed.
enum Target {
    /// A regular file, or nothing yet: replaced by a rename.
    Replace(PathBuf),
    /// A FIFO, a device, a terminal, standard output: written in place.
    Through(File),
}

/// The directory holding `p` (`.` for a bare name).
fn parent_of(p: &Path) -> &Path {
    match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Whether `p` is an entry of a process's descriptor table (`/proc/self/fd/1`,
/// what `/dev/stdout` and `/dev/fd/N` lead to on Linux): a link the kernel
/// resolves to the open file itself (a pipe, a terminal), which reading the
/// link's text (`pipe:[1234]`) does not name.
fn is_descriptor_link(p: &Path) -> bool {
    std::fs::canonicalize(parent_of(p))
        .is_ok_and(|d| d.starts_with("/proc") && d.file_name() == Some("fd".as_ref()))
}

/// Opens a descriptor link for writing: this process's own standard output
/// and error are shared (the same file offset, so what the process prints
/// and what is written here do not overwrite each other), any other is
/// opened through the link.
fn open_descriptor(p: &Path) -> io::Result<File> {
    #[cfg(unix)]
    {
        use std::os::fd::AsFd;
        let own = std::fs::canonicalize("/proc/self/fd").ok();
        if own.is_some() && std::fs::canonicalize(parent_of(p)).ok() == own {
            let fd = match p.file_name().and_then(|n| n.to_str()) {
                Some("1") => Some(io::stdout().as_fd().try_clone_to_owned()?),
                Some("2") => Some(io::stderr().as_fd().try_clone_to_owned()?),
                _ => None,
            };
            if let Some(fd) = fd {
                return Ok(File::from(fd));
            }
        }
    }
    std::fs::OpenOptions::new().write(true).open(p)
}

/// Follows the symbolic links of `path` (its last component) to what a write
/// must go to.
fn target(path: &Path) -> io::Result<Target> {
    let mut p = path.to_path_buf();
    for _ in 0..=MAX_LINKS {
        let meta = match std::fs::symlink_metadata(&p) {
            Ok(m) => m,
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Target::Replace(p)),
            Err(e) => return Err(e),
        };
        let kind = meta.file_type();
        if kind.is_symlink() {
            if is_descriptor_link(&p) {
                return open_descriptor(&p).map(Target::Through);
            }
            let to = std::fs::read_link(&p)?;
            p = if to.is_absolute() {
                to
            } else {
                parent_of(&p).join(to)
            };
        } else if kind.is_file() {
            return Ok(Target::Replace(p));
        } else if kind.is_dir() {
            return Err(io::Error::new(
                io::ErrorKind::IsADirectory,
                format!("`{}` is a directory", p.display()),
            ));
        } else {
            // A FIFO, a character or block device, a socket (whose open fails).
            return std::fs::OpenOptions::new()
                .write(true)
                .open(&p)
                .map(Target::Through);
        }
    }
    Err(io::Error::other(format!(
        "`{}`: more than {MAX_LINKS} levels of symbolic links",
        path.display()
    )))
}

/// Writes the file `path` through `write`, atomically.
///
/// Missing parent directories are created. `write` gets a buffered writer
/// into a temporary file in the same directory (named `.<file name>.<random>.tmp`);
/// when it returns `Ok`, the data is flushed and synced and the temporary
/// file is renamed onto `path` (on one file system a rename replaces the
/// target in one step: a reader sees the old file or the new one, never a
/// part). On any error, from `write` or from the file system, the temporary
/// file is removed and `path` keeps its previous content (or stays absent).
/// A new file gets the permissions of an ordinary new file (`0o666` less the
/// umask on Unix).
///
/// A symbolic link is followed (hop by hop, at most 40): the file it leads
/// to is replaced, in that file's directory, and the link stays a link (a
/// dangling link gets its file created). When the path leads to something
/// that is not a regular file — a FIFO, a terminal, a device such as
/// `/dev/null` or `/dev/full`, standard output through `/dev/stdout` — the
/// content is written to it in place, with no temporary file: an error of
/// that write (`ENOSPC`, `EPIPE`) is returned, and what `write` produced
/// before a failure of its own has already gone out. A directory is an error
/// ([`io::ErrorKind::IsADirectory`]) before anything is written.
///
/// Errors that are not I/O errors (an encoder's, a formatter's) are passed out
/// of `write` as [`io::Error::other`].
pub fn write_atomic(
    path: impl AsRef<Path>,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let path = path.as_ref();
    if path.file_name().is_none() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("`{}` does not name a file", path.display()),
        ));
    }
    let path = match target(path)? {
        Target::Replace(p) => p,
        Target::Through(file) => {
            let mut w = BufWriter::new(file);
            write(&mut w)?;
            return w.flush();
        }
    };
    let file_name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("`{}` does not name a file", path.display()),
        )
    })?;
    let dir = parent_of(&path);
    std::fs::create_dir_all(dir)?;
    let mut prefix = std::ffi::OsString::from(".");
    prefix.push(file_name);
    prefix.push(".");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    // Dropped on every early return below: the temporary file is removed.
    let tmp = builder.tempfile_in(dir)?;
    {
        let mut w = BufWriter::new(tmp.as_file());
        write(&mut w)?;
        w.flush()?;
    }
    tmp.as_file().sync_all()?;
    tmp.persist(&path).map_err(|e| e.error)?;
    Ok(())
}
