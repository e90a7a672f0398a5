//! `vesaray play`, and the default command with a display.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;
use vesaray::scene::quote::quote_path;

use clap::Args;

use super::args::{parse_seconds, CardArgs, Failure, SceneArgs};
use super::hints::{hinted, SCALES, SPEEDS};
use vesaray::live::cost::MeteredRows;
use vesaray::live::pace::Speed;
use vesaray::live::play::{
    total_work_in_background, Display, Live, PlayOptions, Stoppable, TotalWork,
};
use vesaray::live::record::Recorder;
use vesaray::live::scale::{Aspect, Scale};
use vesaray::paths::engine::Engine;
use vesaray::ray::raytrace::{ray_trace, Ending, RayTraceError};
use vesaray::ray::trace::World;
use vesaray::ray::RaySvga;
use vesaray::run::notice::note;
use vesaray::run::output::{interrupt_into, PendingFile};
use vesaray::scene::Scene;
use vesaray::vesa::CardConfig;

/// Options of the live display, shared by `play` and `replay`.
#[derive(Args, Debug, Clone)]
pub struct ShowArgs {
    /// Pace: instant (as fast as it traces), 486dx33, 486sx25, or Nx (N
    /// times the 486DX-33 estimate, 0.01 to 1000000, e.g. 4x). Default:
    /// 486dx33.
    #[arg(long, value_parser = hinted(parse_speed, SPEEDS), hide_possible_values = true)]
    pub speed: Option<Speed>,
    /// Replace each of the three key waits (the picture done, the
    /// palette, the DOS prompt in text mode) by a pause of this many
    /// seconds.
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds)]
    pub hold: Option<f64>,
    /// Where F5 saves screenshots (vesaray-screen-N.png). Default: the
    /// current directory.
    #[arg(long, value_name = "DIR")]
    pub capture_dir: Option<PathBuf>,
    /// Window size: N (1 to 16, and at most what keeps the window's
    /// buffer within 256 MiB: 7 for 1280x1024) times the mode, or fit (the
    /// largest whole factor the display holds). Default: the largest that fits, at most
    /// 2 (640x480 and below doubled when that fits); below 1 (every k-th
    /// pixel) only when the mode does not fit the display at all.
    #[arg(long, value_name = "N|fit", value_parser = hinted(parse_scale, SCALES),
          hide_possible_values = true)]
    pub scale: Option<Scale>,
    /// The shape the window shows the screen at: 4:3 (the default, as a
    /// 1994 monitor showed every mode: 640x400 as 640x480, the 720x400
    /// text screen as 720x540; the width stays a whole factor, the lines
    /// are stretched) or square (one line per line). Given, F5's
    /// screenshots are taken at it too (by default they keep the card's
    /// own pixels).
    #[arg(long, value_name = "4:3|square", value_parser = parse_aspect)]
    pub aspect: Option<Aspect>,
}

#[derive(Args, Debug)]
pub struct PlayArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    show: ShowArgs,
    /// Record every call RAY makes to the card into FILE (see `vesaray
    /// replay`).
    #[arg(long, value_name = "FILE")]
    record: Option<PathBuf>,
    #[command(flatten)]
    card: CardArgs,
}

pub fn parse_speed(s: &str) -> Result<Speed, String> {
    s.parse::<Speed>().map_err(|e| e.to_string())
}

fn parse_aspect(s: &str) -> Result<Aspect, String> {
    s.parse::<Aspect>().map_err(|e| e.to_string())
}

fn parse_scale(s: &str) -> Result<Scale, String> {
    s.parse::<Scale>().map_err(|e| e.to_string())
}

impl ShowArgs {
    /// The pace: `--speed`, by default the 486DX-33.
    pub fn speed(&self) -> Speed {
        self.speed.unwrap_or(Speed::Dx33)
    }

    /// Refuses (exit 2) a `--scale N` whose window for a `width` x
    /// `height` mode would pass the window-buffer budget
    /// (`live::scale::MAX_WINDOW_BYTES`).
    pub fn check_scale(&self, width: u16, height: u16) -> Result<(), Failure> {
        let most = vesaray::live::scale::max_scale_for(width.into(), height.into());
        match self.scale {
            Some(Scale::Times(n)) if n > most => Err(Failure::input(format!(
                "--scale {n}: a {width}x{height} mode can be shown at most {most} times larger (the window's buffer is limited to {} MiB)",
                vesaray::live::scale::MAX_WINDOW_BYTES >> 20
            ))),
            _ => Ok(()),
        }
    }

    /// The window's scale and aspect: `--scale`, by default
    /// [`Scale::Auto`], and `--aspect`, by default 4:3.
    pub fn scale(&self) -> (Scale, Aspect) {
        (
            self.scale.unwrap_or(Scale::Auto),
            self.aspect.unwrap_or(Aspect::Monitor),
        )
    }

    /// The play options for a picture of `total_rows` rows.
    pub fn options(&self, label: String, total_rows: u32, total_work: TotalWork) -> PlayOptions {
        PlayOptions {
            total_work,
            rough_work: TotalWork::default(),
            speed: self.speed(),
            hold: self.hold.map(Duration::from_secs_f64),
            save_dir: self.capture_dir(),
            capture_aspect: self.aspect,
            label,
            total_rows,
            verbose: true,
        }
    }
}

impl ShowArgs {
    /// Where F5 saves the screen: `--capture-dir`, by default the current
    /// directory, by its absolute name (so the saved file is named
    /// `/dir/vesaray-screen-1.png`, not `/dir/./vesaray-screen-1.png`).
    fn capture_dir(&self) -> PathBuf {
        let here = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."));
        match &self.capture_dir {
            Some(d) if d.is_absolute() => d.clone(),
            Some(d) => here.join(d),
            None => here,
        }
    }
}

/// The display, or why there is none: that `DISPLAY` is not set, or that
/// the display it names refused the window.
#[cfg(feature = "window")]
pub fn open_display(
    width: u16,
    height: u16,
    title: &str,
    (scale, aspect): (Scale, Aspect),
) -> Result<vesaray::live::window::Window, String> {
    vesaray::live::window::Window::open(width as usize, height as usize, title, scale, aspect)
        .map_err(|e| {
            let display = std::env::var_os("DISPLAY").filter(|d| !d.is_empty());
            match display {
                Some(d) => format!(
                    "the display `{}` (DISPLAY) refused it: {e}",
                    vesaray::scene::quote::quote(&d.to_string_lossy())
                ),
                None => format!("DISPLAY is not set: {e}"),
            }
        })
}

/// The display, or the failure that says to use `render`.
#[cfg(not(feature = "window"))]
pub fn open_display(_: u16, _: u16, _: &str, _: (Scale, Aspect)) -> Result<NoWindow, String> {
    Err("this vesaray was built without the `window` feature".to_string())
}

/// Stands in for the window in builds without one (never constructed).
#[cfg(not(feature = "window"))]
pub enum NoWindow {}

#[cfg(not(feature = "window"))]
impl Display for NoWindow {
    fn show(
        &mut self,
        _: &vesaray::vesa::screen::Frame,
        _: &str,
    ) -> Vec<vesaray::live::play::Input> {
        match *self {}
    }
}

/// The failure of `command` (`play`, `replay`) without a window: the
/// reason, then `instead`, the way to the same result without a display.
pub fn no_display(command: &str, reason: &str, instead: &str) -> Failure {
    Failure::io(format!(
        "{command} needs a display and could not open a window ({reason}).\n\
         Without one, use {instead}."
    ))
}

/// Runs `vesaray play`.
pub fn run(args: &PlayArgs) -> Result<(), Failure> {
    let scene = args.scene.load()?;
    let card = args.card.config()?;
    args.scene.check_card(&scene, &card)?;
    let label = match &args.scene.scene {
        Some(p) => quote_path(p),
        None => "Figure 1".to_string(),
    };
    if scene.render.vesa_mode().is_none() {
        return Err(Failure::input(format!(
            "mode {:#x} is not a 256-colour VESA mode",
            scene.render.mode
        )));
    }
    // The recording's file first: a bad path (or the scene file) fails
    // before a window opens.
    let mut plan = args.scene.plan();
    if let Some(path) = &args.record {
        plan.output("--record", path);
    }
    let file = plan.open()?.take("--record");
    let (w, h) = scene.render.resolution();
    args.show.check_scale(w, h)?;
    // The title's total estimate is measured beside a paced run only (at
    // `instant` it would take a core from the tracing), from before the
    // window opens, so that its first estimate is there for the first frame.
    let (rough, exact) = match args.show.speed().factor() {
        Some(_) => total_work_in_background(&scene),
        None => Default::default(),
    };
    let display =
        open_display(w, h, &format!("vesaray {label}"), args.show.scale()).map_err(|reason| {
            no_display(
                "play",
                &reason,
                "`vesaray render` (e.g. `vesaray render --tga ray1.tga --screen-png screen.png`)",
            )
        })?;
    let options = PlayOptions {
        rough_work: rough,
        ..args.show.options(label, h as u32, exact)
    };
    play(&scene, card, display, options, file)
}

/// Traces `scene` on `display` as RAY does without a file name, recording
/// into `file` if given; prints `Colors used : N`.
pub fn play<D: Display>(
    scene: &Scene,
    card: CardConfig,
    display: D,
    options: PlayOptions,
    file: Option<PendingFile>,
) -> Result<(), Failure> {
    let record = file.as_ref().map(|f| f.path().to_path_buf());
    let paced = options.speed.factor().is_some();
    let interrupt = Arc::new(AtomicBool::new(false));
    interrupt_into(interrupt.clone());
    let live = Live::new(RaySvga::new(card), display, options).with_interrupt(interrupt);
    let (slot, quit, speeds) = (live.work_slot(), live.quit_flag(), live.speed_changes());
    let mut screen = Recorder::new(live, file, card)
        .with_work(slot.clone())
        .with_keys(speeds, quit.clone());
    let traced = if paced || record.is_some() {
        // Each row's 486 cost is measured, for the pacing and for the
        // recording's cost records.
        let world: World<f32> = scene.world();
        let mut rows = Stoppable {
            inner: MeteredRows::new(scene, &world, move |w| slot.set(Some(w))),
            quit: quit.clone(),
        };
        ray_trace(
            &scene.render,
            &mut rows,
            &mut screen,
            &mut (),
            Ending::Interactive,
        )
    } else {
        // `instant`: nothing to pace, so nothing is measured; the rows
        // come from the fast path as `render` traces them (the same
        // bytes), and the window shows frames at the display rate.
        Engine::default()
            .trace(scene, &mut screen, &mut (), false, Ending::Interactive)
            .map(|(summary, _)| summary)
    };
    let summary = traced.map_err(|e| {
        let code = match e {
            RayTraceError::Tga(_) => 1,
            _ => 2,
        };
        Failure::with_code(code, e)
    })?;
    if quit.get() {
        // The recording so far is kept, marked cut short.
        let rows = screen.inner.rows();
        if screen.cut_short().map_err(Failure::io)? {
            if let Some(path) = record {
                note(&format!(
                    "stopped; recorded the run so far (cut short after {rows} rows) to {}",
                    quote_path(&path)
                ));
                return Ok(());
            }
        }
        note("stopped");
        return Ok(());
    }
    let mut live = screen.finish(summary.colors_used).map_err(Failure::io)?;
    super::stdout::Report::new(record.as_deref()).print_line(&summary.colors_line())?;
    if let Some(path) = record {
        note(&format!("recorded the run to {}", quote_path(&path)));
    }
    live.back_at_dos(&summary.colors_line());
    Ok(())
}

/// `vesaray` with no command: Figure 1 in a window like RAY1.EXE; without a
/// display, Figure 1 to `ray1.tga`.
pub fn run_default() -> Result<(), Failure> {
    let scene = Scene::figure1();
    let (w, h) = scene.render.resolution();
    match open_display(w, h, "vesaray Figure 1", (Scale::Auto, Aspect::Monitor)) {
        Ok(display) => {
            let show = ShowArgs {
                speed: Some(Speed::Dx33),
                hold: None,
                scale: None,
                aspect: None,
                capture_dir: None,
            };
            let (rough, exact) = total_work_in_background(&scene);
            let options = PlayOptions {
                rough_work: rough,
                ..show.options("Figure 1".into(), h as u32, exact)
            };
            play(&scene, CardConfig::default(), display, options, None)
        }
        Err(reason) => {
            note(&format!(
                "no display ({reason}); writing the picture to a file instead"
            ));
            super::render::run_default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_saved_screen_is_named_without_a_dot_directory() {
        let show = ShowArgs {
            speed: Some(Speed::Instant),
            hold: None,
            scale: None,
            aspect: None,
            capture_dir: None,
        };
        let options = show.options("Figure 1".into(), 480, TotalWork::default());
        // As `Live` names it: joined to the save directory, then made
        // absolute.
        let saved = options.save_dir.join("vesaray-screen-1.png");
        let shown = std::env::current_dir().unwrap().join(&saved);
        let text = shown.display().to_string();
        assert!(saved.is_absolute() && !text.contains("/./"), "{text}");
    }
}
