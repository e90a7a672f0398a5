//! A script's result from DOSBox or a real machine against the card
//! model's, record by record, allowing exactly the documented rows of
//! docs/bios-conformance.md: [`Row`] is that table in code (each variant
//! has the row's number), and a private `Context` says which bytes each
//! row covers, following the state the rows depend on. The conformance
//! test (tests/bios_conformance.rs) and `vesaray bios-script --compare`
//! both call [`compare`].

use std::ops::Range;

use super::{Op, Script};
use crate::vesa::dac::DacState;
use crate::vesa::{Machine, MemoryModel, VesaMode};

/// The rows of docs/bios-conformance.md, by their numbers there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Row {
    /// 1: 4F00h's OEM string and mode list offsets.
    InfoPointers = 1,
    /// 2: ModeAttributes bit 7 (LFB) in the 8-bit modes.
    LfbBit = 2,
    /// 3: WinFuncPtr.
    WinFuncPtr = 3,
    /// 4: PhysBasePtr (ModeInfoBlock 28h-2Bh).
    PhysBasePtr = 4,
    /// 5: NumberOfImagePages of the planar modes.
    PlanarPages = 5,
    /// 6: mode numbers with bit 14 (4F01h).
    ModeBit14 = 6,
    /// 7: 4F04h and the VBE 2.0 functions 4F09h, 4F0Ah.
    UnsupportedFunctions = 7,
    /// 8: an unknown subfunction of 4F05h/4F07h leaves AL.
    SubfunctionAl = 8,
    /// 9: 4F05h window positions in planar modes and DH.
    WindowPosition = 9,
    /// 10: B0000h-BFFFFh in the VESA modes.
    SecondWindowHalf = 10,
    /// 11: 4F06h lines narrower than the screen, rounding in planar modes,
    /// the VBE 2.0 subfunctions; 4F07h BL=80h.
    ScanLine = 11,
    /// 12: 4F07h get in the planar modes.
    PlanarStart = 12,
    /// 13: the display start after 4F06h.
    StartAfterScanLine = 13,
    /// 14: 3C8h does not move the read address (nor 3C7h the data
    /// direction of 3C9h).
    DacCrossed = 14,
    /// 15: DAC entries 40h-FFh after a 16-colour or text mode set.
    DacHighEntries = 15,
    /// 16: DAC addresses and attribute index after a mode set.
    StateAfterModeSet = 16,
    /// 17: register bits the model does not keep, missing registers, the
    /// sequencer reset and memory mode registers.
    RegisterBits = 17,
    /// 18: 3DAh's retrace and display-enable bits (timing).
    Retrace = 18,
    /// 19: 4F07h set checks nothing on DOSBox.
    StartRange = 19,
    /// 20: 4F08h is not supported by DOSBox 0.74.
    DacWidth = 20,
}

/// What the comparison knows of the state in which the model and DOSBox
/// may legitimately differ (documented rows that last beyond one op).
#[derive(Default)]
struct Context {
    /// 4F06h/4F07h answers after a row 11 call, until the next mode set.
    display_diverged: bool,
    /// Rows 13 and 19: DOSBox's display start is not the model's: set by a
    /// 4F06h set or a 4F07h set the model refuses, cleared by one it takes
    /// or a mode set.
    start_rescaled: bool,
    /// Row 14: since the last 3C7h/3C8h write, 3C9h went the other way.
    dac_crossed: bool,
    /// Row 16: no 3C7h/3C8h write since the last mode set.
    dac_after_mode_set: bool,
    /// Row 16: 0 known, 2 after a mode set, 1 after a 3DAh read since.
    attribute_after_mode_set: u8,
    /// Row 15: DAC entries not written since a 16-colour or text mode set.
    dac_stale: Vec<bool>,
}

/// Bits of the graphics controller registers the model keeps.
const GC_BITS: [u8; 9] = [0x0F, 0x0F, 0x0F, 0x1F, 0x03, 0x7B, 0x0F, 0x0F, 0xFF];
/// Bits of attribute registers 10h-14h the model keeps.
const AC_BITS: [u8; 5] = [0xEF, 0xFF, 0x3F, 0x0F, 0x0F];

/// Is linear address range [a, a+n) partly in B0000h-BFFFFh?
fn touches_second_half(segment: u16, offset: u16, n: u32) -> bool {
    (0..n).any(|i| {
        let a = ((u32::from(segment) << 4) + u32::from(offset.wrapping_add(i as u16))) & 0xF_FFFF;
        (0xB0000..0xC0000).contains(&a)
    })
}

impl Context {
    fn new() -> Context {
        Context {
            dac_stale: vec![false; 256],
            ..Context::default()
        }
    }

    /// The bits of each byte of `op`'s result that may differ, with the
    /// row that documents it, given the model `m` before the op; updates
    /// the context.
    fn masks(&mut self, op: &Op, m: &Machine) -> Vec<(u8, Option<Row>)> {
        let n = op.result_len();
        let mut mask = vec![(0u8, None); n];
        let mode = m.card.vesa_mode();
        match *op {
            Op::Int10 {
                ax, bx, cx, dx, di, ..
            } => self.int10_masks(&mut mask, [ax, bx, cx, dx, di], m),
            Op::InByte { port } => {
                if let Some((bits, row)) = self.in_byte_mask(port, m) {
                    mask[0] = (bits, Some(row));
                }
            }
            Op::OutByte { port, value } => self.port_written(port, value, m),
            Op::OutWord { port, value } => self.port_written(port, value as u8, m),
            Op::ReadByte { segment, offset }
                if mode.is_some() && touches_second_half(segment, offset, 1) =>
            {
                all(&mut mask, Row::SecondWindowHalf)
            }
            Op::Sum {
                segment,
                offset,
                count,
            } if mode.is_some() && touches_second_half(segment, offset, count.into()) => {
                all(&mut mask, Row::SecondWindowHalf)
            }
            _ => {}
        }
        mask
    }

    /// The bits of an INT 10h call's result (`mask`: AX, BX, CX, DX, then
    /// the buffer at DI) that may differ; updates the context.
    fn int10_masks(
        &mut self,
        mask: &mut [(u8, Option<Row>)],
        [ax, bx, cx, dx, di]: [u16; 5],
        m: &Machine,
    ) {
        let mode = m.card.vesa_mode();
        let planar = mode.is_some_and(|md| md.model == MemoryModel::Planar);
        let block = |mask: &mut [(u8, Option<Row>)], at: u16, len: u16, bits: u8, row: Row| {
            for k in 0..len {
                let i = 8 + usize::from(di) + usize::from(at + k);
                if i < mask.len() {
                    mask[i] = (bits, Some(row));
                }
            }
        };
        let bh = (bx >> 8) as u8;
        let bl = bx as u8;
        match ax {
            0x4F00 => {
                block(mask, 0x06, 2, 0xFF, Row::InfoPointers);
                block(mask, 0x0E, 2, 0xFF, Row::InfoPointers);
            }
            0x4F01 if cx & 0x4000 != 0 => all(mask, Row::ModeBit14),
            0x4F01 => {
                if let Some(md) = VesaMode::find(cx) {
                    if md.model == MemoryModel::Packed {
                        block(mask, 0x00, 1, 0x80, Row::LfbBit);
                    } else {
                        block(mask, 0x1D, 1, 0xFF, Row::PlanarPages);
                    }
                }
                block(mask, 0x0C, 4, 0xFF, Row::WinFuncPtr);
                block(mask, 0x28, 4, 0xFF, Row::PhysBasePtr);
            }
            0x4F04 | 0x4F09 | 0x4F0A => {
                mask[0] = (0xFF, Some(Row::UnsupportedFunctions));
                mask[1] = (0xFF, Some(Row::UnsupportedFunctions));
            }
            0x4F02 | 0x0003 => {
                self.display_diverged = false;
                self.start_rescaled = false;
                self.dac_after_mode_set = true;
                self.attribute_after_mode_set = 2;
            }
            0x4F08 => {
                mask[0..2].fill((0xFF, Some(Row::DacWidth)));
                mask[3] = (0xFF, Some(Row::DacWidth));
            }
            0x4F05 if bh > 1 => mask[0] = (0xFF, Some(Row::SubfunctionAl)),
            0x4F05 if bh == 0 && mode.is_some() => {
                let beyond = planar && (8..32).contains(&dx);
                if beyond || dx >= 0x100 {
                    mask[1] = (0xFF, Some(Row::WindowPosition));
                }
            }
            0x4F06 | 0x4F07 if self.display_diverged => all(mask, Row::ScanLine),
            0x4F06 => {
                let width = mode.map_or(0, |md| md.width);
                let diverges = match bl {
                    0x00 => mode.is_some() && (cx < width || (planar && cx % 16 != 0)),
                    0x02 | 0x03 => mode.is_some(),
                    _ => false,
                };
                if diverges {
                    all(mask, Row::ScanLine);
                    self.display_diverged = true;
                } else if bl == 0 && mode.is_some() {
                    self.start_rescaled = true;
                }
            }
            0x4F07 => match bl {
                0x80 if mode.is_some() => {
                    all(mask, Row::ScanLine);
                    self.display_diverged = true;
                }
                0x00 if mode.is_some() => {
                    // Whether the model takes it: try on a copy.
                    let mut probe = m.card.clone();
                    let taken = probe.set_display_start(cx, dx).is_ok();
                    if !taken {
                        mask[1] = (0xFF, Some(Row::StartRange));
                    }
                    self.start_rescaled |= !taken;
                    // DOSBox's BIOS writes the attribute
                    // controller's panning register.
                    self.attribute_after_mode_set = 2;
                }
                0x00 => {}
                0x01 if planar => all(mask, Row::PlanarStart),
                0x01 if self.start_rescaled => all(mask, Row::StartAfterScanLine),
                0x01 => {}
                _ => mask[0] = (0xFF, Some(Row::SubfunctionAl)),
            },
            _ => {}
        }
    }

    /// The bits of an `in` from `port` that may differ, with their row.
    fn in_byte_mask(&mut self, port: u16, m: &Machine) -> Option<(u8, Row)> {
        let planar = m
            .card
            .vesa_mode()
            .is_some_and(|md| md.model == MemoryModel::Planar);
        match port {
            0x3DA => {
                if self.attribute_after_mode_set == 2 {
                    self.attribute_after_mode_set = 1;
                }
                Some((0x09, Row::Retrace))
            }
            0x3C0 | 0x3C1 if self.attribute_after_mode_set != 0 => {
                Some((0xFF, Row::StateAfterModeSet))
            }
            0x3C1 => {
                let i = m.card.attribute.index;
                match i {
                    0x00..=0x0F => Some((0xC0, Row::RegisterBits)),
                    0x10..=0x14 => Some((!AC_BITS[usize::from(i) - 0x10], Row::RegisterBits)),
                    _ => Some((0xFF, Row::RegisterBits)),
                }
            }
            0x3C7 | 0x3C8 if self.dac_after_mode_set => Some((0xFF, Row::StateAfterModeSet)),
            0x3C9 if self.dac_after_mode_set => Some((0xFF, Row::StateAfterModeSet)),
            0x3C9 if self.dac_crossed || m.card.dac.state == DacState::Write => {
                self.dac_crossed = true;
                Some((0xFF, Row::DacCrossed))
            }
            0x3C9 if self.dac_stale[usize::from(m.card.dac.read_index)] => {
                Some((0xFF, Row::DacHighEntries))
            }
            0x3C4 => Some((0xF8, Row::RegisterBits)),
            0x3C5 => match m.card.sequencer.index {
                0 => Some((0xFF, Row::RegisterBits)),
                4 if planar => Some((0x04, Row::RegisterBits)),
                1..=4 => None,
                _ => Some((0xFF, Row::RegisterBits)),
            },
            0x3CF => match GC_BITS.get(usize::from(m.card.graphics.index)) {
                Some(bits) => Some((!bits, Row::RegisterBits)),
                None => Some((0xFF, Row::RegisterBits)),
            },
            _ => None,
        }
    }

    /// Updates the context for `out port, value` on the model `m` before
    /// the write.
    fn port_written(&mut self, port: u16, _value: u8, m: &Machine) {
        match port {
            0x3C7 | 0x3C8 => {
                self.dac_crossed = false;
                self.dac_after_mode_set = false;
            }
            0x3C9 => {
                let dac = &m.card.dac;
                if dac.state == DacState::Read {
                    self.dac_crossed = true;
                } else if dac.component == 2 {
                    self.dac_stale[usize::from(dac.write_index)] = false;
                }
            }
            0x3C0 if self.attribute_after_mode_set == 1 => self.attribute_after_mode_set = 0,
            _ => {}
        }
    }

    /// Updates the context after `op` ran on the model, now `m`.
    fn after(&mut self, op: &Op, m: &Machine) {
        if let Op::Int10 {
            ax: 0x4F02 | 0x0003,
            ..
        } = op
        {
            let packed = m
                .card
                .vesa_mode()
                .is_some_and(|md| md.model == MemoryModel::Packed);
            for (i, stale) in self.dac_stale.iter_mut().enumerate() {
                *stale = !packed && i >= 0x40;
            }
        }
    }
}

/// Marks every byte of `mask` as allowed to differ by `row`.
fn all(mask: &mut [(u8, Option<Row>)], row: Row) {
    for b in mask.iter_mut() {
        *b = (0xFF, Some(row));
    }
}

impl Row {
    /// Every row, in the table's order.
    pub const ALL: [Row; 20] = [
        Row::InfoPointers,
        Row::LfbBit,
        Row::WinFuncPtr,
        Row::PhysBasePtr,
        Row::PlanarPages,
        Row::ModeBit14,
        Row::UnsupportedFunctions,
        Row::SubfunctionAl,
        Row::WindowPosition,
        Row::SecondWindowHalf,
        Row::ScanLine,
        Row::PlanarStart,
        Row::StartAfterScanLine,
        Row::DacCrossed,
        Row::DacHighEntries,
        Row::StateAfterModeSet,
        Row::RegisterBits,
        Row::Retrace,
        Row::StartRange,
        Row::DacWidth,
    ];

    /// The row's number in docs/bios-conformance.md.
    pub fn number(self) -> u8 {
        self as u8
    }

    /// What the row allows, in a few words (its "Where" column).
    pub fn what(self) -> &'static str {
        match self {
            Row::InfoPointers => "4F00h's OEM string and mode list pointers",
            Row::LfbBit => "4F01h ModeAttributes bit 7 (LFB) in the 8-bit modes",
            Row::WinFuncPtr => "4F01h WinFuncPtr",
            Row::PhysBasePtr => "4F01h bytes 28h-2Bh (PhysBasePtr)",
            Row::PlanarPages => "4F01h NumberOfImagePages of 104h and 106h",
            Row::ModeBit14 => "4F01h with mode bit 14 set",
            Row::UnsupportedFunctions => "4F04h, 4F09h and 4F0Ah",
            Row::SubfunctionAl => "AL after an unknown subfunction of 4F05h or 4F07h",
            Row::WindowPosition => "4F05h positions past the mode's memory, and DH",
            Row::SecondWindowHalf => "reads at B0000h-BFFFFh in VESA modes",
            Row::ScanLine => "4F06h lines the model refuses or rounds, 4F07h BL = 80h",
            Row::PlanarStart => "4F07h get in the 16-colour modes",
            Row::StartAfterScanLine => "4F07h get after a 4F06h set",
            Row::DacCrossed => "3C9h reads and writes crossing 3C7h/3C8h",
            Row::DacHighEntries => "DAC entries 40h-FFh after a 16-colour or text mode set",
            Row::StateAfterModeSet => "DAC addresses and attribute index after a mode set",
            Row::RegisterBits => "register bits the model does not keep, missing registers",
            Row::Retrace => "3DAh's retrace and display-enable bits (timing)",
            Row::StartRange => "4F07h set with a start the model refuses",
            Row::DacWidth => "4F08h (not in DOSBox 0.74)",
        }
    }
}

impl std::fmt::Display for Row {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "row {} ({})", self.number(), self.what())
    }
}

/// One byte of a record's result that differs between the model and the
/// other machine.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ByteDifference {
    /// The byte's offset in the record's result.
    pub offset: usize,
    /// The model's byte.
    pub model: u8,
    /// The other machine's byte.
    pub other: u8,
    /// The row that allows it; `None`: no row does.
    pub row: Option<Row>,
}

impl ByteDifference {
    /// `+0x1: model 00, OTHER 01`: the byte, the model's value and the
    /// other machine's (named `other`).
    pub fn describe(&self, other: &str) -> String {
        format!(
            "+{:#x}: model {:02X}, {other} {:02X}",
            self.offset, self.model, self.other
        )
    }
}

/// A record whose result differs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordDifference {
    /// The record's number, as `--text` numbers them.
    pub record: usize,
    /// The op.
    pub op: Op,
    /// Where its result is in the result file.
    pub range: Range<usize>,
    /// Its differing bytes.
    pub bytes: Vec<ByteDifference>,
}

impl RecordDifference {
    /// The rows that allow some of its bytes, each once, in order.
    pub fn rows(&self) -> Vec<Row> {
        let mut rows: Vec<Row> = self.bytes.iter().filter_map(|b| b.row).collect();
        rows.sort();
        rows.dedup();
        rows
    }

    /// Its bytes that no row allows.
    pub fn undocumented(&self) -> impl Iterator<Item = &ByteDifference> {
        self.bytes.iter().filter(|b| b.row.is_none())
    }
}

/// The outcome of [`compare`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Comparison {
    /// The two results have different lengths: not the same script.
    Length {
        /// The model's result length.
        model: usize,
        /// The other result's length.
        other: usize,
    },
    /// Record by record: those that differ.
    Records(Vec<RecordDifference>),
}

impl Comparison {
    /// Whether every difference is one a row allows.
    pub fn conforms(&self) -> bool {
        match self {
            Comparison::Length { .. } => false,
            Comparison::Records(records) => {
                records.iter().all(|r| r.undocumented().next().is_none())
            }
        }
    }
}

/// Runs `script` on `machine` (which should be the other machine's card:
/// DOSBox's is 2 MiB with 64 KiB granularity, the default) and compares
/// its result with `other` byte by byte, allowing the documented
/// differences.
pub fn compare(script: &Script, mut machine: Machine, other: &[u8]) -> Comparison {
    if script.result_len() != other.len() {
        return Comparison::Length {
            model: script.result_len(),
            other: other.len(),
        };
    }
    let mut cx = Context::new();
    let mut model = Vec::with_capacity(other.len());
    let mut records = Vec::new();
    for step in script.steps() {
        let masks = cx.masks(&step.op, &machine);
        step.op.run(&mut machine, &mut model);
        cx.after(&step.op, &machine);
        let bytes: Vec<ByteDifference> = step
            .range
            .clone()
            .enumerate()
            .filter(|&(_, at)| model[at] != other[at])
            .map(|(i, at)| {
                let (bits, row) = masks[i];
                let differ = model[at] ^ other[at];
                ByteDifference {
                    offset: i,
                    model: model[at],
                    other: other[at],
                    row: if differ & !bits == 0 { row } else { None },
                }
            })
            .collect();
        if !bytes.is_empty() {
            records.push(RecordDifference {
                record: step.record,
                op: step.op,
                range: step.range.clone(),
                bytes,
            });
        }
    }
    Comparison::Records(records)
}
