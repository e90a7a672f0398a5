//! # vesaray
//!
//! RAY, the ray tracer of Dr. Dobb's Journal (A. Mangen, 1994), brought
//! back faithfully: a bit-exact `f32` port of its tracer and associative
//! palette, its TARGA files, and the Super VGA card it drew on, modelled
//! at the level of the VESA BIOS (VBE 1.2, banked 64 KiB windows, a 6-bit
//! DAC, the two-step load/activate palette).
//!
//! ```
//! use vesaray::scene::Scene;
//! use vesaray::trace::World;
//!
//! let scene = Scene::figure1();
//! let world: World<f32> = scene.world();
//! // The pixel at the centre of Figure 1's screen (X = 320, Z = 240).
//! let c = world.pixel(320, 240);
//! assert!(c.g > c.r);
//! ```
//!
//! The pieces, from scene to screen:
//!
//! - [`scene`]: scene files and the built-in Figure 1 scene; [`quote`]:
//!   their text made safe to quote in error messages.
//! - [`trace`]: `Vector`, `Color`, `Sphere`, `Plane`, `Scene::Ray`.
//! - [`palette`]: the associative palette (`Color::Associate`).
//! - [`raytrace`]: the `RayTrace` loop.
//! - [`vesa`]: the card, its BIOS, and RAY's own VESA layer (RAYSVGA).
//! - [`tga`]: the TARGA writer (and a small reader).
//! - [`screen`]: video memory through the DAC, as the monitor shows it.
//! - [`testcard`]: a test card drawn through BIOS calls and ports.
//! - [`render`]: a whole run with its output files (`vesaray render`).
//! - [`cost`]: the 486 cost model (operations counted per row, weighted
//!   with the 486's cycle counts); [`pace`]: `--speed`.
//! - [`play`]: a run shown live on a display (`vesaray play`); `window`
//!   (cargo feature `window`): the minifb window it draws in.
//! - [`record`]: recordings of RAY's screen calls (`--record`, `vesaray
//!   replay`).
//! - [`moment`]: the screen at a moment of a recording (`replay --at`);
//!   [`call_listing`]: its calls as the reference call log writes them
//!   (`replay --log`); [`animation`]: a run as an animated GIF (`--gif`).
//! - [`inspect`]: the story of one pixel (`vesaray inspect`).
//! - [`quantize`]: the associative palette against modern quantisers
//!   (`vesaray palette`).
//! - [`fast`], [`engine`], [`robust`]: the byte-identical fast path, the
//!   `f64` reference and the robust path; [`mod@bench`]: run time against error.

pub mod animation;
pub mod bench;
pub mod call_listing;
pub mod cost;
pub mod engine;
pub mod fast;
pub mod inspect;
pub mod moment;
pub mod output;
pub mod pace;
pub mod palette;
pub mod play;
pub mod quantize;
pub mod quote;
pub mod raytrace;
pub mod real;
pub mod record;
pub mod render;
pub mod robust;
pub mod scene;
pub mod screen;
#[cfg(test)]
mod test_rng;
pub mod testcard;
pub mod tga;
pub mod trace;
pub mod vesa;
#[cfg(feature = "window")]
pub mod window;
