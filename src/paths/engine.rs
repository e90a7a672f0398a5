//! Which tracer a run uses: the plain port, the fast path, the `f64`
//! reference or the robust path (`--plain`, `--precision`,
//! `--threads`), as one [`TracePath`] with one name table.

use std::fmt;
use std::str::FromStr;

use crate::paths::fast::rows::{default_threads, pipelined_preparing};
use crate::paths::fast::{FastReal, FastTracer, Kernel, Listing};
use crate::paths::robust::Robust;
use crate::ray::raytrace::{
    ray_trace, Ending, KeepTrueColor, Prepare, RayTraceError, RowSource, RunSummary, TgaRows,
};
use crate::ray::real::Real;
use crate::ray::trace::{Tracer, World};
use crate::ray::RayScreen;
use crate::scene::{RenderSettings, Scene};

/// The arithmetic of a run (`--precision`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// `f32`, the listing's operations: the bytes of the original.
    #[default]
    F32,
    /// `f64`: the listing with `Coord` and `Col` as `double`, the
    /// reference image of the 1994 light model.
    F64,
    /// `f32` with the improved sphere test and normal-offset origins
    /// ([`crate::paths::robust`]).
    Robust,
}

impl Precision {
    /// The name on the command line (`--precision`) and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
            Precision::Robust => "robust",
        }
    }
}

impl fmt::Display for Precision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An unknown `--precision` value.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown precision `{0}`, expected f32, f64 or robust")]
pub struct PrecisionError(pub String);

impl FromStr for Precision {
    type Err = PrecisionError;
    /// A [`Precision::name`], or the old spellings `faithful` (f32) and
    /// `double` (f64), in any case.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "f32" | "faithful" => Ok(Precision::F32),
            "f64" | "double" => Ok(Precision::F64),
            "robust" => Ok(Precision::Robust),
            _ => Err(PrecisionError(s.to_string())),
        }
    }
}

/// Every way to trace a scene: the plain port (pixel by pixel, as the
/// listing) and the fast path in each precision. Render, bench and the
/// command line name them from [`TracePath::TABLE`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TracePath {
    /// The plain port in `f32` (`--plain`): the listing as written.
    Plain,
    /// The fast path in `f32`, byte-identical to the plain port.
    #[default]
    Fast,
    /// The fast path with the robust kernel (`--precision robust`).
    Robust,
    /// The fast path in `f64` (`--precision f64`), the reference image.
    F64,
    /// The plain port in `f64` (`--precision f64 --plain`).
    F64Plain,
}

impl TracePath {
    /// The one name table: each path, its name, its arithmetic, and
    /// whether it is the plain port. In report order.
    pub const TABLE: [(TracePath, &'static str, Precision, bool); 5] = [
        (TracePath::Plain, "plain", Precision::F32, true),
        (TracePath::Fast, "fast", Precision::F32, false),
        (TracePath::Robust, "robust", Precision::Robust, false),
        (TracePath::F64, "f64", Precision::F64, false),
        (TracePath::F64Plain, "f64-plain", Precision::F64, true),
    ];

    fn row(self) -> (TracePath, &'static str, Precision, bool) {
        Self::TABLE[self as usize]
    }

    /// The name in reports and `bench --paths`.
    pub fn name(self) -> &'static str {
        self.row().1
    }

    /// The path named `name` (surrounding blanks ignored).
    pub fn from_name(name: &str) -> Option<TracePath> {
        Self::TABLE
            .iter()
            .find(|row| row.1 == name.trim())
            .map(|row| row.0)
    }

    /// The arithmetic (`--precision`).
    pub fn precision(self) -> Precision {
        self.row().2
    }

    /// Whether this is the plain port (`--plain`).
    pub fn is_plain(self) -> bool {
        self.row().3
    }

    /// The path of `--precision precision` with `--plain` or without;
    /// `None` for the robust arithmetic, which has no plain form.
    pub fn of(precision: Precision, plain: bool) -> Option<TracePath> {
        Self::TABLE
            .iter()
            .find(|row| (row.2, row.3) == (precision, plain))
            .map(|row| row.0)
    }
}

/// How a run traces: the path and its threads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Engine {
    /// The tracer.
    pub path: TracePath,
    /// `--threads N` for the fast path: the worker threads that trace
    /// ahead of the driver ([`pipelined_preparing`]); `None`: one per core.
    pub threads: Option<usize>,
}

impl Engine {
    /// The plain faithful port.
    pub const PLAIN: Engine = Engine::of(TracePath::Plain);

    /// `path`, with one tracing thread per core.
    pub const fn of(path: TracePath) -> Engine {
        Engine {
            path,
            threads: None,
        }
    }

    /// The name of the path.
    pub fn name(&self) -> &'static str {
        self.path.name()
    }

    /// Runs `RayTrace` for `scene` on `screen` with this engine, the TGA
    /// rows going to `tga`; with `keep_true_color`, also returns the
    /// true-colour image (R,G,B, `min(255,(int)I)` per channel).
    pub fn trace<S: RayScreen>(
        &self,
        scene: &Scene,
        screen: &mut S,
        tga: &mut impl TgaRows,
        keep_true_color: bool,
        ending: Ending,
    ) -> Result<(RunSummary, Option<Vec<u8>>), RayTraceError> {
        // One per core is looked up (cgroup files) only for a picture
        // that is traced at all.
        let threads = || self.threads.unwrap_or_else(default_threads).max(1);
        let out = (keep_true_color, ending);
        match self.path {
            TracePath::Plain => plain::<f32>(scene, screen, tga, out),
            TracePath::Fast => fast::<f32, Listing>(scene, threads, screen, tga, out),
            TracePath::F64Plain => plain::<f64>(scene, screen, tga, out),
            TracePath::F64 => fast::<f64, Listing>(scene, threads, screen, tga, out),
            TracePath::Robust => fast::<f32, Robust>(scene, threads, screen, tga, out),
        }
    }
}

/// `RayTrace` of the plain port in `R`; `out`: keep the true colour,
/// and how the run ends.
fn plain<R: Real>(
    scene: &Scene,
    screen: &mut impl RayScreen,
    tga: &mut impl TgaRows,
    (keep_true_color, ending): (bool, Ending),
) -> Result<(RunSummary, Option<Vec<u8>>), RayTraceError> {
    let world: World<R> = scene.world();
    run(
        &scene.render,
        &mut &world,
        screen,
        tga,
        keep_true_color,
        ending,
    )
}

/// `RayTrace` of the fast path in `R` with kernel `K`, rows traced ahead
/// on `threads()` workers (asked only if the picture needs tracing).
fn fast<R: FastReal, K: Kernel<R>>(
    scene: &Scene,
    threads: impl FnOnce() -> usize,
    screen: &mut impl RayScreen,
    tga: &mut impl TgaRows,
    (keep_true_color, ending): (bool, Ending),
) -> Result<(RunSummary, Option<Vec<u8>>), RayTraceError> {
    let (width, height) = scene.render.resolution();
    let (width, height) = (width as usize, height as usize);
    let tracer = FastTracer::<R, K>::new_for_image(&scene.world(), width, height);
    let prepare = Prepare::for_settings(&scene.render);
    // A uniform picture is not traced ([`Tracer::uniform`]): no workers.
    let threads = if tracer.uniform().is_some() {
        1
    } else {
        threads()
    };
    pipelined_preparing(&tracer, width, height, threads, prepare, |rows| {
        run(&scene.render, rows, screen, tga, keep_true_color, ending)
    })
}

/// `RayTrace` over `rows`, keeping the true-colour bytes if asked.
fn run<R: Real>(
    settings: &RenderSettings,
    rows: &mut (impl RowSource<R> + ?Sized),
    screen: &mut impl RayScreen,
    tga: &mut impl TgaRows,
    keep_true_color: bool,
    ending: Ending,
) -> Result<(RunSummary, Option<Vec<u8>>), RayTraceError> {
    let mut keep = KeepTrueColor {
        inner: rows,
        rgb: keep_true_color.then(Vec::new),
    };
    let summary = ray_trace(settings, &mut keep, screen, tga, ending)?;
    Ok((summary, keep.rgb))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_in_declaration_order_and_names_each_path_once() {
        for (i, &(path, name, precision, plain)) in TracePath::TABLE.iter().enumerate() {
            assert_eq!(path as usize, i);
            assert_eq!(TracePath::from_name(name), Some(path));
            assert_eq!(TracePath::of(precision, plain), Some(path));
        }
        assert_eq!(TracePath::of(Precision::Robust, true), None);
        assert_eq!(Engine::default().path, TracePath::Fast);
    }
}
