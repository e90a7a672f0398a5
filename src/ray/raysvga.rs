//! RAYSVGA: RAY's own VESA layer (Table 3 of the article), built on BIOS
//! calls of the card model and never on its internals.
//!
//! Its code was not printed; DESIGN section 4 defines it. The memory
//! palette is RAYSVGA's own 256x3 buffer: `VESA_LoadColor` writes it,
//! `VESA_ActivatePalette` copies it to the DAC (INT 10h 1012h). Rows go
//! to video memory through the bank window, "in one or two operations".

use std::fmt;

use crate::ray::palette::PaletteSink;
use crate::vesa::bios::{Machine, Regs, VBE_OK};
use crate::vesa::card::CardConfig;
use crate::vesa::modes::{MemoryModel, VesaMode};
use crate::vesa::probe::mode_info_block;

/// Why `VESA_SetMode` failed. Displayed as RAY's `Error` line plus the
/// reason: `Cannot set VESA mode 0x107 (1280x1024): ...`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("Cannot set VESA mode {mode:#x} ({width}x{height}): {reason}")]
pub struct SetModeError {
    /// The mode asked for.
    pub mode: u16,
    /// The width asked for.
    pub width: u16,
    /// The height asked for.
    pub height: u16,
    /// Why.
    pub reason: SetModeReason,
}

/// The reason in a [`SetModeError`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SetModeReason {
    /// 4F01h failed: the BIOS does not know the mode.
    Unknown,
    /// The mode is a 16-colour planar mode; RAY draws only in 256 colours.
    SixteenColors,
    /// ModeAttributes bit 0 is clear: the memory cannot hold the mode.
    NoMemory {
        /// Video memory of the card, KiB.
        have_kib: u32,
        /// Bytes one page of the mode needs.
        need_bytes: u32,
    },
    /// The mode's resolution is not the one asked for.
    Resolution {
        /// XResolution reported.
        width: u16,
        /// YResolution reported.
        height: u16,
    },
    /// 4F02h returned a failure status.
    SetFailed(u16),
}

impl fmt::Display for SetModeReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SetModeReason::Unknown => write!(f, "the VESA BIOS does not support this mode"),
            SetModeReason::SixteenColors => write!(
                f,
                "it is a 16-colour planar mode and RAY draws only in the 256-colour modes 0x100, 0x101, 0x103, 0x105, 0x107"
            ),
            SetModeReason::NoMemory {
                have_kib,
                need_bytes,
            } => write!(
                f,
                "the card's {have_kib} KiB of video memory cannot hold it ({need_bytes} bytes, {} KiB needed)",
                need_bytes.div_ceil(1024)
            ),
            SetModeReason::Resolution { width, height } => {
                write!(f, "the mode is {width}x{height}")
            }
            SetModeReason::SetFailed(ax) => write!(f, "function 4F02h failed (AX={ax:04X}h)"),
        }
    }
}

/// RAY's VESA routines (Table 3) and the program's other screen calls, as
/// `Scene::RayTrace` uses them. [`RaySvga`] implements it on the card;
/// wrappers (a call log, a window) decorate it.
pub trait RayScreen: PaletteSink {
    /// `VESA_SetMode(Mode, GetMaxX, GetMaxY)`.
    fn set_mode(&mut self, mode: u16, width: u16, height: u16) -> Result<(), SetModeError>;
    /// `VESA_LoadBlackPalette()`.
    fn load_black_palette(&mut self);
    /// `VESA_LoadBWPalette()`.
    fn load_bw_palette(&mut self);
    /// `VESA_WritePixel(x, y, n, color)`: one line of `pixels.len()` pixels.
    fn write_pixel(&mut self, x: u16, y: u16, pixels: &[u8]);
    /// `Beep()`.
    fn beep(&mut self) {}
    /// `getchar()` of `RayTrace` when no file name is given.
    fn wait_key(&mut self) {}
    /// `VESA_ShowPalette()`.
    fn show_palette(&mut self);
    /// `VESA_Close()`: back to text mode.
    fn close(&mut self);
}

/// What the screen showed when RAY left graphics (just before
/// `VESA_Close`): the displayed page and the DAC.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Capture {
    /// The mode.
    pub mode: VesaMode,
    /// YResolution rows of BytesPerScanLine bytes from offset 0, read back
    /// through the BIOS window.
    pub vram: Vec<u8>,
    /// The DAC registers (6-bit R, G, B).
    pub dac: [[u8; 3]; 256],
}

/// The state `VESA_SetMode` remembers from the ModeInfoBlock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct ModeState {
    mode: VesaMode,
    granularity: u32,
    window_size: u32,
    segment: u16,
    bytes_per_line: u32,
}

/// Where RAYSVGA puts its BIOS buffers in conventional memory.
const SCRATCH_SEGMENT: u16 = 0x9000;

/// RAYSVGA on a [`Machine`].
#[derive(Debug, Clone)]
pub struct RaySvga {
    /// The machine (card, memory, BIOS).
    pub machine: Machine,
    /// RAYSVGA's memory palette (6-bit values).
    pub memory_palette: [[u8; 3]; 256],
    state: Option<ModeState>,
    bank: Option<u16>,
    capture: Option<Capture>,
    bank_switches: u64,
}

impl RaySvga {
    /// RAYSVGA on a fresh machine with a card built as `config`.
    pub fn new(config: CardConfig) -> RaySvga {
        RaySvga {
            machine: Machine::new(config),
            memory_palette: [[0; 3]; 256],
            state: None,
            bank: None,
            capture: None,
            bank_switches: 0,
        }
    }

    /// `VESA_GetMode()`: 4F03h.
    pub fn get_mode(&mut self) -> u16 {
        let mut r = Regs {
            ax: 0x4F03,
            ..Regs::default()
        };
        self.machine.int10(&mut r);
        r.bx & 0x3FFF
    }

    /// The screen as it was just before `VESA_Close` (`None` before).
    pub fn capture(&self) -> Option<&Capture> {
        self.capture.as_ref()
    }

    /// Takes the screen as it was just before `VESA_Close` (`None` before,
    /// and after it has been taken).
    pub fn take_capture(&mut self) -> Option<Capture> {
        self.capture.take()
    }

    /// How many times RAYSVGA moved the window (4F05h calls).
    pub fn bank_switches(&self) -> u64 {
        self.bank_switches
    }

    /// Moves window A with 4F05h when `position` is not where it is.
    fn select_bank(&mut self, position: u16) {
        if self.bank == Some(position) {
            return;
        }
        let mut r = Regs {
            ax: 0x4F05,
            bx: 0x0000,
            dx: position,
            ..Regs::default()
        };
        self.machine.int10(&mut r);
        self.bank_switches += 1;
        self.bank = (r.ax == VBE_OK).then_some(position);
    }

    /// `VESA_PutPixel(x, y, color)`.
    pub fn put_pixel(&mut self, x: u16, y: u16, color: u8) {
        self.write_pixel(x, y, &[color]);
    }

    /// The displayed page, read back through the window: YResolution rows
    /// of BytesPerScanLine bytes from offset 0.
    pub fn read_page(&mut self) -> Vec<u8> {
        let Some(s) = self.state else {
            return Vec::new();
        };
        let total = s.bytes_per_line * s.mode.height as u32;
        let mut out = Vec::with_capacity(total as usize);
        let mut offset = 0u32;
        while offset < total {
            let position = (offset / s.granularity) as u16;
            let within = offset % s.granularity;
            self.select_bank(position);
            let n = (s.window_size - within).min(total - offset);
            self.machine
                .read_block_into(s.segment, within as u16, n as usize, &mut out);
            offset += n;
        }
        out
    }
}

impl PaletteSink for RaySvga {
    /// `VESA_LoadColor(i, R, G, B)`: the memory palette only (each `int`
    /// stored in a byte).
    fn load_color(&mut self, index: u8, r: i32, g: i32, b: i32) {
        self.memory_palette[index as usize] = [r as u8, g as u8, b as u8];
    }

    /// `VESA_ActivatePalette()`: the memory palette to the DAC with INT 10h
    /// 1012h (ES:DX in conventional memory).
    fn activate_palette(&mut self) {
        let bytes: Vec<u8> = self.memory_palette.iter().flatten().copied().collect();
        self.machine.write_block(SCRATCH_SEGMENT, 0x0400, &bytes);
        let mut r = Regs {
            ax: 0x1012,
            bx: 0,
            cx: 256,
            dx: 0x0400,
            es: SCRATCH_SEGMENT,
            di: 0,
        };
        self.machine.int10(&mut r);
    }
}

impl RayScreen for RaySvga {
    /// `VESA_SetMode`: 4F01h into a buffer at ES:DI, checks, then 4F02h.
    fn set_mode(&mut self, mode: u16, width: u16, height: u16) -> Result<(), SetModeError> {
        let fail = |reason| SetModeError {
            mode,
            width,
            height,
            reason,
        };
        let info = mode_info_block(&mut self.machine, mode, SCRATCH_SEGMENT)
            .map_err(|_| fail(SetModeReason::Unknown))?;
        let word = |at: usize| u16::from_le_bytes([info[at], info[at + 1]]);
        let (x_res, y_res) = (word(0x12), word(0x14));
        if info[0x1B] != MemoryModel::Packed.code() || info[0x19] != 8 {
            return Err(fail(SetModeReason::SixteenColors));
        }
        if word(0x00) & 1 == 0 {
            return Err(fail(SetModeReason::NoMemory {
                have_kib: self.machine.card.config.vram_kib,
                need_bytes: word(0x10) as u32 * y_res as u32,
            }));
        }
        if (x_res, y_res) != (width, height) {
            return Err(fail(SetModeReason::Resolution {
                width: x_res,
                height: y_res,
            }));
        }
        let mut r = Regs {
            ax: 0x4F02,
            bx: mode,
            ..Regs::default()
        };
        self.machine.int10(&mut r);
        if r.ax != VBE_OK {
            return Err(fail(SetModeReason::SetFailed(r.ax)));
        }
        let vesa_mode = VesaMode::find(mode).ok_or_else(|| fail(SetModeReason::Unknown))?;
        self.state = Some(ModeState {
            mode: vesa_mode,
            granularity: word(0x04) as u32 * 1024,
            window_size: word(0x06) as u32 * 1024,
            segment: word(0x08),
            bytes_per_line: word(0x10) as u32,
        });
        self.bank = None;
        self.capture = None;
        Ok(())
    }

    fn load_black_palette(&mut self) {
        self.memory_palette = [[0; 3]; 256];
    }

    fn load_bw_palette(&mut self) {
        for (i, entry) in self.memory_palette.iter_mut().enumerate() {
            *entry = [(i >> 2) as u8; 3];
        }
    }

    /// `VESA_WritePixel`: offset `y*BytesPerScanLine + x`; the window is
    /// moved only when the bank changes; one copy up to the end of the
    /// window, and a second one after a switch if the line crosses it.
    fn write_pixel(&mut self, x: u16, y: u16, pixels: &[u8]) {
        let Some(s) = self.state else { return };
        let mut offset = y as u32 * s.bytes_per_line + x as u32;
        let mut rest = pixels;
        while !rest.is_empty() {
            let position = (offset / s.granularity) as u16;
            let within = offset % s.granularity;
            self.select_bank(position);
            let n = ((s.window_size - within) as usize).min(rest.len());
            self.machine
                .write_block(s.segment, within as u16, &rest[..n]);
            rest = &rest[n..];
            offset += n as u32;
        }
    }

    /// `VESA_ShowPalette()`: one full-width band per palette entry, entry
    /// `i` on rows `i*H/256 .. (i+1)*H/256`.
    fn show_palette(&mut self) {
        let Some(s) = self.state else { return };
        let (w, h) = (s.mode.width as u32, s.mode.height as u32);
        for i in 0..256u32 {
            let line = vec![i as u8; w as usize];
            for y in i * h / 256..(i + 1) * h / 256 {
                self.write_pixel(0, y as u16, &line);
            }
        }
    }

    /// `VESA_Close()`: INT 10h AX=0003h. The screen as it was is kept as
    /// the [`Capture`].
    fn close(&mut self) {
        if let Some(s) = self.state {
            let vram = self.read_page();
            self.capture = Some(Capture {
                mode: s.mode,
                vram,
                dac: self.machine.card.dac.regs,
            });
        }
        let mut r = Regs {
            ax: 0x0003,
            ..Regs::default()
        };
        self.machine.int10(&mut r);
        self.state = None;
        self.bank = None;
    }
}

/// One call RAY made to its VESA layer, as the reference call log
/// (`ray1.log`) writes it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Call {
    /// `VESA_SetMode`.
    SetMode(u16),
    /// `VESA_LoadBlackPalette`.
    LoadBlackPalette,
    /// `VESA_LoadBWPalette`.
    LoadBwPalette,
    /// `VESA_LoadColor(i, r, g, b)`: `load I R G B`.
    LoadColor(u8, i32, i32, i32),
    /// `VESA_ActivatePalette`: `activate`.
    Activate,
    /// `VESA_WritePixel` of screen row `y`: `row Y`.
    Row(u16),
    /// `Beep`.
    Beep,
    /// The key wait (`getchar`).
    WaitKey,
    /// `VESA_ShowPalette`.
    ShowPalette,
    /// `VESA_Close`.
    Close,
}

impl Call {
    /// The line of the reference call log, for the calls it records
    /// (`activate`, `load`, `row`).
    pub fn log_line(&self) -> Option<String> {
        match *self {
            Call::LoadColor(i, r, g, b) => Some(format!("load {i} {r} {g} {b}")),
            Call::Activate => Some("activate".to_string()),
            Call::Row(y) => Some(format!("row {y}")),
            _ => None,
        }
    }

    /// The call's line in the style of the reference call log, for every
    /// call: the reference lines as [`log_line`](Self::log_line) gives
    /// them, and `setmode M` (decimal), `blackpalette`, `bwpalette`,
    /// `beep`, `waitkey`, `showpalette`, `close` for the calls it lacks.
    pub fn line(&self) -> String {
        match *self {
            Call::SetMode(mode) => format!("setmode {mode}"),
            Call::LoadBlackPalette => "blackpalette".to_string(),
            Call::LoadBwPalette => "bwpalette".to_string(),
            Call::Beep => "beep".to_string(),
            Call::WaitKey => "waitkey".to_string(),
            Call::ShowPalette => "showpalette".to_string(),
            Call::Close => "close".to_string(),
            _ => self.log_line().unwrap_or_default(),
        }
    }
}

/// A [`RayScreen`] that records every call before passing it on.
#[derive(Debug, Clone)]
pub struct CallLog<S> {
    /// The screen the calls go to.
    pub inner: S,
    /// The calls, in order.
    pub calls: Vec<Call>,
}

impl<S> CallLog<S> {
    /// Wraps `inner`.
    pub fn new(inner: S) -> Self {
        CallLog {
            inner,
            calls: Vec::new(),
        }
    }

    /// The reference call log: one line per `activate`, `load`, `row`.
    pub fn log_text(&self) -> String {
        self.calls
            .iter()
            .filter_map(Call::log_line)
            .map(|l| l + "\n")
            .collect()
    }
}

impl<S: PaletteSink> PaletteSink for CallLog<S> {
    fn load_color(&mut self, index: u8, r: i32, g: i32, b: i32) {
        self.calls.push(Call::LoadColor(index, r, g, b));
        self.inner.load_color(index, r, g, b);
    }
    fn activate_palette(&mut self) {
        self.calls.push(Call::Activate);
        self.inner.activate_palette();
    }
}

impl<S: RayScreen> RayScreen for CallLog<S> {
    fn set_mode(&mut self, mode: u16, width: u16, height: u16) -> Result<(), SetModeError> {
        self.calls.push(Call::SetMode(mode));
        self.inner.set_mode(mode, width, height)
    }
    fn load_black_palette(&mut self) {
        self.calls.push(Call::LoadBlackPalette);
        self.inner.load_black_palette();
    }
    fn load_bw_palette(&mut self) {
        self.calls.push(Call::LoadBwPalette);
        self.inner.load_bw_palette();
    }
    fn write_pixel(&mut self, x: u16, y: u16, pixels: &[u8]) {
        self.calls.push(Call::Row(y));
        self.inner.write_pixel(x, y, pixels);
    }
    fn beep(&mut self) {
        self.calls.push(Call::Beep);
        self.inner.beep();
    }
    fn wait_key(&mut self) {
        self.calls.push(Call::WaitKey);
        self.inner.wait_key();
    }
    fn show_palette(&mut self) {
        self.calls.push(Call::ShowPalette);
        self.inner.show_palette();
    }
    fn close(&mut self) {
        self.calls.push(Call::Close);
        self.inner.close();
    }
}
