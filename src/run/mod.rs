//! A whole run with its files: [`render`] (`vesaray render`) and the [`output`] files that appear whole or not at all.
//! May use: [`crate::scene`], [`crate::ray`], [`crate::vesa`], [`crate::tga`], [`crate::paths`] and [`crate::live`] (recording).

pub mod output;
pub mod render;
