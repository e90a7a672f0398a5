//! Standard output, for every command: what a command prints goes
//! through [`print`] or [`print_line`], never `println!`, which panics
//! when the output cannot be written.
//!
//! A closed pipe (the reader has gone, as after `| head -1`) ends the
//! command at once and quietly, with exit status 0, as `inspect` and
//! `palette` have always done: the reader took what it wanted, and a
//! pipeline run with `pipefail` should not fail for it. Any other failure
//! (a full device, an I/O error) is exit status 1 with
//! `vesaray: writing to standard output: REASON`.

use std::io::{self, ErrorKind, Write};

use super::args::Failure;

/// Writes `text` to standard output and flushes it.
pub fn print(text: &str) -> Result<(), Failure> {
    let mut out = io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| failure(&e))
}

/// Writes `line` and a newline to standard output and flushes them.
pub fn print_line(line: &str) -> Result<(), Failure> {
    let mut text = String::with_capacity(line.len() + 1);
    text.push_str(line);
    text.push('\n');
    print(&text)
}

/// The failure of a write to standard output.
fn failure(e: &io::Error) -> Failure {
    if e.kind() == ErrorKind::BrokenPipe {
        return Failure::quiet();
    }
    // "No space left on device", without " (os error 28)".
    let text = e.to_string();
    let reason = match text.rfind(" (os error ") {
        Some(at) if text.ends_with(')') => &text[..at],
        _ => &text,
    };
    Failure::io(format!("writing to standard output: {reason}"))
}

/// Where a command's report goes (`Colors used`, `--json`, `--text`, a
/// table): standard output, or standard error when one of the command's
/// output files is standard output (`-`), so that data never shares its
/// stream with messages.
#[derive(Debug, Clone, Copy)]
pub struct Report {
    to_stderr: bool,
}

impl Report {
    /// The report of a command writing `outputs`.
    pub fn new<'a>(outputs: impl IntoIterator<Item = &'a std::path::Path>) -> Report {
        Report {
            to_stderr: outputs.into_iter().any(vesaray::input::is_stdio),
        }
    }

    /// Writes `text` (standard error cannot fail a command).
    pub fn print(self, text: &str) -> Result<(), Failure> {
        if self.to_stderr {
            vesaray::run::notice::raw(text.as_bytes());
            Ok(())
        } else {
            print(text)
        }
    }

    /// Writes `line` and a newline.
    pub fn print_line(self, line: &str) -> Result<(), Failure> {
        self.print(&format!("{line}\n"))
    }
}
