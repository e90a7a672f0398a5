//! Text mode 03h as a DOS program leaves it: the BIOS's cursor (kept in
//! the BIOS data area at 0040:0050h, shown by the card's CRTC cursor
//! location) and its teletype output (INT 10h AH=0Eh, the way DOS prints
//! to the console), into the character/attribute pairs at B800h; and the
//! PC font the monitor draws them with.
//!
//! The font is the VGA BIOS's 8x16 font of code page 437, all 256 glyphs
//! (IBM's `CP437.F16`, as the `codepage437` crate ships it, MIT): 16 lines
//! of 8 pixels, the most significant bit the leftmost. The card draws each
//! in a 9-pixel cell ([`CELL`]); the 9th column repeats the 8th for the
//! line-drawing glyphs C0h-DFh ([`LINE_GRAPHICS`]) and is background for
//! the others, as the VGA does with the attribute controller's line
//! graphics bit set (the BIOS sets it for mode 03h).

use super::bios::{Machine, Regs};
use super::card::VideoMode;

/// Columns of the text screen.
pub const COLUMNS: u16 = 80;
/// Rows of the text screen.
pub const ROWS: u16 = 25;
/// The attribute of blank cells and of printed text: light grey on black.
pub const NORMAL: u8 = 0x07;
/// The scan lines of the cursor in the 9x16 cell (the VGA BIOS's 0Dh-0Eh
/// for mode 03h).
pub const CURSOR_LINES: std::ops::RangeInclusive<usize> = 13..=14;
/// The cell of mode 03h in pixels: 9 dots across (8 of the glyph and the
/// 9th column), 16 scan lines.
pub const CELL: (usize, usize) = (9, 16);
/// The glyphs whose 9th column repeats their 8th (the box-drawing and
/// block characters, so that lines join).
pub const LINE_GRAPHICS: std::ops::RangeInclusive<u8> = 0xC0..=0xDF;
/// Vertical retraces (at 70 Hz in mode 03h) the cursor stays on, then
/// off: it blinks 16 frames on, 16 off.
pub const CURSOR_BLINK_FRAMES: u64 = 16;
/// Vertical retraces characters with the blink attribute stay shown, then
/// hidden: 32 each way, half the cursor's rate, as on the VGA.
pub const TEXT_BLINK_FRAMES: u64 = 32;
/// The vertical refresh of mode 03h (720x400 at 70 Hz).
pub const TEXT_REFRESH_HZ: f64 = 70.0;

/// The BIOS data area's cursor position of page 0: column, then row.
const BDA_CURSOR: usize = 0x450;

/// The glyph of character `byte`: 16 lines of 8 pixels, bit 7 the
/// leftmost.
pub fn glyph(byte: u8) -> [u8; 16] {
    let at = usize::from(byte) * 16;
    let mut lines = [0u8; 16];
    lines.copy_from_slice(&codepage437::raw::CP437_F16[at..at + 16]);
    lines
}

/// The 9 dots of line `line` of `byte`'s cell, bit 8 the leftmost (the
/// 9th column, bit 0, as [`LINE_GRAPHICS`] says when `line_graphics`).
pub fn cell_dots(byte: u8, line: usize, line_graphics: bool) -> u16 {
    let bits = u16::from(glyph(byte)[line % 16]);
    let ninth = line_graphics && LINE_GRAPHICS.contains(&byte);
    (bits << 1) | if ninth { bits & 1 } else { 0 }
}

impl Machine {
    /// The cursor of page 0 (column, row), from the BIOS data area.
    pub fn cursor(&self) -> (u16, u16) {
        let column = u16::from(self.memory[BDA_CURSOR]);
        let row = u16::from(self.memory[BDA_CURSOR + 1]);
        (column.min(COLUMNS - 1), row.min(ROWS - 1))
    }

    /// Moves the cursor of page 0 to `(column, row)` (clamped to the
    /// screen): the BIOS data area and the CRTC's cursor location.
    pub fn set_cursor(&mut self, column: u16, row: u16) {
        let (column, row) = (column.min(COLUMNS - 1), row.min(ROWS - 1));
        self.memory[BDA_CURSOR] = column as u8;
        self.memory[BDA_CURSOR + 1] = row as u8;
        self.card.cursor = row * COLUMNS + column;
    }

    /// INT 10h AH=02h: set the cursor position (BH page, DH row, DL
    /// column); only page 0 is modelled.
    pub(super) fn set_cursor_call(&mut self, r: &Regs) {
        if r.bh() == 0 {
            self.set_cursor(u16::from(r.dx as u8), r.dx >> 8);
        }
    }

    /// INT 10h AH=03h: the cursor position (DH row, DL column) and the
    /// cursor's scan lines (CH start, CL end) of page 0.
    pub(super) fn get_cursor_call(&mut self, r: &mut Regs) {
        let (column, row) = self.cursor();
        r.dx = (row << 8) | column;
        r.cx = ((*CURSOR_LINES.start() as u16) << 8) | *CURSOR_LINES.end() as u16;
    }

    /// INT 10h AH=0Eh: teletype output of AL on page 0, in text mode.
    pub(super) fn teletype_call(&mut self, r: &Regs) {
        self.teletype(r.al());
    }

    /// Writes `byte` at the cursor as the BIOS's teletype does: BEL
    /// (07h) rings (nothing here), BS (08h) moves back, LF (0Ah) goes down
    /// a line, CR (0Dh) to the start of the line; any other byte is stored
    /// at the cursor (the cell's attribute kept) and the cursor moves on,
    /// wrapping at column 80. Below the last line the screen scrolls up.
    /// Nothing happens outside text mode.
    pub fn teletype(&mut self, byte: u8) {
        if self.card.mode != VideoMode::Text {
            return;
        }
        let (mut column, mut row) = self.cursor();
        match byte {
            0x07 => {}
            0x08 => column = column.saturating_sub(1),
            0x0A => row += 1,
            0x0D => column = 0,
            _ => {
                let cell = usize::from(row * COLUMNS + column) * 2;
                self.card.vram[cell] = byte;
                column += 1;
                if column == COLUMNS {
                    column = 0;
                    row += 1;
                }
            }
        }
        if row == ROWS {
            self.scroll_up();
            row = ROWS - 1;
        }
        self.set_cursor(column, row);
    }

    /// Prints `text` through [`teletype`](Self::teletype), byte by byte.
    pub fn print(&mut self, text: &str) {
        for b in text.bytes() {
            self.teletype(b);
        }
    }

    /// Moves every line of page 0 up by one and blanks the last.
    fn scroll_up(&mut self) {
        let line = usize::from(COLUMNS) * 2;
        let page = line * usize::from(ROWS);
        self.card.vram.copy_within(line..page, 0);
        for cell in self.card.vram[page - line..page].chunks_exact_mut(2) {
            cell.copy_from_slice(&[0x20, NORMAL]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vesa::CardConfig;

    fn line(pc: &Machine, row: usize) -> String {
        let cells = &pc.card.vram[row * 160..(row + 1) * 160];
        cells
            .iter()
            .step_by(2)
            .map(|&b| b as char)
            .collect::<String>()
            .trim_end()
            .to_string()
    }

    #[test]
    fn teletype_prints_lines_and_moves_the_cursor() {
        let mut pc = Machine::new(CardConfig::default());
        pc.print("Colors used : 255\r\n\r\nC:\\>");
        assert_eq!(line(&pc, 0), "Colors used : 255");
        assert_eq!(line(&pc, 1), "");
        assert_eq!(line(&pc, 2), "C:\\>");
        assert_eq!(pc.cursor(), (4, 2));
        assert_eq!(pc.card.cursor, 2 * 80 + 4);
        // The attributes stay light grey on black.
        assert!(pc.card.vram[..4000]
            .iter()
            .skip(1)
            .step_by(2)
            .all(|&a| a == NORMAL));
    }

    #[test]
    fn the_screen_scrolls_and_lines_wrap() {
        let mut pc = Machine::new(CardConfig::default());
        for n in 0..25 {
            pc.print(&format!("line {n}\r\n"));
        }
        assert_eq!(line(&pc, 0), "line 1");
        assert_eq!(line(&pc, 23), "line 24");
        assert_eq!(line(&pc, 24), "");
        pc.print(&"x".repeat(81));
        assert_eq!(pc.cursor(), (1, 24));
        assert_eq!(line(&pc, 23), "x".repeat(80));
        pc.print("\x08\x08y");
        assert_eq!(line(&pc, 24), "y");
    }

    #[test]
    fn the_bios_calls_reach_the_cursor_and_the_screen() {
        let mut pc = Machine::new(CardConfig::default());
        let mut r = Regs {
            ax: 0x0200,
            dx: 0x0A05,
            ..Regs::default()
        };
        pc.int10(&mut r);
        let mut r = Regs {
            ax: 0x0E41,
            ..Regs::default()
        };
        pc.int10(&mut r);
        assert_eq!(pc.card.vram[(10 * 80 + 5) * 2], b'A');
        let mut r = Regs {
            ax: 0x0300,
            ..Regs::default()
        };
        pc.int10(&mut r);
        assert_eq!(r.dx, 0x0A06);
        // A mode set homes the cursor.
        let mut r = Regs {
            ax: 0x0003,
            ..Regs::default()
        };
        pc.int10(&mut r);
        assert_eq!((pc.cursor(), pc.card.cursor), ((0, 0), 0));
    }

    #[test]
    fn glyphs_come_from_the_font_all_256() {
        let font = codepage437::raw::CP437_F16;
        assert_eq!(glyph(b'A')[..], font[0x41 * 16..0x42 * 16]);
        assert_eq!(glyph(b' '), [0; 16]);
        // Code page 437 beyond ASCII: the full block, a box line, ü.
        assert_eq!(glyph(0xDB)[2..14], [0xFF; 12]);
        assert!(glyph(0xC4).contains(&0xFF));
        assert_ne!(glyph(0x81), [0; 16]);
        // Blank: NUL, the space and FFh (the no-break space) only.
        let blank: Vec<u8> = (0..=255u8).filter(|&b| glyph(b) == [0; 16]).collect();
        assert_eq!(blank, [0x00, 0x20, 0xFF]);
    }

    #[test]
    fn the_ninth_column_repeats_the_eighth_for_line_graphics_only() {
        // The horizontal line C4h joins across cells; a glyph outside
        // C0h-DFh (B1h, medium shade) does not.
        let line = (0..16).find(|&l| glyph(0xC4)[l] == 0xFF).unwrap();
        assert_eq!(cell_dots(0xC4, line, true), 0x1FF);
        assert_eq!(cell_dots(0xC4, line, false), 0x1FE);
        let shade = (0..16).find(|&l| glyph(0xB1)[l] & 1 != 0).unwrap();
        assert_eq!(cell_dots(0xB1, shade, true) & 1, 0);
    }
}
