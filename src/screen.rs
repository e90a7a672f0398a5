//! What the monitor shows: the card state (mode, video memory, DAC) turned
//! into 0RGB `u32` pixels, a pure function tested without a display. The
//! window and `--screen-png` both draw what it returns.

use crate::vesa::dac::Dac;
use crate::vesa::{Card, MemoryModel, VesaMode, VideoMode};

/// A frame: `width * height` pixels, `0x00RRGGBB`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frame {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Pixels, rows top to bottom.
    pub pixels: Vec<u32>,
}

impl Frame {
    /// The pixels as R, G, B bytes (for PNG files).
    pub fn to_rgb(&self) -> Vec<u8> {
        self.pixels
            .iter()
            .flat_map(|p| [(p >> 16) as u8, (p >> 8) as u8, *p as u8])
            .collect()
    }
}

/// Size of the blank text screen shown in mode 03h (80x25 cells of 8x16).
pub const TEXT_SIZE: (usize, usize) = (640, 400);

/// A packed 256-colour page (`BytesPerScanLine * height` indices from
/// offset 0) through the DAC.
pub fn packed_frame(mode: VesaMode, page: &[u8], dac: &Dac) -> Frame {
    let (w, h) = (mode.width as usize, mode.height as usize);
    let bpl = mode.bytes_per_scan_line() as usize;
    let mut pixels = vec![0u32; w * h];
    for y in 0..h {
        let Some(row) = page.get(y * bpl..y * bpl + w) else {
            break;
        };
        for (p, &i) in pixels[y * w..(y + 1) * w].iter_mut().zip(row) {
            *p = dac.rgb(i);
        }
    }
    Frame {
        width: w,
        height: h,
        pixels,
    }
}

/// The screen of `card`.
pub fn frame(card: &Card) -> Frame {
    match card.mode {
        VideoMode::Vesa(mode) if mode.model == MemoryModel::Packed => {
            packed_frame(mode, &card.vram, &card.dac)
        }
        VideoMode::Vesa(mode) => {
            // Planar: pixel (x, y) at plane address y*BPL + x/8, bit 7 - x%8.
            let (w, h) = (mode.width as usize, mode.height as usize);
            let bpl = mode.bytes_per_scan_line() as usize;
            let mut pixels = vec![0u32; w * h];
            for y in 0..h {
                for x in 0..w {
                    let a = (y * bpl + x / 8) * 4;
                    let bit = 7 - (x % 8);
                    let index =
                        (0..4).fold(0u8, |acc, p| acc | (((card.vram[a + p] >> bit) & 1) << p));
                    pixels[y * w + x] = card.dac.rgb(index);
                }
            }
            Frame {
                width: w,
                height: h,
                pixels,
            }
        }
        VideoMode::Text => Frame {
            width: TEXT_SIZE.0,
            height: TEXT_SIZE.1,
            pixels: vec![card.dac.rgb(0); TEXT_SIZE.0 * TEXT_SIZE.1],
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_pixels_go_through_the_dac() {
        let mode = VesaMode::find(0x100).unwrap();
        let mut dac = Dac::default();
        dac.regs[1] = [63, 0, 0x2A];
        let mut page = vec![0u8; 640 * 400];
        page[641] = 1;
        let f = packed_frame(mode, &page, &dac);
        assert_eq!((f.width, f.height), (640, 400));
        assert_eq!(f.pixels[641], 0xFF00AA);
        assert_eq!(f.pixels[0], 0);
    }
}
