//! Putting a complete temporary file over an existing one.
//!
//! A `rename` over an existing file costs a run of Figure 1 about 1.3 ms
//! on ext4: with `auto_da_alloc` (the default) the file system starts
//! writing the new file's blocks inside the `rename` call when it replaces
//! one. Swapping the two names with `renameat2(RENAME_EXCHANGE)` and then
//! removing the old file (now under the temporary name) costs about
//! 0.13 ms and keeps what a reader of the destination can see the same:
//! the whole old file, then the whole new one, never part of either.
//! Where the swap is refused (`EINVAL` on a file system without it,
//! `ENOSYS` on an old kernel, `ENOENT` if the destination went away, any
//! other error, or not Linux) nothing has changed, and a plain `rename`
//! is done instead.
//!
//! What is given up is only ext4's heuristic for a crash of the whole
//! machine (the new blocks reach the disk a little later, as they do for
//! a file written under a new name); the run never called `fsync`, as the
//! original's `fclose` did not.

use std::io;
use std::path::Path;

use tempfile::{PathPersistError, TempPath};

/// Swaps the files named `a` and `b` (both must exist, in one file
/// system) in one step: `renameat2(RENAME_EXCHANGE)`. An error leaves
/// both names as they were (and is all there is off Linux), so the caller
/// can fall back to a rename. Also used by `examples/tga_floor.rs`.
#[cfg(target_os = "linux")]
pub fn swap_names(a: &Path, b: &Path) -> io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| {
        CString::new(p.as_os_str().as_bytes())
            .map_err(|_| io::Error::from_raw_os_error(libc::EINVAL))
    };
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: both are NUL-terminated strings that live across the call;
    // the system call reads them and nothing else.
    let r = unsafe {
        libc::syscall(
            libc::SYS_renameat2,
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}

/// Not Linux: there is no swap, the caller renames.
#[cfg(not(target_os = "linux"))]
pub fn swap_names(_a: &Path, _b: &Path) -> io::Result<()> {
    Err(io::Error::from(io::ErrorKind::Unsupported))
}

/// Puts the complete file `temp` at `target`, an existing file it
/// replaces: swapped in by `swap` (then the old file is removed), or
/// renamed over it if `swap` fails. On an error `temp` is removed and the
/// destination is as it was.
pub(super) fn replace_with(
    temp: TempPath,
    target: &Path,
    swap: impl FnOnce(&Path, &Path) -> io::Result<()>,
) -> Result<(), io::Error> {
    match swap(&temp, target) {
        // The old file is under the temporary name now; removing it can
        // only fail if someone else removed it.
        Ok(()) => {
            let _ = temp.close();
            Ok(())
        }
        Err(_) => temp
            .persist(target)
            .map_err(|PathPersistError { error, path }| {
                drop(path);
                error
            }),
    }
}
