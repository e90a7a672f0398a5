use super::*;
use crate::vesa::CardConfig;

fn record(op: u8, flags: u8) -> [u8; RECORD_BYTES] {
    let mut r = [0; RECORD_BYTES];
    r[0] = op;
    r[1] = flags;
    r
}

#[test]
fn errors_name_the_record() {
    let mut bytes = record(3, 0).to_vec();
    bytes.extend_from_slice(&[1, 0, 0]);
    assert_eq!(
        Script::parse(&bytes),
        Err(ScriptError::Truncated {
            record: 2,
            bytes: 3
        })
    );
    let bytes: Vec<u8> = [record(2, 0), record(2, 0), record(9, 0)].concat();
    assert_eq!(
        Script::parse(&bytes),
        Err(ScriptError::UnknownOp { record: 3, op: 9 })
    );
    assert_eq!(
        Script::parse(&record(1, 3)),
        Err(ScriptError::BadFlags {
            record: 1,
            op: 1,
            flags: 3
        })
    );
    assert_eq!(
        Script::parse(&record(6, 1)),
        Err(ScriptError::BadFlags {
            record: 1,
            op: 6,
            flags: 1
        })
    );
    assert_eq!(
        Script::parse(&record(6, 0)),
        Err(ScriptError::NoEnd { record: 2 })
    );
    assert_eq!(Script::parse(&[]), Err(ScriptError::NoEnd { record: 1 }));
    // Bytes after the end record are ignored.
    let bytes = [record(3, 0).to_vec(), record(0, 7).to_vec(), vec![1, 2]].concat();
    assert_eq!(Script::parse(&bytes).unwrap().ops, [Op::InByte { port: 0 }]);
}

#[test]
fn every_op_round_trips_and_results_have_their_lengths() {
    let ops = vec![
        Op::Int10 {
            ax: 0x4F01,
            bx: 1,
            cx: 0x105,
            dx: 3,
            di: 0x10,
            dump: 1,
        },
        Op::Int10 {
            ax: 0x4F00,
            bx: 0,
            cx: 0,
            dx: 0,
            di: 0,
            dump: 2,
        },
        Op::OutByte {
            port: 0x3C8,
            value: 7,
        },
        Op::InByte { port: 0x3C8 },
        Op::OutWord {
            port: 0x3C4,
            value: 0x0502,
        },
        Op::WriteByte {
            segment: 0x5000,
            offset: 0xFFFF,
            value: 9,
        },
        Op::ReadByte {
            segment: 0x5000,
            offset: 0xFFFF,
        },
        Op::Fill {
            segment: 0x5000,
            offset: 0xFFFE,
            count: 4,
            value: 0x80,
        },
        Op::Sum {
            segment: 0x5000,
            offset: 0xFFFE,
            count: 4,
        },
    ];
    let text: Vec<String> = ops.iter().map(Op::to_string).collect();
    assert_eq!(
        text,
        [
            "int10 ax=4F01 bx=0001 cx=0105 dx=0003 di=0010 dump=256",
            "int10 ax=4F00 bx=0000 cx=0000 dx=0000 di=0000 dump=512",
            "out 03C8 07",
            "in 03C8",
            "outw 03C4 0502",
            "write 5000:FFFF 09",
            "read 5000:FFFF",
            "fill 5000:FFFE count=4 80",
            "sum 5000:FFFE count=4",
        ]
    );
    let script = Script { ops };
    assert_eq!(Script::parse(&script.to_bytes()).unwrap(), script);
    let mut pc = Machine::new(CardConfig::default());
    let out = script.run(&mut pc);
    assert_eq!(out.len(), script.result_len());
    let steps = script.steps();
    assert_eq!(steps[0].range, 0..264);
    assert_eq!(steps[1].range, 264..784);
    // The block of 4F01h landed at DI = 10h.
    assert_eq!(&out[8 + 0x10..8 + 0x12], &[0x1B, 0x00]);
    // 4F00h at DI = 0: "VESA".
    assert_eq!(&out[272..276], b"VESA");
    // in 3C8h: the write index set just before.
    assert_eq!(out[steps[3].range.start], 7);
    // The sequencer got index 2, value 5 through one word out.
    assert_eq!(pc.card.sequencer.map_mask(), 5);
    assert_eq!(out[steps[6].range.start], 9);
    // The fill wrapped in the segment: 5000:FFFE, FFFF, 0000, 0001.
    assert_eq!(&out[steps[8].range.clone()], &(4 * 0x80u32).to_le_bytes());
    assert_eq!(pc.read_u8(0x5000, 0x0001), 0x80);
    assert_eq!(pc.read_u8(0x5000, 0x0002), 0x00);
}

/// A fill and a sum done a piece at a time change and read exactly what
/// they do byte by byte: across the offset's wrap, the A0000h and
/// B8000h boundaries, a bank window and the 1 MiB wrap, in a packed VESA
/// mode, a planar mode and text mode.
#[test]
fn fills_and_sums_in_pieces_are_byte_by_byte() {
    let places: [(u16, u16, u16); 7] = [
        (0xA000, 0x0000, 0xFFFF),
        (0xA000, 0x8001, 0xFFFF),
        (0x9800, 0x1234, 0xF000),
        (0xB000, 0x7FF0, 0x9000),
        (0x5000, 0xFFFE, 0x0100),
        (0xFFFF, 0x0000, 0x4000),
        (0xB800, 0x0FFF, 0x2345),
    ];
    for mode in [0x4F02_u16, 0x0012, 0x0003] {
        let set = |pc: &mut Machine| {
            let mut r = Regs {
                ax: mode,
                bx: 0x0101,
                ..Regs::default()
            };
            pc.int10(&mut r);
        };
        let (mut pieces, mut bytes) = (
            Machine::new(CardConfig::default()),
            Machine::new(CardConfig::default()),
        );
        set(&mut pieces);
        set(&mut bytes);
        for (k, &(segment, offset, count)) in places.iter().enumerate() {
            let value = 0x11 * (k as u8 + 1);
            let mut out = Vec::new();
            Op::Fill {
                segment,
                offset,
                count,
                value,
            }
            .run(&mut pieces, &mut out);
            for i in 0..count {
                bytes.write_u8(segment, offset.wrapping_add(i), value);
            }
            Op::Sum {
                segment,
                offset: offset.wrapping_sub(7),
                count,
            }
            .run(&mut pieces, &mut out);
            let want: u32 = (0..count)
                .map(|i| u32::from(bytes.read_u8(segment, offset.wrapping_sub(7).wrapping_add(i))))
                .sum();
            assert_eq!(
                out,
                want.to_le_bytes(),
                "mode {mode:#x}, {segment:04X}:{offset:04X}"
            );
        }
        for segment in [0x9000_u16, 0xA000, 0xB000, 0xF000] {
            for offset in (0..=0xFFFF_u16).step_by(97) {
                assert_eq!(
                    pieces.read_u8(segment, offset),
                    bytes.read_u8(segment, offset),
                    "mode {mode:#x}, {segment:04X}:{offset:04X}"
                );
            }
        }
    }
}

/// INT 10h 1017h with more entries than the DAC has writes what the port
/// reads, entry after entry, would (the DAC's index wraps at 256), across
/// the offset's wrap, and leaves the read index where they would.
#[test]
fn a_dac_block_longer_than_the_dac_is_the_port_reads() {
    for count in [0x0300_u16, 0xFFFF, 0x0201] {
        let (mut fast, mut slow) = (
            Machine::new(CardConfig::default()),
            Machine::new(CardConfig::default()),
        );
        for pc in [&mut fast, &mut slow] {
            for i in 0..=255u8 {
                let mut r = Regs {
                    ax: 0x1010,
                    bx: u16::from(i),
                    cx: u16::from(i / 4) << 8 | u16::from(63 - i / 4),
                    dx: u16::from(i % 64) << 8,
                    ..Regs::default()
                };
                pc.int10(&mut r);
            }
        }
        let mut r = Regs {
            ax: 0x1017,
            bx: 7,
            cx: count,
            dx: 0xF000,
            es: 0x5000,
            ..Regs::default()
        };
        fast.int10(&mut r);
        slow.out_u8(0x3C7, 7);
        for i in 0..usize::from(count) * 3 {
            let v = slow.in_u8(0x3C9);
            slow.write_u8(0x5000, 0xF000u16.wrapping_add(i as u16), v);
        }
        for offset in 0..=0xFFFF_u16 {
            assert_eq!(
                fast.read_u8(0x5000, offset),
                slow.read_u8(0x5000, offset),
                "{count}"
            );
        }
        assert_eq!(
            fast.in_u8(0x3C9),
            slow.in_u8(0x3C9),
            "{count}: the next read"
        );
    }
}
