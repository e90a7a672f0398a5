//! The control keys of a live run ([`Input`]): handled as the frames are
//! shown, at any time, key waits and pauses included.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::sleep;
use std::time::Instant;

use super::*;

impl<D: Display> Live<D> {
    /// Quits, as Esc does, once `flag` is set (by SIGINT).
    pub fn with_interrupt(mut self, flag: Arc<AtomicBool>) -> Self {
        self.interrupt = Some(flag);
        self
    }

    /// Where each speed change made with the keys is put, for the
    /// recording.
    pub fn speed_changes(&self) -> SpeedSlot {
        self.speed_changes.clone()
    }

    /// Goes on at `speed` (a speed key, or a replay following its
    /// recording): the title says it at once, and what comes next is
    /// paced by it.
    pub fn set_speed(&mut self, speed: Speed) {
        self.pacer.set_speed(speed, self.clock.elapsed());
        self.options.speed = speed;
    }

    /// Takes the seek keys (a replay, which carries them out); in a
    /// traced run, which cannot seek, they are keys like any other.
    pub fn with_seeking(mut self) -> Self {
        self.seeks = Some(Vec::new());
        self
    }

    /// The seeks asked for with the keys since the last call.
    pub fn take_seeks(&mut self) -> Vec<Seek> {
        self.seeks.as_mut().map(std::mem::take).unwrap_or_default()
    }

    /// A speed key: one step slower or faster, recorded.
    fn step_speed(&mut self, faster: bool) {
        let speed = if faster {
            self.options.speed.faster()
        } else {
            self.options.speed.slower()
        };
        self.set_speed(speed);
        self.speed_changes.set(Some(speed));
        self.say(&format!("speed {speed}"));
    }

    /// Shows `frame` and handles the control keys; true if another key was
    /// pressed.
    pub(super) fn show(&mut self, frame: &Frame) -> bool {
        let title = self.title(false);
        let inputs = self.inputs(frame, &title);
        self.last_frame = Some(Instant::now());
        let mut key = false;
        for input in inputs {
            match input {
                Input::Quit => {
                    self.quit.set(true);
                    return false;
                }
                Input::Pause => self.pause(),
                Input::Save => self.save(frame),
                Input::Slower => self.step_speed(false),
                Input::Faster => self.step_speed(true),
                Input::Seek(seek) if self.seeks.is_some() => {
                    self.seeks.get_or_insert_with(Vec::new).push(seek);
                    // A seek ends a key wait of the replay too.
                    key = true;
                }
                Input::Seek(_) | Input::Key => key = true,
            }
            if self.quit.get() {
                return false;
            }
        }
        key
    }

    /// `frame` shown under `title`: what the user did (Esc once SIGINT
    /// came).
    fn inputs(&mut self, frame: &Frame, title: &str) -> Vec<Input> {
        let mut inputs = self.display.show(frame, title);
        if self
            .interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
        {
            inputs.insert(0, Input::Quit);
        }
        inputs
    }

    /// Paused: shows the screen until P or Pause again (or quit); the
    /// speed keys and F5 still work.
    fn pause(&mut self) {
        self.clock.pause(Instant::now());
        let frame = self.frame();
        self.say("paused (P resumes)");
        'wait: loop {
            let title = self.title(true);
            for input in self.inputs(&frame, &title) {
                match input {
                    Input::Quit => {
                        self.quit.set(true);
                        break 'wait;
                    }
                    Input::Pause => break 'wait,
                    Input::Save => self.save(&frame),
                    Input::Slower => self.step_speed(false),
                    Input::Faster => self.step_speed(true),
                    Input::Seek(seek) => {
                        if let Some(seeks) = self.seeks.as_mut() {
                            seeks.push(seek);
                            break 'wait;
                        }
                    }
                    Input::Key => {}
                }
            }
            sleep(FRAME);
        }
        self.clock.resume(Instant::now());
    }

    /// Saves `frame` as PNG in the save directory.
    fn save(&mut self, frame: &Frame) {
        let shot = self.options.capture_aspect.map(|a| a.apply(frame));
        let frame = shot.as_ref().unwrap_or(frame);
        let path = (1..)
            .map(|n| {
                self.options
                    .save_dir
                    .join(format!("vesaray-screen-{n}.png"))
            })
            .find(|p| !p.exists())
            .unwrap_or_else(|| self.options.save_dir.join("vesaray-screen.png"));
        let result = PendingFile::create(&path)
            .map_err(|e| e.to_string())
            .and_then(|file| {
                write_png(
                    file,
                    &frame.to_rgb(),
                    frame.width as u32,
                    frame.height as u32,
                )
                .map_err(|e| e.to_string())
            });
        match result {
            Ok(()) => {
                let shown = absolute(&path);
                note(&format!("saved the screen to {}", quote_path(&shown)));
                self.saved.push(shown);
            }
            Err(e) => note(&format!("could not save the screen: {e}")),
        }
    }
}

/// The path made absolute against the current directory.
fn absolute(path: &Path) -> PathBuf {
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir()
            .map(|d| d.join(path))
            .unwrap_or_else(|_| path.to_path_buf())
    }
}
