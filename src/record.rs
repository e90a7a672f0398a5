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

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use crate::cost::{Work, WorkSlot};
use crate::output::{OutputError, PendingFile};
use crate::palette::PaletteSink;
use crate::vesa::{CardConfig, RayScreen, SetModeError};

/// The magic bytes at the start of a recording.
pub const MAGIC: [u8; 8] = *b"VESAREC\x1a";
/// The format version this module writes and reads.
pub const VERSION: u16 = 1;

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
    #[error("{}: not a vesaray recording (no `VESAREC` header)", path.display())]
    Magic {
        /// The file.
        path: PathBuf,
    },
    /// A version this program does not read.
    #[error("{}: recording format version {version}; this vesaray reads version {VERSION}", path.display())]
    Version {
        /// The file.
        path: PathBuf,
        /// The version found.
        version: u16,
    },
    /// A malformed record.
    #[error("{}: byte {offset}: {what}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// Where.
        offset: usize,
        /// What was wrong.
        what: String,
    },
}

/// A recording read from a file.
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

    /// Reads a recording file.
    pub fn load(path: &Path) -> Result<Recording, RecordError> {
        let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Recording::parse(&bytes, path)
    }

    /// Decodes a recording (`path` names it in errors).
    pub fn parse(bytes: &[u8], path: &Path) -> Result<Recording, RecordError> {
        let mut r = Reader { bytes, at: 0, path };
        if bytes.len() < 8 || bytes[..8] != MAGIC {
            return Err(RecordError::Magic {
                path: path.to_path_buf(),
            });
        }
        r.at = 8;
        let version = r.u16()?;
        if version != VERSION {
            return Err(RecordError::Version {
                path: path.to_path_buf(),
                version,
            });
        }
        let vram = r.u32()?;
        let gran = r.u32()?;
        let card = CardConfig::new(vram, gran).map_err(|e| r.malformed(12, e.to_string()))?;
        let mut events = Vec::new();
        loop {
            if r.at == bytes.len() {
                return Err(r.malformed(r.at, "the recording has no end record (FFh)".into()));
            }
            let start = r.at;
            let tag = r.u8()?;
            let e = match tag {
                0x01 => Event::SetMode {
                    mode: r.u16()?,
                    width: r.u16()?,
                    height: r.u16()?,
                },
                0x02 => Event::LoadBlackPalette,
                0x03 => Event::LoadBwPalette,
                0x04 => Event::LoadColor(r.u8()?, r.i32()?, r.i32()?, r.i32()?),
                0x05 => Event::Activate,
                0x06 => {
                    let x = r.u16()?;
                    let y = r.u16()?;
                    let n = r.u32()? as usize;
                    Event::Row {
                        x,
                        y,
                        bytes: r.take(n)?.to_vec(),
                    }
                }
                0x07 => Event::Beep,
                0x08 => Event::WaitKey,
                0x09 => Event::ShowPalette,
                0x0A => Event::Close,
                0x0B => {
                    let n = r.u8()? as usize;
                    if n != Work::FIELDS {
                        return Err(r.malformed(
                            start,
                            format!("a cost record has {n} counters, not {}", Work::FIELDS),
                        ));
                    }
                    let mut a = [0u64; Work::FIELDS];
                    for v in a.iter_mut() {
                        *v = r.u64()?;
                    }
                    Event::Cost(Work::from_array(a))
                }
                0xFF => Event::End(r.u32()?),
                t => return Err(r.malformed(start, format!("unknown record tag {t:02X}h"))),
            };
            let end = matches!(e, Event::End(_));
            events.push(e);
            if end {
                break;
            }
        }
        if r.at != bytes.len() {
            return Err(r.malformed(r.at, "data after the end record".into()));
        }
        Ok(Recording { card, events })
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    path: &'a Path,
}

impl Reader<'_> {
    fn malformed(&self, offset: usize, what: String) -> RecordError {
        RecordError::Malformed {
            path: self.path.to_path_buf(),
            offset,
            what,
        }
    }
    fn take(&mut self, n: usize) -> Result<&[u8], RecordError> {
        if self.bytes.len() - self.at < n {
            return Err(self.malformed(self.at, "the recording stops inside a record".into()));
        }
        let s = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, RecordError> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, RecordError> {
        Ok(u16::from_le_bytes(
            self.take(2)?.try_into().unwrap_or([0; 2]),
        ))
    }
    fn u32(&mut self) -> Result<u32, RecordError> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().unwrap_or([0; 4]),
        ))
    }
    fn i32(&mut self) -> Result<i32, RecordError> {
        Ok(self.u32()? as i32)
    }
    fn u64(&mut self) -> Result<u64, RecordError> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().unwrap_or([0; 8]),
        ))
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

/// Plays the records of a recording on `screen`, in order: the same calls
/// RAY made, so the card ends in the same state. Each cost record is
/// handed to `on_cost` before the row it belongs to; `stop` is asked
/// before each record (true: stop there). Returns `Colors used`.
pub fn replay<S: RayScreen>(
    recording: &Recording,
    screen: &mut S,
    mut on_cost: impl FnMut(&mut S, &Work),
    mut stop: impl FnMut(&S) -> bool,
) -> Result<Option<u32>, SetModeError> {
    for e in &recording.events {
        if stop(screen) {
            return Ok(None);
        }
        match e {
            Event::SetMode {
                mode,
                width,
                height,
            } => screen.set_mode(*mode, *width, *height)?,
            Event::LoadBlackPalette => screen.load_black_palette(),
            Event::LoadBwPalette => screen.load_bw_palette(),
            Event::LoadColor(i, r, g, b) => screen.load_color(*i, *r, *g, *b),
            Event::Activate => screen.activate_palette(),
            Event::Row { x, y, bytes } => screen.write_pixel(*x, *y, bytes),
            Event::Beep => screen.beep(),
            Event::WaitKey => screen.wait_key(),
            Event::ShowPalette => screen.show_palette(),
            Event::Close => screen.close(),
            Event::Cost(w) => on_cost(screen, w),
            Event::End(n) => return Ok(Some(*n)),
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Recording {
        Recording {
            card: CardConfig::default(),
            events: vec![
                Event::SetMode {
                    mode: 0x101,
                    width: 640,
                    height: 480,
                },
                Event::LoadBlackPalette,
                Event::Activate,
                Event::Cost(Work {
                    pixels: 3,
                    add: 1 << 40,
                    ..Work::default()
                }),
                Event::LoadColor(1, 10, 10, -1),
                Event::Row {
                    x: 0,
                    y: 0,
                    bytes: vec![1, 2, 3],
                },
                Event::Beep,
                Event::WaitKey,
                Event::ShowPalette,
                Event::Close,
                Event::End(255),
            ],
        }
    }

    #[test]
    fn events_round_trip() {
        let r = sample();
        let bytes = r.to_bytes();
        assert_eq!(&bytes[..8], b"VESAREC\x1a");
        assert_eq!(Recording::parse(&bytes, Path::new("t")).unwrap(), r);
        assert_eq!(r.colors_used(), Some(255));
        assert_eq!(r.traced_rows(), 1);
    }

    #[test]
    fn damaged_files_are_clear_errors() {
        let bytes = sample().to_bytes();
        let p = Path::new("rec.bin");
        let e = Recording::parse(&bytes[..bytes.len() - 2], p).unwrap_err();
        assert!(e.to_string().contains("stops inside a record"), "{e}");
        let e = Recording::parse(b"PNG...", p).unwrap_err();
        assert!(e.to_string().contains("not a vesaray recording"), "{e}");
        let mut v2 = bytes.clone();
        v2[8] = 2;
        let e = Recording::parse(&v2, p).unwrap_err();
        assert!(e.to_string().contains("version 2"), "{e}");
        let mut extra = bytes.clone();
        extra.push(0);
        assert!(Recording::parse(&extra, p).is_err());
        let mut tag = bytes[..18].to_vec();
        tag.push(0x77);
        let e = Recording::parse(&tag, p).unwrap_err();
        assert!(e.to_string().contains("unknown record tag 77h"), "{e}");
        assert!(Recording::parse(&bytes[..18], p).is_err());
    }
}
