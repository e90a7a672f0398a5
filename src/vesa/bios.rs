//! The video BIOS (INT 10h) with the VESA BIOS Extension 1.2, on a machine
//! of one megabyte of real-mode memory, I/O ports and the card.
//!
//! Every call takes and returns registers ([`Regs`]); buffers are passed
//! in memory at ES:DI (or ES:DX), as a DOS program passes them. No input
//! of register values panics: unsupported functions answer with
//! AL != 4Fh, failures with AX = 014Fh.

use super::card::{Card, CardConfig, VideoMode};
use super::dac::port as dac_port;
use super::modes::{VesaMode, MODES};

/// The registers a BIOS call reads and writes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Regs {
    /// AX (AH function, AL subfunction / status).
    pub ax: u16,
    /// BX.
    pub bx: u16,
    /// CX.
    pub cx: u16,
    /// DX.
    pub dx: u16,
    /// ES.
    pub es: u16,
    /// DI.
    pub di: u16,
}

impl Regs {
    /// AH.
    pub fn ah(&self) -> u8 {
        (self.ax >> 8) as u8
    }
    /// AL.
    pub fn al(&self) -> u8 {
        self.ax as u8
    }
    /// BH.
    pub fn bh(&self) -> u8 {
        (self.bx >> 8) as u8
    }
    /// BL.
    pub fn bl(&self) -> u8 {
        self.bx as u8
    }
}

/// VBE status: function supported and successful.
pub const VBE_OK: u16 = 0x004F;
/// VBE status: function supported, call failed.
pub const VBE_FAILED: u16 = 0x014F;

/// Where the BIOS ROM keeps what the VbeInfoBlock points to.
const ROM_SEGMENT: u16 = 0xC000;
const OEM_STRING_OFFSET: u16 = 0x0100;
const MODE_LIST_OFFSET: u16 = 0x0140;
const WIN_FUNC_OFFSET: u16 = 0x0160;
/// The OEM string of the VbeInfoBlock.
pub const OEM_STRING: &str = "vesaray VBE 1.2 SVGA";

/// A real-mode PC reduced to what video needs: conventional memory, the
/// card and its ports, and INT 10h.
#[derive(Debug, Clone)]
pub struct Machine {
    /// The SVGA card.
    pub card: Card,
    /// One megabyte of real-mode address space (A000h-AFFFFh is the
    /// card's window and does not read from here).
    pub memory: Vec<u8>,
}

impl Machine {
    /// A machine with a card built as `config`, in text mode.
    pub fn new(config: CardConfig) -> Machine {
        let mut m = Machine {
            card: Card::new(config),
            memory: vec![0; 0x10_0000],
        };
        // The ROM: OEM string, mode list, and a RETF for WinFuncPtr.
        let mut oem = OEM_STRING.as_bytes().to_vec();
        oem.push(0);
        m.write_block(ROM_SEGMENT, OEM_STRING_OFFSET, &oem);
        let mut list: Vec<u8> = MODES
            .iter()
            .flat_map(|md| md.number.to_le_bytes())
            .collect();
        list.extend_from_slice(&0xFFFFu16.to_le_bytes());
        m.write_block(ROM_SEGMENT, MODE_LIST_OFFSET, &list);
        m.write_block(ROM_SEGMENT, WIN_FUNC_OFFSET, &[0xCB]);
        m
    }

    fn linear(segment: u16, offset: u16) -> usize {
        ((segment as usize) << 4).wrapping_add(offset as usize) & 0xF_FFFF
    }

    /// The window (0 = A, 1 = B) that linear address `a` falls in, with
    /// the offset inside it.
    fn window_at(&self, a: usize) -> Option<(usize, u16)> {
        self.card.vesa_mode()?;
        let base = (CardConfig::WINDOW_SEGMENT as usize) << 4;
        if (base..base + 0x10000).contains(&a) {
            Some((0, (a - base) as u16))
        } else {
            None
        }
    }

    /// A CPU byte write at `segment:offset`.
    pub fn write_u8(&mut self, segment: u16, offset: u16, value: u8) {
        let a = Self::linear(segment, offset);
        match self.window_at(a) {
            Some((w, o)) => self.card.window_write(w, o, value),
            None => self.memory[a] = value,
        }
    }

    /// A CPU byte read at `segment:offset`.
    pub fn read_u8(&self, segment: u16, offset: u16) -> u8 {
        let a = Self::linear(segment, offset);
        match self.window_at(a) {
            Some((w, o)) => self.card.window_read(w, o),
            None => self.memory[a],
        }
    }

    /// A CPU block write (`rep movsb`) at `segment:offset`.
    pub fn write_block(&mut self, segment: u16, offset: u16, data: &[u8]) {
        let a = Self::linear(segment, offset);
        if let Some((w, o)) = self.window_at(a) {
            if usize::from(o) + data.len() <= 0x10000 {
                self.card.window_write_block(w, o, data);
                return;
            }
        }
        for (i, &b) in data.iter().enumerate() {
            self.write_u8(segment, offset.wrapping_add(i as u16), b);
        }
    }

    /// A CPU block read at `segment:offset`.
    pub fn read_block(&self, segment: u16, offset: u16, len: usize) -> Vec<u8> {
        let a = Self::linear(segment, offset);
        if let Some((w, o)) = self.window_at(a) {
            if usize::from(o) + len <= 0x10000 {
                return self.card.window_read_block(w, o, len);
            }
        }
        (0..len)
            .map(|i| self.read_u8(segment, offset.wrapping_add(i as u16)))
            .collect()
    }

    /// `out port, al`.
    pub fn out_u8(&mut self, port: u16, value: u8) {
        match port {
            0x3C6..=0x3C9 => self.card.dac.write_port(port, value),
            0x3C4 | 0x3C5 => self.sequencer_write(port, value),
            _ => {}
        }
    }

    /// `in al, port`.
    pub fn in_u8(&mut self, port: u16) -> u8 {
        match port {
            0x3C6..=0x3C9 => self.card.dac.read_port(port),
            _ => 0xFF,
        }
    }

    fn sequencer_write(&mut self, port: u16, value: u8) {
        // Index register at 3C4h: only the map mask (index 2) matters here.
        if port == 0x3C4 {
            self.card.seq_index = value;
        } else if self.card.seq_index == 2 {
            self.card.map_mask = value & 0x0F;
        }
    }

    /// INT 10h.
    pub fn int10(&mut self, r: &mut Regs) {
        match r.ah() {
            0x00 => self.set_vga_mode(r),
            0x10 => self.palette_call(r),
            0x4F => self.vbe_call(r),
            _ => {}
        }
    }

    /// INT 10h AH=00h: only text mode 03h is modelled (bit 7 of AL: keep
    /// memory).
    fn set_vga_mode(&mut self, r: &mut Regs) {
        if r.al() & 0x7F == 0x03 {
            self.card.set_text_mode();
        }
    }

    /// INT 10h AH=10h: DAC register calls 1010h, 1012h, 1015h, 1017h.
    fn palette_call(&mut self, r: &mut Regs) {
        match r.al() {
            0x10 => {
                self.out_u8(dac_port::WRITE_INDEX, r.bx as u8);
                for v in [(r.dx >> 8) as u8, (r.cx >> 8) as u8, r.cx as u8] {
                    self.out_u8(dac_port::DATA, v);
                }
            }
            0x12 => {
                let count = (r.cx as usize).min(256 - (r.bx as usize & 0xFF));
                let data = self.read_block(r.es, r.dx, count * 3);
                self.out_u8(dac_port::WRITE_INDEX, r.bx as u8);
                for v in data {
                    self.out_u8(dac_port::DATA, v);
                }
            }
            0x15 => {
                self.out_u8(dac_port::READ_INDEX, r.bx as u8);
                let [red, g, b] = [0; 3].map(|_: u8| self.in_u8(dac_port::DATA));
                r.dx = (r.dx & 0x00FF) | (red as u16) << 8;
                r.cx = (g as u16) << 8 | b as u16;
            }
            0x17 => {
                let count = (r.cx as usize).min(256 - (r.bx as usize & 0xFF));
                self.out_u8(dac_port::READ_INDEX, r.bx as u8);
                let data: Vec<u8> = (0..count * 3).map(|_| self.in_u8(dac_port::DATA)).collect();
                self.write_block(r.es, r.dx, &data);
            }
            _ => {}
        }
    }

    /// INT 10h AH=4Fh: the VESA BIOS Extension.
    fn vbe_call(&mut self, r: &mut Regs) {
        match r.al() {
            0x00 => {
                let block = self.vbe_info_block();
                self.write_block(r.es, r.di, &block);
                r.ax = VBE_OK;
            }
            0x01 => match VesaMode::find(r.cx) {
                Some(mode) if r.cx & 0x7E00 == 0 => {
                    let block = self.mode_info_block(mode);
                    self.write_block(r.es, r.di, &block);
                    r.ax = VBE_OK;
                }
                _ => r.ax = VBE_FAILED,
            },
            0x02 => {
                let keep = r.bx & 0x8000 != 0;
                match VesaMode::find(r.bx) {
                    Some(mode)
                        if r.bx & 0x7E00 == 0 && mode.fits(self.card.config.vram_bytes()) =>
                    {
                        self.card.set_vesa_mode(mode, keep);
                        r.ax = VBE_OK;
                    }
                    _ => r.ax = VBE_FAILED,
                }
            }
            0x03 => {
                r.bx = match self.card.mode {
                    VideoMode::Vesa(m) => m.number,
                    VideoMode::Text => 0x0003,
                };
                r.ax = VBE_OK;
            }
            0x05 => {
                let w = r.bl() as usize;
                match r.bh() {
                    0 if self.card.set_window(w, r.dx) => r.ax = VBE_OK,
                    1 if self.card.has_window(w) && self.card.vesa_mode().is_some() => {
                        r.dx = self.card.window[w];
                        r.ax = VBE_OK;
                    }
                    _ => r.ax = VBE_FAILED,
                }
            }
            // Not supported: AL != 4Fh.
            _ => r.ax &= 0xFF00,
        }
    }

    /// The 256-byte VbeInfoBlock (4F00h).
    pub fn vbe_info_block(&self) -> [u8; 256] {
        let mut b = [0u8; 256];
        b[0..4].copy_from_slice(b"VESA");
        b[4..6].copy_from_slice(&0x0102u16.to_le_bytes());
        b[6..8].copy_from_slice(&OEM_STRING_OFFSET.to_le_bytes());
        b[8..10].copy_from_slice(&ROM_SEGMENT.to_le_bytes());
        // Capabilities 0: fixed 6-bit DAC.
        b[0x0E..0x10].copy_from_slice(&MODE_LIST_OFFSET.to_le_bytes());
        b[0x10..0x12].copy_from_slice(&ROM_SEGMENT.to_le_bytes());
        let blocks = (self.card.config.vram_kib / 64) as u16;
        b[0x12..0x14].copy_from_slice(&blocks.to_le_bytes());
        b
    }

    /// The 256-byte ModeInfoBlock of `mode` (4F01h) for this card.
    pub fn mode_info_block(&self, mode: VesaMode) -> [u8; 256] {
        let cfg = &self.card.config;
        let mut b = [0u8; 256];
        let put16 =
            |b: &mut [u8; 256], at: usize, v: u16| b[at..at + 2].copy_from_slice(&v.to_le_bytes());
        let attributes = if mode.fits(cfg.vram_bytes()) {
            0x1B
        } else {
            0x1A
        };
        put16(&mut b, 0x00, attributes);
        b[0x02] = 0x07;
        b[0x03] = if cfg.window_b { 0x07 } else { 0x00 };
        put16(&mut b, 0x04, cfg.granularity_kib as u16);
        put16(&mut b, 0x06, CardConfig::WINDOW_KIB as u16);
        put16(&mut b, 0x08, CardConfig::WINDOW_SEGMENT);
        put16(
            &mut b,
            0x0A,
            if cfg.window_b {
                CardConfig::WINDOW_SEGMENT
            } else {
                0
            },
        );
        put16(&mut b, 0x0C, WIN_FUNC_OFFSET);
        put16(&mut b, 0x0E, ROM_SEGMENT);
        put16(&mut b, 0x10, mode.bytes_per_scan_line());
        put16(&mut b, 0x12, mode.width);
        put16(&mut b, 0x14, mode.height);
        b[0x16] = 8;
        b[0x17] = 16;
        b[0x18] = mode.planes();
        b[0x19] = mode.bits_per_pixel();
        b[0x1A] = 1;
        b[0x1B] = mode.model.code();
        b[0x1C] = 0;
        b[0x1D] = mode.image_pages(cfg.vram_bytes());
        b[0x1E] = 1;
        b
    }
}
