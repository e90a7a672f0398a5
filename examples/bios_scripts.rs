//! Writes the conformance scripts of `fixtures/bios/` (docs/bios-script.md):
//! hand-written sets that cover the VBE functions 4F00h-4F08h, the eight
//! modes drawn into through the window with bank switches, the DAC, the
//! attribute controller and the planar write and read paths, and seeded
//! random scripts of the same operations.
//!
//! Usage: `cargo run --release --example bios_scripts -- DIR`
//! (tools/dos/make-fixtures.sh runs it, then DOSBox on every script).

use std::path::PathBuf;

use vesaray::vesa::script::{Op, Script};

const MODES: [u16; 8] = [0x100, 0x101, 0x102, 0x103, 0x104, 0x105, 0x106, 0x107];
const PLANAR: [u16; 3] = [0x102, 0x104, 0x106];
const WIN_A: u16 = 0xA000;

/// A script being written.
#[derive(Default)]
struct Gen {
    ops: Vec<Op>,
}

impl Gen {
    fn op(&mut self, op: Op) -> &mut Self {
        self.ops.push(op);
        self
    }
    fn int10(&mut self, ax: u16, bx: u16, cx: u16, dx: u16) -> &mut Self {
        self.op(Op::Int10 {
            ax,
            bx,
            cx,
            dx,
            di: 0,
            dump: 0,
        })
    }
    fn int10_dump(&mut self, ax: u16, bx: u16, cx: u16, di: u16, dump: u8) -> &mut Self {
        self.op(Op::Int10 {
            ax,
            bx,
            cx,
            dx: 0,
            di,
            dump,
        })
    }
    fn set_mode(&mut self, mode: u16) -> &mut Self {
        self.int10(0x4F02, mode, 0, 0)
    }
    fn window(&mut self, position: u16) -> &mut Self {
        self.int10(0x4F05, 0, 0, position)
    }
    fn out(&mut self, port: u16, value: u8) -> &mut Self {
        self.op(Op::OutByte { port, value })
    }
    fn outw(&mut self, port: u16, value: u16) -> &mut Self {
        self.op(Op::OutWord { port, value })
    }
    fn inp(&mut self, port: u16) -> &mut Self {
        self.op(Op::InByte { port })
    }
    fn write(&mut self, segment: u16, offset: u16, value: u8) -> &mut Self {
        self.op(Op::WriteByte {
            segment,
            offset,
            value,
        })
    }
    fn read(&mut self, segment: u16, offset: u16) -> &mut Self {
        self.op(Op::ReadByte { segment, offset })
    }
    fn fill(&mut self, segment: u16, offset: u16, count: u16, value: u8) -> &mut Self {
        self.op(Op::Fill {
            segment,
            offset,
            count,
            value,
        })
    }
    fn sum(&mut self, segment: u16, offset: u16, count: u16) -> &mut Self {
        self.op(Op::Sum {
            segment,
            offset,
            count,
        })
    }
    /// Sets graphics controller register `index` and reads it back.
    fn gc(&mut self, index: u8, value: u8) -> &mut Self {
        self.outw(0x3CE, u16::from(value) << 8 | u16::from(index))
    }
    fn seq(&mut self, index: u8, value: u8) -> &mut Self {
        self.outw(0x3C4, u16::from(value) << 8 | u16::from(index))
    }
    /// Back to text mode, as every script ends.
    fn text(&mut self) -> Script {
        self.int10(0x0003, 0, 0, 0);
        Script {
            ops: std::mem::take(&mut self.ops),
        }
    }
}

/// 4F00h, 4F01h for every mode and invalid numbers, unsupported
/// functions, 4F03h in text mode.
fn vbe_info() -> Script {
    let mut g = Gen::default();
    g.int10_dump(0x4F00, 0, 0, 0, 2);
    g.int10_dump(0x4F00, 0, 0, 0x20, 1);
    for m in MODES {
        g.int10_dump(0x4F01, 0, m, 0, 1);
    }
    g.int10_dump(0x4F01, 0, 0x101, 0x40, 1);
    for m in [
        0x0FF,
        0x108,
        0x003,
        0x013,
        0x8101,
        0x4101,
        0x0101 | 0x0200,
        0xFFFF,
    ] {
        g.int10_dump(0x4F01, 0, m, 0, 1);
    }
    g.int10(0x4F03, 0, 0, 0);
    for al in [0x04, 0x09, 0x0A, 0x0B, 0x10, 0x7F, 0xFF] {
        g.int10(0x4F00 | al, 0, 0, 0);
    }
    g.text()
}

/// Every mode set, its number read back, drawn into through window A with
/// bank switches and read back; 4F05h's valid and invalid arguments;
/// window B and the unmapped B000h segment; invalid mode numbers; memory
/// kept by bit 15.
fn vbe_modes() -> Script {
    let mut g = Gen::default();
    for m in MODES {
        g.set_mode(m).int10(0x4F03, 0, 0, 0);
        g.int10(0x4F05, 0x0100, 0, 0); // get window A
        g.int10(0x4F05, 0x0101, 0, 0); // get window B
        let planar = PLANAR.contains(&m);
        // What the mode set left: a cleared screen.
        g.sum(WIN_A, 0, 0x8000).sum(WIN_A, 0x8000, 0x8000);
        let banks: u16 = if planar { 8 } else { 32 };
        for bank in [0, 1, 2, 5, banks - 1] {
            g.window(bank);
            g.fill(WIN_A, 0, 0x100, bank as u8 + 1);
            g.write(WIN_A, 0xFFFF, 0xC0 | bank as u8);
            g.write(WIN_A, 0x1234, 0x55);
        }
        for bank in [0, 1, 2, 5, banks - 1] {
            g.window(bank);
            g.int10(0x4F05, 0x0100, 0, 0);
            g.sum(WIN_A, 0, 0x200)
                .read(WIN_A, 0)
                .read(WIN_A, 0xFF)
                .read(WIN_A, 0x100)
                .read(WIN_A, 0xFFFF)
                .read(WIN_A, 0x1234);
        }
        // Window B, bad subfunctions, positions past memory.
        g.int10(0x4F05, 0x0001, 0, 1);
        g.int10(0x4F05, 0x0200, 0, 0);
        g.int10(0x4F05, 0xFF00, 0, 0);
        g.window(32);
        g.window(0x7FFF);
        g.int10(0x4F05, 0x0100, 0, 0);
        // Past the plane address space of a planar mode; DH set.
        g.window(banks);
        g.window(0);
        g.window(0x0100);
        g.window(0);
        // Nothing answers at B000h; a byte written there is lost.
        g.write(0xB000, 0x10, 0x99)
            .read(0xB000, 0x10)
            .read(0xB000, 0);
        g.sum(0xB800, 0, 0x100);
        // The last pixel of the last line, through the window.
        g.window(0);
    }
    // Bit 15: keep memory.
    g.set_mode(0x101).fill(WIN_A, 0, 0x40, 0x5A);
    g.set_mode(0x8101)
        .int10(0x4F03, 0, 0, 0)
        .sum(WIN_A, 0, 0x40);
    g.set_mode(0x101).sum(WIN_A, 0, 0x40);
    for m in [0x0FF, 0x108, 0x0301, 0xFFFF, 0x7FFF] {
        g.set_mode(m).int10(0x4F03, 0, 0, 0);
    }
    // Text mode through VBE and its buffer at B800h.
    g.set_mode(0x0003).int10(0x4F03, 0, 0, 0);
    g.sum(0xB800, 0, 4000).read(0xB800, 0).read(0xB800, 1);
    g.write(0xB800, 0, 0x41).read(0xB800, 0);
    g.text()
}

/// 4F06h and 4F07h in every mode, with valid and invalid arguments; 4F08h.
fn vbe_display() -> Script {
    let mut g = Gen::default();
    g.int10(0x4F06, 0x0001, 0, 0);
    g.int10(0x4F07, 0x0001, 0, 0);
    for m in MODES {
        let (w, h) = match m {
            0x100 => (640, 400),
            0x101 => (640, 480),
            0x102 | 0x103 => (800, 600),
            0x104 | 0x105 => (1024, 768),
            _ => (1280, 1024),
        };
        g.set_mode(m);
        g.int10(0x4F06, 0x0001, 0, 0);
        g.int10(0x4F07, 0x0001, 0, 0);
        for (x, y) in [
            (0, 0),
            (1, 0),
            (8, 1),
            (0, h),
            (w - 1, 100),
            (0, 2 * h),
            (w, 0),
            (0, 0x7FFF),
            (0, 0),
        ] {
            g.int10(0x4F07, 0x0000, x, y);
            g.int10(0x4F07, 0x0001, 0, 0);
        }
        // A logical line changes the display start (DOSBox keeps its
        // address, the model goes back to 0, 0).
        for cx in [w, w + 16, 2048, w + 1, w + 7, w + 8, w - 8, 8] {
            g.int10(0x4F06, 0x0000, cx, 0);
            g.int10(0x4F06, 0x0001, 0, 0);
        }
        g.int10(0x4F06, 0x0000, w, 0);
        // Subfunctions VBE 1.2 does not have (4F06h BL=02h and 03h, 4F07h
        // BL=80h are VBE 2.0); 4F06h BL=02h with CX=0 crashes DOSBox 0.74
        // (a division by zero), so CX is a valid byte count here.
        g.int10(0x4F06, 0x0002, 2048, 0);
        g.int10(0x4F06, 0x0003, 0, 0);
        g.int10(0x4F06, 0x0004, w, 0);
        g.int10(0x4F06, 0x0000, w, 0);
        g.int10(0x4F07, 0x0080, 0, 1);
        g.int10(0x4F07, 0x0002, 0, 0);
        g.int10(0x4F07, 0x0001, 0, 0);
    }
    for bx in [0x0001, 0x0600, 0x0800, 0x0002, 0x0400] {
        g.int10(0x4F08, bx, 0, 0);
    }
    g.set_mode(0x101);
    for bx in [0x0001, 0x0600, 0x0800, 0x0001, 0x0002] {
        g.int10(0x4F08, bx, 0, 0);
    }
    g.text()
}

/// The DAC through its ports and INT 10h AH=10h, in 256 and 16 colours.
fn dac() -> Script {
    let mut g = Gen::default();
    for m in [0x101, 0x102] {
        g.set_mode(m);
        // PEL mask.
        g.inp(0x3C6).out(0x3C6, 0x0F).inp(0x3C6).out(0x3C6, 0xFF);
        // Default palette entries read back.
        g.out(0x3C7, 0).inp(0x3C7).inp(0x3C8);
        for _ in 0..48 {
            g.inp(0x3C9);
        }
        // Writes with auto-increment, values above 63.
        g.out(0x3C8, 0x20).inp(0x3C8).inp(0x3C7);
        for v in [
            0x01, 0x02, 0x03, 0x3F, 0x40, 0x41, 0x7F, 0x80, 0xFF, 0x10, 0x20, 0x30,
        ] {
            g.out(0x3C9, v);
        }
        g.inp(0x3C8);
        g.out(0x3C7, 0x20).inp(0x3C7).inp(0x3C8);
        for _ in 0..12 {
            g.inp(0x3C9);
        }
        g.inp(0x3C7).inp(0x3C8);
        // Wrap past entry 255.
        g.out(0x3C8, 0xFF);
        for v in 0..6 {
            g.out(0x3C9, v + 10);
        }
        g.inp(0x3C8);
        g.out(0x3C7, 0xFF);
        for _ in 0..6 {
            g.inp(0x3C9);
        }
        // INT 10h: 1010h set one, 1015h read one, 1017h read a block,
        // 1012h set a block (from the zeroed buffer), 1018h/1019h.
        g.int10(0x1010, 0x0033, 0x1122, 0x3300);
        g.int10(0x1015, 0x0033, 0, 0);
        g.int10(0x1015, 0x0020, 0, 0);
        g.op(Op::Int10 {
            ax: 0x1017,
            bx: 0x001E,
            cx: 8,
            dx: 0x10,
            di: 0,
            dump: 1,
        });
        g.op(Op::Int10 {
            ax: 0x1012,
            bx: 0x0021,
            cx: 2,
            dx: 0x10,
            di: 0,
            dump: 0,
        });
        g.int10(0x1015, 0x0021, 0, 0).int10(0x1015, 0x0022, 0, 0);
        g.int10(0x1015, 0x0023, 0, 0);
        g.int10(0x1018, 0x00F0, 0, 0)
            .int10(0x1019, 0, 0, 0)
            .inp(0x3C6);
        g.int10(0x1018, 0x00FF, 0, 0);
        // Index cross-coupling: 3C7h sets the write index, 3C8h the read index.
        g.out(0x3C7, 0x40).inp(0x3C8);
        g.out(0x3C8, 0x40).inp(0x3C9).inp(0x3C9).inp(0x3C9);
        g.out(0x3C8, 0x50).out(0x3C9, 1).out(0x3C9, 2).out(0x3C9, 3);
        g.inp(0x3C9).inp(0x3C9).inp(0x3C9);
        g.out(0x3C7, 0x50)
            .inp(0x3C9)
            .out(0x3C9, 9)
            .inp(0x3C9)
            .inp(0x3C9);
        g.inp(0x3C8);
    }
    g.text()
}

/// The attribute controller: flip-flop, reset by 3DAh, palette and mode
/// registers, INT 10h 1000h-1009h, in the 16-colour modes.
fn attribute() -> Script {
    let mut g = Gen::default();
    g.set_mode(0x102);
    g.inp(0x3DA).inp(0x3C0);
    for i in 0..0x15u8 {
        g.inp(0x3DA).out(0x3C0, i).inp(0x3C1).inp(0x3C0);
    }
    // index, data, index, data: the flip-flop alternates.
    g.inp(0x3DA)
        .out(0x3C0, 0x01)
        .out(0x3C0, 0x3A)
        .out(0x3C0, 0x02)
        .out(0x3C0, 0x2B);
    g.out(0x3C0, 0x01).inp(0x3C1).out(0x3C0, 0x02).inp(0x3C1);
    // The flip-flop after data: the next write is an index.
    g.inp(0x3DA)
        .out(0x3C0, 0x03)
        .inp(0x3C0)
        .out(0x3C0, 0x15)
        .inp(0x3C0);
    g.out(0x3C0, 0x03).inp(0x3C1);
    // 3DAh resets it between an index and its data.
    g.inp(0x3DA)
        .out(0x3C0, 0x04)
        .inp(0x3DA)
        .out(0x3C0, 0x05)
        .out(0x3C0, 0x0E);
    g.inp(0x3DA).out(0x3C0, 0x04).inp(0x3C1).out(0x3C0, 0x24);
    g.inp(0x3DA).out(0x3C0, 0x05).inp(0x3C1).out(0x3C0, 0x25);
    // Values with bits the registers do not keep.
    for (i, v) in [
        (0x06, 0xFF),
        (0x10, 0xFF),
        (0x11, 0xFF),
        (0x12, 0xFF),
        (0x13, 0xFF),
        (0x14, 0xFF),
    ] {
        g.inp(0x3DA)
            .out(0x3C0, i)
            .out(0x3C0, v)
            .out(0x3C0, i)
            .inp(0x3C1);
    }
    g.inp(0x3DA).out(0x3C0, 0x20).inp(0x3C0);
    // Writes with the palette address source set (screen on).
    g.inp(0x3DA)
        .out(0x3C0, 0x27)
        .out(0x3C0, 0x11)
        .out(0x3C0, 0x07)
        .inp(0x3C1);
    g.inp(0x3DA)
        .out(0x3C0, 0x30)
        .out(0x3C0, 0x01)
        .out(0x3C0, 0x10)
        .inp(0x3C1);
    g.inp(0x3DA).out(0x3C0, 0x20);
    // INT 10h: 1000h, 1001h, 1003h, 1007h, 1008h, 1009h.
    g.set_mode(0x104);
    g.int10(0x1000, 0x2A05, 0, 0).int10(0x1007, 0x0005, 0, 0);
    g.int10(0x1001, 0x1500, 0, 0).int10(0x1008, 0, 0, 0);
    g.int10(0x1003, 0x0001, 0, 0).int10(0x1007, 0x0010, 0, 0);
    g.int10(0x1003, 0x0000, 0, 0).int10(0x1007, 0x0010, 0, 0);
    g.int10(0x1000, 0x3F12, 0, 0).int10(0x1007, 0x0012, 0, 0);
    g.op(Op::Int10 {
        ax: 0x1009,
        bx: 0,
        cx: 0,
        dx: 0x20,
        di: 0,
        dump: 1,
    });
    g.inp(0x3DA).out(0x3C0, 0x05).inp(0x3C1).inp(0x3C0);
    g.inp(0x3DA).out(0x3C0, 0x20);
    g.text()
}

/// The planar write and read paths of the 16-colour modes: map mask,
/// write modes 0-3, set/reset, rotate and function, bit mask, read modes 0
/// and 1 with colour compare and don't care; the registers read back.
fn planar() -> Script {
    let mut g = Gen::default();
    for (k, m) in PLANAR.into_iter().enumerate() {
        g.set_mode(m);
        // Registers as the mode set left them, and read back after writes.
        for i in 0..9u8 {
            g.out(0x3CE, i).inp(0x3CF).inp(0x3CE);
        }
        for i in 0..5u8 {
            g.out(0x3C4, i).inp(0x3C5).inp(0x3C4);
        }
        for (i, v) in [
            (0, 0xFF),
            (1, 0xFF),
            (2, 0xFF),
            (3, 0xFF),
            (4, 0xFF),
            (7, 0xFF),
            (8, 0x00),
        ] {
            g.gc(i, v).out(0x3CE, i).inp(0x3CF);
        }
        g.gc(5, 0x0B).out(0x3CE, 5).inp(0x3CF);
        g.seq(2, 0xFF).out(0x3C4, 2).inp(0x3C5);
        g.out(0x3CE, 0x09)
            .inp(0x3CF)
            .out(0x3CE, 0x1F)
            .inp(0x3CE)
            .inp(0x3CF);
        g.out(0x3C4, 0x07).inp(0x3C5).out(0x3C4, 0x0A).inp(0x3C4);
        // Defaults back.
        for (i, v) in [
            (0, 0),
            (1, 0),
            (2, 0),
            (3, 0),
            (4, 0),
            (5, 0),
            (7, 0x0F),
            (8, 0xFF),
        ] {
            g.gc(i, v);
        }
        g.seq(2, 0x0F);
        let base = 0x100 * k as u16;
        // Map mask: a byte per plane.
        for p in 0..4u8 {
            g.seq(2, 1 << p).write(WIN_A, base, 0x11 << p);
        }
        g.seq(2, 0x0F);
        for p in 0..4u8 {
            g.gc(4, p).read(WIN_A, base);
        }
        g.gc(4, 0);
        // Write mode 0: rotate, functions, bit mask, set/reset.
        g.write(WIN_A, base + 1, 0xF0);
        for (rotate, mask, sr, esr, value) in [
            (0x00, 0xFF, 0x0, 0x0, 0x81),
            (0x03, 0xFF, 0x0, 0x0, 0x81),
            (0x08, 0x3C, 0x0, 0x0, 0xFF),
            (0x10, 0xFF, 0x0, 0x0, 0x0F),
            (0x18, 0xFF, 0x0, 0x0, 0xFF),
            (0x00, 0xFF, 0x5, 0x5, 0x00),
            (0x19, 0x0F, 0xA, 0x3, 0x42),
        ] {
            g.read(WIN_A, base + 1); // latches
            g.gc(3, rotate).gc(8, mask).gc(0, sr).gc(1, esr);
            g.write(WIN_A, base + 2, value);
            g.gc(3, 0).gc(8, 0xFF).gc(1, 0);
            for p in 0..4u8 {
                g.gc(4, p).read(WIN_A, base + 2);
            }
            g.gc(4, 0);
        }
        // Write mode 1: the latches copied.
        g.gc(5, 1)
            .read(WIN_A, base)
            .write(WIN_A, base + 3, 0)
            .write(WIN_A, base + 4, 0xFF);
        g.gc(5, 0);
        for p in 0..4u8 {
            g.gc(4, p).read(WIN_A, base + 3).read(WIN_A, base + 4);
        }
        // Write mode 2: the colour spread, bit mask, functions.
        for (mask, function, colour) in [
            (0xFF, 0x00, 0x05),
            (0x81, 0x00, 0x0A),
            (0xF0, 0x10, 0x0C),
            (0x0F, 0x18, 0x0F),
        ] {
            g.gc(5, 2).gc(8, mask).gc(3, function);
            g.read(WIN_A, base + 1).write(WIN_A, base + 5, colour);
            g.gc(5, 0).gc(8, 0xFF).gc(3, 0);
            for p in 0..4u8 {
                g.gc(4, p).read(WIN_A, base + 5);
            }
        }
        // Write mode 3: set/reset through the rotated CPU byte and bit mask.
        for (rotate, mask, sr, value) in [
            (0x00, 0xFF, 0x9, 0xF0),
            (0x02, 0x3F, 0x6, 0xCC),
            (0x08, 0xFF, 0xF, 0x0F),
        ] {
            g.gc(5, 3).gc(3, rotate).gc(8, mask).gc(0, sr);
            g.read(WIN_A, base + 1).write(WIN_A, base + 6, value);
            g.gc(5, 0).gc(3, 0).gc(8, 0xFF).gc(0, 0);
            for p in 0..4u8 {
                g.gc(4, p).read(WIN_A, base + 6);
            }
        }
        // Read mode 1: colour compare and don't care.
        g.gc(4, 0);
        for (compare, care) in [
            (0x0, 0xF),
            (0x5, 0xF),
            (0xC, 0xF),
            (0xF, 0xF),
            (0x5, 0x5),
            (0x3, 0x0),
            (0xA, 0x8),
        ] {
            g.gc(5, 0x08).gc(2, compare).gc(7, care);
            for o in 0..7 {
                g.read(WIN_A, base + o);
            }
            g.gc(5, 0).gc(2, 0).gc(7, 0x0F);
        }
        // A whole bank drawn in write mode 2 and summed per plane, at the
        // last bank (plane address space: a quarter of memory).
        g.window(7).gc(5, 2);
        g.fill(WIN_A, 0, 0x1000, 0x09);
        g.gc(5, 0);
        for p in 0..4u8 {
            g.gc(4, p).sum(WIN_A, 0, 0x1000);
        }
        g.gc(4, 0).window(0);
    }
    g.text()
}

/// A xorshift64 generator, seeded.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn byte(&mut self) -> u8 {
        self.next() as u8
    }
    fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.below(items.len() as u64) as usize]
    }
}

/// `count` random operations of the kinds above in random modes: mode
/// sets, window moves, memory writes, fills, reads and sums through the
/// window, DAC, attribute, sequencer map mask and graphics controller
/// accesses (registers that change what the CPU sees only: GC 06h and the
/// other sequencer registers are left alone), 4F06h/4F07h.
fn random(seed: u64, count: usize) -> Script {
    let mut r = Rng(seed);
    let mut g = Gen::default();
    let mut mode = r.pick(&MODES);
    g.set_mode(mode);
    for _ in 0..count {
        let planar = PLANAR.contains(&mode);
        let banks = if planar { 8 } else { 32 };
        let offset = if r.below(4) == 0 {
            r.next() as u16
        } else {
            r.below(64) as u16 * 0x400 + r.below(16) as u16
        };
        match r.below(20) {
            0 => {
                mode = r.pick(&MODES);
                g.set_mode(mode);
            }
            1 | 2 => {
                g.window(r.below(banks) as u16);
            }
            3 => {
                g.int10(0x4F05, 0x0100, 0, 0);
            }
            4 | 5 => {
                g.write(WIN_A, offset, r.byte());
            }
            6 => {
                g.fill(WIN_A, offset, r.below(300) as u16, r.byte());
            }
            7 | 8 => {
                g.read(WIN_A, offset);
            }
            9 => {
                g.sum(WIN_A, offset, r.below(600) as u16);
            }
            10 => {
                // A whole colour: the write address, R, G, B.
                g.out(0x3C8, r.byte());
                for _ in 0..3 {
                    g.out(0x3C9, r.byte());
                }
            }
            11 => match r.below(4) {
                0 => {
                    g.out(0x3C6, r.byte());
                }
                1 => {
                    g.inp(r.pick(&[0x3C6, 0x3C7, 0x3C8]));
                }
                _ => {
                    // The read address, then one to six components.
                    g.out(0x3C7, r.byte());
                    for _ in 0..=r.below(6) {
                        g.inp(0x3C9);
                    }
                }
            },
            12 => {
                // Not 10h and 13h: on DOSBox they move the display start
                // 4F07h reports (docs/bios-conformance.md, row 22).
                let index = r.pick(&[0u8, 1, 2, 5, 6, 7, 8, 9, 0x0A, 0x0D, 0x0F, 0x11, 0x12, 0x14])
                    | r.pick(&[0x00, 0x20]);
                g.inp(0x3DA).out(0x3C0, index).out(0x3C0, r.byte());
                g.inp(0x3DA).out(0x3C0, index & 0x1F).inp(0x3C1);
                g.inp(0x3DA).out(0x3C0, 0x20);
            }
            13 => {
                g.inp(r.pick(&[0x3DA, 0x3C0, 0x3C1]));
            }
            14 => {
                g.seq(2, r.byte() & 0x0F);
            }
            // The graphics controller only in the 16-colour modes: the
            // model's 8-bit modes ignore it, DOSBox's do not (row 21).
            15 | 16 if planar => {
                let index = r.pick(&[0u8, 1, 2, 3, 4, 5, 7, 8]);
                let value = if index == 5 {
                    r.pick(&[0u8, 1, 2, 3, 8, 9, 0x0A, 0x0B])
                } else {
                    r.byte()
                };
                g.gc(index, value);
            }
            17 if planar => {
                g.out(0x3CE, r.pick(&[0u8, 1, 2, 3, 4, 5, 7, 8])).inp(0x3CF);
            }
            15..=17 => {
                g.read(WIN_A, offset);
            }
            18 => {
                let width = [640u16, 640, 800, 800, 1024, 1024, 1280, 1280][(mode & 7) as usize];
                let cx = width + 16 * r.below(32) as u16;
                g.int10(0x4F06, 0, cx, 0).int10(0x4F06, 1, 0, 0);
            }
            _ => {
                g.int10(0x4F07, 0, r.below(64) as u16, r.below(1024) as u16);
                g.int10(0x4F07, 1, 0, 0);
            }
        }
    }
    g.text()
}

/// Every script: (file stem, script).
fn scripts() -> Vec<(String, Script)> {
    let mut v = vec![
        ("vbe-info".to_string(), vbe_info()),
        ("vbe-modes".to_string(), vbe_modes()),
        ("vbe-display".to_string(), vbe_display()),
        ("dac".to_string(), dac()),
        ("attribute".to_string(), attribute()),
        ("planar".to_string(), planar()),
    ];
    for seed in 1..=6u64 {
        v.push((
            format!("random-{seed}"),
            random(seed * 0x9E37_79B9_7F4A_7C15, 1500),
        ));
    }
    v
}

fn main() {
    let Some(dir) = std::env::args_os().nth(1).map(PathBuf::from) else {
        eprintln!("usage: bios_scripts DIR");
        std::process::exit(2);
    };
    for (name, script) in scripts() {
        let path = dir.join(format!("{name}.bin"));
        if let Err(e) = std::fs::write(&path, script.to_bytes()) {
            eprintln!("bios_scripts: {}: {e}", path.display());
            std::process::exit(1);
        }
        println!("{}: {} ops", path.display(), script.ops.len());
    }
}
