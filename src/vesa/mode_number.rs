//! Mode numbers as people write them: the one parser of every command's
//! `--mode` and of a scene file's `mode`.
//!
//! The VESA BIOS Extension documents (and the article) write mode numbers
//! in hexadecimal with an `h` suffix, `101h`; C writes `0x101`; `257` is
//! the same number in decimal. All three are accepted. A bare `101` is
//! decimal 101 (65h), which is no VESA mode; since it is almost always
//! `101h` without its `h`, it is refused with that suggestion and the
//! list of modes, rather than read either way silently.

use super::modes::{VesaMode, MODES};

/// Why a text is not a mode number of the table.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ModeNumberError {
    /// Not a number in any of the three notations.
    #[error("`{}` is not a mode number: write it as 0x101, 101h or 257 (the modes: {})", shown(.0), mode_list())]
    NotANumber(String),
    /// Decimal digits that are no mode, but are one read as hexadecimal.
    #[error("`{text}` is decimal {value} ({value:#x}), not a VESA mode; did you mean {meant:#x} ({meant:X}h)? (the modes: {})", mode_list())]
    Decimal {
        /// The text as given.
        text: String,
        /// Its decimal value.
        value: u32,
        /// The mode its digits name in hexadecimal.
        meant: u16,
    },
    /// A number, but not a mode of the table.
    #[error("`{}` is {value:#x}, not a VESA mode (the modes: {})", shown(.text), mode_list())]
    NotVesa {
        /// The text as given.
        text: String,
        /// Its value.
        value: u32,
    },
}

/// The modes of the table, for messages, short: `0x100 640x400, ...;
/// 0x102, 0x104, 0x106: 16 colours`.
pub fn mode_list() -> String {
    let packed: Vec<String> = MODES
        .iter()
        .filter(|m| m.colors() == 256)
        .map(|m| format!("{:#x} {}x{}", m.number, m.width, m.height))
        .collect();
    let planar: Vec<String> = MODES
        .iter()
        .filter(|m| m.colors() != 256)
        .map(|m| format!("{:#x}", m.number))
        .collect();
    format!("{}; {}: 16 colours", packed.join(", "), planar.join(", "))
}

/// `text` for a message: at most 24 characters, escaped.
fn shown(text: &str) -> String {
    let head: String = text.chars().take(24).collect();
    let mut s = head.escape_debug().to_string();
    if text.chars().count() > 24 {
        s.push_str("...");
    }
    s
}

/// The value of `text` in the notation it is written in, and whether it
/// was bare decimal digits.
fn value_of(text: &str) -> Option<(u32, bool)> {
    let hex = |digits: &str| {
        (!digits.is_empty() && digits.bytes().all(|b| b.is_ascii_hexdigit()))
            .then(|| u32::from_str_radix(digits, 16).ok())
            .flatten()
    };
    if let Some(digits) = text.strip_prefix("0x").or_else(|| text.strip_prefix("0X")) {
        return hex(digits).map(|v| (v, false));
    }
    if let Some(digits) = text.strip_suffix('h').or_else(|| text.strip_suffix('H')) {
        return hex(digits).map(|v| (v, false));
    }
    if !text.is_empty() && text.bytes().all(|b| b.is_ascii_digit()) {
        return text.parse::<u32>().ok().map(|v| (v, true));
    }
    None
}

/// The mode `text` names: `0x101`, `101h`, `101H` or `257` (spaces
/// around it ignored), any mode of the table ([`MODES`]).
pub fn parse_mode_number(text: &str) -> Result<VesaMode, ModeNumberError> {
    let t = text.trim();
    let (value, decimal) = value_of(t).ok_or_else(|| ModeNumberError::NotANumber(t.into()))?;
    let in_table = |v: u32| MODES.iter().copied().find(|m| u32::from(m.number) == v);
    if let Some(mode) = in_table(value) {
        return Ok(mode);
    }
    if decimal {
        if let Some(meant) = u32::from_str_radix(t, 16).ok().and_then(in_table) {
            return Err(ModeNumberError::Decimal {
                text: t.into(),
                value,
                meant: meant.number,
            });
        }
    }
    Err(ModeNumberError::NotVesa {
        text: t.into(),
        value,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_three_notations_name_one_mode() {
        for text in ["0x101", "0X101", "101h", "101H", "257", " 101h "] {
            assert_eq!(
                parse_mode_number(text).map(|m| m.number),
                Ok(0x101),
                "{text}"
            );
        }
        assert_eq!(parse_mode_number("107h").map(|m| m.number), Ok(0x107));
        assert_eq!(parse_mode_number("0x102").map(|m| m.number), Ok(0x102));
    }

    #[test]
    fn bare_hex_digits_are_refused_with_the_mode_meant() {
        let e = parse_mode_number("101").unwrap_err();
        assert_eq!(
            e,
            ModeNumberError::Decimal {
                text: "101".into(),
                value: 101,
                meant: 0x101
            }
        );
        let message = e.to_string();
        assert!(message.contains("did you mean 0x101 (101h)?"), "{message}");
        assert!(
            message.contains("0x107 1280x1024; 0x102, 0x104, 0x106: 16 colours"),
            "{message}"
        );
        assert!(message.len() < 200, "{message}");
    }

    #[test]
    fn other_numbers_and_words_are_refused() {
        assert!(matches!(
            parse_mode_number("0x108"),
            Err(ModeNumberError::NotVesa { value: 0x108, .. })
        ));
        assert!(matches!(
            parse_mode_number("99"),
            Err(ModeNumberError::NotVesa { value: 99, .. })
        ));
        for text in ["", "h", "0x", "1.0", "-257", "vga", "0x1_01"] {
            assert!(
                matches!(parse_mode_number(text), Err(ModeNumberError::NotANumber(_))),
                "{text}"
            );
        }
    }
}
