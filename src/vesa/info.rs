//! The two VBE 1.2 information blocks as plain structs with their exact
//! 256-byte layouts (notes section 1): [`VbeInfo`] (4F00h) and
//! [`ModeInfo`] (4F01h). The BIOS encodes them into the caller's buffer;
//! programs (and `vesaray modes`) decode the bytes they got back.

use serde::Serialize;

/// Size of both blocks in VBE 1.2.
pub const BLOCK_BYTES: usize = 256;

fn put16(b: &mut [u8; BLOCK_BYTES], at: usize, v: u16) {
    b[at..at + 2].copy_from_slice(&v.to_le_bytes());
}

fn put32(b: &mut [u8; BLOCK_BYTES], at: usize, v: u32) {
    b[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

fn get16(b: &[u8; BLOCK_BYTES], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn get32(b: &[u8; BLOCK_BYTES], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// A real-mode far pointer as the blocks store it: offset in the low
/// word, segment in the high word.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct FarPtr {
    /// Segment.
    pub segment: u16,
    /// Offset.
    pub offset: u16,
}

impl FarPtr {
    /// The DWORD stored in a block.
    pub fn to_u32(self) -> u32 {
        (u32::from(self.segment) << 16) | u32::from(self.offset)
    }

    /// The pointer a stored DWORD holds.
    pub fn from_u32(v: u32) -> FarPtr {
        FarPtr {
            segment: (v >> 16) as u16,
            offset: v as u16,
        }
    }
}

/// The VbeInfoBlock (4F00h, VBE 1.2: 20 bytes of fields, 236 reserved).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VbeInfo {
    /// 00h `VESASignature`, "VESA".
    pub signature: [u8; 4],
    /// 04h `VESAVersion`, BCD (0102h).
    pub version: u16,
    /// 06h `OEMStringPtr`.
    pub oem_string: FarPtr,
    /// 0Ah `Capabilities` (bit 0: switchable DAC width).
    pub capabilities: u32,
    /// 0Eh `VideoModePtr`: WORD mode numbers ending in FFFFh.
    pub video_modes: FarPtr,
    /// 12h `TotalMemory` in 64 KiB blocks.
    pub total_memory: u16,
}

impl VbeInfo {
    /// The 256 bytes (reserved bytes zero).
    pub fn to_bytes(&self) -> [u8; BLOCK_BYTES] {
        let mut b = [0u8; BLOCK_BYTES];
        b[0..4].copy_from_slice(&self.signature);
        put16(&mut b, 0x04, self.version);
        put32(&mut b, 0x06, self.oem_string.to_u32());
        put32(&mut b, 0x0A, self.capabilities);
        put32(&mut b, 0x0E, self.video_modes.to_u32());
        put16(&mut b, 0x12, self.total_memory);
        b
    }

    /// The fields of a block.
    pub fn from_bytes(b: &[u8; BLOCK_BYTES]) -> VbeInfo {
        VbeInfo {
            signature: [b[0], b[1], b[2], b[3]],
            version: get16(b, 0x04),
            oem_string: FarPtr::from_u32(get32(b, 0x06)),
            capabilities: get32(b, 0x0A),
            video_modes: FarPtr::from_u32(get32(b, 0x0E)),
            total_memory: get16(b, 0x12),
        }
    }
}

/// The VBE 1.2 fields of a ModeInfoBlock (4F01h, 00h-1Eh; the direct
/// colour fields 1Fh-27h are zero for the modes 100h-107h and not kept).
/// Serialized with the standard's field names (`WinFuncPtr` and the
/// reserved byte left out).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "PascalCase")]
pub struct ModeInfo {
    /// 00h: D0 supported by this hardware, D1 extended info, D2 BIOS
    /// output, D3 colour, D4 graphics.
    pub mode_attributes: u16,
    /// 02h: D0 exists, D1 readable, D2 writable.
    pub win_a_attributes: u8,
    /// 03h: as window A.
    pub win_b_attributes: u8,
    /// 04h: KiB.
    pub win_granularity: u16,
    /// 06h: KiB.
    pub win_size: u16,
    /// 08h.
    pub win_a_segment: u16,
    /// 0Ah.
    pub win_b_segment: u16,
    /// 0Ch: the far-call window function.
    #[serde(skip)]
    pub win_func_ptr: FarPtr,
    /// 10h: per plane in planar modes.
    pub bytes_per_scan_line: u16,
    /// 12h.
    pub x_resolution: u16,
    /// 14h.
    pub y_resolution: u16,
    /// 16h.
    pub x_char_size: u8,
    /// 17h.
    pub y_char_size: u8,
    /// 18h.
    pub number_of_planes: u8,
    /// 19h.
    pub bits_per_pixel: u8,
    /// 1Ah.
    pub number_of_banks: u8,
    /// 1Bh: 3 planar, 4 packed.
    pub memory_model: u8,
    /// 1Ch: KiB.
    pub bank_size: u8,
    /// 1Dh: complete images that fit beside the first one.
    pub number_of_image_pages: u8,
    /// 1Eh: 1 in VBE 1.2.
    #[serde(skip)]
    pub reserved: u8,
}

impl ModeInfo {
    /// The 256 bytes (everything past 1Eh zero).
    pub fn to_bytes(&self) -> [u8; BLOCK_BYTES] {
        let mut b = [0u8; BLOCK_BYTES];
        put16(&mut b, 0x00, self.mode_attributes);
        b[0x02] = self.win_a_attributes;
        b[0x03] = self.win_b_attributes;
        put16(&mut b, 0x04, self.win_granularity);
        put16(&mut b, 0x06, self.win_size);
        put16(&mut b, 0x08, self.win_a_segment);
        put16(&mut b, 0x0A, self.win_b_segment);
        put32(&mut b, 0x0C, self.win_func_ptr.to_u32());
        put16(&mut b, 0x10, self.bytes_per_scan_line);
        put16(&mut b, 0x12, self.x_resolution);
        put16(&mut b, 0x14, self.y_resolution);
        b[0x16] = self.x_char_size;
        b[0x17] = self.y_char_size;
        b[0x18] = self.number_of_planes;
        b[0x19] = self.bits_per_pixel;
        b[0x1A] = self.number_of_banks;
        b[0x1B] = self.memory_model;
        b[0x1C] = self.bank_size;
        b[0x1D] = self.number_of_image_pages;
        b[0x1E] = self.reserved;
        b
    }

    /// The fields of a block.
    pub fn from_bytes(b: &[u8; BLOCK_BYTES]) -> ModeInfo {
        ModeInfo {
            mode_attributes: get16(b, 0x00),
            win_a_attributes: b[0x02],
            win_b_attributes: b[0x03],
            win_granularity: get16(b, 0x04),
            win_size: get16(b, 0x06),
            win_a_segment: get16(b, 0x08),
            win_b_segment: get16(b, 0x0A),
            win_func_ptr: FarPtr::from_u32(get32(b, 0x0C)),
            bytes_per_scan_line: get16(b, 0x10),
            x_resolution: get16(b, 0x12),
            y_resolution: get16(b, 0x14),
            x_char_size: b[0x16],
            y_char_size: b[0x17],
            number_of_planes: b[0x18],
            bits_per_pixel: b[0x19],
            number_of_banks: b[0x1A],
            memory_model: b[0x1B],
            bank_size: b[0x1C],
            number_of_image_pages: b[0x1D],
            reserved: b[0x1E],
        }
    }

    /// Whether ModeAttributes bit 0 (supported by this hardware) is set.
    pub fn supported(&self) -> bool {
        self.mode_attributes & 1 != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_round_trip() {
        let m = ModeInfo {
            mode_attributes: 0x1B,
            win_func_ptr: FarPtr {
                segment: 0xC000,
                offset: 0x0160,
            },
            x_resolution: 640,
            reserved: 1,
            ..ModeInfo::default()
        };
        let b = m.to_bytes();
        assert_eq!(&b[0x0C..0x10], &[0x60, 0x01, 0x00, 0xC0]);
        assert_eq!(ModeInfo::from_bytes(&b), m);
        let v = VbeInfo {
            signature: *b"VESA",
            version: 0x0102,
            oem_string: FarPtr::from_u32(0xC000_0100),
            capabilities: 0,
            video_modes: FarPtr::from_u32(0xC000_0140),
            total_memory: 32,
        };
        assert_eq!(VbeInfo::from_bytes(&v.to_bytes()), v);
    }
}
