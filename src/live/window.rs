//! The minifb window (cargo feature `window`): draws the frames it is
//! given at the [scale](crate::live::scale) chosen for the display, and
//! reports the keys; its X11 `WM_CLASS` is `vesaray`. No emulation here:
//! the frames come from [`crate::vesa::screen::frame`] through
//! [`crate::live::play::Live`].

use minifb::{Key, KeyRepeat, ScaleMode, WindowOptions};

use crate::live::play::{Display, Input, Seek};
use crate::live::scale::{factor_for, resample_into, Aspect, Factor, Scale, Shown};
use crate::vesa::screen::{Frame, TEXT_SIZE};

/// Why the window could not be opened (usually: no display).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot open a window: {0}")]
pub struct WindowError(pub String);

/// A window showing the emulated screen.
pub struct Window {
    window: minifb::Window,
    factor: Factor,
    aspect: Aspect,
    mode_size: (usize, usize),
    size: (usize, usize),
    title: String,
    buffer: Vec<u32>,
}

/// The X11 name and class of the window (`WM_CLASS`), for window
/// managers and `xprop`.
pub const WM_CLASS: &str = "vesaray";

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

/// Sets `WM_CLASS` of the X window `id` (minifb does not) through a
/// connection of its own: properties live on the server, so any client
/// may set them. Nothing happens if the display cannot be opened.
#[cfg(all(unix, not(target_os = "macos")))]
#[allow(clippy::expect_used, reason = "a constant without NUL")]
fn set_wm_class(id: std::os::raw::c_ulong) {
    let Ok(xlib) = x11_dl::xlib::Xlib::open() else {
        return;
    };
    let name = std::ffi::CString::new(WM_CLASS).expect("no NUL in the class");
    // SAFETY: plain Xlib calls on a display opened and closed here; the
    // pointer is checked for null before use, and the hint's strings
    // outlive the call.
    unsafe {
        let display = (xlib.XOpenDisplay)(std::ptr::null());
        if display.is_null() {
            return;
        }
        let mut hint = x11_dl::xlib::XClassHint {
            res_name: name.as_ptr() as *mut _,
            res_class: name.as_ptr() as *mut _,
        };
        (xlib.XSetClassHint)(display, id, &mut hint);
        (xlib.XSync)(display, 0);
        (xlib.XCloseDisplay)(display);
    }
}

#[cfg(not(all(unix, not(target_os = "macos"))))]
fn set_wm_class(_: std::os::raw::c_ulong) {}

impl Window {
    /// Opens a window for a `width` x `height` screen shown at `aspect`,
    /// at the factor `scale` gives on this display.
    pub fn open(
        width: usize,
        height: usize,
        title: &str,
        scale: Scale,
        aspect: Aspect,
    ) -> Result<Window, WindowError> {
        // Room for the text screen too (720x400, shown 720x540 at 4:3)
        // at the same factor, as RAY ends on it: the mode is centred.
        let (text_w, text_h) = TEXT_SIZE;
        let room = (
            width.max(text_w),
            aspect
                .lines(width, height)
                .max(aspect.lines(text_w, text_h)),
        );
        let factor = Factor::choose(scale, room.0, room.1, screen_size());
        let size = factor.apply(room.0, room.1);
        let options = WindowOptions {
            scale_mode: ScaleMode::Center,
            ..WindowOptions::default()
        };
        let mut window = minifb::Window::new(title, size.0, size.1, options)
            // minifb gives its reason only in the Debug form.
            .map_err(|e| WindowError(format!("{e:?}")))?;
        window.set_target_fps(0);
        set_wm_class(window.get_window_handle() as std::os::raw::c_ulong);
        Ok(Window {
            window,
            factor,
            aspect,
            mode_size: (width, height),
            size,
            title: title.to_string(),
            buffer: Vec::new(),
        })
    }
}

/// What `key` does ([`crate::live::play::KEY_TABLE`]); `None` for the
/// modifiers alone (Ctrl-F11 is F11; Shift is not "a key").
fn input_of(key: Key) -> Option<Input> {
    Some(match key {
        Key::Escape => Input::Quit,
        Key::P | Key::Pause => Input::Pause,
        Key::F5 => Input::Save,
        Key::F11 | Key::Minus | Key::NumPadMinus => Input::Slower,
        Key::F12 | Key::Equal | Key::NumPadPlus => Input::Faster,
        Key::Right => Input::Seek(Seek::NextRows),
        Key::Left => Input::Seek(Seek::PreviousRows),
        Key::PageDown => Input::Seek(Seek::NextActivation),
        Key::End => Input::Seek(Seek::End),
        Key::T => Input::Seek(Seek::Text),
        Key::LeftShift
        | Key::RightShift
        | Key::LeftCtrl
        | Key::RightCtrl
        | Key::LeftAlt
        | Key::RightAlt
        | Key::LeftSuper
        | Key::RightSuper
        | Key::CapsLock
        | Key::NumLock => return None,
        _ => Input::Key,
    })
}

impl Display for Window {
    fn show(&mut self, frame: &Frame, title: &str) -> Vec<Input> {
        if title != self.title {
            self.window.set_title(title);
            self.title = title.to_string();
        }
        let (w, h) = resample_into(
            frame,
            (self.factor, self.aspect),
            self.mode_size,
            self.size,
            &mut self.buffer,
        );
        let result = self.window.update_with_buffer(&self.buffer, w, h);
        if result.is_err() || !self.window.is_open() {
            return vec![Input::Quit];
        }
        self.window
            .get_keys_pressed(KeyRepeat::No)
            .into_iter()
            .filter_map(input_of)
            .collect()
    }

    fn shown(&self, width: usize, height: usize) -> Option<Shown> {
        let factor = factor_for(
            (width, height),
            self.factor,
            self.aspect,
            self.mode_size,
            self.size,
        );
        Some(Shown::new(factor, self.aspect, width, height))
    }
}
