//! BIOS scripts: a small binary program of BIOS calls, port accesses and
//! memory accesses that runs the same way on the card model
//! ([`Script::run`]), on DOSBox and on a real PC with a VESA BIOS
//! (`tools/dos/vbescrpt.asm`), so that their results can be compared byte
//! for byte. `docs/bios-script.md` documents the same format.
//!
//! # Format
//!
//! A script is a sequence of 12-byte records, all fields little-endian:
//!
//! ```text
//! op: u8, flags: u8, a: u16, b: u16, c: u16, d: u16, e: u16
//! ```
//!
//! A record with op 0 ends the script; bytes after it are ignored. A
//! script that ends before such a record, a record shorter than 12 bytes,
//! an unknown op and flags other than those below are errors, named by
//! the record's number (the first record is 1).
//!
//! | op | what | flags | result |
//! |---|---|---|---|
//! | 0 | end of the script | ignored | none |
//! | 1 | INT 10h with AX=a, BX=b, CX=c, DX=d, ES:DI = a 4096-byte buffer zero-filled before the call, DI = e (added to the buffer's start) | 0, 1 or 2 | AX, BX, CX, DX after the call (4 x u16); then with flags 1 the first 256 bytes of the buffer, with flags 2 the first 512 |
//! | 2 | `out a, al` with the low byte of b | 0 | none |
//! | 3 | `in al, a` | 0 | 1 byte |
//! | 4 | `out a, ax` with b (the low byte to port a, the high byte to a+1) | 0 | none |
//! | 5 | byte write: segment a, offset b, the low byte of c | 0 | none |
//! | 6 | byte read: segment a, offset b | 0 | 1 byte |
//! | 7 | fill: c byte writes of the low byte of d from a:b (`rep stosb`; the offset wraps at 64 KiB) | 0 | none |
//! | 8 | sum: c byte reads from a:b, in order (`lodsb`; the offset wraps) | 0 | the sum as u32 |
//!
//! Fields an op does not use are ignored. The result file is the
//! concatenation of the records' results, in order. "The buffer" is the
//! 4096 bytes at ES:0000 (the dump starts there, not at ES:DI, so that a
//! block written at DI = e shows where it landed); its segment is the
//! runner's choice ([`BUFFER_SEGMENT`] on the model), so a script cannot
//! address it by segment.
//!
//! ```
//! use vesaray::vesa::script::{Op, Script};
//! use vesaray::vesa::{CardConfig, Machine};
//!
//! let script = Script {
//!     ops: vec![
//!         Op::Int10 { ax: 0x4F02, bx: 0x101, cx: 0, dx: 0, di: 0, dump: 0 },
//!         Op::WriteByte { segment: 0xA000, offset: 5, value: 0x77 },
//!         Op::ReadByte { segment: 0xA000, offset: 5 },
//!     ],
//! };
//! let bytes = script.to_bytes();
//! assert_eq!(Script::parse(&bytes).unwrap(), script);
//! let mut pc = Machine::new(CardConfig::default());
//! // AX=004Fh, BX, CX, DX as passed; then the byte read back.
//! assert_eq!(script.run(&mut pc), [0x4F, 0, 1, 1, 0, 0, 0, 0, 0x77]);
//! ```

use std::fmt;
use std::ops::Range;

use super::bios::{Machine, Regs};

/// Bytes in one record.
pub const RECORD_BYTES: usize = 12;

/// Bytes of the INT 10h buffer at ES:0000.
pub const BUFFER_BYTES: usize = 4096;

/// The segment of the INT 10h buffer on the card model (conventional
/// memory, away from everything the BIOS uses).
pub const BUFFER_SEGMENT: u16 = 0x2000;

/// One operation of a script.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    /// Op 1: INT 10h with these registers and ES:DI in the buffer.
    Int10 {
        /// AX (a).
        ax: u16,
        /// BX (b).
        bx: u16,
        /// CX (c).
        cx: u16,
        /// DX (d).
        dx: u16,
        /// DI (e): the offset in the buffer ES:DI points to.
        di: u16,
        /// The flags: 0 no dump, 1 the first 256 bytes of the buffer, 2
        /// the first 512.
        dump: u8,
    },
    /// Op 2: `out port, al`.
    OutByte {
        /// Port (a).
        port: u16,
        /// Value (low byte of b).
        value: u8,
    },
    /// Op 3: `in al, port`.
    InByte {
        /// Port (a).
        port: u16,
    },
    /// Op 4: `out port, ax`.
    OutWord {
        /// Port (a).
        port: u16,
        /// Value (b).
        value: u16,
    },
    /// Op 5: a byte write to memory.
    WriteByte {
        /// Segment (a).
        segment: u16,
        /// Offset (b).
        offset: u16,
        /// Value (low byte of c).
        value: u8,
    },
    /// Op 6: a byte read of memory.
    ReadByte {
        /// Segment (a).
        segment: u16,
        /// Offset (b).
        offset: u16,
    },
    /// Op 7: `rep stosb`.
    Fill {
        /// Segment (a).
        segment: u16,
        /// First offset (b).
        offset: u16,
        /// Number of bytes (c).
        count: u16,
        /// Value (low byte of d).
        value: u8,
    },
    /// Op 8: the sum of `count` byte reads.
    Sum {
        /// Segment (a).
        segment: u16,
        /// First offset (b).
        offset: u16,
        /// Number of bytes (c).
        count: u16,
    },
}

/// Why a script cannot be read. Records are numbered from 1.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ScriptError {
    /// The data ends inside a record.
    #[error("record {record}: truncated ({bytes} of 12 bytes)")]
    Truncated {
        /// The record's number.
        record: usize,
        /// The bytes present.
        bytes: usize,
    },
    /// An op other than 0-8.
    #[error("record {record}: unknown op {op}")]
    UnknownOp {
        /// The record's number.
        record: usize,
        /// The op byte.
        op: u8,
    },
    /// Flags the op does not take.
    #[error("record {record}: flags {flags} not allowed for op {op} (op 1 takes 0, 1 or 2, the others 0)")]
    BadFlags {
        /// The record's number.
        record: usize,
        /// The op byte.
        op: u8,
        /// The flags byte.
        flags: u8,
    },
    /// The data ends without a record with op 0.
    #[error("record {record}: the script ends without an end record (op 0)")]
    NoEnd {
        /// The number the missing end record would have.
        record: usize,
    },
}

fn le(bytes: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([bytes[at], bytes[at + 1]])
}

impl Op {
    /// The op number of the record.
    pub fn code(&self) -> u8 {
        match self {
            Op::Int10 { .. } => 1,
            Op::OutByte { .. } => 2,
            Op::InByte { .. } => 3,
            Op::OutWord { .. } => 4,
            Op::WriteByte { .. } => 5,
            Op::ReadByte { .. } => 6,
            Op::Fill { .. } => 7,
            Op::Sum { .. } => 8,
        }
    }

    /// Bytes of this op's result.
    pub fn result_len(&self) -> usize {
        match self {
            Op::Int10 { dump, .. } => 8 + dump_len(*dump),
            Op::InByte { .. } | Op::ReadByte { .. } => 1,
            Op::Sum { .. } => 4,
            _ => 0,
        }
    }

    /// The op of one record (not op 0), or why not; `record` numbers it
    /// in the error.
    pub fn decode(record: usize, r: &[u8; RECORD_BYTES]) -> Result<Op, ScriptError> {
        let (op, flags) = (r[0], r[1]);
        let [a, b, c, d, e] = [2, 4, 6, 8, 10].map(|at| le(r, at));
        let allowed = if op == 1 { flags <= 2 } else { flags == 0 };
        if (1..=8).contains(&op) && !allowed {
            return Err(ScriptError::BadFlags { record, op, flags });
        }
        Ok(match op {
            1 => Op::Int10 {
                ax: a,
                bx: b,
                cx: c,
                dx: d,
                di: e,
                dump: flags,
            },
            2 => Op::OutByte {
                port: a,
                value: b as u8,
            },
            3 => Op::InByte { port: a },
            4 => Op::OutWord { port: a, value: b },
            5 => Op::WriteByte {
                segment: a,
                offset: b,
                value: c as u8,
            },
            6 => Op::ReadByte {
                segment: a,
                offset: b,
            },
            7 => Op::Fill {
                segment: a,
                offset: b,
                count: c,
                value: d as u8,
            },
            8 => Op::Sum {
                segment: a,
                offset: b,
                count: c,
            },
            _ => return Err(ScriptError::UnknownOp { record, op }),
        })
    }

    /// The flags and fields a-e of this op's record (unused fields 0).
    fn fields(&self) -> (u8, [u16; 5]) {
        match *self {
            Op::Int10 {
                ax,
                bx,
                cx,
                dx,
                di,
                dump,
            } => (dump, [ax, bx, cx, dx, di]),
            Op::OutByte { port, value } => (0, [port, value.into(), 0, 0, 0]),
            Op::InByte { port } => (0, [port, 0, 0, 0, 0]),
            Op::OutWord { port, value } => (0, [port, value, 0, 0, 0]),
            Op::WriteByte {
                segment,
                offset,
                value,
            } => (0, [segment, offset, value.into(), 0, 0]),
            Op::ReadByte { segment, offset } => (0, [segment, offset, 0, 0, 0]),
            Op::Fill {
                segment,
                offset,
                count,
                value,
            } => (0, [segment, offset, count, value.into(), 0]),
            Op::Sum {
                segment,
                offset,
                count,
            } => (0, [segment, offset, count, 0, 0]),
        }
    }

    /// The 12-byte record of this op (unused fields 0).
    pub fn encode(&self) -> [u8; RECORD_BYTES] {
        let (flags, fields) = self.fields();
        let mut r = [0u8; RECORD_BYTES];
        r[0] = self.code();
        r[1] = flags;
        for (i, f) in fields.iter().enumerate() {
            r[2 + 2 * i..4 + 2 * i].copy_from_slice(&f.to_le_bytes());
        }
        r
    }

    /// Runs this op on `machine`, appending its result to `out`: its
    /// record's fields as the table of the module's documentation says
    /// (as `tools/dos/vbescrpt.asm` reads them).
    pub fn run(&self, machine: &mut Machine, out: &mut Vec<u8>) {
        let (flags, [a, b, c, d, e]) = self.fields();
        match self {
            Op::Int10 { .. } => {
                machine.write_block(BUFFER_SEGMENT, 0, &[0; BUFFER_BYTES]);
                let mut r = Regs {
                    ax: a,
                    bx: b,
                    cx: c,
                    dx: d,
                    es: BUFFER_SEGMENT,
                    di: e,
                };
                machine.int10(&mut r);
                for v in [r.ax, r.bx, r.cx, r.dx] {
                    out.extend_from_slice(&v.to_le_bytes());
                }
                machine.read_block_into(BUFFER_SEGMENT, 0, dump_len(flags), out);
            }
            Op::OutByte { .. } => machine.out_u8(a, b as u8),
            Op::InByte { .. } => out.push(machine.in_u8(a)),
            Op::OutWord { .. } => {
                let [low, high] = b.to_le_bytes();
                machine.out_u8(a, low);
                machine.out_u8(a.wrapping_add(1), high);
            }
            Op::WriteByte { .. } => machine.write_u8(a, b, c as u8),
            Op::ReadByte { .. } => out.push(machine.read_u8(a, b)),
            Op::Fill { .. } => {
                // A piece at a time (the same writes in the same order as
                // byte by byte), so a 64 KiB fill costs a few block copies.
                let bytes = [d as u8; PIECE];
                for (offset, len) in pieces(a, b, c) {
                    machine.write_block(a, offset, &bytes[..len]);
                }
            }
            Op::Sum { .. } => {
                let mut bytes = Vec::with_capacity(PIECE);
                let mut sum = 0u32;
                for (offset, len) in pieces(a, b, c) {
                    bytes.clear();
                    machine.read_block_into(a, offset, len, &mut bytes);
                    sum += bytes.iter().map(|&v| u32::from(v)).sum::<u32>();
                }
                out.extend_from_slice(&sum.to_le_bytes());
            }
        }
    }
}

/// The largest piece of a fill or a sum: 32 KiB, so that a piece aligned
/// to it lies in one kind of memory (below A0000h, a window, the text
/// buffer at B8000h, ROM).
const PIECE: usize = 0x8000;

/// The `count` bytes from `segment:offset` on (the offset wrapping at
/// 64 KiB, as byte by byte), as (offset, length) pieces in order, none
/// crossing an offset wrap or a [`PIECE`]-aligned linear address.
fn pieces(segment: u16, offset: u16, count: u16) -> impl Iterator<Item = (u16, usize)> {
    let base = usize::from(segment) << 4;
    let mut done = 0usize;
    std::iter::from_fn(move || {
        let left = usize::from(count) - done;
        if left == 0 {
            return None;
        }
        let at = (usize::from(offset) + done) & 0xFFFF;
        let linear = (base + at) & 0xF_FFFF;
        let to_wrap = 0x10000 - at;
        let to_piece = PIECE - (linear % PIECE);
        let to_top = 0x10_0000 - linear;
        let len = left.min(to_wrap).min(to_piece).min(to_top);
        done += len;
        Some((at as u16, len))
    })
}

/// Bytes of buffer a flags value of op 1 dumps.
fn dump_len(flags: u8) -> usize {
    match flags {
        1 => 256,
        2 => 512,
        _ => 0,
    }
}

impl fmt::Display for Op {
    /// One line: the op and its operands (its record's fields), in hex.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (flags, [a, b, c, d, e]) = self.fields();
        match self {
            Op::Int10 { .. } => {
                write!(
                    f,
                    "int10 ax={a:04X} bx={b:04X} cx={c:04X} dx={d:04X} di={e:04X}"
                )?;
                match dump_len(flags) {
                    0 => Ok(()),
                    n => write!(f, " dump={n}"),
                }
            }
            Op::OutByte { .. } => write!(f, "out {a:04X} {b:02X}"),
            Op::InByte { .. } => write!(f, "in {a:04X}"),
            Op::OutWord { .. } => write!(f, "outw {a:04X} {b:04X}"),
            Op::WriteByte { .. } => write!(f, "write {a:04X}:{b:04X} {c:02X}"),
            Op::ReadByte { .. } => write!(f, "read {a:04X}:{b:04X}"),
            Op::Fill { .. } => write!(f, "fill {a:04X}:{b:04X} count={c} {d:02X}"),
            Op::Sum { .. } => write!(f, "sum {a:04X}:{b:04X} count={c}"),
        }
    }
}

/// A script: its ops, without the end record.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Script {
    /// The ops in order.
    pub ops: Vec<Op>,
}

/// One op's place in a result file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Step {
    /// The record's number (from 1).
    pub record: usize,
    /// The op.
    pub op: Op,
    /// Its bytes in the result file.
    pub range: Range<usize>,
}

impl Script {
    /// Reads a script; the error names the record.
    pub fn parse(bytes: &[u8]) -> Result<Script, ScriptError> {
        let mut ops = Vec::new();
        let mut chunks = bytes.chunks(RECORD_BYTES);
        for record in 1.. {
            let Some(chunk) = chunks.next() else {
                return Err(ScriptError::NoEnd { record });
            };
            let Ok(r) = <&[u8; RECORD_BYTES]>::try_from(chunk) else {
                return Err(ScriptError::Truncated {
                    record,
                    bytes: chunk.len(),
                });
            };
            if r[0] == 0 {
                break;
            }
            ops.push(Op::decode(record, r)?);
        }
        Ok(Script { ops })
    }

    /// The script's bytes, with the end record.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut v: Vec<u8> = self.ops.iter().flat_map(|op| op.encode()).collect();
        v.extend_from_slice(&[0; RECORD_BYTES]);
        v
    }

    /// Runs the script on `machine` and returns the result file's bytes.
    pub fn run(&self, machine: &mut Machine) -> Vec<u8> {
        let mut out = Vec::new();
        for op in &self.ops {
            op.run(machine, &mut out);
        }
        out
    }

    /// Where each op's result lies in the result file (ops without a
    /// result have an empty range).
    pub fn steps(&self) -> Vec<Step> {
        let mut at = 0;
        self.ops
            .iter()
            .enumerate()
            .map(|(i, &op)| {
                let range = at..at + op.result_len();
                at = range.end;
                Step {
                    record: i + 1,
                    op,
                    range,
                }
            })
            .collect()
    }

    /// Bytes of the result file.
    pub fn result_len(&self) -> usize {
        self.ops.iter().map(Op::result_len).sum()
    }
}

pub mod conformance;
#[cfg(test)]
mod tests;
