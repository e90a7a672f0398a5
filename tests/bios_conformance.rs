//! The card model against DOSBox 0.74 (`machine=vesa_oldvbe`, 2 MiB of
//! video memory, 64 KiB granularity): every script of `fixtures/bios/` is
//! run on the model and its result compared byte for byte with DOSBox's,
//! stored as `NAME.dosbox.bin` (tools/dos/make-fixtures.sh). Where DOSBox
//! and nasm are installed the scripts are also run on DOSBox again
//! (tools/dos/run-dosbox.sh) and the fresh results compared with the
//! stored ones; `VESARAY_REQUIRE_DOSBOX=1` (as `.ci/run` sets) makes their
//! absence a failure instead of a skip.
//!
//! The bytes allowed to differ are exactly the rows of the table in
//! docs/bios-conformance.md (3DAh's timing bits among them): [`Row`] is
//! that table in code, and [`Context::masks`] says which bytes each row
//! covers, following the state the rows depend on.

use std::path::{Path, PathBuf};
use std::process::Command;

use vesaray::vesa::dac::DacState;
use vesaray::vesa::script::{Op, Script};
use vesaray::vesa::{CardConfig, Machine, MemoryModel, VesaMode};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/bios")
}

/// (name, script bytes) of every script in fixtures/bios/, sorted.
fn scripts() -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(fixtures())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter_map(|p| {
            let name = p.file_name()?.to_str()?.to_string();
            let stem = name.strip_suffix(".bin")?;
            (!stem.ends_with(".dosbox")).then(|| (stem.to_string(), std::fs::read(&p).unwrap()))
        })
        .collect();
    v.sort();
    v
}

/// The card DOSBox 0.74 emulates for VBE: an S3 Trio64 with 2 MiB and
/// one 64 KiB window.
fn dosbox_machine() -> Machine {
    Machine::new(CardConfig::new(2048, 64).unwrap())
}

/// The rows of docs/bios-conformance.md, by their numbers there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Row {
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
        let planar = mode.is_some_and(|md| md.model == MemoryModel::Planar);
        let all = |mask: &mut Vec<(u8, Option<Row>)>, row: Row| {
            for b in mask.iter_mut() {
                *b = (0xFF, Some(row));
            }
        };
        match *op {
            Op::Int10 {
                ax, bx, cx, dx, di, ..
            } => {
                let block =
                    |mask: &mut Vec<(u8, Option<Row>)>, at: u16, len: u16, bits: u8, row: Row| {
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
                        block(&mut mask, 0x06, 2, 0xFF, Row::InfoPointers);
                        block(&mut mask, 0x0E, 2, 0xFF, Row::InfoPointers);
                    }
                    0x4F01 if cx & 0x4000 != 0 => all(&mut mask, Row::ModeBit14),
                    0x4F01 => {
                        if let Some(md) = VesaMode::find(cx) {
                            if md.model == MemoryModel::Packed {
                                block(&mut mask, 0x00, 1, 0x80, Row::LfbBit);
                            } else {
                                block(&mut mask, 0x1D, 1, 0xFF, Row::PlanarPages);
                            }
                        }
                        block(&mut mask, 0x0C, 4, 0xFF, Row::WinFuncPtr);
                        block(&mut mask, 0x28, 4, 0xFF, Row::PhysBasePtr);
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
                    0x4F06 | 0x4F07 if self.display_diverged => all(&mut mask, Row::ScanLine),
                    0x4F06 => {
                        let width = mode.map_or(0, |md| md.width);
                        let diverges = match bl {
                            0x00 => mode.is_some() && (cx < width || (planar && cx % 16 != 0)),
                            0x02 | 0x03 => mode.is_some(),
                            _ => false,
                        };
                        if diverges {
                            all(&mut mask, Row::ScanLine);
                            self.display_diverged = true;
                        } else if bl == 0 && mode.is_some() {
                            self.start_rescaled = true;
                        }
                    }
                    0x4F07 => match bl {
                        0x80 if mode.is_some() => {
                            all(&mut mask, Row::ScanLine);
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
                        0x01 if planar => all(&mut mask, Row::PlanarStart),
                        0x01 if self.start_rescaled => all(&mut mask, Row::StartAfterScanLine),
                        0x01 => {}
                        _ => mask[0] = (0xFF, Some(Row::SubfunctionAl)),
                    },
                    _ => {}
                }
            }
            Op::InByte { port } => {
                let row = match port {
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
                            0x10..=0x14 => {
                                Some((!AC_BITS[usize::from(i) - 0x10], Row::RegisterBits))
                            }
                            _ => Some((0xFF, Row::RegisterBits)),
                        }
                    }
                    0x3C7 | 0x3C8 if self.dac_after_mode_set => {
                        Some((0xFF, Row::StateAfterModeSet))
                    }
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
                };
                if let Some((bits, row)) = row {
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

/// Runs `script` on the model and compares its result with `dosbox`
/// byte by byte, allowing the documented differences; returns the rows
/// that allowed a difference and a description of every other one.
fn compare(name: &str, script: &Script, dosbox: &[u8]) -> (Vec<Row>, Vec<String>) {
    let mut bad = Vec::new();
    let mut used = Vec::new();
    if script.result_len() != dosbox.len() {
        bad.push(format!(
            "{name}: result of {} bytes on the model, {} on DOSBox",
            script.result_len(),
            dosbox.len()
        ));
        return (used, bad);
    }
    let mut m = dosbox_machine();
    let mut cx = Context::new();
    let mut model = Vec::new();
    for step in script.steps() {
        let masks = cx.masks(&step.op, &m);
        step.op.run(&mut m, &mut model);
        cx.after(&step.op, &m);
        let mut diffs = Vec::new();
        for (i, at) in step.range.clone().enumerate() {
            let (bits, row) = masks[i];
            let differ = model[at] ^ dosbox[at];
            if differ & !bits != 0 {
                diffs.push(format!(
                    "+{i:#x}: model {:02X} DOSBox {:02X}",
                    model[at], dosbox[at]
                ));
            } else if differ != 0 {
                used.extend(row);
            }
        }
        if !diffs.is_empty() {
            bad.push(format!(
                "{name} record {} ({}): {}",
                step.record,
                step.op,
                diffs.join(", ")
            ));
        }
    }
    (used, bad)
}

#[test]
fn the_model_matches_the_stored_dosbox_results() {
    let mut bad = Vec::new();
    let mut used = Vec::new();
    let all = scripts();
    assert!(all.len() >= 6, "fixtures/bios/ holds {} scripts", all.len());
    for (name, bytes) in &all {
        let script = Script::parse(bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
        let dosbox = std::fs::read(fixtures().join(format!("{name}.dosbox.bin")))
            .unwrap_or_else(|e| panic!("{name}.dosbox.bin: {e}"));
        let (rows, diffs) = compare(name, &script, &dosbox);
        used.extend(rows);
        bad.extend(diffs);
    }
    used.sort_by_key(|r| *r as u8);
    used.dedup();
    eprintln!("documented differences seen: {used:?}");
    assert!(
        bad.is_empty(),
        "{} undocumented differences:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

fn installed(program: &str) -> bool {
    Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {program}"))
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn dosbox_today_gives_the_stored_results() {
    let missing: Vec<&str> = ["dosbox", "nasm"]
        .into_iter()
        .filter(|p| !installed(p))
        .collect();
    if !missing.is_empty() {
        if std::env::var_os("VESARAY_REQUIRE_DOSBOX").is_some_and(|v| v == "1") {
            panic!("{missing:?} not installed (VESARAY_REQUIRE_DOSBOX=1)");
        }
        eprintln!("skipped: {missing:?} not installed");
        return;
    }
    let dir = tempfile_dir();
    let mut args = Vec::new();
    let all = scripts();
    for (name, _) in &all {
        args.push(fixtures().join(format!("{name}.bin")));
        args.push(dir.join(format!("{name}.dosbox.bin")));
    }
    let runner = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/dos/run-dosbox.sh");
    let out = Command::new(&runner).args(&args).output().unwrap();
    assert!(
        out.status.success(),
        "run-dosbox.sh failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut bad = Vec::new();
    for (name, bytes) in &all {
        let script = Script::parse(bytes).unwrap();
        let fresh = std::fs::read(dir.join(format!("{name}.dosbox.bin"))).unwrap();
        let stored = std::fs::read(fixtures().join(format!("{name}.dosbox.bin"))).unwrap();
        if fresh.len() != stored.len() {
            bad.push(format!(
                "{name}: {} bytes, stored {}",
                fresh.len(),
                stored.len()
            ));
            continue;
        }
        for step in script.steps() {
            // 3DAh's timing bits change from run to run (row 18).
            let timing = if step.op == (Op::InByte { port: 0x3DA }) {
                0x09
            } else {
                0
            };
            for at in step.range.clone() {
                if (fresh[at] ^ stored[at]) & !timing != 0 {
                    bad.push(format!(
                        "{name} record {} ({}): {:02X}, stored {:02X}",
                        step.record, step.op, fresh[at], stored[at]
                    ));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "DOSBox's results differ from fixtures/bios/:\n{}",
        bad.join("\n")
    );
    // VBESCRPT rejects what Script::parse rejects, naming the record, and
    // leaves no result.
    let bad = dir.join("bad.bin");
    let mut bytes = Script {
        ops: vec![Op::InByte { port: 0x3C8 }; 2],
    }
    .to_bytes();
    bytes[24] = 9;
    std::fs::write(&bad, &bytes).unwrap();
    assert_eq!(
        Script::parse(&bytes).unwrap_err().to_string(),
        "record 3: unknown op 9"
    );
    let result = dir.join("bad.result");
    let out = Command::new(&runner)
        .arg(&bad)
        .arg(&result)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("VBESCRPT: record 3: unknown op"), "{err}");
    assert!(!result.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A fresh scratch directory.
fn tempfile_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vesaray-bios-conformance-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
