//! Run time against error (`vesaray bench`): each path (plain, fast,
//! robust, f64) on each scene, timed in-process, and its true-colour
//! image compared with the `f64` image of the same scene.
//!
//! A run is what `vesaray render` does without writing files: `RayTrace`
//! on the card model, palette and screen writes included.

use std::ops::ControlFlow;
use std::time::{Duration, Instant};

use serde::Serialize;

use crate::paths::engine::{Engine, TracePath};
use crate::ray::raytrace::{Ending, RayTraceError};
use crate::ray::RaySvga;
use crate::scene::{LightDesc, ObjectDesc, Scene, ShapeDesc};
use crate::vesa::CardConfig;

mod plot;
mod predict;
pub use plot::{place_labels, plot, plot_size, PlotError, ERROR_FLOOR, PANEL_SIZE};
pub use predict::predict;

/// The paths the bench runs, in report order.
pub const BENCH_PATHS: [TracePath; 4] = [
    TracePath::Plain,
    TracePath::Fast,
    TracePath::Robust,
    TracePath::F64,
];

/// The engine of `path` on `threads`.
fn engine(path: TracePath, threads: Option<usize>) -> Engine {
    Engine { path, threads }
}

/// How one image differs from the reference image.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorStats {
    /// Largest difference of one channel (0-255).
    pub max_diff: u8,
    /// Mean absolute difference over all channels.
    pub mean_abs_diff: f64,
    /// Share of pixels (0-1) with at least one differing channel.
    pub differing_pixels: f64,
    /// Peak signal-to-noise ratio in dB (`None`: identical images).
    pub psnr_db: Option<f64>,
}

impl ErrorStats {
    /// Compares R,G,B images of the same size.
    pub fn compare(image: &[u8], reference: &[u8]) -> ErrorStats {
        let n = image.len().min(reference.len());
        let (mut max, mut sum, mut sq, mut differing) = (0u8, 0u64, 0u64, 0usize);
        for (p, q) in image[..n].chunks(3).zip(reference[..n].chunks(3)) {
            let mut any = false;
            for (&a, &b) in p.iter().zip(q) {
                let d = a.abs_diff(b);
                max = max.max(d);
                sum += d as u64;
                sq += (d as u64) * (d as u64);
                any |= d != 0;
            }
            differing += any as usize;
        }
        let channels = n.max(1) as f64;
        let mse = sq as f64 / channels;
        ErrorStats {
            max_diff: max,
            mean_abs_diff: sum as f64 / channels,
            differing_pixels: differing as f64 / (n / 3).max(1) as f64,
            psnr_db: (mse > 0.0).then(|| 10.0 * (255.0f64 * 255.0 / mse).log10()),
        }
    }
}

/// One path on one scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measurement {
    /// Path name (`plain`, `fast`, `robust`, `f64`).
    pub path: String,
    /// Scene name.
    pub scene: String,
    /// Median run time in seconds.
    pub median_s: f64,
    /// Fastest run.
    pub min_s: f64,
    /// Slowest run.
    pub max_s: f64,
    /// Number of runs.
    pub runs: usize,
    /// See [`ErrorStats`].
    pub max_diff: u8,
    /// See [`ErrorStats`].
    pub mean_abs_diff: f64,
    /// See [`ErrorStats`].
    pub differing_pixels: f64,
    /// See [`ErrorStats`]; `null` for an image identical to the reference.
    pub psnr_db: Option<f64>,
}

/// A named scene.
#[derive(Debug, Clone)]
pub struct BenchScene {
    /// The name in reports (file stem, or `figure1`).
    pub name: String,
    /// The scene.
    pub scene: Scene,
}

/// How long and how often each path runs.
#[derive(Debug, Clone, Copy)]
pub struct Repeats {
    /// At most this many runs.
    pub runs: usize,
    /// No new run starts after this much time (at least one run).
    pub budget: Duration,
    /// Threads for the fast paths.
    pub threads: Option<usize>,
}

impl Default for Repeats {
    fn default() -> Self {
        Repeats {
            runs: 7,
            budget: Duration::from_secs(3),
            threads: None,
        }
    }
}

/// One run: `RayTrace` on a default card, no files; the true-colour
/// image and the time taken.
pub fn run_once(scene: &Scene, engine: &Engine) -> Result<(Duration, Vec<u8>), RayTraceError> {
    let start = Instant::now();
    let mut svga = RaySvga::new(CardConfig::default());
    let (_, rgb) = engine.trace(scene, &mut svga, &mut (), true, Ending::File)?;
    Ok((start.elapsed(), rgb.unwrap_or_default()))
}

/// Times `engine` on `scene`: the median, min and max of repeated runs,
/// and the image of the last run.
pub fn time_runs(
    scene: &Scene,
    engine: &Engine,
    repeats: &Repeats,
) -> Result<(Vec<Duration>, Vec<u8>), RayTraceError> {
    let start = Instant::now();
    let mut times = Vec::new();
    let mut image = Vec::new();
    while times.len() < repeats.runs.max(1)
        && (times.is_empty() || start.elapsed() < repeats.budget)
    {
        let (t, rgb) = run_once(scene, engine)?;
        times.push(t);
        image = rgb;
    }
    Ok((times, image))
}

fn median(times: &mut [Duration]) -> Duration {
    times.sort();
    let n = times.len();
    if n == 0 {
        Duration::ZERO
    } else if n % 2 == 1 {
        times[n / 2]
    } else {
        (times[n / 2 - 1] + times[n / 2]) / 2
    }
}

/// Measures `paths` on `scenes`; errors are against the `f64` image.
/// `progress` is told about each measurement as it is made; when it
/// returns [`ControlFlow::Break`], the measurements so far are returned.
pub fn measure(
    scenes: &[BenchScene],
    paths: &[TracePath],
    repeats: &Repeats,
    mut progress: impl FnMut(&Measurement) -> ControlFlow<()>,
) -> Result<Vec<Measurement>, RayTraceError> {
    let mut out = Vec::new();
    for s in scenes {
        let (_, reference) = run_once(&s.scene, &engine(TracePath::F64, repeats.threads))?;
        for &path in paths {
            let (mut times, image) = time_runs(&s.scene, &engine(path, repeats.threads), repeats)?;
            let e = ErrorStats::compare(&image, &reference);
            let min = times.iter().min().copied().unwrap_or_default();
            let max = times.iter().max().copied().unwrap_or_default();
            let m = Measurement {
                path: path.name().to_string(),
                scene: s.name.clone(),
                median_s: median(&mut times).as_secs_f64(),
                min_s: min.as_secs_f64(),
                max_s: max.as_secs_f64(),
                runs: times.len(),
                max_diff: e.max_diff,
                mean_abs_diff: e.mean_abs_diff,
                differing_pixels: e.differing_pixels,
                psnr_db: e.psnr_db,
            };
            let flow = progress(&m);
            out.push(m);
            if flow.is_break() {
                return Ok(out);
            }
        }
    }
    Ok(out)
}

/// The header of [`table_row`]'s table.
pub fn table_header() -> String {
    format!(
        "{:<14} {:<9} {:>10} {:>10} {:>10} {:>4} {:>8} {:>10} {:>10} {:>9}",
        "scene",
        "path",
        "median_ms",
        "min_ms",
        "max_ms",
        "runs",
        "max_diff",
        "mean_abs",
        "differing",
        "psnr_db"
    )
}

/// One line of the table.
pub fn table_row(m: &Measurement) -> String {
    format!(
        "{:<14} {:<9} {:>10.2} {:>10.2} {:>10.2} {:>4} {:>8} {:>10.5} {:>9.4}% {:>9}",
        m.scene,
        m.path,
        m.median_s * 1e3,
        m.min_s * 1e3,
        m.max_s * 1e3,
        m.runs,
        m.max_diff,
        m.mean_abs_diff,
        m.differing_pixels * 100.0,
        m.psnr_db.map_or("inf".to_string(), |p| format!("{p:.2}")),
    )
}

/// The measurements of a table as [`table_row`] writes its rows (the
/// header and other lines are skipped): a run printed earlier, plotted
/// again. A row that does not read is an error naming its line.
pub fn parse_table(text: &str) -> Result<Vec<Measurement>, String> {
    let mut ms = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let w: Vec<&str> = line.split_whitespace().collect();
        if w.len() != 10 || w[0] == "scene" || TracePath::from_name(w[1]).is_none() {
            continue;
        }
        let bad = || format!("line {}: not a row of a bench table: {line}", n + 1);
        let num = |s: &str| s.parse::<f64>().map_err(|_| bad());
        let int = |s: &str| s.parse::<usize>().map_err(|_| bad());
        let percent = w[8].strip_suffix('%').ok_or_else(bad)?;
        ms.push(Measurement {
            scene: w[0].to_string(),
            path: w[1].to_string(),
            median_s: num(w[2])? / 1e3,
            min_s: num(w[3])? / 1e3,
            max_s: num(w[4])? / 1e3,
            runs: int(w[5])?,
            max_diff: w[6].parse().map_err(|_| bad())?,
            mean_abs_diff: num(w[7])?,
            differing_pixels: num(percent)? / 100.0,
            psnr_db: if w[9] == "inf" {
                None
            } else {
                Some(num(w[9])?)
            },
        });
    }
    Ok(ms)
}

/// The measurements as a JSON array, one object per path and scene.
pub fn to_json(ms: &[Measurement]) -> String {
    serde_json::to_string_pretty(ms).unwrap_or_else(|_| "[]".to_string())
}

/// `scene` scaled about the camera by `s`: every point `p` becomes
/// `camera + s (p - camera)`, radii `s r`, a plane `n.x + d = 0` becomes
/// `n.x + s d + (s - 1) n.camera = 0`. The primary rays do not change, so
/// in exact arithmetic the picture is the same (but for the listing's
/// fixed `0.01` offsets).
pub fn scale_about_camera(scene: &Scene, s: f64) -> Scene {
    let c = scene.camera;
    let p = |v: [f64; 3]| [0, 1, 2].map(|a| c[a] + s * (v[a] - c[a]));
    let mut out = scene.clone();
    out.lights = scene
        .lights
        .iter()
        .map(|l| LightDesc {
            position: p(l.position),
            ..*l
        })
        .collect();
    out.objects = scene
        .objects
        .iter()
        .map(|o| ObjectDesc {
            shape: match o.shape {
                ShapeDesc::Sphere { center, radius } => ShapeDesc::Sphere {
                    center: p(center),
                    radius: s * radius,
                },
                ShapeDesc::Plane { normal, d } => {
                    let nc = (normal[0] * c[0] + normal[1] * c[1]) + normal[2] * c[2];
                    ShapeDesc::Plane {
                        normal,
                        d: s * d + (s - 1.0) * nc,
                    }
                }
            },
            ..*o
        })
        .collect();
    out
}

/// The default scales of `vesaray bench --sweep`.
pub const SWEEP_SCALES: [f64; 6] = [0.01, 1.0, 3.7, 10.0, 1000.0, 1e5];

/// One row of the scale sweep: per path, the share of pixels differing
/// from the `f64` image at the same scale.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepRow {
    /// The scale factor.
    pub scale: f64,
    /// `(path, share of differing pixels, max channel difference)`.
    pub paths: Vec<(String, f64, u8)>,
}

/// The scale sweep of `scene` over `scales` for `paths`; `progress` is
/// told about each row, and when it returns [`ControlFlow::Break`], the
/// rows so far are returned.
pub fn sweep(
    scene: &Scene,
    scales: &[f64],
    paths: &[TracePath],
    threads: Option<usize>,
    mut progress: impl FnMut(&SweepRow) -> ControlFlow<()>,
) -> Result<Vec<SweepRow>, RayTraceError> {
    let mut rows = Vec::new();
    for &s in scales {
        let scaled = scale_about_camera(scene, s);
        let (_, reference) = run_once(&scaled, &engine(TracePath::F64, threads))?;
        let mut row = SweepRow {
            scale: s,
            paths: Vec::new(),
        };
        for &p in paths {
            let (_, image) = run_once(&scaled, &engine(p, threads))?;
            let e = ErrorStats::compare(&image, &reference);
            row.paths
                .push((p.name().to_string(), e.differing_pixels, e.max_diff));
        }
        let flow = progress(&row);
        rows.push(row);
        if flow.is_break() {
            return Ok(rows);
        }
    }
    Ok(rows)
}

/// Colours of the paths in the plot (plain, fast, robust, f64).
pub const PLOT_COLORS: [[u8; 3]; 4] =
    [[220, 40, 40], [40, 110, 230], [30, 160, 60], [130, 60, 200]];

#[cfg(test)]
mod tests;
