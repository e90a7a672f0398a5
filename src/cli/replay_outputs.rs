//! What `vesaray replay` writes without a window: the screen at a moment
//! (`--screen-png --at`), the call log (`--log`), the run as an animated
//! GIF (`--gif`).

use std::fs::File;
use std::io::{BufReader, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use vesaray::scene::quote::quote_path;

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

/// A recording to read: a file, or standard input (`-`), copied to an
/// anonymous temporary file when it is to be read more than once.
#[derive(Debug)]
pub struct Recording {
    path: PathBuf,
    spooled: Option<File>,
}

impl Recording {
    /// The recording `path`, to be read once.
    pub fn once(path: &Path) -> Recording {
        Recording {
            path: path.to_path_buf(),
            spooled: None,
        }
    }

    /// The recording `path`, to be read more than once: standard input is
    /// copied first.
    pub fn rereadable(path: &Path) -> Result<Recording, Failure> {
        let spooled = if vesaray::input::is_stdio(path) {
            let file = vesaray::input::spool_stdin()
                .map_err(|e| Failure::io(format!("standard input: {e}")))?;
            Some(file)
        } else {
            None
        };
        Ok(Recording {
            path: path.to_path_buf(),
            spooled,
        })
    }

    /// A reader from the start of the recording.
    pub fn open(&self) -> Result<RecordReader<BufReader<File>>, Failure> {
        let file = match &self.spooled {
            Some(file) => file.try_clone().and_then(|mut f| {
                f.seek(SeekFrom::Start(0))?;
                Ok(f)
            }),
            None => vesaray::input::open(&self.path),
        };
        let file = file.map_err(|e| Failure::io(format!("{}: {e}", quote_path(&self.path))))?;
        RecordReader::new(BufReader::with_capacity(1 << 16, file), &self.path)
            .map_err(Failure::from)
    }
}

/// Prints the calls of `recording`, one line each (`--log`).
pub fn log(recording: &Path) -> Result<(), Failure> {
    let mut reader = Recording::once(recording).open()?;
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
    let mut reader = Recording::once(recording).open()?;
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
    let gif_failure = |e: AnimationError| {
        let message = format!("{}: {e}", quote_path(path));
        match e {
            AnimationError::TooLarge => Failure::input(message),
            _ => Failure::io(message),
        }
    };
    let (svga, mut out) = animation.finish().map_err(gif_failure)?;
    out.flush()
        .map_err(|e| Failure::io(format!("{}: {e}", quote_path(path))))?;
    Ok(svga)
}
