//! The command line on a user's design file: `iandi derive|simulate|sweep FILE`.
//!
//! FILE is a Rust source holding one or more `design!` blocks (any macro whose
//! path ends in `design`, found with `syn`) or a `.iandi` file holding a block's
//! body. The design is derived at run time (`iandi_design::derive_tokens`) and
//! its closed loop evaluated by `iandi-interp`: no Rust compiler is involved.
//! Errors in the design are rendered like rustc's (file:line:col, the source
//! line, a caret under the span) and exit with code 2.

use crate::CliError;
use codespan_reporting::diagnostic::{Diagnostic, Label};
use codespan_reporting::files::SimpleFile;
use iandi_design::ast::Design;
use iandi_design::derive::Derived;
use iandi_interp::source::{self, Block};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Whether a command's DESIGN argument names a file (a path that exists, or
/// ends in `.rs` or `.iandi`, or contains a path separator) rather than a
/// built-in example.
pub fn is_file(arg: &str) -> bool {
    let p = Path::new(arg);
    p.exists()
        || arg.ends_with(".rs")
        || arg.ends_with(".iandi")
        || arg.contains('/')
        || arg.contains(std::path::MAIN_SEPARATOR)
}

/// How long a FIFO given as the design file is waited on for a writer.
pub const FIFO_WAIT: std::time::Duration = std::time::Duration::from_secs(5);

/// The text of a design file. A FIFO is opened without blocking: it is read
/// to its end once a writer holds it (`iandi derive <(generate)`), and with no
/// writer after [`FIFO_WAIT`] it is an i/o error, never a hang.
pub fn read_text(path: &Path) -> std::io::Result<String> {
    #[cfg(unix)]
    {
        use std::io::Read as _;
        use std::os::unix::fs::{FileTypeExt as _, OpenOptionsExt as _};
        if std::fs::metadata(path)?.file_type().is_fifo() {
            let mut f = std::fs::OpenOptions::new()
                .read(true)
                .custom_flags(libc::O_NONBLOCK)
                .open(path)?;
            let (mut text, mut chunk) = (Vec::new(), [0u8; 8192]);
            let deadline = std::time::Instant::now() + FIFO_WAIT;
            loop {
                match f.read(&mut chunk) {
                    // No writer yet (or one that wrote nothing): wait a while for one.
                    Ok(0) if text.is_empty() && std::time::Instant::now() < deadline => {
                        std::thread::sleep(std::time::Duration::from_millis(10))
                    }
                    Ok(0) if text.is_empty() => {
                        return Err(std::io::Error::new(
                            std::io::ErrorKind::TimedOut,
                            format!(
                                "a FIFO that no one wrote to within {} s",
                                FIFO_WAIT.as_secs()
                            ),
                        ))
                    }
                    Ok(0) => break,
                    Ok(n) => text.extend_from_slice(&chunk[..n]),
                    Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                        std::thread::sleep(std::time::Duration::from_millis(2))
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                    Err(e) => return Err(e),
                }
            }
            return String::from_utf8(text)
                .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e));
        }
    }
    std::fs::read_to_string(path)
}

/// A design file's text.
#[derive(Debug, Clone)]
pub struct SourceFile {
    pub path: PathBuf,
    pub text: String,
}

impl SourceFile {
    /// Reads `path` (exit code 4 when it cannot be read).
    pub fn read(path: &Path) -> Result<SourceFile, CliError> {
        let text = read_text(path).map_err(|e| CliError::Io(format!("{}: {e}", path.display())))?;
        Ok(SourceFile {
            path: path.to_path_buf(),
            text,
        })
    }

    fn is_body(&self) -> bool {
        self.path.extension().is_some_and(|e| e == "iandi")
    }

    /// The `design!` blocks of the file, in order.
    pub fn blocks(&self) -> Result<Vec<Block>, CliError> {
        if self.is_body() {
            return source::body_block(&self.text)
                .map(|b| vec![b])
                .map_err(|e| {
                    let span = e.span();
                    CliError::Usage(self.render(&[(
                        span.byte_range(),
                        format!("the design is not valid Rust tokens: {e}"),
                    )]))
                });
        }
        let blocks = source::rust_blocks(&self.text).map_err(|e| {
            CliError::Usage(self.render(&errors_of(&[e], "not a Rust source file")))
        })?;
        if blocks.is_empty() {
            return Err(CliError::Usage(format!(
                "{}: no design! block in this file (a Rust source with `design! {{ ... }}`, or a `.iandi` file holding a block's body)",
                self.path.display()
            )));
        }
        Ok(blocks)
    }

    /// The block called `pick`, or the only one.
    pub fn pick(&self, pick: Option<&str>) -> Result<Block, CliError> {
        let blocks = self.blocks()?;
        let names: Vec<String> = blocks
            .iter()
            .enumerate()
            .map(|(i, b)| b.name.clone().unwrap_or_else(|| format!("#{}", i + 1)))
            .collect();
        match pick {
            None if blocks.len() == 1 => Ok(blocks.into_iter().next().expect("one block")),
            None => Err(CliError::Usage(format!(
                "{}: {} designs in this file; pick one with --design NAME ({})",
                self.path.display(),
                blocks.len(),
                names.join(", ")
            ))),
            Some(name) => {
                let found = names.iter().position(|n| n == name);
                match found {
                    Some(i) => Ok(blocks.into_iter().nth(i).expect("index")),
                    None => Err(CliError::Usage(format!(
                        "{}: no design `{name}` in this file{}; its designs: {}",
                        self.path.display(),
                        did_you_mean(name, names.iter().map(String::as_str)),
                        names.join(", ")
                    ))),
                }
            }
        }
    }

    /// Derives one block: the design and its derivation, or every error
    /// rendered against the file. `threads` > 1 lets the record's readable
    /// forms run in parallel: the same record, but a context with other node
    /// numbers. The simulating commands pass 1, so the closed loop they run is
    /// built from the very context `design!` builds.
    pub fn derive(&self, block: Block, threads: usize) -> Result<(Design, Derived), CliError> {
        iandi_design::derive_tokens_with(block.tokens, threads)
            .map_err(|errs| CliError::Usage(self.render(&errors_of(&errs, ""))))
    }

    /// rustc-like rendering of `(byte range, message)` errors against the file.
    /// A message `note: …` right after an error is a secondary label of that
    /// error (rustc's `note`), not an error of its own, and is not counted.
    pub fn render(&self, errors: &[(std::ops::Range<usize>, String)]) -> String {
        let name = self.path.display().to_string();
        let file = SimpleFile::new(name.as_str(), self.text.as_str());
        let config = codespan_reporting::term::Config::default();
        let mut diagnostics: Vec<(Diagnostic<()>, String)> = Vec::new();
        for (range, msg) in errors {
            let range = clamp(range.clone(), &self.text);
            if let (Some(note), Some((d, _))) = (msg.strip_prefix("note: "), diagnostics.last_mut())
            {
                d.labels
                    .push(Label::secondary((), range).with_message(format!("note: {note}")));
                continue;
            }
            let (head, hint) = split_hint(msg);
            let mut d = Diagnostic::error()
                .with_message(head.clone())
                .with_labels(vec![Label::primary((), range)]);
            if let Some(h) = hint {
                d = d.with_notes(vec![format!("help: {h}")]);
            }
            diagnostics.push((d, head));
        }
        let mut out = String::new();
        for (d, head) in &diagnostics {
            match codespan_reporting::term::emit_into_string(&config, &file, d) {
                Ok(s) => out.push_str(&s),
                Err(_) => {
                    let _ = writeln!(out, "error: {head}\n --> {name}");
                }
            }
        }
        let n = diagnostics.len();
        let _ = write!(out, "{n} error{} in {name}", if n == 1 { "" } else { "s" });
        out
    }
}

/// `(byte range, message)` of every error (combined errors split), with
/// `fallback` for an error without a location.
fn errors_of(errs: &[syn::Error], fallback: &str) -> Vec<(std::ops::Range<usize>, String)> {
    let mut out = Vec::new();
    for e in errs {
        for one in e.clone() {
            let msg = one.to_string();
            let msg = if msg.is_empty() {
                fallback.to_string()
            } else {
                msg
            };
            out.push((one.span().byte_range(), msg));
        }
    }
    out
}

/// A range inside `text`, on character boundaries (an empty range at a
/// location-less span points at the start).
fn clamp(r: std::ops::Range<usize>, text: &str) -> std::ops::Range<usize> {
    let fix = |mut i: usize| {
        i = i.min(text.len());
        while !text.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    let (a, b) = (fix(r.start), fix(r.end));
    a..b.max(a)
}

/// Splits `message; did you mean ...` style hints off a message (they become
/// a `help:` note, as rustc prints them).
fn split_hint(msg: &str) -> (String, Option<String>) {
    for key in ["; did you mean", " (did you mean", "; hint: ", "; help: "] {
        if let Some(i) = msg.find(key) {
            let head = msg[..i].to_string();
            let hint = msg[i..]
                .trim_start_matches([';', ' ', '('])
                .trim_end_matches(')')
                .trim_start_matches("hint: ")
                .trim_start_matches("help: ")
                .to_string();
            return (head, Some(hint));
        }
    }
    (msg.to_string(), None)
}

/// Edit distance (for "did you mean").
pub fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur.push(sub.min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    prev[b.len()]
}

/// `" (did you mean `x`?)"` for the closest candidates, or nothing.
pub fn did_you_mean<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> String {
    let mut scored: Vec<(usize, &str)> = candidates
        .map(|c| (levenshtein(name, c), c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 3) && *d < c.len().max(name.len()))
        .collect();
    scored.sort();
    let Some(&(best, _)) = scored.first() else {
        return String::new();
    };
    let close: Vec<String> = scored
        .iter()
        .filter(|(d, _)| *d == best)
        .map(|(_, c)| format!("`{c}`"))
        .collect();
    format!(" (did you mean {}?)", close.join(" or "))
}
