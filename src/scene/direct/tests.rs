//! Tests of `direct`.

use super::*;

/// A scalar with its float's bits, so that `-0.0` is not `0.0`.
fn bits(s: &Scalar) -> (u8, String, i64, u64, bool) {
    match s {
        Scalar::Str(t) => (0, t.to_string(), 0, 0, false),
        Scalar::Int(i) => (1, String::new(), *i, 0, false),
        Scalar::Float(f) => (2, String::new(), 0, f.to_bits(), false),
        Scalar::Bool(b) => (3, String::new(), 0, 0, *b),
    }
}

/// `plain_number(text)`, checked against `toml_parser`'s decoding.
fn same_as_decoder(text: &str) -> bool {
    let Some(plain) = plain_number(text) else {
        return false;
    };
    let raw = Raw::new_unchecked(text, None, Span::new_unchecked(0, text.len()));
    let mut reported = None;
    let decoded = decode_scalar(raw, &mut |e: ParseError| reported = Some(e));
    assert!(reported.is_none(), "{text}: {reported:?}");
    assert_eq!(bits(&plain), bits(&decoded.expect(text)), "{text}");
    true
}

#[test]
fn plain_numbers_are_what_the_decoder_gives() {
    for text in [
        "0",
        "-0",
        "+0",
        "7",
        "-150",
        "0x101",
        "1_000",
        "0.0",
        "-0.0",
        "+0.5",
        "259.9358875569594",
        "9223372036854775807",
        "-9223372036854775808",
        "1e3",
        "01",
        "00.5",
        "1.",
        ".5",
        "-",
        "",
        "1.5.5",
        "1979-05-27",
        "inf",
        "nan",
        "1.0e-3",
    ] {
        same_as_decoder(text);
    }
    assert!(same_as_decoder("-150"));
    assert!(same_as_decoder("259.9358875569594"));
    assert!(!same_as_decoder("9223372036854775808"));
    assert!(!same_as_decoder("01"));
    assert!(!same_as_decoder("1e3"));
    // Every short text of number characters.
    let alphabet = b"0123456789+-._eE";
    let mut rng = fastrand::Rng::with_seed(15);
    let mut plain = 0;
    for _ in 0..200_000 {
        let len = rng.usize(1..24);
        let text: String = (0..len)
            .map(|_| {
                // Digits most of the time, so that numbers are common.
                let k = if rng.u8(0..4) == 0 {
                    rng.usize(0..alphabet.len())
                } else {
                    rng.usize(0..10)
                };
                alphabet[k] as char
            })
            .collect();
        if same_as_decoder(&text) {
            plain += 1;
        }
    }
    assert!(plain > 10_000, "{plain}");
}
