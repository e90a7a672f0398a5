//! Watching a run: RAY's screen calls go to the card, and after each one
//! the screen ([`crate::vesa::screen::frame`]) is shown on a [`Display`], paced
//! by the [cost model](crate::live::cost) when asked; the key waits of the end of
//! the run wait for a key (or `--hold` seconds).
//!
//! All the emulation stays here and in the card; a [`Display`] (the minifb
//! window, or a test double) only draws the frames it is given and reports
//! the keys pressed.

use crate::scene::quote::quote_path;
use std::cell::Cell;
use std::path::PathBuf;
use std::rc::Rc;
use std::thread::sleep;
use std::time::{Duration, Instant};

use std::sync::atomic::AtomicBool;
use std::sync::{Arc, OnceLock};

use crate::live::cost::{picture_work, sampled_picture_work, Work, WorkSlot};
use crate::live::pace::{Pacer, Speed};
use crate::live::scale::{Aspect, Shown};
use crate::live::title::{Estimate, Phase, Stopwatch, Title, Wait};
use crate::ray::palette::PaletteSink;
use crate::ray::raytrace::RowSource;
use crate::ray::real::Real;
use crate::ray::trace::Color;
use crate::ray::{RayScreen, RaySvga, SetModeError};
use crate::run::notice::{self, note};
use crate::run::output::PendingFile;
use crate::run::render::write_png;
use crate::scene::Scene;
use crate::vesa::screen::{self, Frame};
use crate::vesa::text::TEXT_REFRESH_HZ;

mod controls;
mod keys;
pub use keys::*;

/// Where a speed change waits for the recording (taken by the recorder
/// before the next call it writes).
pub type SpeedSlot = Rc<Cell<Option<Speed>>>;

/// Where frames are shown.
pub trait Display {
    /// Shows `frame` with `title`; returns what the user did since the last
    /// call.
    fn show(&mut self, frame: &Frame, title: &str) -> Vec<Input>;

    /// How a `width` x `height` screen is shown, if the display scales
    /// it (the title says it).
    fn shown(&self, width: usize, height: usize) -> Option<Shown> {
        let _ = (width, height);
        None
    }
}

/// How a run is shown.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayOptions {
    /// Pacing.
    pub speed: Speed,
    /// Each key wait becomes a pause of this long.
    pub hold: Option<Duration>,
    /// Where F5 saves screens (`--capture-dir`).
    pub save_dir: PathBuf,
    /// The aspect F5's screenshots are taken at (`--aspect` given); by
    /// default they keep the card's own pixels.
    pub capture_aspect: Option<Aspect>,
    /// What is shown (scene name) in the title.
    pub label: String,
    /// Rows the picture has (for the progress).
    pub total_rows: u32,
    /// The work of the whole picture, once known (computed beside the
    /// run by [`total_work_in_background`], or summed from a recording).
    pub total_work: TotalWork,
    /// A first estimate of it, from a sample of the rows, until the exact
    /// one is known (the title marks it `~`).
    pub rough_work: TotalWork,
    /// Print hints and notices on stderr.
    pub verbose: bool,
}

/// The work of a whole picture, filled in when it is known.
pub type TotalWork = Arc<OnceLock<Work>>;

/// Rows measured for the first, rough estimate (spread evenly).
const SAMPLE_ROWS: u32 = 20;

/// Measures the work of the whole of `scene` on another thread (the
/// title bar's total estimate): first a sample of the rows, which lands in
/// the first cell returned within a fraction of a second even on large
/// scenes, then all rows, in the second.
pub fn total_work_in_background(scene: &Scene) -> (TotalWork, TotalWork) {
    let (rough, exact) = (TotalWork::default(), TotalWork::default());
    let (rough_out, exact_out) = (rough.clone(), exact.clone());
    let scene = scene.clone();
    let spawned = std::thread::Builder::new()
        .name("vesaray-cost".into())
        .spawn(move || {
            let every = u32::from(scene.render.resolution().1) / SAMPLE_ROWS;
            let _ = rough_out.set(sampled_picture_work(&scene, every));
            let _ = exact_out.set(picture_work(&scene));
        });
    // Without a thread the title shows the estimate so far only.
    drop(spawned);
    (rough, exact)
}

/// How often the screen is refreshed (about 60 frames a second).
const FRAME: Duration = Duration::from_millis(16);
/// The longest a paced run waits for its first total estimate.
const FIRST_ESTIMATE: Duration = Duration::from_millis(1500);
/// How long the beep's flash lasts.
const FLASH: Duration = Duration::from_millis(120);
/// What RAY prints after `VESA_Close` ends in a newline, and DOS's
/// COMMAND.COM then gives an empty line and its prompt.
const DOS_PROMPT: &str = "\r\n\r\nC:\\>";

/// RAYSVGA on the card, shown live on a [`Display`].
pub struct Live<D> {
    /// RAYSVGA and the card.
    pub svga: RaySvga,
    display: D,
    options: PlayOptions,
    pacer: Pacer,
    work: WorkSlot,
    quit: Rc<Cell<bool>>,
    clock: Stopwatch,
    last_frame: Option<Instant>,
    rows: u32,
    phase: Phase,
    wait: Wait,
    saved: Vec<PathBuf>,
    speed_changes: SpeedSlot,
    interrupt: Option<Arc<AtomicBool>>,
    seeks: Option<Vec<Seek>>,
    text_since: Option<Instant>,
}

impl<D: Display> Live<D> {
    /// `svga` shown on `display`.
    pub fn new(svga: RaySvga, display: D, options: PlayOptions) -> Live<D> {
        Live {
            svga,
            display,
            pacer: Pacer::new(options.speed),
            options,
            work: WorkSlot::default(),
            quit: Rc::new(Cell::new(false)),
            clock: Stopwatch::start(Instant::now()),
            last_frame: None,
            rows: 0,
            phase: Phase::Tracing,
            wait: Wait::Running,
            saved: Vec::new(),
            speed_changes: SpeedSlot::default(),
            interrupt: None,
            seeks: None,
            text_since: None,
        }
    }

    /// Where the row source puts the work of each row (taken when the row
    /// is written, for pacing).
    pub fn work_slot(&self) -> WorkSlot {
        self.work.clone()
    }

    /// Set when the user quits (shared with the row source, which then
    /// stops tracing).
    pub fn quit_flag(&self) -> Rc<Cell<bool>> {
        self.quit.clone()
    }

    /// Whether the user quit.
    pub fn quit(&self) -> bool {
        self.quit.get()
    }

    /// The screens saved with S.
    pub fn saved(&self) -> &[PathBuf] {
        &self.saved
    }

    /// The display.
    pub fn display(&self) -> &D {
        &self.display
    }

    /// The pacer (work and 486 estimate so far).
    pub fn pacer(&self) -> &Pacer {
        &self.pacer
    }

    /// What the screen shows now (in text mode: at the vertical retrace
    /// of now, for the cursor's and the characters' blink).
    pub fn frame(&self) -> Frame {
        screen::frame_at(&self.svga.machine().card, self.retrace())
    }

    /// The vertical retraces of text mode since it was set (70 a second).
    pub fn retrace(&self) -> u64 {
        self.text_since
            .map_or(0, |t| (t.elapsed().as_secs_f64() * TEXT_REFRESH_HZ) as u64)
    }

    /// The rows written while tracing so far.
    pub fn rows(&self) -> u32 {
        self.rows
    }

    /// The phase of the run.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The title bar: what is shown, the mode and scale, the progress by
    /// the 486 estimate (by rows when nothing is metered), the time taken
    /// (pauses excluded), the pace, the phase and what the run waits for.
    pub fn title(&self, paused: bool) -> String {
        let model = self.pacer.speed().model();
        let exact = self.options.total_work.get();
        let rough = exact.is_none() && self.options.rough_work.get().is_some();
        let total_s = exact
            .or(self.options.rough_work.get())
            .map(|w| model.seconds(w));
        // At `instant` nothing is metered unless a recording asks for the
        // costs; then the title counts rows.
        let metered = self.options.speed.factor().is_some()
            || self.pacer.work().pixels > 0
            || total_s.is_some();
        let estimate = metered.then(|| Estimate {
            model: model.name,
            so_far_s: self.pacer.estimate_s(),
            total_s,
            rough,
        });
        Title {
            label: &self.options.label,
            mode: self.svga.machine().card.vesa_mode(),
            shown: {
                let (w, h) = screen::size(&self.svga.machine().card);
                self.display.shown(w, h)
            },
            rows: (self.rows, self.options.total_rows),
            estimate,
            elapsed_s: self.clock.elapsed().as_secs_f64(),
            speed: self.options.speed,
            phase: self.phase,
            wait: self.wait,
            paused,
        }
        .to_string()
    }

    pub(super) fn say(&self, text: &str) {
        if self.options.verbose {
            note(text);
        }
    }

    /// Refreshes the screen if a frame is due (or `force`).
    fn tick(&mut self, force: bool) {
        if self.quit.get() {
            return;
        }
        let due = self.last_frame.is_none_or(|t| t.elapsed() >= FRAME);
        if force || due {
            let frame = self.frame();
            self.show(&frame);
        }
    }

    /// Waits until the emulated clock has caught up (refreshing the screen
    /// meanwhile), or just refreshes at 60 fps when not paced.
    fn pace(&mut self) {
        loop {
            // Again each time: a speed key changes when the work is due.
            let Some(due) = self.pacer.due() else {
                self.tick(false);
                return;
            };
            if self.quit.get() {
                return;
            }
            let now = self.clock.elapsed();
            if now >= due {
                self.tick(false);
                return;
            }
            self.tick(false);
            sleep((due - now).min(FRAME));
        }
    }

    /// Shows the screen for `d` (or until a key when `until_key`).
    fn linger(&mut self, d: Option<Duration>, until_key: bool) {
        let began = Instant::now();
        let mut frame = self.frame();
        loop {
            if self.quit.get() {
                return;
            }
            if self.text_since.is_some() {
                // The cursor blinks.
                frame = self.frame();
            }
            let key = self.show(&frame);
            if until_key && key {
                return;
            }
            if d.is_some_and(|d| began.elapsed() >= d) {
                return;
            }
            sleep(FRAME);
        }
    }

    /// Before the first frame of a paced run: waits (at most
    /// [`FIRST_ESTIMATE`]) for the first estimate of the total, while
    /// another holder of its cell ([`total_work_in_background`]) is still
    /// measuring it, so that the title shows it from the first frame on.
    fn await_first_estimate(&self) {
        let (rough, exact) = (&self.options.rough_work, &self.options.total_work);
        let measured = Arc::strong_count(rough) > 1 || Arc::strong_count(exact) > 1;
        if self.options.speed.factor().is_none() || !measured {
            return;
        }
        let began = Instant::now();
        while rough.get().is_none() && exact.get().is_none() && began.elapsed() < FIRST_ESTIMATE {
            sleep(Duration::from_millis(5));
        }
    }

    /// A key wait (RAY's `getchar()`, the DOS prompt), or a pause of
    /// `--hold` seconds instead.
    fn wait_for_key(&mut self) {
        if self.quit.get() {
            return;
        }
        let phase = self.phase.name().unwrap_or("tracing");
        match self.options.hold {
            Some(d) => {
                self.wait = Wait::Hold;
                self.say(&format!("holding {:.1} s ({phase})", d.as_secs_f64()));
                self.linger(Some(d), false);
            }
            None => {
                self.wait = Wait::Key;
                self.say(&format!(
                    "{phase}: press a key to go on (Space too; Esc quits)"
                ));
                self.linger(None, true);
            }
        }
        self.wait = Wait::Running;
    }

    /// The end of a replay of a recording cut short: its last screen,
    /// titled so, until a key (or the end of `--hold`).
    pub fn cut_short_wait(&mut self) {
        self.phase = Phase::CutShort;
        self.wait_for_key();
    }

    /// Back at DOS after `VESA_Close`: `printed` (RAY's `Colors used : N`)
    /// goes to the text screen through the BIOS's teletype output as DOS
    /// prints it, then COMMAND.COM's `C:\>` prompt; shown until a key (or
    /// the end of `--hold`).
    pub fn back_at_dos(&mut self, printed: &str) {
        if self.quit.get() {
            return;
        }
        let pc = self.svga.machine_mut();
        pc.print(printed);
        pc.print(DOS_PROMPT);
        self.wait_for_key();
    }
}

impl<D: Display> PaletteSink for Live<D> {
    fn load_color(&mut self, index: u8, r: i32, g: i32, b: i32) {
        self.svga.load_color(index, r, g, b);
    }
    fn activate_palette(&mut self) {
        self.svga.activate_palette();
        // Paced, each activation is seen; at `instant` the frames come at
        // the display rate only.
        self.tick(self.options.speed.factor().is_some());
    }
}

impl<D: Display> RayScreen for Live<D> {
    fn set_mode(&mut self, mode: u16, width: u16, height: u16) -> Result<(), SetModeError> {
        self.await_first_estimate();
        // The text screen RAY starts from, then the mode set.
        self.tick(true);
        let r = self.svga.set_mode(mode, width, height);
        self.tick(true);
        r
    }
    fn load_black_palette(&mut self) {
        self.svga.load_black_palette();
    }
    fn load_bw_palette(&mut self) {
        self.svga.load_bw_palette();
    }
    fn write_pixel(&mut self, x: u16, y: u16, pixels: &[u8]) {
        self.svga.write_pixel(x, y, pixels);
        if self.phase == Phase::Tracing {
            if let Some(w) = self.work.take() {
                self.pacer.add(&w);
            }
            self.rows += 1;
            self.pace();
        } else {
            self.tick(false);
        }
    }
    /// The terminal bell and a short flash of the window.
    fn beep(&mut self) {
        self.phase = Phase::Done;
        if self.quit.get() {
            return;
        }
        notice::raw(b"\x07");
        let frame = self.frame();
        let flash = Frame {
            pixels: frame.pixels.iter().map(|p| p ^ 0x00FF_FFFF).collect(),
            ..frame.clone()
        };
        let began = Instant::now();
        while began.elapsed() < FLASH && !self.quit.get() {
            self.show(&flash);
            sleep(FRAME);
        }
        // Nothing more is shown once Esc was pressed during the flash.
        if !self.quit.get() {
            self.show(&frame);
        }
    }
    /// A key wait, or a pause of `--hold` seconds.
    fn wait_key(&mut self) {
        if self.phase == Phase::Tracing {
            self.phase = Phase::Done;
        }
        self.wait_for_key();
    }
    fn show_palette(&mut self) {
        self.svga.show_palette();
        self.phase = Phase::Palette;
        self.tick(true);
    }
    /// Text mode 03h through the BIOS, as RAYSVGA's `VESA_Close` sets it;
    /// what is printed next comes with [`Live::back_at_dos`].
    fn close(&mut self) {
        self.svga.close();
        self.text_since = Some(Instant::now());
        self.phase = Phase::TextMode;
        self.tick(true);
    }
}

/// A row source that stops tracing once the user has quit (the rest of
/// the rows come out black, and the run is thrown away).
pub struct Stoppable<S> {
    /// The rows.
    pub inner: S,
    /// The quit flag of the [`Live`] screen.
    pub quit: Rc<Cell<bool>>,
}

impl<R: Real, S: RowSource<R>> RowSource<R> for Stoppable<S> {
    fn row(&mut self, z: i32, out: &mut [Color<R>]) {
        if self.quit.get() {
            out.fill(Color::default());
        } else {
            self.inner.row(z, out);
        }
    }
}

#[cfg(test)]
mod tests;
