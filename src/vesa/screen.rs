//! What the monitor shows: the card state (mode, video memory, logical
//! line, display start, attribute palette, PEL mask, DAC) turned into
//! 0RGB `u32` pixels, a pure function tested without a display. The
//! window and `--screen-png` both draw what it returns.
//!
//! - Packed 256-colour modes: byte → PEL mask → DAC (the attribute
//!   controller is bypassed, as in DOSBox's SVGA modes).
//! - Planar 16-colour modes: the four plane bits → attribute palette and
//!   color select → PEL mask → DAC; the screen is black while the
//!   attribute controller's palette address source bit is clear.
//! - Text mode 03h: 720x400, 80x25 cells of 9x16 pixels, each
//!   character's glyph ([`text::cell_dots`]: the VGA's code page 437 font
//!   and its 9th-column rule) in its foreground colour on its background
//!   colour; with the blink bit of the attribute mode control set,
//!   attribute bit 7 makes the character blink (32 frames shown, 32
//!   hidden) instead of a bright background; the cursor at the CRTC's
//!   cursor location blinks 16 frames on, 16 off. [`frame_at`] draws the
//!   screen at a given vertical retrace (70 a second), [`frame`] at the
//!   first (cursor and blinking characters shown).
//!
//! Memory wraps at the end of the mode's address space; horizontal pel
//! panning is not modelled.

use crate::ray::Capture;
use crate::vesa::card::TEXT_BUFFER_BYTES;
use crate::vesa::dac::Dac;
use crate::vesa::text;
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

/// Size of the text screen of mode 03h (80x25 cells of 9x16).
pub const TEXT_SIZE: (usize, usize) = (720, 400);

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

/// What the screen showed when RAY left graphics: the captured page
/// through the captured DAC.
pub fn capture_frame(capture: &Capture) -> Frame {
    let dac = Dac {
        regs: capture.dac,
        ..Dac::default()
    };
    packed_frame(capture.mode, &capture.vram, &dac)
}

/// The size of the screen of `card` in pixels.
pub fn size(card: &Card) -> (usize, usize) {
    match card.mode {
        VideoMode::Vesa(mode) => (mode.width as usize, mode.height as usize),
        VideoMode::Text => TEXT_SIZE,
    }
}

/// The screen of `card` (at the first vertical retrace: the cursor and
/// the blinking characters shown).
pub fn frame(card: &Card) -> Frame {
    frame_at(card, 0)
}

/// The screen of `card` at vertical retrace `retrace` since the mode
/// set (what blinks in text mode depends on it).
pub fn frame_at(card: &Card, retrace: u64) -> Frame {
    match card.mode {
        VideoMode::Vesa(mode) => vesa_frame(card, mode),
        VideoMode::Text => text_frame(card, retrace),
    }
}

fn vesa_frame(card: &Card, mode: VesaMode) -> Frame {
    let (w, h) = (mode.width as usize, mode.height as usize);
    let mut pixels = vec![0u32; w * h];
    let space = card.address_space() as usize;
    let bpl = card.line_bytes as usize;
    let start = card.display_start_address() as usize;
    if space == 0 {
        return Frame {
            width: w,
            height: h,
            pixels,
        };
    }
    match mode.model {
        MemoryModel::Packed => {
            for (y, row) in pixels.chunks_exact_mut(w).enumerate() {
                let line = start + y * bpl;
                for (x, p) in row.iter_mut().enumerate() {
                    *p = card.dac.rgb(card.vram[(line + x) % space]);
                }
            }
        }
        MemoryModel::Planar if !card.attribute.pas => {}
        MemoryModel::Planar => {
            // The 16 colours once, through the attribute controller.
            let colors: Vec<u32> = (0..16u8)
                .map(|i| card.dac.rgb(card.attribute.dac_index(i)))
                .collect();
            for (y, row) in pixels.chunks_exact_mut(w).enumerate() {
                let line = start + y * bpl;
                for (x, p) in row.iter_mut().enumerate() {
                    let a = ((line + x / 8) % space) * 4;
                    let bit = 7 - (x % 8);
                    let index = (0..4).fold(0usize, |acc, plane| {
                        acc | ((((card.vram[a + plane] >> bit) & 1) as usize) << plane)
                    });
                    *p = colors[index];
                }
            }
        }
    }
    Frame {
        width: w,
        height: h,
        pixels,
    }
}

fn text_frame(card: &Card, retrace: u64) -> Frame {
    let (w, h) = TEXT_SIZE;
    let mut pixels = vec![0u32; w * h];
    if card.attribute.pas {
        let mode = card.attribute.get(0x10);
        let (blink, line_graphics) = (mode & 0x08 != 0, mode & 0x04 != 0);
        let cursor_on = (retrace / text::CURSOR_BLINK_FRAMES).is_multiple_of(2);
        let blink_shown = (retrace / text::TEXT_BLINK_FRAMES).is_multiple_of(2);
        let color = |index: u8| card.dac.rgb(card.attribute.dac_index(index));
        let cursor = usize::from(card.cursor);
        let (cw, ch) = text::CELL;
        for (y, row) in pixels.chunks_exact_mut(w).enumerate() {
            let line = y % ch;
            for (column, cell_pixels) in row.chunks_exact_mut(cw).enumerate() {
                let cell = (y / ch) * 80 + column;
                let byte = card.vram[(cell * 2) % TEXT_BUFFER_BYTES];
                let attr = card.vram[(cell * 2 + 1) % TEXT_BUFFER_BYTES];
                let background = color(if blink { (attr >> 4) & 7 } else { attr >> 4 });
                let foreground = color(attr & 0x0F);
                let hidden = blink && attr & 0x80 != 0 && !blink_shown;
                let dots = if cell == cursor && cursor_on && text::CURSOR_LINES.contains(&line) {
                    0x1FF
                } else if hidden {
                    0
                } else {
                    text::cell_dots(byte, line, line_graphics)
                };
                for (x, p) in cell_pixels.iter_mut().enumerate() {
                    *p = if dots >> (8 - x) & 1 != 0 {
                        foreground
                    } else {
                        background
                    };
                }
            }
        }
    }
    Frame {
        width: w,
        height: h,
        pixels,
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

    #[test]
    fn text_cells_show_their_glyphs_in_nine_dots() {
        let mut pc = crate::vesa::Machine::new(crate::vesa::CardConfig::default());
        pc.print("C:\\>");
        let f = frame(&pc.card);
        assert_eq!((f.width, f.height), (720, 400));
        let grey = pc.card.dac.rgb(pc.card.attribute.dac_index(7));
        let glyph = text::glyph(b'C');
        for (line, bits) in glyph.iter().enumerate() {
            for x in 0..9 {
                let on = x < 8 && bits >> (7 - x) & 1 != 0;
                assert_eq!(f.pixels[line * 720 + x], if on { grey } else { 0 });
            }
        }
        // The cursor after the prompt: two solid lines in cell (4, 0), on
        // for 16 retraces, then off for 16.
        let cursor = |f: &Frame, line: usize| f.pixels[line * 720 + 36..line * 720 + 45].to_vec();
        assert_eq!(cursor(&f, 13), [grey; 9]);
        assert_eq!(cursor(&f, 12), [0; 9]);
        assert_eq!(cursor(&frame_at(&pc.card, 15), 14), [grey; 9]);
        assert_eq!(cursor(&frame_at(&pc.card, 16), 14), [0; 9]);
        assert_eq!(cursor(&frame_at(&pc.card, 32), 14), [grey; 9]);
    }

    #[test]
    fn attributes_give_colours_and_blink() {
        let mut pc = crate::vesa::Machine::new(crate::vesa::CardConfig::default());
        // A full block, bright white on blue, blinking (bit 7).
        pc.card.vram[0] = 0xDB;
        pc.card.vram[1] = 0x9F;
        let (white, blue) = (0xFFFFFF, 0x0000AA);
        let shown = frame_at(&pc.card, 0);
        assert_eq!(shown.pixels[5 * 720], white);
        // The 9th column of a block (C0h-DFh) repeats the 8th.
        assert_eq!(shown.pixels[5 * 720 + 8], white);
        let hidden = frame_at(&pc.card, 32);
        assert_eq!(hidden.pixels[5 * 720], blue);
        assert_eq!(frame_at(&pc.card, 64).pixels[5 * 720], white);
        // Without the blink bit of the mode control, bit 7 is a bright
        // background and nothing blinks.
        let mode = pc.card.attribute.get(0x10);
        pc.card.attribute.set(0x10, mode & !0x08);
        let f = frame_at(&pc.card, 32);
        assert_eq!(f.pixels[5 * 720], white);
        assert_eq!(f.pixels[720 * 16 - 1], 0);
        pc.card.vram[0] = b' ';
        assert_eq!(frame_at(&pc.card, 32).pixels[5 * 720], 0x5555FF);
    }
}
