//! The scene file's values as the direct reader decodes them: numbers as the listing's C++ reads them, strings, arrays, and the checks of one key's value.

use super::*;

/// Sets `slot` to `value` if it is empty and there is a value.
pub(super) fn once<T>(slot: &mut Option<T>, value: Option<T>) -> bool {
    match (slot.is_none(), value) {
        (true, Some(v)) => {
            *slot = Some(v);
            true
        }
        _ => false,
    }
}

/// A number as [`Num`] reads it: an integer `toml` hands over as `i64`,
/// or a finite float.
pub(super) fn num(s: &Scalar) -> Option<Num> {
    match *s {
        Scalar::Int(i) => Some(Num(i as f64)),
        Scalar::Float(f) => Some(Num(f)),
        _ => None,
    }
}

/// The scalar `raw` as `toml` converts it (`DeInteger::to_i64`,
/// `DeFloat::to_f64`); `None` for a date, an integer beyond `i64` and a
/// float that is not finite (which [`Num`] refuses and no other field
/// takes).
pub(super) fn decode_scalar<'s>(raw: Raw<'s>, errors: &mut dyn ErrorSink) -> Option<Scalar<'s>> {
    let mut text = Cow::Borrowed("");
    Some(match raw.decode_scalar(&mut text, errors) {
        ScalarKind::String => Scalar::Str(text),
        ScalarKind::Boolean(b) => Scalar::Bool(b),
        ScalarKind::DateTime => return None,
        ScalarKind::Float => {
            let f: f64 = text.parse().ok()?;
            if !f.is_finite() {
                return None;
            }
            Scalar::Float(f)
        }
        ScalarKind::Integer(radix) => Scalar::Int(i64::from_str_radix(&text, radix.value()).ok()?),
    })
}

/// The number an unquoted scalar written in the plainest way is, as
/// [`decode_scalar`] gives it: an optional sign, the digits of the
/// integer part without a leading zero (`0` alone may be), and optionally
/// a point and one or more digits. Every such text is a TOML decimal
/// integer (`dec-int`) or float (`dec-int frac`), which `toml_parser`
/// decodes to itself (there is no underscore to drop), so its value is
/// `i64::from_str_radix(text, 10)` (which `text.parse::<i64>()` is) or
/// `text.parse::<f64>()` as on `decode_scalar`'s path; `None` for any
/// other text (an exponent, an underscore, a radix prefix, `inf`, a date
/// ...), which is left to `toml_parser`, and for an integer beyond `i64`
/// or a float that is not finite (refused on that path too). Most scalars
/// of a scene are such numbers, and this is about ten times cheaper than
/// the general decoder.
pub(super) fn plain_number<'s>(text: &str) -> Option<Scalar<'s>> {
    let bytes = text.as_bytes();
    let unsigned = match bytes.first()? {
        b'+' | b'-' => &bytes[1..],
        _ => bytes,
    };
    let int_len = unsigned
        .iter()
        .position(|b| !b.is_ascii_digit())
        .unwrap_or(unsigned.len());
    let (int, rest) = unsigned.split_at(int_len);
    if int.is_empty() || (int[0] == b'0' && int.len() > 1) {
        return None;
    }
    match rest {
        [] => Some(Scalar::Int(text.parse().ok()?)),
        [b'.', frac @ ..] if !frac.is_empty() && frac.iter().all(u8::is_ascii_digit) => {
            let f: f64 = text.parse().ok()?;
            f.is_finite().then_some(Scalar::Float(f))
        }
        _ => None,
    }
}

impl Value<'_, '_> {
    pub(super) fn span(&self) -> Range<usize> {
        match self {
            Value::Scalar(span, _) | Value::Array(span, _) => span.clone(),
        }
    }

    pub(super) fn scalar(&self) -> Option<&Scalar<'_>> {
        match self {
            Value::Scalar(_, s) => Some(s),
            Value::Array(..) => None,
        }
    }

    pub(super) fn triple(&self) -> Option<Triple> {
        match self {
            Value::Array(span, items) if items.len() == 3 => {
                let n = |k: usize| num(&items[k].1);
                Some(Spanned::new(span.clone(), [n(0)?, n(1)?, n(2)?]))
            }
            _ => None,
        }
    }

    pub(super) fn num(&self) -> Option<Num> {
        num(self.scalar()?)
    }

    pub(super) fn spanned_num(&self) -> Option<Spanned<Num>> {
        Some(Spanned::new(self.span(), self.num()?))
    }

    pub(super) fn int(&self) -> Option<Spanned<i64>> {
        match self.scalar()? {
            Scalar::Int(i) => Some(Spanned::new(self.span(), *i)),
            _ => None,
        }
    }

    pub(super) fn bool(&self) -> Option<bool> {
        match self.scalar()? {
            Scalar::Bool(b) => Some(*b),
            _ => None,
        }
    }

    pub(super) fn string(&self) -> Option<Spanned<String>> {
        match self.scalar()? {
            Scalar::Str(s) => Some(Spanned::new(self.span(), s.to_string())),
            _ => None,
        }
    }

    pub(super) fn strings(&self) -> Option<Spanned<Vec<Spanned<String>>>> {
        let Value::Array(span, items) = self else {
            return None;
        };
        let strings = items
            .iter()
            .map(|(at, s)| match s {
                Scalar::Str(s) => Some(Spanned::new(at.clone(), s.to_string())),
                _ => None,
            })
            .collect::<Option<Vec<_>>>()?;
        Some(Spanned::new(span.clone(), strings))
    }
}
