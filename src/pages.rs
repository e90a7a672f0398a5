//! Memory pages made present ahead of their first writes: the video
//! memory's displayed page at a mode set (`vesa::card`) and the palette's
//! table (`ray::palette`).

/// Makes the memory pages of `bytes` present and writable now, in one
/// system call (`MADV_POPULATE_WRITE`, Linux 5.14 on), instead of by a
/// page fault on each first write; the contents stay as they are (zero
/// for a fresh allocation). Where the call is refused (an older kernel,
/// another system) nothing happens and the pages fault in as usual.
/// Whether the call made them present.
pub(crate) fn prefault_for_writing(bytes: &mut [u8]) -> bool {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: `sysconf` reads a constant of the process.
        let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
        let Ok(page) = usize::try_from(page) else {
            return false;
        };
        if bytes.is_empty() || !page.is_power_of_two() {
            return bytes.is_empty();
        }
        let start = bytes.as_mut_ptr() as usize;
        let begin = start & !(page - 1);
        let end = start + bytes.len();
        // SAFETY: the range covers `bytes` (and at most the start of the
        // page it begins in, which is mapped memory of this process);
        // MADV_POPULATE_WRITE only makes pages present, never changes
        // what they hold, and its errors are harmless.
        unsafe {
            libc::madvise(
                begin as *mut libc::c_void,
                end - begin,
                libc::MADV_POPULATE_WRITE,
            ) == 0
        }
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = bytes;
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Making pages present keeps what they hold: fresh zeros, written
    /// bytes, slices that start and end inside a page, an empty slice.
    #[test]
    fn prefaulting_keeps_the_bytes() {
        let mut fresh = vec![0u8; 1 << 20];
        prefault_for_writing(&mut fresh[3..700_001]);
        assert!(fresh.iter().all(|&b| b == 0));
        let mut written: Vec<u8> = (0..300_000u32).map(|i| (i * 7 + 1) as u8).collect();
        let want = written.clone();
        prefault_for_writing(&mut written[4097..250_000]);
        prefault_for_writing(&mut written[..0]);
        assert!(written == want);
    }
}
