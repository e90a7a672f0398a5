//! The file an output is written to before it is put into place.
//!
//! Where the file system has `O_TMPFILE` (ext4, xfs, btrfs, tmpfs), it is
//! an anonymous file in the destination's directory: it has no name until
//! it is committed, so nothing, not even SIGKILL, can leave it behind. At
//! commit it is given a name with `linkat` through `/proc/self/fd`: the
//! destination's own name when that does not exist, else a fresh
//! `.vesaray-*.tmp` name that the exchange then puts in place.
//!
//! Where it has not (or `/proc` is not mounted), the file is a named
//! `.vesaray-*.tmp` file from the start, created with `O_EXCL` under an
//! unpredictable name, as before; a SIGKILL then leaves it behind.
//!
//! Errors are the system's own, without a temporary name in them: the
//! message names the destination (see [`super::OutputError`]).

use std::collections::hash_map::RandomState;
use std::ffi::CString;
use std::fs::{File, OpenOptions};
use std::hash::{BuildHasher, Hasher};
use std::io;
use std::os::unix::ffi::OsStrExt;
use std::os::unix::fs::OpenOptionsExt;
use std::os::unix::io::AsRawFd;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use tempfile::TempPath;

/// How an output's scratch file is held until it is committed.
#[derive(Debug)]
pub(super) enum Scratch {
    /// An `O_TMPFILE` file: no name yet.
    Anonymous,
    /// A named temporary file (removed when this is dropped).
    Named(TempPath),
}

/// Creates the scratch file of an output in `dir`, with permission bits
/// `mode` (less the umask).
pub(super) fn create(dir: &Path, mode: u32) -> io::Result<(File, Scratch)> {
    if proc_fd_available() {
        match OpenOptions::new()
            .read(true)
            .write(true)
            .mode(mode)
            .custom_flags(libc::O_TMPFILE)
            .open(dir)
        {
            Ok(file) => return Ok((file, Scratch::Anonymous)),
            Err(e) if !unsupported(&e) => return Err(e),
            Err(_) => {}
        }
    }
    let (file, path) = named(dir, mode)?;
    Ok((file, Scratch::Named(TempPath::try_from_path(path)?)))
}

/// Whether `/proc/self/fd` is there to name an anonymous file by.
fn proc_fd_available() -> bool {
    Path::new("/proc/self/fd").is_dir()
}

/// Whether `O_TMPFILE` failed because the kernel or the file system does
/// not have it (not because the directory cannot be written).
fn unsupported(e: &io::Error) -> bool {
    matches!(
        e.raw_os_error(),
        Some(libc::EOPNOTSUPP | libc::EISDIR | libc::EINVAL)
    )
}

/// An unpredictable `.vesaray-*.tmp` name in `dir`.
fn fresh_name(dir: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let mut h = RandomState::new().build_hasher();
    h.write_u64(COUNTER.fetch_add(1, Ordering::Relaxed));
    h.write_u32(std::process::id());
    dir.join(format!(".vesaray-{:016x}.tmp", h.finish()))
}

/// Tries this many fresh names before giving up.
const NAME_TRIES: usize = 64;

/// Creates a new named file in `dir` (`O_EXCL`: never through a link).
fn named(dir: &Path, mode: u32) -> io::Result<(File, PathBuf)> {
    let mut last = io::Error::from(io::ErrorKind::AlreadyExists);
    for _ in 0..NAME_TRIES {
        let path = fresh_name(dir);
        match OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .mode(mode)
            .open(&path)
        {
            Ok(file) => return Ok((file, path)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = e,
            Err(e) => return Err(e),
        }
    }
    Err(last)
}

/// Gives the anonymous `file` the name `to` (which must not exist).
pub(super) fn link(file: &File, to: &Path) -> io::Result<()> {
    let from = CString::new(format!("/proc/self/fd/{}", file.as_raw_fd()))
        .map_err(|_| io::Error::from(io::ErrorKind::InvalidInput))?;
    let to = CString::new(to.as_os_str().as_bytes())
        .map_err(|_| io::Error::from(io::ErrorKind::InvalidInput))?;
    // SAFETY: two NUL-terminated paths that live across the call.
    let r = unsafe {
        libc::linkat(
            libc::AT_FDCWD,
            from.as_ptr(),
            libc::AT_FDCWD,
            to.as_ptr(),
            libc::AT_SYMLINK_FOLLOW,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}

/// Gives the anonymous `file` a fresh temporary name in `dir`.
pub(super) fn link_named(file: &File, dir: &Path) -> io::Result<TempPath> {
    let mut last = io::Error::from(io::ErrorKind::AlreadyExists);
    for _ in 0..NAME_TRIES {
        let path = fresh_name(dir);
        match link(file, &path) {
            Ok(()) => return TempPath::try_from_path(path),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = e,
            Err(e) => return Err(e),
        }
    }
    Err(last)
}
