//! The machine a DOS program runs on, reduced to what video needs: one
//! megabyte of real-mode memory with the BIOS ROM, the card and its I/O
//! ports. INT 10h on it is [`super::bios`].
//!
//! Memory map: A0000h-AFFFFh is window A in the VESA modes, B0000h-BFFFFh
//! window B when the card has one, B8000h-BFFFFh the text buffer in text
//! mode; unmapped parts of A0000h-BFFFFh read FFh and drop writes;
//! C0000h-FFFFFh is ROM (the BIOS's OEM string, mode list and window
//! function), read-only for the CPU.

use super::attribute::port as attr_port;
use super::card::{Card, CardConfig, VideoMode};
use super::graphics::port as gc_port;
use super::modes::MODES;
use super::sequencer::port as seq_port;

/// Where the BIOS ROM keeps what the VbeInfoBlock points to.
pub(super) const ROM_SEGMENT: u16 = 0xC000;
pub(super) const OEM_STRING_OFFSET: u16 = 0x0100;
pub(super) const MODE_LIST_OFFSET: u16 = 0x0140;
pub(super) const WIN_FUNC_OFFSET: u16 = 0x0160;
/// First linear address of the ROM (read-only for CPU writes).
const ROM_START: usize = 0xC0000;
/// The OEM string of the VbeInfoBlock.
pub const OEM_STRING: &str = "vesaray VBE 1.2 SVGA";

/// Where a CPU access to a linear address goes.
enum Target {
    /// Conventional memory or ROM.
    Memory,
    /// Window `w` of the card at this offset.
    Window(usize, u16),
    /// The text buffer at this offset.
    Text(u16),
    /// Video address space nothing answers in.
    Unmapped,
}

/// A real-mode PC reduced to what video needs: conventional memory and
/// ROM, the card and its ports, and INT 10h.
#[derive(Debug, Clone)]
pub struct Machine {
    /// The SVGA card.
    pub card: Card,
    /// One megabyte of real-mode address space (A0000h-BFFFFh belongs to
    /// the card and does not read from here).
    pub memory: Vec<u8>,
    /// The vertical-retrace bit input status 1 (3DAh) shows next: it
    /// toggles on every read, so that retrace wait loops end.
    pub retrace: bool,
}

impl Machine {
    /// A machine with a card built as `config`, in text mode.
    pub fn new(config: CardConfig) -> Machine {
        let mut m = Machine {
            card: Card::new(config),
            memory: vec![0; 0x10_0000],
            retrace: false,
        };
        // The ROM: OEM string, mode list, and a RETF for WinFuncPtr.
        let mut oem = OEM_STRING.as_bytes().to_vec();
        oem.push(0);
        m.rom_write(OEM_STRING_OFFSET, &oem);
        let mut list: Vec<u8> = MODES
            .iter()
            .flat_map(|md| md.number.to_le_bytes())
            .collect();
        list.extend_from_slice(&0xFFFFu16.to_le_bytes());
        m.rom_write(MODE_LIST_OFFSET, &list);
        m.rom_write(WIN_FUNC_OFFSET, &[0xCB]);
        m
    }

    fn rom_write(&mut self, offset: u16, data: &[u8]) {
        let at = Self::linear(ROM_SEGMENT, offset);
        self.memory[at..at + data.len()].copy_from_slice(data);
    }

    fn linear(segment: u16, offset: u16) -> usize {
        ((segment as usize) << 4).wrapping_add(offset as usize) & 0xF_FFFF
    }

    /// Where linear address `a` goes.
    fn target(&self, a: usize) -> Target {
        if !(0xA0000..0xC0000).contains(&a) {
            return Target::Memory;
        }
        match self.card.mode {
            VideoMode::Vesa(_) => {
                for w in 0..2 {
                    if let Some(seg) = self.card.window_segment(w) {
                        let base = (seg as usize) << 4;
                        if (base..base + 0x10000).contains(&a) {
                            return Target::Window(w, (a - base) as u16);
                        }
                    }
                }
                Target::Unmapped
            }
            VideoMode::Text if a >= 0xB8000 => Target::Text((a - 0xB8000) as u16),
            VideoMode::Text => Target::Unmapped,
        }
    }

    /// The addresses of a block of `len` bytes at linear address `a`
    /// (offset `offset` in its segment) if they are all conventional
    /// memory below the video area and the offset does not wrap: then a
    /// block access is one slice copy, the same as byte by byte.
    fn plain_memory(a: usize, offset: u16, len: usize) -> Option<std::ops::Range<usize>> {
        (usize::from(offset) + len <= 0x10000 && a + len <= 0xA0000).then_some(a..a + len)
    }

    /// A CPU byte write at `segment:offset`.
    pub fn write_u8(&mut self, segment: u16, offset: u16, value: u8) {
        let a = Self::linear(segment, offset);
        match self.target(a) {
            Target::Memory if a < ROM_START => self.memory[a] = value,
            Target::Memory | Target::Unmapped => {}
            Target::Window(w, o) => self.card.window_write(w, o, value),
            Target::Text(o) => self.card.text_write(o, value),
        }
    }

    /// A CPU byte read at `segment:offset` (in planar modes it loads the
    /// latches, hence `&mut`).
    pub fn read_u8(&mut self, segment: u16, offset: u16) -> u8 {
        let a = Self::linear(segment, offset);
        match self.target(a) {
            Target::Memory => self.memory[a],
            Target::Unmapped => 0xFF,
            Target::Window(w, o) => self.card.window_read(w, o),
            Target::Text(o) => self.card.text_read(o),
        }
    }

    /// A CPU block write (`rep movsb`) at `segment:offset`; the offset
    /// wraps at 64 KiB as in real mode.
    pub fn write_block(&mut self, segment: u16, offset: u16, data: &[u8]) {
        let a = Self::linear(segment, offset);
        if let Some(range) = Self::plain_memory(a, offset, data.len()) {
            self.memory[range].copy_from_slice(data);
            return;
        }
        if let Target::Window(w, o) = self.target(a) {
            if usize::from(o) + data.len() <= 0x10000 && usize::from(offset) + data.len() <= 0x10000
            {
                self.card.window_write_block(w, o, data);
                return;
            }
        }
        for (i, &b) in data.iter().enumerate() {
            self.write_u8(segment, offset.wrapping_add(i as u16), b);
        }
    }

    /// [`write_block`](Self::write_block) of a block that may be longer
    /// than the 64 KiB its offset can reach: a byte written later at the
    /// same address replaces one written before (a write's effect does
    /// not depend on what the address held), so only the last 64 KiB are
    /// written, in at most two blocks split at the offset's wrap.
    pub fn write_block_wrapping(&mut self, segment: u16, offset: u16, data: &[u8]) {
        let skip = data.len().saturating_sub(0x10000);
        let tail = &data[skip..];
        let start = ((usize::from(offset) + skip) & 0xFFFF) as u16;
        let first = tail.len().min(0x10000 - usize::from(start));
        self.write_block(segment, start, &tail[..first]);
        if first < tail.len() {
            self.write_block(segment, 0, &tail[first..]);
        }
    }

    /// A CPU block read at `segment:offset`.
    pub fn read_block(&mut self, segment: u16, offset: u16, len: usize) -> Vec<u8> {
        let mut out = Vec::with_capacity(len);
        self.read_block_into(segment, offset, len, &mut out);
        out
    }

    /// [`read_block`](Self::read_block), appended to `out`.
    pub fn read_block_into(&mut self, segment: u16, offset: u16, len: usize, out: &mut Vec<u8>) {
        let a = Self::linear(segment, offset);
        if let Some(range) = Self::plain_memory(a, offset, len) {
            out.extend_from_slice(&self.memory[range]);
            return;
        }
        if let Target::Window(w, o) = self.target(a) {
            if usize::from(o) + len <= 0x10000 && usize::from(offset) + len <= 0x10000 {
                self.card.window_read_block_into(w, o, len, out);
                return;
            }
        }
        out.extend((0..len).map(|i| self.read_u8(segment, offset.wrapping_add(i as u16))));
    }

    /// `out port, al`. Ports: attribute controller 3C0h, sequencer
    /// 3C4h/3C5h, DAC 3C6h-3C9h, graphics controller 3CEh/3CFh; others
    /// are ignored.
    pub fn out_u8(&mut self, port: u16, value: u8) {
        match port {
            attr_port::INDEX_DATA => self.card.attribute.write_port(port, value),
            seq_port::INDEX | seq_port::DATA => self.card.sequencer.write_port(port, value),
            0x3C6..=0x3C9 => self.card.dac.write_port(port, value),
            gc_port::INDEX | gc_port::DATA => self.card.graphics.write_port(port, value),
            _ => {}
        }
    }

    /// `in al, port` (FFh for ports nothing answers on). Reading 3DAh
    /// resets the attribute flip-flop and returns a toggling retrace bit
    /// (bits 3 and 0).
    pub fn in_u8(&mut self, port: u16) -> u8 {
        match port {
            attr_port::INDEX_DATA | attr_port::DATA_READ => self.card.attribute.read_port(port),
            seq_port::INDEX | seq_port::DATA => self.card.sequencer.read_port(port),
            0x3C6..=0x3C9 => self.card.dac.read_port(port),
            gc_port::INDEX | gc_port::DATA => self.card.graphics.read_port(port),
            attr_port::INPUT_STATUS_1 => {
                self.card.attribute.reset_flip_flop();
                self.retrace = !self.retrace;
                if self.retrace {
                    0x09
                } else {
                    0x00
                }
            }
            _ => 0xFF,
        }
    }
}
