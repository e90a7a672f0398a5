//! The video BIOS (INT 10h) with the VESA BIOS Extension 1.2, on the
//! [`Machine`] (memory, ROM, ports: [`super::machine`]).
//!
//! Every call takes and returns registers ([`Regs`]); buffers are passed
//! in memory at ES:DI (or ES:DX), as a DOS program passes them. No input
//! of register values panics: unsupported functions answer with
//! AL != 4Fh, failures with AX = 014Fh.
//!
//! Choices where implementations differ (notes sections 2-4): every mode
//! 100h-107h is listed by 4F00h, and one the memory cannot hold has
//! ModeAttributes bit 0 clear and fails 4F02h; 4F05h takes the whole of
//! DX (a 4 KiB granularity on 4 MiB needs positions up to 1023) and fails
//! with 014Fh for a position whose start is past the mode's address space
//! (a quarter of memory in planar modes), a missing window or a bad BH;
//! 4F08h reports a fixed 6-bit DAC; 4F04h (save/restore state) is not
//! supported. WinFuncPtr points at a RETF in ROM: there is no CPU here to
//! far-call it, programs use 4F05h.

use super::attribute::port as attr_port;
use super::card::{CardConfig, VideoMode};
use super::dac::port as dac_port;
use super::info::{FarPtr, ModeInfo, VbeInfo};
use super::machine::{MODE_LIST_OFFSET, OEM_STRING_OFFSET, ROM_SEGMENT, WIN_FUNC_OFFSET};
use super::modes::VesaMode;

pub use super::machine::{Machine, OEM_STRING};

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

impl Machine {
    /// INT 10h. Functions: 00h (set mode; only 03h is modelled), 02h, 03h
    /// and 0Eh (cursor and teletype in text mode, [`super::text`]), 10h
    /// (palette: 1000h-1003h, 1007h-1009h, 1010h, 1012h, 1015h, 1017h,
    /// 1018h, 1019h), 4Fh (VBE). Others change nothing.
    pub fn int10(&mut self, r: &mut Regs) {
        match r.ah() {
            0x00 => self.set_vga_mode(r),
            0x02 => self.set_cursor_call(r),
            0x03 => self.get_cursor_call(r),
            0x0E => self.teletype_call(r),
            0x10 => self.palette_call(r),
            0x4F => self.vbe_call(r),
            _ => {}
        }
    }

    /// INT 10h AH=00h: only text mode 03h is modelled (bit 7 of AL: keep
    /// memory).
    fn set_vga_mode(&mut self, r: &mut Regs) {
        if r.al() & 0x7F == 0x03 {
            self.card.set_text_mode(r.al() & 0x80 != 0);
            self.set_cursor(0, 0);
        }
    }

    /// Writes attribute register `index` through the ports as the BIOS
    /// does: reset the flip-flop, index (screen off), value, screen on.
    fn attribute_out(&mut self, index: u8, value: u8) {
        self.in_u8(attr_port::INPUT_STATUS_1);
        self.out_u8(attr_port::INDEX_DATA, index & 0x1F);
        self.out_u8(attr_port::INDEX_DATA, value);
        self.out_u8(attr_port::INDEX_DATA, 0x20);
    }

    /// Reads attribute register `index` through the ports.
    fn attribute_in(&mut self, index: u8) -> u8 {
        self.in_u8(attr_port::INPUT_STATUS_1);
        self.out_u8(attr_port::INDEX_DATA, index & 0x1F);
        let v = self.in_u8(attr_port::DATA_READ);
        self.in_u8(attr_port::INPUT_STATUS_1);
        self.out_u8(attr_port::INDEX_DATA, 0x20);
        v
    }

    /// INT 10h AH=10h: attribute palette calls 1000h-1003h and
    /// 1007h-1009h, DAC calls 1010h, 1012h, 1015h, 1017h, PEL mask 1018h
    /// and 1019h. Block calls stream through the ports (the index wraps
    /// past 255, as the DAC's does).
    fn palette_call(&mut self, r: &mut Regs) {
        match r.al() {
            0x00 if r.bl() <= 0x14 => self.attribute_out(r.bl(), r.bh()),
            0x01 => self.attribute_out(0x11, r.bh()),
            0x02 => {
                let data = self.read_block(r.es, r.dx, 17);
                for (i, &v) in data.iter().enumerate() {
                    self.attribute_out(if i < 16 { i as u8 } else { 0x11 }, v);
                }
            }
            0x03 if r.bl() <= 1 => {
                let mode = self.attribute_in(0x10);
                let mode = (mode & !0x08) | (r.bl() << 3);
                self.attribute_out(0x10, mode);
            }
            0x07 if r.bl() <= 0x14 => {
                let v = self.attribute_in(r.bl());
                r.bx = (r.bx & 0x00FF) | u16::from(v) << 8;
            }
            0x08 => {
                let v = self.attribute_in(0x11);
                r.bx = (r.bx & 0x00FF) | u16::from(v) << 8;
            }
            0x09 => {
                let data: Vec<u8> = (0..17u8)
                    .map(|i| self.attribute_in(if i < 16 { i } else { 0x11 }))
                    .collect();
                self.write_block(r.es, r.dx, &data);
            }
            0x10 => {
                self.out_u8(dac_port::WRITE_INDEX, r.bx as u8);
                for v in [(r.dx >> 8) as u8, (r.cx >> 8) as u8, r.cx as u8] {
                    self.out_u8(dac_port::DATA, v);
                }
            }
            0x12 => {
                let data = self.read_block(r.es, r.dx, r.cx as usize * 3);
                self.out_u8(dac_port::WRITE_INDEX, r.bx as u8);
                for v in data {
                    self.out_u8(dac_port::DATA, v);
                }
            }
            0x15 => {
                self.out_u8(dac_port::READ_INDEX, r.bl());
                let [red, g, b] = [0; 3].map(|_: u8| self.in_u8(dac_port::DATA));
                r.dx = (r.dx & 0x00FF) | (red as u16) << 8;
                r.cx = (g as u16) << 8 | b as u16;
            }
            0x17 => {
                // The DAC has 256 entries and its read index wraps, so
                // the block repeats every 256 entries: at most 256 +
                // CX mod 256 are read through the port (which leaves the
                // index where CX reads leave it), the rest are copies.
                self.out_u8(dac_port::READ_INDEX, r.bx as u8);
                let count = usize::from(r.cx);
                let read = if count > 512 {
                    256 + count % 256
                } else {
                    count
                };
                let data: Vec<u8> = (0..read * 3).map(|_| self.in_u8(dac_port::DATA)).collect();
                // Only the last 64 KiB written stay (see
                // `Machine::write_block_wrapping`): only they are made.
                let total = count * 3;
                let skip = total.saturating_sub(0x10000);
                let tail: Vec<u8> = (skip..total)
                    .map(|i| data[i % data.len().min(768)])
                    .collect();
                // `skip as u16`: the offset wraps at 64 KiB.
                self.write_block_wrapping(r.es, r.dx.wrapping_add(skip as u16), &tail);
            }
            0x18 => self.out_u8(dac_port::PEL_MASK, r.bl()),
            0x19 => {
                let v = self.in_u8(dac_port::PEL_MASK);
                r.bx = (r.bx & 0xFF00) | u16::from(v);
            }
            _ => {}
        }
    }

    /// INT 10h AH=4Fh: the VESA BIOS Extension 1.2.
    fn vbe_call(&mut self, r: &mut Regs) {
        match r.al() {
            0x00 => {
                let block = self.vbe_info().to_bytes();
                self.write_block(r.es, r.di, &block);
                r.ax = VBE_OK;
            }
            0x01 => match VesaMode::find(r.cx) {
                Some(mode) if r.cx & 0x7E00 == 0 => {
                    let block = self.mode_info(mode).to_bytes();
                    self.write_block(r.es, r.di, &block);
                    r.ax = VBE_OK;
                }
                _ => r.ax = VBE_FAILED,
            },
            0x02 => {
                let keep = r.bx & 0x8000 != 0;
                if r.bx & 0x7FFF == 0x0003 {
                    self.card.set_text_mode(keep);
                    r.ax = VBE_OK;
                    return;
                }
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
            0x06 => {
                let ok = match r.bl() {
                    0x00 => self.card.set_scan_line(r.cx).is_ok(),
                    0x01 => self.card.vesa_mode().is_some(),
                    _ => false,
                };
                if ok {
                    r.bx = self.card.line_bytes.min(0xFFFF) as u16;
                    r.cx = self.card.line_pixels().min(0xFFFF) as u16;
                    r.dx = self.card.max_lines().min(0xFFFF) as u16;
                    r.ax = VBE_OK;
                } else {
                    r.ax = VBE_FAILED;
                }
            }
            0x07 => match r.bl() {
                0x00 if self.card.set_display_start(r.cx, r.dx).is_ok() => r.ax = VBE_OK,
                0x01 if self.card.vesa_mode().is_some() => {
                    r.bx &= 0x00FF;
                    [r.cx, r.dx] = self.card.display_start;
                    r.ax = VBE_OK;
                }
                _ => r.ax = VBE_FAILED,
            },
            0x08 => {
                // The DAC is fixed at 6 bits: "set 6" succeeds, any other
                // width fails; BH always reports 6.
                let ok = match r.bl() {
                    0x00 => r.bh() == 6,
                    0x01 => true,
                    _ => false,
                };
                r.bx = (r.bx & 0x00FF) | 0x0600;
                r.ax = if ok { VBE_OK } else { VBE_FAILED };
            }
            // Not supported (4F04h and anything else): AL != 4Fh.
            _ => r.ax &= 0xFF00,
        }
    }

    /// The VbeInfoBlock (4F00h) of this card.
    pub fn vbe_info(&self) -> VbeInfo {
        VbeInfo {
            signature: *b"VESA",
            version: 0x0102,
            oem_string: FarPtr {
                segment: ROM_SEGMENT,
                offset: OEM_STRING_OFFSET,
            },
            // Fixed 6-bit DAC.
            capabilities: 0,
            video_modes: FarPtr {
                segment: ROM_SEGMENT,
                offset: MODE_LIST_OFFSET,
            },
            total_memory: (self.card.config.vram_kib / 64) as u16,
        }
    }

    /// The 256-byte VbeInfoBlock (4F00h).
    pub fn vbe_info_block(&self) -> [u8; 256] {
        self.vbe_info().to_bytes()
    }

    /// The ModeInfoBlock fields of `mode` (4F01h) for this card.
    pub fn mode_info(&self, mode: VesaMode) -> ModeInfo {
        let cfg = &self.card.config;
        let window_b = cfg.window_b;
        ModeInfo {
            mode_attributes: if mode.fits(cfg.vram_bytes()) {
                0x1B
            } else {
                0x1A
            },
            win_a_attributes: 0x07,
            win_b_attributes: if window_b { 0x07 } else { 0x00 },
            win_granularity: cfg.granularity_kib as u16,
            win_size: CardConfig::WINDOW_KIB as u16,
            win_a_segment: CardConfig::WINDOW_SEGMENT,
            win_b_segment: if window_b {
                CardConfig::WINDOW_B_SEGMENT
            } else {
                0
            },
            win_func_ptr: FarPtr {
                segment: ROM_SEGMENT,
                offset: WIN_FUNC_OFFSET,
            },
            bytes_per_scan_line: mode.bytes_per_scan_line(),
            x_resolution: mode.width,
            y_resolution: mode.height,
            x_char_size: 8,
            y_char_size: 16,
            number_of_planes: mode.planes(),
            bits_per_pixel: mode.bits_per_pixel(),
            number_of_banks: 1,
            memory_model: mode.model.code(),
            bank_size: 0,
            number_of_image_pages: mode.image_pages(cfg.vram_bytes()),
            reserved: 1,
        }
    }

    /// The 256-byte ModeInfoBlock of `mode` (4F01h) for this card.
    pub fn mode_info_block(&self, mode: VesaMode) -> [u8; 256] {
        self.mode_info(mode).to_bytes()
    }
}
