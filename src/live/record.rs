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
//! | `FFh` | end of the run | `Colors used` as `u32` |
//!
//! A file ends after the `FFh` record; anything after it is an error, and
//! so is a file that stops inside a record or has no end record. Readers
//! of version 1 refuse other versions.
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
//! 1280x1024) it is about 22 years of a 486DX-33 and 320 years of a
//! 486SX-25 (the counters allowed per pixel, [`MAX_WORK_PER_PIXEL`], are
//! six times those of a 10,000-sphere scene with ten lights, which itself
//! needs 40 minutes of a 486DX-33 per row). Escape stops a replay at any
//! time.

use std::fs::File;
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use crate::live::cost::{CostModel, Work, WorkSlot};
use crate::ray::palette::PaletteSink;
use crate::ray::{RayScreen, RaySvga, SetModeError};
use crate::run::output::{OutputError, PendingFile};
use crate::vesa::{CardConfig, VesaMode};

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

/// One record of a recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Event {
    /// `VESA_SetMode(mode, width, height)`.
    SetMode {
        /// The mode number.
        mode: u16,
        /// `GetMaxX`.
        width: u16,
        /// `GetMaxY`.
        height: u16,
    },
    /// `VESA_LoadBlackPalette()`.
    LoadBlackPalette,
    /// `VESA_LoadBWPalette()`.
    LoadBwPalette,
    /// `VESA_LoadColor(index, r, g, b)`.
    LoadColor(u8, i32, i32, i32),
    /// `VESA_ActivatePalette()`.
    Activate,
    /// `VESA_WritePixel(x, y, n, bytes)`.
    Row {
        /// First column.
        x: u16,
        /// Screen row.
        y: u16,
        /// The bytes written.
        bytes: Vec<u8>,
    },
    /// `Beep()`.
    Beep,
    /// A wait for a key.
    WaitKey,
    /// `VESA_ShowPalette()`.
    ShowPalette,
    /// `VESA_Close()`.
    Close,
    /// The measured work of the next row (for pacing a replay).
    Cost(Work),
    /// The end of the run, with `Colors used`.
    End(u32),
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
        0xFF => "end (FFh)",
        _ => "unknown",
    }
}

/// What is wrong with a recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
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
    #[error("{}: byte 0: not a vesaray recording (no `VESAREC` header)", path.display())]
    Magic {
        /// The file.
        path: PathBuf,
    },
    /// A version this program does not read.
    #[error("{}: byte 8: recording format version {version}; this vesaray reads version {VERSION}", path.display())]
    Version {
        /// The file.
        path: PathBuf,
        /// The version found.
        version: u16,
    },
    /// A malformed or impossible record.
    #[error("{}: byte {offset}: {what}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// Where the record starts.
        offset: u64,
        /// What was wrong.
        what: String,
    },
    /// A mode set the recorded card cannot make.
    #[error("{}: byte {offset}: {source}", path.display())]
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
#[derive(Debug, Clone, PartialEq, Eq)]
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
            .take_while(|e| !matches!(e, Event::WaitKey | Event::ShowPalette | Event::Close))
            .filter(|e| matches!(e, Event::Row { .. }))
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
    /// `Colors used` of the end record.
    pub colors_used: u32,
}

/// Why a record breaks the rules (see the module documentation).
enum Broken {
    /// Said in words.
    What(String),
    /// The card cannot set the mode.
    SetMode(SetModeError),
}

impl From<String> for Broken {
    fn from(s: String) -> Broken {
        Broken::What(s)
    }
}

/// The mode a recording sets, and where.
#[derive(Debug, Clone, Copy)]
struct ModeSet {
    mode: u16,
    width: u16,
    height: u16,
    at: u64,
}

/// The rules a recording of a run of RAY follows, and how far it is.
#[derive(Debug)]
struct Rules {
    card: CardConfig,
    mode: Option<ModeSet>,
    rows: u32,
    cost_at: Option<u64>,
    beeps: u32,
    waits: u32,
    palette_shown: bool,
    closed_at: Option<u64>,
}

impl Rules {
    fn new(card: CardConfig) -> Rules {
        Rules {
            card,
            mode: None,
            rows: 0,
            cost_at: None,
            beeps: 0,
            waits: 0,
            palette_shown: false,
            closed_at: None,
        }
    }

    /// Checks that a record with `tag` may come next, and counts it.
    fn next(&mut self, tag: u8) -> Result<(), String> {
        let name = record_name(tag);
        if let Some(at) = self.cost_at.take() {
            if tag != 0x06 {
                return Err(format!(
                    "the cost record at byte {at} is followed by a {name} record, not by its row"
                ));
            }
        }
        if let Some(m) = self.mode {
            if tag == 0x01 {
                return Err(format!(
                    "a second mode set (the recording sets its mode at byte {}; RAY sets one)",
                    m.at
                ));
            }
        } else if tag != 0x01 {
            return Err(format!(
                "a {name} record before the mode set: a recording begins with VESA_SetMode"
            ));
        }
        if let Some(at) = self.closed_at {
            if tag != 0xFF {
                return Err(format!(
                    "a {name} record after VESA_Close (byte {at}): only the end record may follow it"
                ));
            }
        }
        match tag {
            0x07 => {
                self.beeps += 1;
                if self.beeps > 1 {
                    return Err("a second beep (RAY beeps once)".into());
                }
            }
            0x08 => {
                self.waits += 1;
                if self.waits > 2 {
                    return Err("a third key wait (RAY waits for a key twice at most)".into());
                }
            }
            0x09 => {
                if self.palette_shown {
                    return Err("a second VESA_ShowPalette (RAY shows the palette once)".into());
                }
                self.palette_shown = true;
            }
            0xFF if self.closed_at.is_none() => {
                return Err("the run ends without VESA_Close".into());
            }
            _ => {}
        }
        Ok(())
    }

    fn mode(&self) -> ModeSet {
        // `next` lets nothing but a mode set through before the mode.
        self.mode.unwrap_or(ModeSet {
            mode: 0,
            width: 0,
            height: 0,
            at: 0,
        })
    }

    fn set_mode(&mut self, at: u64, mode: u16, width: u16, height: u16) -> Result<(), Broken> {
        if width == 0 || height == 0 {
            return Err(
                format!("a mode set of zero size ({width}x{height}) for mode {mode:#x}").into(),
            );
        }
        let Some(known) = VesaMode::find(mode) else {
            return Err(format!("mode {mode:#x} is not a VESA mode (100h-107h)").into());
        };
        if (known.width, known.height) != (width, height) {
            return Err(format!(
                "a mode set of {width}x{height} for mode {mode:#x}, which is {}x{}",
                known.width, known.height
            )
            .into());
        }
        // The card the recording names, as RAY would find it.
        RaySvga::new(self.card)
            .set_mode(mode, width, height)
            .map_err(Broken::SetMode)?;
        self.mode = Some(ModeSet {
            mode,
            width,
            height,
            at,
        });
        Ok(())
    }

    /// Checks a row's place before its bytes are read.
    fn row(&mut self, x: u16, y: u16, count: u32) -> Result<(), String> {
        let m = self.mode();
        if u64::from(x) + u64::from(count) > u64::from(m.width) || y >= m.height {
            return Err(format!(
                "a row of {count} pixels at ({x}, {y}) does not fit the {}x{} screen of mode {:#x}",
                m.width, m.height, m.mode
            ));
        }
        self.rows += 1;
        if self.rows > u32::from(m.height) {
            return Err(format!(
                "more rows than the {} of mode {:#x} (RAY writes each row once)",
                m.height, m.mode
            ));
        }
        Ok(())
    }

    fn cost(&mut self, at: u64, w: &Work) -> Result<(), String> {
        let m = self.mode();
        let max = max_row_work(m.width).to_array();
        for ((v, limit), name) in w.to_array().into_iter().zip(max).zip(COUNTERS) {
            if v > limit {
                return Err(format!(
                    "a cost record of {v} {name}; a row of mode {:#x} ({} pixels) counts at most {limit}",
                    m.mode, m.width
                ));
            }
        }
        self.cost_at = Some(at);
        Ok(())
    }

    fn close(&mut self, at: u64) {
        self.closed_at = Some(at);
    }
}

/// Reads a recording one record at a time, checking each as it is read
/// (see the module documentation): the memory it holds does not grow
/// with the file.
#[derive(Debug)]
pub struct RecordReader<R> {
    input: R,
    path: PathBuf,
    card: CardConfig,
    at: u64,
    record_at: u64,
    rules: Rules,
    done: bool,
}

impl RecordReader<BufReader<File>> {
    /// Opens a recording file and reads its header.
    pub fn open(path: &Path) -> Result<Self, RecordError> {
        let file = File::open(path).map_err(|source| RecordError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        RecordReader::new(BufReader::with_capacity(1 << 16, file), path)
    }
}

impl<R: BufRead> RecordReader<R> {
    /// Reads the header of the recording `input` (`path` names it in
    /// errors).
    pub fn new(input: R, path: &Path) -> Result<Self, RecordError> {
        let mut r = RecordReader {
            input,
            path: path.to_path_buf(),
            card: CardConfig::default(),
            at: 0,
            record_at: 0,
            rules: Rules::new(CardConfig::default()),
            done: false,
        };
        let mut magic = [0u8; 8];
        if r.fill(&mut magic)? < magic.len() || magic != MAGIC {
            return Err(RecordError::Magic {
                path: r.path.clone(),
            });
        }
        let version = u16::from_le_bytes(r.exact(8, "the header")?);
        if version != VERSION {
            return Err(RecordError::Version {
                path: r.path.clone(),
                version,
            });
        }
        let vram = u32::from_le_bytes(r.exact(8, "the header")?);
        let granularity = u32::from_le_bytes(r.exact(8, "the header")?);
        r.card = CardConfig::new(vram, granularity)
            .map_err(|e| r.malformed(10, format!("the recorded card: {e}")))?;
        r.rules = Rules::new(r.card);
        Ok(r)
    }

    /// The card the run used.
    pub fn card(&self) -> CardConfig {
        self.card
    }

    /// The file, as errors name it.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The byte offset of the record [`next_event`](Self::next_event)
    /// returned last.
    pub fn record_offset(&self) -> u64 {
        self.record_at
    }

    fn malformed(&self, offset: u64, what: String) -> RecordError {
        RecordError::Malformed {
            path: self.path.clone(),
            offset,
            what,
        }
    }

    /// Reads into `buf` until it is full or the file ends; the bytes read.
    fn fill(&mut self, buf: &mut [u8]) -> Result<usize, RecordError> {
        let mut n = 0;
        while n < buf.len() {
            let available = match self.input.fill_buf() {
                Ok(b) => b,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(source) => {
                    return Err(RecordError::Io {
                        path: self.path.clone(),
                        source,
                    })
                }
            };
            if available.is_empty() {
                break;
            }
            let k = available.len().min(buf.len() - n);
            buf[n..n + k].copy_from_slice(&available[..k]);
            self.input.consume(k);
            n += k;
        }
        self.at += n as u64;
        Ok(n)
    }

    /// The next `N` bytes of the record (named `what`) that starts at
    /// `start` (the header: before byte 18).
    fn exact<const N: usize>(&mut self, start: u64, what: &str) -> Result<[u8; N], RecordError> {
        let mut buf = [0u8; N];
        self.bytes(&mut buf, start, what)?;
        Ok(buf)
    }

    fn bytes(&mut self, buf: &mut [u8], start: u64, what: &str) -> Result<(), RecordError> {
        if self.fill(buf)? < buf.len() {
            let what = if start < 18 {
                what.to_string()
            } else {
                format!("a {what} record")
            };
            return Err(self.malformed(
                start,
                format!(
                    "the recording stops inside {what} (the file ends at byte {})",
                    self.at
                ),
            ));
        }
        Ok(())
    }

    /// The next record, checked (`None` after the end record).
    pub fn next_event(&mut self) -> Result<Option<Event>, RecordError> {
        if self.done {
            return Ok(None);
        }
        let start = self.at;
        self.record_at = start;
        let mut tag = [0u8; 1];
        if self.fill(&mut tag)? == 0 {
            return Err(self.malformed(start, "the recording has no end record (FFh)".into()));
        }
        let tag = tag[0];
        let name = record_name(tag);
        if name == "unknown" {
            return Err(self.malformed(start, format!("unknown record tag {tag:02X}h")));
        }
        self.rules
            .next(tag)
            .map_err(|what| self.malformed(start, what))?;
        let broken = |r: &Self, b: Broken| match b {
            Broken::What(what) => r.malformed(start, what),
            Broken::SetMode(source) => RecordError::SetMode {
                path: r.path.clone(),
                offset: start,
                source,
            },
        };
        let e = match tag {
            0x01 => {
                let p: [u8; 6] = self.exact(start, name)?;
                let v = |i: usize| u16::from_le_bytes([p[i], p[i + 1]]);
                let (mode, width, height) = (v(0), v(2), v(4));
                self.rules
                    .set_mode(start, mode, width, height)
                    .map_err(|b| broken(self, b))?;
                Event::SetMode {
                    mode,
                    width,
                    height,
                }
            }
            0x02 => Event::LoadBlackPalette,
            0x03 => Event::LoadBwPalette,
            0x04 => {
                let p: [u8; 13] = self.exact(start, name)?;
                let v = |i: usize| i32::from_le_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]]);
                Event::LoadColor(p[0], v(1), v(5), v(9))
            }
            0x05 => Event::Activate,
            0x06 => {
                let p: [u8; 8] = self.exact(start, name)?;
                let x = u16::from_le_bytes([p[0], p[1]]);
                let y = u16::from_le_bytes([p[2], p[3]]);
                let count = u32::from_le_bytes([p[4], p[5], p[6], p[7]]);
                self.rules
                    .row(x, y, count)
                    .map_err(|what| self.malformed(start, what))?;
                // At most the mode's width: checked above.
                let mut bytes = vec![0u8; count as usize];
                self.bytes(&mut bytes, start, name)?;
                Event::Row { x, y, bytes }
            }
            0x07 => Event::Beep,
            0x08 => Event::WaitKey,
            0x09 => Event::ShowPalette,
            0x0A => {
                self.rules.close(start);
                Event::Close
            }
            0x0B => {
                let [n] = self.exact(start, name)?;
                if usize::from(n) != Work::FIELDS {
                    return Err(self.malformed(
                        start,
                        format!("a cost record has {n} counters, not {}", Work::FIELDS),
                    ));
                }
                let mut a = [0u64; Work::FIELDS];
                for v in a.iter_mut() {
                    *v = u64::from_le_bytes(self.exact(start, name)?);
                }
                let w = Work::from_array(a);
                self.rules
                    .cost(start, &w)
                    .map_err(|what| self.malformed(start, what))?;
                Event::Cost(w)
            }
            _ => {
                let n = u32::from_le_bytes(self.exact(start, name)?);
                if !(1..=255).contains(&n) {
                    return Err(self.malformed(
                        start,
                        format!("`Colors used` is {n}; RAY's palette has 1 to 255"),
                    ));
                }
                let end = self.at;
                let mut more = [0u8; 1];
                if self.fill(&mut more)? != 0 {
                    return Err(self.malformed(end, "data after the end record".into()));
                }
                self.done = true;
                Event::End(n)
            }
        };
        Ok(Some(e))
    }

    /// Reads the whole recording into memory.
    fn collect_all(mut self) -> Result<Recording, RecordError> {
        let mut events = Vec::new();
        while let Some(e) = self.next_event()? {
            events.push(e);
        }
        Ok(Recording {
            card: self.card,
            events,
        })
    }

    /// Reads the recording through, checking every record, and says what
    /// it holds. Holds one record at a time.
    pub fn summarize(mut self) -> Result<Summary, RecordError> {
        let mut tracing = true;
        let mut traced_rows = 0u32;
        let mut work = Work::default();
        let mut colors_used = 0;
        while let Some(e) = self.next_event()? {
            match e {
                Event::WaitKey | Event::ShowPalette | Event::Close => tracing = false,
                Event::Row { .. } if tracing => traced_rows += 1,
                Event::Cost(w) => work = work.plus(&w),
                Event::End(n) => colors_used = n,
                _ => {}
            }
        }
        let m = self.rules.mode();
        Ok(Summary {
            card: self.card,
            mode: m.mode,
            width: m.width,
            height: m.height,
            traced_rows,
            work,
            colors_used,
        })
    }
}

fn header(card: CardConfig) -> Vec<u8> {
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&card.vram_kib.to_le_bytes());
    out.extend_from_slice(&card.granularity_kib.to_le_bytes());
    out
}

fn encode(e: &Event, out: &mut Vec<u8>) {
    match e {
        Event::SetMode {
            mode,
            width,
            height,
        } => {
            out.push(0x01);
            for v in [mode, width, height] {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        Event::LoadBlackPalette => out.push(0x02),
        Event::LoadBwPalette => out.push(0x03),
        Event::LoadColor(i, r, g, b) => {
            out.extend_from_slice(&[0x04, *i]);
            for v in [r, g, b] {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        Event::Activate => out.push(0x05),
        Event::Row { x, y, bytes } => {
            out.push(0x06);
            out.extend_from_slice(&x.to_le_bytes());
            out.extend_from_slice(&y.to_le_bytes());
            out.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
            out.extend_from_slice(bytes);
        }
        Event::Beep => out.push(0x07),
        Event::WaitKey => out.push(0x08),
        Event::ShowPalette => out.push(0x09),
        Event::Close => out.push(0x0A),
        Event::Cost(w) => {
            out.extend_from_slice(&[0x0B, Work::FIELDS as u8]);
            for v in w.to_array() {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        Event::End(n) => {
            out.push(0xFF);
            out.extend_from_slice(&n.to_le_bytes());
        }
    }
}

/// A [`RayScreen`] that writes every call to a recording before passing it
/// on. With no file it only passes the calls on.
///
/// The cost of each row is taken from a [`WorkSlot`] (see
/// [`with_work`](Self::with_work)) and recorded before the row.
#[derive(Debug)]
pub struct Recorder<S> {
    /// The screen the calls go to.
    pub inner: S,
    out: Option<PendingFile>,
    buf: Vec<u8>,
    error: Option<io::Error>,
    work: Option<WorkSlot>,
}

impl<S> Recorder<S> {
    /// Records the calls to `inner` into `file` (or only passes them on).
    pub fn new(inner: S, file: Option<PendingFile>, card: CardConfig) -> Recorder<S> {
        let buf = if file.is_some() {
            header(card)
        } else {
            Vec::new()
        };
        Recorder {
            inner,
            out: file,
            buf,
            error: None,
            work: None,
        }
    }

    fn push(&mut self, e: &Event) {
        let Some(file) = self.out.as_mut() else {
            return;
        };
        encode(e, &mut self.buf);
        if self.buf.len() >= 1 << 16 && self.error.is_none() {
            if let Err(err) = file.write_all(&self.buf) {
                self.error = Some(err);
            }
            self.buf.clear();
        }
    }

    /// Takes the cost of each row from `slot` (peeked, not taken, when
    /// the row is written) and records it before the row.
    pub fn with_work(mut self, slot: WorkSlot) -> Self {
        self.work = Some(slot);
        self
    }

    /// Writes the end record and puts the file into place (nothing to do
    /// without a file). Returns the inner screen.
    pub fn finish(mut self, colors_used: u32) -> Result<S, RecordError> {
        self.push(&Event::End(colors_used));
        if let Some(mut file) = self.out.take() {
            let write = match self.error.take() {
                Some(e) => Err(e),
                None => file.write_all(&self.buf),
            };
            if let Err(e) = write {
                return Err(file.error(e).into());
            }
            file.commit()?;
        }
        Ok(self.inner)
    }
}

impl<S: PaletteSink> PaletteSink for Recorder<S> {
    fn load_color(&mut self, index: u8, r: i32, g: i32, b: i32) {
        self.push(&Event::LoadColor(index, r, g, b));
        self.inner.load_color(index, r, g, b);
    }
    fn activate_palette(&mut self) {
        self.push(&Event::Activate);
        self.inner.activate_palette();
    }
}

impl<S: RayScreen> RayScreen for Recorder<S> {
    fn set_mode(&mut self, mode: u16, width: u16, height: u16) -> Result<(), SetModeError> {
        self.push(&Event::SetMode {
            mode,
            width,
            height,
        });
        self.inner.set_mode(mode, width, height)
    }
    fn load_black_palette(&mut self) {
        self.push(&Event::LoadBlackPalette);
        self.inner.load_black_palette();
    }
    fn load_bw_palette(&mut self) {
        self.push(&Event::LoadBwPalette);
        self.inner.load_bw_palette();
    }
    fn write_pixel(&mut self, x: u16, y: u16, pixels: &[u8]) {
        if let Some(w) = self.work.as_ref().and_then(|s| s.get()) {
            self.push(&Event::Cost(w));
        }
        self.push(&Event::Row {
            x,
            y,
            bytes: pixels.to_vec(),
        });
        self.inner.write_pixel(x, y, pixels);
    }
    fn beep(&mut self) {
        self.push(&Event::Beep);
        self.inner.beep();
    }
    fn wait_key(&mut self) {
        self.push(&Event::WaitKey);
        self.inner.wait_key();
    }
    fn show_palette(&mut self) {
        self.push(&Event::ShowPalette);
        self.inner.show_palette();
    }
    fn close(&mut self) {
        self.push(&Event::Close);
        self.inner.close();
    }
}

/// Plays a recording on `screen` as it is read, record by record: the
/// same calls RAY made, so the card ends in the same state. Each cost
/// record is handed to `on_cost` before the row it belongs to; `stop` is
/// asked before each record (true: stop there). A run of palette
/// activations with nothing between them is made once: the later ones
/// load the DAC with the palette it already holds. Returns `Colors used`
/// (`None` when stopped); a record that is wrong is an error when it is
/// reached, before it is played.
pub fn replay<R: BufRead, S: RayScreen>(
    reader: &mut RecordReader<R>,
    screen: &mut S,
    mut on_cost: impl FnMut(&mut S, &Work),
    mut stop: impl FnMut(&S) -> bool,
) -> Result<Option<u32>, RecordError> {
    let mut activated = false;
    while let Some(e) = reader.next_event()? {
        if stop(screen) {
            return Ok(None);
        }
        let again = std::mem::replace(&mut activated, e == Event::Activate);
        match e {
            Event::SetMode {
                mode,
                width,
                height,
            } => screen
                .set_mode(mode, width, height)
                .map_err(|source| RecordError::SetMode {
                    path: reader.path().to_path_buf(),
                    offset: reader.record_offset(),
                    source,
                })?,
            Event::LoadBlackPalette => screen.load_black_palette(),
            Event::LoadBwPalette => screen.load_bw_palette(),
            Event::LoadColor(i, r, g, b) => screen.load_color(i, r, g, b),
            Event::Activate if again => {}
            Event::Activate => screen.activate_palette(),
            Event::Row { x, y, bytes } => screen.write_pixel(x, y, &bytes),
            Event::Beep => screen.beep(),
            Event::WaitKey => screen.wait_key(),
            Event::ShowPalette => screen.show_palette(),
            Event::Close => screen.close(),
            Event::Cost(w) => on_cost(screen, &w),
            Event::End(n) => return Ok(Some(n)),
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    fn mode101() -> Event {
        Event::SetMode {
            mode: 0x101,
            width: 640,
            height: 480,
        }
    }

    fn row(y: u16) -> Event {
        Event::Row {
            x: 0,
            y,
            bytes: (0..640).map(|i| (i + y as usize) as u8).collect(),
        }
    }

    fn sample() -> Recording {
        Recording {
            card: CardConfig::default(),
            events: vec![
                mode101(),
                Event::LoadBlackPalette,
                Event::Activate,
                Event::LoadColor(1, 10, 10, -1),
                Event::Cost(Work {
                    pixels: 3,
                    add: 1 << 30,
                    ..Work::default()
                }),
                Event::Row {
                    x: 0,
                    y: 0,
                    bytes: vec![1, 2, 3],
                },
                Event::Beep,
                Event::WaitKey,
                Event::ShowPalette,
                Event::WaitKey,
                Event::Close,
                Event::End(255),
            ],
        }
    }

    /// `events` between the header of the default card and nothing.
    fn bytes_of(events: Vec<Event>) -> Vec<u8> {
        Recording {
            card: CardConfig::default(),
            events,
        }
        .to_bytes()
    }

    /// The error of reading `bytes` through, as a message.
    fn error_of(bytes: &[u8]) -> String {
        match Recording::parse(bytes, Path::new("rec.bin")) {
            Ok(r) => panic!("accepted: {:?}", &r.events[..r.events.len().min(4)]),
            Err(e) => e.to_string(),
        }
    }

    /// The sample with `event` in place of the record at `index`.
    fn with(index: usize, event: Option<Event>) -> Vec<Event> {
        let mut events = sample().events;
        match event {
            Some(e) => events.insert(index, e),
            None => {
                events.remove(index);
            }
        }
        events
    }

    /// The byte offset of record `index` of `events`.
    fn offset_of(events: &[Event], index: usize) -> usize {
        bytes_of(events[..index].to_vec()).len()
    }

    #[test]
    fn events_round_trip() {
        let r = sample();
        let bytes = r.to_bytes();
        assert_eq!(&bytes[..8], b"VESAREC\x1a");
        assert_eq!(Recording::parse(&bytes, Path::new("t")).unwrap(), r);
        assert_eq!(r.colors_used(), Some(255));
        assert_eq!(r.traced_rows(), 1);
        let s = RecordReader::new(&bytes[..], Path::new("t"))
            .unwrap()
            .summarize()
            .unwrap();
        assert_eq!((s.mode, s.width, s.height), (0x101, 640, 480));
        assert_eq!((s.traced_rows, s.colors_used), (1, 255));
        assert_eq!(s.work.add, 1 << 30);
    }

    #[test]
    fn damaged_files_are_clear_errors() {
        let bytes = sample().to_bytes();
        let e = error_of(&bytes[..bytes.len() - 2]);
        assert!(e.contains("stops inside a end (FFh) record"), "{e}");
        let e = error_of(b"PNG...");
        assert!(e.contains("not a vesaray recording"), "{e}");
        let mut v2 = bytes.clone();
        v2[8] = 2;
        let e = error_of(&v2);
        assert!(e.contains("version 2"), "{e}");
        let mut extra = bytes.clone();
        extra.push(0);
        let e = error_of(&extra);
        assert!(
            e.contains(&format!("byte {}: data after the end record", bytes.len())),
            "{e}"
        );
        let mut tag = bytes[..25].to_vec();
        tag.push(0x77);
        let e = error_of(&tag);
        assert!(e.contains("byte 25: unknown record tag 77h"), "{e}");
        let e = error_of(&bytes[..25]);
        assert!(
            e.contains("byte 25: the recording has no end record"),
            "{e}"
        );
    }

    #[test]
    fn every_truncation_names_the_record_it_cuts() {
        let r = sample();
        let bytes = r.to_bytes();
        let starts: Vec<usize> = (0..r.events.len())
            .map(|i| offset_of(&r.events, i))
            .collect();
        for cut in 18..bytes.len() {
            let e = error_of(&bytes[..cut]);
            // The record the cut falls in (or the one that would follow).
            let start = starts.iter().rev().find(|&&s| s <= cut).unwrap();
            assert!(
                e.starts_with(&format!("rec.bin: byte {start}: ")),
                "{cut}: {e}"
            );
            assert!(
                e.contains("stops inside") || e.contains("no end record"),
                "{cut}: {e}"
            );
        }
        for cut in 0..18 {
            assert!(Recording::parse(&bytes[..cut], Path::new("r")).is_err());
        }
    }

    #[test]
    fn impossible_mode_sets_are_refused_with_their_offset() {
        let cases = [
            (0x101, 640, 0, "zero size (640x0)"),
            (0x101, 0, 480, "zero size (0x480)"),
            (
                0x100,
                640,
                23831,
                "640x23831 for mode 0x100, which is 640x400",
            ),
            (0x101, 640, 400, "640x400 for mode 0x101, which is 640x480"),
            (0x13, 320, 200, "mode 0x13 is not a VESA mode"),
            (0x102, 800, 600, "16-colour planar mode"),
        ];
        for (mode, width, height, said) in cases {
            let mut events = sample().events;
            events[0] = Event::SetMode {
                mode,
                width,
                height,
            };
            let e = error_of(&bytes_of(events));
            assert!(e.starts_with("rec.bin: byte 18: "), "{e}");
            assert!(e.contains(said), "{e}");
        }
        // A mode the recorded card has too little memory for.
        let mut r = sample();
        r.card = CardConfig::new(512, 64).unwrap();
        r.events[0] = Event::SetMode {
            mode: 0x105,
            width: 1024,
            height: 768,
        };
        let e = error_of(&r.to_bytes());
        assert!(
            e.starts_with("rec.bin: byte 18: Cannot set VESA mode 0x105 (1024x768)"),
            "{e}"
        );
        let e = error_of(&bytes_of(with(3, Some(mode101()))));
        assert!(e.contains("a second mode set"), "{e}");
        let e = error_of(&bytes_of(sample().events[1..].to_vec()));
        assert!(
            e.contains("byte 18: a black palette (02h) record before the mode set"),
            "{e}"
        );
    }

    #[test]
    fn costs_beyond_a_row_of_the_mode_are_refused() {
        let most = max_row_work(640);
        // Two costs before one row: the first is not followed by its row.
        let two = with(4, Some(Event::Cost(most)));
        let e = error_of(&bytes_of(two.clone()));
        let (first, second) = (offset_of(&two, 4), offset_of(&two, 5));
        assert!(
            e.contains(&format!(
                "byte {second}: the cost record at byte {first} is followed by a cost"
            )),
            "{e}"
        );
        let mut events = sample().events;
        events[4] = Event::Cost(most);
        Recording::parse(&bytes_of(events.clone()), Path::new("r")).unwrap();
        let at = offset_of(&events, 4);
        let mut a = most.to_array();
        for i in 0..Work::FIELDS {
            for v in [a[i] + 1, u64::MAX] {
                let was = a[i];
                a[i] = v;
                events[4] = Event::Cost(Work::from_array(a));
                let e = error_of(&bytes_of(events.clone()));
                assert!(
                    e.starts_with(&format!("rec.bin: byte {at}: a cost record of {v} ")),
                    "{e}"
                );
                a[i] = was;
            }
        }
        // A cost record must come before a row.
        let e = error_of(&bytes_of(with(5, None)));
        assert!(
            e.contains("is followed by a beep (07h) record, not by its row"),
            "{e}"
        );
    }

    #[test]
    fn the_paced_time_is_bounded_as_documented() {
        let days = |s: f64| s / 86_400.0;
        let years = |s: f64| days(s) / 365.25;
        let dx = max_paced_seconds(&CostModel::I486DX_33, 1280, 1024);
        let sx = max_paced_seconds(&CostModel::I486SX_25, 1280, 1024);
        eprintln!("{} {}", years(dx), years(sx));
        assert!((21.0..23.0).contains(&years(dx)), "{}", years(dx));
        assert!((315.0..325.0).contains(&years(sx)), "{}", years(sx));
        // No counter sum of a valid recording overflows.
        let w = max_row_work(1280);
        let mut total = Work::default();
        for _ in 0..1024 {
            total = total.plus(&w);
        }
        assert!(total.to_array().iter().all(|&v| v < u64::MAX / 1024));
    }

    #[test]
    fn rows_stay_on_the_screen_and_the_run_ends_as_ray_ends() {
        let cases: Vec<(Vec<Event>, usize, &str)> = vec![
            (
                with(
                    5,
                    Some(Event::Row {
                        x: 600,
                        y: 0,
                        bytes: vec![0; 41],
                    }),
                ),
                5,
                "a row of 41 pixels at (600, 0) does not fit the 640x480 screen",
            ),
            (with(6, Some(row(480))), 6, "at (0, 480) does not fit"),
            (with(7, Some(Event::Beep)), 7, "a second beep"),
            (with(7, Some(Event::WaitKey)), 10, "a third key wait"),
            (
                with(9, Some(Event::ShowPalette)),
                9,
                "a second VESA_ShowPalette",
            ),
            (
                with(11, Some(row(3))),
                11,
                "a row (06h) record after VESA_Close",
            ),
            (with(10, None), 10, "the run ends without VESA_Close"),
        ];
        for (events, index, said) in cases {
            let e = error_of(&bytes_of(events.clone()));
            let at = offset_of(&events, index);
            assert!(e.starts_with(&format!("rec.bin: byte {at}: ")), "{e}");
            assert!(e.contains(said), "{e}");
        }
        let mut events = sample().events;
        for y in 1..480 {
            events.insert(6, row(y));
        }
        Recording::parse(&bytes_of(events.clone()), Path::new("r")).unwrap();
        events.insert(6, row(7));
        let e = error_of(&bytes_of(events.clone()));
        let at = offset_of(&events, 485);
        assert!(
            e.contains(&format!("byte {at}: more rows than the 480 of mode 0x101")),
            "{e}"
        );
        for n in [0, 256, u32::MAX] {
            let mut events = sample().events;
            events[11] = Event::End(n);
            let e = error_of(&bytes_of(events.clone()));
            assert!(e.contains(&format!("`Colors used` is {n}")), "{e}");
        }
        // A huge row count is refused before anything is allocated.
        let mut bytes = bytes_of(sample().events[..5].to_vec());
        bytes.extend_from_slice(&[0x06, 0, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF]);
        let e = error_of(&bytes);
        assert!(e.contains("a row of 4294967295 pixels"), "{e}");
    }

    /// A recording made on the fly, `blocks` times the same palette
    /// records between a valid start and end; counts the bytes read.
    struct Endless {
        head: Vec<u8>,
        block: Vec<u8>,
        tail: Vec<u8>,
        blocks: u64,
        at: u64,
        read: std::rc::Rc<std::cell::Cell<u64>>,
    }

    impl Read for Endless {
        fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
            let body = self.block.len() as u64 * self.blocks;
            let (h, t) = (self.head.len() as u64, self.tail.len() as u64);
            let mut n = 0;
            while n < buf.len() && self.at < h + body + t {
                let a = self.at;
                buf[n] = if a < h {
                    self.head[a as usize]
                } else if a < h + body {
                    self.block[((a - h) % self.block.len() as u64) as usize]
                } else {
                    self.tail[(a - h - body) as usize]
                };
                n += 1;
                self.at += 1;
            }
            self.read.set(self.read.get() + n as u64);
            Ok(n)
        }
    }

    #[test]
    fn a_long_recording_is_read_as_it_is_played() {
        let events = sample().events;
        let head = bytes_of(events[..3].to_vec());
        let mut block = Vec::new();
        for i in 0..=255u8 {
            encode(&Event::LoadColor(i, i as i32 & 63, 7, 9), &mut block);
        }
        encode(&Event::Activate, &mut block);
        let mut tail = Vec::new();
        for e in &events[3..] {
            encode(e, &mut tail);
        }
        let read = std::rc::Rc::new(std::cell::Cell::new(0));
        // 64 MiB of palette records.
        let blocks = (64u64 << 20) / block.len() as u64;
        let input = Endless {
            head,
            block,
            tail,
            blocks,
            at: 0,
            read: read.clone(),
        };
        let buffer = 1 << 16;
        let mut reader =
            RecordReader::new(BufReader::with_capacity(buffer, input), Path::new("x")).unwrap();
        let mut svga = RaySvga::new(reader.card());
        let mut records = 0u64;
        let mut most_ahead = 0;
        let colors = replay(
            &mut reader,
            &mut svga,
            |_, _| {},
            |_| {
                records += 1;
                most_ahead = most_ahead.max(read.get().saturating_sub(records * 14));
                false
            },
        )
        .unwrap();
        assert_eq!(colors, Some(255));
        assert!(records > 4_000_000, "{records}");
        // Never more than the buffer read ahead of what was played (each
        // record played is at most 14 bytes here, the first few aside).
        assert!(most_ahead <= buffer as u64 + 64, "{most_ahead}");
        assert_eq!(svga.memory_palette[255], [63, 7, 9]);
    }

    #[test]
    fn a_run_of_activations_is_made_once_with_the_same_result() {
        let mut events = sample().events;
        let mut more = vec![Event::Activate; 5];
        more.extend([
            Event::LoadColor(3, 1, 2, 3),
            Event::Activate,
            Event::Activate,
        ]);
        events.splice(3..3, more);
        let bytes = bytes_of(events.clone());
        let mut reader = RecordReader::new(&bytes[..], Path::new("r")).unwrap();
        let mut streamed = RaySvga::new(reader.card());
        replay(&mut reader, &mut streamed, |_, _| {}, |_| false).unwrap();
        // Every call made, as RAY made them.
        let mut each = RaySvga::new(CardConfig::default());
        for e in &events {
            match e {
                Event::SetMode {
                    mode,
                    width,
                    height,
                } => each.set_mode(*mode, *width, *height).unwrap(),
                Event::LoadBlackPalette => each.load_black_palette(),
                Event::LoadColor(i, r, g, b) => each.load_color(*i, *r, *g, *b),
                Event::Activate => each.activate_palette(),
                Event::Row { x, y, bytes } => each.write_pixel(*x, *y, bytes),
                Event::ShowPalette => each.show_palette(),
                Event::Close => each.close(),
                _ => {}
            }
        }
        assert_eq!(streamed.capture(), each.capture());
        assert_eq!(streamed.machine.card.dac, each.machine.card.dac);
        assert_eq!(streamed.machine.memory, each.machine.memory);
        assert_eq!(streamed.machine.card.vram, each.machine.card.vram);
        assert_eq!(streamed.memory_palette, each.memory_palette);
    }
}
