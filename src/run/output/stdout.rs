//! The output named `-`: standard output, written in place.
//!
//! At most one output of a run may be standard output (two would share
//! one stream: [`super::Plan::open`] refuses them as two names of one
//! file). Binary data is never written to a terminal, as `gzip` refuses
//! to: the output is refused before anything is written. A reader that
//! goes away (a closed pipe, as `| head -c 100` leaves it) took what it
//! wanted: the rest of the bytes are dropped and the run goes on, so its
//! other files are still written.

use std::fs;
use std::io::{self, IsTerminal, Stdout, Write};
use std::os::unix::fs::MetadataExt;

use super::Identity;

/// What standard output is, to tell whether it is an input or another
/// output too (`render scene.toml --tga - >> scene.toml`): the device and
/// inode of file descriptor 1; or an error when it is a terminal.
pub(super) fn identity() -> io::Result<Identity> {
    if io::stdout().is_terminal() {
        return Err(io::Error::other(
            "standard output is a terminal: binary data is not written to one \
             (redirect it to a file or a pipe, or name a file)",
        ));
    }
    let meta = fs::metadata("/proc/self/fd/1")?;
    Ok(Identity::Inode(meta.dev(), meta.ino()))
}

/// What standard input is (for an input named `-`).
pub(super) fn stdin_identity() -> io::Result<Identity> {
    let meta = fs::metadata("/proc/self/fd/0")?;
    Ok(Identity::Inode(meta.dev(), meta.ino()))
}

/// Standard output as an output file: buffered, and quiet once its
/// reader has gone.
#[derive(Debug)]
pub(super) struct StdoutSink {
    out: io::BufWriter<Stdout>,
    /// Set when a write failed with a closed pipe: nothing more is written.
    closed: bool,
}

impl StdoutSink {
    pub(super) fn new(capacity: usize) -> StdoutSink {
        StdoutSink {
            out: io::BufWriter::with_capacity(capacity, io::stdout()),
            closed: false,
        }
    }

    /// A closed pipe ends the writing, not the run.
    fn absorb<T>(&mut self, result: io::Result<T>, done: T) -> io::Result<T> {
        match result {
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => {
                self.closed = true;
                Ok(done)
            }
            other => other,
        }
    }
}

impl Write for StdoutSink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.closed {
            return Ok(buf.len());
        }
        let result = self.out.write(buf);
        self.absorb(result, buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        if self.closed {
            return Ok(());
        }
        let result = self.out.flush();
        self.absorb(result, ())
    }
}

impl Drop for StdoutSink {
    /// An uncommitted output: what is still buffered is dropped, not
    /// written (what was written is on its way and cannot be called back).
    fn drop(&mut self) {
        let _ = std::mem::replace(&mut self.out, io::BufWriter::with_capacity(0, io::stdout()))
            .into_parts();
    }
}
