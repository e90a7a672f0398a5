//! The VGA attribute controller (port 3C0h index/data with its flip-flop,
//! 3C1h data read; reading 3DAh resets the flip-flop). In the 16-colour
//! modes and text mode it turns a 4-bit pixel or attribute colour into a
//! DAC index; DOSBox-style SVGA 256-colour modes bypass it.

/// Ports of the attribute controller.
pub mod port {
    /// Index (first write) and data (second write).
    pub const INDEX_DATA: u16 = 0x3C0;
    /// Data read of the selected index.
    pub const DATA_READ: u16 = 0x3C1;
    /// Input status 1 (colour): a read resets the flip-flop to "index".
    pub const INPUT_STATUS_1: u16 = 0x3DA;
}

/// Register indices past the 16 palette registers.
pub mod reg {
    /// 10h Attribute Mode Control.
    pub const MODE: u8 = 0x10;
    /// 11h Overscan colour.
    pub const OVERSCAN: u8 = 0x11;
    /// 12h Color Plane Enable.
    pub const PLANE_ENABLE: u8 = 0x12;
    /// 13h Horizontal PEL Panning.
    pub const PANNING: u8 = 0x13;
    /// 14h Color Select.
    pub const COLOR_SELECT: u8 = 0x14;
}

/// The 16 default palette registers of the 16-colour modes and text mode
/// (notes section 5.2): EGA colour numbers, 6 is brown (14h).
pub const DEFAULT_PALETTE: [u8; 16] = [
    0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0x14, 0x07, 0x38, 0x39, 0x3A, 0x3B, 0x3C, 0x3D, 0x3E, 0x3F,
];

/// The bits registers 10h-14h keep.
const MASKS: [u8; 5] = [0xEF, 0xFF, 0x3F, 0x0F, 0x0F];

/// The attribute controller: plain state.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Attribute {
    /// Registers 00h-14h.
    pub regs: [u8; 21],
    /// The index (bits 0-4 of the last index write).
    pub index: u8,
    /// Palette address source (index bit 5): set, the screen shows the
    /// palette; clear (while a program loads it), the screen is blank.
    pub pas: bool,
    /// Whether the next 3C0h write is data (`true`) or an index.
    pub data_next: bool,
}

impl Attribute {
    /// The registers as the BIOS sets them for a 16-colour graphics mode
    /// (mode control 01h, all planes enabled, screen on).
    pub fn graphics16() -> Attribute {
        Attribute::with_mode(0x01, 0x00)
    }

    /// The registers as the BIOS sets them for the 256-colour modes: the
    /// VGA's mode 13h values (palette registers 00h-0Fh the identity, mode
    /// control 41h: graphics, 8-bit colour), as DOSBox loads them for its
    /// 8-bit VESA modes. The SVGA modes bypass the controller, so they
    /// change nothing on screen; a program reads them back.
    pub fn graphics256() -> Attribute {
        let mut a = Attribute::with_mode(0x41, 0x00);
        for (i, r) in a.regs[..16].iter_mut().enumerate() {
            *r = i as u8;
        }
        a
    }

    /// The registers as the BIOS sets them for text mode 03h (mode
    /// control 0Ch: line graphics, blink; panning 08h).
    pub fn text() -> Attribute {
        Attribute::with_mode(0x0C, 0x08)
    }

    fn with_mode(mode: u8, panning: u8) -> Attribute {
        let mut regs = [0u8; 21];
        regs[..16].copy_from_slice(&DEFAULT_PALETTE);
        regs[reg::MODE as usize] = mode;
        regs[reg::PLANE_ENABLE as usize] = 0x0F;
        regs[reg::PANNING as usize] = panning;
        Attribute {
            regs,
            index: 0x00,
            pas: true,
            data_next: false,
        }
    }

    /// Sets register `index` (00h-14h; others ignored), keeping only the
    /// bits it has.
    pub fn set(&mut self, index: u8, value: u8) {
        let i = index as usize;
        match i {
            0..=0x0F => self.regs[i] = value & 0x3F,
            0x10..=0x14 => self.regs[i] = value & MASKS[i - 0x10],
            _ => {}
        }
    }

    /// Register `index` (0 for a missing one).
    pub fn get(&self, index: u8) -> u8 {
        self.regs.get(index as usize).copied().unwrap_or(0)
    }

    /// `out 3C0h, value`: index and data alternate. The palette
    /// registers 00h-0Fh take data only while the palette address source
    /// is clear: the VGA loads them with bit 5 of the index at 0 ("set to
    /// 0 to load color values to the registers in the internal palette",
    /// FreeVGA's Attribute Address Register); with the screen on, a write
    /// to them is dropped, as on DOSBox.
    pub fn write_port(&mut self, port: u16, value: u8) {
        if port != port::INDEX_DATA {
            return;
        }
        if self.data_next {
            if !(self.pas && self.index < 0x10) {
                self.set(self.index, value);
            }
        } else {
            self.index = value & 0x1F;
            self.pas = value & 0x20 != 0;
        }
        self.data_next = !self.data_next;
    }

    /// `in al, port` for 3C0h (the index byte) and 3C1h (the selected
    /// register); FFh for other ports.
    pub fn read_port(&self, port: u16) -> u8 {
        match port {
            port::INDEX_DATA => self.index | if self.pas { 0x20 } else { 0 },
            port::DATA_READ => self.get(self.index),
            _ => 0xFF,
        }
    }

    /// A read of input status 1 (3DAh): the flip-flop goes back to
    /// "index".
    pub fn reset_flip_flop(&mut self) {
        self.data_next = false;
    }

    /// The DAC index of 4-bit colour `pixel`: plane enable, palette
    /// register, then color select bits 4-5 (when mode control bit 7 is
    /// set) and 6-7.
    pub fn dac_index(&self, pixel: u8) -> u8 {
        let p = pixel & self.regs[reg::PLANE_ENABLE as usize] & 0x0F;
        let select = self.regs[reg::COLOR_SELECT as usize];
        let mut v = self.regs[p as usize] & 0x3F;
        if self.regs[reg::MODE as usize] & 0x80 != 0 {
            v = (v & 0x0F) | ((select & 0x03) << 4);
        }
        v | ((select & 0x0C) << 4)
    }
}

impl Default for Attribute {
    /// The text-mode registers (the state at power-on).
    fn default() -> Self {
        Attribute::text()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palette_registers_take_data_only_with_the_screen_off() {
        let mut a = Attribute::graphics16();
        // Index 07h with the palette address source set: dropped.
        a.write_port(port::INDEX_DATA, 0x27);
        a.write_port(port::INDEX_DATA, 0x11);
        assert_eq!(a.get(7), 0x07);
        // The same with bit 5 clear: loaded.
        a.write_port(port::INDEX_DATA, 0x07);
        a.write_port(port::INDEX_DATA, 0x11);
        assert_eq!(a.get(7), 0x11);
        // Registers 10h-14h take data either way.
        a.write_port(port::INDEX_DATA, 0x31);
        a.write_port(port::INDEX_DATA, 0x05);
        assert_eq!(a.get(0x11), 0x05);
    }

    #[test]
    fn flip_flop_and_palette_path() {
        let mut a = Attribute::graphics16();
        assert_eq!(a.dac_index(6), 0x14);
        assert_eq!(a.dac_index(9), 0x39);
        a.write_port(port::INDEX_DATA, 0x03);
        assert!(!a.pas);
        a.write_port(port::INDEX_DATA, 0xFF);
        assert_eq!(a.get(3), 0x3F);
        a.write_port(port::INDEX_DATA, 0x20 | reg::COLOR_SELECT);
        a.write_port(port::INDEX_DATA, 0x0F);
        assert!(a.pas);
        assert_eq!(a.dac_index(3), 0xFF);
        a.reset_flip_flop();
        a.write_port(port::INDEX_DATA, 0x20 | reg::PLANE_ENABLE);
        a.write_port(port::INDEX_DATA, 0x01);
        assert_eq!(a.dac_index(0x0E), 0xC0);
    }
}
