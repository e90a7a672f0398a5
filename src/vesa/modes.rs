//! The eight standard VESA modes 100h-107h (Table 2 of the article) and the
//! values their ModeInfoBlock reports (DESIGN section 5, DOSBox's VBE 1.2).

/// How a mode stores pixels (`MemoryModel` of the ModeInfoBlock).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MemoryModel {
    /// 03h: four planes, 16 colours.
    Planar,
    /// 04h: one byte per pixel, 256 colours.
    Packed,
}

impl MemoryModel {
    /// The `MemoryModel` byte.
    pub fn code(self) -> u8 {
        match self {
            MemoryModel::Planar => 3,
            MemoryModel::Packed => 4,
        }
    }
}

/// One standard VESA mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VesaMode {
    /// The mode number (100h-107h).
    pub number: u16,
    /// `XResolution`.
    pub width: u16,
    /// `YResolution`.
    pub height: u16,
    /// Packed 256-colour or planar 16-colour.
    pub model: MemoryModel,
}

/// Modes 100h-107h in order.
pub const MODES: [VesaMode; 8] = [
    mode(0x100, 640, 400, MemoryModel::Packed),
    mode(0x101, 640, 480, MemoryModel::Packed),
    mode(0x102, 800, 600, MemoryModel::Planar),
    mode(0x103, 800, 600, MemoryModel::Packed),
    mode(0x104, 1024, 768, MemoryModel::Planar),
    mode(0x105, 1024, 768, MemoryModel::Packed),
    mode(0x106, 1280, 1024, MemoryModel::Planar),
    mode(0x107, 1280, 1024, MemoryModel::Packed),
];

const fn mode(number: u16, width: u16, height: u16, model: MemoryModel) -> VesaMode {
    VesaMode {
        number,
        width,
        height,
        model,
    }
}

impl VesaMode {
    /// The mode with this number (bit 15, "keep memory", ignored).
    pub fn find(number: u16) -> Option<VesaMode> {
        let number = number & 0x7fff;
        MODES.iter().copied().find(|m| m.number == number)
    }

    /// `NumberOfPlanes`.
    pub fn planes(self) -> u8 {
        match self.model {
            MemoryModel::Planar => 4,
            MemoryModel::Packed => 1,
        }
    }

    /// `BitsPerPixel`.
    pub fn bits_per_pixel(self) -> u8 {
        match self.model {
            MemoryModel::Planar => 4,
            MemoryModel::Packed => 8,
        }
    }

    /// The number of colours (16 or 256).
    pub fn colors(self) -> u16 {
        1 << self.bits_per_pixel()
    }

    /// `BytesPerScanLine`: the width for packed modes, width/8 per plane
    /// for planar modes.
    pub fn bytes_per_scan_line(self) -> u16 {
        match self.model {
            MemoryModel::Planar => self.width / 8,
            MemoryModel::Packed => self.width,
        }
    }

    /// Bytes of one page in the window's address space (one plane for
    /// planar modes).
    pub fn page_bytes(self) -> u32 {
        self.bytes_per_scan_line() as u32 * self.height as u32
    }

    /// The window address space a card with `vram_bytes` offers this mode:
    /// all of it for packed modes, a quarter (one plane) for planar modes.
    pub fn address_space(self, vram_bytes: u32) -> u32 {
        match self.model {
            MemoryModel::Planar => vram_bytes / 4,
            MemoryModel::Packed => vram_bytes,
        }
    }

    /// Whether a card with `vram_bytes` of video memory can hold the mode.
    pub fn fits(self, vram_bytes: u32) -> bool {
        self.page_bytes() <= self.address_space(vram_bytes)
    }

    /// `NumberOfImagePages`: the address space divided by the page size
    /// rounded up to 64 KiB, minus one (0 when not even one page fits).
    pub fn image_pages(self, vram_bytes: u32) -> u8 {
        let page = self.page_bytes().div_ceil(0x10000) * 0x10000;
        let pages = self.address_space(vram_bytes) / page;
        pages.saturating_sub(1).min(255) as u8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_two_of_the_article() {
        let t: Vec<_> = MODES
            .iter()
            .map(|m| (m.number, m.width, m.height, m.colors()))
            .collect();
        assert_eq!(
            t,
            vec![
                (0x100, 640, 400, 256),
                (0x101, 640, 480, 256),
                (0x102, 800, 600, 16),
                (0x103, 800, 600, 256),
                (0x104, 1024, 768, 16),
                (0x105, 1024, 768, 256),
                (0x106, 1280, 1024, 16),
                (0x107, 1280, 1024, 256),
            ]
        );
    }

    #[test]
    fn image_pages_and_fit() {
        let m107 = VesaMode::find(0x107).unwrap();
        assert!(!m107.fits(1024 * 1024));
        assert!(m107.fits(2 * 1024 * 1024));
        assert_eq!(m107.image_pages(2 * 1024 * 1024), 0);
        assert_eq!(m107.image_pages(4 * 1024 * 1024), 2);
        let m101 = VesaMode::find(0x101).unwrap();
        assert_eq!(m101.image_pages(4 * 1024 * 1024), 11);
        let m102 = VesaMode::find(0x102).unwrap();
        assert_eq!(m102.bytes_per_scan_line(), 100);
        assert_eq!(m102.image_pages(4 * 1024 * 1024), 15);
        assert_eq!(VesaMode::find(0x8101), Some(m101));
        assert_eq!(VesaMode::find(0x108), None);
    }
}
