//! What an output's name leads to: standard output, a file to replace,
//! a device or FIFO written in place, or a new name (through any
//! dangling symbolic links).

use std::ffi::OsString;
use std::fs;
use std::io;
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};

use super::{stdout, Destination, Identity};

/// Symbolic links followed to find where a name that does not exist yet
/// leads (as the kernel's `ELOOP` limit).
const MAX_LINKS: usize = 40;

fn invalid(message: &str) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, message.to_string())
}

/// Finds what `path` names (`-`: standard output).
pub(super) fn resolve(path: &Path) -> io::Result<Destination> {
    if crate::input::is_stdio(path) {
        return Ok(Destination::Stdout {
            id: stdout::identity()?,
        });
    }
    match fs::metadata(path) {
        Ok(meta) => {
            let id = Identity::Inode(meta.dev(), meta.ino());
            if meta.is_dir() {
                Err(io::Error::new(
                    io::ErrorKind::IsADirectory,
                    "is a directory",
                ))
            } else if meta.is_file() {
                Ok(Destination::Replace {
                    target: fs::canonicalize(path)?,
                    mode: meta.permissions().mode() & 0o7777,
                    id,
                })
            } else {
                Ok(Destination::InPlace { id })
            }
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(Destination::Create {
            target: new_name(path)?,
        }),
        Err(e) => Err(e),
    }
}

/// Where a name that does not exist leads: its canonical directory and
/// file name, through any dangling symbolic links.
fn new_name(path: &Path) -> io::Result<PathBuf> {
    let mut path = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        let name: OsString = path
            .file_name()
            .ok_or_else(|| invalid("not a file name"))?
            .to_owned();
        let parent = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let dir = fs::canonicalize(parent)?;
        let full = dir.join(&name);
        match fs::symlink_metadata(&full) {
            Ok(meta) if meta.file_type().is_symlink() => {
                // A dangling link: the file is created where it points.
                path = dir.join(fs::read_link(&full)?);
            }
            Ok(_) => return Err(io::Error::other("appeared while being looked at")),
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(full),
            Err(e) => return Err(e),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}
