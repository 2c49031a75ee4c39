//! Writing an export without leaving half of it: files go into a temporary
//! folder beside the target and are renamed into place once all are written.

use crate::ExportError;
use std::path::Path;

fn io(path: &Path) -> impl Fn(std::io::Error) -> ExportError + '_ {
    move |source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `files` (name, contents) into `dir` (created if missing, with its
/// parents): everything is written into a temporary folder first, inside
/// `dir` if it exists, else beside it; then the files are renamed into `dir`.
/// On an error nothing of the export is left in `dir`.
///
/// Only regular files are replaced: when one of the names in `dir` is a
/// directory, a symbolic link, a FIFO or a device, that is an error before
/// anything is written, so an export never leaves some files new and some old.
pub fn write_files(dir: &Path, files: &[(String, String)]) -> Result<(), ExportError> {
    for (name, _) in files {
        let target = dir.join(name);
        match std::fs::symlink_metadata(&target) {
            Ok(m) if !m.file_type().is_file() => {
                let what = if m.file_type().is_dir() {
                    "a directory"
                } else if m.file_type().is_symlink() {
                    "a symbolic link"
                } else {
                    "not a regular file"
                };
                return Err(io(&target)(std::io::Error::other(format!(
                    "{what}: an export replaces regular files only; nothing was written"
                ))));
            }
            _ => {}
        }
    }
    let (tmp, fresh) = if dir.is_dir() {
        (
            tempfile::Builder::new()
                .prefix(".iandi-export-")
                .tempdir_in(dir)
                .map_err(io(dir))?,
            false,
        )
    } else {
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(io(dir))?;
        (
            tempfile::Builder::new()
                .prefix(".iandi-export-")
                .tempdir_in(&parent)
                .map_err(io(dir))?,
            true,
        )
    };
    for (name, text) in files {
        let p = tmp.path().join(name);
        std::fs::write(&p, text).map_err(io(&p))?;
    }
    if fresh {
        let path = tmp.keep();
        std::fs::rename(&path, dir).map_err(|e| {
            let _ = std::fs::remove_dir_all(&path);
            io(dir)(e)
        })?;
    } else {
        for (name, _) in files {
            std::fs::rename(tmp.path().join(name), dir.join(name)).map_err(io(&dir.join(name)))?;
        }
    }
    Ok(())
}

/// Writes `bytes` to `path` as every output of iandi is written
/// ([`iandi_runtime::io::write_atomic`]): a regular file is replaced through a
/// temporary file in its folder, a symbolic link is followed, and a device,
/// FIFO or `/dev/stdout` is written in place (its errors, `ENOSPC` among them,
/// returned).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    iandi_runtime::io::write_atomic(path, |w| std::io::Write::write_all(w, bytes)).map_err(io(path))
}
