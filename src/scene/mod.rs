//! Holds: the scene model, its TOML schema (`file`), the direct reader of plain files (`direct`),
//! the parallel piece reader (`pieces`), [`mod@quote`].
//! May use: [`crate::ray`] for the types a scene becomes (`World`, `Color`, `RayTrace`'s [`RenderSettings`]), [`crate::vesa`]'s mode table (a mode number is checked as it is read), [`crate::input`]; nothing else.
//!
//! Scene files (TOML, DESIGN section 7) and the built-in Figure 1 scene.
//!
//! A scene holds what RAY1.CPP's `main` passes to the `Scene`, `AddLight`,
//! `Sphere`, `Plane` constructors and to `RayTrace`. Numbers are kept as
//! read (`f64`) and rounded once to the tracer's float type by
//! [`Scene::world`], as C++ converts its double literals.

pub mod quote;

use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::de::{self, Deserializer};
use serde::Deserialize;
use toml::Spanned;

use crate::input::{read_at_most, InputError};
use crate::ray::real::Real;
use crate::ray::trace::{Color, Features, Light, Object, Shape, World, MAX_LIGHT};
use crate::scene::quote::{quote, quote_path, sanitize};
use crate::vesa::mode_number::{parse_mode_number, ModeNumberError};
use crate::vesa::VesaMode;

/// `RayTrace`'s arguments, the port's own (a scene file names them).
pub use crate::ray::raytrace::RenderSettings;

mod direct;
mod file;
mod pieces;
use file::*;
use pieces::*;

/// The geometry of an object as read: the tracer's [`Shape`] with the
/// file's numbers (`double`s), before they pass through `Coord`.
pub type ShapeDesc = Shape<f64>;

/// One object as read: shape and the constructor's material arguments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectDesc {
    /// Sphere or plane.
    pub shape: ShapeDesc,
    /// Colour.
    pub color: [f64; 3],
    /// `rd` (default 0.9).
    pub rd: f64,
    /// `rs` (default 0).
    pub rs: f64,
    /// `rr` (default 0).
    pub rr: f64,
    /// `maxref` (default 0).
    pub max_ref: i32,
    /// `makeshadow` (default true).
    pub make_shadow: bool,
}

/// One light as read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightDesc {
    /// Position.
    pub position: [f64; 3],
    /// Colour.
    pub color: [f64; 3],
}

/// A whole scene: what RAY1.CPP's `main` sets up.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Camera position.
    pub camera: [f64; 3],
    /// Ambient colour.
    pub ambient: [f64; 3],
    /// Lights, at most 10.
    pub lights: Vec<LightDesc>,
    /// Objects in declaration order.
    pub objects: Vec<ObjectDesc>,
    /// `RayTrace`'s arguments.
    pub render: RenderSettings,
}

/// The largest `max_ref` a scene may ask for: every level is one
/// recursive call of `Scene::Ray`, and far deeper recursion would exhaust
/// the stack (the original's too) long before a pixel changed.
pub const MAX_REF_LIMIT: i32 = 1000;

/// The largest scene file read, in bytes: 64 MiB (a scene of 10,000
/// spheres is about 1 MB). A larger file, or a device that never ends
/// (`/dev/zero`), is refused once this much has been read.
pub const MAX_SCENE_BYTES: u64 = 64 * 1024 * 1024;

/// An error in a scene file: where and what.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{}: cannot read scene file: {message}", quote_path(path))]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        message: String,
    },
    /// The file is larger than [`MAX_SCENE_BYTES`].
    #[error("{}: the scene file is larger than {} MiB, the limit of a scene file", quote_path(path), limit >> 20)]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The limit in bytes ([`MAX_SCENE_BYTES`]).
        limit: u64,
    },
    /// The file is not a valid scene; `line` and `column` are 1-based.
    #[error("{file}:{line}:{column}: {message}")]
    Invalid {
        /// The file name as given.
        file: String,
        /// Line of the error.
        line: usize,
        /// Column of the error.
        column: usize,
        /// What was wrong.
        message: String,
    },
}

/// Why a mode number is not one RAY draws in (for scene keys and
/// command-line options alike).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ModeError {
    /// A VESA mode of the table, but a 16-colour one.
    #[error("mode {0:#x} is a 16-colour mode; RAY draws only in the 256-colour modes 0x100, 0x101, 0x103, 0x105, 0x107")]
    SixteenColors(i64),
    /// Not a mode of the table.
    #[error("mode {0:#x} is not a VESA mode 0x100-0x107 (RAY draws in 0x100, 0x101, 0x103, 0x105, 0x107)")]
    NotVesa(i64),
    /// Not a mode number as [`parse_mode_number`] reads them.
    #[error(transparent)]
    Number(#[from] ModeNumberError),
}

/// The mode `text` names (`0x101`, `101h`, `257`), one of RAY's
/// 256-colour modes: the parser of `--mode` and of the file's `mode`.
pub fn parse_ray_mode(text: &str) -> Result<u16, ModeError> {
    let mode = parse_mode_number(text)?;
    check_mode(i64::from(mode.number))
}

/// The file's `mode` (`text`, as the file writes it): a TOML integer
/// (`0x101`, `257`) or string (`"101h"`) read by [`parse_ray_mode`]; an
/// integer written in another of TOML's notations (`0o401`) by its value.
fn file_mode(value: &ModeValue, text: &str) -> Result<u16, ModeError> {
    let unquoted = text.trim().trim_matches(['"', '\'']);
    match (parse_ray_mode(unquoted), value) {
        (Err(ModeError::Number(ModeNumberError::NotANumber(_))), ModeValue::Int(v)) => {
            check_mode(*v)
        }
        (result, _) => result,
    }
}

/// `mode` as the number of one of RAY's 256-colour modes.
pub fn check_mode(mode: i64) -> Result<u16, ModeError> {
    match u16::try_from(mode).ok().and_then(VesaMode::find) {
        Some(m) if m.number as i64 == mode => {
            if m.colors() == 256 {
                Ok(m.number)
            } else {
                Err(ModeError::SixteenColors(mode))
            }
        }
        _ => Err(ModeError::NotVesa(mode)),
    }
}

/// A name in a feature list that is not one of RAY.H's switches.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown feature `{}`, expected diffuse, specular, shadow or reflections", quote(.0))]
pub struct FeatureError(pub String);

/// Parses a feature list (`diffuse`, `specular`, `shadow`, `reflections`;
/// `all` and `none` as shorthands).
pub fn parse_features<'a>(
    names: impl IntoIterator<Item = &'a str>,
) -> Result<Features, FeatureError> {
    let mut f = Features::empty();
    for name in names {
        let name = name.trim();
        match name {
            "" | "none" => continue,
            "all" => {
                f = Features::all();
                continue;
            }
            _ => {}
        }
        f |= Features::from_feature_name(name).ok_or_else(|| FeatureError(name.to_string()))?;
    }
    Ok(f)
}

/// The error at byte range `span` (the start of the file without one) of
/// `src`, which `file` names.
fn invalid(src: &str, file: &str, span: Option<Range<usize>>, message: String) -> SceneError {
    let (line, column) = line_column(src, span.map_or(0, |s| s.start));
    SceneError::Invalid {
        file: file.to_string(),
        line,
        column,
        message,
    }
}

/// The error of a file `bytes` that is not UTF-8 (as `error` says):
/// at the line and column of the first bad byte.
fn not_utf8(bytes: &[u8], error: std::str::Utf8Error, file: &str) -> SceneError {
    let at = error.valid_up_to();
    let valid = String::from_utf8_lossy(&bytes[..at]);
    let message = match error.error_len() {
        Some(_) => format!(
            "the file is not UTF-8 text (byte {at}, 0x{:02X}, is not part of a UTF-8 character)",
            bytes[at]
        ),
        None => format!("the file is not UTF-8 text (it ends inside a character, at byte {at})"),
    };
    invalid(&valid, file, Some(at..at), message)
}

impl Scene {
    /// The scene of Listing Two (RAY1.CPP), Figure 1 of the article:
    /// `RayTrace(VESA_640x480x256, 640, 480, 0, NULL, 7, 3)`.
    pub fn figure1() -> Scene {
        let material = |color: [f64; 3], shape| ObjectDesc {
            shape,
            color,
            rd: 0.9,
            rs: 0.9,
            rr: 0.9,
            max_ref: 1,
            make_shadow: true,
        };
        let sphere = |x, y, z, r| ShapeDesc::Sphere {
            center: [x, y, z],
            radius: r,
        };
        Scene {
            camera: [320.0, -150.0, 240.0],
            ambient: [40.0, 40.0, 40.0],
            lights: vec![LightDesc {
                position: [700.0, -400.0, 800.0],
                color: [200.0, 200.0, 200.0],
            }],
            objects: vec![
                material([200.0, 0.0, 0.0], sphere(-1900.0, 2700.0, 240.0, 1300.0)),
                material([0.0, 0.0, 200.0], sphere(2400.0, 2700.0, 240.0, 1300.0)),
                material([0.0, 200.0, 0.0], sphere(320.0, 1800.0, 300.0, 300.0)),
                material(
                    [0.0, 200.0, 0.0],
                    ShapeDesc::Plane {
                        normal: [0.0, 0.0, 1.0],
                        d: 1500.0,
                    },
                ),
            ],
            render: RenderSettings {
                mode: 0x101,
                bw: false,
                spread: 7,
                search: 3,
                ..RenderSettings::default()
            },
        }
    }

    /// Reads a scene file: at most [`MAX_SCENE_BYTES`] (a larger file is
    /// [`SceneError::TooLarge`]), which must be UTF-8 text.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let bytes = read_at_most(path, MAX_SCENE_BYTES).map_err(|e| match e {
            InputError::Io(e) => SceneError::Io {
                path: path.to_path_buf(),
                message: e.to_string(),
            },
            InputError::TooLarge => SceneError::TooLarge {
                path: path.to_path_buf(),
                limit: MAX_SCENE_BYTES,
            },
        })?;
        let name = quote_path(path);
        let src =
            String::from_utf8(bytes).map_err(|e| not_utf8(e.as_bytes(), e.utf8_error(), &name))?;
        Scene::parse(&src, &name)
    }

    /// Parses the text of a scene file; `file` names it in errors.
    ///
    /// A plain file (simple keys, scalars and arrays of scalars, the
    /// schema's tables) is read straight from the TOML parser's events,
    /// a long one (32 KiB and more) in two pieces on two threads, which
    /// are checked to mean what the whole file means; if that fails, or
    /// the scene it gives has an error, the whole file is read by `toml`,
    /// so errors and their positions are always those of the whole file.
    pub fn parse(src: &str, file: &str) -> Result<Scene, SceneError> {
        match read_plain(src).and_then(|p| Scene::check(&p, src, file).ok()) {
            Some(scene) => Ok(scene),
            None => Scene::parse_whole(src, file),
        }
    }

    /// [`Scene::parse`] of the whole file read by `toml`.
    fn parse_whole(src: &str, file: &str) -> Result<Scene, SceneError> {
        let parsed: FileScene = toml::from_str(src).map_err(|e| {
            // One line: toml's messages may carry a second line of
            // detail, and they quote keys and values as the file has them.
            let mut message = sanitize(e.message());
            // Show what the span covers when it is a short piece of one
            // line (toml names no key in "duplicate key").
            if let Some(text) = e.span().and_then(|s| src.get(s)) {
                let text = text.trim();
                if !text.is_empty()
                    && text.len() <= 40
                    && !text.contains('\n')
                    && !message.contains(text)
                {
                    message = format!("{message} (`{}`)", quote(text));
                }
            }
            invalid(src, file, e.span(), message)
        })?;
        Scene::check(&parsed, src, file)
    }

    /// The `[render]` table's values (`RayTrace`'s arguments), checked;
    /// the defaults where there is none.
    fn check_render(
        render_table: Option<&FileRender>,
        src: &str,
        file: &str,
    ) -> Result<RenderSettings, SceneError> {
        let err = |span: Option<Range<usize>>, message: String| invalid(src, file, span, message);
        let mut render = RenderSettings::default();
        if let Some(r) = render_table {
            if let Some(m) = &r.mode {
                let text = src.get(m.span()).unwrap_or_default();
                render.mode =
                    file_mode(m.get_ref(), text).map_err(|e| err(Some(m.span()), e.to_string()))?;
            }
            if let Some(bw) = r.bw {
                render.bw = bw;
            }
            let int = |v: &Spanned<i64>, what: &str, lo: i64, hi: i64| {
                let x = *v.get_ref();
                if (lo..=hi).contains(&x) {
                    Ok(x)
                } else {
                    Err(err(
                        Some(v.span()),
                        format!("{what} must be between {lo} and {hi}, not {x}"),
                    ))
                }
            };
            if let Some(s) = &r.spread {
                render.spread = int(s, "spread", 0, 255)? as i32;
            }
            if let Some(s) = &r.search {
                render.search = int(s, "search", 0, 255)? as i32;
            }
            if let Some(a) = &r.palette_size {
                render.palette_size = int(a, "palette_size", 1, 255)? as usize;
            }
            if let Some(a0) = &r.visibility {
                render.visibility = int(a0, "visibility", 0, render.palette_size as i64)? as usize;
            }
            if let Some(list) = &r.features {
                let mut f = Features::empty();
                for name in list.get_ref() {
                    f |= parse_features([name.get_ref().as_str()])
                        .map_err(|e| err(Some(name.span()), e.to_string()))?;
                }
                render.features = f;
            }
        }
        Ok(render)
    }

    /// The scene `parsed` from `src` describes, after checking its values;
    /// `file` names it in errors.
    fn check(parsed: &FileScene, src: &str, file: &str) -> Result<Scene, SceneError> {
        let err = |span: Option<Range<usize>>, message: String| invalid(src, file, span, message);
        let render = Scene::check_render(parsed.render.as_ref(), src, file)?;
        if parsed.light.len() > MAX_LIGHT {
            return Err(err(
                Some(parsed.light[MAX_LIGHT].span()),
                format!(
                    "{} lights, but RAY has room for at most {MAX_LIGHT} (MAX_LIGHT)",
                    parsed.light.len()
                ),
            ));
        }
        let lights = parsed
            .light
            .iter()
            .map(|l| LightDesc {
                position: triple(&l.get_ref().position),
                color: triple(&l.get_ref().color),
            })
            .collect();

        let file_objects = parsed.object.as_deref().unwrap_or_default();
        let more = &parsed.object_more;
        let mut objects = Vec::with_capacity(file_objects.len() + more.len());
        for o in file_objects.iter().chain(more) {
            let span = o.span();
            let o = o.get_ref();
            let kind = o.kind.get_ref().as_str();
            // The keys of the other kind are refused where they stand, then
            // the missing ones of this kind at the object.
            let foreign = match kind {
                "sphere" => [
                    ("normal", o.normal.as_ref().map(|n| n.span())),
                    ("d", o.d.as_ref().map(|d| d.span())),
                ],
                "plane" => [
                    ("center", o.center.as_ref().map(|c| c.span())),
                    ("radius", o.radius.as_ref().map(|r| r.span())),
                ],
                _ => [("", None), ("", None)],
            };
            for (key, at) in foreign {
                if let Some(at) = at {
                    return Err(err(Some(at), format!("a {kind} has no `{key}`")));
                }
            }
            let missing = |key: &str| err(Some(span.clone()), format!("{kind} without `{key}`"));
            let shape = match kind {
                "sphere" => ShapeDesc::Sphere {
                    center: triple(o.center.as_ref().ok_or_else(|| missing("center"))?),
                    radius: o
                        .radius
                        .as_ref()
                        .ok_or_else(|| missing("radius"))?
                        .get_ref()
                        .0,
                },
                "plane" => ShapeDesc::Plane {
                    normal: triple(o.normal.as_ref().ok_or_else(|| missing("normal"))?),
                    d: o.d.as_ref().ok_or_else(|| missing("d"))?.get_ref().0,
                },
                other => {
                    return Err(err(
                        Some(o.kind.span()),
                        format!(
                            "unknown object kind `{}`, expected `sphere` or `plane`",
                            quote(other)
                        ),
                    ))
                }
            };
            let max_ref = match &o.max_ref {
                Some(m) => {
                    let v = *m.get_ref();
                    if v > MAX_REF_LIMIT as i64 || v < i32::MIN as i64 {
                        return Err(err(
                            Some(m.span()),
                            format!("max_ref must be at most {MAX_REF_LIMIT}, not {v} (each level is one recursive call of Scene::Ray)"),
                        ));
                    }
                    v as i32
                }
                None => 0,
            };
            objects.push(ObjectDesc {
                shape,
                color: triple(&o.color),
                rd: o.rd.map_or(0.9, |n| n.0),
                rs: o.rs.map_or(0.0, |n| n.0),
                rr: o.rr.map_or(0.0, |n| n.0),
                max_ref,
                make_shadow: o.make_shadow.unwrap_or(true),
            });
        }
        Ok(Scene {
            camera: triple(&parsed.camera),
            ambient: triple(&parsed.ambient),
            lights,
            objects,
            render,
        })
    }

    /// The scene as the tracer's `Scene` in float type `R`: every number
    /// rounded once from `f64`.
    pub fn world<R: Real>(&self) -> World<R> {
        let v = |a: [f64; 3]| a.map(R::from_f64);
        let c = |a: [f64; 3]| Color::new(R::from_f64(a[0]), R::from_f64(a[1]), R::from_f64(a[2]));
        World {
            camera: v(self.camera),
            ambient: c(self.ambient),
            lights: self
                .lights
                .iter()
                .map(|l| Light {
                    position: v(l.position),
                    color: c(l.color),
                })
                .collect(),
            objects: self
                .objects
                .iter()
                .map(|o| Object {
                    shape: o.shape.map(v, R::from_f64),
                    color: c(o.color),
                    rd: R::from_f64(o.rd),
                    rs: R::from_f64(o.rs),
                    rr: R::from_f64(o.rr),
                    max_ref: o.max_ref,
                    make_shadow: o.make_shadow,
                })
                .collect(),
            features: self.render.features,
        }
    }
}

#[cfg(test)]
mod tests;
