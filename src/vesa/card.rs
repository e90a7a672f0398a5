//! The SVGA card: video memory, the bank windows at A000h (and B000h for
//! an optional window B), the VGA registers (sequencer, graphics
//! controller, attribute controller), the DAC, the current mode, the
//! logical scan line and the display start. Plain state; the BIOS
//! ([`super::bios`]) drives it.
//!
//! Video memory layout: packed modes use it linearly; planar modes hold
//! the four planes interleaved, plane `p` of plane address `a` at
//! `4*a + p`; text mode 03h keeps its character/attribute pairs linearly
//! from offset 0 (the 32 KiB at B800h).

use super::attribute::Attribute;
use super::dac::{default_palette_256, ega_palette_64, Dac};
use super::graphics::Graphics;
use super::modes::{MemoryModel, VesaMode};
use super::sequencer::Sequencer;

/// Errors in a card configuration.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ConfigError {
    /// Video memory outside 256 KiB..=4 MiB or not a multiple of 64 KiB.
    #[error("video memory must be a multiple of 64 KiB between 256 and 4096 KiB, not {0} KiB")]
    VramSize(u32),
    /// A window granularity other than 4, 16, 32 or 64 KiB.
    #[error("window granularity must be 4, 16, 32 or 64 KiB, not {0} KiB")]
    Granularity(u32),
}

/// How the card is built: memory size, window granularity, window B.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CardConfig {
    /// Video memory in KiB (default 2048).
    pub vram_kib: u32,
    /// Window granularity in KiB (default 64).
    pub granularity_kib: u32,
    /// Whether a second window (B) exists.
    pub window_b: bool,
}

impl Default for CardConfig {
    fn default() -> Self {
        CardConfig {
            vram_kib: 2048,
            granularity_kib: 64,
            window_b: false,
        }
    }
}

impl CardConfig {
    /// Window size in KiB (always 64).
    pub const WINDOW_KIB: u32 = 64;
    /// The segment of the windows (A000h).
    pub const WINDOW_SEGMENT: u16 = 0xA000;

    /// A checked configuration.
    pub fn new(vram_kib: u32, granularity_kib: u32) -> Result<Self, ConfigError> {
        if !(256..=4096).contains(&vram_kib) || !vram_kib.is_multiple_of(64) {
            return Err(ConfigError::VramSize(vram_kib));
        }
        if ![4, 16, 32, 64].contains(&granularity_kib) {
            return Err(ConfigError::Granularity(granularity_kib));
        }
        Ok(CardConfig {
            vram_kib,
            granularity_kib,
            window_b: false,
        })
    }

    /// Video memory in bytes.
    pub fn vram_bytes(&self) -> u32 {
        self.vram_kib * 1024
    }

    /// Window granularity in bytes.
    pub fn granularity_bytes(&self) -> u32 {
        self.granularity_kib * 1024
    }

    /// Window size in bytes.
    pub fn window_bytes(&self) -> u32 {
        Self::WINDOW_KIB * 1024
    }

    /// The segment of window B when it exists (B000h: the two windows
    /// together cover A0000h-BFFFFh).
    pub const WINDOW_B_SEGMENT: u16 = 0xB000;

    /// This configuration with window B present (`true`) or absent.
    pub fn with_window_b(self, window_b: bool) -> Self {
        CardConfig { window_b, ..self }
    }
}

/// What the card displays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VideoMode {
    /// VGA text mode 03h (80x25), the state at power-on and after
    /// `VESA_Close`.
    Text,
    /// One of the VESA modes 100h-107h.
    Vesa(VesaMode),
}

/// Bytes of the text buffer at B800h (eight pages of 80x25 cells).
pub const TEXT_BUFFER_BYTES: usize = 0x8000;

/// Why a scan-line length or display start was refused (4F06h/4F07h).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum DisplayError {
    /// Not in a VESA mode.
    #[error("not in a VESA graphics mode")]
    NoVesaMode,
    /// The logical line is narrower than the screen or a screen of such
    /// lines does not fit in memory.
    #[error("scan line of {0} pixels not possible")]
    ScanLine(u16),
    /// The display start lies outside the logical screen in memory.
    #[error("display start ({0}, {1}) outside video memory")]
    Start(u16, u16),
}

/// The card: plain hardware state.
#[derive(Debug, Clone)]
pub struct Card {
    /// How the card is built.
    pub config: CardConfig,
    /// Video memory (see the module documentation for the layout).
    pub vram: Vec<u8>,
    /// The DAC.
    pub dac: Dac,
    /// The current mode.
    pub mode: VideoMode,
    /// Window positions (A, B) in granularity units.
    pub window: [u16; 2],
    /// The sequencer (map mask).
    pub sequencer: Sequencer,
    /// The graphics controller and the latches.
    pub graphics: Graphics,
    /// The attribute controller (16-colour palette).
    pub attribute: Attribute,
    /// The logical scan line in bytes (per plane in planar modes):
    /// `BytesPerScanLine` after a mode set, changed by 4F06h.
    pub line_bytes: u32,
    /// The display start set by 4F07h: first pixel, first line.
    pub display_start: [u16; 2],
    /// The CRTC's cursor location in text mode (cell index, row * 80 +
    /// column), as the BIOS sets it ([`super::text`]).
    pub cursor: u16,
}

impl Card {
    /// A card in text mode with a blank text screen.
    pub fn new(config: CardConfig) -> Card {
        let mut card = Card {
            config,
            vram: vec![0; config.vram_bytes() as usize],
            dac: Dac::default(),
            mode: VideoMode::Text,
            window: [0, 0],
            sequencer: Sequencer::default(),
            graphics: Graphics::default(),
            attribute: Attribute::text(),
            line_bytes: 0,
            display_start: [0, 0],
            cursor: 0,
        };
        card.set_text_mode(false);
        card
    }

    /// The current VESA mode, if any.
    pub fn vesa_mode(&self) -> Option<VesaMode> {
        match self.mode {
            VideoMode::Vesa(m) => Some(m),
            VideoMode::Text => None,
        }
    }

    /// The window address space of the current mode (bytes reachable by
    /// window positions): all memory in packed modes, one plane in planar
    /// modes.
    pub fn address_space(&self) -> u32 {
        match self.vesa_mode() {
            Some(m) => m.address_space(self.config.vram_bytes()),
            None => 0,
        }
    }

    /// Whether window `w` (0 = A, 1 = B) exists.
    pub fn has_window(&self, w: usize) -> bool {
        w == 0 || (w == 1 && self.config.window_b)
    }

    /// The CPU segment of window `w`, if it exists.
    pub fn window_segment(&self, w: usize) -> Option<u16> {
        match w {
            0 => Some(CardConfig::WINDOW_SEGMENT),
            1 if self.config.window_b => Some(CardConfig::WINDOW_B_SEGMENT),
            _ => None,
        }
    }

    /// Sets the position of window `w` in granularity units; `false` (and
    /// nothing changed) for a missing window, text mode or a position
    /// whose start is past memory.
    pub fn set_window(&mut self, w: usize, position: u16) -> bool {
        if !self.has_window(w) || self.vesa_mode().is_none() {
            return false;
        }
        let start = position as u64 * self.config.granularity_bytes() as u64;
        if start >= self.address_space() as u64 {
            return false;
        }
        self.window[w] = position;
        true
    }

    /// The address (linear in packed modes, plane address in planar modes)
    /// that CPU offset `offset` in window `w` reaches, if inside memory.
    pub fn window_address(&self, w: usize, offset: u16) -> Option<u32> {
        let position = *self.window.get(w)?;
        let address = position as u32 * self.config.granularity_bytes() + u32::from(offset);
        (address < self.address_space()).then_some(address)
    }

    /// Sets a VESA mode: clears memory unless `keep_memory`, puts the
    /// windows at 0, resets the VGA registers, the logical line and the
    /// display start, and loads the mode's default palette (the VGA
    /// 256-colour palette, or the EGA palette behind the default
    /// attribute registers).
    pub fn set_vesa_mode(&mut self, mode: VesaMode, keep_memory: bool) {
        self.mode = VideoMode::Vesa(mode);
        if !keep_memory {
            // A fresh zeroed allocation rather than a fill: the pages no
            // write ever reaches (most of a large card in a small mode)
            // are then never touched.
            self.vram = vec![0; self.vram.len()];
            if mode.model == MemoryModel::Packed {
                // The displayed page is what a program writes next (RAY
                // every row of it): its pages are made present in one
                // call rather than by a fault each.
                let page = mode.bytes_per_scan_line() as usize * mode.height as usize;
                let len = self.vram.len();
                crate::pages::prefault_for_writing(&mut self.vram[..page.min(len)]);
            }
        }
        self.window = [0, 0];
        self.sequencer = Sequencer::default();
        self.graphics = Graphics::default();
        self.attribute = Attribute::graphics16();
        if mode.model == MemoryModel::Packed {
            // The VGA's mode 13h values (IBM's register table, and what
            // DOSBox loads): chain 4, 256-colour shift mode, identity
            // palette. Reads of them are all they change here.
            self.sequencer.regs[4] = 0x0E;
            self.graphics.regs[super::graphics::reg::MODE as usize] = 0x40;
            self.attribute = Attribute::graphics256();
        }
        self.line_bytes = mode.bytes_per_scan_line() as u32;
        self.display_start = [0, 0];
        self.dac.reset_ports();
        match mode.model {
            MemoryModel::Packed => self.dac.regs = default_palette_256(),
            MemoryModel::Planar => self.load_ega_palette(),
        }
    }

    fn load_ega_palette(&mut self) {
        self.dac.regs = [[0; 3]; 256];
        self.dac.regs[..64].copy_from_slice(&ega_palette_64());
    }

    /// Sets text mode 03h: the text registers and palette, and (unless
    /// `keep_memory`) a blank screen of light-grey-on-black spaces.
    pub fn set_text_mode(&mut self, keep_memory: bool) {
        self.mode = VideoMode::Text;
        self.window = [0, 0];
        self.sequencer = Sequencer::default();
        self.graphics = Graphics::default();
        // Memory map B8000h (32 KiB), odd/even, text.
        self.graphics.regs[super::graphics::reg::MISC as usize] = 0x0E;
        self.attribute = Attribute::text();
        self.line_bytes = 160;
        self.display_start = [0, 0];
        self.cursor = 0;
        self.dac.reset_ports();
        self.load_ega_palette();
        if !keep_memory {
            for cell in self.vram[..TEXT_BUFFER_BYTES].chunks_exact_mut(2) {
                cell.copy_from_slice(&[0x20, 0x07]);
            }
        }
    }

    /// A CPU write into the text buffer at B800h:`offset` (text mode only).
    pub fn text_write(&mut self, offset: u16, value: u8) {
        if self.mode == VideoMode::Text && (offset as usize) < TEXT_BUFFER_BYTES {
            self.vram[offset as usize] = value;
        }
    }

    /// A CPU read of the text buffer at B800h:`offset` (FFh outside text
    /// mode or the buffer).
    pub fn text_read(&self, offset: u16) -> u8 {
        if self.mode == VideoMode::Text && (offset as usize) < TEXT_BUFFER_BYTES {
            self.vram[offset as usize]
        } else {
            0xFF
        }
    }

    /// Byte `address` of plane `plane` (planar layout).
    pub fn plane_byte(&self, plane: usize, address: u32) -> u8 {
        self.vram
            .get(address as usize * 4 + (plane & 3))
            .copied()
            .unwrap_or(0)
    }

    /// A CPU write of `value` at plane address `address` in a planar mode:
    /// the graphics controller's write path, then the map mask.
    fn planar_write(&mut self, address: u32, value: u8) {
        let data = self.graphics.write_data(value);
        let mask = self.sequencer.map_mask();
        let base = address as usize * 4;
        if let Some(planes) = self.vram.get_mut(base..base + 4) {
            for (p, byte) in planes.iter_mut().enumerate() {
                if mask & (1 << p) != 0 {
                    *byte = data[p];
                }
            }
        }
    }

    /// A CPU read at plane address `address` in a planar mode: loads the
    /// latches, answers by the read mode.
    fn planar_read(&mut self, address: u32) -> u8 {
        let base = address as usize * 4;
        let mut planes = [0u8; 4];
        if let Some(src) = self.vram.get(base..base + 4) {
            planes.copy_from_slice(src);
        }
        self.graphics.read(planes)
    }

    /// A CPU write of `value` at `offset` in window `w` (dropped outside
    /// memory).
    pub fn window_write(&mut self, w: usize, offset: u16, value: u8) {
        let Some(address) = self.window_address(w, offset) else {
            return;
        };
        match self.vesa_mode().map(|m| m.model) {
            Some(MemoryModel::Packed) => self.vram[address as usize] = value,
            Some(MemoryModel::Planar) => self.planar_write(address, value),
            None => {}
        }
    }

    /// A CPU read at `offset` in window `w` (FFh outside memory). In
    /// planar modes it loads the latches.
    pub fn window_read(&mut self, w: usize, offset: u16) -> u8 {
        let Some(address) = self.window_address(w, offset) else {
            return 0xFF;
        };
        match self.vesa_mode().map(|m| m.model) {
            Some(MemoryModel::Packed) => self.vram[address as usize],
            Some(MemoryModel::Planar) => self.planar_read(address),
            None => 0xFF,
        }
    }

    /// A CPU read of `len` bytes starting at `offset` in window `w`,
    /// appended to `out` (FFh outside memory; in planar modes byte by
    /// byte, loading the latches).
    pub fn window_read_block_into(&mut self, w: usize, offset: u16, len: usize, out: &mut Vec<u8>) {
        if let (Some(MemoryModel::Packed), Some(start)) = (
            self.vesa_mode().map(|m| m.model),
            self.window_address(w, offset),
        ) {
            let n = len.min((self.address_space() - start) as usize);
            out.extend_from_slice(&self.vram[start as usize..start as usize + n]);
            out.resize(out.len() + (len - n), 0xFF);
            return;
        }
        out.extend((0..len).map(|i| {
            u16::try_from(usize::from(offset) + i).map_or(0xFF, |o| self.window_read(w, o))
        }));
    }

    /// A CPU write of a block starting at `offset` in window `w`: what a
    /// `rep movsb` into the window does (bytes past the window's end are
    /// the caller's business: they are not in this window).
    pub fn window_write_block(&mut self, w: usize, offset: u16, data: &[u8]) {
        if let (Some(MemoryModel::Packed), Some(start)) = (
            self.vesa_mode().map(|m| m.model),
            self.window_address(w, offset),
        ) {
            // Fast path: one copy, clipped to the window and to memory.
            let room = (self.config.window_bytes() - u32::from(offset))
                .min(self.address_space() - start) as usize;
            let n = data.len().min(room);
            self.vram[start as usize..start as usize + n].copy_from_slice(&data[..n]);
            return;
        }
        for (i, &b) in data.iter().enumerate() {
            if let Ok(o) = u16::try_from(usize::from(offset) + i) {
                self.window_write(w, o, b);
            }
        }
    }

    /// Pixels per byte of a logical line: 1 (packed) or 8 (planar).
    fn pixels_per_byte(&self) -> u32 {
        match self.vesa_mode().map(|m| m.model) {
            Some(MemoryModel::Planar) => 8,
            _ => 1,
        }
    }

    /// The logical line in pixels.
    pub fn line_pixels(&self) -> u32 {
        self.line_bytes.saturating_mul(self.pixels_per_byte())
    }

    /// How many whole logical lines video memory holds.
    pub fn max_lines(&self) -> u32 {
        self.address_space()
            .checked_div(self.line_bytes)
            .unwrap_or(0)
    }

    /// 4F06h set: a logical line of at least `pixels` pixels (rounded up
    /// to 8 bytes in packed modes, to 2 bytes per plane in planar modes,
    /// as the CRTC offset register counts). Refused, with nothing
    /// changed, when narrower than the screen or when a screen of such
    /// lines does not fit in memory.
    pub fn set_scan_line(&mut self, pixels: u16) -> Result<(), DisplayError> {
        let mode = self.vesa_mode().ok_or(DisplayError::NoVesaMode)?;
        if pixels < mode.width {
            return Err(DisplayError::ScanLine(pixels));
        }
        let bytes = match mode.model {
            MemoryModel::Packed => u32::from(pixels).div_ceil(8) * 8,
            MemoryModel::Planar => u32::from(pixels).div_ceil(16) * 2,
        };
        if bytes * u32::from(mode.height) > self.address_space() {
            return Err(DisplayError::ScanLine(pixels));
        }
        self.line_bytes = bytes;
        self.display_start = [0, 0];
        Ok(())
    }

    /// The address of the first displayed byte for a display start of
    /// pixel `x`, line `y`.
    fn start_address(&self, x: u16, y: u16) -> u32 {
        let a = u64::from(y) * u64::from(self.line_bytes)
            + u64::from(x / self.pixels_per_byte() as u16);
        u32::try_from(a).unwrap_or(u32::MAX)
    }

    /// 4F07h set: the screen starts at pixel `x` of logical line `y`.
    /// Refused, with nothing changed, when `x` is past the logical line or
    /// the start is past memory.
    pub fn set_display_start(&mut self, x: u16, y: u16) -> Result<(), DisplayError> {
        self.vesa_mode().ok_or(DisplayError::NoVesaMode)?;
        if u32::from(x) >= self.line_pixels() || self.start_address(x, y) >= self.address_space() {
            return Err(DisplayError::Start(x, y));
        }
        self.display_start = [x, y];
        Ok(())
    }

    /// The address (linear or plane address) where the screen starts.
    pub fn display_start_address(&self) -> u32 {
        self.start_address(self.display_start[0], self.display_start[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vesa::attribute::reg as ac;
    use crate::vesa::graphics::reg as gc;

    /// A mode set leaves its memory zero (its displayed page is made
    /// present by [`crate::pages::prefault_for_writing`]).
    #[test]
    fn a_mode_set_leaves_its_memory_zero() {
        let mut card = Card::new(CardConfig::default());
        card.vram[5] = 9;
        card.set_vesa_mode(VesaMode::find(0x101).unwrap(), false);
        assert!(card.vram.iter().all(|&b| b == 0));
    }

    #[test]
    fn mode_sets_load_the_vga_register_tables() {
        let mut card = Card::new(CardConfig::default());
        card.set_vesa_mode(VesaMode::find(0x101).unwrap(), false);
        assert_eq!(
            card.attribute.regs[..16],
            std::array::from_fn::<u8, 16, _>(|i| i as u8)
        );
        assert_eq!(card.attribute.get(ac::MODE), 0x41);
        assert_eq!(card.graphics.regs[gc::MODE as usize], 0x40);
        assert_eq!(card.sequencer.regs[4], 0x0E);
        card.set_vesa_mode(VesaMode::find(0x102).unwrap(), false);
        assert_eq!(card.attribute.get(6), 0x14);
        assert_eq!(card.attribute.get(ac::MODE), 0x01);
        assert_eq!(card.graphics.regs[gc::MODE as usize], 0x00);
        assert_eq!(card.sequencer.regs[4], 0x06);
    }
}
