//! A whole run of RAY with its output files: what `vesaray render` does.
//!
//! The run is `RayTrace` as the original runs it when given a file name
//! (no key wait, no palette display), on RAYSVGA over the card model.
//! Every output file is created before tracing starts (after checking
//! that none of them is an input or another output) and they are renamed
//! into place together, only when the whole run has succeeded.

use crate::scene::quote::quote_path;
use std::io::Write;
use std::path::{Path, PathBuf};

use image::codecs::png::PngEncoder;
use image::{ExtendedColorType, ImageEncoder};

use crate::live::animation::{animate_run, AnimationError, GifPace};
use crate::paths::engine::Engine;
use crate::ray::raytrace::{Ending, RayTraceError, RunSummary, TgaRows};
use crate::ray::{Capture, RaySvga};
use crate::run::output::{commit_all, OutputError, PendingFile, Plan, PlanError};
use crate::scene::Scene;
use crate::tga;
use crate::vesa::screen::capture_frame;
use crate::vesa::CardConfig;

/// The files a run writes (each optional).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Outputs {
    /// The TGA file (type 2, or type 1 in grey mode).
    pub tga: Option<PathBuf>,
    /// The TGA's picture as PNG: the true colour (`min(255,(int)I)` per
    /// channel), or the grey bytes in grey mode.
    pub png: Option<PathBuf>,
    /// What the screen shows (VRAM through the DAC) as PNG.
    pub screen_png: Option<PathBuf>,
    /// The displayed page of video memory.
    pub vram: Option<PathBuf>,
    /// The DAC's 768 six-bit values.
    pub dac: Option<PathBuf>,
    /// The run as an animated GIF ([`crate::live::animation`]).
    pub gif: Option<PathBuf>,
    /// The pace of the GIF.
    pub gif_pace: GifPace,
}

impl Outputs {
    /// The files asked for, with the option that names each.
    pub fn named(&self) -> Vec<(&'static str, &PathBuf)> {
        [
            ("--tga", &self.tga),
            ("--png", &self.png),
            ("--screen-png", &self.screen_png),
            ("--vram", &self.vram),
            ("--dac", &self.dac),
            ("--gif", &self.gif),
        ]
        .into_iter()
        .filter_map(|(name, p)| p.as_ref().map(|p| (name, p)))
        .collect()
    }

    /// The plan of a run writing these files and reading `inputs` (what
    /// each is, its path).
    pub fn plan(&self, inputs: &[(&str, &Path)]) -> Plan {
        let mut plan = Plan::new();
        for (what, path) in inputs {
            plan.input(*what, path);
        }
        for (option, path) in self.named() {
            plan.output(option, path);
        }
        plan
    }
}

/// Why a run failed. [`exit_code`](RenderError::exit_code) says how the
/// command line reports it.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The run could not start or went wrong in the emulated program.
    #[error(transparent)]
    Run(#[from] RayTraceError),
    /// An output file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// An output is an input or another output, or cannot be created.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The GIF would pass its limits (`live::animation::MAX_GIF_FRAMES`,
    /// `MAX_GIF_BYTES`): nothing is put in place.
    #[error("{}: {message}", quote_path(path))]
    GifTooLarge {
        /// The GIF file.
        path: PathBuf,
        /// What limit.
        message: String,
    },
    /// Encoding a PNG failed.
    #[error("{}: {message}", quote_path(path))]
    Png {
        /// The PNG file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
}

impl RenderError {
    /// 2 for bad input (the mode cannot be set, an impossible palette), 1
    /// for I/O failures.
    pub fn exit_code(&self) -> i32 {
        match self {
            RenderError::Run(RayTraceError::Tga(_)) => 1,
            RenderError::Run(_) => 2,
            RenderError::Output(_) | RenderError::Png { .. } => 1,
            RenderError::GifTooLarge { .. } => 2,
            RenderError::Plan(e) => i32::from(e.exit_code()),
        }
    }
}

/// What a finished run leaves.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// `Colors used : N`.
    pub summary: RunSummary,
    /// The screen just before `VESA_Close` (its video memory only if
    /// `--vram` or `--screen-png` was asked for: empty otherwise).
    pub capture: Capture,
    /// The true-colour image, R,G,B, if `--png` was asked for in colour
    /// mode (a grey run's PNG is made from its TGA rows).
    pub true_color: Option<Vec<u8>>,
}

/// Renders `scene` on a card built as `card`, writing `outputs`, with the
/// default engine (the fast path, byte-identical to the faithful port).
pub fn render(scene: &Scene, card: CardConfig, outputs: &Outputs) -> Result<Rendered, RenderError> {
    render_with(scene, card, outputs, &Engine::default())
}

/// [`render`] with the tracer chosen by `engine` (`--faithful`,
/// `--precision`, `--threads`).
pub fn render_with(
    scene: &Scene,
    card: CardConfig,
    outputs: &Outputs,
    engine: &Engine,
) -> Result<Rendered, RenderError> {
    render_reading(scene, card, &[], outputs, engine)
}

/// [`render_with`] for a run that read `inputs` (what each is, its path:
/// `("the scene file", path)`): no output may be one of them or another
/// output, which is checked before anything is written.
pub fn render_reading(
    scene: &Scene,
    card: CardConfig,
    inputs: &[(&str, &Path)],
    outputs: &Outputs,
    engine: &Engine,
) -> Result<Rendered, RenderError> {
    render_observed(scene, card, inputs, outputs, engine, &mut |_| {})
}

/// [`render_reading`] telling `on_row` the number of rows done after
/// each row of the run (for a progress display).
#[allow(
    clippy::expect_used,
    reason = "RayTrace always closes the screen, which leaves the capture"
)]
pub fn render_observed(
    scene: &Scene,
    card: CardConfig,
    inputs: &[(&str, &Path)],
    outputs: &Outputs,
    engine: &Engine,
    on_row: &mut dyn FnMut(u32),
) -> Result<Rendered, RenderError> {
    // Every output is opened before the run starts: an unwritable path
    // fails at once, and nothing is renamed into place unless all succeed.
    let mut files = outputs.plan(inputs).open()?;
    let tga_file = files.take("--tga");
    let mut png_file = files.take("--png");
    let mut screen_file = files.take("--screen-png");
    let mut vram_file = files.take("--vram");
    let mut dac_file = files.take("--dac");
    let mut gif_file = files.take("--gif");

    let mut svga = RaySvga::new(card);
    // The displayed page is read back only for the files made from it.
    svga.set_page_capture(outputs.vram.is_some() || outputs.screen_png.is_some());
    let (width, height) = scene.render.resolution();
    let kind = tga::Kind::for_bw(scene.render.bw);
    // The PNG shows the TGA's picture: the true colour, or in grey mode
    // the grey bytes the TGA rows carry.
    let keep_rgb = outputs.png.is_some() && !scene.render.bw;
    let mut grey = (outputs.png.is_some() && scene.render.bw).then(Vec::new);
    let (summary, true_color, tga_file) = match tga_file {
        Some(file) => {
            let path = file.path().to_path_buf();
            let mut writer =
                tga::Writer::new(file, kind, width, height).map_err(|e| OutputError {
                    path: path.clone(),
                    source: e,
                })?;
            let (summary, rgb) = engine
                .trace(
                    scene,
                    &mut svga,
                    &mut KeepGrey::new(&mut writer, &mut grey, on_row),
                    keep_rgb,
                    Ending::File,
                )
                .map_err(|e| match e {
                    RayTraceError::Tga(source) => RenderError::Output(OutputError {
                        path: path.clone(),
                        source,
                    }),
                    e => RenderError::Run(e),
                })?;
            let file = writer
                .finish()
                .map_err(|source| OutputError { path, source })?;
            (summary, rgb, Some(file))
        }
        None => {
            let (summary, rgb) = engine.trace(
                scene,
                &mut svga,
                &mut KeepGrey::new(&mut (), &mut grey, on_row),
                keep_rgb,
                Ending::File,
            )?;
            (summary, rgb, None)
        }
    };
    let capture = svga
        .take_capture()
        .expect("RayTrace always closes the screen");

    // Every file is written in full before any is put into place.
    if let (Some(file), Some(rgb)) = (png_file.as_mut(), &true_color) {
        encode_png(file, rgb, width as u32, height as u32)?;
    }
    if let (Some(file), Some(grey)) = (png_file.as_mut(), &grey) {
        encode_png_as(
            file,
            grey,
            width as u32,
            height as u32,
            ExtendedColorType::L8,
        )?;
    }
    if let Some(file) = screen_file.as_mut() {
        encode_screen_png(file, &capture)?;
    }
    if let Some(file) = vram_file.as_mut() {
        file.write_all(&capture.vram).map_err(|e| file.error(e))?;
    }
    if let Some(file) = dac_file.as_mut() {
        let bytes: Vec<u8> = capture.dac.iter().flatten().copied().collect();
        file.write_all(&bytes).map_err(|e| file.error(e))?;
    }
    if let Some(file) = gif_file.as_mut() {
        write_gif(scene, card, file, &outputs.gif_pace)?;
    }
    commit_all(
        [
            tga_file,
            png_file,
            screen_file,
            vram_file,
            dac_file,
            gif_file,
        ]
        .into_iter()
        .flatten(),
    )?;
    Ok(Rendered {
        summary,
        capture,
        true_color,
    })
}

/// Writes the run of `scene` as an animated GIF into `file` (not
/// committed).
fn write_gif(
    scene: &Scene,
    card: CardConfig,
    file: &mut PendingFile,
    pace: &GifPace,
) -> Result<(), RenderError> {
    let path = file.path().to_path_buf();
    let output = |source| {
        RenderError::Output(OutputError {
            path: path.clone(),
            source,
        })
    };
    let out = std::io::BufWriter::with_capacity(1 << 16, &mut *file);
    let mut out = animate_run(scene, card, out, pace).map_err(|e| match e {
        AnimationError::Run(e) => RenderError::Run(e),
        e @ AnimationError::TooLarge => RenderError::GifTooLarge {
            path: path.clone(),
            message: e.to_string(),
        },
        AnimationError::Encode(gif::EncodingError::Io(e)) => output(e),
        AnimationError::Encode(e) => output(std::io::Error::other(e.to_string())),
    })?;
    out.flush().map_err(output)
}

/// Encodes R,G,B bytes as a PNG into `file` and commits it.
pub fn write_png(
    mut file: PendingFile,
    rgb: &[u8],
    width: u32,
    height: u32,
) -> Result<(), RenderError> {
    encode_png(&mut file, rgb, width, height)?;
    file.commit()?;
    Ok(())
}

/// Encodes R,G,B bytes as a PNG into `file` (not committed: see
/// [`commit_all`]).
pub fn encode_png(
    file: &mut PendingFile,
    rgb: &[u8],
    width: u32,
    height: u32,
) -> Result<(), RenderError> {
    encode_png_as(file, rgb, width, height, ExtendedColorType::Rgb8)
}

/// Encodes what the screen of `capture` shows (video memory through the
/// DAC, `--screen-png`) as a PNG into `file`.
pub fn encode_screen_png(file: &mut PendingFile, capture: &Capture) -> Result<(), RenderError> {
    let frame = capture_frame(capture);
    encode_png(
        file,
        &frame.to_rgb(),
        frame.width as u32,
        frame.height as u32,
    )
}

/// Encodes `pixels` of colour type `color` as a PNG into `file`.
fn encode_png_as(
    file: &mut PendingFile,
    pixels: &[u8],
    width: u32,
    height: u32,
    color: ExtendedColorType,
) -> Result<(), RenderError> {
    let path = file.path().to_path_buf();
    PngEncoder::new(file)
        .write_image(pixels, width, height, color)
        .map_err(|e| RenderError::Png {
            path,
            message: e.to_string(),
        })
}

/// The TGA rows of a run passed on to `inner`, each also appended to
/// `grey` if kept: a grey run's rows are its grey bytes, the PNG's
/// picture; `on_row` is told the rows done.
struct KeepGrey<'a, T> {
    inner: &'a mut T,
    grey: &'a mut Option<Vec<u8>>,
    on_row: &'a mut dyn FnMut(u32),
    rows: u32,
}

impl<'a, T> KeepGrey<'a, T> {
    fn new(
        inner: &'a mut T,
        grey: &'a mut Option<Vec<u8>>,
        on_row: &'a mut dyn FnMut(u32),
    ) -> Self {
        KeepGrey {
            inner,
            grey,
            on_row,
            rows: 0,
        }
    }
}

impl<T: TgaRows> TgaRows for KeepGrey<'_, T> {
    fn write_row(&mut self, row: &[u8]) -> std::io::Result<()> {
        if let Some(grey) = self.grey.as_mut() {
            grey.extend_from_slice(row);
        }
        self.inner.write_row(row)?;
        self.rows += 1;
        (self.on_row)(self.rows);
        Ok(())
    }
}
