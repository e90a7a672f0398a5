//! Recordings of a run: every call RAY makes to its VESA layer, in order,
//! with the bytes, so a run can be played back without tracing.
//!
//! # Format (version 1)
//!
//! A binary file, all integers little-endian:
//!
//! | bytes | what |
//! |---|---|
//! | 8 | magic `VESAREC` followed by `1Ah` |
//! | 2 | format version, `1` |
//! | 4 | the card's video memory in KiB |
//! | 4 | the card's window granularity in KiB |
//! | ... | records, each a tag byte and its payload |
//!
//! | tag | record | payload |
//! |---|---|---|
//! | `01h` | `VESA_SetMode` | mode `u16`, width `u16`, height `u16` |
//! | `02h` | `VESA_LoadBlackPalette` | none |
//! | `03h` | `VESA_LoadBWPalette` | none |
//! | `04h` | `VESA_LoadColor` | index `u8`, R, G, B as `i32` |
//! | `05h` | `VESA_ActivatePalette` | none |
//! | `06h` | `VESA_WritePixel` | x `u16`, y `u16`, count `u32`, then count bytes |
//! | `07h` | `Beep` | none |
//! | `08h` | the key wait (`getchar`) | none |
//! | `09h` | `VESA_ShowPalette` | none |
//! | `0Ah` | `VESA_Close` | none |
//! | `0Bh` | the cost of the next row | count `u8` (14), then count `u64`s: the fields of [`Work`] in declaration order |
//! | `0Ch` | a speed change made with the keys (from the next record on) | kind `u8` (0 instant, 1 486DX-33, 2 486SX-25, 3 N times the DX), N as `f64` |
//! | `0Dh` | the run was cut short (Esc or SIGINT): the last record | none |
//! | `FFh` | end of the run | `Colors used` as `u32` |
//!
//! A file ends after the `FFh` or the `0Dh` record; anything after it is
//! an error, and so is a file that stops inside a record or has no end
//! record. A cut recording holds every record up to the last complete
//! row, and may stop anywhere a run can (even before the mode set).
//! Readers of version 1 refuse other versions; those before `0Ch` and
//! `0Dh` were added refuse these records by their tag.
//!
//! # Reading
//!
//! A [`RecordReader`] reads a recording one record at a time from a
//! buffered file, so replaying holds the card and a constant, never the
//! file. It refuses, when it reads it and before it is played, every
//! record no run of RAY can make, with the file and the byte offset of
//! the record:
//!
//! - the first record is the one mode set (`VESA_SetMode` is called once),
//!   of a mode of the table ([`crate::vesa::MODES`]) at its own size
//!   (no zero sizes), that the recorded card can set;
//! - a row lies on the screen of that mode (`x + count <= width`,
//!   `y < height`), and there are at most `height` rows;
//! - a cost record is followed by its row, and counts no more than a row
//!   of the mode can ([`max_row_work`]);
//! - at most one `Beep`, two key waits and one `VESA_ShowPalette`;
//!   `VESA_Close` once, followed by the end record only; `Colors used` is
//!   1 to 255.
//!
//! # The bound on paced time
//!
//! A replay paced by the cost model (`--speed`) sleeps for the estimate
//! of the cost records of the rows it traces: at most one per row, at
//! most `height` rows, each at most [`max_row_work`] of the mode's width.
//! [`max_paced_seconds`] is that bound; for the largest mode (107h,
//! 1280x1024) it is about 22 years of a 486DX-33 and 1,400 years of a
//! 486SX-25 (the counters allowed per pixel, [`MAX_WORK_PER_PIXEL`], are
//! six times those of a 10,000-sphere scene with ten lights, which itself
//! needs 40 minutes of a 486DX-33 per row). Escape stops a replay at any
//! time.

use crate::scene::quote::quote_path;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use crate::live::cost::{CostModel, Work, WorkSlot};
use crate::live::pace::Speed;
use crate::live::play::SpeedSlot;
use crate::ray::{Call, CallSink, RayScreen, RaySvga, SetModeError, Tapped};
use crate::run::output::{OutputError, PendingFile};
use crate::vesa::{CardConfig, VesaMode};

mod reader;
mod replay;
mod rules;
mod writer;
pub use reader::*;
pub use replay::*;
use rules::*;
pub use writer::*;

/// The magic bytes at the start of a recording.
pub const MAGIC: [u8; 8] = *b"VESAREC\x1a";
/// The format version this module writes and reads.
pub const VERSION: u16 = 1;

/// The most floating-point operations of each kind, and associative
/// palette cells, a cost record may count per pixel of the mode's width:
/// 2^24. A 10,000-sphere scene with ten lights counts 2.8 million
/// additions per pixel, its heaviest kind.
pub const MAX_WORK_PER_PIXEL: u64 = 1 << 24;

/// The most `VESA_LoadColor` calls of the palette a cost record may count:
/// a run allocates at most 255 colours.
pub const MAX_PALETTE_LOADS: u64 = 255;

/// The most palette activations a cost record may count: the palette
/// activates at every tenth colour it allocates, 26 times in a run.
pub const MAX_ACTIVATIONS: u64 = 26;

/// The most work a cost record of a row of a mode `width` pixels wide may
/// count, counter by counter: `width` pixels and video memory bytes,
/// [`MAX_WORK_PER_PIXEL`] times `width` operations of each kind and
/// palette cells, [`MAX_PALETTE_LOADS`] loads and [`MAX_ACTIVATIONS`]
/// activations.
pub fn max_row_work(width: u16) -> Work {
    let px = u64::from(width);
    let ops = px * MAX_WORK_PER_PIXEL;
    Work {
        pixels: px,
        add: ops,
        mul: ops,
        div: ops,
        sqrt: ops,
        pow: ops,
        cmp: ops,
        neg: ops,
        to_int: ops,
        from_int: ops,
        palette_cells: ops,
        palette_loads: MAX_PALETTE_LOADS,
        activations: MAX_ACTIVATIONS,
        vram_bytes: px,
    }
}

/// The most time, in seconds of `model`, that the cost records of a valid
/// recording in a mode of `width` x `height` can add up to: `height` rows
/// of [`max_row_work`]. A replay paced at `--speed Nx` sleeps at most
/// this over N.
pub fn max_paced_seconds(model: &CostModel, width: u16, height: u16) -> f64 {
    f64::from(height) * model.seconds(&max_row_work(width))
}

/// The names of the counters of a cost record, in field order.
const COUNTERS: [&str; Work::FIELDS] = [
    "pixels",
    "additions",
    "multiplications",
    "divisions",
    "square roots",
    "pow calls",
    "comparisons",
    "negations",
    "float-to-int conversions",
    "int-to-float conversions",
    "palette cells",
    "palette loads",
    "palette activations",
    "video memory bytes",
];

/// One record of a recording: a call of RAY's, or what the calls
/// alone do not say.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// A call to RAYSVGA (records 01h-0Ah).
    Call(Call),
    /// The measured work of the next row (for pacing a replay).
    Cost(Work),
    /// The speed the run was shown at from here on (a speed key).
    Speed(Speed),
    /// The run was cut short (Esc or SIGINT): the last record.
    Cut,
    /// The end of the run, with `Colors used`.
    End(u32),
}

/// The kind byte and factor of a speed record.
fn speed_code(speed: Speed) -> (u8, f64) {
    match speed {
        Speed::Instant => (0, 0.0),
        Speed::Dx33 => (1, 1.0),
        Speed::Sx25 => (2, 1.0),
        Speed::Times(n) => (3, n),
    }
}

/// The speed of a speed record's kind and factor, if valid.
fn speed_of(kind: u8, factor: f64) -> Option<Speed> {
    match kind {
        0 => Some(Speed::Instant),
        1 => Some(Speed::Dx33),
        2 => Some(Speed::Sx25),
        3 => format!("{factor}x").parse().ok(),
        _ => None,
    }
}

/// The name of the record with tag `tag` in messages.
fn record_name(tag: u8) -> &'static str {
    match tag {
        0x01 => "mode set (01h)",
        0x02 => "black palette (02h)",
        0x03 => "grey palette (03h)",
        0x04 => "palette load (04h)",
        0x05 => "palette activation (05h)",
        0x06 => "row (06h)",
        0x07 => "beep (07h)",
        0x08 => "key wait (08h)",
        0x09 => "palette display (09h)",
        0x0A => "close (0Ah)",
        0x0B => "cost (0Bh)",
        0x0C => "speed (0Ch)",
        0x0D => "cut short (0Dh)",
        0xFF => "end (FFh)",
        _ => "unknown",
    }
}

/// What is wrong with a recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be read.
    #[error("{}: {source}", quote_path(path))]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: io::Error,
    },
    /// The file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Not a recording.
    #[error(
        "{}: byte 0: not a vesaray recording (no `VESAREC` header)",
        quote_path(path)
    )]
    Magic {
        /// The file.
        path: PathBuf,
    },
    /// A version this program does not read.
    #[error(
        "{}: byte 8: recording format version {version}; this vesaray reads version {VERSION}",
        quote_path(path)
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// The version found.
        version: u16,
    },
    /// A malformed or impossible record.
    #[error("{}: byte {offset}: {what}", quote_path(path))]
    Malformed {
        /// The file.
        path: PathBuf,
        /// Where the record starts.
        offset: u64,
        /// What was wrong.
        what: String,
    },
    /// A mode set the recorded card cannot make.
    #[error("{}: byte {offset}: {source}", quote_path(path))]
    SetMode {
        /// The file.
        path: PathBuf,
        /// Where the mode set record starts.
        offset: u64,
        /// Why the mode cannot be set.
        #[source]
        source: SetModeError,
    },
}

impl RecordError {
    /// Whether the error is bad input (exit 2) rather than a failure to
    /// read or write (exit 1).
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, RecordError::Io { .. } | RecordError::Output(_))
    }
}

/// A recording read whole into memory (small recordings and tests; a
/// replay streams with [`RecordReader`] instead).
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The card the run used.
    pub card: CardConfig,
    /// The records, the end record included.
    pub events: Vec<Event>,
}

impl Recording {
    /// `Colors used` of the end record.
    pub fn colors_used(&self) -> Option<u32> {
        self.events.iter().rev().find_map(|e| match e {
            Event::End(n) => Some(*n),
            _ => None,
        })
    }

    /// The number of rows written while tracing (before the first wait,
    /// palette display or close).
    pub fn traced_rows(&self) -> usize {
        self.events
            .iter()
            .take_while(|e| {
                !matches!(
                    e,
                    Event::Call(Call::WaitKey)
                        | Event::Call(Call::ShowPalette)
                        | Event::Call(Call::Close)
                )
            })
            .filter(|e| matches!(e, Event::Call(Call::Row { .. })))
            .count()
    }

    /// Encodes the recording.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = header(self.card);
        for e in &self.events {
            encode(e, &mut out);
        }
        out
    }

    /// Reads a recording file whole (checked as [`RecordReader`] does).
    pub fn load(path: &Path) -> Result<Recording, RecordError> {
        RecordReader::open(path)?.collect_all()
    }

    /// Decodes a recording (`path` names it in errors).
    pub fn parse(bytes: &[u8], path: &Path) -> Result<Recording, RecordError> {
        RecordReader::new(bytes, path)?.collect_all()
    }
}

/// What a whole recording holds, found by reading it through once
/// ([`RecordReader::summarize`]): what a window needs before the replay.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Summary {
    /// The card the run used.
    pub card: CardConfig,
    /// The mode set.
    pub mode: u16,
    /// Its width.
    pub width: u16,
    /// Its height.
    pub height: u16,
    /// The rows written while tracing (as [`Recording::traced_rows`]).
    pub traced_rows: u32,
    /// The sum of the cost records.
    pub work: Work,
    /// `Colors used` of the end record (0 when cut short).
    pub colors_used: u32,
    /// The run was cut short (Esc or SIGINT).
    pub cut_short: bool,
}

#[cfg(test)]
pub(crate) mod tests;
