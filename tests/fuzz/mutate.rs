//! Mutations of scene files and recordings, drawn from a seeded
//! generator: each gives the damaged bytes, the category it belongs to
//! and whether the result is input every reader must refuse.

use fastrand::Rng;

use crate::recording::{records, tag, COST_FIELDS, HEADER_LEN};

/// One mutated input.
#[derive(Debug, Clone)]
pub struct Mutation {
    /// The category (a row of the report's table).
    pub category: &'static str,
    /// What was done, for failure messages.
    pub what: String,
    /// The mutated bytes.
    pub bytes: Vec<u8>,
    /// The input is bad whatever the rest of the file says (not UTF-8, a
    /// recording without its end record, a record the format rules
    /// out...): it must be refused.
    pub must_reject: bool,
}

/// The scene mutation categories, in the order of the report.
pub const SCENE_CATEGORIES: [&str; 9] = [
    "scene: byte flip",
    "scene: truncation",
    "scene: duplicated line",
    "scene: deleted line",
    "scene: huge/special number",
    "scene: long string",
    "scene: control character",
    "scene: invalid UTF-8",
    "scene: far/huge/tiny object added",
];

/// Coordinates and sizes for an added object: far, huge, tiny, at the
/// edge of f32.
const EXTREMES: &[&str] = &[
    "320", "1800", "-150", "1e9", "-1e9", "1e20", "1e30", "3.4e38", "-3.4e38", "1e-30", "1e-45",
    "0", "-0.0", "1e39", "1e300",
];

/// Numbers at and past every limit a scene's values meet: f32 and f64
/// range, subnormals, negative zero, the integer widths, TOML's other
/// notations and near-misses of its grammar.
pub const SPECIAL_NUMBERS: &[&str] = &[
    "1e39",
    "-1e39",
    "-0",
    "-0.0",
    "+0",
    "nan",
    "-nan",
    "+nan",
    "inf",
    "-inf",
    "+inf",
    "1e-45",
    "-1e-45",
    "1.4e-45",
    "4.9e-324",
    "1e-400",
    "2147483648",
    "2147483647",
    "-2147483648",
    "-2147483649",
    "4294967296",
    "65535",
    "65536",
    "-1",
    "-9223372036854775808",
    "9223372036854775807",
    "9223372036854775808",
    "-9223372036854775809",
    "18446744073709551616",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e309",
    "1e400",
    "3.4028235e38",
    "3.4028236e38",
    "340282366920938463463374607431768211456",
    "0x7fffffff",
    "0xffffffffffffffff",
    "0x10000",
    "0o777",
    "0b1",
    "1_000",
    "1__0",
    "0",
    "0.0",
    "1e",
    ".5",
    "5.",
    "00",
    "0x",
    "1e+",
    "1000",
    "1001",
    "0.1",
    "-1e-300",
    "123456789012345678901234567890",
];

const CONTROLS: &[&str] = &[
    "\0", "\x01", "\x07", "\x08", "\t", "\x0b", "\x0c", "\r", "\x1b", "\x1b[31m", "\x7f", "\u{85}",
    "\u{9b}", "\u{2028}", "\u{feff}", "\r\n", "\n\n",
];

/// TOML escapes that decode to control characters inside a basic string.
const ESCAPES: &[&str] = &[
    "\\n",
    "\\r",
    "\\t",
    "\\b",
    "\\f",
    "\\u0000",
    "\\u001b",
    "\\u001b[31m",
    "\\u007f",
    "\\u009b",
    "\\u2028",
    "\\U0000001B",
];

const BAD_UTF8: &[&[u8]] = &[
    b"\xff",
    b"\xfe",
    b"\x80",
    b"\xc0\x80",
    b"\xc3",
    b"\xe2\x82",
    b"\xed\xa0\x80",
    b"\xf4\x90\x80\x80",
    b"\xf8\x88\x80\x80\x80",
    b"\xef\xbb",
];

fn lines(bytes: &[u8]) -> Vec<Vec<u8>> {
    bytes
        .split_inclusive(|&b| b == b'\n')
        .map(<[u8]>::to_vec)
        .collect()
}

/// Byte ranges of the number literals of a scene file.
fn numbers(src: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut i = 0;
    let mut in_comment = false;
    while i < src.len() {
        let c = src[i];
        if c == b'\n' {
            in_comment = false;
        }
        if c == b'#' {
            in_comment = true;
        }
        let starts = !in_comment
            && (c.is_ascii_digit()
                || ((c == b'-' || c == b'+') && src.get(i + 1).is_some_and(u8::is_ascii_digit)))
            && (i == 0 || !(src[i - 1].is_ascii_alphanumeric() || src[i - 1] == b'_'));
        if starts {
            let s = i;
            i += 1;
            while i < src.len()
                && matches!(src[i], b'0'..=b'9' | b'a'..=b'f' | b'A'..=b'F' | b'x' | b'o' | b'.' | b'_' | b'+' | b'-')
            {
                i += 1;
            }
            out.push(s..i);
        } else {
            i += 1;
        }
    }
    out
}

/// Byte ranges of the contents of the basic strings (`"..."`) of a file.
fn strings(src: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < src.len() {
        if src[i] == b'"' {
            if let Some(len) = src[i + 1..].iter().position(|&b| b == b'"' || b == b'\n') {
                if src[i + 1 + len] == b'"' {
                    out.push(i + 1..i + 1 + len);
                }
                i += len + 2;
                continue;
            }
        }
        i += 1;
    }
    out
}

fn splice(base: &[u8], at: std::ops::Range<usize>, with: &[u8]) -> Vec<u8> {
    let mut v = base[..at.start].to_vec();
    v.extend_from_slice(with);
    v.extend_from_slice(&base[at.end..]);
    v
}

/// Damages byte `i` of `v` (one bit flipped, or any other value) and
/// says how.
fn flip(rng: &mut Rng, v: &mut [u8], i: usize) -> String {
    let old = v[i];
    v[i] = if rng.bool() {
        old ^ (1 << rng.u8(0..8))
    } else {
        rng.u8(..)
    };
    format!("byte {i} {old:02x}->{:02x}", v[i])
}

fn long_text(rng: &mut Rng) -> String {
    let len = *rng.choice(&[61usize, 200, 1000, 10_000, 100_000]).unwrap();
    match rng.u8(0..4) {
        0 => "a".repeat(len),
        1 => "é".repeat(len),
        2 => (0..len).map(|_| rng.alphanumeric()).collect(),
        _ => "sphere".repeat(len / 6 + 1),
    }
}

/// A mutation of scene file `base` in one of [`SCENE_CATEGORIES`].
pub fn scene(rng: &mut Rng, base: &[u8]) -> Mutation {
    let category = SCENE_CATEGORIES[rng.usize(..SCENE_CATEGORIES.len())];
    let (bytes, what) = match category {
        "scene: byte flip" => {
            let mut v = base.to_vec();
            let n = rng.usize(1..=4);
            let mut what = Vec::new();
            for _ in 0..n {
                let i = rng.usize(..v.len());
                what.push(flip(rng, &mut v, i));
            }
            (v, what.join(", "))
        }
        "scene: truncation" => {
            let at = if rng.bool() {
                rng.usize(..base.len())
            } else {
                let ends: Vec<usize> = base
                    .iter()
                    .enumerate()
                    .filter(|(_, &b)| b == b'\n')
                    .map(|(i, _)| i + 1)
                    .collect();
                ends[rng.usize(..ends.len())].min(base.len() - 1)
            };
            (base[..at].to_vec(), format!("cut at byte {at}"))
        }
        "scene: duplicated line" => {
            let mut ls = lines(base);
            let n = rng.usize(1..=3);
            let mut what = Vec::new();
            for _ in 0..n {
                let i = rng.usize(..ls.len());
                let line = ls[i].clone();
                let to = if rng.bool() {
                    i + 1
                } else {
                    rng.usize(..=ls.len())
                };
                ls.insert(to, line);
                what.push(format!("line {} copied to {}", i + 1, to + 1));
            }
            (ls.concat(), what.join(", "))
        }
        "scene: deleted line" => {
            let mut ls = lines(base);
            let n = rng.usize(1..=3);
            let mut what = Vec::new();
            for _ in 0..n.min(ls.len()) {
                let i = rng.usize(..ls.len());
                ls.remove(i);
                what.push(format!("line {} deleted", i + 1));
            }
            (ls.concat(), what.join(", "))
        }
        "scene: huge/special number" => {
            let nums = numbers(base);
            let mut v = base.to_vec();
            let mut what = Vec::new();
            // Right to left, so earlier ranges stay valid.
            let mut picked: Vec<_> = (0..rng.usize(1..=3))
                .map(|_| nums[rng.usize(..nums.len())].clone())
                .collect();
            picked.sort_by_key(|r| std::cmp::Reverse(r.start));
            picked.dedup();
            for r in picked {
                let n = *rng.choice(SPECIAL_NUMBERS).unwrap();
                what.push(format!("{} -> {n}", String::from_utf8_lossy(&v[r.clone()])));
                v = splice(&v, r, n.as_bytes());
            }
            (v, what.join(", "))
        }
        "scene: long string" => {
            let text = long_text(rng);
            let strs = strings(base);
            match rng.u8(0..4) {
                0 if !strs.is_empty() => {
                    let r = strs[rng.usize(..strs.len())].clone();
                    (
                        splice(base, r, text.as_bytes()),
                        format!("a string value -> {} chars", text.chars().count()),
                    )
                }
                1 => {
                    let key: String = text.chars().filter(char::is_ascii_alphanumeric).collect();
                    let key = if key.is_empty() {
                        "k".repeat(text.len())
                    } else {
                        key
                    };
                    let at = line_start(rng, base);
                    (
                        splice(base, at..at, format!("{key} = 1\n").as_bytes()),
                        format!("a {}-char key", key.len()),
                    )
                }
                2 => {
                    let at = line_start(rng, base);
                    let line = format!("\"{}\" = \"{text}\"\n", text.replace('"', ""));
                    (
                        splice(base, at..at, line.as_bytes()),
                        "a long quoted key and value".into(),
                    )
                }
                _ => {
                    let nums = numbers(base);
                    let r = nums[rng.usize(..nums.len())].clone();
                    let digits: String = "9".repeat(text.len().min(20_000));
                    (
                        splice(base, r, digits.as_bytes()),
                        format!("a {}-digit number", digits.len()),
                    )
                }
            }
        }
        "scene: control character" => {
            let strs = strings(base);
            if rng.bool() && !strs.is_empty() {
                let r = strs[rng.usize(..strs.len())].clone();
                let at = rng.usize(r.start..=r.end);
                let s = if rng.bool() {
                    *rng.choice(ESCAPES).unwrap()
                } else {
                    *rng.choice(CONTROLS).unwrap()
                };
                (
                    splice(base, at..at, s.as_bytes()),
                    format!("{s:?} inside a string at byte {at}"),
                )
            } else {
                let at = rng.usize(..=base.len());
                let s = *rng.choice(CONTROLS).unwrap();
                (
                    splice(base, at..at, s.as_bytes()),
                    format!("{s:?} at byte {at}"),
                )
            }
        }
        "scene: far/huge/tiny object added" => {
            let plane = rng.u8(0..4) == 0;
            let mut e = || *rng.choice(EXTREMES).unwrap();
            let block = if plane {
                format!(
                    "\n[[object]]\nkind = \"plane\"\nnormal = [{}, {}, {}]\nd = {}\ncolor = [200, 200, 200]\nrr = 0.9\nmax_ref = 1\n",
                    e(), e(), e(), e()
                )
            } else {
                format!(
                    "\n[[object]]\nkind = \"sphere\"\ncenter = [{}, {}, {}]\nradius = {}\ncolor = [200, 200, 200]\nrs = 0.6\nrr = 0.5\nmax_ref = 1\n",
                    e(), e(), e(), e()
                )
            };
            let mut v = base.to_vec();
            v.extend_from_slice(block.as_bytes());
            let what = block
                .lines()
                .filter(|l| {
                    l.contains('[') && l.contains(',')
                        || l.starts_with("radius")
                        || l.starts_with("d ")
                })
                .collect::<Vec<_>>()
                .join("; ");
            (v, what)
        }
        _ => {
            let s = *rng.choice(BAD_UTF8).unwrap();
            let strs = strings(base);
            let at = if rng.bool() && !strs.is_empty() {
                strs[rng.usize(..strs.len())].start
            } else {
                rng.usize(..=base.len())
            };
            let end = if rng.bool() {
                at
            } else {
                (at + 1).min(base.len())
            };
            (splice(base, at..end, s), format!("{s:02x?} at byte {at}"))
        }
    };
    let must_reject = std::str::from_utf8(&bytes).is_err();
    Mutation {
        category,
        what,
        bytes,
        must_reject,
    }
}

fn line_start(rng: &mut Rng, base: &[u8]) -> usize {
    let starts: Vec<usize> = std::iter::once(0)
        .chain(
            base.iter()
                .enumerate()
                .filter(|(_, &b)| b == b'\n')
                .map(|(i, _)| i + 1),
        )
        .filter(|&i| i <= base.len())
        .collect();
    starts[rng.usize(..starts.len())]
}

/// The recording mutation categories, in the order of the report.
pub const RECORDING_CATEGORIES: [&str; 9] = [
    "rec: byte flip",
    "rec: truncation",
    "rec: mode record (zero/huge size)",
    "rec: cost record (u64::MAX, count)",
    "rec: bad tag",
    "rec: row record fields",
    "rec: palette record fields",
    "rec: records deleted/duplicated",
    "rec: header fields",
];

fn put(v: &mut [u8], at: usize, bytes: &[u8]) {
    v[at..at + bytes.len()].copy_from_slice(bytes);
}

fn pick(
    rng: &mut Rng,
    recs: &[(u8, std::ops::Range<usize>)],
    t: u8,
) -> Option<std::ops::Range<usize>> {
    let of: Vec<_> = recs
        .iter()
        .filter(|(x, _)| *x == t)
        .map(|(_, r)| r.clone())
        .collect();
    (!of.is_empty()).then(|| of[rng.usize(..of.len())].clone())
}

/// A mutation of well-formed recording `base` in one of
/// [`RECORDING_CATEGORIES`].
pub fn recording(rng: &mut Rng, base: &[u8]) -> Mutation {
    let recs = records(base);
    assert!(
        recs.last()
            .is_some_and(|(t, r)| *t == tag::END && r.end == base.len()),
        "a base recording must be well-formed"
    );
    let category = RECORDING_CATEGORIES[rng.usize(..RECORDING_CATEGORIES.len())];
    let mut v = base.to_vec();
    let mut must_reject = false;
    let what = match category {
        "rec: byte flip" => {
            let n = rng.usize(1..=4);
            let mut what = Vec::new();
            for _ in 0..n {
                // Half of the flips in the first records, where the
                // structure is, not in the pixel bytes.
                let i = if rng.bool() {
                    rng.usize(..v.len().min(200))
                } else {
                    rng.usize(..v.len())
                };
                what.push(flip(rng, &mut v, i));
            }
            what.join(", ")
        }
        "rec: truncation" => {
            let at = if rng.bool() {
                rng.usize(..v.len())
            } else {
                recs[rng.usize(..recs.len())].1.start + rng.usize(0..3)
            }
            .min(v.len() - 1);
            v.truncate(at);
            must_reject = true;
            format!("cut at byte {at}")
        }
        "rec: mode record (zero/huge size)" => {
            let r = pick(rng, &recs, tag::SET_MODE).expect("a mode record");
            let field = rng.usize(0..3);
            let value: u16 = match rng.u8(0..4) {
                0 => 0,
                1 => u16::MAX,
                2 => rng.u16(..),
                _ => *rng
                    .choice(&[1u16, 23831, 0x100, 0x107, 0x4101, 0x8101, 0x13])
                    .unwrap(),
            };
            // A screen of width or height zero is impossible.
            must_reject = field > 0 && value == 0;
            put(&mut v, r.start + 1 + 2 * field, &value.to_le_bytes());
            format!(
                "mode record at byte {}: {} = {value}",
                r.start,
                ["mode", "width", "height"][field]
            )
        }
        "rec: cost record (u64::MAX, count)" => {
            let Some(r) = pick(rng, &recs, tag::COST) else {
                // No cost records: add one of u64::MAX before the first row.
                let row = pick(rng, &recs, tag::ROW).expect("a row");
                let mut cost = vec![tag::COST, COST_FIELDS as u8];
                for _ in 0..COST_FIELDS {
                    cost.extend_from_slice(&u64::MAX.to_le_bytes());
                }
                v = splice(base, row.start..row.start, &cost);
                return Mutation {
                    category,
                    what: format!("a u64::MAX cost record inserted at byte {}", row.start),
                    bytes: v,
                    must_reject: true,
                };
            };
            if rng.u8(0..4) == 0 {
                let n = *rng.choice(&[0u8, 1, 13, 15, 255]).unwrap();
                v[r.start + 1] = n;
                must_reject = true;
                format!("cost record at byte {} says {n} counters", r.start)
            } else {
                let field = rng.usize(..COST_FIELDS);
                let value = match rng.u8(0..3) {
                    0 => u64::MAX,
                    1 => 1 << rng.u32(32..64),
                    _ => rng.u64(..),
                };
                must_reject = value == u64::MAX;
                put(&mut v, r.start + 2 + 8 * field, &value.to_le_bytes());
                format!("cost record at byte {}: counter {field} = {value}", r.start)
            }
        }
        "rec: bad tag" => {
            let (_, r) = recs[rng.usize(..recs.len())].clone();
            let t = loop {
                let t = rng.u8(..);
                if t == 0 || (0x0E..0xFF).contains(&t) {
                    break t;
                }
            };
            v[r.start] = t;
            must_reject = true;
            format!("tag at byte {} -> {t:02X}h", r.start)
        }
        "rec: row record fields" => {
            let r = pick(rng, &recs, tag::ROW).expect("a row");
            match rng.u8(0..4) {
                0 => {
                    let any = rng.u16(..);
                    let x: u16 = *rng.choice(&[u16::MAX, 639, 640, 1279, 1280, any]).unwrap();
                    put(&mut v, r.start + 1, &x.to_le_bytes());
                    format!("row at byte {}: x = {x}", r.start)
                }
                1 => {
                    let any = rng.u16(..);
                    let y: u16 = *rng.choice(&[u16::MAX, 399, 400, 480, 1024, any]).unwrap();
                    put(&mut v, r.start + 3, &y.to_le_bytes());
                    format!("row at byte {}: y = {y}", r.start)
                }
                2 => {
                    let n = *rng.choice(&[u32::MAX, 1 << 31, 1 << 24]).unwrap();
                    put(&mut v, r.start + 5, &n.to_le_bytes());
                    must_reject = true;
                    format!("row at byte {}: count = {n} (past the end)", r.start)
                }
                _ => {
                    // A longer row than any screen: 64 KiB of pixels.
                    let len = *rng.choice(&[0usize, 1, 1281, 65_536]).unwrap();
                    let x = u16::from_le_bytes([v[r.start + 1], v[r.start + 2]]);
                    let y = u16::from_le_bytes([v[r.start + 3], v[r.start + 4]]);
                    let mut row = vec![tag::ROW];
                    row.extend_from_slice(&x.to_le_bytes());
                    row.extend_from_slice(&y.to_le_bytes());
                    row.extend_from_slice(&(len as u32).to_le_bytes());
                    row.extend((0..len).map(|i| i as u8));
                    v = splice(base, r.clone(), &row);
                    format!("row at byte {}: {len} pixels", r.start)
                }
            }
        }
        "rec: palette record fields" => match pick(rng, &recs, tag::COLOR) {
            Some(r) => {
                let extremes = [i32::MIN, i32::MAX, -1, 63, 64, 255, 256, rng.i32(..)];
                let field = rng.usize(0..4);
                if field == 0 {
                    v[r.start + 1] = rng.u8(..);
                } else {
                    put(
                        &mut v,
                        r.start + 2 + 4 * (field - 1),
                        &rng.choice(extremes).unwrap().to_le_bytes(),
                    );
                }
                format!("colour record at byte {}: field {field}", r.start)
            }
            None => {
                // Palette records in plenty: 256 colours with extreme values.
                let at = recs[0].1.end;
                let mut ins = Vec::new();
                for i in 0..=255u8 {
                    ins.extend_from_slice(&[tag::COLOR, i]);
                    for _ in 0..3 {
                        ins.extend_from_slice(&rng.i32(..).to_le_bytes());
                    }
                }
                ins.push(tag::ACTIVATE);
                v = splice(base, at..at, &ins);
                format!("256 random colours inserted at byte {at}")
            }
        },
        "rec: records deleted/duplicated" => {
            let i = rng.usize(..recs.len());
            let (t, r) = recs[i].clone();
            match rng.u8(0..4) {
                0 => {
                    v = splice(base, r.clone(), &[]);
                    must_reject = t == tag::END;
                    format!("record {t:02X}h at byte {} deleted", r.start)
                }
                1 => {
                    v = splice(base, r.start..r.start, &base[r.clone()]);
                    must_reject = t == tag::END;
                    format!("record {t:02X}h at byte {} duplicated", r.start)
                }
                2 => {
                    let j = rng.usize(..recs.len());
                    let (a, b) = if i < j { (i, j) } else { (j, i) };
                    let (ra, rb) = (recs[a].1.clone(), recs[b].1.clone());
                    if a != b {
                        let mut w = base[..ra.start].to_vec();
                        w.extend_from_slice(&base[rb.clone()]);
                        w.extend_from_slice(&base[ra.end..rb.start]);
                        w.extend_from_slice(&base[ra.clone()]);
                        w.extend_from_slice(&base[rb.end..]);
                        v = w;
                    }
                    must_reject = a != b && recs[b].0 == tag::END;
                    format!("records at bytes {} and {} swapped", ra.start, rb.start)
                }
                _ => {
                    let extra: Vec<u8> = match rng.u8(0..3) {
                        0 => base[recs[0].1.clone()].to_vec(),
                        1 => vec![0],
                        _ => base[base.len() - 5..].to_vec(),
                    };
                    v.extend_from_slice(&extra);
                    must_reject = true;
                    format!("{} bytes after the end record", extra.len())
                }
            }
        }
        _ => {
            let field = rng.u8(0..4);
            match field {
                0 => {
                    let i = rng.usize(..8);
                    v[i] ^= 1 << rng.u8(0..8);
                    must_reject = true;
                    format!("magic byte {i} flipped")
                }
                1 => {
                    let ver = *rng.choice(&[0u16, 2, 256, u16::MAX]).unwrap();
                    put(&mut v, 8, &ver.to_le_bytes());
                    must_reject = true;
                    format!("version {ver}")
                }
                _ => {
                    let any = rng.u32(..);
                    let value = *rng
                        .choice(&[
                            0u32,
                            1,
                            3,
                            4,
                            16,
                            32,
                            64,
                            128,
                            192,
                            256,
                            320,
                            512,
                            1024,
                            4096,
                            4160,
                            u32::MAX,
                            any,
                        ])
                        .unwrap();
                    let (at, name) = if field == 2 {
                        (10, "video memory KiB")
                    } else {
                        (14, "granularity KiB")
                    };
                    put(&mut v, at, &value.to_le_bytes());
                    let vram = u32::from_le_bytes(v[10..14].try_into().unwrap());
                    let gran = u32::from_le_bytes(v[14..18].try_into().unwrap());
                    must_reject = !((256..=4096).contains(&vram)
                        && vram % 64 == 0
                        && [4, 16, 32, 64].contains(&gran));
                    format!("{name} = {value}")
                }
            }
        }
    };
    debug_assert!(v.len() >= HEADER_LEN || must_reject);
    Mutation {
        category,
        what,
        bytes: v,
        must_reject,
    }
}
