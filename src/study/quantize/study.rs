//! The study: the associative palette over a sweep of `Spread`, `Search`,
//! `A` and `A0`, and the offline quantisers, on the same picture.

use std::time::{Duration, Instant};

use serde::Serialize;

use crate::ray::palette::PaletteError;
use crate::ray::trace::{Color, World};
use crate::scene::Scene;

use super::associative::{self, Params};
use super::metrics::{Metrics, Reference};
use super::peers;
use super::picture::{Indexed, Picture};

/// Why the study could not run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The scene is in grey mode: there is no palette to study.
    #[error("the scene is in grey mode (bw): the associative palette is used only in colour mode")]
    Gray,
    /// The scene's mode is not one RAY knows.
    #[error("mode {0:#x} is not a 256-colour VESA mode")]
    Mode(u16),
    /// An impossible palette configuration in the sweep.
    #[error(transparent)]
    Palette(#[from] PaletteError),
}

/// The values swept for the associative palette (every combination).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sweep {
    /// `Spread` values.
    pub spreads: Vec<i32>,
    /// `Search` values.
    pub searches: Vec<i32>,
    /// `A` values.
    pub sizes: Vec<usize>,
    /// `A0` values (those above `A` are skipped).
    pub visibilities: Vec<usize>,
}

impl Default for Sweep {
    /// Spread 0, 3, 7, 15; Search 1, 3, 7; A 31, 63; A0 0, 10.
    fn default() -> Self {
        Sweep {
            spreads: vec![0, 3, 7, 15],
            searches: vec![1, 3, 7],
            sizes: vec![31, 63],
            visibilities: vec![0, 10],
        }
    }
}

/// One line of the table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// `associative`, `neuquant`, `wu` or `cube`.
    pub method: &'static str,
    /// The parameters, as text.
    pub params: String,
    /// The associative palette's parameters.
    pub associative: Option<Params>,
    /// Whether these are the scene's own settings (RAY's run).
    pub scene_settings: bool,
    /// `Colors used : N`, the associative palette's counter.
    pub colors_used: Option<u32>,
    /// The errors.
    pub metrics: Metrics,
    /// Run time of the quantiser (best of the repeats), milliseconds.
    pub time_ms: f64,
    /// Passes over the picture: 1 decides each pixel as it comes.
    pub passes: u32,
    /// Whether it can run while the picture is traced, pixel by pixel,
    /// without keeping the true-colour picture.
    pub online: bool,
    /// Working memory beyond the screen, bytes: the associative table, or
    /// the whole true-colour picture the offline methods need first.
    pub memory_bytes: usize,
}

/// The whole study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Study {
    /// Screen width.
    pub width: usize,
    /// Screen height.
    pub height: usize,
    /// Time to trace the picture (f32, single thread), milliseconds.
    pub trace_ms: f64,
    /// The rows: the associative sweep, then the offline quantisers.
    pub rows: Vec<Row>,
}

/// The pictures of a study, for the contact sheet and for tests.
#[derive(Debug, Clone)]
pub struct Pictures {
    /// The true-colour picture.
    pub picture: Picture,
    /// The associative palette with the scene's settings.
    pub own: Indexed,
    /// The scene's settings (`Spread 7 Search 3 A 63 A0 10`).
    pub own_params: String,
    /// The associative row with the lowest mean CIEDE2000.
    pub best_associative: (String, Indexed),
    /// NeuQuant, Wu, cube.
    pub peers: Vec<(String, Indexed)>,
}

/// How many times each quantiser runs; the best time counts.
const REPEATS: usize = 3;

#[allow(clippy::expect_used, reason = "REPEATS > 0")]
fn timed<T>(mut f: impl FnMut() -> T) -> (T, Duration) {
    let mut best = Duration::MAX;
    let mut out = None;
    for _ in 0..REPEATS {
        let t = Instant::now();
        let v = f();
        best = best.min(t.elapsed());
        out = Some(v);
    }
    (out.expect("REPEATS > 0"), best)
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Traces `scene` (f32, the faithful port) in `RayTrace`'s raster order.
pub fn trace(scene: &Scene) -> Result<(Vec<Color<f32>>, Picture, Duration), StudyError> {
    trace_observed(scene, &mut |_| {})
}

/// [`trace`], telling `on_row` the number of rows done after each row.
fn trace_observed(
    scene: &Scene,
    on_row: &mut dyn FnMut(usize),
) -> Result<(Vec<Color<f32>>, Picture, Duration), StudyError> {
    let mode = scene
        .render
        .vesa_mode()
        .ok_or(StudyError::Mode(scene.render.mode))?;
    let (w, h) = (mode.width as usize, mode.height as usize);
    let world: World<f32> = scene.world();
    let t = Instant::now();
    let mut colors = Vec::with_capacity(w * h);
    for (row, z) in (1..=h as i32).rev().enumerate() {
        for x in 0..w as i32 {
            colors.push(world.pixel(x, z));
        }
        on_row(row + 1);
    }
    let took = t.elapsed();
    let rgb = colors
        .iter()
        .flat_map(|c| {
            let [b, g, r] = c.tga_bgr();
            [r, g, b]
        })
        .collect();
    Ok((
        colors,
        Picture {
            width: w,
            height: h,
            rgb,
        },
        took,
    ))
}

fn describe(p: &Params) -> String {
    format!(
        "Spread {} Search {} A {} A0 {}",
        p.spread, p.search, p.a, p.a0
    )
}

/// Runs the study of `scene`'s picture.
pub fn run(scene: &Scene, sweep: &Sweep) -> Result<(Study, Pictures), StudyError> {
    run_observed(scene, sweep, &mut |_, _| {})
}

/// The steps of the study of `scene` with `sweep`, as [`run_observed`]
/// counts them: one per row of the trace, one per palette run.
pub fn steps(scene: &Scene, sweep: &Sweep) -> usize {
    let (_, h) = scene.render.resolution();
    h as usize + params(scene, sweep).len() + PEERS
}

/// The modern quantisers the study runs after the sweep.
const PEERS: usize = 3;

/// The scene's own settings first, then the sweep's, each once.
fn params(scene: &Scene, sweep: &Sweep) -> Vec<Params> {
    let own_params = Params {
        spread: scene.render.spread,
        search: scene.render.search,
        a: scene.render.palette_size,
        a0: scene.render.visibility,
    };
    let mut params = vec![own_params];
    for &a in &sweep.sizes {
        for &a0 in sweep.visibilities.iter().filter(|&&a0| a0 <= a) {
            for &spread in &sweep.spreads {
                for &search in &sweep.searches {
                    let p = Params {
                        spread,
                        search,
                        a,
                        a0,
                    };
                    if !params.contains(&p) {
                        params.push(p);
                    }
                }
            }
        }
    }
    params
}

/// [`run`], telling `on_step` the steps done and their number (see
/// [`steps`]) after each step.
#[allow(clippy::expect_used, reason = "the scene's own row is always run")]
pub fn run_observed(
    scene: &Scene,
    sweep: &Sweep,
    on_step: &mut dyn FnMut(usize, usize),
) -> Result<(Study, Pictures), StudyError> {
    if scene.render.bw {
        return Err(StudyError::Gray);
    }
    let total = steps(scene, sweep);
    let (colors, picture, trace_time) = trace_observed(scene, &mut |row| on_step(row, total))?;
    let mut done = picture.height;
    let (w, h) = (picture.width, picture.height);
    let reference = Reference::new(&picture);
    let params = params(scene, sweep);
    let own_params = params[0];
    let mut rows = Vec::new();
    let mut own = None;
    let mut best: Option<(f64, String, Indexed)> = None;
    for p in params {
        let (result, took) = timed(|| associative::run(&colors, w, h, p));
        let (indexed, colors_used) = result?;
        let metrics = reference.measure(&indexed);
        let text = describe(&p);
        if best
            .as_ref()
            .is_none_or(|(de, _, _)| metrics.mean_de2000 < *de)
        {
            best = Some((metrics.mean_de2000, text.clone(), indexed.clone()));
        }
        rows.push(Row {
            method: "associative",
            params: text,
            associative: Some(p),
            scene_settings: p == own_params,
            colors_used: Some(colors_used),
            metrics,
            time_ms: ms(took),
            passes: 1,
            online: true,
            memory_bytes: (p.a + 1).pow(3),
        });
        if p == own_params {
            own = Some(indexed);
        }
        done += 1;
        on_step(done, total);
    }
    let picture_bytes = 3 * w * h;
    let mut peer_pictures = Vec::new();
    let mut peer = |method: &'static str,
                    params: &str,
                    passes: u32,
                    online: bool,
                    memory: usize,
                    f: &dyn Fn(&Picture) -> Indexed| {
        let (indexed, took) = timed(|| f(&picture));
        rows.push(Row {
            method,
            params: params.to_string(),
            associative: None,
            scene_settings: false,
            colors_used: None,
            metrics: reference.measure(&indexed),
            time_ms: ms(took),
            passes,
            online,
            memory_bytes: memory,
        });
        peer_pictures.push((format!("{method} {params}"), indexed));
        done += 1;
        on_step(done, total);
    };
    peer(
        "neuquant",
        "samplefac 10, 256 colours",
        2,
        false,
        picture_bytes,
        &|p| peers::neuquant(p, 10),
    );
    peer(
        "wu",
        "16x32x16 bins, 256 colours",
        2,
        false,
        picture_bytes,
        &peers::wu,
    );
    peer("cube", "6x6x6, 216 colours", 1, true, 0, &peers::cube);
    let (_, best_text, best_indexed) = best.expect("at least the scene's own row");
    Ok((
        Study {
            width: w,
            height: h,
            trace_ms: ms(trace_time),
            rows,
        },
        Pictures {
            picture,
            own: own.expect("the scene's own row is run"),
            own_params: describe(&own_params),
            best_associative: (best_text, best_indexed),
            peers: peer_pictures,
        },
    ))
}

impl Study {
    /// The row of the scene's own settings.
    #[allow(
        clippy::expect_used,
        reason = "the study always runs the scene's settings"
    )]
    pub fn own_row(&self) -> &Row {
        self.rows
            .iter()
            .find(|r| r.scene_settings)
            .expect("the study always runs the scene's settings")
    }

    /// The table as text, with what it shows about online quantisation.
    pub fn to_text(&self) -> String {
        let mut out = format!(
            "{}x{} picture, traced in {:.0} ms (f32, one thread). Every palette is shown through the 6-bit DAC and measured against the TGA picture.\n\n",
            self.width, self.height, self.trace_ms
        );
        out.push_str(&format!(
            "{:<12} {:<30} {:>7} {:>7} {:>8} {:>9} {:>8} {:>6} {:>6} {:>9}\n",
            "method",
            "parameters",
            "colours",
            "black",
            "PSNR dB",
            "mean dE00",
            "time ms",
            "passes",
            "online",
            "memory"
        ));
        for r in &self.rows {
            out.push_str(&format!(
                "{:<12} {:<30} {:>7} {:>7} {:>8.2} {:>9.3} {:>8.1} {:>6} {:>6} {:>9}\n",
                if r.scene_settings {
                    "associative*"
                } else {
                    r.method
                },
                r.params,
                r.metrics.colors_on_screen,
                r.metrics.black_pixels,
                r.metrics.psnr,
                r.metrics.mean_de2000,
                r.time_ms,
                r.passes,
                if r.online { "yes" } else { "no" },
                r.memory_bytes
            ));
        }
        let own = self.own_row();
        out.push_str(&format!(
            "\n* the scene's own settings, RAY's run: Colors used : {} ({} entries on screen, {} pixels black)\n",
            own.colors_used.unwrap_or(0),
            own.metrics.colors_on_screen,
            own.metrics.black_pixels
        ));
        let find = |m: &str| self.rows.iter().find(|r| r.method == m);
        // The first of equals wins, as in the sweep's order.
        let best_by = |better: &dyn Fn(&Row, &Row) -> bool| {
            self.rows
                .iter()
                .filter(|r| r.method == "associative")
                .fold(own, |b, r| if better(r, b) { r } else { b })
        };
        let best_psnr = best_by(&|r, b| r.metrics.psnr > b.metrics.psnr);
        let best_de = best_by(&|r, b| r.metrics.mean_de2000 < b.metrics.mean_de2000);
        if let (Some(nq), Some(wu), Some(cube)) = (find("neuquant"), find("wu"), find("cube")) {
            let share = 100.0 * own.time_ms / self.trace_ms.max(1e-9);
            out.push_str(&format!(
                "\nWhere the online, one-pass design pays (columns passes, online, memory, time): the associative palette\n\
                 decides each pixel the moment it is traced, so the screen fills row by row during the trace; its whole cost\n\
                 is {:.1} ms ({share:.0}% of the trace) and a {}-byte table. NeuQuant ({:.1} ms) and Wu ({:.1} ms) can start\n\
                 only after the trace, and need the whole {}-byte true-colour picture: more than the 640 KiB of a DOS\n\
                 machine's conventional memory.\n",
                own.time_ms,
                own.memory_bytes,
                nq.time_ms,
                wu.time_ms,
                nq.memory_bytes,
            ));
            out.push_str(&format!(
                "Where it costs: NeuQuant and Wu, seeing the whole picture, are {:+.1} and {:+.1} dB of PSNR above RAY's own run\n\
                 ({:.3} and {:.3} mean dE00 against {:.3}; {} and {} black pixels against {}). Over the sweep, the best\n\
                 associative PSNR is {:.2} dB ({}; {:.3} dE00, {} black) and the best mean dE00 is {:.3}\n\
                 ({}; {:.2} dB, {} black). The fixed 6x6x6 cube, the other one-pass method, scores {:.2} dB and\n\
                 {:.3} dE00.\n",
                nq.metrics.psnr - own.metrics.psnr,
                wu.metrics.psnr - own.metrics.psnr,
                nq.metrics.mean_de2000,
                wu.metrics.mean_de2000,
                own.metrics.mean_de2000,
                nq.metrics.black_pixels,
                wu.metrics.black_pixels,
                own.metrics.black_pixels,
                best_psnr.metrics.psnr,
                best_psnr.params,
                best_psnr.metrics.mean_de2000,
                best_psnr.metrics.black_pixels,
                best_de.metrics.mean_de2000,
                best_de.params,
                best_de.metrics.psnr,
                best_de.metrics.black_pixels,
                cube.metrics.psnr,
                cube.metrics.mean_de2000,
            ));
        }
        out
    }
}
