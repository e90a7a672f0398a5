//! `vesaray replay`: a recording played back, in the window or to a PNG.

use std::path::PathBuf;

use clap::Args;

use super::args::Failure;
use super::play::{no_display, open_display, ShowArgs};
use super::stdout::print_line;
use vesaray::live::play::{Live, TotalWork};
use vesaray::live::record::{replay, RecordError, RecordReader};
use vesaray::ray::RaySvga;
use vesaray::run::output::Plan;
use vesaray::run::render::write_png;
use vesaray::vesa::screen::capture_frame;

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

/// A recording's error: exit 2 for bad input, 1 for a failed read.
fn record_failure(e: RecordError) -> Failure {
    let code = if e.is_bad_input() { 2 } else { 1 };
    failure(code)(e.to_string())
}

/// Runs `vesaray replay`: the recording is read as it is played, one
/// record at a time.
pub fn run(args: &ReplayArgs) -> Result<(), Failure> {
    let mut plan = Plan::new();
    plan.input("the recording", &args.file);
    if let Some(png) = &args.screen_png {
        plan.output("--screen-png", png);
    }
    if let Some(file) = plan.open()?.take("--screen-png") {
        let png = file.path().to_path_buf();
        let mut reader = RecordReader::open(&args.file).map_err(record_failure)?;
        let mut svga = RaySvga::new(reader.card());
        // Every record is checked before the PNG is written.
        let colors =
            replay(&mut reader, &mut svga, |_, _| {}, |_| false).map_err(record_failure)?;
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
    // A first reading checks the whole file before a window opens, and
    // finds the window's size, the rows and the total work.
    let summary = RecordReader::open(&args.file)
        .and_then(RecordReader::summarize)
        .map_err(record_failure)?;
    let label = format!("replay {}", args.file.display());
    let display = open_display(summary.width, summary.height, &format!("vesaray {label}"))
        .map_err(|reason| no_display("vesaray replay", &reason))?;
    let total = TotalWork::default();
    let _ = total.set(summary.work);
    let mut live = Live::new(
        RaySvga::new(summary.card),
        display,
        args.show.options(label, summary.traced_rows, total),
    );
    let mut reader = RecordReader::open(&args.file).map_err(record_failure)?;
    let colors = replay(
        &mut reader,
        &mut live,
        |l, w| l.work_slot().set(Some(*w)),
        |l| l.quit(),
    )
    .map_err(record_failure)?;
    if live.quit() {
        eprintln!("vesaray: stopped");
        return Ok(());
    }
    if let Some(n) = colors {
        print_line(&format!("Colors used : {n}"))?;
    }
    Ok(())
}
