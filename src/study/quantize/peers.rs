//! The offline quantisers the associative palette is compared with. Each
//! sees the whole picture first, builds a palette of at most 256 8-bit
//! colours, maps every pixel to it, and loads the palette into the 6-bit
//! DAC (the top six bits, as RAY loads `R/4`).

use std::collections::HashMap;

use image::{imageops, Rgba, RgbaImage};
use quantette::wu::{BinnerU8x3, WuU8x3};
use quantette::PaletteSize;

use super::picture::{to_dac, Indexed, Picture};

/// NeuQuant (`color_quant`, A. Dekker 1994) with sampling factor
/// `samplefac` (1 best to 30 fastest), mapped through image's `ColorMap`
/// (`imageops::index_colors`).
#[allow(
    clippy::expect_used,
    reason = "the buffer holds width*height RGBA pixels"
)]
pub fn neuquant(picture: &Picture, samplefac: i32) -> Indexed {
    let rgba: Vec<u8> = picture
        .pixels()
        .flat_map(|[r, g, b]| [r, g, b, 255])
        .collect();
    let nq = color_quant::NeuQuant::new(samplefac, 256, &rgba);
    let image = RgbaImage::from_raw(picture.width as u32, picture.height as u32, rgba)
        .expect("the buffer has width*height pixels");
    let indices = imageops::index_colors::<Rgba<u8>, _>(&image, &nq).into_raw();
    let mut dac = [[0; 3]; 256];
    for (i, d) in dac.iter_mut().enumerate() {
        if let Some([r, g, b, _]) = nq.lookup(i) {
            *d = to_dac([r, g, b]);
        }
    }
    Indexed {
        width: picture.width,
        height: picture.height,
        indices,
        dac,
    }
}

/// The index of the palette colour nearest to `c` (squared RGB distance;
/// the first of equals).
fn nearest(palette: &[[u8; 3]], c: [u8; 3]) -> u8 {
    let d = |p: &[u8; 3]| -> i32 {
        (0..3)
            .map(|k| (p[k] as i32 - c[k] as i32).pow(2))
            .sum::<i32>()
    };
    let mut best = (i32::MAX, 0usize);
    for (i, p) in palette.iter().enumerate() {
        let e = d(p);
        if e < best.0 {
            best = (e, i);
        }
    }
    best.1 as u8
}

/// Maps every pixel to its nearest colour of `palette` (at most 256).
pub fn map_nearest(picture: &Picture, palette: &[[u8; 3]]) -> Indexed {
    let mut cache: HashMap<[u8; 3], u8> = HashMap::new();
    let indices = picture
        .pixels()
        .map(|p| *cache.entry(p).or_insert_with(|| nearest(palette, p)))
        .collect();
    let mut dac = [[0; 3]; 256];
    for (d, &p) in dac.iter_mut().zip(palette) {
        *d = to_dac(p);
    }
    Indexed {
        width: picture.width,
        height: picture.height,
        indices,
        dac,
    }
}

/// Wu's method (greedy orthogonal bipartition of the colour histogram,
/// `quantette`, binned 16×32×16 in sRGB), 256 colours, each pixel mapped
/// to the nearest palette colour.
pub fn wu(picture: &Picture) -> Indexed {
    let pixels: Vec<palette::Srgb<u8>> = picture
        .pixels()
        .map(|[r, g, b]| palette::Srgb::new(r, g, b))
        .collect();
    let palette: Vec<[u8; 3]> = match WuU8x3::run_slice(&pixels, BinnerU8x3::rgb()) {
        Ok(wu) => wu
            .palette(PaletteSize::MAX)
            .iter()
            .map(|c| [c.red, c.green, c.blue])
            .collect(),
        Err(_) => vec![[0, 0, 0]],
    };
    map_nearest(picture, &palette)
}

/// The fixed 6×6×6 colour cube (levels 0, 51, ..., 255; 216 entries,
/// index `36 r + 6 g + b`): no analysis at all, one pass.
pub fn cube(picture: &Picture) -> Indexed {
    let level = |c: u8| (c as u32 * 5 + 127) / 255;
    let indices = picture
        .pixels()
        .map(|[r, g, b]| (36 * level(r) + 6 * level(g) + level(b)) as u8)
        .collect();
    let mut dac = [[0; 3]; 256];
    for (i, d) in dac.iter_mut().enumerate().take(216) {
        let l = |k: usize| to_dac([(k * 51) as u8, 0, 0])[0];
        *d = [l(i / 36), l(i / 6 % 6), l(i % 6)];
    }
    Indexed {
        width: picture.width,
        height: picture.height,
        indices,
        dac,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn picture(pixels: &[[u8; 3]]) -> Picture {
        Picture {
            width: pixels.len(),
            height: 1,
            rgb: pixels.iter().flatten().copied().collect(),
        }
    }

    #[test]
    fn cube_maps_corners_to_corners() {
        let q = cube(&picture(&[
            [0, 0, 0],
            [255, 255, 255],
            [255, 0, 0],
            [30, 26, 25],
        ]));
        // (30, 26, 25) rounds to the levels (1, 1, 0): index 36 + 6.
        assert_eq!(q.indices, [0, 215, 180, 42]);
        assert_eq!(q.shown(215), [255, 255, 255]);
        assert_eq!(q.shown(180), [255, 0, 0]);
        assert_eq!(q.shown(0), [0, 0, 0]);
    }

    #[test]
    fn nearest_takes_the_first_of_equals() {
        let palette = [[10, 0, 0], [0, 10, 0], [0, 0, 0]];
        assert_eq!(nearest(&palette, [5, 5, 0]), 0);
        assert_eq!(nearest(&palette, [1, 1, 1]), 2);
        let q = map_nearest(&picture(&[[9, 1, 0], [0, 0, 2]]), &palette);
        assert_eq!(q.indices, [0, 2]);
        assert_eq!(q.dac[0], [2, 0, 0]);
    }

    #[test]
    fn offline_quantisers_keep_few_colours_exact() {
        let few = picture(&[[200, 0, 0], [0, 200, 0], [0, 0, 200], [40, 40, 40]].repeat(64));
        for q in [wu(&few), neuquant(&few, 1)] {
            let shown: Vec<[u8; 3]> = q.indices.iter().map(|&i| q.shown(i)).collect();
            // Through the 6-bit DAC: 200 -> 50 -> 203, 40 -> 10 -> 40.
            assert_eq!(
                shown[..4],
                [[203, 0, 0], [0, 203, 0], [0, 0, 203], [40, 40, 40]]
            );
        }
    }
}
