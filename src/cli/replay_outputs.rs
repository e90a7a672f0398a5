//! What `vesaray replay` writes without a window: the screen at a moment
//! (`--screen-png --at`), the call log (`--log`), the run as an animated
//! GIF (`--gif`).

use std::io::{BufWriter, Write};
use std::path::Path;

use super::args::Failure;
use super::stdout::print;
use vesaray::live::animation::{Animation, AnimationError, DEFAULT_SPEED};
use vesaray::live::call_listing::list_calls;
use vesaray::live::moment::{Moment, MomentWatch};
use vesaray::live::pace::Speed;
use vesaray::live::record::{Aside, Event, RecordReader, Replayer};
use vesaray::ray::RaySvga;
use vesaray::run::output::PendingFile;
use vesaray::run::render::encode_screen_png;

/// Prints the calls of `recording`, one line each (`--log`).
pub fn log(recording: &Path) -> Result<(), Failure> {
    let mut reader = RecordReader::open(recording).map_err(Failure::from)?;
    list_calls(&mut reader, 1 << 16, print)
}

/// What a headless `replay` writes, made in one reading of `recording`
/// (which checks every record): the screen at `moment` encoded as PNG
/// into `png`, and the run as an animated GIF into `gif` at `speed`
/// (default 20x) and `fps`; neither file is committed. Returns `Colors
/// used` (0 when the recording has no end record).
pub fn headless(
    recording: &Path,
    png: Option<(&mut PendingFile, Moment)>,
    gif: Option<&mut PendingFile>,
    speed: Option<Speed>,
    fps: u32,
) -> Result<u32, Failure> {
    let mut reader = RecordReader::open(recording).map_err(Failure::from)?;
    let (png, moment) = match png {
        Some((file, moment)) => (Some(file), Some(MomentWatch::new(reader.card(), moment))),
        None => (None, None),
    };
    let mut watch = moment;
    let gif_path = gif.as_ref().map(|f| f.path().to_path_buf());
    let mut animation = gif.map(|file| {
        Animation::new(
            RaySvga::new(reader.card()),
            BufWriter::with_capacity(1 << 16, &mut *file),
            speed.unwrap_or(DEFAULT_SPEED),
            fps,
        )
    });
    let mut player = Replayer::default();
    let mut played = false;
    let mut colors = 0;
    while let Some(event) = reader.next_event()? {
        if let Some(w) = watch.as_mut() {
            w.see(&event, &reader)?;
        }
        if let Event::End(n) = event {
            colors = n;
        }
        if let (Some(a), false) = (animation.as_mut(), played) {
            played = player
                .play(event, &reader, a, &mut |a, aside| {
                    if let Aside::Cost(w) = aside {
                        a.cost(w)
                    }
                })?
                .is_some();
        }
    }
    if let (Some(w), Some(file)) = (watch, png) {
        let capture = w.finish(&reader)?;
        encode_screen_png(file, &capture).map_err(|e| Failure::io(e.to_string()))?;
    }
    if let (Some(a), Some(path)) = (animation, gif_path) {
        finish_gif(a, &path)?;
    }
    Ok(colors)
}

/// Ends the GIF of `animation` (written to `path`) and flushes it.
pub fn finish_gif<W: Write>(animation: Animation<W>, path: &Path) -> Result<RaySvga, Failure> {
    let gif_failure = |e: AnimationError| Failure::io(format!("{}: {e}", path.display()));
    let (svga, mut out) = animation.finish().map_err(gif_failure)?;
    out.flush()
        .map_err(|e| Failure::io(format!("{}: {e}", path.display())))?;
    Ok(svga)
}
