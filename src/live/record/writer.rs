//! Writing a recording: the header, the records, and the `Recorder` decorator.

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
