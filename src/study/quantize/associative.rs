//! RAY's associative palette on the traced colours, as `RayTrace` runs it:
//! one pass in raster order, each pixel decided the moment it is traced.

use crate::ray::palette::{AssociativePalette, PaletteError, PaletteSink};
use crate::ray::trace::Color;

use super::picture::Indexed;

/// The associative palette's parameters: `Spread`, `Search`, `A`, `A0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Params {
    /// `Spread`.
    pub spread: i32,
    /// `Search`.
    pub search: i32,
    /// `A`, the table size.
    pub a: usize,
    /// `A0`, the visibility threshold.
    pub a0: usize,
}

/// RAYSVGA's memory palette: what `VESA_LoadColor` writes. `RayTrace`
/// activates it at the end, so it is the final DAC.
struct MemoryPalette([[u8; 3]; 256]);

impl PaletteSink for MemoryPalette {
    fn load_color(&mut self, index: u8, r: i32, g: i32, b: i32) {
        // The DAC keeps the low six bits of what it is given.
        self.0[index as usize] = [r, g, b].map(|v| (v & 0x3f) as u8);
    }
    fn activate_palette(&mut self) {}
}

/// Runs the associative palette over `colors` (raster order) and returns
/// the screen and the DAC, with `AssociativeAllocated` (`Colors used`).
pub fn run(
    colors: &[Color<f32>],
    width: usize,
    height: usize,
    params: Params,
) -> Result<(Indexed, u32), PaletteError> {
    let mut palette = AssociativePalette::new(params.a, params.a0)?;
    let mut memory = MemoryPalette([[0; 3]; 256]);
    let indices = colors
        .iter()
        .map(|c| palette.associate(c, params.spread, params.search, &mut memory))
        .collect();
    Ok((
        Indexed {
            width,
            height,
            indices,
            dac: memory.0,
        },
        palette.allocated(),
    ))
}
