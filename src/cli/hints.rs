//! Value parsers that also name the values a shell should complete: the
//! text is still read by the option's own parser (so `101h` is a mode even
//! though `0x101` is what completes), and clap_complete offers the values
//! this module lists, each with a short description.

use std::ffi::OsStr;

use clap::builder::{PossibleValue, StringValueParser, TypedValueParser};
use clap::{Arg, Command};

use vesaray::vesa::{VesaMode, MODES};

/// A parser `parse` with the completions `values`.
#[derive(Clone)]
pub struct Hinted<T> {
    parse: fn(&str) -> Result<T, String>,
    values: Vec<PossibleValue>,
}

impl<T: Clone + Send + Sync + 'static> TypedValueParser for Hinted<T> {
    type Value = T;

    fn parse_ref(&self, cmd: &Command, arg: Option<&Arg>, value: &OsStr) -> Result<T, clap::Error> {
        let parse = self.parse;
        StringValueParser::new()
            .try_map(move |s| parse(&s))
            .parse_ref(cmd, arg, value)
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(self.values.iter().cloned()))
    }
}

/// `parse`, completing `values` (value, description).
pub fn hinted<T>(parse: fn(&str) -> Result<T, String>, values: &[(&str, &str)]) -> Hinted<T> {
    Hinted {
        parse,
        values: values
            .iter()
            .map(|(v, help)| PossibleValue::new(v.to_string()).help(help.to_string()))
            .collect(),
    }
}

/// The modes of the table that `keep` keeps, as `0x101` with their
/// resolution and colours.
fn modes<T>(parse: fn(&str) -> Result<T, String>, keep: fn(&VesaMode) -> bool) -> Hinted<T> {
    Hinted {
        parse,
        values: MODES
            .iter()
            .filter(|m| keep(m))
            .map(|m| {
                PossibleValue::new(format!("{:#x}", m.number)).help(format!(
                    "{}x{}, {} colours",
                    m.width,
                    m.height,
                    m.colors()
                ))
            })
            .collect(),
    }
}

/// `--mode` of the commands that run RAY: its 256-colour modes.
pub fn ray_mode() -> Hinted<u16> {
    modes(super::args::parse_mode, |m| m.colors() == 256)
}

/// `--mode` of `testcard`: every mode of the table.
pub fn any_mode(parse: fn(&str) -> Result<u16, String>) -> Hinted<u16> {
    modes(parse, |_| true)
}

/// The values of `--speed`.
pub const SPEEDS: &[(&str, &str)] = &[
    ("instant", "no waiting"),
    ("486dx33", "a 486DX-33, the article's machine"),
    ("486sx25", "a 486SX-25 (no FPU)"),
    ("2x", "twice the 486DX-33"),
    ("20x", "20 times the 486DX-33"),
    ("100x", "100 times the 486DX-33"),
];

/// The values of `--scale`.
pub const SCALES: &[(&str, &str)] = &[
    ("fit", "the largest whole factor the display holds"),
    ("1", "one window pixel per screen pixel"),
    ("2", "doubled"),
    ("3", "tripled"),
    ("4", "four times"),
];

/// The values of `replay --at`.
pub const MOMENTS: &[(&str, &str)] = &[
    ("picture", "the finished picture, before the palette bands"),
    ("palette", "the palette bands"),
    ("row:", "after screen row N (row:N)"),
    ("call:", "after the call on line N of --log (call:N)"),
];
