//! `vesaray replay`: a recording played back, in the window or to a PNG.

use std::path::PathBuf;
use vesaray::scene::quote::quote_path;

use clap::Args;

use super::args::Failure;
use super::play::{no_display, open_display, ShowArgs};
use super::replay_outputs::{self, Recording};
use super::stdout::{print_line, Report};
use vesaray::live::animation::{DEFAULT_FPS, MAX_FPS};
use vesaray::live::moment::Moment;
use vesaray::live::play::{Live, TotalWork};
use vesaray::live::record::{replay, Aside};
use vesaray::ray::RaySvga;
use vesaray::run::notice::note;
use vesaray::run::output::{commit_all, Plan};

#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// The recording (written by `vesaray play --record FILE`).
    file: PathBuf,
    #[command(flatten)]
    show: ShowArgs,
    /// Write the screen at a moment of the run (--at) as PNG, without a
    /// window.
    #[arg(long, value_name = "FILE")]
    screen_png: Option<PathBuf>,
    /// The moment of --screen-png: picture (the finished picture, before
    /// the palette bands), palette, row:N (after screen row N) or call:N
    /// (after the call on line N of --log).
    /// [default: picture]
    #[arg(long, value_name = "MOMENT", requires = "screen_png",
          value_parser = super::hints::hinted(parse_moment, super::hints::MOMENTS),
          hide_possible_values = true)]
    at: Option<Moment>,
    /// Print the calls of the recording, one line each, as the reference
    /// call log writes them (no window).
    #[arg(long, conflicts_with_all = ["screen_png", "gif", "at", "speed", "hold", "scale"])]
    log: bool,
    /// Write the run as an animated GIF (no window): the screen with the
    /// DAC of each moment, paced by the cost model at --speed (default
    /// 20x), the picture held 3 s (at most 10000 frames and 256 MiB, else
    /// an error and no file).
    #[arg(long, value_name = "FILE")]
    gif: Option<PathBuf>,
    /// Frames per second of --gif.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_FPS, requires = "gif",
          value_parser = clap::value_parser!(u32).range(1..=MAX_FPS as i64))]
    fps: u32,
}

fn parse_moment(s: &str) -> Result<Moment, String> {
    s.parse::<Moment>().map_err(|e| e.to_string())
}

/// An option the chosen outputs would ignore is a usage error (exit 2):
/// without a window `--hold` and `--scale` mean nothing, and `--speed`
/// paces only the window and `--gif`.
fn check_ignored(args: &ReplayArgs) -> Result<(), Failure> {
    let headless = args.screen_png.is_some() || args.gif.is_some();
    let ignored = if headless && args.show.hold.is_some() {
        Some("--hold (there is no window with --screen-png or --gif)")
    } else if headless && args.show.scale.is_some() {
        Some("--scale (there is no window with --screen-png or --gif)")
    } else if args.screen_png.is_some() && args.gif.is_none() && args.show.speed.is_some() {
        Some("--speed (--screen-png shows one moment; only a window or --gif is paced)")
    } else {
        None
    };
    match ignored {
        Some(what) => Err(failure(2)(format!("{what} would be ignored"))),
        None => Ok(()),
    }
}

fn failure(code: u8) -> impl Fn(String) -> Failure {
    move |message| Failure::with_code(code, message)
}

/// Runs `vesaray replay`: the recording is read as it is played, one
/// record at a time.
pub fn run(args: &ReplayArgs) -> Result<(), Failure> {
    check_ignored(args)?;
    if args.log {
        return replay_outputs::log(&args.file);
    }
    let mut plan = Plan::new();
    plan.input("the recording", &args.file);
    if let Some(png) = &args.screen_png {
        plan.output("--screen-png", png);
    }
    if let Some(gif) = &args.gif {
        plan.output("--gif", gif);
    }
    let mut files = plan.open()?;
    let (png, gif) = (files.take("--screen-png"), files.take("--gif"));
    if png.is_some() || gif.is_some() {
        // Every record is checked, in one reading, before anything is put
        // into place.
        let mut written = Vec::new();
        let (mut png, mut gif) = (png, gif);
        let colors = replay_outputs::headless(
            &args.file,
            png.as_mut().map(|f| (f, args.at.unwrap_or_default())),
            gif.as_mut(),
            args.show.speed,
            args.fps,
        )?;
        written.extend(png);
        written.extend(gif);
        let paths: Vec<PathBuf> = written.iter().map(|f| f.path().to_path_buf()).collect();
        commit_all(written).map_err(|e| failure(1)(e.to_string()))?;
        Report::new(paths.iter().map(PathBuf::as_path))
            .print_line(&format!("Colors used : {colors}"))?;
        for p in paths {
            note(&format!("wrote {}", quote_path(&p)));
        }
        return Ok(());
    }
    // A first reading checks the whole file before a window opens, and
    // finds the window's size, the rows and the total work.
    let recording = Recording::rereadable(&args.file)?;
    let summary = recording.open()?.summarize().map_err(Failure::from)?;
    args.show.check_scale(summary.width, summary.height)?;
    let label = format!("replay {}", quote_path(&args.file));
    let title = format!("vesaray {label}");
    let display = open_display(summary.width, summary.height, &title, args.show.scale()).map_err(
        |reason| {
            no_display(
                "replay",
                &reason,
                &format!(
                    "`vesaray replay {} --screen-png screen.png` (the finished picture, before the palette bands, as PNG)",
                    quote_path(&args.file)
                ),
            )
        },
    )?;
    let total = TotalWork::default();
    let _ = total.set(summary.work);
    let mut live = Live::new(
        RaySvga::new(summary.card),
        display,
        args.show.options(label, summary.traced_rows, total),
    );
    let mut reader = recording.open()?;
    let colors = replay(
        &mut reader,
        &mut live,
        |l, aside| match aside {
            Aside::Cost(w) => l.work_slot().set(Some(*w)),
            Aside::Speed(speed) => l.set_speed(speed),
        },
        |l| l.quit(),
    )
    .map_err(Failure::from)?;
    if live.quit() {
        note("stopped");
        return Ok(());
    }
    if reader.cut_short() {
        note(&format!(
            "the recording was cut short (Esc or SIGINT) after {} rows; its end is not known",
            live.rows()
        ));
        live.cut_short_wait();
        return Ok(());
    }
    if let Some(n) = colors {
        let line = format!("Colors used : {n}");
        print_line(&line)?;
        live.back_at_dos(&line);
    }
    Ok(())
}
