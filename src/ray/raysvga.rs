//! RAYSVGA: RAY's own VESA layer (Table 3 of the article), built on BIOS
//! calls of the card model and never on its internals: [`RaySvga`] is
//! written for any [`PcBus`] (INT 10h, ports, memory), so its code has no
//! path to the card.
//!
//! Its code was not printed; DESIGN section 4 defines it. The memory
//! palette is RAYSVGA's own 256x3 buffer: `VESA_LoadColor` writes it,
//! `VESA_ActivatePalette` copies it to the DAC (INT 10h 1012h). Rows go
//! to video memory through the bank window, "in one or two operations".

use std::fmt;

use crate::ray::palette::PaletteSink;
use crate::vesa::banked::BankedWindow;
use crate::vesa::bios::{Machine, Regs, VBE_OK};
use crate::vesa::bus::PcBus;
use crate::vesa::card::CardConfig;
use crate::vesa::info::ModeInfo;
use crate::vesa::modes::{MemoryModel, VesaMode};
use crate::vesa::probe::{mode_info, vbe_info};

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

impl SetModeReason {
    /// [`SetModeReason::NoMemory`] for the mode `info` describes (its page
    /// of `BytesPerScanLine * YResolution` bytes in each plane), with the
    /// memory 4F00h reports (TotalMemory, 64 KiB units; its buffer at
    /// `segment:0000`).
    pub fn no_memory<B: PcBus + ?Sized>(
        machine: &mut B,
        info: &ModeInfo,
        segment: u16,
    ) -> SetModeReason {
        let total = vbe_info(machine, segment).map_or(0, |v| v.total_memory);
        SetModeReason::NoMemory {
            have_kib: u32::from(total) * 64,
            need_bytes: u32::from(info.bytes_per_scan_line)
                * u32::from(info.y_resolution)
                * u32::from(info.number_of_planes),
        }
    }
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
    /// through the BIOS window (empty if not asked for:
    /// [`RaySvga::set_page_capture`]).
    pub vram: Vec<u8>,
    /// The DAC registers (6-bit R, G, B).
    pub dac: [[u8; 3]; 256],
}

/// The state `VESA_SetMode` remembers from the ModeInfoBlock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct ModeState {
    mode: VesaMode,
    bytes_per_line: u32,
    window: BankedWindow,
}

/// Where RAYSVGA puts its BIOS buffers in conventional memory.
const SCRATCH_SEGMENT: u16 = 0x9000;
/// The offset of the DAC buffer (1012h, 1017h) in [`SCRATCH_SEGMENT`].
const DAC_BUFFER: u16 = 0x0400;

/// RAYSVGA on the bus `B` of a PC, a [`Machine`] unless said otherwise.
///
/// Its methods see the machine only as a [`PcBus`]; whoever drives RAYSVGA
/// reaches the card through [`machine`](RaySvga::machine) or
/// [`into_machine`](RaySvga::into_machine), and the field itself is
/// private:
///
/// ```compile_fail
/// use vesaray::ray::RaySvga;
/// use vesaray::vesa::CardConfig;
///
/// let svga = RaySvga::new(CardConfig::default());
/// let _ = &svga.machine.card;
/// ```
#[derive(Debug, Clone)]
pub struct RaySvga<B = Machine> {
    /// The machine, as a bus (BIOS, ports, memory).
    machine: B,
    /// RAYSVGA's memory palette (6-bit values).
    pub memory_palette: [[u8; 3]; 256],
    state: Option<ModeState>,
    capture: Option<Capture>,
    /// Window moves of the modes set before the current one.
    past_switches: u64,
    /// Whether `VESA_Close` reads the displayed page into the capture
    /// ([`RaySvga::set_page_capture`]).
    capture_page: bool,
}

impl RaySvga {
    /// RAYSVGA on a fresh machine with a card built as `config`.
    pub fn new(config: CardConfig) -> RaySvga {
        RaySvga::on(Machine::new(config))
    }
}

impl<B: PcBus> RaySvga<B> {
    /// RAYSVGA on `machine`, with no mode set yet.
    pub fn on(machine: B) -> RaySvga<B> {
        RaySvga {
            machine,
            memory_palette: [[0; 3]; 256],
            state: None,
            capture: None,
            past_switches: 0,
            capture_page: true,
        }
    }

    /// Whether `VESA_Close` reads the displayed page back into the
    /// [`Capture`] (the default) or leaves [`Capture::vram`] empty: a run
    /// that writes neither the video memory nor the screen saves the read
    /// (at 640x480, a 300 KiB copy into fresh memory: 75 page faults).
    /// The DAC is captured either way; RAY's own calls are the same.
    pub fn set_page_capture(&mut self, keep: bool) {
        self.capture_page = keep;
    }

    /// The machine RAYSVGA runs on.
    pub fn machine(&self) -> &B {
        &self.machine
    }

    /// The machine RAYSVGA runs on, for a caller that changes it behind
    /// RAYSVGA's back (a test, a replayed keystroke).
    pub fn machine_mut(&mut self) -> &mut B {
        &mut self.machine
    }

    /// The machine, RAYSVGA put away.
    pub fn into_machine(self) -> B {
        self.machine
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
        self.past_switches + self.state.map_or(0, |s| s.window.moves())
    }

    /// Forgets the mode (and with it where the window is).
    fn leave_mode(&mut self) {
        if let Some(s) = self.state.take() {
            self.past_switches += s.window.moves();
        }
    }

    /// `VESA_PutPixel(x, y, color)`.
    pub fn put_pixel(&mut self, x: u16, y: u16, color: u8) {
        self.write_pixel(x, y, &[color]);
    }

    /// The displayed page, read back through the window: YResolution rows
    /// of BytesPerScanLine bytes from offset 0.
    pub fn read_page(&mut self) -> Vec<u8> {
        let Some(s) = self.state.as_mut() else {
            return Vec::new();
        };
        let total = s.bytes_per_line * s.mode.height as u32;
        let mut out = Vec::with_capacity(total as usize);
        s.window.read_into(&mut self.machine, 0, total, &mut out);
        out
    }

    /// The DAC registers, read back with INT 10h 1017h (ES:DX in
    /// conventional memory).
    fn read_dac(&mut self) -> [[u8; 3]; 256] {
        self.dac_block(0x1017);
        let bytes = self.machine.read_block(SCRATCH_SEGMENT, DAC_BUFFER, 768);
        let mut dac = [[0; 3]; 256];
        for (entry, rgb) in dac.iter_mut().zip(bytes.chunks_exact(3)) {
            entry.copy_from_slice(rgb);
        }
        dac
    }

    /// INT 10h `ax` (1012h set, 1017h read) for all 256 DAC registers, with
    /// the buffer at ES:DX = [`SCRATCH_SEGMENT`]:[`DAC_BUFFER`].
    fn dac_block(&mut self, ax: u16) {
        let mut r = Regs {
            ax,
            bx: 0,
            cx: 256,
            dx: DAC_BUFFER,
            es: SCRATCH_SEGMENT,
            di: 0,
        };
        self.machine.int10(&mut r);
    }
}

impl<B: PcBus> PaletteSink for RaySvga<B> {
    /// `VESA_LoadColor(i, R, G, B)`: the memory palette only (each `int`
    /// stored in a byte).
    fn load_color(&mut self, index: u8, r: i32, g: i32, b: i32) {
        self.memory_palette[index as usize] = [r as u8, g as u8, b as u8];
    }

    /// `VESA_ActivatePalette()`: the memory palette to the DAC with INT 10h
    /// 1012h (ES:DX in conventional memory).
    fn activate_palette(&mut self) {
        let bytes: Vec<u8> = self.memory_palette.iter().flatten().copied().collect();
        self.machine
            .write_block(SCRATCH_SEGMENT, DAC_BUFFER, &bytes);
        self.dac_block(0x1012);
    }
}

impl<B: PcBus> RayScreen for RaySvga<B> {
    /// `VESA_SetMode`: 4F01h into a buffer at ES:DI, checks, then 4F02h.
    fn set_mode(&mut self, mode: u16, width: u16, height: u16) -> Result<(), SetModeError> {
        let fail = |reason| SetModeError {
            mode,
            width,
            height,
            reason,
        };
        let info = mode_info(&mut self.machine, mode, SCRATCH_SEGMENT)
            .map_err(|_| fail(SetModeReason::Unknown))?;
        if info.memory_model != MemoryModel::Packed.code() || info.bits_per_pixel != 8 {
            return Err(fail(SetModeReason::SixteenColors));
        }
        if !info.supported() {
            return Err(fail(SetModeReason::no_memory(
                &mut self.machine,
                &info,
                SCRATCH_SEGMENT,
            )));
        }
        if (info.x_resolution, info.y_resolution) != (width, height) {
            return Err(fail(SetModeReason::Resolution {
                width: info.x_resolution,
                height: info.y_resolution,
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
        self.leave_mode();
        self.state = Some(ModeState {
            mode: vesa_mode,
            bytes_per_line: u32::from(info.bytes_per_scan_line),
            window: BankedWindow::new(&info),
        });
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
        let Some(s) = self.state.as_mut() else { return };
        let address = y as u32 * s.bytes_per_line + x as u32;
        s.window.write(&mut self.machine, address, pixels);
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
            let vram = if self.capture_page {
                self.read_page()
            } else {
                Vec::new()
            };
            let dac = self.read_dac();
            self.capture = Some(Capture {
                mode: s.mode,
                vram,
                dac,
            });
        }
        let mut r = Regs {
            ax: 0x0003,
            ..Regs::default()
        };
        self.machine.int10(&mut r);
        self.leave_mode();
    }
}
