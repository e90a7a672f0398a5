//! Text from a file, made safe to quote in a one-line error message.
//!
//! A message that quotes a key or a value as the file holds it could be
//! broken over lines by a newline, send a terminal escape sequence, or be
//! 100 KB long. [`quote`] makes one piece of text safe to quote;
//! [`sanitize`] does it for a message another crate made (`toml`'s and
//! serde's quote keys and values).

/// Quoted text is cut after this many characters, and `…` marks the cut.
pub const MAX_QUOTED_CHARS: usize = 60;

/// A whole message is cut after this many characters.
pub const MAX_MESSAGE_CHARS: usize = 400;

/// The mark of text cut short.
const ELLIPSIS: char = '…';

/// `text` to quote in a message: its first [`MAX_QUOTED_CHARS`]
/// characters (then `…` if there were more), with control and other
/// non-printing characters escaped as Rust writes them (`\n`, `\u{1b}`,
/// `\u{202e}`), and `\`, `"` and `'` too, so that every escape reads one
/// way.
pub fn quote(text: &str) -> String {
    let mut chars = text.chars();
    let head: String = chars.by_ref().take(MAX_QUOTED_CHARS).collect();
    let mut out = head.escape_debug().to_string();
    if chars.next().is_some() {
        out.push(ELLIPSIS);
    }
    out
}

/// A file name is cut after this many characters (Linux's `PATH_MAX`):
/// longer names cannot be opened, but a message may still echo one.
pub const MAX_PATH_CHARS: usize = 4096;

/// A file name (or any user string that names a file) to show in a
/// message: escaped as [`quote`] escapes text, so a control character,
/// an escape sequence or a line break in a name cannot reach the terminal,
/// each byte that is not UTF-8 written `\xNN`, quotes left as they are
/// (the name stands alone in the message), cut only after
/// [`MAX_PATH_CHARS`].
pub fn quote_path(path: &std::path::Path) -> String {
    let mut out = String::new();
    let mut shown = 0;
    for chunk in path_bytes(path).utf8_chunks() {
        for c in chunk.valid().chars() {
            if shown == MAX_PATH_CHARS {
                out.push(ELLIPSIS);
                return out;
            }
            match c {
                '"' | '\'' => out.push(c),
                _ => out.extend(c.escape_debug()),
            }
            shown += 1;
        }
        for b in chunk.invalid() {
            out.push_str(&format!("\\x{b:02x}"));
            shown += 1;
        }
    }
    out
}

/// The bytes of a file name as the system holds them.
#[cfg(unix)]
fn path_bytes(path: &std::path::Path) -> std::borrow::Cow<'_, [u8]> {
    use std::os::unix::ffi::OsStrExt;
    std::borrow::Cow::Borrowed(path.as_os_str().as_bytes())
}

/// The bytes of a file name as the system holds them (as UTF-8 where
/// names are not bytes).
#[cfg(not(unix))]
fn path_bytes(path: &std::path::Path) -> std::borrow::Cow<'_, [u8]> {
    std::borrow::Cow::Owned(path.to_string_lossy().into_owned().into_bytes())
}

/// Whether `c` is written as is in a sanitized message.
fn printable(c: char) -> bool {
    matches!(c, '\\' | '"' | '\'') || c.escape_debug().len() == 1
}

/// A message from another crate, made one safe line: its lines joined
/// by `: `, every control or other non-printing character escaped (as
/// [`quote`] does; `\`, `"` and `'` are left alone, as the message may
/// already have escaped its quotes), each piece between backticks or
/// double quotes longer than [`MAX_QUOTED_CHARS`] cut with `…` (a newline
/// in such a piece is quoted text: escaped), and the whole cut at
/// [`MAX_MESSAGE_CHARS`].
pub fn sanitize(message: &str) -> String {
    let chars: Vec<char> = message.trim().chars().collect();
    let mut out = String::with_capacity(message.len().min(4 * MAX_MESSAGE_CHARS));
    let mut shown = 0;
    let mut i = 0;
    while i < chars.len() && shown < MAX_MESSAGE_CHARS {
        let c = chars[i];
        let close = match c {
            '`' | '"' => closing(&chars[i + 1..], c).map(|n| i + 1 + n),
            _ => None,
        };
        match close {
            Some(end) => {
                // A quoted piece: at most MAX_QUOTED_CHARS of it.
                push(&mut out, c);
                let inner = &chars[i + 1..end];
                for &q in inner.iter().take(MAX_QUOTED_CHARS) {
                    push(&mut out, q);
                }
                if inner.len() > MAX_QUOTED_CHARS {
                    out.push(ELLIPSIS);
                }
                push(&mut out, c);
                shown += inner.len().min(MAX_QUOTED_CHARS) + 2;
                i = end + 1;
            }
            None if c == '\n' => {
                // The message's own next line.
                while out.ends_with(char::is_whitespace) {
                    out.pop();
                }
                out.push_str(": ");
                shown += 2;
                i += 1;
                while chars.get(i).is_some_and(|c| c.is_whitespace()) {
                    i += 1;
                }
            }
            None => {
                push(&mut out, c);
                shown += 1;
                i += 1;
            }
        }
    }
    if i < chars.len() {
        out.push(ELLIPSIS);
    }
    out
}

/// Appends `c` to `out`, escaped unless [`printable`].
fn push(out: &mut String, c: char) {
    if printable(c) {
        out.push(c);
    } else {
        out.extend(c.escape_debug());
    }
}

/// The offset in `rest` of the `delimiter` that closes a quoted piece
/// (for `"`, one not escaped by a backslash), if any.
fn closing(rest: &[char], delimiter: char) -> Option<usize> {
    let mut escaped = false;
    for (n, &c) in rest.iter().enumerate() {
        if escaped {
            escaped = false;
        } else if c == '\\' && delimiter == '"' {
            escaped = true;
        } else if c == delimiter {
            return Some(n);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quote_escapes_controls_and_cuts_long_text() {
        assert_eq!(quote("sphere"), "sphere");
        assert_eq!(quote("sph\nere\u{1b}[31m"), r"sph\nere\u{1b}[31m");
        assert_eq!(quote("a\u{202e}b\"c\\"), r#"a\u{202e}b\"c\\"#);
        assert_eq!(quote("é中"), "é中");
        let long = "x".repeat(100_000);
        assert_eq!(quote(&long), format!("{}…", "x".repeat(60)));
        assert_eq!(quote(&"x".repeat(60)), "x".repeat(60));
    }

    #[test]
    fn quote_path_escapes_controls_and_bytes_that_are_not_utf8() {
        use std::os::unix::ffi::OsStrExt;
        let p = |b: &[u8]| quote_path(std::path::Path::new(std::ffi::OsStr::from_bytes(b)));
        assert_eq!(p(b"scenes/it's \"a\".toml"), "scenes/it's \"a\".toml");
        assert_eq!(p(b"\xff.tga"), r"\xff.tga");
        assert_eq!(p(b"a\x1b]0;t\x07\rb\\"), r"a\u{1b}]0;t\u{7}\rb\\");
        assert_eq!(p("é中".as_bytes()), "é中");
        let long = vec![b'x'; 10_000];
        assert_eq!(p(&long), format!("{}…", "x".repeat(MAX_PATH_CHARS)));
    }

    #[test]
    fn sanitize_keeps_short_messages_and_shortens_quoted_pieces() {
        let m = "unknown field `zoom`, expected one of `camera`, `ambient`";
        assert_eq!(sanitize(m), m);
        assert_eq!(
            sanitize("invalid type: string \"a\\\"b\", expected a number"),
            "invalid type: string \"a\\\"b\", expected a number"
        );
        let long = "y".repeat(100_000);
        assert_eq!(
            sanitize(&format!(
                "invalid type: string \"{long}\", expected a number"
            )),
            format!(
                "invalid type: string \"{}…\", expected a number",
                "y".repeat(60)
            )
        );
        assert_eq!(
            sanitize("unknown field `a\u{1b}[31m\nb`"),
            r"unknown field `a\u{1b}[31m\nb`"
        );
        assert_eq!(
            sanitize("invalid string\n  expected `\"`\n"),
            "invalid string: expected `\"`"
        );
        // Unquoted and unclosed text is cut as a whole.
        let s = sanitize(&format!("text {long}"));
        assert_eq!(s.chars().count(), MAX_MESSAGE_CHARS + 1);
        assert!(s.ends_with('…'));
        let s = sanitize(&format!("`{long}"));
        assert_eq!(s.chars().count(), MAX_MESSAGE_CHARS + 1);
        // Many quoted pieces: still bounded.
        let many = format!("`{}` ", "z".repeat(70)).repeat(1000);
        assert!(sanitize(&many).chars().count() < MAX_MESSAGE_CHARS + 100);
    }
}
