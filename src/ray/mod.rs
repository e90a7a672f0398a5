//! RAY itself, the port of the listing: the float type, the light model of `Scene::Ray`, the associative palette, the `RayTrace` loop and RAYSVGA (`RayScreen`).
//! May use: [`crate::scene`] for the scene it traces and [`crate::vesa`] through BIOS calls and ports only ([`raysvga`]); [`crate::tga`] for the file `RayTrace` writes.

pub mod palette;
pub mod raysvga;
pub mod raytrace;
pub mod real;
pub mod trace;

pub use raysvga::{Call, CallLog, Capture, RayScreen, RaySvga, SetModeError};
