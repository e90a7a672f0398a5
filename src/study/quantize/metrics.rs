//! How far a palette picture is from the true-colour picture.

use palette::color_difference::Ciede2000;
use palette::{IntoColor, Lab, Srgb};
use serde::Serialize;

use super::picture::{Indexed, Picture};

/// The errors of one palette picture against the true-colour picture.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Metrics {
    /// Mean squared error over R, G and B (0..255 units).
    pub mse: f64,
    /// Peak signal-to-noise ratio, `10 log10(255² / MSE)`, in dB.
    pub psnr: f64,
    /// Mean CIEDE2000 ΔE over the pixels (sRGB, D65).
    pub mean_de2000: f64,
    /// Distinct palette entries on the screen.
    pub colors_on_screen: usize,
    /// Pixels shown black although their true colour is not black at the
    /// DAC's 6 bits.
    pub black_pixels: usize,
}

/// CIELAB of an 8-bit sRGB colour.
pub fn lab(c: [u8; 3]) -> Lab {
    Srgb::new(c[0], c[1], c[2])
        .into_format::<f32>()
        .into_color()
}

/// The true-colour picture in CIELAB, computed once for many measurements.
#[derive(Debug, Clone)]
pub struct Reference<'a> {
    picture: &'a Picture,
    lab: Vec<Lab>,
}

impl<'a> Reference<'a> {
    /// Converts the picture to CIELAB.
    pub fn new(picture: &'a Picture) -> Self {
        let mut cache = std::collections::HashMap::new();
        let lab = picture
            .pixels()
            .map(|p| *cache.entry(p).or_insert_with(|| lab(p)))
            .collect();
        Reference { picture, lab }
    }

    /// Measures `shown` against the picture.
    pub fn measure(&self, shown: &Indexed) -> Metrics {
        let table: Vec<[u8; 3]> = (0..=255u8).map(|i| shown.shown(i)).collect();
        let table_lab: Vec<Lab> = table.iter().map(|&c| lab(c)).collect();
        let mut used = [false; 256];
        let (mut se, mut de, mut black) = (0u64, 0f64, 0usize);
        for ((p, &i), l) in self.picture.pixels().zip(&shown.indices).zip(&self.lab) {
            used[i as usize] = true;
            let s = table[i as usize];
            for k in 0..3 {
                let d = p[k] as i64 - s[k] as i64;
                se += (d * d) as u64;
            }
            de += l.difference(table_lab[i as usize]) as f64;
            if s == [0, 0, 0] && p.iter().any(|&c| c >= 4) {
                black += 1;
            }
        }
        let n = shown.indices.len().max(1) as f64;
        let mse = se as f64 / (3.0 * n);
        Metrics {
            mse,
            psnr: if mse == 0.0 {
                f64::INFINITY
            } else {
                10.0 * (255.0f64 * 255.0 / mse).log10()
            },
            mean_de2000: de / n,
            colors_on_screen: used.iter().filter(|&&u| u).count(),
            black_pixels: black,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_and_black_pixels_are_counted() {
        let p = Picture {
            width: 2,
            height: 1,
            rgb: vec![0, 0, 0, 252, 128, 4],
        };
        let mut dac = [[0; 3]; 256];
        dac[1] = [63, 32, 1];
        let exact = Indexed {
            width: 2,
            height: 1,
            indices: vec![0, 1],
            dac,
        };
        // 252 -> 63 -> 255 and 128 -> 32 -> 130: not quite exact.
        let m = Reference::new(&p).measure(&exact);
        assert_eq!(m.colors_on_screen, 2);
        assert_eq!(m.black_pixels, 0);
        assert!(m.psnr > 40.0 && m.mean_de2000 < 1.0, "{m:?}");
        let black = Indexed {
            indices: vec![0, 0],
            ..exact
        };
        let m = Reference::new(&p).measure(&black);
        assert_eq!((m.colors_on_screen, m.black_pixels), (1, 1));
        assert!(m.psnr < 10.0);
    }
}
