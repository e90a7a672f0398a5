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
//! use vesaray::ray::trace::World;
//!
//! let scene = Scene::figure1();
//! let world: World<f32> = scene.world();
//! // The pixel at the centre of Figure 1's screen (X = 320, Z = 240).
//! let c = world.pixel(320, 240);
//! assert!(c.g > c.r);
//! ```
//!
//! The rooms, in the order the data flows (docs/architecture.md draws it):
//!
//! - [`input`]: input files read whole, up to a stated size.
//! - [`scene`]: scene files and the built-in Figure 1 scene, and their text
//!   made safe to quote in error messages.
//! - [`ray`]: the port itself: `Vector`, `Color`, `Sphere`, `Plane`,
//!   `Scene::Ray`, the associative palette, the `RayTrace` loop, RAYSVGA.
//! - [`vesa`]: the PC only: the card, its BIOS, the monitor (`screen`).
//! - [`tga`]: the TARGA writer (and a small reader).
//! - [`paths`]: the byte-identical fast path, the `f64` reference and the
//!   robust path, and which one a run uses.
//! - [`run`]: a whole run with its output files (`vesaray render`).
//! - [`live`]: a run shown live (`vesaray play`), paced by the 486 cost
//!   model, recorded and replayed (`--record`, `vesaray replay`).
//! - [`study`]: the story of one pixel (`vesaray inspect`), the palette
//!   against modern quantisers (`vesaray palette`), run time against error
//!   (`vesaray bench`), a test card.

// A panic is never an answer to input: an unwrap or expect outside the
// tests is denied, or carries an `#[allow]` with the reason it cannot fail.
#![deny(clippy::unwrap_used, clippy::expect_used)]

pub mod input;
pub mod live;
mod pages;
pub mod paths;
pub mod ray;
pub mod run;
pub mod scene;
pub mod study;
#[cfg(test)]
mod test_rng;
pub mod tga;
pub mod vesa;

/// The README, whose Rust example (its "As a library" section) runs as a
/// doctest with `cargo test --doc`; the other code blocks are marked as
/// shell, TOML or text.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
