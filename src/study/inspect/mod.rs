//! The whole story of one pixel (`vesaray inspect`): the ray tree that
//! `Scene::Ray` walks for it, step by step, and what `RayTrace` then does
//! with its colour (the associative palette's decision, or the grey byte),
//! down to the screen byte and the TGA bytes.
//!
//! The palette's state at a pixel depends on every pixel before it in
//! raster order, so [`Run::new`] runs the real `RayTrace` on the card model
//! (the same run as `vesaray render`, on the byte-identical fast path by
//! default, [`RunPath`]) and reads the screen byte from the video memory
//! it leaves and the TGA bytes from the rows it writes. The palette
//! decision is replayed on the colours of that run up to the pixel, and
//! only the asked pixel's ray tree is traced again, by the plain port,
//! with a [`TraceObserver`]; both are checked against the run, so an
//! inspection always agrees with `render` byte for byte.

use serde::Serialize;

use crate::paths::fast::rows::{default_threads, pipelined};
use crate::paths::fast::{FastTracer, Listing};
use crate::ray::palette::{AssociativePalette, Decision, PaletteSink};
use crate::ray::raytrace::{ray_trace, Ending, RayTraceError, RowSource, TgaRows};
use crate::ray::trace::{Color, Shape, TraceObserver, Vector, World};
use crate::ray::RaySvga;
use crate::scene::Scene;
use crate::vesa::CardConfig;

mod observer;
mod text;
pub use observer::*;
pub use text::TestList;

/// Why a pixel could not be inspected.
#[derive(Debug, thiserror::Error)]
pub enum InspectError {
    /// X or Y is not on the screen of the mode.
    #[error("pixel ({x}, {y}) is outside the {width}x{height} screen (X 0 to {}, Y 0 to {})", width - 1, height - 1)]
    OutOfScreen {
        /// X asked for.
        x: i64,
        /// Y asked for.
        y: i64,
        /// Screen width.
        width: u16,
        /// Screen height.
        height: u16,
    },
    /// The run could not start (mode, palette configuration).
    #[error(transparent)]
    Run(#[from] RayTraceError),
    /// The explanation does not match the run (a bug, never expected).
    #[error("internal error: the inspection disagrees with the run at ({x}, {y}): {what}")]
    Disagree {
        /// X.
        x: u16,
        /// Y.
        y: u16,
        /// What differs.
        what: String,
    },
}

impl InspectError {
    /// 2 for bad input (outside the screen, the mode cannot be set), 1 for
    /// anything else.
    pub fn exit_code(&self) -> i32 {
        match self {
            InspectError::OutOfScreen { .. } => 2,
            InspectError::Run(RayTraceError::Tga(_)) => 1,
            InspectError::Run(_) => 2,
            InspectError::Disagree { .. } => 1,
        }
    }
}

/// What the associative palette did with the pixel's colour (`decision`
/// in the JSON: `hit`, `allocated`, `approximate` or `black`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PaletteDecision {
    /// The cell already held an index.
    Hit,
    /// A new entry was allocated and loaded into the DAC.
    Allocated,
    /// The palette was full; `Search` found a neighbouring cell's index.
    Approximate,
    /// The palette was full and nothing was within `Search`: index 0.
    Black,
}

impl PaletteDecision {
    /// The name in the JSON.
    pub fn name(self) -> &'static str {
        match self {
            PaletteDecision::Hit => "hit",
            PaletteDecision::Allocated => "allocated",
            PaletteDecision::Approximate => "approximate",
            PaletteDecision::Black => "black",
        }
    }
}

impl std::fmt::Display for PaletteDecision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The kind of object a ray hit (`kind` in the JSON: `sphere` or `plane`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeKind {
    /// `Sphere`.
    Sphere,
    /// `Plane`.
    Plane,
}

impl ShapeKind {
    /// The kind of `shape`.
    pub fn of<R>(shape: &Shape<R>) -> ShapeKind {
        match shape {
            Shape::Sphere { .. } => ShapeKind::Sphere,
            Shape::Plane { .. } => ShapeKind::Plane,
        }
    }

    /// The name in the JSON and the text.
    pub fn name(self) -> &'static str {
        match self {
            ShapeKind::Sphere => "sphere",
            ShapeKind::Plane => "plane",
        }
    }
}

impl std::fmt::Display for ShapeKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Which tracer runs the scene before the inspection (the ray tree of
/// the inspected pixel is always the plain port's).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RunPath {
    /// The byte-identical fast path on all cores (as `vesaray render`).
    #[default]
    Fast,
    /// The plain port, pixel by pixel on one thread (`render --plain`).
    Plain,
}

/// A ray: `Vector` origin and direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RayVector {
    /// `X, Y, Z`.
    pub origin: [f32; 3],
    /// `dX, dY, dZ`.
    pub direction: [f32; 3],
}

impl From<&Vector<f32>> for RayVector {
    fn from(v: &Vector<f32>) -> Self {
        RayVector {
            origin: [v.x, v.y, v.z],
            direction: [v.dx, v.dy, v.dz],
        }
    }
}

/// One `Intersect` call of `ClosestIntersect`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Test {
    /// The object (index in declaration order).
    pub object: usize,
    /// Its `t`, or `None` for `NO_INTERSECTION`.
    pub t: Option<f32>,
}

/// The shadow test of one light.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShadowStep {
    /// The shadow ray `(!Us)^0.01`.
    pub ray: RayVector,
    /// Each test, shadow casters only.
    pub tests: Vec<Test>,
    /// `ObjectMin` of the shadow test.
    pub blocker: Option<usize>,
    /// `tshadow`, or `None` for `NO_INTERSECTION`.
    pub t: Option<f32>,
    /// `Dist = |Us|`, the distance to the light.
    pub dist: f32,
    /// Whether the light reaches the point (no caster, or `tshadow > Dist`).
    pub lit: bool,
}

/// The specular term of one light.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpecularStep {
    /// `Ur = ((Un*2)*(Us*Un)) - Us`.
    pub ur: [f32; 3],
    /// `Spec = (!Ur)*(-V)`.
    pub spec: f32,
    /// The colour added: `((LightColor*f)*Rs)*pow(max(0,Spec),20)`.
    pub added: [f32; 3],
    /// `I` after the addition.
    pub color_after: [f32; 3],
}

/// What one light contributes at a hit point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LightStep {
    /// The light (index in declaration order).
    pub light: usize,
    /// `Us`, from the point to the light, unnormalised.
    pub us: [f32; 3],
    /// The shadow test (`None` without `#define Shadow`).
    pub shadow: Option<ShadowStep>,
    /// `Diff = (!Us)*Un` (`None` when the light is blocked).
    pub diff: Option<f32>,
    /// The diffuse colour added: `((C*f)*Rd)*max(0,Diff)`.
    pub diffuse_added: Option<[f32; 3]>,
    /// `I` after the diffuse addition.
    pub color_after_diffuse: Option<[f32; 3]>,
    /// The specular term (primary rays with `Rs > 0` only).
    pub specular: Option<SpecularStep>,
}

/// A hit: the point, the normal, the lights, the reflection.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HitStep {
    /// The object hit.
    pub object: usize,
    /// `sphere` or `plane`.
    pub kind: ShapeKind,
    /// `P = V^t`.
    pub point: [f32; 3],
    /// `Un = !GetNormal(P)`.
    pub normal: [f32; 3],
    /// One entry per light, in order.
    pub lights: Vec<LightStep>,
    /// The reflection ray, traced recursively (`Uw^0.01`, factor `f*Rr`).
    pub reflection: Option<Box<RayStep>>,
}

/// One call of `Scene::Ray(N, V, f, I)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RayStep {
    /// `N`, the recursion depth (0: primary ray).
    pub depth: i32,
    /// `V`.
    pub ray: RayVector,
    /// `f`.
    pub factor: f32,
    /// Every `Intersect` call, in declaration order.
    pub tests: Vec<Test>,
    /// `ObjectMin`: the first declared object with the smallest `t`.
    pub winner: Option<usize>,
    /// `tmin`, or `None` when nothing is hit.
    pub t: Option<f32>,
    /// The hit (`None` when nothing is hit or `#define Diffuse` is off).
    pub hit: Option<HitStep>,
    /// `I` when this call returns.
    pub color_after: [f32; 3],
}

/// What `RayTrace` did with the pixel's colour.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum PaletteStep {
    /// Colour mode: `Color::Associate(Spread, Search)`.
    Associative {
        /// `(R0, G0, B0)`.
        cell: [usize; 3],
        /// `hit`, `allocated`, `approximate` or `black`.
        decision: PaletteDecision,
        /// The 6-bit values loaded (`allocated` only).
        dac: Option<[i32; 3]>,
        /// Whether this allocation activated the palette (`n % 10 == 1`).
        activated: Option<bool>,
        /// The cell where `Search` found the index (`approximate` only).
        found_cell: Option<[usize; 3]>,
        /// `AssociativeAllocated` just before the pixel: the colours used
        /// so far, black (index 0) included, as `Colors used : N` counts
        /// them (1 at the first pixel); a new entry gets this index.
        allocated_before: u32,
        /// The index returned.
        index: u8,
    },
    /// Grey mode: `GrayScale()`.
    Gray {
        /// `W = (float)(0.39*R + 0.50*G + 0.11*B)`, before `min(255, W)`.
        w: f32,
        /// Whether `W > 255`: the constant branch, which the reference
        /// compiler folds to `(char)255.0f == 127`.
        folded_to_127: bool,
        /// The byte.
        byte: u8,
    },
}

/// The story of one pixel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inspection {
    /// Screen column.
    pub x: u16,
    /// Screen row (0 at the top, as in video memory).
    pub y: u16,
    /// World height `Z = GetMaxY - y` of the primary ray.
    pub z: i32,
    /// `Ambient`, the colour `I` starts with.
    pub ambient: [f32; 3],
    /// The ray tree, from the primary ray `!Vector(Camera, X-CamX, 0-CamY, Z-CamZ)`.
    pub primary: RayStep,
    /// The final colour `I` (R, G, B).
    pub color: [f32; 3],
    /// The palette's decision (colour mode) or the grey byte.
    pub palette: PaletteStep,
    /// The screen byte (the video memory at `y*BytesPerScanLine + x`).
    pub screen_index: u8,
    /// The DAC entry of that byte at the end of the run (6-bit R, G, B).
    pub dac: [u8; 3],
    /// The TGA bytes of the pixel in the file's order: B, G, R, where
    /// [`color`](Inspection::color) is R, G, B (one grey byte in grey
    /// mode).
    pub tga: Vec<u8>,
    /// `Colors used : N` of the whole run.
    pub colors_used: u32,
}

/// A whole `RayTrace` run, kept for inspecting its pixels: the true
/// colours, the TGA rows, the screen and the DAC it left.
#[derive(Debug, Clone)]
pub struct Run {
    /// The tracer.
    pub world: World<f32>,
    /// The scene's render settings.
    pub settings: crate::scene::RenderSettings,
    /// Screen width and height.
    pub width: u16,
    /// Screen height.
    pub height: u16,
    /// True colours in raster order (row 0 at the top).
    pub colors: Vec<Color<f32>>,
    /// The TGA pixel data (rows top to bottom; B,G,R or grey bytes).
    pub tga: Vec<u8>,
    /// The displayed page of video memory.
    pub vram: Vec<u8>,
    /// `BytesPerScanLine`.
    pub bytes_per_line: usize,
    /// The DAC at the end of the run.
    pub dac: [[u8; 3]; 256],
    /// `Colors used : N`.
    pub colors_used: u32,
}

/// Forwards the rows of `inner`, keeping their colours and telling
/// `on_row` how many rows are done.
struct KeepColors<'a, S: ?Sized> {
    inner: &'a mut S,
    colors: Vec<Color<f32>>,
    rows: u32,
    on_row: &'a mut dyn FnMut(u32),
}

impl<S: RowSource<f32> + ?Sized> RowSource<f32> for KeepColors<'_, S> {
    fn row(&mut self, z: i32, out: &mut [Color<f32>]) {
        self.inner.row(z, out);
        self.colors.extend_from_slice(out);
        self.rows += 1;
        (self.on_row)(self.rows);
    }
}

struct KeepTga(Vec<u8>);

impl TgaRows for KeepTga {
    fn write_row(&mut self, row: &[u8]) -> std::io::Result<()> {
        self.0.extend_from_slice(row);
        Ok(())
    }
}

/// A sink that ignores the palette calls (the replay needs only the table).
struct Ignore;

impl PaletteSink for Ignore {
    fn load_color(&mut self, _index: u8, _r: i32, _g: i32, _b: i32) {}
    fn activate_palette(&mut self) {}
}

impl Run {
    /// Runs `RayTrace` for `scene` on a card built as `card`, as `vesaray
    /// render` does (with a file name: no key wait, no palette display),
    /// on the fast path.
    pub fn new(scene: &Scene, card: CardConfig) -> Result<Run, InspectError> {
        Run::traced(scene, card, RunPath::Fast, &mut |_| {})
    }

    /// [`Run::new`] on the tracer `path`; `on_row` is told the number of
    /// rows done after each row (for a progress display).
    #[allow(
        clippy::expect_used,
        reason = "RayTrace always closes the screen, which leaves the capture"
    )]
    pub fn traced(
        scene: &Scene,
        card: CardConfig,
        path: RunPath,
        on_row: &mut dyn FnMut(u32),
    ) -> Result<Run, InspectError> {
        let world: World<f32> = scene.world();
        let mut svga = RaySvga::new(card);
        let mut tga = KeepTga(Vec::new());
        let settings = &scene.render;
        let (summary, colors) = match path {
            RunPath::Plain => {
                let mut rows = KeepColors {
                    inner: &mut &world,
                    colors: Vec::new(),
                    rows: 0,
                    on_row,
                };
                let summary = ray_trace(settings, &mut rows, &mut svga, &mut tga, Ending::File)?;
                (summary, rows.colors)
            }
            RunPath::Fast => {
                let (w, h) = settings.resolution();
                let (w, h) = (w as usize, h as usize);
                let tracer = FastTracer::<f32, Listing>::new(&world).for_image(w, h);
                pipelined(&tracer, w, h, default_threads(), |inner| {
                    let mut rows = KeepColors {
                        inner,
                        colors: Vec::with_capacity(w * h),
                        rows: 0,
                        on_row,
                    };
                    let summary =
                        ray_trace(settings, &mut rows, &mut svga, &mut tga, Ending::File)?;
                    Ok::<_, RayTraceError>((summary, rows.colors))
                })?
            }
        };
        let capture = svga
            .capture()
            .cloned()
            .expect("RayTrace always closes the screen");
        let (width, height) = scene.render.resolution();
        let bytes_per_line = capture.vram.len() / height as usize;
        Ok(Run {
            world,
            settings: scene.render,
            width,
            height,
            colors,
            tga: tga.0,
            vram: capture.vram,
            bytes_per_line,
            dac: capture.dac,
            colors_used: summary.colors_used,
        })
    }

    /// Checks that `(x, y)` is on the screen.
    pub fn check(&self, x: i64, y: i64) -> Result<(u16, u16), InspectError> {
        on_screen(x, y, self.width, self.height)
    }

    /// The story of the pixel at screen column `x`, row `y`.
    pub fn inspect(&self, x: i64, y: i64) -> Result<Inspection, InspectError> {
        let (x, y) = self.check(x, y)?;
        let w = self.width as usize;
        let pos = y as usize * w + x as usize;
        let z = self.height as i32 - y as i32;
        let (primary, color) = trace_pixel(&self.world, x as i32, z);
        let disagree = |what: String| InspectError::Disagree { x, y, what };
        let run_color = self.colors[pos];
        if rgb(&color).map(f32::to_bits) != rgb(&run_color).map(f32::to_bits) {
            return Err(disagree(format!(
                "colour {:?} traced, {:?} in the run",
                color, run_color
            )));
        }
        let screen_index = self.vram[y as usize * self.bytes_per_line + x as usize];
        let palette = if self.settings.bw {
            let w = (0.39 * color.r as f64 + 0.50 * color.g as f64 + 0.11 * color.b as f64) as f32;
            PaletteStep::Gray {
                w,
                folded_to_127: 255.0f32 < w,
                byte: color.gray_byte(),
            }
        } else {
            let mut palette =
                AssociativePalette::new(self.settings.palette_size, self.settings.visibility)
                    .map_err(RayTraceError::from)?;
            let (spread, search) = (self.settings.spread, self.settings.search);
            for c in &self.colors[..pos] {
                palette.associate(c, spread, search, &mut Ignore);
            }
            let allocated_before = palette.allocated();
            let a = palette.associate_explained(&color, spread, search, &mut Ignore);
            let (decision, dac, activated, found_cell) = match a.decision {
                Decision::Hit => (PaletteDecision::Hit, None, None, None),
                Decision::Allocated { dac, activated } => {
                    (PaletteDecision::Allocated, Some(dac), Some(activated), None)
                }
                Decision::Approximate { cell } => {
                    (PaletteDecision::Approximate, None, None, Some(cell))
                }
                Decision::Black => (PaletteDecision::Black, None, None, None),
            };
            PaletteStep::Associative {
                cell: a.cell,
                decision,
                dac,
                activated,
                found_cell,
                allocated_before,
                index: a.index,
            }
        };
        let index = match palette {
            PaletteStep::Associative { index, .. } => index,
            PaletteStep::Gray { byte, .. } => byte,
        };
        if index != screen_index {
            return Err(disagree(format!(
                "the palette gives byte {index}, the video memory holds {screen_index}"
            )));
        }
        let bpp = if self.settings.bw { 1 } else { 3 };
        let tga = self.tga[pos * bpp..pos * bpp + bpp].to_vec();
        let expected_tga = if self.settings.bw {
            vec![color.gray_byte()]
        } else {
            color.tga_bgr().to_vec()
        };
        if tga != expected_tga {
            return Err(disagree(format!(
                "TGA bytes {tga:?} written, {expected_tga:?} expected"
            )));
        }
        Ok(Inspection {
            x,
            y,
            z,
            ambient: rgb(&self.world.ambient),
            primary,
            color: rgb(&color),
            palette,
            screen_index,
            dac: self.dac[screen_index as usize],
            tga,
            colors_used: self.colors_used,
        })
    }
}

/// `(x, y)` as a pixel of a `width` x `height` screen, or
/// [`InspectError::OutOfScreen`].
pub fn on_screen(x: i64, y: i64, width: u16, height: u16) -> Result<(u16, u16), InspectError> {
    if (0..i64::from(width)).contains(&x) && (0..i64::from(height)).contains(&y) {
        Ok((x as u16, y as u16))
    } else {
        Err(InspectError::OutOfScreen {
            x,
            y,
            width,
            height,
        })
    }
}

#[cfg(test)]
mod tests;
