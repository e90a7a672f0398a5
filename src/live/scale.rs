//! How big the window shows the emulated screen (`--scale N|fit`): the
//! factor chosen for a mode and a display, and the nearest-neighbour
//! resampling of a frame by it. Pure functions, tested without a display.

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

/// `frame` resampled, nearest neighbour, into `out` to fill a `width` x
/// `height` window: at `factor` when the frame is the size the window was
/// opened for (`mode_size`); a frame of another size (the 640x400 text
/// screen in a window opened for a graphics mode) at the largest factor
/// that fits the window. Returns the size of the pixels written (at most
/// the window's; the window centres them).
pub fn resample_into(
    frame: &Frame,
    factor: Factor,
    mode_size: (usize, usize),
    window: (usize, usize),
    out: &mut Vec<u32>,
) -> (usize, usize) {
    let factor = if (frame.width, frame.height) == mode_size {
        factor
    } else {
        Factor::fitting(frame.width, frame.height, window, MAX_SCALE)
    };
    let (w, h) = factor.apply(frame.width, frame.height);
    let (w, h) = (w.min(window.0).max(1), h.min(window.1).max(1));
    let (fw, fh) = (frame.width.max(1), frame.height.max(1));
    let source = |v: usize| match factor {
        Factor::Up(k) => v / k as usize,
        Factor::Down(k) => v * k as usize,
    };
    out.clear();
    out.reserve(w * h);
    for y in 0..h {
        let row = source(y).min(fh - 1) * frame.width;
        out.extend((0..w).map(|x| {
            frame
                .pixels
                .get(row + source(x).min(fw - 1))
                .copied()
                .unwrap_or(0)
        }));
    }
    (w, h)
}

/// [`resample_into`] a new buffer: the pixels and their size.
pub fn resample(
    frame: &Frame,
    factor: Factor,
    mode_size: (usize, usize),
    window: (usize, usize),
) -> (Vec<u32>, usize, usize) {
    let mut out = Vec::new();
    let (w, h) = resample_into(frame, factor, mode_size, window, &mut out);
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
        let (p, w, h) = resample(&frame, Factor::Up(2), (2, 2), (4, 4));
        assert_eq!((w, h), (4, 4));
        assert_eq!(p, vec![1, 1, 2, 2, 1, 1, 2, 2, 3, 3, 4, 4, 3, 3, 4, 4]);
        let (p, w, h) = resample(&frame, Factor::Down(2), (2, 2), (1, 1));
        assert_eq!((p, w, h), (vec![1], 1, 1));
        // A frame of another size than the mode's: the largest factor
        // that fits the window.
        let (p, w, h) = resample(&frame, Factor::Down(2), (4, 4), (5, 5));
        assert_eq!((w, h), (4, 4));
        assert_eq!(p[0..4], [1, 1, 2, 2]);
    }
}
