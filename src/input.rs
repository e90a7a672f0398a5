//! Input files read whole into memory, up to a stated size: the one
//! bounded reader of the scene files and the BIOS scripts. A regular file
//! over the limit is refused unread; anything else (a pipe, an endless
//! device such as `/dev/zero`) is read to one byte past the limit at most.

use std::io::{self, Read};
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

/// The bytes of the file at `path`, if it holds at most `limit` of them.
pub fn read_at_most(path: &Path, limit: u64) -> Result<Vec<u8>, InputError> {
    let file = std::fs::File::open(path)?;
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
