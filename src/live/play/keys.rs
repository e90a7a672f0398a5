//! The keys of the live window, as an emulator has them: a few control
//! keys ([`Input`]), each doing its own thing at any time, and every other
//! key, Space included, being "a key" that ends a key wait. The one key
//! table ([`KEY_TABLE`]) is what `play --help` and the README print.

/// What the user did, as a [`Display`](super::Display) reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// Esc, or the window was closed: stop now.
    Quit,
    /// P or Pause: pause or resume (outside the key waits too).
    Pause,
    /// F5: save the current screen as PNG into the capture folder.
    Save,
    /// F11 or `-`: one step slower ([`Speed::slower`](crate::live::pace::Speed::slower)).
    Slower,
    /// F12 or `+`: one step faster ([`Speed::faster`](crate::live::pace::Speed::faster)).
    Faster,
    /// A seek of a replay (Right, Left, Page Down, End, T; the replay does
    /// not carry them out yet, so they are not in [`KEY_TABLE`]).
    Seek(Seek),
    /// Any other key, Space included (ends a key wait).
    Key,
}

/// Where a replay in the window jumps to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seek {
    /// Right arrow: the end of the next block of rows.
    NextRows,
    /// Left arrow: the end of the previous block of rows.
    PreviousRows,
    /// Page Down: the next palette activation.
    NextActivation,
    /// End: the finished picture.
    End,
    /// T: the text screen after `VESA_Close`.
    Text,
}

/// The keys, as the table of `play --help` and the README gives them:
/// (keys, what they do).
pub const KEY_TABLE: [(&str, &str); 6] = [
    ("any other key", "goes on at a key wait (Space included)"),
    ("P, Pause", "pauses and resumes"),
    ("F11, -", "slower: 486sx25, 486dx33, 2x, 4x, 10x, instant"),
    ("F12, +", "faster, through the same steps"),
    ("F5", "saves the screen as PNG into --capture-dir"),
    ("Esc", "quits (a recording is kept, marked cut short)"),
];

/// [`KEY_TABLE`] as aligned lines of text (the end of `play --help`).
pub fn key_table_text() -> String {
    let width = KEY_TABLE.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
    let mut text = String::from("Keys in the window:\n");
    for (keys, what) in KEY_TABLE {
        text.push_str(&format!("  {keys:<width$}  {what}\n"));
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_key_table_lists_every_control_key() {
        let text = key_table_text();
        for key in ["Space", "P, Pause", "F11", "F12", "F5", "Esc"] {
            assert!(text.contains(key), "{key} missing in\n{text}");
        }
        assert_eq!(text.lines().count(), KEY_TABLE.len() + 1);
    }
}
