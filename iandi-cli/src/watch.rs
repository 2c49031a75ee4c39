//! `--watch`: run an action now and again whenever a file's modification
//! time changes (polled; no file-system notification dependency).

use crate::CliError;
use std::io::Write as _;
use std::path::Path;
use std::time::{Duration, SystemTime};

/// How often the file's modification time is read.
pub const POLL: Duration = Duration::from_millis(250);

fn mtime(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// Runs `action` now, then after every change of `path`'s modification time,
/// until `action` returns `false` (or forever: stop with Ctrl-C). A file that
/// disappears is waited for.
pub fn watch(path: &Path, action: &mut dyn FnMut() -> bool) -> Result<(), CliError> {
    let mut seen = mtime(path);
    if !action() {
        return Ok(());
    }
    eprintln!("iandi: watching {} (Ctrl-C to stop)", path.display());
    loop {
        std::thread::sleep(POLL);
        let now = mtime(path);
        if now.is_some() && now != seen {
            seen = now;
            // A reader that has gone is not a reason to stop watching.
            let _ = writeln!(std::io::stdout(), "--- {} changed", path.display());
            if !action() {
                return Ok(());
            }
        }
    }
}
