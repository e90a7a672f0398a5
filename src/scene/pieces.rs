//! The parallel reader of large scene files: the file cut into pieces at object boundaries, read on all cores.

use super::*;

/// Files from this size on are read in pieces (about 150 objects).
const PIECES_FROM: usize = 32 * 1024;

/// [`FileScene`] of a long file, read by `toml` in three pieces, the
/// last on a thread of its own: the text before the first line
/// `[[object]]`, and from there two halves that begin at such a line;
/// `None` when the file is short, has no two such lines, or a piece does
/// not read as what it must be.
///
/// This is the whole file's meaning: a piece that reads as a whole
/// document ends between two expressions, and TOML reads left to right,
/// so the line after it is a real `[[object]]` header in the whole file
/// too (a line in a multi-line string or array would leave the piece
/// before it unfinished). The first piece has no `object` key at all
/// (checked), so that header opens the array of tables `object`; the
/// others, from such a header on, hold nothing but more of its tables
/// (`deny_unknown_fields`), and appending a table with each header is
/// what they mean in the whole file. Their spans are relative to their
/// piece, which is why a scene read this way is used only if it has no
/// error.
pub(super) fn read_in_pieces(src: &str) -> Option<FileScene> {
    const HEADER: &str = "[[object]]";
    if src.len() < PIECES_FROM {
        return None;
    }
    // Offsets of the lines that are exactly the header.
    let is_header = |at: usize| {
        (at == 0 || src.as_bytes()[at - 1] == b'\n')
            && matches!(
                &src.as_bytes()[at + HEADER.len()..],
                [] | [b'\n', ..] | [b'\r', b'\n', ..]
            )
    };
    let mut headers = src
        .match_indices(HEADER)
        .map(|(at, _)| at)
        .filter(|&at| is_header(at));
    let first = headers.next()?;
    let middle = first + (src.len() - first) / 2;
    let second = headers.find(|&at| at >= middle)?;
    let (head, objects) = src.split_at(first);
    let (one, two) = objects.split_at(second - first);
    let (head, one, two) = std::thread::scope(|s| {
        let two = s.spawn(|| toml::from_str::<FileObjects>(two).ok());
        let head = toml::from_str::<FileScene>(head).ok();
        let one = toml::from_str::<FileObjects>(one).ok();
        (head, one, two.join().ok().flatten())
    });
    let (mut head, one, two) = (head?, one?, two?);
    if head.object.is_some() {
        return None;
    }
    let mut all = one.object;
    all.extend(two.object);
    head.object = Some(all);
    Some(head)
}

/// 1-based line and column of byte offset `at` in `src`.
pub(super) fn line_column(src: &str, at: usize) -> (usize, usize) {
    let at = at.min(src.len());
    let before = &src[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}
