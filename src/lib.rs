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
//! - [`scene`]: scene files and the built-in Figure 1 scene.
//! - [`trace`]: `Vector`, `Color`, `Sphere`, `Plane`, `Scene::Ray`.
//! - [`palette`]: the associative palette (`Color::Associate`).
//! - [`raytrace`]: the `RayTrace` loop.
//! - [`vesa`]: the card, its BIOS, and RAY's own VESA layer (RAYSVGA).
//! - [`tga`]: the TARGA writer (and a small reader).
//! - [`screen`]: video memory through the DAC, as the monitor shows it.
//! - [`render`]: a whole run with its output files (`vesaray render`).
//! - [`fast`], [`engine`], [`robust`]: the byte-identical fast path, the
//!   `f64` reference and the robust path; [`bench`]: run time against error.

pub mod bench;
pub mod engine;
pub mod fast;
pub mod output;
pub mod palette;
pub mod raytrace;
pub mod real;
pub mod render;
pub mod robust;
pub mod scene;
pub mod screen;
pub mod tga;
pub mod trace;
pub mod vesa;
