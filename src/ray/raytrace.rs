//! Port of `Scene::RayTrace`: the raster loop that turns true colours into
//! screen bytes (associative palette or grey scale), writes each row to
//! the screen and to the TGA file, and ends the run as the original does.

use std::io;

use crate::ray::palette::{AssociativePalette, CellIndexer, PaletteError};
use crate::ray::real::Real;
use crate::ray::trace::{Color, Features, Tracer};
use crate::ray::{RayScreen, SetModeError};
use crate::vesa::VesaMode;

/// Computes the true colours of one screen row. Every [`Tracer`] is one
/// (the port, [`World`](crate::ray::trace::World), pixel by pixel, in
/// order); faster sources must give the same values.
pub trait RowSource<R> {
    /// Fills `out` (one entry per column `X = 0..GetMaxX`) for world
    /// height `z` (`Z` runs from `GetMaxY` down to 1).
    fn row(&mut self, z: i32, out: &mut [Color<R>]);

    /// The colours of row `z`, as [`row`](Self::row) gives them: filled
    /// into `scratch` (`GetMaxX` entries), or a row the source already
    /// holds, without a copy.
    fn row_ref<'r>(&'r mut self, z: i32, scratch: &'r mut [Color<R>]) -> &'r [Color<R>] {
        self.row(z, scratch);
        scratch
    }

    /// The colours of row `z`, as [`row_ref`](Self::row_ref) gives them,
    /// and its bytes if the source made them along with the colours
    /// (see [`PreparedRow`]; `None`: the driver makes them).
    fn row_prepared<'r>(
        &'r mut self,
        z: i32,
        scratch: &'r mut [Color<R>],
    ) -> (&'r [Color<R>], Option<PreparedRow<'r>>) {
        (self.row_ref(z, scratch), None)
    }
}

/// What a [`RowSource`] that traces rows ahead (on other threads) should
/// make of each row besides its colours, so that the sequential driver
/// only runs over bytes: [`prepare_row`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Prepare {
    /// Nothing (the driver makes the bytes from the colours).
    Nothing,
    /// Colour mode: the B,G,R TGA bytes and each pixel's palette cell.
    Color(CellIndexer),
    /// Grey mode: the grey bytes (the TGA row and the screen row).
    Grey,
}

impl Prepare {
    /// What a run with `settings` can use.
    pub fn for_settings(settings: &RenderSettings) -> Prepare {
        if settings.bw {
            Prepare::Grey
        } else {
            Prepare::Color(CellIndexer::new(settings.palette_size, settings.visibility))
        }
    }

    /// TGA bytes per pixel (0: nothing made).
    pub fn tga_bytes(&self) -> usize {
        match self {
            Prepare::Nothing => 0,
            Prepare::Color(_) => 3,
            Prepare::Grey => 1,
        }
    }
}

/// The bytes of one row made where the row was traced ([`prepare_row`]).
#[derive(Debug, Clone, Copy)]
pub struct PreparedRow<'r> {
    /// What they are.
    pub kind: &'r Prepare,
    /// The TGA row: B,G,R triples (`min(255,(int)I.B)`, ...), or the grey
    /// bytes.
    pub tga: &'r [u8],
    /// Colour mode: each pixel's cell, an offset in the palette's table
    /// ([`CellIndexer::offsets`]).
    pub cells: &'r [u32],
    /// Every pixel of the row has the colour, the TGA bytes and the cell
    /// of its first pixel.
    pub uniform: bool,
}

/// The TGA bytes of a colour-mode pixel and its `(int)` channels (R, G,
/// B), the cell key of [`color_row`].
#[inline(always)]
fn bytes_and_key<R: Real>(c: &Color<R>) -> ([u8; 3], [i32; 3]) {
    let k = [c.r.to_c_int(), c.g.to_c_int(), c.b.to_c_int()];
    (tga_bytes(k[0], k[1], k[2]), k)
}

/// The TGA bytes (B,G,R: `min(255,(int)I.B)`, ...) of a pixel whose
/// `(int)` channels are `r, g, b`.
#[inline(always)]
fn tga_bytes(r: i32, g: i32, b: i32) -> [u8; 3] {
    [b.min(255) as u8, g.min(255) as u8, r.min(255) as u8]
}

/// Where the thread that traces a row puts its bytes: what to make
/// ([`Prepare`]) and the row's TGA bytes and palette cells.
#[derive(Debug)]
pub struct RowBytes<'a> {
    /// What to make.
    pub prepare: &'a Prepare,
    /// The row's TGA bytes (3 per pixel in colour mode, 1 in grey).
    pub tga: &'a mut [u8],
    /// Each pixel's palette cell (colour mode; empty otherwise).
    pub cells: &'a mut [u32],
}

impl RowBytes<'_> {
    /// Makes the bytes of `colors` ([`prepare_row`]).
    pub fn fill<R: Real>(self, colors: &[Color<R>]) {
        prepare_row(self.prepare, colors, self.tga, self.cells);
    }
}

/// Makes the bytes of `colors` for `kind`: the TGA row into `tga`
/// ([`Prepare::tga_bytes`] per pixel) and, in colour mode, each pixel's
/// cell into `cells` (one per pixel).
pub fn prepare_row<R: Real>(
    kind: &Prepare,
    colors: &[Color<R>],
    tga: &mut [u8],
    cells: &mut [u32],
) {
    match kind {
        Prepare::Nothing => {}
        Prepare::Grey => {
            for (c, t) in colors.iter().zip(tga) {
                *t = c.gray_byte();
            }
        }
        Prepare::Color(indexer) => {
            // Less than one chunk of 16 is made without asking the CPU
            // (the first ask runs `cpuid`, which a virtual machine traps:
            // tens of microseconds); the integer arithmetic is the same.
            #[cfg(target_arch = "x86_64")]
            if colors.len() >= 16 && std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked just above).
                unsafe { prepare_color_avx2(indexer, colors, tga, cells) };
                return;
            }
            prepare_color(indexer, colors, tga, cells);
        }
    }
}

/// [`prepare_color`] compiled for AVX2 (integer arithmetic only: the same
/// results).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn prepare_color_avx2<R: Real>(
    indexer: &CellIndexer,
    colors: &[Color<R>],
    tga: &mut [u8],
    cells: &mut [u32],
) {
    prepare_color(indexer, colors, tga, cells)
}

/// The colour-mode part of [`prepare_row`], 16 pixels at a time: the
/// `(int)` channels, then the cells and TGA bytes from them.
#[inline(always)]
fn prepare_color<R: Real>(
    indexer: &CellIndexer,
    colors: &[Color<R>],
    tga: &mut [u8],
    cells: &mut [u32],
) {
    const N: usize = 16;
    let (tga, _) = tga.as_chunks_mut::<3>();
    for ((cs, ts), ats) in colors
        .chunks(N)
        .zip(tga.chunks_mut(N))
        .zip(cells.chunks_mut(N))
    {
        let mut k = [[0i32; N]; 3];
        for (i, c) in cs.iter().enumerate() {
            k[0][i] = c.r.to_c_int();
            k[1][i] = c.g.to_c_int();
            k[2][i] = c.b.to_c_int();
        }
        let at = indexer.offsets(&k);
        for (i, (t, a)) in ts.iter_mut().zip(ats).enumerate() {
            *t = tga_bytes(k[0][i], k[1][i], k[2][i]);
            *a = at[i];
        }
    }
}

impl<R: Real, T: Tracer<R>> RowSource<R> for &T {
    fn row(&mut self, z: i32, out: &mut [Color<R>]) {
        self.row_into(z, out);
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
        keep(&mut self.rgb, out);
    }

    fn row_prepared<'r>(
        &'r mut self,
        z: i32,
        scratch: &'r mut [Color<R>],
    ) -> (&'r [Color<R>], Option<PreparedRow<'r>>) {
        let (row, prepared) = self.inner.row_prepared(z, scratch);
        keep(&mut self.rgb, row);
        (row, prepared)
    }
}

/// Appends the R, G, B bytes of `row` to `rgb`, if kept.
fn keep<R: Real>(rgb: &mut Option<Vec<u8>>, row: &[Color<R>]) {
    if let Some(rgb) = rgb {
        for c in row {
            let [b, g, r] = c.tga_bgr();
            rgb.extend_from_slice(&[r, g, b]);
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
    /// The mode is not one RAY knows.
    #[error("mode {0:#x} is not a 256-colour VESA mode")]
    Mode(u16),
    /// The palette configuration is impossible.
    #[error(transparent)]
    Palette(#[from] PaletteError),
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

/// `RayTrace`'s arguments and RAY.H's constants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderSettings {
    /// `Mode` (its resolution gives `GetMaxX`, `GetMaxY`).
    pub mode: u16,
    /// `BW`: grey scale and a type-1 TGA.
    pub bw: bool,
    /// `Spread`.
    pub spread: i32,
    /// `Search`.
    pub search: i32,
    /// RAY.H's `#define`s.
    pub features: Features,
    /// `A`.
    pub palette_size: usize,
    /// `A0`.
    pub visibility: usize,
}

impl Default for RenderSettings {
    /// The original's defaults: mode 0x101, colour, `Spread=0`, `Search=1`
    /// (RayTrace's default arguments), all four features, `A=63`, `A0=10`.
    fn default() -> Self {
        RenderSettings {
            mode: 0x101,
            bw: false,
            spread: 0,
            search: 1,
            features: Features::all(),
            palette_size: AssociativePalette::DEFAULT_A,
            visibility: AssociativePalette::DEFAULT_A0,
        }
    }
}

impl RenderSettings {
    /// The VESA mode and its resolution.
    pub fn vesa_mode(&self) -> Option<VesaMode> {
        VesaMode::find(self.mode).filter(|m| m.number == self.mode)
    }

    /// `(GetMaxX, GetMaxY)`.
    pub fn resolution(&self) -> (u16, u16) {
        self.vesa_mode()
            .map(|m| (m.width, m.height))
            .unwrap_or((0, 0))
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
    let mut scratch = vec![Color::<R>::default(); w];
    let mut screen_line = vec![0u8; w];
    let mut tga_line = vec![0u8; if settings.bw { w } else { 3 * w }];
    // The cell key of the colour associated last, and its index (`None`
    // before the first pixel); see [`color_row`].
    let mut last: Option<([i32; 3], u8)> = None;
    for z in (1..=height as i32).rev() {
        let y = (height as i32 - z) as u16;
        let (colors, prepared) = rows.row_prepared(z, &mut scratch);
        // Bytes made where the row was traced: the sequential work is a
        // palette look-up per run of equal cells, and two row writes.
        let prepared = prepared.filter(|p| p.tga.len() == tga_line.len() && colors.len() == w);
        match prepared {
            Some(p) if settings.bw && *p.kind == Prepare::Grey => {
                screen.write_pixel(0, y, p.tga);
                tga.write_row(p.tga)?;
                continue;
            }
            Some(p)
                if !settings.bw
                    && p.cells.len() == w
                    && matches!(p.kind,
                Prepare::Color(i) if i.size_and_visibility() == (settings.palette_size, settings.visibility)) =>
            {
                prepared_color_row(&mut palette, &p, colors, &mut screen_line, settings, screen);
                // The next row that comes without its bytes starts afresh.
                last = None;
                screen.write_pixel(0, y, &screen_line);
                tga.write_row(p.tga)?;
                continue;
            }
            _ => {}
        }
        if settings.bw {
            for ((c, s), t) in colors.iter().zip(&mut screen_line).zip(&mut tga_line) {
                let g = c.gray_byte();
                *s = g;
                *t = g;
            }
        } else {
            color_row(
                &mut palette,
                colors,
                &mut screen_line,
                &mut tga_line,
                &mut last,
                settings,
                screen,
            );
        }
        screen.write_pixel(0, y, &screen_line);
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

/// The screen bytes of a colour-mode row whose cells came with it
/// ([`PreparedRow`]): `Color::Associate` of each pixel, in order, through
/// the palette's look-ups where a cell already holds an index.
fn prepared_color_row<R: Real>(
    palette: &mut AssociativePalette,
    p: &PreparedRow<'_>,
    colors: &[Color<R>],
    screen_line: &mut [u8],
    settings: &RenderSettings,
    screen: &mut impl RayScreen,
) {
    let w = screen_line.len();
    if p.uniform && settings.spread >= 0 && w > 0 {
        // One colour: the first pixel's byte is every pixel's,
        // and the others would call nothing ([`color_row`]:
        // a pixel with the `(int)` channels of the colour
        // associated before it).
        let index = palette.associate_at(
            p.cells[0] as usize,
            &colors[0],
            settings.spread,
            settings.search,
            screen,
        );
        screen_line.fill(index);
    } else {
        // The cells that hold an index give it (no call, no
        // change to the table); the others are associated in
        // order, each after the calls before it.
        palette.look_up(p.cells, screen_line);
        // A full palette answers each empty cell by its cell
        // alone (no calls): all of them at once.
        let done = palette.answer_full(p.cells, settings.search, screen_line);
        // Otherwise the empty ones are few once the palette
        // has filled up: they are found with `memchr`, not a
        // test per pixel.
        let mut x = if done { w } else { 0 };
        while let Some(k) = memchr::memchr(0, &screen_line[x..]) {
            x += k;
            screen_line[x] = palette.associate_at(
                p.cells[x] as usize,
                &colors[x],
                settings.spread,
                settings.search,
                screen,
            );
            x += 1;
        }
    }
}

/// One colour-mode row: the TGA bytes (`TGALine[3*X] = min(255,(int)
/// I.B)`, `G`, `R`, as [`Color::tga_bgr`]) and the screen bytes
/// (`I.Associate(Spread, Search)`) of each pixel.
///
/// A pixel whose `(int)` channels equal those of the colour associated
/// last (`last`, kept from row to row) takes that colour's byte without
/// calling `Associate`, which would give the same byte and call nothing:
/// the cell depends on the `(int)` channels only, a cell that held an
/// index keeps it (the table only ever fills empty cells), a new entry is
/// spread into its own cell (`Spread >= 0`), and a full palette never
/// changes again (the `Search` answer of an empty cell is the same for
/// every colour of the cell). The `(int)` conversions are the ones the
/// TGA bytes need anyway. With a negative `Spread` (which scene files
/// and the command line do not allow) every pixel calls `Associate`.
#[inline(never)]
fn color_row<R: Real>(
    palette: &mut AssociativePalette,
    colors: &[Color<R>],
    screen_line: &mut [u8],
    tga_line: &mut [u8],
    last: &mut Option<([i32; 3], u8)>,
    settings: &RenderSettings,
    screen: &mut impl RayScreen,
) {
    let (tga_pixels, _) = tga_line.as_chunks_mut::<3>();
    let cache = settings.spread >= 0;
    let (mut valid, (mut key, mut index)) = (last.is_some(), last.unwrap_or(([0; 3], 0)));
    for ((c, s), t) in colors.iter().zip(screen_line).zip(tga_pixels) {
        let k;
        (*t, k) = bytes_and_key(c);
        if !(valid && k == key) {
            (valid, key) = (cache, k);
            index = palette.associate(c, settings.spread, settings.search, screen);
        }
        *s = index;
    }
    *last = valid.then_some((key, index));
}
