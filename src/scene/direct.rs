//! The scene file read straight from `toml_parser`'s events into the
//! schema's structs (`file`), in one pass: no document tree, no serde.
//!
//! `toml::from_str` lexes the file, parses the tokens into a vector of
//! events, builds a tree of tables from the events and then deserialises
//! the schema from the tree: about 200 instructions per byte of a long
//! scene. Here the same lexer, parser and scalar decoders of
//! `toml_parser` (the crate `toml` is built on) run, and the events go
//! straight into the schema's fields.
//!
//! Only plain files are read this way: simple keys (no dotted keys), the
//! headers `[render]`, `[[light]]` and `[[object]]`, values that are
//! scalars or arrays of scalars. Anything else (an inline table, a nested
//! array, a date, an unknown or repeated key, a value of the wrong type,
//! any error `toml_parser` reports) gives `None`, and the caller reads the
//! file with `toml` itself, which then gives the scene or the error with
//! its position. For a file read here, `toml` gives the same
//! [`FileScene`], spans included: a key is the same key however it is
//! quoted (a quoted key is decoded by `toml_parser`'s own decoder, a bare
//! key is its text), a scalar is decoded by `toml_parser` too (but for
//! the plainest numbers, [`plain_number`]) and converted as `toml`'s
//! deserializer converts it for the field's type, comments and newlines
//! are validated as `toml` validates them, and what a file of this shape
//! means (each `[[x]]` header
//! appends a table to the array `x`, `[render]` defines the table
//! `render` once, keys after a header belong to its table) has no other
//! reading.

use std::borrow::Cow;
use std::ops::Range;

use toml_parser::decoder::{Encoding, ScalarKind};
use toml_parser::parser::EventReceiver;
use toml_parser::{ErrorSink, ParseError, Raw, Source, Span};

use super::pieces::header_line_from;
use super::*;
mod values;
use values::*;

/// Which part of a scene file a text is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Part {
    /// The whole file, or its start up to an `[[object]]` header line.
    Head,
    /// From an `[[object]]` header line on: nothing but objects.
    Objects,
}

/// What a text read directly holds.
pub(super) struct DirectRead {
    /// `camera`, `ambient`, `render`, the lights (only in a [`Part::Head`]).
    pub(super) head: Option<FileScene>,
    /// The objects, `None` without any `[[object]]` header.
    pub(super) objects: Option<Vec<Spanned<FileObject>>>,
}

/// Reads `src`, a [`Part`] of a scene file that begins at byte `base` of
/// the file (spans are the file's), straight into the schema; `None`
/// when the text is not plain (see the module's comment) or not a
/// scene's part: a head without `camera` or `ambient`, objects after
/// anything but an `[[object]]` header.
///
/// The text is lexed and parsed in chunks of about [`CHUNK`] bytes, each
/// ending before a line `[[object]]` ([`header_line_from`]), through one
/// token buffer: a whole part's tokens take about 7 bytes per byte of
/// text, and a buffer that size costs a page fault for every 4 KiB it
/// touches, where the chunk's buffer stays in the cache. The chunks mean
/// what the whole text means, as the pieces of [`super::pieces`] do: a
/// chunk read without an error ends between two expressions, so the
/// line after it is a real `[[object]]` header in the whole text too
/// (its tokens are the whole text's: no token crosses the end of a
/// chunk that lexes and parses cleanly), and the events of the chunks
/// one after the other are the whole text's events.
///
/// `objects`: room for this many objects in the list made (the caller's
/// count of headers, so that the list does not grow by copies).
pub(super) fn read_direct(
    src: &str,
    base: usize,
    part: Part,
    objects: usize,
) -> Option<DirectRead> {
    let mut reader = Reader::new(Source::new(""), base, part);
    reader.objects_room = objects;
    let mut tokens = Vec::with_capacity(CHUNK_TOKENS);
    let mut start = 0;
    loop {
        let end = header_line_from(src, start + CHUNK).unwrap_or(src.len());
        let source = Source::new(&src[start..end]);
        tokens.clear();
        tokens.extend(source.lex());
        reader.source = source;
        reader.base = base + start;
        let mut reported = false;
        let mut errors = |_: ParseError| reported = true;
        toml_parser::parser::parse_document(&tokens, &mut reader, &mut errors);
        if reported || !reader.between_expressions() {
            return None;
        }
        if end == src.len() {
            return reader.finish();
        }
        start = end;
    }
}

/// The length of text [`read_direct`] lexes at a time, at least.
pub(super) const CHUNK: usize = 8 * 1024;

/// The token buffer's first capacity: a chunk's tokens, with room for a
/// long object after [`CHUNK`] (about one token per 3.5 bytes of a scene).
const CHUNK_TOKENS: usize = 2 * CHUNK / 3;

/// The table the keys being read go to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Table {
    Root,
    Render,
    Light,
    Object,
}

/// A decoded scalar, as `toml` would hand it to a visitor.
#[derive(Debug)]
enum Scalar<'s> {
    Str(Cow<'s, str>),
    Int(i64),
    Float(f64),
    Bool(bool),
}

/// The elements of an array, each with its span.
type Elements<'s> = Vec<(Range<usize>, Scalar<'s>)>;

/// A value: a scalar, or an array of scalars; with its span.
enum Value<'a, 's> {
    Scalar(Range<usize>, Scalar<'s>),
    Array(Range<usize>, &'a [(Range<usize>, Scalar<'s>)]),
}

/// A `[[light]]` table being read.
#[derive(Default)]
struct LightFields {
    position: Option<Triple>,
    color: Option<Triple>,
}

/// An `[[object]]` table being read.
#[derive(Default)]
struct ObjectFields {
    kind: Option<Spanned<String>>,
    center: Option<Triple>,
    radius: Option<Spanned<Num>>,
    normal: Option<Triple>,
    d: Option<Spanned<Num>>,
    color: Option<Triple>,
    rd: Option<Num>,
    rs: Option<Num>,
    rr: Option<Num>,
    max_ref: Option<Spanned<i64>>,
    make_shadow: Option<bool>,
}

/// A table header being read: `[[...]]` or `[...]`, where it starts, its key.
struct Header<'s> {
    array: bool,
    start: usize,
    key: Option<Cow<'s, str>>,
}

/// The event receiver: the schema's fields filled as the events come.
struct Reader<'s> {
    source: Source<'s>,
    base: usize,
    part: Part,
    /// False from the first event that is not plain on.
    plain: bool,
    table: Table,
    header: Option<Header<'s>>,
    /// The key of the key-value pair being read.
    key: Option<Cow<'s, str>>,
    /// Where the array being read starts.
    array: Option<usize>,
    /// Its elements so far (one buffer for all arrays).
    elements: Elements<'s>,
    camera: Option<Triple>,
    ambient: Option<Triple>,
    render: Option<FileRender>,
    lights: Vec<Spanned<FileLight>>,
    objects: Option<Vec<Spanned<FileObject>>>,
    /// The capacity `objects` is made with.
    objects_room: usize,
    /// The `[[light]]` or `[[object]]` table being read, with its header's span.
    light: Option<(Range<usize>, LightFields)>,
    object: Option<(Range<usize>, ObjectFields)>,
}

impl<'s> Reader<'s> {
    fn new(source: Source<'s>, base: usize, part: Part) -> Self {
        Reader {
            source,
            base,
            part,
            plain: true,
            table: Table::Root,
            header: None,
            key: None,
            array: None,
            elements: Vec::new(),
            camera: None,
            ambient: None,
            render: None,
            lights: Vec::new(),
            objects: None,
            objects_room: 0,
            light: None,
            object: None,
        }
    }

    /// `span` as the file's byte range.
    fn range(&self, span: Span) -> Range<usize> {
        self.base + span.start()..self.base + span.end()
    }

    /// The raw text of a key or scalar event.
    fn raw(&self, span: Span, encoding: Option<Encoding>) -> Option<Raw<'s>> {
        let text = self.source.input().get(span.start()..span.end())?;
        Some(Raw::new_unchecked(text, encoding, span))
    }

    fn decode_key(
        &self,
        span: Span,
        encoding: Option<Encoding>,
        errors: &mut dyn ErrorSink,
    ) -> Option<Cow<'s, str>> {
        let raw = self.raw(span, encoding)?;
        if encoding.is_none() {
            // A bare key is its text if it is a valid one; the schema's
            // names all are, so any other text is a key the schema does
            // not have (or an error), and not plain either way.
            return Some(Cow::Borrowed(raw.as_str()));
        }
        let mut key = Cow::Borrowed("");
        raw.decode_key(&mut key, errors);
        Some(key)
    }

    /// The scalar (see [`decode_scalar`]): a plain number straight from
    /// its text ([`plain_number`]), anything else through `toml_parser`.
    fn decode_scalar(
        &self,
        span: Span,
        encoding: Option<Encoding>,
        errors: &mut dyn ErrorSink,
    ) -> Option<Scalar<'s>> {
        let raw = self.raw(span, encoding)?;
        match encoding {
            None => plain_number(raw.as_str()).or_else(|| decode_scalar(raw, errors)),
            Some(_) => decode_scalar(raw, errors),
        }
    }

    /// Ends the `[[light]]` or `[[object]]` table being read.
    fn end_table(&mut self) {
        if let Some((span, l)) = self.light.take() {
            match (l.position, l.color) {
                (Some(position), Some(color)) => self
                    .lights
                    .push(Spanned::new(span, FileLight { position, color })),
                _ => self.plain = false,
            }
        }
        if let Some((span, o)) = self.object.take() {
            let (Some(kind), Some(color)) = (o.kind, o.color) else {
                self.plain = false;
                return;
            };
            let object = FileObject {
                kind,
                center: o.center,
                radius: o.radius,
                normal: o.normal,
                d: o.d,
                color,
                rd: o.rd,
                rs: o.rs,
                rr: o.rr,
                max_ref: o.max_ref,
                make_shadow: o.make_shadow,
            };
            let room = self.objects_room;
            self.objects
                .get_or_insert_with(|| Vec::with_capacity(room))
                .push(Spanned::new(span, object));
        }
    }

    fn open_header(&mut self, span: Span, array: bool) {
        if self.key.is_some() || self.array.is_some() || self.header.is_some() {
            self.plain = false;
            return;
        }
        self.end_table();
        self.header = Some(Header {
            array,
            start: span.start(),
            key: None,
        });
    }

    fn close_header(&mut self, span: Span) {
        let Some(Header { array, start, key }) = self.header.take() else {
            self.plain = false;
            return;
        };
        let span = self.range(Span::new_unchecked(start, span.end()));
        match (array, key.as_deref(), self.part) {
            (false, Some("render"), Part::Head) if self.render.is_none() => {
                self.render = Some(FileRender::default());
                self.table = Table::Render;
            }
            (true, Some("light"), Part::Head) => {
                self.light = Some((span, LightFields::default()));
                self.table = Table::Light;
            }
            (true, Some("object"), _) => {
                self.object = Some((span, ObjectFields::default()));
                self.table = Table::Object;
            }
            _ => self.plain = false,
        }
    }

    /// Gives the key-value pair's value to its field.
    fn value(&mut self, value: Value<'_, 's>) {
        let Some(key) = self.key.take() else {
            self.plain = false;
            return;
        };
        let v = &value;
        let set = match self.table {
            Table::Root if self.part == Part::Head => match &*key {
                "camera" => once(&mut self.camera, v.triple()),
                "ambient" => once(&mut self.ambient, v.triple()),
                _ => false,
            },
            Table::Root => false,
            Table::Render => {
                let Some(r) = self.render.as_mut() else {
                    self.plain = false;
                    return;
                };
                match &*key {
                    "mode" => once(
                        &mut r.mode,
                        v.int()
                            .map(|m| Spanned::new(m.span(), ModeValue::Int(*m.get_ref()))),
                    ),
                    "bw" => once(&mut r.bw, v.bool()),
                    "spread" => once(&mut r.spread, v.int()),
                    "search" => once(&mut r.search, v.int()),
                    "features" => once(&mut r.features, v.strings()),
                    "palette_size" => once(&mut r.palette_size, v.int()),
                    "visibility" => once(&mut r.visibility, v.int()),
                    _ => false,
                }
            }
            Table::Light => {
                let Some((_, l)) = self.light.as_mut() else {
                    self.plain = false;
                    return;
                };
                match &*key {
                    "position" => once(&mut l.position, v.triple()),
                    "color" => once(&mut l.color, v.triple()),
                    _ => false,
                }
            }
            Table::Object => {
                let Some((_, o)) = self.object.as_mut() else {
                    self.plain = false;
                    return;
                };
                match &*key {
                    "kind" => once(&mut o.kind, v.string()),
                    "center" => once(&mut o.center, v.triple()),
                    "radius" => once(&mut o.radius, v.spanned_num()),
                    "normal" => once(&mut o.normal, v.triple()),
                    "d" => once(&mut o.d, v.spanned_num()),
                    "color" => once(&mut o.color, v.triple()),
                    "rd" => once(&mut o.rd, v.num()),
                    "rs" => once(&mut o.rs, v.num()),
                    "rr" => once(&mut o.rr, v.num()),
                    "max_ref" => once(&mut o.max_ref, v.int()),
                    "make_shadow" => once(&mut o.make_shadow, v.bool()),
                    _ => false,
                }
            }
        };
        if !set {
            self.plain = false;
        }
    }

    /// Whether everything so far was plain and nothing (a header, a
    /// key-value pair, an array) is left open.
    fn between_expressions(&self) -> bool {
        self.plain && self.header.is_none() && self.key.is_none() && self.array.is_none()
    }

    /// The parts read, if everything was plain and the text is the part
    /// it should be.
    fn finish(mut self) -> Option<DirectRead> {
        if !self.between_expressions() {
            return None;
        }
        self.end_table();
        if !self.plain {
            return None;
        }
        let head = match self.part {
            Part::Head => Some(FileScene {
                camera: self.camera?,
                ambient: self.ambient?,
                render: self.render,
                light: self.lights,
                object: None,
                object_more: Vec::new(),
            }),
            Part::Objects => None,
        };
        Some(DirectRead {
            head,
            objects: self.objects,
        })
    }
}

impl EventReceiver for Reader<'_> {
    fn std_table_open(&mut self, span: Span, _: &mut dyn ErrorSink) {
        if self.plain {
            self.open_header(span, false);
        }
    }
    fn std_table_close(&mut self, span: Span, _: &mut dyn ErrorSink) {
        if self.plain {
            self.close_header(span);
        }
    }
    fn array_table_open(&mut self, span: Span, _: &mut dyn ErrorSink) {
        if self.plain {
            self.open_header(span, true);
        }
    }
    fn array_table_close(&mut self, span: Span, _: &mut dyn ErrorSink) {
        if self.plain {
            self.close_header(span);
        }
    }
    fn inline_table_open(&mut self, _: Span, _: &mut dyn ErrorSink) -> bool {
        self.plain = false;
        false
    }
    fn array_open(&mut self, span: Span, _: &mut dyn ErrorSink) -> bool {
        if !self.plain || self.array.is_some() || self.key.is_none() {
            self.plain = false;
            return false;
        }
        self.array = Some(span.start());
        true
    }
    fn array_close(&mut self, span: Span, _: &mut dyn ErrorSink) {
        if !self.plain {
            return;
        }
        match self.array.take() {
            Some(start) => {
                let span = self.range(Span::new_unchecked(start, span.end()));
                let mut elements = std::mem::take(&mut self.elements);
                self.value(Value::Array(span, &elements));
                elements.clear();
                self.elements = elements;
            }
            None => self.plain = false,
        }
    }
    fn simple_key(&mut self, span: Span, encoding: Option<Encoding>, errors: &mut dyn ErrorSink) {
        if !self.plain {
            return;
        }
        let key = self.decode_key(span, encoding, errors);
        match &mut self.header {
            Some(Header { key: k @ None, .. }) => *k = key,
            None if self.key.is_none() && self.array.is_none() && key.is_some() => self.key = key,
            _ => self.plain = false,
        }
    }
    fn key_sep(&mut self, _: Span, _: &mut dyn ErrorSink) {
        // A dotted key.
        self.plain = false;
    }
    fn scalar(&mut self, span: Span, encoding: Option<Encoding>, errors: &mut dyn ErrorSink) {
        if !self.plain {
            return;
        }
        let Some(scalar) = self.decode_scalar(span, encoding, errors) else {
            self.plain = false;
            return;
        };
        let range = self.range(span);
        match self.array {
            Some(_) => self.elements.push((range, scalar)),
            None => self.value(Value::Scalar(range, scalar)),
        }
    }
    // Comments and newlines are validated as `toml`'s `ValidateWhitespace`
    // receiver does (whitespace needs nothing).
    fn comment(&mut self, span: Span, errors: &mut dyn ErrorSink) {
        match self.raw(span, None) {
            Some(raw) => raw.decode_comment(errors),
            None => self.plain = false,
        }
    }
    fn newline(&mut self, span: Span, errors: &mut dyn ErrorSink) {
        match self.raw(span, None) {
            Some(raw) => raw.decode_newline(errors),
            None => self.plain = false,
        }
    }
    fn error(&mut self, _: Span, _: &mut dyn ErrorSink) {
        self.plain = false;
    }
}

#[cfg(test)]
mod tests;
