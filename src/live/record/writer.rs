//! Writing a recording: the header, the records, and the `Recorder` decorator.

use std::cell::Cell;
use std::rc::Rc;

use super::*;

pub(super) fn header(card: CardConfig) -> Vec<u8> {
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&card.vram_kib.to_le_bytes());
    out.extend_from_slice(&card.granularity_kib.to_le_bytes());
    out
}

pub(super) fn encode(e: &Event, out: &mut Vec<u8>) {
    match e {
        Event::Call(Call::SetMode {
            mode,
            width,
            height,
        }) => {
            out.push(0x01);
            for v in [mode, width, height] {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        Event::Call(Call::LoadBlackPalette) => out.push(0x02),
        Event::Call(Call::LoadBwPalette) => out.push(0x03),
        Event::Call(Call::LoadColor(i, r, g, b)) => {
            out.extend_from_slice(&[0x04, *i]);
            for v in [r, g, b] {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        Event::Call(Call::Activate) => out.push(0x05),
        Event::Call(Call::Row { x, y, bytes }) => {
            out.push(0x06);
            out.extend_from_slice(&x.to_le_bytes());
            out.extend_from_slice(&y.to_le_bytes());
            out.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
            out.extend_from_slice(bytes);
        }
        Event::Call(Call::Beep) => out.push(0x07),
        Event::Call(Call::WaitKey) => out.push(0x08),
        Event::Call(Call::ShowPalette) => out.push(0x09),
        Event::Call(Call::Close) => out.push(0x0A),
        Event::Cost(w) => {
            out.extend_from_slice(&[0x0B, Work::FIELDS as u8]);
            for v in w.to_array() {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        Event::Speed(speed) => {
            let (kind, factor) = speed_code(*speed);
            out.push(0x0C);
            out.push(kind);
            out.extend_from_slice(&factor.to_le_bytes());
        }
        Event::Cut => out.push(0x0D),
        Event::End(n) => {
            out.push(0xFF);
            out.extend_from_slice(&n.to_le_bytes());
        }
    }
}

/// The [`CallSink`] of a [`Recorder`]: each call encoded into the file,
/// a row's cost (from its [`WorkSlot`]) just before the row.
#[derive(Debug)]
pub struct RecordFile {
    out: Option<PendingFile>,
    buf: Vec<u8>,
    error: Option<io::Error>,
    work: Option<WorkSlot>,
    speed: Option<SpeedSlot>,
    stop: Option<Rc<Cell<bool>>>,
}

impl RecordFile {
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
}

impl CallSink for RecordFile {
    fn hear(&mut self, call: Call) {
        if self.stop.as_ref().is_some_and(|s| s.get()) {
            // Cut short: what comes after the quit is not the run.
            return;
        }
        if let Some(speed) = self.speed.as_ref().and_then(|s| s.take()) {
            self.push(&Event::Speed(speed));
        }
        if matches!(call, Call::Row { .. }) {
            if let Some(w) = self.work.as_ref().and_then(|s| s.get()) {
                self.push(&Event::Cost(w));
            }
        }
        self.push(&Event::Call(call));
    }
}

/// A [`RayScreen`] that writes every call to a recording before passing it
/// on. With no file it only passes the calls on.
///
/// The cost of each row is taken from a [`WorkSlot`] (see
/// [`with_work`](Tapped::with_work)) and recorded before the row.
pub type Recorder<S> = Tapped<S, RecordFile>;

impl<S> Tapped<S, RecordFile> {
    /// Records the calls to `inner` into `file` (or only passes them on).
    pub fn new(inner: S, file: Option<PendingFile>, card: CardConfig) -> Recorder<S> {
        let buf = if file.is_some() {
            header(card)
        } else {
            Vec::new()
        };
        Tapped {
            inner,
            sink: RecordFile {
                out: file,
                buf,
                error: None,
                work: None,
                speed: None,
                stop: None,
            },
        }
    }

    /// Takes the cost of each row from `slot` (peeked, not taken, when
    /// the row is written) and records it before the row.
    pub fn with_work(mut self, slot: WorkSlot) -> Self {
        self.sink.work = Some(slot);
        self
    }

    /// Records the speed changes put into `slot` (before the next call),
    /// and records nothing once `stop` is set (the user quit).
    pub fn with_keys(mut self, slot: SpeedSlot, stop: Rc<Cell<bool>>) -> Self {
        self.sink.speed = Some(slot);
        self.sink.stop = Some(stop);
        self
    }

    /// Writes the end record and puts the file into place (nothing to do
    /// without a file). Returns the inner screen.
    pub fn finish(self, colors_used: u32) -> Result<S, RecordError> {
        self.close(Event::End(colors_used))
    }

    /// Marks the recording cut short after the last call recorded (a
    /// complete row at most) and puts it into place: a valid recording
    /// of the run so far. Whether a file was written.
    pub fn cut_short(self) -> Result<bool, RecordError> {
        let written = self.sink.out.is_some();
        self.close(Event::Cut)?;
        Ok(written)
    }

    fn close(mut self, last: Event) -> Result<S, RecordError> {
        let sink = &mut self.sink;
        sink.push(&last);
        if let Some(mut file) = sink.out.take() {
            let write = match sink.error.take() {
                Some(e) => Err(e),
                None => file.write_all(&sink.buf),
            };
            if let Err(e) = write {
                return Err(file.error(e).into());
            }
            file.commit()?;
        }
        Ok(self.inner)
    }
}
