//! A small reader of X Window Dump files (`xwd`), enough for screenshots
//! of a TrueColor screen of 24 or 32 bits per pixel (what Xvfb makes).
//! Shared by the window test and `examples/xwd_to_png.rs`, which do not
//! use all of it.
#![allow(dead_code)]

/// A screenshot: `width * height` pixels, `0x00RRGGBB`.
pub struct Dump {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<u32>,
}

/// Parses an XWD file (version 7, ZPixmap).
pub fn parse(bytes: &[u8]) -> Result<Dump, String> {
    let field = |i: usize| -> Result<u32, String> {
        bytes
            .get(4 * i..4 * i + 4)
            .map(|b| u32::from_be_bytes([b[0], b[1], b[2], b[3]]))
            .ok_or_else(|| "the file is shorter than an XWD header".to_string())
    };
    let header_size = field(0)? as usize;
    if field(1)? != 7 {
        return Err(format!("XWD version {} (expected 7)", field(1)?));
    }
    if field(2)? != 2 {
        return Err("not a ZPixmap dump".into());
    }
    let (width, height) = (field(4)? as usize, field(5)? as usize);
    let lsb_first = field(7)? == 0;
    let bits_per_pixel = field(11)? as usize;
    let bytes_per_line = field(12)? as usize;
    let masks = [field(14)?, field(15)?, field(16)?];
    let ncolors = field(19)? as usize;
    if bits_per_pixel != 32 && bits_per_pixel != 24 {
        return Err(format!("{bits_per_pixel} bits per pixel is not supported"));
    }
    let start = header_size + 12 * ncolors;
    let data = bytes
        .get(start..start + bytes_per_line * height)
        .ok_or("the XWD file is truncated")?;
    let step = bits_per_pixel / 8;
    let channel = |v: u32, mask: u32| -> u32 {
        if mask == 0 {
            return 0;
        }
        let v = (v & mask) >> mask.trailing_zeros();
        let bits = (mask >> mask.trailing_zeros()).count_ones();
        if bits >= 8 {
            v >> (bits - 8)
        } else {
            v << (8 - bits)
        }
    };
    let mut pixels = Vec::with_capacity(width * height);
    for y in 0..height {
        let row = &data[y * bytes_per_line..];
        for x in 0..width {
            let b = &row[x * step..x * step + step];
            let mut v = 0u32;
            for (i, &byte) in b.iter().enumerate() {
                if lsb_first {
                    v |= (byte as u32) << (8 * i);
                } else {
                    v = (v << 8) | byte as u32;
                }
            }
            let [r, g, bl] = masks.map(|m| channel(v, m));
            pixels.push((r << 16) | (g << 8) | bl);
        }
    }
    Ok(Dump {
        width,
        height,
        pixels,
    })
}

impl Dump {
    /// Where `image` (`w` x `h`) appears exactly, if anywhere.
    pub fn find(&self, image: &[u32], w: usize, h: usize) -> Option<(usize, usize)> {
        if w > self.width || h > self.height {
            return None;
        }
        for oy in 0..=self.height - h {
            for ox in 0..=self.width - w {
                let at = |x: usize, y: usize| self.pixels[(oy + y) * self.width + ox + x];
                if at(0, 0) != image[0] || at(w - 1, h - 1) != image[w * h - 1] {
                    continue;
                }
                if (0..h).all(|y| {
                    let a = (oy + y) * self.width + ox;
                    self.pixels[a..a + w] == image[y * w..(y + 1) * w]
                }) {
                    return Some((ox, oy));
                }
            }
        }
        None
    }

    /// How many pixels of `image` differ when placed at `(ox, oy)`.
    pub fn differences(&self, image: &[u32], w: usize, h: usize, ox: usize, oy: usize) -> usize {
        let mut n = 0;
        for y in 0..h {
            for x in 0..w {
                let p = self
                    .pixels
                    .get((oy + y) * self.width + ox + x)
                    .copied()
                    .unwrap_or(u32::MAX);
                if p != image[y * w + x] {
                    n += 1;
                }
            }
        }
        n
    }

    /// The part `(ox, oy, w, h)` as R, G, B bytes.
    pub fn crop_rgb(&self, ox: usize, oy: usize, w: usize, h: usize) -> Vec<u8> {
        let mut out = Vec::with_capacity(w * h * 3);
        for y in oy..oy + h {
            for x in ox..ox + w {
                let p = self.pixels[y * self.width + x];
                out.extend_from_slice(&[(p >> 16) as u8, (p >> 8) as u8, p as u8]);
            }
        }
        out
    }
}
