//! Property tests of the BIOS and card: any registers, window moves
//! against a plain linear array, the planar write path against a small
//! reference model of the VGA written here, and 4F05h past memory.

use proptest::prelude::*;

use vesaray::vesa::{CardConfig, Machine, Regs, VBE_FAILED, VBE_OK};

const GRANULARITIES: [u32; 4] = [4, 16, 32, 64];

fn int10(m: &mut Machine, ax: u16, bx: u16, cx: u16, dx: u16) -> Regs {
    let mut r = Regs {
        ax,
        bx,
        cx,
        dx,
        ..Regs::default()
    };
    m.int10(&mut r);
    r
}

fn set_mode(m: &mut Machine, mode: u16) {
    assert_eq!(int10(m, 0x4F02, mode, 0, 0).ax, VBE_OK);
}

// ---------------------------------------------------------------------
// No register input panics.

fn any_ax() -> impl Strategy<Value = u16> {
    prop_oneof![
        any::<u16>(),
        0x4F00u16..0x4F10,
        0x1000u16..0x1020,
        0x0000u16..0x0100,
        Just(0x4F02),
        Just(0x4F05),
    ]
}

#[derive(Debug, Clone)]
enum Action {
    Int10(Regs),
    Out(u16, u8),
    In(u16),
    Poke(u16, u16, u8),
    Peek(u16, u16),
}

fn action() -> impl Strategy<Value = Action> {
    let regs = (
        any_ax(),
        prop_oneof![any::<u16>(), 0x100u16..0x108, 0x8100u16..0x8108],
        any::<u16>(),
        any::<u16>(),
        any::<u16>(),
        any::<u16>(),
    )
        .prop_map(|(ax, bx, cx, dx, es, di)| Regs {
            ax,
            bx,
            cx,
            dx,
            es,
            di,
        });
    let port = prop_oneof![0x3C0u16..0x3DB, any::<u16>()];
    let seg = prop_oneof![Just(0xA000u16), Just(0xB000), Just(0xB800), any::<u16>()];
    prop_oneof![
        4 => regs.prop_map(Action::Int10),
        2 => (port.clone(), any::<u8>()).prop_map(|(p, v)| Action::Out(p, v)),
        1 => port.prop_map(Action::In),
        2 => (seg.clone(), any::<u16>(), any::<u8>()).prop_map(|(s, o, v)| Action::Poke(s, o, v)),
        1 => (seg, any::<u16>()).prop_map(|(s, o)| Action::Peek(s, o)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn no_register_values_panic(
        kib in (4u32..=64).prop_map(|b| b * 64),
        gran in prop::sample::select(GRANULARITIES.to_vec()),
        window_b in any::<bool>(),
        actions in prop::collection::vec(action(), 1..40),
    ) {
        let cfg = CardConfig::new(kib, gran).unwrap().with_window_b(window_b);
        let mut m = Machine::new(cfg);
        for a in actions {
            match a {
                Action::Int10(mut r) => {
                    let ah = r.ah();
                    m.int10(&mut r);
                    if ah == 0x4F && r.al() == 0x4F {
                        prop_assert!(r.ax == VBE_OK || r.ax == VBE_FAILED, "AX={:04X}", r.ax);
                    }
                }
                Action::Out(p, v) => m.out_u8(p, v),
                Action::In(p) => {
                    m.in_u8(p);
                }
                Action::Poke(s, o, v) => m.write_u8(s, o, v),
                Action::Peek(s, o) => {
                    m.read_u8(s, o);
                }
            }
            // The screen of any state is drawable.
            let f = vesaray::vesa::screen::frame(&m.card);
            prop_assert_eq!(f.pixels.len(), f.width * f.height);
        }
    }
}

// ---------------------------------------------------------------------
// Window moves and byte writes equal a plain linear array.

#[derive(Debug, Clone)]
enum WinOp {
    Move(u16),
    Write(u16, u8),
    Block(u16, Vec<u8>),
    Read(u16),
}

fn win_op(max_position: u16) -> impl Strategy<Value = WinOp> {
    prop_oneof![
        2 => (0..max_position * 2 + 2).prop_map(WinOp::Move),
        4 => (any::<u16>(), any::<u8>()).prop_map(|(o, v)| WinOp::Write(o, v)),
        1 => (any::<u16>(), prop::collection::vec(any::<u8>(), 0..300)).prop_map(|(o, d)| WinOp::Block(o, d)),
        3 => any::<u16>().prop_map(WinOp::Read),
    ]
}

fn window_case() -> impl Strategy<Value = (u32, u32, u16, Vec<WinOp>)> {
    (
        prop::sample::select(GRANULARITIES.to_vec()),
        prop::sample::select(vec![256u32, 320, 512, 1024]),
        prop::sample::select(vec![0x100u16, 0x102]),
    )
        .prop_flat_map(|(gran, kib, mode)| {
            let space = if mode == 0x102 { kib * 256 } else { kib * 1024 };
            let max_position = (space / (gran * 1024)) as u16;
            (
                Just(gran),
                Just(kib),
                Just(mode),
                prop::collection::vec(win_op(max_position), 1..200),
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(192))]

    #[test]
    fn window_moves_and_writes_equal_a_linear_array((gran, kib, mode, ops) in window_case()) {
        let mut m = Machine::new(CardConfig::new(kib, gran).unwrap());
        set_mode(&mut m, mode);
        // Planar mode with the default registers: every plane takes the
        // byte, read map 0 reads it back.
        let space = if mode == 0x102 { kib as usize * 256 } else { kib as usize * 1024 };
        let g = gran as usize * 1024;
        let mut linear = vec![0u8; space];
        let mut position = 0usize;
        let model_write = |linear: &mut Vec<u8>, position: usize, o: u16, v: u8| {
            let a = position * g + o as usize;
            if a < space {
                linear[a] = v;
            }
        };
        for op in ops {
            match op {
                WinOp::Move(p) => {
                    let r = int10(&mut m, 0x4F05, 0, 0, p);
                    if (p as usize) * g < space {
                        prop_assert_eq!(r.ax, VBE_OK);
                        position = p as usize;
                    } else {
                        prop_assert_eq!(r.ax, VBE_FAILED);
                    }
                    let r = int10(&mut m, 0x4F05, 0x0100, 0, 0);
                    prop_assert_eq!(r.dx as usize, position);
                }
                WinOp::Write(o, v) => {
                    m.write_u8(0xA000, o, v);
                    model_write(&mut linear, position, o, v);
                }
                WinOp::Block(o, data) => {
                    m.write_block(0xA000, o, &data);
                    for (i, &v) in data.iter().enumerate() {
                        model_write(&mut linear, position, o.wrapping_add(i as u16), v);
                    }
                }
                WinOp::Read(o) => {
                    let a = position * g + o as usize;
                    let want = if a < space { linear[a] } else { 0xFF };
                    prop_assert_eq!(m.read_u8(0xA000, o), want);
                }
            }
        }
        if mode == 0x102 {
            for p in 0..4 {
                for (a, &v) in linear.iter().enumerate() {
                    prop_assert_eq!(m.card.plane_byte(p, a as u32), v);
                }
            }
        } else {
            prop_assert_eq!(&m.card.vram[..], &linear[..]);
        }
        // And all of it reads back through the window.
        let mut got = Vec::with_capacity(space);
        let mut at = 0usize;
        while at < space {
            let p = at / g;
            prop_assert_eq!(int10(&mut m, 0x4F05, 0, 0, p as u16).ax, VBE_OK);
            let o = at - p * g;
            let n = (0x10000 - o).min(space - at);
            got.extend(m.read_block(0xA000, o as u16, n));
            at += n;
        }
        prop_assert_eq!(got, linear);
    }

    #[test]
    fn window_past_memory_fails_and_changes_nothing(
        gran in prop::sample::select(GRANULARITIES.to_vec()),
        kib in (4u32..=64).prop_map(|b| b * 64),
        mode in prop::sample::select(vec![0x100u16, 0x102]),
        start in any::<u16>(),
        beyond in any::<u16>(),
        bytes in prop::collection::vec(any::<u8>(), 1..64),
    ) {
        let mut m = Machine::new(CardConfig::new(kib, gran).unwrap());
        set_mode(&mut m, mode);
        let space = if mode == 0x102 { kib * 256 } else { kib * 1024 };
        let units = space / (gran * 1024);
        let p0 = (start as u32 % units) as u16;
        prop_assert_eq!(int10(&mut m, 0x4F05, 0, 0, p0).ax, VBE_OK);
        m.write_block(0xA000, 0, &bytes);
        let before = m.card.clone();
        let bad = (units + beyond as u32 % (0x10000 - units)) as u16;
        let r = int10(&mut m, 0x4F05, 0x0000, 0, bad);
        prop_assert_eq!(r.ax, VBE_FAILED);
        // Window B does not exist, BL >= 2 is no window.
        prop_assert_eq!(int10(&mut m, 0x4F05, 0x0001, 0, p0).ax, VBE_FAILED);
        prop_assert_eq!(int10(&mut m, 0x4F05, 0x0002 + (beyond & 0xFD), 0, p0).ax, VBE_FAILED);
        prop_assert_eq!(m.card.window, before.window);
        prop_assert_eq!(&m.card.vram, &before.vram);
        let r = int10(&mut m, 0x4F05, 0x0100, 0, 0);
        prop_assert_eq!((r.ax, r.dx), (VBE_OK, p0));
        prop_assert_eq!(m.read_block(0xA000, 0, bytes.len()), bytes);
    }
}

// ---------------------------------------------------------------------
// The planar write path against a reference model of the VGA, one bit
// at a time.

/// The reference VGA: four planes, the latches and the registers that
/// matter, kept as the documented fields rather than raw registers.
struct RefVga {
    planes: [Vec<u8>; 4],
    latch: [u8; 4],
    map_mask: u8,
    set_reset: u8,
    enable_set_reset: u8,
    rotate: u32,
    function: u8,
    read_map: usize,
    write_mode: u8,
    read_mode: u8,
    bit_mask: u8,
    compare: u8,
    dont_care: u8,
}

impl RefVga {
    fn new(size: usize) -> RefVga {
        RefVga {
            planes: [vec![0; size], vec![0; size], vec![0; size], vec![0; size]],
            latch: [0; 4],
            map_mask: 0x0F,
            set_reset: 0,
            enable_set_reset: 0,
            rotate: 0,
            function: 0,
            read_map: 0,
            write_mode: 0,
            read_mode: 0,
            bit_mask: 0xFF,
            compare: 0,
            dont_care: 0x0F,
        }
    }

    fn bit(v: u8, b: usize) -> u8 {
        (v >> b) & 1
    }

    fn write(&mut self, a: usize, cpu: u8) {
        let rotated = cpu.rotate_right(self.rotate);
        for p in 0..4 {
            if Self::bit(self.map_mask, p) == 0 {
                continue;
            }
            let mut out = 0u8;
            for b in 0..8 {
                let l = Self::bit(self.latch[p], b);
                let v = match self.write_mode {
                    1 => l,
                    _ => {
                        let (d, m) = match self.write_mode {
                            0 => (
                                if Self::bit(self.enable_set_reset, p) == 1 {
                                    Self::bit(self.set_reset, p)
                                } else {
                                    Self::bit(rotated, b)
                                },
                                Self::bit(self.bit_mask, b),
                            ),
                            2 => (Self::bit(cpu, p), Self::bit(self.bit_mask, b)),
                            _ => (
                                Self::bit(self.set_reset, p),
                                Self::bit(self.bit_mask, b) & Self::bit(rotated, b),
                            ),
                        };
                        let f = match self.function {
                            0 => d,
                            1 => d & l,
                            2 => d | l,
                            _ => d ^ l,
                        };
                        if m == 1 {
                            f
                        } else {
                            l
                        }
                    }
                };
                out |= v << b;
            }
            self.planes[p][a] = out;
        }
    }

    fn read(&mut self, a: usize) -> u8 {
        for p in 0..4 {
            self.latch[p] = self.planes[p][a];
        }
        if self.read_mode == 0 {
            return self.planes[self.read_map][a];
        }
        let mut out = 0u8;
        for b in 0..8 {
            let matches = (0..4).all(|p| {
                Self::bit(self.dont_care, p) == 0
                    || Self::bit(self.planes[p][a], b) == Self::bit(self.compare, p)
            });
            out |= (matches as u8) << b;
        }
        out
    }
}

#[derive(Debug, Clone)]
enum PlanarOp {
    Seq(u8, u8),
    Gc(u8, u8),
    Write(u16, u8),
    Read(u16),
}

fn planar_op() -> impl Strategy<Value = PlanarOp> {
    // Addresses in a small range so that reads and writes meet.
    let addr = prop_oneof![0u16..64, any::<u16>()];
    prop_oneof![
        1 => (prop_oneof![Just(2u8), 0u8..8], any::<u8>()).prop_map(|(i, v)| PlanarOp::Seq(i, v)),
        3 => (0u8..10, any::<u8>()).prop_map(|(i, v)| PlanarOp::Gc(i, v)),
        4 => (addr.clone(), any::<u8>()).prop_map(|(a, v)| PlanarOp::Write(a, v)),
        3 => addr.prop_map(PlanarOp::Read),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(192))]

    #[test]
    fn planar_writes_equal_the_reference_vga(
        gran in prop::sample::select(GRANULARITIES.to_vec()),
        only_modes_0_and_2 in any::<bool>(),
        ops in prop::collection::vec(planar_op(), 1..300),
    ) {
        // 0x102 at 256 KiB: one 64 KiB window covers the 64 KiB planes.
        let mut m = Machine::new(CardConfig::new(256, gran).unwrap());
        set_mode(&mut m, 0x102);
        let mut vga = RefVga::new(0x10000);
        for op in ops {
            match op {
                PlanarOp::Seq(i, v) => {
                    m.out_u8(0x3C4, i);
                    m.out_u8(0x3C5, v);
                    if i == 2 {
                        vga.map_mask = v & 0x0F;
                    }
                }
                PlanarOp::Gc(i, v) => {
                    let v = if only_modes_0_and_2 && i == 5 { v & !1 } else { v };
                    m.out_u8(0x3CE, i);
                    m.out_u8(0x3CF, v);
                    match i {
                        0 => vga.set_reset = v & 0x0F,
                        1 => vga.enable_set_reset = v & 0x0F,
                        2 => vga.compare = v & 0x0F,
                        3 => {
                            vga.rotate = u32::from(v & 7);
                            vga.function = (v >> 3) & 3;
                        }
                        4 => vga.read_map = usize::from(v & 3),
                        5 => {
                            vga.write_mode = v & 3;
                            vga.read_mode = (v >> 3) & 1;
                        }
                        7 => vga.dont_care = v & 0x0F,
                        8 => vga.bit_mask = v,
                        _ => {}
                    }
                }
                PlanarOp::Write(a, v) => {
                    m.write_u8(0xA000, a, v);
                    vga.write(usize::from(a), v);
                }
                PlanarOp::Read(a) => {
                    let got = m.read_u8(0xA000, a);
                    prop_assert_eq!(got, vga.read(usize::from(a)));
                }
            }
        }
        for p in 0..4 {
            for a in 0..0x10000usize {
                prop_assert_eq!(m.card.plane_byte(p, a as u32), vga.planes[p][a], "plane {} at {:#x}", p, a);
            }
        }
        // Read back through read map select, read mode 0.
        m.out_u8(0x3CE, 5);
        m.out_u8(0x3CF, 0);
        for p in 0..4u8 {
            m.out_u8(0x3CE, 4);
            m.out_u8(0x3CF, p);
            for a in 0..64u16 {
                prop_assert_eq!(m.read_u8(0xA000, a), vga.planes[p as usize][a as usize]);
            }
        }
    }
}
