//! The SVGA card: video memory, the bank windows at A000h, the DAC and the
//! current mode. Plain state; the BIOS ([`super::bios`]) drives it.

use super::dac::{default_palette_256, Dac, EGA_COLORS};
use super::modes::{MemoryModel, VesaMode};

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

/// The card: plain hardware state.
#[derive(Debug, Clone)]
pub struct Card {
    /// How the card is built.
    pub config: CardConfig,
    /// Video memory. Packed modes use it linearly; planar modes hold four
    /// planes interleaved, plane `p` of plane address `a` at `4*a + p`.
    pub vram: Vec<u8>,
    /// The DAC.
    pub dac: Dac,
    /// The current mode.
    pub mode: VideoMode,
    /// Window positions (A, B) in granularity units.
    pub window: [u16; 2],
    /// Sequencer map mask (3C4h index 2), planes enabled for CPU writes.
    pub map_mask: u8,
    /// Sequencer index register (3C4h).
    pub seq_index: u8,
}

impl Card {
    /// A card in text mode with cleared memory and the default palette.
    pub fn new(config: CardConfig) -> Card {
        let mut dac = Dac::default();
        dac.regs[..16].copy_from_slice(&EGA_COLORS);
        Card {
            config,
            vram: vec![0; config.vram_bytes() as usize],
            dac,
            mode: VideoMode::Text,
            window: [0, 0],
            map_mask: 0x0F,
            seq_index: 0,
        }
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

    /// Sets the position of window `w` in granularity units; `false` (and
    /// nothing changed) for a missing window or a position past memory.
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
        let address = self.window[w] as u32 * self.config.granularity_bytes() + u32::from(offset);
        (address < self.address_space()).then_some(address)
    }

    /// Sets a VESA mode: clears memory unless `keep_memory`, puts the
    /// windows at 0 and loads the mode's default palette.
    pub fn set_vesa_mode(&mut self, mode: VesaMode, keep_memory: bool) {
        self.mode = VideoMode::Vesa(mode);
        if !keep_memory {
            self.vram.fill(0);
        }
        self.window = [0, 0];
        self.map_mask = 0x0F;
        self.dac.pel_mask = 0xFF;
        match mode.model {
            MemoryModel::Packed => self.dac.regs = default_palette_256(),
            MemoryModel::Planar => {
                self.dac.regs = [[0; 3]; 256];
                self.dac.regs[..16].copy_from_slice(&EGA_COLORS);
            }
        }
    }

    /// Sets text mode 03h and its palette.
    pub fn set_text_mode(&mut self) {
        self.mode = VideoMode::Text;
        self.window = [0, 0];
        self.dac.pel_mask = 0xFF;
        self.dac.regs = [[0; 3]; 256];
        self.dac.regs[..16].copy_from_slice(&EGA_COLORS);
    }

    /// A CPU write of `value` at `offset` in window `w`.
    pub fn window_write(&mut self, w: usize, offset: u16, value: u8) {
        let Some(address) = self.window_address(w, offset) else {
            return;
        };
        match self.vesa_mode().map(|m| m.model) {
            Some(MemoryModel::Packed) => self.vram[address as usize] = value,
            Some(MemoryModel::Planar) => {
                for plane in 0..4 {
                    if self.map_mask & (1 << plane) != 0 {
                        self.vram[address as usize * 4 + plane] = value;
                    }
                }
            }
            None => {}
        }
    }

    /// A CPU read at `offset` in window `w` (FFh outside memory).
    pub fn window_read(&self, w: usize, offset: u16) -> u8 {
        let Some(address) = self.window_address(w, offset) else {
            return 0xFF;
        };
        match self.vesa_mode().map(|m| m.model) {
            Some(MemoryModel::Packed) => self.vram[address as usize],
            Some(MemoryModel::Planar) => self.vram[address as usize * 4],
            None => 0xFF,
        }
    }

    /// A CPU write of a block starting at `offset` in window `w`: what a
    /// `rep movsb` into the window does.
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
}
