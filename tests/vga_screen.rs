//! The VGA side through ports and INT 10h, and what the screen shows:
//! DAC index behaviour (notes section 4.1), palette calls, attribute
//! palette, PEL mask, display start, planar pixels, text mode.

use vesaray::vesa::screen::frame;
use vesaray::vesa::{CardConfig, Machine, Regs, VBE_OK};

fn int10(m: &mut Machine, r: Regs) -> Regs {
    let mut r = r;
    m.int10(&mut r);
    r
}

fn machine_in(mode: u16) -> Machine {
    let mut m = Machine::new(CardConfig::new(1024, 64).unwrap());
    let r = int10(
        &mut m,
        Regs {
            ax: 0x4F02,
            bx: mode,
            ..Regs::default()
        },
    );
    assert_eq!(r.ax, VBE_OK);
    m
}

#[test]
fn dac_ports_index_behaviour() {
    let mut m = machine_in(0x101);
    // Write address 3C8h: triples with auto-increment, 6-bit values.
    m.out_u8(0x3C8, 254);
    for v in [1, 2, 3, 0x44, 0x45, 0x46, 7, 8, 9] {
        m.out_u8(0x3C9, v);
    }
    assert_eq!(m.card.dac.regs[254], [1, 2, 3]);
    assert_eq!(m.card.dac.regs[255], [4, 5, 6]);
    assert_eq!(m.card.dac.regs[0], [7, 8, 9]); // wrapped past 255
    assert_eq!(m.in_u8(0x3C8), 1);
    assert_eq!(m.in_u8(0x3C7), 0); // write mode
                                   // A partial triple does not reach the register.
    m.out_u8(0x3C8, 10);
    m.out_u8(0x3C9, 0x3F);
    m.out_u8(0x3C9, 0x3F);
    assert_eq!(m.card.dac.regs[10], [0x15, 0x3F, 0x15]);
    // 3C7h: read address; read mode; write index = n + 1.
    m.out_u8(0x3C7, 254);
    assert_eq!(m.in_u8(0x3C7), 3);
    assert_eq!(m.in_u8(0x3C8), 255);
    let got: Vec<u8> = (0..6).map(|_| m.in_u8(0x3C9)).collect();
    assert_eq!(got, vec![1, 2, 3, 4, 5, 6]);
    // 3C8h: read index = n - 1: reading now starts one entry below.
    m.out_u8(0x3C8, 1);
    let got: Vec<u8> = (0..3).map(|_| m.in_u8(0x3C9)).collect();
    assert_eq!(got, vec![7, 8, 9]);
    // PEL mask.
    m.out_u8(0x3C6, 0x0F);
    assert_eq!(m.in_u8(0x3C6), 0x0F);
}

#[test]
fn int10_dac_calls_round_trip() {
    let mut m = machine_in(0x100);
    int10(
        &mut m,
        Regs {
            ax: 0x1010,
            bx: 5,
            dx: 0x1100,
            cx: 0x2233,
            ..Regs::default()
        },
    );
    assert_eq!(m.card.dac.regs[5], [0x11, 0x22, 0x33]);
    let r = int10(
        &mut m,
        Regs {
            ax: 0x1015,
            bx: 5,
            ..Regs::default()
        },
    );
    assert_eq!((r.dx >> 8, r.cx), (0x11, 0x2233));
    let block: Vec<u8> = (0..12).map(|i| i as u8 * 5).collect();
    m.write_block(0x5000, 0x0010, &block);
    int10(
        &mut m,
        Regs {
            ax: 0x1012,
            bx: 254,
            cx: 4,
            es: 0x5000,
            dx: 0x0010,
            ..Regs::default()
        },
    );
    assert_eq!(m.card.dac.regs[254], [0, 5, 10]);
    assert_eq!(m.card.dac.regs[1], [45, 50, 55]); // wrapped
    int10(
        &mut m,
        Regs {
            ax: 0x1017,
            bx: 254,
            cx: 4,
            es: 0x6000,
            dx: 0x0020,
            ..Regs::default()
        },
    );
    assert_eq!(m.read_block(0x6000, 0x0020, 12), block);
    // 1018h/1019h: PEL mask.
    int10(
        &mut m,
        Regs {
            ax: 0x1018,
            bx: 0x00F0,
            ..Regs::default()
        },
    );
    let r = int10(
        &mut m,
        Regs {
            ax: 0x1019,
            ..Regs::default()
        },
    );
    assert_eq!(r.bl(), 0xF0);
}

#[test]
fn pel_mask_and_display_start_change_the_packed_screen() {
    let mut m = machine_in(0x101);
    // Pixel (3, 0) = 0x1F (white in the grey ramp), pixel (3, 1) = 0x09.
    m.write_u8(0xA000, 3, 0x1F);
    m.write_u8(0xA000, 640 + 3, 0x09);
    let f = frame(&m.card);
    assert_eq!(f.pixels[3], 0xFFFFFF);
    assert_eq!(f.pixels[640 + 3], 0x5555FF);
    m.out_u8(0x3C6, 0x0F);
    assert_eq!(frame(&m.card).pixels[3], 0xFFFFFF & 0xFFFFFF); // 0x0F = white too
    m.out_u8(0x3C6, 0x07);
    assert_eq!(frame(&m.card).pixels[3], 0xAAAAAA); // 0x1F & 7 = 7
    m.out_u8(0x3C6, 0xFF);
    // 4F07h: start at line 1, pixel 2.
    let r = int10(
        &mut m,
        Regs {
            ax: 0x4F07,
            bx: 0,
            cx: 2,
            dx: 1,
            ..Regs::default()
        },
    );
    assert_eq!(r.ax, VBE_OK);
    let f = frame(&m.card);
    assert_eq!(f.pixels[1], 0x5555FF);
    assert_eq!(f.pixels[0], 0x000000);
}

#[test]
fn planar_pixels_attribute_palette_and_blanking() {
    let mut m = machine_in(0x102);
    // Byte 0 of plane 0 = 0x80 (pixel 0), of plane 2 = 0xC0 (pixels 0, 1):
    // pixel 0 = 5 (magenta), pixel 1 = 4 (red); through the map mask.
    for (mask, v) in [(1u8, 0x80u8), (4, 0xC0)] {
        m.out_u8(0x3C4, 2);
        m.out_u8(0x3C5, mask);
        m.write_u8(0xA000, 0, v);
    }
    // Line 1, pixel 8: write mode 2, bit mask 80h, colour 14 (yellow).
    m.out_u8(0x3C4, 2);
    m.out_u8(0x3C5, 0x0F);
    m.out_u8(0x3CE, 5);
    m.out_u8(0x3CF, 2);
    m.out_u8(0x3CE, 8);
    m.out_u8(0x3CF, 0x80);
    m.read_u8(0xA000, 101);
    m.write_u8(0xA000, 101, 14);
    let f = frame(&m.card);
    assert_eq!((f.width, f.height), (800, 600));
    assert_eq!(f.pixels[0], 0xAA00AA);
    assert_eq!(f.pixels[1], 0xAA0000);
    assert_eq!(f.pixels[2], 0x000000);
    assert_eq!(f.pixels[800 + 8], 0xFFFF55);
    assert_eq!(f.pixels[800 + 9], 0x000000);
    // INT 10h 1000h: palette register 5 to EGA colour 3Fh (white).
    int10(
        &mut m,
        Regs {
            ax: 0x1000,
            bx: 0x3F05,
            ..Regs::default()
        },
    );
    assert_eq!(frame(&m.card).pixels[0], 0xFFFFFF);
    let r = int10(
        &mut m,
        Regs {
            ax: 0x1007,
            bx: 0x0005,
            ..Regs::default()
        },
    );
    assert_eq!(r.bh(), 0x3F);
    // 1009h: all 16 registers and the overscan.
    let r = int10(
        &mut m,
        Regs {
            ax: 0x1009,
            es: 0x5000,
            dx: 0,
            ..Regs::default()
        },
    );
    let _ = r;
    assert_eq!(
        m.read_block(0x5000, 0, 17),
        vec![
            0x00, 0x01, 0x02, 0x03, 0x04, 0x3F, 0x14, 0x07, 0x38, 0x39, 0x3A, 0x3B, 0x3C, 0x3D,
            0x3E, 0x3F, 0x00
        ]
    );
    // Index written with bit 5 clear: the screen is blank until it is set.
    m.in_u8(0x3DA);
    m.out_u8(0x3C0, 0x05);
    assert!(frame(&m.card).pixels.iter().all(|&p| p == 0));
    m.out_u8(0x3C0, 0x01);
    m.out_u8(0x3C0, 0x20);
    assert_eq!(frame(&m.card).pixels[0], 0x0000AA);
    // Display start in planar modes: 8 pixels per byte.
    int10(
        &mut m,
        Regs {
            ax: 0x4F07,
            bx: 0,
            cx: 8,
            dx: 1,
            ..Regs::default()
        },
    );
    assert_eq!(frame(&m.card).pixels[0], 0xFFFF55);
}

#[test]
fn text_mode_after_close() {
    let mut m = machine_in(0x101);
    m.write_u8(0xA000, 0, 0x0F);
    int10(
        &mut m,
        Regs {
            ax: 0x0003,
            ..Regs::default()
        },
    );
    let r = int10(
        &mut m,
        Regs {
            ax: 0x4F03,
            ..Regs::default()
        },
    );
    assert_eq!(r.bx, 0x0003);
    let f = frame(&m.card);
    assert_eq!((f.width, f.height), (720, 400));
    // Blank but for the cursor, homed by the mode set: scan lines 13 and
    // 14 of cell (0, 0), all 9 dots, light grey.
    for (i, &p) in f.pixels.iter().enumerate() {
        let (x, y) = (i % 720, i / 720);
        let cursor = x < 9 && (13..=14).contains(&y);
        assert_eq!(p, if cursor { 0xAAAAAA } else { 0 }, "pixel ({x}, {y})");
    }
    // The text buffer at B800h: blank cells, light grey on black.
    assert_eq!(m.read_block(0xB800, 0, 4), vec![0x20, 0x07, 0x20, 0x07]);
    // A blue-background cell at row 1, column 2 (9 dots a cell).
    m.write_u8(0xB800, (80 + 2) * 2 + 1, 0x1F);
    let f = frame(&m.card);
    assert_eq!(f.pixels[16 * 720 + 18], 0x0000AA);
    assert_eq!(f.pixels[16 * 720 + 17], 0x000000);
    // A character is drawn in its foreground colour (white on blue), its
    // 9th dot the background.
    m.write_u8(0xB800, (80 + 2) * 2, b'H');
    let f = frame(&m.card);
    let glyph = vesaray::vesa::text::glyph(b'H');
    for (line, bits) in glyph.iter().enumerate() {
        for x in 0..9 {
            let on = x < 8 && bits >> (7 - x) & 1 != 0;
            let p = f.pixels[(16 + line) * 720 + 18 + x];
            assert_eq!(p, if on { 0xFFFFFF } else { 0x0000AA }, "({x}, {line})");
        }
    }
    // The graphics window is gone.
    assert_eq!(m.read_u8(0xA000, 0), 0xFF);
}
