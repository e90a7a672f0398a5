//! The minifb window (cargo feature `window`): draws the frames it is
//! given and reports the keys. No emulation here: the frames come from
//! [`crate::vesa::screen::frame`] through [`crate::live::play::Live`].

use minifb::{Key, KeyRepeat, ScaleMode, WindowOptions};

use crate::live::play::{Display, Input};
use crate::vesa::screen::Frame;

/// Why the window could not be opened (usually: no display).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot open a window: {0}")]
pub struct WindowError(pub String);

/// A window showing the emulated screen.
pub struct Window {
    window: minifb::Window,
    scale: usize,
    title: String,
    buffer: Vec<u32>,
}

/// Size of the X screen, if it can be asked.
#[cfg(all(unix, not(target_os = "macos")))]
fn screen_size() -> Option<(usize, usize)> {
    let xlib = x11_dl::xlib::Xlib::open().ok()?;
    // SAFETY: plain Xlib calls on a display opened and closed here; the
    // pointer is checked for null before use.
    unsafe {
        let display = (xlib.XOpenDisplay)(std::ptr::null());
        if display.is_null() {
            return None;
        }
        let screen = (xlib.XDefaultScreen)(display);
        let w = (xlib.XDisplayWidth)(display, screen);
        let h = (xlib.XDisplayHeight)(display, screen);
        (xlib.XCloseDisplay)(display);
        Some((usize::try_from(w).ok()?, usize::try_from(h).ok()?))
    }
}

#[cfg(not(all(unix, not(target_os = "macos"))))]
fn screen_size() -> Option<(usize, usize)> {
    None
}

/// The smallest integer factor by which a `width` x `height` picture
/// fits a screen of `screen` (leaving room for a title bar).
pub fn fit_factor(width: usize, height: usize, screen: Option<(usize, usize)>) -> usize {
    let Some((sw, sh)) = screen else { return 1 };
    let sh = sh.saturating_sub(48).max(1);
    (1..=16)
        .find(|k| width / k <= sw && height / k <= sh)
        .unwrap_or(16)
}

impl Window {
    /// Opens a window for a `width` x `height` screen, scaled down by an
    /// integer factor when the display is smaller.
    pub fn open(width: usize, height: usize, title: &str) -> Result<Window, WindowError> {
        let scale = fit_factor(width, height, screen_size());
        let options = WindowOptions {
            scale_mode: ScaleMode::Stretch,
            ..WindowOptions::default()
        };
        let mut window = minifb::Window::new(title, width / scale, height / scale, options)
            // minifb gives its reason only in the Debug form.
            .map_err(|e| WindowError(format!("{e:?}")))?;
        window.set_target_fps(0);
        Ok(Window {
            window,
            scale,
            title: title.to_string(),
            buffer: Vec::new(),
        })
    }

    /// The factor the screen is scaled down by.
    pub fn scale(&self) -> usize {
        self.scale
    }
}

impl Display for Window {
    fn show(&mut self, frame: &Frame, title: &str) -> Vec<Input> {
        if title != self.title {
            self.window.set_title(title);
            self.title = title.to_string();
        }
        let k = self.scale;
        let (w, h) = ((frame.width / k).max(1), (frame.height / k).max(1));
        let result = if k == 1 {
            self.window
                .update_with_buffer(&frame.pixels, frame.width, frame.height)
        } else {
            // Nearest-neighbour sampling: every k-th pixel of every k-th row.
            self.buffer.clear();
            for y in 0..h {
                let row = &frame.pixels[y * k * frame.width..];
                self.buffer.extend((0..w).map(|x| row[x * k]));
            }
            self.window.update_with_buffer(&self.buffer, w, h)
        };
        if result.is_err() || !self.window.is_open() {
            return vec![Input::Quit];
        }
        self.window
            .get_keys_pressed(KeyRepeat::No)
            .into_iter()
            .map(|key| match key {
                Key::Escape => Input::Quit,
                Key::Space => Input::Pause,
                Key::S => Input::Save,
                _ => Input::Key,
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn large_modes_are_scaled_down_to_fit() {
        assert_eq!(fit_factor(640, 480, Some((1024, 768))), 1);
        assert_eq!(fit_factor(1280, 1024, Some((1024, 768))), 2);
        assert_eq!(fit_factor(1280, 1024, None), 1);
    }
}
