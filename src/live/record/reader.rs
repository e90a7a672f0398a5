//! Reading a recording one record at a time, each checked as it is read.

use super::*;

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
    cut: bool,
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
            cut: false,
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

    /// Whether the recording read so far ended cut short (Esc or SIGINT).
    pub fn cut_short(&self) -> bool {
        self.cut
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
        if record_name(tag) == "unknown" {
            return Err(self.malformed(start, format!("unknown record tag {tag:02X}h")));
        }
        self.rules
            .next(tag)
            .map_err(|what| self.malformed(start, what))?;
        self.decode(tag, start).map(Some)
    }

    /// The payload of the record with `tag` that starts at `start`.
    fn decode(&mut self, tag: u8, start: u64) -> Result<Event, RecordError> {
        let name = record_name(tag);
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
                Event::Call(Call::SetMode {
                    mode,
                    width,
                    height,
                })
            }
            0x02 => Event::Call(Call::LoadBlackPalette),
            0x03 => Event::Call(Call::LoadBwPalette),
            0x04 => {
                let p: [u8; 13] = self.exact(start, name)?;
                let v = |i: usize| i32::from_le_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]]);
                Event::Call(Call::LoadColor(p[0], v(1), v(5), v(9)))
            }
            0x05 => Event::Call(Call::Activate),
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
                Event::Call(Call::Row { x, y, bytes })
            }
            0x07 => Event::Call(Call::Beep),
            0x08 => Event::Call(Call::WaitKey),
            0x09 => Event::Call(Call::ShowPalette),
            0x0A => {
                self.rules.close(start);
                Event::Call(Call::Close)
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
            0x0C => {
                let p: [u8; 9] = self.exact(start, name)?;
                let factor = f64::from_le_bytes([p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8]]);
                let speed = speed_of(p[0], factor).ok_or_else(|| {
                    self.malformed(
                        start,
                        format!("a speed record of kind {} and factor {factor:e}", p[0]),
                    )
                })?;
                Event::Speed(speed)
            }
            0x0D => {
                self.last()?;
                self.cut = true;
                Event::Cut
            }
            _ => {
                let n = u32::from_le_bytes(self.exact(start, name)?);
                if !(1..=255).contains(&n) {
                    return Err(self.malformed(
                        start,
                        format!("`Colors used` is {n}; RAY's palette has 1 to 255"),
                    ));
                }
                self.last()?;
                Event::End(n)
            }
        };
        Ok(e)
    }

    /// After the last record (end or cut short): nothing may follow.
    fn last(&mut self) -> Result<(), RecordError> {
        let end = self.at;
        let mut more = [0u8; 1];
        if self.fill(&mut more)? != 0 {
            return Err(self.malformed(end, "data after the end record".into()));
        }
        self.done = true;
        Ok(())
    }

    /// Reads the whole recording into memory.
    pub(super) fn collect_all(mut self) -> Result<Recording, RecordError> {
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
        let mut cut_short = false;
        while let Some(e) = self.next_event()? {
            match e {
                Event::Call(Call::WaitKey)
                | Event::Call(Call::ShowPalette)
                | Event::Call(Call::Close) => tracing = false,
                Event::Call(Call::Row { .. }) if tracing => traced_rows += 1,
                Event::Cost(w) => work = work.plus(&w),
                Event::End(n) => colors_used = n,
                Event::Cut => cut_short = true,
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
            cut_short,
        })
    }
}
