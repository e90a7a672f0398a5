//! The recording format as its documentation (src/live/record.rs) states it,
//! written down again here so the fuzzer can build and take apart
//! recordings without the reader it is testing: a header, then records of
//! a tag byte and a payload, little-endian.

use std::ops::Range;

/// Magic and version 1.
pub const MAGIC_AND_VERSION: [u8; 10] = *b"VESAREC\x1a\x01\x00";
/// Bytes before the first record.
pub const HEADER_LEN: usize = 18;
/// Counters in a cost record.
pub const COST_FIELDS: usize = 14;

/// Record tags.
pub mod tag {
    pub const SET_MODE: u8 = 0x01;
    pub const BLACK: u8 = 0x02;
    pub const BW: u8 = 0x03;
    pub const COLOR: u8 = 0x04;
    pub const ACTIVATE: u8 = 0x05;
    pub const ROW: u8 = 0x06;
    pub const BEEP: u8 = 0x07;
    pub const WAIT: u8 = 0x08;
    pub const SHOW: u8 = 0x09;
    pub const CLOSE: u8 = 0x0A;
    pub const COST: u8 = 0x0B;
    pub const END: u8 = 0xFF;
}

/// Builds a recording record by record.
pub struct Writer(pub Vec<u8>);

impl Writer {
    /// The header of a card with `vram_kib` of memory and `gran_kib`
    /// window granularity.
    pub fn new(vram_kib: u32, gran_kib: u32) -> Writer {
        let mut v = MAGIC_AND_VERSION.to_vec();
        v.extend_from_slice(&vram_kib.to_le_bytes());
        v.extend_from_slice(&gran_kib.to_le_bytes());
        Writer(v)
    }
    fn tag(&mut self, t: u8) -> &mut Self {
        self.0.push(t);
        self
    }
    pub fn set_mode(&mut self, mode: u16, w: u16, h: u16) -> &mut Self {
        self.tag(tag::SET_MODE);
        for v in [mode, w, h] {
            self.0.extend_from_slice(&v.to_le_bytes());
        }
        self
    }
    pub fn simple(&mut self, t: u8) -> &mut Self {
        self.tag(t)
    }
    pub fn color(&mut self, i: u8, r: i32, g: i32, b: i32) -> &mut Self {
        self.0.extend_from_slice(&[tag::COLOR, i]);
        for v in [r, g, b] {
            self.0.extend_from_slice(&v.to_le_bytes());
        }
        self
    }
    pub fn row(&mut self, x: u16, y: u16, bytes: &[u8]) -> &mut Self {
        self.tag(tag::ROW);
        self.0.extend_from_slice(&x.to_le_bytes());
        self.0.extend_from_slice(&y.to_le_bytes());
        self.0
            .extend_from_slice(&(bytes.len() as u32).to_le_bytes());
        self.0.extend_from_slice(bytes);
        self
    }
    pub fn cost(&mut self, fields: [u64; COST_FIELDS]) -> &mut Self {
        self.0.extend_from_slice(&[tag::COST, COST_FIELDS as u8]);
        for v in fields {
            self.0.extend_from_slice(&v.to_le_bytes());
        }
        self
    }
    pub fn end(&mut self, colors: u32) -> Vec<u8> {
        self.tag(tag::END);
        self.0.extend_from_slice(&colors.to_le_bytes());
        std::mem::take(&mut self.0)
    }
}

/// The records of a well-formed recording: tag and byte range (tag
/// included). Stops at the first thing it cannot read.
pub fn records(bytes: &[u8]) -> Vec<(u8, Range<usize>)> {
    let mut out = Vec::new();
    let mut at = HEADER_LEN;
    let u32_at = |i: usize| {
        bytes
            .get(i..i + 4)
            .map(|b| u32::from_le_bytes(b.try_into().unwrap()) as usize)
    };
    while at < bytes.len() {
        let t = bytes[at];
        let len = match t {
            tag::SET_MODE => 7,
            tag::BLACK
            | tag::BW
            | tag::ACTIVATE
            | tag::BEEP
            | tag::WAIT
            | tag::SHOW
            | tag::CLOSE => 1,
            tag::COLOR => 14,
            tag::ROW => match u32_at(at + 5) {
                Some(n) => 9 + n,
                None => break,
            },
            tag::COST => match bytes.get(at + 1) {
                Some(&n) => 2 + 8 * n as usize,
                None => break,
            },
            tag::END => 5,
            _ => break,
        };
        if at + len > bytes.len() {
            break;
        }
        out.push((t, at..at + len));
        at += len;
        if t == tag::END {
            break;
        }
    }
    out
}

/// Small recordings made from the format's description: a colour run, a
/// grey-scale interactive run on a small card, and a run in the largest
/// mode that crosses window banks.
pub fn synthetic() -> Vec<(&'static str, Vec<u8>)> {
    let ramp: Vec<u8> = (0..640u32).map(|i| (i % 256) as u8).collect();
    let mut cost = [0u64; COST_FIELDS];
    for (i, c) in cost.iter_mut().enumerate() {
        *c = 1000 * (i as u64 + 1);
    }
    let mut a = Writer::new(2048, 64);
    a.set_mode(0x101, 640, 480)
        .simple(tag::BLACK)
        .simple(tag::ACTIVATE);
    for i in 0..8u8 {
        a.color(i, i as i32 * 8, 63 - i as i32 * 8, 32);
    }
    a.simple(tag::ACTIVATE);
    for y in [0u16, 1, 239, 479] {
        a.cost(cost).row(0, y, &ramp);
    }
    let colour = a.simple(tag::BEEP).simple(tag::CLOSE).end(8);

    let mut b = Writer::new(512, 4);
    b.set_mode(0x100, 640, 400)
        .simple(tag::BW)
        .simple(tag::ACTIVATE);
    for y in [0u16, 200, 399] {
        b.cost(cost).row(0, y, &ramp);
    }
    let grey = b
        .simple(tag::BEEP)
        .simple(tag::WAIT)
        .simple(tag::SHOW)
        .simple(tag::WAIT)
        .simple(tag::CLOSE)
        .end(1);

    let wide: Vec<u8> = (0..1280u32).map(|i| (i / 5) as u8).collect();
    let mut c = Writer::new(4096, 16);
    c.set_mode(0x107, 1280, 1024).simple(tag::BLACK);
    c.color(255, 63, 63, 63).simple(tag::ACTIVATE);
    for y in [0u16, 51, 52, 512, 1023] {
        c.row(0, y, &wide);
    }
    let big = c.simple(tag::CLOSE).end(1);
    vec![
        ("colour.rec", colour),
        ("grey.rec", grey),
        ("0x107.rec", big),
    ]
}
