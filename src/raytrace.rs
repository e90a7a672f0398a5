//! Port of `Scene::RayTrace`: the raster loop that turns true colours into
//! screen bytes (associative palette or grey scale), writes each row to
//! the screen and to the TGA file, and ends the run as the original does.

use std::io;

use crate::palette::{AssociativePalette, PaletteError};
use crate::real::Real;
use crate::scene::RenderSettings;
use crate::trace::{Color, World};
use crate::vesa::{RayScreen, SetModeError};

/// Computes the true colours of one screen row. The faithful source is
/// [`World`] itself (pixel by pixel, in order); faster sources must give
/// the same values.
pub trait RowSource<R> {
    /// Fills `out` (one entry per column `X = 0..GetMaxX`) for world
    /// height `z` (`Z` runs from `GetMaxY` down to 1).
    fn row(&mut self, z: i32, out: &mut [Color<R>]);
}

impl<R: Real> RowSource<R> for &World<R> {
    fn row(&mut self, z: i32, out: &mut [Color<R>]) {
        for (x, c) in out.iter_mut().enumerate() {
            *c = self.pixel(x as i32, z);
        }
    }
}

/// A [`RowSource`] that forwards the rows of `inner` and, if `rgb` is
/// `Some`, keeps their true-colour bytes (R, G, B of [`Color::tga_bgr`]).
pub struct KeepTrueColor<'a, S: ?Sized> {
    /// The rows.
    pub inner: &'a mut S,
    /// The bytes kept so far, if asked for.
    pub rgb: Option<Vec<u8>>,
}

impl<R: Real, S: RowSource<R> + ?Sized> RowSource<R> for KeepTrueColor<'_, S> {
    fn row(&mut self, z: i32, out: &mut [Color<R>]) {
        self.inner.row(z, out);
        if let Some(rgb) = &mut self.rgb {
            for c in out.iter() {
                let [b, g, r] = c.tga_bgr();
                rgb.extend_from_slice(&[r, g, b]);
            }
        }
    }
}

/// Where the TGA rows go (`TGAFile::WritePixel`).
pub trait TgaRows {
    /// One row: B,G,R triples in colour mode, grey bytes in grey mode.
    fn write_row(&mut self, row: &[u8]) -> io::Result<()>;
}

impl TgaRows for () {
    fn write_row(&mut self, _row: &[u8]) -> io::Result<()> {
        Ok(())
    }
}

impl<W: io::Write> TgaRows for crate::tga::Writer<W> {
    fn write_row(&mut self, row: &[u8]) -> io::Result<()> {
        crate::tga::Writer::write_row(self, row)
    }
}

/// How `RayTrace` ends: with a file name (no key wait, no palette display)
/// or without one (wait for a key, show the palette, wait again).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ending {
    /// `FileName != NULL`: activate, beep, close.
    File,
    /// `FileName == NULL`: activate, beep, wait, `VESA_ShowPalette`, wait,
    /// close.
    Interactive,
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RayTraceError {
    /// `VESA_SetMode` failed (RAY's `Error` line).
    #[error(transparent)]
    SetMode(#[from] SetModeError),
    /// The palette configuration is impossible.
    #[error(transparent)]
    Palette(#[from] PaletteError),
    /// The mode is not one RAY knows.
    #[error("mode {0:#x} is not a 256-colour VESA mode")]
    Mode(u16),
    /// Writing the TGA file failed.
    #[error("writing the TGA file: {0}")]
    Tga(#[from] io::Error),
}

/// The result of a run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunSummary {
    /// `AssociativeAllocated`, printed as `Colors used : N`.
    pub colors_used: u32,
}

impl RunSummary {
    /// The line the original prints at the end.
    pub fn colors_line(&self) -> String {
        format!("Colors used : {}", self.colors_used)
    }
}

/// Port of `Scene::RayTrace(Mode, GetMaxX, GetMaxY, BW, FileName, Spread,
/// Search)`.
pub fn ray_trace<R: Real>(
    settings: &RenderSettings,
    rows: &mut impl RowSource<R>,
    screen: &mut impl RayScreen,
    tga: &mut impl TgaRows,
    ending: Ending,
) -> Result<RunSummary, RayTraceError> {
    let mode = settings
        .vesa_mode()
        .ok_or(RayTraceError::Mode(settings.mode))?;
    let (width, height) = (mode.width, mode.height);
    let mut palette = AssociativePalette::new(settings.palette_size, settings.visibility)?;
    screen.set_mode(settings.mode, width, height)?;
    if settings.bw {
        screen.load_bw_palette();
    } else {
        screen.load_black_palette();
    }
    screen.activate_palette();
    let w = width as usize;
    let mut colors = vec![Color::<R>::default(); w];
    let mut screen_line = vec![0u8; w];
    let mut tga_line = vec![0u8; if settings.bw { w } else { 3 * w }];
    // The colour associated last and its index. `Associate` of an equal
    // colour gives the same byte and calls nothing: the table only ever
    // fills empty cells, so a cell that held or received an index keeps it,
    // and a full palette never changes again. (Equal is `==`: NaN never
    // repeats; +0 and -0 give the same cell and DAC values.)
    let mut last: Option<(Color<R>, u8)> = None;
    for z in (1..=height as i32).rev() {
        rows.row(z, &mut colors);
        if settings.bw {
            for (x, c) in colors.iter().enumerate() {
                let g = c.gray_byte();
                screen_line[x] = g;
                tga_line[x] = g;
            }
        } else {
            for (x, c) in colors.iter().enumerate() {
                screen_line[x] = match last {
                    Some((color, index)) if color == *c => index,
                    _ => {
                        let index = palette.associate(c, settings.spread, settings.search, screen);
                        last = Some((*c, index));
                        index
                    }
                };
                tga_line[3 * x..3 * x + 3].copy_from_slice(&c.tga_bgr());
            }
        }
        screen.write_pixel(0, (height as i32 - z) as u16, &screen_line);
        tga.write_row(&tga_line)?;
    }
    screen.activate_palette();
    screen.beep();
    if ending == Ending::Interactive {
        screen.wait_key();
        screen.show_palette();
        screen.wait_key();
    }
    screen.close();
    Ok(RunSummary {
        colors_used: palette.allocated(),
    })
}
