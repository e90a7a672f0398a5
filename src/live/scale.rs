//! How big the window shows the emulated screen (`--scale N|fit`) and at
//! what shape (`--aspect`): the factor chosen for a mode and a display,
//! the lines stretched to 4:3 as a 1994 monitor showed every mode (and as
//! DOSBox's `aspect=true` does: 640x400 as 640x480, each group of 5 lines
//! as 6; the 720x400 text screen as 720x540), and the nearest-neighbour
//! resampling of a frame by both. Pure functions, tested without a
//! display.

use std::fmt;
use std::str::FromStr;

use crate::vesa::screen::Frame;

/// The largest factor `--scale N` takes.
pub const MAX_SCALE: u32 = 16;

/// The most bytes the window's buffer may take (4 bytes a pixel): 256
/// MiB. `--scale N` is refused when the mode N times larger would pass it
/// (mode 0x107, 1280x1024, allows at most 7).
pub const MAX_WINDOW_BYTES: u64 = 256 << 20;

/// The largest whole factor a `width` x `height` mode may be shown at
/// within [`MAX_WINDOW_BYTES`] (at most [`MAX_SCALE`], at least 1).
pub fn max_scale_for(width: usize, height: usize) -> u32 {
    let pixels = (width.max(1) * height.max(1)) as u64;
    (1..=MAX_SCALE)
        .rev()
        .find(|&k| pixels * u64::from(k * k) * 4 <= MAX_WINDOW_BYTES)
        .unwrap_or(1)
}

/// What `--scale` asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// The default: the largest integer factor that fits the display, at
    /// most 2 (so the modes of 640x480 and below are doubled when that
    /// fits, larger ones shown 1:1), below 1 only when 1 does not fit.
    Auto,
    /// `fit`: the largest integer factor that fits the display, below 1
    /// only when 1 does not fit.
    Fit,
    /// `N`: exactly N times, whether or not it fits.
    Times(u32),
}

/// A `--scale` value that is not `fit` or a whole number from 1 to 16.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a scale: use fit or a whole number from 1 to {MAX_SCALE} (e.g. --scale 2)")]
pub struct ScaleError(pub String);

impl FromStr for Scale {
    type Err = ScaleError;
    fn from_str(s: &str) -> Result<Scale, ScaleError> {
        let t = s.trim().to_ascii_lowercase();
        if t == "fit" {
            return Ok(Scale::Fit);
        }
        t.strip_suffix('x')
            .unwrap_or(&t)
            .parse::<u32>()
            .ok()
            .filter(|n| (1..=MAX_SCALE).contains(n))
            .map(Scale::Times)
            .ok_or_else(|| ScaleError(crate::scene::quote::quote(s)))
    }
}

/// The shape a screen is shown at (`--aspect`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Aspect {
    /// `4:3`, the default: the lines stretched (or shrunk) so that the
    /// screen is 4:3, the width kept.
    Monitor,
    /// `square`: one line per line (square pixels).
    Square,
}

/// An `--aspect` value that is not `4:3` or `square`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not an aspect: use 4:3 (as a monitor shows it) or square")]
pub struct AspectError(pub String);

impl FromStr for Aspect {
    type Err = AspectError;
    fn from_str(s: &str) -> Result<Aspect, AspectError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "4:3" | "monitor" => Ok(Aspect::Monitor),
            "square" | "1:1" => Ok(Aspect::Square),
            _ => Err(AspectError(s.to_string())),
        }
    }
}

impl Aspect {
    /// The lines a `width` x `height` screen is shown with at factor 1.
    pub fn lines(&self, width: usize, height: usize) -> usize {
        match self {
            Aspect::Monitor => (width * 3 / 4).max(1),
            Aspect::Square => height,
        }
    }

    /// `frame` with its lines stretched to this aspect (nearest line; a
    /// screenshot of what the monitor shows at factor 1).
    pub fn apply(&self, frame: &Frame) -> Frame {
        let lines = self.lines(frame.width, frame.height);
        let mut pixels = Vec::with_capacity(frame.width * lines);
        for y in 0..lines {
            let row = source_line(y, lines, frame.height) * frame.width;
            pixels.extend_from_slice(&frame.pixels[row..row + frame.width]);
        }
        Frame {
            width: frame.width,
            height: lines,
            pixels,
        }
    }
}

/// The screen line shown on line `y` of `shown` lines, for a screen of
/// `height` lines: the nearest before (400 lines on 480: each 5 as 6).
fn source_line(y: usize, shown: usize, height: usize) -> usize {
    (y * height / shown.max(1)).min(height.max(1) - 1)
}

/// How a screen is shown: at a factor, with its lines (of a height) on
/// so many lines of the window (the title says both).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shown {
    /// The factor along the width.
    pub factor: Factor,
    /// The screen's lines, and the window lines they are shown on.
    pub lines: (usize, usize),
}

impl Shown {
    /// How a `width` x `height` screen is shown at `factor` and `aspect`.
    pub fn new(factor: Factor, aspect: Aspect, width: usize, height: usize) -> Shown {
        let (_, lines) = factor.apply(width, aspect.lines(width, height));
        Shown {
            factor,
            lines: (height, lines),
        }
    }
}

impl fmt::Display for Shown {
    /// `scale K`, and `4:3 (400 lines as 480)` when the lines are
    /// stretched.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "scale {}", self.factor)?;
        let (h, shown) = self.lines;
        let (plain, _) = self.factor.apply(h, h);
        if shown != plain {
            write!(f, " 4:3 ({h} lines as {shown})")?;
        }
        Ok(())
    }
}

/// The factor a screen is shown at: `Up(k)` repeats each pixel k times
/// across and down, `Down(k)` keeps every k-th pixel of every k-th row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Factor {
    /// k times larger (1: one window pixel per screen pixel).
    Up(u32),
    /// k times smaller (only when nothing larger fits).
    Down(u32),
}

impl fmt::Display for Factor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Factor::Up(k) => write!(f, "{k}"),
            Factor::Down(k) => write!(f, "1/{k}"),
        }
    }
}

impl Factor {
    /// The size of a `width` x `height` picture at this factor (at least
    /// one pixel each way).
    pub fn apply(&self, width: usize, height: usize) -> (usize, usize) {
        match *self {
            Factor::Up(k) => (width * k as usize, height * k as usize),
            Factor::Down(k) => ((width / k as usize).max(1), (height / k as usize).max(1)),
        }
    }

    /// The largest factor at which `width` x `height` fits into `room`
    /// (integer factors first; a fraction only when 1 does not fit),
    /// at most `cap` times larger.
    pub fn fitting(width: usize, height: usize, room: (usize, usize), cap: u32) -> Factor {
        let fits = |f: Factor| {
            let (w, h) = f.apply(width, height);
            w <= room.0 && h <= room.1
        };
        if let Some(k) = (1..=cap.max(1)).rev().find(|&k| fits(Factor::Up(k))) {
            return Factor::Up(k);
        }
        (2..=MAX_SCALE)
            .map(Factor::Down)
            .find(|&f| fits(f))
            .unwrap_or(Factor::Down(MAX_SCALE))
    }

    /// The factor `scale` gives a `width` x `height` mode on a display of
    /// `screen` pixels (`None`: unknown, taken as large enough for 1).
    pub fn choose(
        scale: Scale,
        width: usize,
        height: usize,
        screen: Option<(usize, usize)>,
    ) -> Factor {
        let room = screen.unwrap_or((width, height));
        match scale {
            Scale::Times(k) => Factor::Up(k.max(1)),
            Scale::Fit => Factor::fitting(width, height, room, MAX_SCALE),
            Scale::Auto => Factor::fitting(width, height, room, 2),
        }
    }
}

/// The factor a frame of `size` is shown at in a window of `window`
/// pixels opened at `factor` for `mode_size`: `factor` for a frame of
/// that size; for another (the text screen in a window opened for a
/// graphics mode) the largest that fits the window.
pub fn factor_for(
    size: (usize, usize),
    factor: Factor,
    aspect: Aspect,
    mode_size: (usize, usize),
    window: (usize, usize),
) -> Factor {
    if size == mode_size {
        factor
    } else {
        Factor::fitting(size.0, aspect.lines(size.0, size.1), window, MAX_SCALE)
    }
}

/// `frame` resampled, nearest neighbour, into `out` to fill a `width` x
/// `height` window: at the factor [`factor_for`] gives, its lines
/// stretched to `aspect`. Returns the size of the pixels written (at most
/// the window's; the window centres them).
pub fn resample_into(
    frame: &Frame,
    shown: (Factor, Aspect),
    mode_size: (usize, usize),
    window: (usize, usize),
    out: &mut Vec<u32>,
) -> (usize, usize) {
    let (factor, aspect) = shown;
    let size = (frame.width, frame.height);
    let factor = factor_for(size, factor, aspect, mode_size, window);
    let lines = aspect.lines(frame.width, frame.height);
    let (w, h) = factor.apply(frame.width, lines);
    let (w, h) = (w.min(window.0).max(1), h.min(window.1).max(1));
    let (fw, fh) = (frame.width.max(1), frame.height.max(1));
    // The lines stretched at factor 1, then each pixel a k x k block.
    let unscaled = |v: usize| match factor {
        Factor::Up(k) => v / k as usize,
        Factor::Down(k) => v * k as usize,
    };
    out.clear();
    out.reserve(w * h);
    for y in 0..h {
        let row = source_line(unscaled(y), lines, fh) * frame.width;
        out.extend((0..w).map(|x| {
            frame
                .pixels
                .get(row + unscaled(x).min(fw - 1))
                .copied()
                .unwrap_or(0)
        }));
    }
    (w, h)
}

/// [`resample_into`] a new buffer: the pixels and their size.
pub fn resample(
    frame: &Frame,
    shown: (Factor, Aspect),
    mode_size: (usize, usize),
    window: (usize, usize),
) -> (Vec<u32>, usize, usize) {
    let mut out = Vec::new();
    let (w, h) = resample_into(frame, shown, mode_size, window, &mut out);
    (out, w, h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_budget_limits_the_scale() {
        assert_eq!(max_scale_for(1280, 1024), 7);
        assert_eq!(max_scale_for(1024, 768), 9);
        assert_eq!(max_scale_for(640, 480), 14);
        assert_eq!(max_scale_for(320, 200), MAX_SCALE);
        for (w, h) in [(1280, 1024), (800, 600), (640, 400)] {
            let k = u64::from(max_scale_for(w, h));
            assert!((w * h) as u64 * k * k * 4 <= MAX_WINDOW_BYTES);
        }
    }

    #[test]
    fn factors_are_chosen_for_the_mode_and_the_screen() {
        use Factor::{Down, Up};
        // (scale, mode width, mode height, screen, factor)
        let cases = [
            // The default doubles small modes when that fits.
            (Scale::Auto, 640, 480, Some((1920, 1080)), Up(2)),
            (Scale::Auto, 640, 480, Some((3840, 2160)), Up(2)),
            (Scale::Auto, 640, 480, Some((1024, 768)), Up(1)),
            (Scale::Auto, 800, 600, Some((1920, 1080)), Up(1)),
            // 1280x1024 on a 1280x1024 screen: 1:1, no longer halved.
            (Scale::Auto, 1280, 1024, Some((1280, 1024)), Up(1)),
            // Below 1 only when 1 does not fit.
            (Scale::Auto, 1280, 1024, Some((1024, 768)), Down(2)),
            (Scale::Auto, 640, 480, None, Up(1)),
            // fit takes the largest factor.
            (Scale::Fit, 640, 480, Some((3840, 2160)), Up(4)),
            (Scale::Fit, 1024, 768, Some((1920, 1080)), Up(1)),
            (Scale::Fit, 1280, 1024, Some((1000, 700)), Down(2)),
            // N is N, whether or not it fits.
            (Scale::Times(3), 1280, 1024, Some((1024, 768)), Up(3)),
        ];
        for (scale, w, h, screen, want) in cases {
            let got = Factor::choose(scale, w, h, screen);
            assert_eq!(got, want, "{scale:?} {w}x{h} on {screen:?}");
        }
        assert_eq!(Up(2).to_string(), "2");
        assert_eq!(Down(2).to_string(), "1/2");
    }

    #[test]
    fn resampling_is_nearest_neighbour() {
        let frame = Frame {
            width: 2,
            height: 2,
            pixels: vec![1, 2, 3, 4],
        };
        let square = Aspect::Square;
        let (p, w, h) = resample(&frame, (Factor::Up(2), square), (2, 2), (4, 4));
        assert_eq!((w, h), (4, 4));
        assert_eq!(p, vec![1, 1, 2, 2, 1, 1, 2, 2, 3, 3, 4, 4, 3, 3, 4, 4]);
        let (p, w, h) = resample(&frame, (Factor::Down(2), square), (2, 2), (1, 1));
        assert_eq!((p, w, h), (vec![1], 1, 1));
        // A frame of another size than the mode's: the largest factor
        // that fits the window.
        let (p, w, h) = resample(&frame, (Factor::Down(2), square), (4, 4), (5, 5));
        assert_eq!((w, h), (4, 4));
        assert_eq!(p[0..4], [1, 1, 2, 2]);
    }

    #[test]
    fn lines_are_stretched_to_four_by_three_as_dosbox_does() {
        // 640x400: each group of 5 lines shown as 6 (the first twice).
        let frame = Frame {
            width: 640,
            height: 400,
            pixels: (0..640 * 400).map(|i| (i / 640) as u32).collect(),
        };
        let at = |factor| resample(&frame, (factor, Aspect::Monitor), (640, 400), (4000, 4000));
        let (p, w, h) = at(Factor::Up(1));
        assert_eq!((w, h), (640, 480));
        let lines: Vec<u32> = (0..12).map(|y| p[y * 640]).collect();
        assert_eq!(lines, [0, 0, 1, 2, 3, 4, 5, 5, 6, 7, 8, 9]);
        // Doubled: the width exactly twice, 960 lines.
        let (p, w, h) = at(Factor::Up(2));
        assert_eq!((w, h), (1280, 960));
        assert_eq!(p[..4], [0; 4]);
        // 720x400 text as 720x540; 640x480 and 800x600 as they are;
        // square keeps the lines.
        assert_eq!(Aspect::Monitor.lines(720, 400), 540);
        assert_eq!(Aspect::Monitor.lines(640, 480), 480);
        assert_eq!(Aspect::Monitor.lines(1280, 1024), 960);
        assert_eq!(Aspect::Square.lines(640, 400), 400);
        let shot = Aspect::Monitor.apply(&frame);
        assert_eq!((shot.width, shot.height), (640, 480));
        assert_eq!(shot.pixels, at(Factor::Up(1)).0);
        // The title says what is applied.
        let shown = Shown::new(Factor::Up(2), Aspect::Monitor, 640, 400);
        assert_eq!(shown.to_string(), "scale 2 4:3 (400 lines as 960)");
        let shown = Shown::new(Factor::Up(2), Aspect::Monitor, 640, 480);
        assert_eq!(shown.to_string(), "scale 2");
        assert_eq!("square".parse::<Aspect>(), Ok(Aspect::Square));
        assert!("wide".parse::<Aspect>().is_err());
    }
}
