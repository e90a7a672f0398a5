//! The VBE 1.2 information blocks and functions, against expectations
//! written by hand from `notes/vesa-bios.md` (sections 1, 2 and 3) and
//! DESIGN section 5.

use vesaray::vesa::info::ModeInfo;
use vesaray::vesa::{CardConfig, Machine, Regs, VBE_FAILED, VBE_OK};

const BUF: u16 = 0x7000;

fn machine(kib: u32, gran: u32) -> Machine {
    Machine::new(CardConfig::new(kib, gran).unwrap())
}

fn call(m: &mut Machine, r: Regs) -> Regs {
    let mut r = r;
    m.int10(&mut r);
    r
}

fn block(m: &mut Machine, ax: u16, cx: u16) -> (u16, Vec<u8>) {
    m.write_block(BUF, 0x10, &[0xEE; 256]);
    let r = call(
        m,
        Regs {
            ax,
            cx,
            es: BUF,
            di: 0x10,
            ..Regs::default()
        },
    );
    (r.ax, m.read_block(BUF, 0x10, 256))
}

/// 256 bytes: `head` then zeros.
fn padded(head: &[u8]) -> Vec<u8> {
    let mut v = head.to_vec();
    v.resize(256, 0);
    v
}

#[test]
fn vbe_info_block_at_2_mib_byte_for_byte() {
    let mut m = machine(2048, 64);
    let (ax, b) = block(&mut m, 0x4F00, 0);
    assert_eq!(ax, VBE_OK);
    let expected = padded(&[
        b'V', b'E', b'S', b'A', // signature
        0x02, 0x01, // version 1.2
        0x00, 0x01, 0x00, 0xC0, // OEM string at C000:0100
        0x00, 0x00, 0x00, 0x00, // capabilities: fixed 6-bit DAC
        0x40, 0x01, 0x00, 0xC0, // mode list at C000:0140
        0x20, 0x00, // 32 blocks of 64 KiB
    ]);
    assert_eq!(b, expected);
    // What the pointers point to.
    let oem = m.read_block(0xC000, 0x0100, 21);
    assert_eq!(&oem[..], b"vesaray VBE 1.2 SVGA\0");
    let list = m.read_block(0xC000, 0x0140, 18);
    assert_eq!(
        list,
        vec![
            0x00, 0x01, 0x01, 0x01, 0x02, 0x01, 0x03, 0x01, 0x04, 0x01, 0x05, 0x01, 0x06, 0x01,
            0x07, 0x01, 0xFF, 0xFF
        ]
    );
}

#[test]
fn total_memory_follows_the_configuration() {
    for (kib, blocks) in [(256, 4u8), (320, 5), (1024, 16), (4096, 64)] {
        let mut m = machine(kib, 64);
        let (_, b) = block(&mut m, 0x4F00, 0);
        assert_eq!(&b[0x12..0x14], &[blocks, 0], "{kib} KiB");
    }
}

#[test]
fn mode_info_block_0x101_at_2_mib_byte_for_byte() {
    let mut m = machine(2048, 64);
    let (ax, b) = block(&mut m, 0x4F01, 0x101);
    assert_eq!(ax, VBE_OK);
    let expected = padded(&[
        0x1B, 0x00, // ModeAttributes
        0x07, 0x00, // WinA, WinB attributes
        0x40, 0x00, 0x40, 0x00, // granularity, size 64 KiB
        0x00, 0xA0, 0x00, 0x00, // segments A000h, 0
        0x60, 0x01, 0x00, 0xC0, // WinFuncPtr C000:0160
        0x80, 0x02, // BytesPerScanLine 640
        0x80, 0x02, 0xE0, 0x01, // 640 x 480
        0x08, 0x10, // char cell 8x16
        0x01, 0x08, // 1 plane, 8 bits
        0x01, 0x04, 0x00, // banks 1, packed, bank size 0
        0x05, // 2 MiB / 320 KiB = 6 pages, minus one
        0x01, // reserved byte 1Eh
    ]);
    assert_eq!(b, expected);
}

#[test]
fn mode_info_block_0x102_at_2_mib_byte_for_byte() {
    let mut m = machine(2048, 64);
    let (ax, b) = block(&mut m, 0x4F01, 0x102);
    assert_eq!(ax, VBE_OK);
    let expected = padded(&[
        0x1B, 0x00, 0x07, 0x00, 0x40, 0x00, 0x40, 0x00, 0x00, 0xA0, 0x00, 0x00, 0x60, 0x01, 0x00,
        0xC0, //
        0x64, 0x00, // 100 bytes per plane line
        0x20, 0x03, 0x58, 0x02, // 800 x 600
        0x08, 0x10, //
        0x04, 0x04, // 4 planes, 4 bits
        0x01, 0x03, 0x00, // banks 1, planar, 0
        0x07, // 512 KiB per plane / 64 KiB - 1
        0x01,
    ]);
    assert_eq!(b, expected);
}

/// (mode, ModeAttributes, BytesPerScanLine, X, Y, planes, bits, model,
/// NumberOfImagePages) by hand: pages = space / (page rounded up to
/// 64 KiB) - 1, space = memory (packed) or memory / 4 (planar).
type Row = (u16, u16, u16, u16, u16, u8, u8, u8, u8);

const AT_256_KIB: [Row; 8] = [
    (0x100, 0x1B, 640, 640, 400, 1, 8, 4, 0),
    (0x101, 0x1A, 640, 640, 480, 1, 8, 4, 0),
    (0x102, 0x1B, 100, 800, 600, 4, 4, 3, 0),
    (0x103, 0x1A, 800, 800, 600, 1, 8, 4, 0),
    (0x104, 0x1A, 128, 1024, 768, 4, 4, 3, 0),
    (0x105, 0x1A, 1024, 1024, 768, 1, 8, 4, 0),
    (0x106, 0x1A, 160, 1280, 1024, 4, 4, 3, 0),
    (0x107, 0x1A, 1280, 1280, 1024, 1, 8, 4, 0),
];

const AT_1_MIB: [Row; 8] = [
    (0x100, 0x1B, 640, 640, 400, 1, 8, 4, 3),
    (0x101, 0x1B, 640, 640, 480, 1, 8, 4, 2),
    (0x102, 0x1B, 100, 800, 600, 4, 4, 3, 3),
    (0x103, 0x1B, 800, 800, 600, 1, 8, 4, 1),
    (0x104, 0x1B, 128, 1024, 768, 4, 4, 3, 1),
    (0x105, 0x1B, 1024, 1024, 768, 1, 8, 4, 0),
    (0x106, 0x1B, 160, 1280, 1024, 4, 4, 3, 0),
    (0x107, 0x1A, 1280, 1280, 1024, 1, 8, 4, 0),
];

const AT_2_MIB: [Row; 8] = [
    (0x100, 0x1B, 640, 640, 400, 1, 8, 4, 7),
    (0x101, 0x1B, 640, 640, 480, 1, 8, 4, 5),
    (0x102, 0x1B, 100, 800, 600, 4, 4, 3, 7),
    (0x103, 0x1B, 800, 800, 600, 1, 8, 4, 3),
    (0x104, 0x1B, 128, 1024, 768, 4, 4, 3, 3),
    (0x105, 0x1B, 1024, 1024, 768, 1, 8, 4, 1),
    (0x106, 0x1B, 160, 1280, 1024, 4, 4, 3, 1),
    (0x107, 0x1B, 1280, 1280, 1024, 1, 8, 4, 0),
];

fn check_table(kib: u32, rows: &[Row; 8]) {
    for gran in [4u32, 16, 32, 64] {
        let mut m = machine(kib, gran);
        for &(mode, attr, bpl, x, y, planes, bits, model, pages) in rows {
            let (ax, b) = block(&mut m, 0x4F01, mode);
            assert_eq!(ax, VBE_OK, "{mode:#x}");
            let info = ModeInfo::from_bytes(&b.clone().try_into().unwrap());
            let expected = ModeInfo {
                mode_attributes: attr,
                win_a_attributes: 0x07,
                win_b_attributes: 0x00,
                win_granularity: gran as u16,
                win_size: 64,
                win_a_segment: 0xA000,
                win_b_segment: 0,
                win_func_ptr: info.win_func_ptr,
                bytes_per_scan_line: bpl,
                x_resolution: x,
                y_resolution: y,
                x_char_size: 8,
                y_char_size: 16,
                number_of_planes: planes,
                bits_per_pixel: bits,
                number_of_banks: 1,
                memory_model: model,
                bank_size: 0,
                number_of_image_pages: pages,
                reserved: 1,
            };
            assert_eq!(
                info, expected,
                "{mode:#x} at {kib} KiB, {gran} KiB granularity"
            );
            assert!(b[0x1F..].iter().all(|&v| v == 0));
            // 4F02h succeeds exactly for the modes with bit 0 set.
            let r = call(
                &mut m,
                Regs {
                    ax: 0x4F02,
                    bx: mode,
                    ..Regs::default()
                },
            );
            let want = if attr & 1 == 1 { VBE_OK } else { VBE_FAILED };
            assert_eq!(r.ax, want, "4F02h {mode:#x} at {kib} KiB");
        }
    }
}

#[test]
fn eight_modes_at_256_kib() {
    check_table(256, &AT_256_KIB);
}

#[test]
fn eight_modes_at_1_mib() {
    check_table(1024, &AT_1_MIB);
}

#[test]
fn eight_modes_at_2_mib() {
    check_table(2048, &AT_2_MIB);
}

#[test]
fn window_b_when_configured() {
    let mut m = Machine::new(CardConfig::new(1024, 16).unwrap().with_window_b(true));
    let (_, b) = block(&mut m, 0x4F01, 0x101);
    assert_eq!(b[0x03], 0x07);
    assert_eq!(&b[0x0A..0x0C], &[0x00, 0xB0]);
    call(
        &mut m,
        Regs {
            ax: 0x4F02,
            bx: 0x101,
            ..Regs::default()
        },
    );
    // Window A at 0, window B at 64 KiB (4 units of 16 KiB).
    let r = call(
        &mut m,
        Regs {
            ax: 0x4F05,
            bx: 0x0001,
            dx: 4,
            ..Regs::default()
        },
    );
    assert_eq!(r.ax, VBE_OK);
    m.write_u8(0xB000, 0x0010, 0x55);
    m.write_u8(0xA000, 0x0011, 0x66);
    assert_eq!(m.card.vram[0x10010], 0x55);
    assert_eq!(m.card.vram[0x00011], 0x66);
    assert_eq!(m.read_u8(0xB000, 0x0010), 0x55);
    let r = call(
        &mut m,
        Regs {
            ax: 0x4F05,
            bx: 0x0101,
            ..Regs::default()
        },
    );
    assert_eq!((r.ax, r.dx), (VBE_OK, 4));
}

#[test]
fn mode_set_clears_or_keeps_memory_resets_window_and_palette() {
    let mut m = machine(1024, 64);
    let set = |m: &mut Machine, bx| {
        call(
            m,
            Regs {
                ax: 0x4F02,
                bx,
                ..Regs::default()
            },
        )
        .ax
    };
    assert_eq!(set(&mut m, 0x101), VBE_OK);
    call(
        &mut m,
        Regs {
            ax: 0x4F05,
            dx: 2,
            ..Regs::default()
        },
    );
    m.write_u8(0xA000, 5, 0x77);
    m.card.dac.regs[3] = [1, 2, 3];
    assert_eq!(m.card.vram[0x20005], 0x77);
    // Bit 15: keep memory; the window goes back to 0, the palette to the default.
    assert_eq!(set(&mut m, 0x8101), VBE_OK);
    assert_eq!(m.card.vram[0x20005], 0x77);
    assert_eq!(m.card.window[0], 0);
    assert_eq!(m.card.dac.regs[3], [0x00, 0x2A, 0x2A]);
    // 4F03h strips bit 15.
    let r = call(
        &mut m,
        Regs {
            ax: 0x4F03,
            ..Regs::default()
        },
    );
    assert_eq!((r.ax, r.bx), (VBE_OK, 0x101));
    assert_eq!(set(&mut m, 0x101), VBE_OK);
    assert_eq!(m.card.vram[0x20005], 0);
    // Bits 9-14 set, or not a mode: fails.
    assert_eq!(set(&mut m, 0x4101), VBE_FAILED);
    assert_eq!(set(&mut m, 0x108), VBE_FAILED);
    // 0003h through 4F02h: text mode.
    assert_eq!(set(&mut m, 0x0003), VBE_OK);
    let r = call(
        &mut m,
        Regs {
            ax: 0x4F03,
            ..Regs::default()
        },
    );
    assert_eq!(r.bx, 0x0003);
}

#[test]
fn scan_line_display_start_and_dac_width() {
    let mut m = machine(1024, 64);
    call(
        &mut m,
        Regs {
            ax: 0x4F02,
            bx: 0x101,
            ..Regs::default()
        },
    );
    // 4F06h get: 640 bytes, 640 pixels, 1 MiB / 640 lines.
    let r = call(
        &mut m,
        Regs {
            ax: 0x4F06,
            bx: 0x0001,
            ..Regs::default()
        },
    );
    assert_eq!((r.ax, r.bx, r.cx, r.dx), (VBE_OK, 640, 640, 1638));
    // Set 1000 pixels: 1000 bytes (a multiple of 8).
    let r = call(
        &mut m,
        Regs {
            ax: 0x4F06,
            bx: 0x0000,
            cx: 1000,
            ..Regs::default()
        },
    );
    assert_eq!((r.ax, r.bx, r.cx, r.dx), (VBE_OK, 1000, 1000, 1048));
    // Narrower than the screen, or too long for memory: fails, unchanged.
    for cx in [639, 4000] {
        let r = call(
            &mut m,
            Regs {
                ax: 0x4F06,
                bx: 0x0000,
                cx,
                ..Regs::default()
            },
        );
        assert_eq!(r.ax, VBE_FAILED, "{cx}");
    }
    assert_eq!(m.card.line_bytes, 1000);
    // 4F07h set and get.
    let r = call(
        &mut m,
        Regs {
            ax: 0x4F07,
            bx: 0x0000,
            cx: 8,
            dx: 100,
            ..Regs::default()
        },
    );
    assert_eq!(r.ax, VBE_OK);
    assert_eq!(m.card.display_start_address(), 100 * 1000 + 8);
    let r = call(
        &mut m,
        Regs {
            ax: 0x4F07,
            bx: 0x0001,
            ..Regs::default()
        },
    );
    assert_eq!((r.ax, r.bh(), r.cx, r.dx), (VBE_OK, 0, 8, 100));
    let r = call(
        &mut m,
        Regs {
            ax: 0x4F07,
            bx: 0x0000,
            cx: 0,
            dx: 2000,
            ..Regs::default()
        },
    );
    assert_eq!(r.ax, VBE_FAILED);
    // 4F08h: fixed 6-bit DAC.
    let r = call(
        &mut m,
        Regs {
            ax: 0x4F08,
            bx: 0x0001,
            ..Regs::default()
        },
    );
    assert_eq!((r.ax, r.bh()), (VBE_OK, 6));
    let r = call(
        &mut m,
        Regs {
            ax: 0x4F08,
            bx: 0x0600,
            ..Regs::default()
        },
    );
    assert_eq!((r.ax, r.bh()), (VBE_OK, 6));
    let r = call(
        &mut m,
        Regs {
            ax: 0x4F08,
            bx: 0x0800,
            ..Regs::default()
        },
    );
    assert_eq!((r.ax, r.bh()), (VBE_FAILED, 6));
    // Unsupported functions: AL != 4Fh.
    for ax in [0x4F04, 0x4F09, 0x4F0A, 0x4FFF] {
        let r = call(
            &mut m,
            Regs {
                ax,
                ..Regs::default()
            },
        );
        assert_ne!(r.al(), 0x4F, "{ax:04X}");
    }
}

#[test]
fn window_control_statuses() {
    let mut m = machine(256, 4);
    let r = |m: &mut Machine, bx, dx| {
        call(
            m,
            Regs {
                ax: 0x4F05,
                bx,
                dx,
                ..Regs::default()
            },
        )
    };
    // Text mode: no window.
    assert_eq!(r(&mut m, 0, 0).ax, VBE_FAILED);
    call(
        &mut m,
        Regs {
            ax: 0x4F02,
            bx: 0x100,
            ..Regs::default()
        },
    );
    // 256 KiB in 4 KiB units: 0..=63 valid.
    assert_eq!(r(&mut m, 0, 63).ax, VBE_OK);
    assert_eq!(r(&mut m, 0, 64).ax, VBE_FAILED);
    assert_eq!(r(&mut m, 0x0100, 0).dx, 63);
    assert_eq!(r(&mut m, 0x0001, 0).ax, VBE_FAILED); // no window B
    assert_eq!(r(&mut m, 0x0200, 0).ax, VBE_FAILED); // bad BH
                                                     // Offset o of window position p reaches p*4096 + o.
    r(&mut m, 0, 3);
    m.write_u8(0xA000, 0x1234, 0xAB);
    assert_eq!(m.card.vram[3 * 4096 + 0x1234], 0xAB);
    // Past the end of memory through a window near the end: dropped, FFh.
    r(&mut m, 0, 63);
    m.write_u8(0xA000, 0x2000, 0x11);
    assert_eq!(m.read_u8(0xA000, 0x2000), 0xFF);
    assert_eq!(m.read_u8(0xA000, 0x0FFF), 0x00);
}
