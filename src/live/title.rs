//! The window's title bar, as a pure formatter ([`Title`]): what is
//! shown, at what scale, how far the run is (by the 486 estimate, or by
//! rows when nothing is metered), the time it has taken (a [`Stopwatch`]
//! that stops while paused), the phase of the run and what it waits for.

use std::fmt;
use std::time::{Duration, Instant};

use crate::live::cost::Clock;
use crate::live::pace::Speed;
use crate::live::scale::Shown;
use crate::vesa::VesaMode;

/// Where a run shown live is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Tracing rows.
    Tracing,
    /// The picture is done (after the final activation and the beep).
    Done,
    /// `VESA_ShowPalette` has drawn the palette bands.
    Palette,
    /// `VESA_Close` has set text mode 03h: the DOS screen.
    TextMode,
    /// The end of a recording cut short (Esc or SIGINT while recording).
    CutShort,
}

impl Phase {
    /// The phase as the title and the notices name it (none while
    /// tracing).
    pub fn name(&self) -> Option<&'static str> {
        match self {
            Phase::Tracing => None,
            Phase::Done => Some("done"),
            Phase::Palette => Some("palette"),
            Phase::TextMode => Some("text mode"),
            Phase::CutShort => Some("recording cut short"),
        }
    }
}

/// What the run waits for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wait {
    /// Nothing: it runs.
    Running,
    /// A key (RAY's `getchar()`, or the DOS prompt).
    Key,
    /// The end of a `--hold` pause.
    Hold,
}

/// How far the run is by the 486 estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The machine, e.g. `486DX-33`.
    pub model: &'static str,
    /// Its time for the work done so far, in seconds.
    pub so_far_s: f64,
    /// Its time for the whole picture, once known.
    pub total_s: Option<f64>,
    /// The total is a first estimate from a sample of the rows (shown
    /// with `~`).
    pub rough: bool,
}

/// Everything the title bar shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Title<'a> {
    /// What is shown (the scene's name, `replay FILE`).
    pub label: &'a str,
    /// The VESA mode, or `None` in text mode.
    pub mode: Option<VesaMode>,
    /// How the window shows the screen (factor, lines), if it says.
    pub shown: Option<Shown>,
    /// Rows written, and rows of the picture.
    pub rows: (u32, u32),
    /// The 486 estimate (`None`: not metered, as at `--speed instant`).
    pub estimate: Option<Estimate>,
    /// Time since the start, pauses excluded, in seconds.
    pub elapsed_s: f64,
    /// The pace.
    pub speed: Speed,
    /// The phase.
    pub phase: Phase,
    /// What the run waits for.
    pub wait: Wait,
    /// Paused with P.
    pub paused: bool,
}

impl Title<'_> {
    /// The progress in percent: the estimated time done over the
    /// estimated total while tracing, if both are known, else the rows.
    pub fn percent(&self) -> u32 {
        let (rows, total) = (self.rows.0.min(self.rows.1), self.rows.1.max(1));
        let by_rows = rows * 100 / total;
        if self.phase != Phase::Tracing {
            return by_rows;
        }
        match self.estimate {
            Some(Estimate {
                so_far_s,
                total_s: Some(t),
                ..
            }) if t > 0.0 && so_far_s.is_finite() => {
                // Never 100% before the last row.
                let cap = if rows < total { 99.0 } else { 100.0 };
                (so_far_s / t * 100.0).clamp(0.0, cap) as u32
            }
            _ => by_rows,
        }
    }
}

impl fmt::Display for Title<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "vesaray {} | ", self.label)?;
        match self.mode {
            Some(m) => write!(f, "mode {:#x} {}x{}", m.number, m.width, m.height)?,
            None => write!(f, "text mode 80x25")?,
        }
        if let Some(shown) = self.shown {
            write!(f, " {shown}")?;
        }
        let (rows, total) = (self.rows.0.min(self.rows.1), self.rows.1.max(1));
        let pct = self.percent();
        let tracing = self.phase == Phase::Tracing;
        match self.estimate {
            Some(e) => {
                match e.total_s {
                    Some(t) if tracing => write!(
                        f,
                        " | {} {} of {}{} ({pct}%)",
                        e.model,
                        Clock(e.so_far_s),
                        if e.rough { "~" } else { "" },
                        Clock(t)
                    )?,
                    _ => write!(f, " | {} {}", e.model, Clock(e.so_far_s))?,
                }
                write!(f, " | row {rows}/{total}")?;
            }
            None => write!(f, " | row {rows}/{total} ({pct}%)")?,
        }
        write!(f, " | {} | {}", Clock(self.elapsed_s), self.speed)?;
        if let Some(name) = self.phase.name() {
            write!(f, " | {name}")?;
        }
        match self.wait {
            Wait::Key => write!(f, " | press a key")?,
            Wait::Hold | Wait::Running => {}
        }
        if self.paused {
            write!(f, " | PAUSED (P)")?;
        }
        Ok(())
    }
}

/// The time a run has taken, pauses excluded: it stops while paused (so
/// the title does not count on, then jump back).
#[derive(Debug, Clone, Copy)]
pub struct Stopwatch {
    start: Instant,
    paused: Duration,
    paused_since: Option<Instant>,
}

impl Stopwatch {
    /// A stopwatch started at `now`.
    pub fn start(now: Instant) -> Stopwatch {
        Stopwatch {
            start: now,
            paused: Duration::ZERO,
            paused_since: None,
        }
    }

    /// Stops it at `now` (nothing if stopped).
    pub fn pause(&mut self, now: Instant) {
        self.paused_since.get_or_insert(now);
    }

    /// Runs it again from `now` (nothing if running).
    pub fn resume(&mut self, now: Instant) {
        if let Some(since) = self.paused_since.take() {
            self.paused += now.saturating_duration_since(since);
        }
    }

    /// The time it has run at `now`.
    pub fn elapsed_at(&self, now: Instant) -> Duration {
        let end = self.paused_since.unwrap_or(now);
        end.saturating_duration_since(self.start)
            .saturating_sub(self.paused)
    }

    /// The time it has run until now.
    pub fn elapsed(&self) -> Duration {
        self.elapsed_at(Instant::now())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::live::scale::Factor;

    fn figure1(rows: u32, so_far_s: f64, total_s: Option<f64>) -> Title<'static> {
        Title {
            label: "Figure 1",
            mode: VesaMode::find(0x101),
            shown: Some(Shown {
                factor: Factor::Up(2),
                lines: (480, 960),
            }),
            rows: (rows, 480),
            estimate: Some(Estimate {
                model: "486DX-33",
                so_far_s,
                total_s,
                rough: false,
            }),
            elapsed_s: 17.0,
            speed: Speed::Dx33,
            phase: Phase::Tracing,
            wait: Wait::Running,
            paused: false,
        }
    }

    #[test]
    fn progress_is_by_estimated_time_not_rows() {
        // 226 of 480 rows (47%) drawn in 17 s of a 1:24 estimate: 20%.
        let t = figure1(226, 16.8, Some(84.0));
        assert_eq!(t.percent(), 20);
        assert_eq!(
            t.to_string(),
            "vesaray Figure 1 | mode 0x101 640x480 scale 2 | 486DX-33 0:17 of 1:24 (20%) \
             | row 226/480 | 0:17 | 486dx33"
        );
        // Before the total is known: the estimate so far, rows as they are.
        let t = figure1(226, 16.8, None);
        assert_eq!(t.percent(), 47);
        assert!(t.to_string().contains("| 486DX-33 0:17 | row 226/480 |"));
        // A first estimate from a sample of the rows is marked.
        let mut t = figure1(226, 16.8, Some(84.0));
        t.estimate.as_mut().unwrap().rough = true;
        assert!(t.to_string().contains("| 486DX-33 0:17 of ~1:24 (20%) |"));
        // Never 100% before the last row, even if the total was low.
        assert_eq!(figure1(479, 90.0, Some(84.0)).percent(), 99);
        assert_eq!(figure1(480, 90.0, Some(84.0)).percent(), 100);
    }

    #[test]
    fn unmetered_runs_count_rows() {
        let mut t = figure1(120, 0.0, None);
        t.estimate = None;
        t.speed = Speed::Instant;
        t.shown = None;
        assert_eq!(
            t.to_string(),
            "vesaray Figure 1 | mode 0x101 640x480 | row 120/480 (25%) | 0:17 | instant"
        );
    }

    #[test]
    fn key_waits_say_press_a_key() {
        let mut t = figure1(480, 84.0, Some(84.0));
        t.phase = Phase::Done;
        t.wait = Wait::Key;
        let s = t.to_string();
        assert!(
            s.ends_with("| 486DX-33 1:24 | row 480/480 | 0:17 | 486dx33 | done | press a key"),
            "{s}"
        );
        t.wait = Wait::Hold;
        assert!(!t.to_string().contains("press a key"));
        t.phase = Phase::TextMode;
        t.mode = None;
        t.shown = Some(Shown::new(
            Factor::Up(2),
            crate::live::scale::Aspect::Monitor,
            720,
            400,
        ));
        t.wait = Wait::Key;
        t.paused = true;
        let s = t.to_string();
        assert!(
            s.starts_with("vesaray Figure 1 | text mode 80x25 scale 2 4:3 (400 lines as 1080) |"),
            "{s}"
        );
        assert!(s.ends_with("| text mode | press a key | PAUSED (P)"), "{s}");
    }

    #[test]
    fn the_clock_stops_while_paused() {
        let t0 = Instant::now();
        let s = |n: u64| t0 + Duration::from_secs(n);
        let mut w = Stopwatch::start(t0);
        assert_eq!(w.elapsed_at(s(5)), Duration::from_secs(5));
        w.pause(s(5));
        // Paused: the clock stays at 5 s, it does not count on.
        assert_eq!(w.elapsed_at(s(9)), Duration::from_secs(5));
        assert_eq!(w.elapsed_at(s(30)), Duration::from_secs(5));
        w.resume(s(30));
        // Resumed: on from 5 s, no jump.
        assert_eq!(w.elapsed_at(s(30)), Duration::from_secs(5));
        assert_eq!(w.elapsed_at(s(32)), Duration::from_secs(7));
        // A second pause and resume.
        w.pause(s(40));
        w.pause(s(41));
        w.resume(s(50));
        w.resume(s(51));
        assert_eq!(w.elapsed_at(s(52)), Duration::from_secs(17));
    }
}
