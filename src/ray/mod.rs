//! RAY itself, the port of the listing: the float type, the light model of `Scene::Ray`, the associative palette, the `RayTrace` loop, RAYSVGA (`RayScreen`) and its calls as values ([`calls`]).
//! May use: [`crate::vesa`] through BIOS calls and ports only (and its mode table for `RayTrace`'s `Mode`) ([`raysvga`], on a [`crate::vesa::PcBus`]); [`crate::tga`] for the file `RayTrace` writes.

pub mod calls;
pub mod num;
pub mod palette;
pub mod raysvga;
pub mod raytrace;
pub mod real;
pub mod trace;

pub use calls::{Call, CallLog, CallSink, Tapped};
pub use raysvga::{Capture, RayScreen, RaySvga, SetModeError};
