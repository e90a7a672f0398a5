//! Holds: the associative palette against modern quantisers, their metrics and the contact sheet.
//! May use: [`crate::ray`], [`crate::scene`], [`crate::paths`], [`crate::tga`].
//!
//! The associative palette against modern quantisers (`vesaray palette`).
//!
//! RAY maps every traced colour to one of 256 VGA palette entries *while
//! it traces*, in one pass in raster order, with its associative palette
//! (`Color::Associate`). This module puts that online quantiser beside
//! offline ones that see the whole true-colour picture first: NeuQuant
//! (`color_quant`, through image's `ColorMap`), Wu's method (`quantette`)
//! and a fixed 6×6×6 colour cube. Each result is shown as the card shows
//! it, through the 6-bit DAC, and measured against the same true-colour
//! picture (the TGA file's bytes): PSNR, mean CIEDE2000, palette entries
//! on screen, pixels that went black, run time.
//!
//! - [`picture`]: the true-colour picture and a palette picture.
//! - [`metrics`]: PSNR, CIEDE2000, black pixels.
//! - [`associative`]: RAY's palette, replayed on the traced colours.
//! - [`peers`]: NeuQuant, Wu, the fixed cube.
//! - [`study`]: the sweep and the table.
//! - [`sheet`]: the contact sheet.

pub mod associative;
pub mod metrics;
pub mod peers;
pub mod picture;
pub mod sheet;
pub mod study;
