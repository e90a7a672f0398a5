//! A moment of a recorded run (`replay --at`), and the screen at it.
//!
//! | moment | the screen |
//! |---|---|
//! | `picture` | after the final palette activation: just before `VESA_ShowPalette` (or before `VESA_Close` in a run that does not show the palette). For Figure 1 it is what `render --screen-png` writes. |
//! | `palette` | just after `VESA_ShowPalette`: the palette bands. |
//! | `row:N` | just after the `VESA_WritePixel` of screen row N. |
//! | `call:N` | just after call N, counted from 1 in the order of the calls: the call on line N of `replay --log`. |
//!
//! The recording is read through to its end (every record checked)
//! before the screen is handed back, so a damaged recording writes
//! nothing.

use crate::scene::quote::quote_path;
use std::fmt;
use std::io::BufRead;
use std::path::PathBuf;
use std::str::FromStr;

use crate::live::call_listing::call_of;
use crate::live::record::{Event, RecordError, RecordReader};
use crate::ray::{Call, Capture, RayScreen, RaySvga};
use crate::vesa::VesaMode;

/// A moment of a run (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Moment {
    /// The finished picture, before the palette bands.
    #[default]
    Picture,
    /// The palette bands of `VESA_ShowPalette`.
    Palette,
    /// Just after screen row N is written.
    Row(u16),
    /// Just after call N (from 1).
    Call(u64),
}

/// A `--at` value that is not one of the accepted forms.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a moment: use picture, palette, row:N (a screen row from 0) or call:N (a call from 1)")]
pub struct MomentSyntaxError(pub String);

impl FromStr for Moment {
    type Err = MomentSyntaxError;
    fn from_str(s: &str) -> Result<Moment, MomentSyntaxError> {
        let bad = || MomentSyntaxError(s.to_string());
        match s {
            "picture" => return Ok(Moment::Picture),
            "palette" => return Ok(Moment::Palette),
            _ => {}
        }
        let digits = |t: &str| !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit());
        if let Some(n) = s.strip_prefix("row:").filter(|t| digits(t)) {
            return n.parse().map(Moment::Row).map_err(|_| bad());
        }
        if let Some(n) = s.strip_prefix("call:").filter(|t| digits(t)) {
            return match n.parse() {
                Ok(0) | Err(_) => Err(bad()),
                Ok(n) => Ok(Moment::Call(n)),
            };
        }
        Err(bad())
    }
}

impl fmt::Display for Moment {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Moment::Picture => write!(f, "picture"),
            Moment::Palette => write!(f, "palette"),
            Moment::Row(n) => write!(f, "row:{n}"),
            Moment::Call(n) => write!(f, "call:{n}"),
        }
    }
}

/// Why the screen at a moment cannot be given.
#[derive(Debug, thiserror::Error)]
pub enum MomentError {
    /// The recording is damaged or cannot be read.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// The run never reaches the moment.
    #[error(
        "{}: no screen at --at {moment}: the recording {why}",
        quote_path(path)
    )]
    Never {
        /// The recording.
        path: PathBuf,
        /// The moment asked for.
        moment: Moment,
        /// What the recording lacks.
        why: String,
    },
}

impl MomentError {
    /// Whether the error is bad input (exit 2) rather than a failure to
    /// read (exit 1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            MomentError::Record(e) => e.is_bad_input(),
            MomentError::Never { .. } => true,
        }
    }
}

/// Makes the call `event` records on `screen` (nothing for the cost and
/// end records).
pub fn play_event<S: RayScreen>(
    screen: &mut S,
    event: &Event,
) -> Result<(), crate::ray::SetModeError> {
    match event {
        Event::Call(call) => call.apply(screen),
        Event::Cost(_) | Event::Speed(_) | Event::Cut | Event::End(_) => Ok(()),
    }
}

/// The screen RAYSVGA shows now (`None` outside a graphics mode): the
/// displayed page read back through the window, and the DAC.
pub fn snapshot(svga: &mut RaySvga, mode: Option<VesaMode>) -> Option<Capture> {
    let mode = mode?;
    let vram = svga.read_page();
    Some(Capture {
        mode,
        vram,
        dac: svga.machine().card.dac.regs,
    })
}

/// Plays the recording of `reader` on a fresh card and gives the screen
/// at `moment`, after checking the whole recording.
pub fn screen_at<R: BufRead>(
    reader: &mut RecordReader<R>,
    moment: Moment,
) -> Result<Capture, MomentError> {
    let mut watch = MomentWatch::new(reader.card(), moment);
    while let Some(event) = reader.next_event()? {
        watch.see(&event, reader)?;
    }
    watch.finish(reader)
}

/// [`screen_at`] one record at a time, for a reading of the recording
/// that feeds other consumers too: each record goes to
/// [`MomentWatch::see`] as it is read, and [`MomentWatch::finish`] after
/// the last gives the screen.
pub struct MomentWatch {
    svga: RaySvga,
    moment: Moment,
    mode: Option<VesaMode>,
    calls: u64,
    shot: Option<Capture>,
    shown_palette: bool,
}

impl MomentWatch {
    /// Watches for `moment` on a fresh card built as `card` (the
    /// recording's).
    pub fn new(card: crate::vesa::CardConfig, moment: Moment) -> MomentWatch {
        MomentWatch {
            svga: RaySvga::new(card),
            moment,
            mode: None,
            calls: 0,
            shot: None,
            shown_palette: false,
        }
    }

    /// Plays `event`, the record `reader` has just read, taking the
    /// screen if it is the moment.
    pub fn see<R: BufRead>(
        &mut self,
        event: &Event,
        reader: &RecordReader<R>,
    ) -> Result<(), MomentError> {
        let moment = self.moment;
        let before = self.shot.is_none()
            && moment == Moment::Picture
            && matches!(
                event,
                Event::Call(Call::ShowPalette) | Event::Call(Call::Close)
            );
        if before {
            self.shot = snapshot(&mut self.svga, self.mode);
        }
        play_event(&mut self.svga, event).map_err(|source| RecordError::SetMode {
            path: reader.path().to_path_buf(),
            offset: reader.record_offset(),
            source,
        })?;
        match event {
            Event::Call(Call::SetMode { mode: m, .. }) => self.mode = VesaMode::find(*m),
            Event::Call(Call::Close) => self.mode = None,
            _ => {}
        }
        if call_of(event).is_some() {
            self.calls += 1;
        }
        self.shown_palette |= *event == Event::Call(Call::ShowPalette);
        let calls = self.calls;
        let after = self.shot.is_none()
            && match (moment, event) {
                (Moment::Palette, Event::Call(Call::ShowPalette)) => true,
                (Moment::Row(n), Event::Call(Call::Row { y, .. })) => *y == n,
                (Moment::Call(n), _) => calls == n && call_of(event).is_some(),
                _ => false,
            };
        if after {
            // After VESA_Close the card is in text mode: no VESA screen.
            self.shot =
                snapshot(&mut self.svga, self.mode).or_else(|| self.svga.capture().cloned());
        }
        Ok(())
    }

    /// The screen at the moment, once the whole recording of `reader`
    /// has been seen; an error if the moment never came.
    pub fn finish<R: BufRead>(self, reader: &RecordReader<R>) -> Result<Capture, MomentError> {
        let (moment, calls, shown_palette) = (self.moment, self.calls, self.shown_palette);
        self.shot.ok_or_else(|| MomentError::Never {
            path: reader.path().to_path_buf(),
            moment,
            why: match moment {
                Moment::Picture => "never leaves graphics (no VESA_Close)".to_string(),
                Moment::Palette if !shown_palette => "never shows the palette (no \
                     VESA_ShowPalette: RAY shows it only when it writes no file)"
                    .to_string(),
                Moment::Palette => "shows the palette outside a graphics mode".to_string(),
                Moment::Row(n) => format!("never writes row {n}"),
                Moment::Call(n) => format!("has {calls} calls, not {n}"),
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_parse_and_print() {
        for (s, m) in [
            ("picture", Moment::Picture),
            ("palette", Moment::Palette),
            ("row:0", Moment::Row(0)),
            ("row:479", Moment::Row(479)),
            ("call:1", Moment::Call(1)),
        ] {
            assert_eq!(s.parse::<Moment>().unwrap(), m);
            assert_eq!(m.to_string(), s);
        }
        for bad in [
            "",
            "Picture",
            "row:",
            "row:-1",
            "row:65536",
            "call:0",
            "call:x",
            "row: 3",
            "end",
        ] {
            let e = bad.parse::<Moment>().unwrap_err().to_string();
            assert!(e.contains(&format!("`{bad}` is not a moment")), "{e}");
        }
    }
}
