//! The scene file's TOML schema, as serde reads it (numbers, triples, tables).

use super::*;

/// A number: a TOML integer or float, read as `f64`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Num(pub(super) f64);

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl de::Visitor<'_> for V {
            type Value = Num;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Num, E> {
                if v.is_finite() {
                    Ok(Num(v))
                } else {
                    Err(E::custom(format!("{v} is not a finite number")))
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// The `mode` key: a TOML integer (`0x101`, `257`) or a string as the
/// VESA documents write mode numbers (`"101h"`); its text in the file is
/// what is read ([`super::parse_ray_mode`]).
#[derive(Debug, Clone)]
pub(super) enum ModeValue {
    /// An integer, by its value.
    Int(i64),
    /// A string.
    Text,
}

impl<'de> Deserialize<'de> for ModeValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl de::Visitor<'_> for V {
            type Value = ModeValue;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a mode number (0x101, or a string such as \"101h\")")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ModeValue, E> {
                Ok(ModeValue::Int(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<ModeValue, E> {
                Ok(ModeValue::Int(i64::try_from(v).unwrap_or(i64::MAX)))
            }
            fn visit_str<E: de::Error>(self, _: &str) -> Result<ModeValue, E> {
                Ok(ModeValue::Text)
            }
        }
        d.deserialize_any(V)
    }
}

/// Three numbers (a point, a direction, a colour) and where they stand.
pub(super) type Triple = Spanned<[Num; 3]>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileScene {
    pub(super) camera: Triple,
    pub(super) ambient: Triple,
    #[serde(default)]
    pub(super) render: Option<FileRender>,
    #[serde(default)]
    pub(super) light: Vec<Spanned<FileLight>>,
    /// `None` when the file has no `object` key at all.
    #[serde(default)]
    pub(super) object: Option<Vec<Spanned<FileObject>>>,
    /// The objects after `object`'s: those of a long file's second piece
    /// ([`super::pieces`]), kept apart rather than copied onto the first
    /// piece's; empty otherwise.
    #[serde(skip)]
    pub(super) object_more: Vec<Spanned<FileObject>>,
}

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileRender {
    pub(super) mode: Option<Spanned<ModeValue>>,
    pub(super) bw: Option<bool>,
    pub(super) spread: Option<Spanned<i64>>,
    pub(super) search: Option<Spanned<i64>>,
    pub(super) features: Option<Spanned<Vec<Spanned<String>>>>,
    pub(super) palette_size: Option<Spanned<i64>>,
    pub(super) visibility: Option<Spanned<i64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileLight {
    pub(super) position: Triple,
    pub(super) color: Triple,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileObject {
    pub(super) kind: Spanned<String>,
    pub(super) center: Option<Triple>,
    pub(super) radius: Option<Spanned<Num>>,
    pub(super) normal: Option<Triple>,
    pub(super) d: Option<Spanned<Num>>,
    pub(super) color: Triple,
    pub(super) rd: Option<Num>,
    pub(super) rs: Option<Num>,
    pub(super) rr: Option<Num>,
    pub(super) max_ref: Option<Spanned<i64>>,
    pub(super) make_shadow: Option<bool>,
}

pub(super) fn triple(t: &Triple) -> [f64; 3] {
    let v = t.get_ref();
    [v[0].0, v[1].0, v[2].0]
}
