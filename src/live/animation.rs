//! A run as an animated GIF (`replay --gif`, `render --gif`): what the
//! screen showed, frame by frame, at the pace of the cost model.
//!
//! - Each frame is the 8-bit screen with the DAC of its moment as the
//!   frame's own palette (entry `i` is DAC register `i` through the PEL
//!   mask, 6-bit values widened as the screen shows them): no
//!   quantising, the pixels are the bytes of video memory.
//! - Time is the cost model's estimate of the run ([`Speed::model`])
//!   over the speed's factor (default 20x the 486DX-33); a frame is taken
//!   every 1/fps of it (default 10 per second). A frame shows the screen
//!   before the row whose estimated time spans its moment. `instant`
//!   takes no time: only the finished picture (and the palette bands).
//! - The finished picture (the screen just before `VESA_ShowPalette`, or
//!   before `VESA_Close` without it) is held [`HOLD_CS`] (3 s), and so are
//!   the palette bands when the run shows them. The text screen after
//!   `VESA_Close` is not part of the animation.
//! - A frame equal to the one before is not written again: the one
//!   before is shown longer. When the DAC did not change, only the band
//!   of rows that changed is encoded (drawn over the frame before).
//!
//! Frames go to the GIF encoder (the `gif` crate, which the image
//! crate's GIF codec is built on: it takes indexed frames with their own
//! palette, which the image crate's encoder would rebuild from RGBA) as
//! they are taken: the memory held is three screens, whatever the length
//! of the run.

use std::borrow::Cow;
use std::io::Write;

use gif::{DisposalMethod, Encoder, EncodingError, Repeat};

use crate::live::cost::{MeteredRows, Work, WorkSlot};
use crate::live::moment::snapshot;
use crate::live::pace::Speed;
use crate::ray::palette::PaletteSink;
use crate::ray::raytrace::{ray_trace, Ending, RayTraceError};
use crate::ray::trace::World;
use crate::ray::{Capture, RayScreen, RaySvga, SetModeError};
use crate::scene::Scene;
use crate::vesa::{CardConfig, Dac, VesaMode};

/// How long the finished picture (and the palette bands) are held, in
/// hundredths of a second: 3 s.
pub const HOLD_CS: u64 = 300;

/// The speed of an animation when none is asked for: 20 times the
/// 486DX-33.
pub const DEFAULT_SPEED: Speed = Speed::Times(20.0);

/// Frames per second when none are asked for.
pub const DEFAULT_FPS: u32 = 10;

/// The most frames per second: a GIF's delays are hundredths of a second
/// and viewers show delays under 2 as 10.
pub const MAX_FPS: u32 = 50;

/// The most frames a GIF may have: 10,000 (at the default 10 a second,
/// over 16 minutes of run).
pub const MAX_GIF_FRAMES: u64 = 10_000;

/// The most bytes a GIF may have: 256 MiB (checked before each frame, so
/// a file ends at most one frame past it, and is then not kept).
pub const MAX_GIF_BYTES: u64 = 256 << 20;

/// Why an animation could not be made.
#[derive(Debug, thiserror::Error)]
pub enum AnimationError {
    /// The encoder could not write a frame (an I/O error, or a frame it
    /// refused).
    #[error("the GIF encoder: {0}")]
    Encode(#[from] EncodingError),
    /// The run failed ([`animate_run`]).
    #[error(transparent)]
    Run(#[from] RayTraceError),
    /// The GIF would pass [`MAX_GIF_FRAMES`] or [`MAX_GIF_BYTES`].
    #[error(
        "the GIF would have more than {MAX_GIF_FRAMES} frames or {} MiB, the limits of a GIF: use a higher --speed or a lower --fps",
        MAX_GIF_BYTES >> 20
    )]
    TooLarge,
}

/// The output of the encoder, counting its bytes.
#[derive(Debug)]
struct Counted<W> {
    inner: W,
    bytes: u64,
}

impl<W: Write> Write for Counted<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.bytes += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// The pace of an animation: `--speed` and `--fps`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GifPace {
    /// The speed (time is the cost model's estimate over its factor).
    pub speed: Speed,
    /// Frames per second, 1 to [`MAX_FPS`].
    pub fps: u32,
}

/// Speeds are never NaN (`Speed`'s parser refuses it).
impl Eq for GifPace {}

impl Default for GifPace {
    fn default() -> GifPace {
        GifPace {
            speed: DEFAULT_SPEED,
            fps: DEFAULT_FPS,
        }
    }
}

/// Traces `scene` on a card built as `card`, metered as `play` meters it
/// (the faithful `f32` rows, the same bytes as every engine), as RAY runs
/// with an output file, and writes the run as an animated GIF into
/// `out`: the frames `replay --gif` makes of a recording of that run.
pub fn animate_run<W: Write>(
    scene: &Scene,
    card: CardConfig,
    out: W,
    pace: &GifPace,
) -> Result<W, AnimationError> {
    let world: World<f32> = scene.world();
    let slot = WorkSlot::default();
    let mut animation =
        Animation::new(RaySvga::new(card), out, pace.speed, pace.fps).with_work(slot.clone());
    let mut rows = MeteredRows::new(scene, &world, move |w| slot.set(Some(w)));
    ray_trace(
        &scene.render,
        &mut rows,
        &mut animation,
        &mut (),
        Ending::File,
    )?;
    Ok(animation.finish()?.1)
}

/// A screen taken for a frame: the indices and the palette.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Still {
    width: u16,
    height: u16,
    indices: Vec<u8>,
    palette: Vec<u8>,
}

impl Still {
    fn of(capture: &Capture) -> Still {
        let (w, h) = (capture.mode.width as usize, capture.mode.height as usize);
        let bpl = capture.mode.bytes_per_scan_line() as usize;
        let mut indices = vec![0u8; w * h];
        for (y, row) in indices.chunks_exact_mut(w).enumerate() {
            if let Some(src) = capture.vram.get(y * bpl..y * bpl + w) {
                row.copy_from_slice(src);
            }
        }
        let dac = Dac {
            regs: capture.dac,
            ..Dac::default()
        };
        let palette = (0..=255u8)
            .flat_map(|i| {
                let p = dac.rgb(i);
                [(p >> 16) as u8, (p >> 8) as u8, p as u8]
            })
            .collect();
        Still {
            width: capture.mode.width,
            height: capture.mode.height,
            indices,
            palette,
        }
    }
}

/// RAYSVGA that writes what its screen shows as an animated GIF to `W`.
/// Give it the cost of each row with [`cost`](Self::cost) before the row
/// (as [`crate::live::record::replay`] does with a recording's cost records),
/// then [`finish`](Self::finish).
pub struct Animation<W: Write> {
    svga: RaySvga,
    out: Option<W>,
    encoder: Option<Encoder<Counted<W>>>,
    speed: Speed,
    fps: u32,
    mode: Option<VesaMode>,
    seconds: f64,
    tick: u64,
    /// The still not yet written, and when (cs) it appears.
    pending: Option<(Still, u64)>,
    /// The still written last.
    written: Option<Still>,
    /// When the picture (and the palette bands) stop being held.
    hold_until: Option<u64>,
    frames: u64,
    error: Option<EncodingError>,
    /// Whether the GIF passed [`MAX_GIF_FRAMES`] or [`MAX_GIF_BYTES`]
    /// (nothing more is written).
    too_large: bool,
    work: Option<WorkSlot>,
    /// Whether the screen may have changed since it was taken last.
    dirty: bool,
}

impl<W: Write> std::fmt::Debug for Animation<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Animation")
            .field("speed", &self.speed)
            .field("fps", &self.fps)
            .field("seconds", &self.seconds)
            .field("frames", &self.frames)
            .finish_non_exhaustive()
    }
}

impl<W: Write> Animation<W> {
    /// An animation of the run on `svga`, into `out`, at `speed` and
    /// `fps` frames per second (1 to [`MAX_FPS`]).
    pub fn new(svga: RaySvga, out: W, speed: Speed, fps: u32) -> Animation<W> {
        Animation {
            svga,
            out: Some(out),
            encoder: None,
            speed,
            fps: fps.clamp(1, MAX_FPS),
            mode: None,
            seconds: 0.0,
            tick: 0,
            pending: None,
            written: None,
            hold_until: None,
            frames: 0,
            error: None,
            too_large: false,
            work: None,
            dirty: true,
        }
    }

    /// Takes the cost of each row from `slot` (taken when the row is
    /// written), as [`cost`](Self::cost) would be given it.
    pub fn with_work(mut self, slot: WorkSlot) -> Self {
        self.work = Some(slot);
        self
    }

    /// The frames written so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// The paced time of the run so far, in seconds.
    pub fn seconds(&self) -> f64 {
        self.seconds
    }

    /// The card.
    pub fn svga(&self) -> &RaySvga {
        &self.svga
    }

    /// When tick `k` is, in hundredths of a second.
    fn tick_cs(&self, k: u64) -> u64 {
        (k * 100 + u64::from(self.fps) / 2) / u64::from(self.fps)
    }

    /// The cost of the next row: the frames whose moments come before
    /// the row is written are taken now.
    pub fn cost(&mut self, w: &Work) {
        let Some(factor) = self.speed.factor() else {
            return;
        };
        let end = self.seconds + self.speed.model().seconds(w) / factor;
        let fps = f64::from(self.fps);
        let due = |k: u64| (k as f64) / fps < end;
        if due(self.tick) {
            // Every tick before the row shows the same screen: it is
            // taken once, and the ticks up to the row are skipped.
            let at = self.tick_cs(self.tick);
            self.take(at);
            let mut next = ((end * fps).ceil() as u64).max(self.tick + 1);
            while due(next) {
                next += 1;
            }
            while next > self.tick + 1 && !due(next - 1) {
                next -= 1;
            }
            self.tick = next;
        }
        self.seconds = end;
    }

    /// Takes the screen as the frame from `at` (cs) on.
    fn take(&mut self, at: u64) {
        if !self.dirty && self.pending.is_some() {
            return;
        }
        self.dirty = false;
        let Some(capture) = snapshot(&mut self.svga, self.mode) else {
            return;
        };
        let still = Still::of(&capture);
        match &self.pending {
            Some((p, _)) if *p == still => {}
            _ => {
                if let Some((p, from)) = self.pending.take() {
                    if at > from {
                        self.write(&p, at - from);
                        self.written = Some(p);
                    }
                }
                self.pending = Some((still, at));
            }
        }
    }

    /// The finished picture, held from the next tick on.
    fn picture(&mut self) {
        if self.hold_until.is_some() {
            return;
        }
        let at = self.tick_cs(self.tick);
        self.take(at);
        self.hold_until = Some(at + HOLD_CS);
    }

    /// Writes `still` shown for `cs` hundredths of a second.
    fn write(&mut self, still: &Still, mut cs: u64) {
        if self.error.is_some() || self.too_large {
            return;
        }
        if self.encoder.is_none() {
            let Some(out) = self.out.take() else { return };
            let out = Counted {
                inner: out,
                bytes: 0,
            };
            let made = Encoder::new(out, still.width, still.height, &[]).and_then(|mut e| {
                e.set_repeat(Repeat::Infinite)?;
                Ok(e)
            });
            match made {
                Ok(e) => self.encoder = Some(e),
                Err(e) => {
                    self.error = Some(e);
                    return;
                }
            }
        }
        // Only the rows that changed, when the palette did not.
        let w = usize::from(still.width);
        let (mut top, mut bottom) = (0, usize::from(still.height));
        if let Some(before) = self.written.as_ref().filter(|b| b.palette == still.palette) {
            let same = |y: usize| before.indices[y * w..][..w] == still.indices[y * w..][..w];
            while top < bottom && same(top) {
                top += 1;
            }
            while bottom > top + 1 && same(bottom - 1) {
                bottom -= 1;
            }
            if top == bottom {
                // The same picture (a repeat of a long delay): one row.
                bottom = top.min(usize::from(still.height) - 1) + 1;
                top = bottom - 1;
            }
        }
        let Some(encoder) = self.encoder.as_mut() else {
            return;
        };
        loop {
            if self.frames >= MAX_GIF_FRAMES || encoder.get_ref().bytes >= MAX_GIF_BYTES {
                self.too_large = true;
                return;
            }
            let delay = cs.min(u64::from(u16::MAX));
            let frame = gif::Frame {
                delay: delay as u16,
                dispose: DisposalMethod::Keep,
                top: top as u16,
                left: 0,
                width: still.width,
                height: (bottom - top) as u16,
                palette: Some(still.palette.clone()),
                buffer: Cow::Borrowed(&still.indices[top * w..bottom * w]),
                ..gif::Frame::default()
            };
            if let Err(e) = encoder.write_frame(&frame) {
                self.error = Some(e);
                return;
            }
            self.frames += 1;
            cs -= delay;
            if cs == 0 {
                break;
            }
            // The rest of a delay longer than a GIF's: one row of the
            // same still again.
            bottom = top + 1;
        }
    }

    /// Writes the last frame and the end of the GIF; gives back the card
    /// and the output.
    pub fn finish(mut self) -> Result<(RaySvga, W), AnimationError> {
        self.picture();
        if let (Some((p, from)), Some(until)) = (self.pending.take(), self.hold_until) {
            self.write(&p, until.saturating_sub(from).max(1));
        }
        if let Some(e) = self.error.take() {
            return Err(e.into());
        }
        if self.too_large {
            return Err(AnimationError::TooLarge);
        }
        let out = match (self.encoder.take(), self.out.take()) {
            (Some(e), _) => e.into_inner()?.inner,
            (None, Some(out)) => out,
            (None, None) => unreachable!("the output is either in the encoder or not yet"),
        };
        Ok((self.svga, out))
    }
}

impl<W: Write> PaletteSink for Animation<W> {
    fn load_color(&mut self, index: u8, r: i32, g: i32, b: i32) {
        self.svga.load_color(index, r, g, b);
    }
    fn activate_palette(&mut self) {
        self.dirty = true;
        self.svga.activate_palette();
    }
}

impl<W: Write> RayScreen for Animation<W> {
    fn set_mode(&mut self, mode: u16, width: u16, height: u16) -> Result<(), SetModeError> {
        self.dirty = true;
        self.svga.set_mode(mode, width, height)?;
        self.mode = VesaMode::find(mode);
        Ok(())
    }
    fn load_black_palette(&mut self) {
        self.svga.load_black_palette();
    }
    fn load_bw_palette(&mut self) {
        self.svga.load_bw_palette();
    }
    fn write_pixel(&mut self, x: u16, y: u16, pixels: &[u8]) {
        if let Some(w) = self.work.as_ref().and_then(|s| s.take()) {
            self.cost(&w);
        }
        self.dirty = true;
        self.svga.write_pixel(x, y, pixels);
    }
    fn beep(&mut self) {
        self.svga.beep();
    }
    fn wait_key(&mut self) {
        self.svga.wait_key();
    }
    fn show_palette(&mut self) {
        self.picture();
        self.dirty = true;
        self.svga.show_palette();
        if let Some(at) = self.hold_until {
            self.take(at);
            self.hold_until = Some(at + HOLD_CS);
        }
    }
    fn close(&mut self) {
        self.picture();
        // The last screen is held until `finish`, which writes it.
        if let (Some((p, from)), Some(until)) = (self.pending.take(), self.hold_until) {
            self.write(&p, until.saturating_sub(from).max(1));
            self.written = Some(p);
        }
        self.svga.close();
        self.mode = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::live::cost::CostModel;

    /// An animation of the default card into memory.
    fn animation(speed: Speed, fps: u32) -> Animation<Vec<u8>> {
        Animation::new(RaySvga::new(CardConfig::default()), Vec::new(), speed, fps)
    }

    /// The frames of `gif`: (top, rows, delay, palette).
    fn frames(gif: &[u8]) -> Vec<(u16, u16, u16, Vec<u8>)> {
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::Indexed);
        let mut decoder = options.read_info(gif).unwrap();
        let mut out = Vec::new();
        while let Some(f) = decoder.read_next_frame().unwrap() {
            out.push((f.top, f.height, f.delay, f.palette.clone().unwrap()));
        }
        out
    }

    #[test]
    fn frames_are_taken_at_their_ticks_and_the_picture_is_held() {
        let work = max_work();
        // Each row takes 0.33 s at this speed: the rows end at 0.33,
        // 0.66, 0.99 and 1.32 s, between the ticks of 10 frames a second.
        let factor = CostModel::I486DX_33.seconds(&work) / 0.33;
        let mut a = animation(Speed::Times(factor), 10);
        a.set_mode(0x100, 640, 400).unwrap();
        a.load_black_palette();
        a.load_color(1, 63, 0, 0);
        a.activate_palette();
        for y in 0..4 {
            a.cost(&work);
            a.write_pixel(0, y, &[1; 640]);
        }
        a.load_color(2, 0, 63, 0);
        a.activate_palette();
        a.beep();
        a.close();
        assert!((a.seconds() - 1.32).abs() < 1e-9);
        let (_, gif) = a.finish().unwrap();
        let f = frames(&gif);
        let delays: Vec<u16> = f.iter().map(|f| f.2).collect();
        // Black to 0.4 s; row 0 to 0.7; rows 0-1 to 1.0; rows 0-2 to 1.4;
        // the picture (its last palette) for 3 s.
        assert_eq!(delays, [40, 30, 30, 40, 300]);
        // The whole screen first, then only the row that changed; the
        // picture's DAC changed, so it is whole again.
        let bands: Vec<(u16, u16)> = f.iter().map(|f| (f.0, f.1)).collect();
        assert_eq!(bands, [(0, 400), (0, 1), (1, 1), (2, 1), (0, 400)]);
        let red = |p: &[u8]| p[3..6] == [255, 0, 0];
        assert!(f.iter().all(|f| red(&f.3)));
        assert_eq!(f[3].3[6..9], [0, 0, 0]);
        assert_eq!(f[4].3[6..9], [0, 255, 0]);
    }

    #[test]
    fn more_than_max_gif_frames_is_an_error_and_stops_writing() {
        let work = max_work();
        // A row a tick: every row written is a frame.
        let factor = CostModel::I486DX_33.seconds(&work) / 0.1;
        let mut a = animation(Speed::Times(factor), 10);
        a.set_mode(0x100, 640, 400).unwrap();
        for k in 0..MAX_GIF_FRAMES + 10 {
            a.cost(&work);
            a.write_pixel(0, (k % 400) as u16, &[(k / 400 % 250) as u8 + 1; 640]);
        }
        assert_eq!(a.frames(), MAX_GIF_FRAMES);
        a.close();
        assert!(matches!(a.finish(), Err(AnimationError::TooLarge)));
    }

    #[test]
    fn instant_is_the_picture_only_and_long_delays_are_split() {
        let mut a = animation(Speed::Instant, 10);
        a.set_mode(0x101, 640, 480).unwrap();
        a.cost(&max_work());
        a.write_pixel(0, 0, &[7; 640]);
        a.close();
        let (_, gif) = a.finish().unwrap();
        assert_eq!(frames(&gif).iter().map(|f| f.2).collect::<Vec<_>>(), [300]);

        // A row of 1,000 s at 1 frame a second: the black screen is
        // shown for 1,000 s, in two frames (a GIF's delay is at most
        // 655.35 s).
        let w = Work {
            pixels: 640,
            ..Work::default()
        };
        let factor = CostModel::I486DX_33.seconds(&w) / 1000.0;
        let mut a = animation(Speed::Times(factor), 1);
        a.set_mode(0x101, 640, 480).unwrap();
        a.load_color(9, 1, 2, 3);
        a.activate_palette();
        a.cost(&w);
        a.write_pixel(0, 0, &[9; 640]);
        a.close();
        let (_, gif) = a.finish().unwrap();
        let f = frames(&gif);
        let delays: Vec<u16> = f.iter().map(|f| f.2).collect();
        assert_eq!(delays, [65535, 34465, 300]);
        assert_eq!((f[1].0, f[1].1), (0, 1));
    }

    fn max_work() -> Work {
        crate::live::record::max_row_work(640)
    }
}
