//! `vesaray replay`: a recording played back, in the window or to a PNG.

use std::path::PathBuf;

use clap::Args;

use super::args::Failure;
use super::play::{no_display, open_display, ShowArgs};
use super::stdout::print_line;
use vesaray::cost::Work;
use vesaray::output::PendingFile;
use vesaray::play::{Live, TotalWork};
use vesaray::record::{replay, Event, Recording};
use vesaray::render::write_png;
use vesaray::screen::capture_frame;
use vesaray::vesa::RaySvga;

#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// The recording (written by `vesaray play --record FILE`).
    file: PathBuf,
    #[command(flatten)]
    show: ShowArgs,
    /// Write the last graphics screen (before `VESA_Close`) as PNG,
    /// without a window.
    #[arg(long, value_name = "FILE")]
    screen_png: Option<PathBuf>,
}

fn failure(code: u8) -> impl Fn(String) -> Failure {
    move |message| Failure { message, code }
}

/// Runs `vesaray replay`.
pub fn run(args: &ReplayArgs) -> Result<(), Failure> {
    let recording = Recording::load(&args.file).map_err(|e| {
        let code = if matches!(e, vesaray::record::RecordError::Io { .. }) {
            1
        } else {
            2
        };
        failure(code)(e.to_string())
    })?;
    if let Some(png) = &args.screen_png {
        let file = PendingFile::create(png).map_err(|e| failure(1)(e.to_string()))?;
        let mut svga = RaySvga::new(recording.card);
        let colors = replay(&recording, &mut svga, |_, _| {}, |_| false)
            .map_err(|e| failure(2)(e.to_string()))?;
        let Some(capture) = svga.capture() else {
            return Err(failure(2)(format!(
                "{}: the recording never leaves a graphics mode (no VESA_Close)",
                args.file.display()
            )));
        };
        let frame = capture_frame(capture);
        write_png(
            file,
            &frame.to_rgb(),
            frame.width as u32,
            frame.height as u32,
        )
        .map_err(|e| failure(1)(e.to_string()))?;
        if let Some(n) = colors {
            print_line(&format!("Colors used : {n}"))?;
        }
        eprintln!("vesaray: wrote {}", png.display());
        return Ok(());
    }
    let (w, h) = recording
        .events
        .iter()
        .find_map(|e| match e {
            Event::SetMode { width, height, .. } => Some((*width, *height)),
            _ => None,
        })
        .unwrap_or((640, 400));
    let label = format!("replay {}", args.file.display());
    let display = open_display(w, h, &format!("vesaray {label}"))
        .map_err(|reason| no_display("vesaray replay", &reason))?;
    let rows = recording.traced_rows() as u32;
    let total = TotalWork::default();
    let _ = total.set(
        recording
            .events
            .iter()
            .fold(Work::default(), |acc, e| match e {
                Event::Cost(w) => acc.plus(w),
                _ => acc,
            }),
    );
    let mut live = Live::new(
        RaySvga::new(recording.card),
        display,
        args.show.options(label, rows, total),
    );
    let colors = replay(
        &recording,
        &mut live,
        |l, w| l.work_slot().set(Some(*w)),
        |l| l.quit(),
    )
    .map_err(|e| failure(2)(e.to_string()))?;
    if live.quit() {
        eprintln!("vesaray: stopped");
        return Ok(());
    }
    if let Some(n) = colors {
        print_line(&format!("Colors used : {n}"))?;
    }
    Ok(())
}
