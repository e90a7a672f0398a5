//! Input files read whole into memory, up to a stated size: the one
//! bounded reader of the scene files and the BIOS scripts. A regular file
//! over the limit is refused unread; anything else (a pipe, an endless
//! device such as `/dev/zero`) is read to one byte past the limit at most.
//!
//! The name `-` is standard input, as in every Unix tool (`./-` names a
//! file called `-`).

use std::fs::File;
use std::io::{self, Read, Seek, SeekFrom};
use std::os::fd::AsFd;
use std::path::Path;

/// Why [`read_at_most`] gave no bytes.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The file could not be opened or read.
    #[error(transparent)]
    Io(#[from] io::Error),
    /// The file holds more than the limit.
    #[error("larger than the limit")]
    TooLarge,
}

/// The name that stands for standard input (as an input) or standard
/// output (as an output).
pub const STDIO: &str = "-";

/// Whether `path` is [`STDIO`], `-`.
pub fn is_stdio(path: &Path) -> bool {
    path.as_os_str() == STDIO
}

/// Opens `path` for reading: standard input for `-` (its file
/// descriptor duplicated, so the file can be dropped as any other).
pub fn open(path: &Path) -> io::Result<File> {
    if is_stdio(path) {
        let fd = io::stdin().as_fd().try_clone_to_owned()?;
        Ok(File::from(fd))
    } else {
        File::open(path)
    }
}

/// Copies standard input into an anonymous temporary file (it has no
/// name, so nothing is left behind) and rewinds it: an input that is read
/// more than once (a recording played in the window) can then come from
/// a pipe. The disk holds what the pipe gave; memory holds a buffer.
pub fn spool_stdin() -> io::Result<File> {
    let mut file = tempfile::tempfile()?;
    io::copy(&mut io::stdin().lock(), &mut file)?;
    file.seek(SeekFrom::Start(0))?;
    Ok(file)
}

/// The bytes of the file at `path` (standard input for `-`), if it holds
/// at most `limit` of them.
pub fn read_at_most(path: &Path, limit: u64) -> Result<Vec<u8>, InputError> {
    let file = open(path)?;
    // A regular file's size is known: a large one is refused unread.
    let size = file
        .metadata()
        .ok()
        .filter(|m| m.is_file())
        .map_or(0, |m| m.len());
    if size > limit {
        return Err(InputError::TooLarge);
    }
    let mut bytes = Vec::with_capacity(size as usize + 1);
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(InputError::TooLarge);
    }
    Ok(bytes)
}
