//! The reader of plain scene files: long ones cut in two at an object boundary, read on two cores.

use super::direct::{read_direct, Part};
use super::*;

/// Files from this size on are read in two pieces (about 150 objects).
const PIECES_FROM: usize = 32 * 1024;

/// [`FileScene`] of a plain file (see [`read_direct`]); `None` when the
/// file is not plain, or when it is long and a piece is not what it
/// must be.
///
/// A long file is read in two pieces, the second on a thread of its own:
/// the text before a line `[[object]]` in its second half, and from there.
/// This is the whole file's meaning: the first piece reads without an
/// error, so it ends between two expressions, and TOML reads left to
/// right, so the line after it is a real `[[object]]` header in the whole
/// file too (a line in a multi-line string or array would leave the
/// first piece unfinished). The second piece holds nothing but more
/// `[[object]]` tables (checked), and appending a table with each header
/// is what they mean in the whole file. Its spans are the whole file's.
pub(super) fn read_plain(src: &str) -> Option<FileScene> {
    let Some(second) = second_half_header(src) else {
        let read = read_direct(src, 0, Part::Head, headers(src))?;
        let mut head = read.head?;
        head.object = read.objects;
        return Some(head);
    };
    let (one, two) = src.split_at(second);
    // Each piece's objects in a list of its own (the second piece's
    // follow the first's: `FileScene::object_more`).
    let read_two = || read_direct(two, second, Part::Objects, headers(two));
    let (one, two) = std::thread::scope(|s| {
        // Without a thread (a limit on threads or memory), on this one.
        let thread = std::thread::Builder::new().spawn_scoped(s, read_two);
        let one = read_direct(one, 0, Part::Head, headers(one));
        let two = match thread {
            Ok(thread) => thread.join().ok().flatten(),
            Err(_) => read_two(),
        };
        (one, two)
    });
    let (one, two) = (one?, two?);
    let mut head = one.head?;
    head.object = Some(one.objects.unwrap_or_default());
    head.object_more = two.objects?;
    Some(head)
}

/// How many times `[[object]]` occurs in `src` (at least as many as its
/// `[[object]]` tables), at most one per 64 bytes: a list of that many
/// objects holds about 5 bytes per byte of text, where the text of a
/// real object is longer (about 200 bytes) and one of many headers in a
/// comment does not reserve more.
fn headers(src: &str) -> usize {
    let count = memchr::memmem::find_iter(src.as_bytes(), b"[[object]]").count();
    count.min(src.len() / 64)
}

/// The offset of the first line that is exactly `[[object]]` in the
/// second half of `src`, if `src` is long enough to be read in pieces.
pub(super) fn second_half_header(src: &str) -> Option<usize> {
    if src.len() < PIECES_FROM {
        return None;
    }
    header_line_from(src, src.len() / 2)
}

/// The offset of the first line that is exactly `[[object]]` at or after
/// byte `from` of `src` (`from` need not be a character boundary); `None`
/// when there is none.
pub(super) fn header_line_from(src: &str, from: usize) -> Option<usize> {
    const HEADER: &str = "[[object]]";
    let is_header = |at: usize| {
        (at == 0 || src.as_bytes()[at - 1] == b'\n')
            && matches!(
                &src.as_bytes()[at + HEADER.len()..],
                [] | [b'\n', ..] | [b'\r', b'\n', ..]
            )
    };
    // `from`, or the first character boundary after it.
    let from = (from..=src.len()).find(|&m| src.is_char_boundary(m))?;
    src[from..]
        .match_indices(HEADER)
        .map(|(at, _)| from + at)
        .find(|&at| is_header(at))
}

/// 1-based line and column of byte offset `at` in `src`.
pub(super) fn line_column(src: &str, at: usize) -> (usize, usize) {
    let at = at.min(src.len());
    let before = &src[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}
