//! The contact sheet: the true-colour picture and the palette pictures
//! side by side, three to a row.

use super::study::Pictures;

/// The gap between tiles, pixels.
const GAP: usize = 8;

/// The tiles of the sheet in order, with their captions: the true-colour
/// picture, RAY's own run, the best associative row, then the peers.
pub fn tiles(p: &Pictures) -> Vec<(String, Vec<u8>)> {
    let mut tiles = vec![
        (
            "true colour (the TGA picture)".to_string(),
            p.picture.rgb.clone(),
        ),
        (
            "associative, the scene's settings".to_string(),
            p.own.to_rgb(),
        ),
        (
            format!("associative, best mean dE00: {}", p.best_associative.0),
            p.best_associative.1.to_rgb(),
        ),
    ];
    for (name, indexed) in &p.peers {
        tiles.push((name.clone(), indexed.to_rgb()));
    }
    tiles
}

/// Lays the tiles out three to a row on a dark grey background; returns
/// the R,G,B bytes with the sheet's width and height.
pub fn sheet(p: &Pictures) -> (Vec<u8>, usize, usize) {
    let (w, h) = (p.picture.width, p.picture.height);
    let tiles = tiles(p);
    let cols = 3.min(tiles.len());
    let rows = tiles.len().div_ceil(cols);
    let sw = cols * w + (cols + 1) * GAP;
    let sh = rows * h + (rows + 1) * GAP;
    let mut out = vec![32u8; sw * sh * 3];
    for (k, (_, rgb)) in tiles.iter().enumerate() {
        let (x0, y0) = (GAP + (k % cols) * (w + GAP), GAP + (k / cols) * (h + GAP));
        for y in 0..h {
            let dst = ((y0 + y) * sw + x0) * 3;
            out[dst..dst + 3 * w].copy_from_slice(&rgb[y * w * 3..(y + 1) * w * 3]);
        }
    }
    (out, sw, sh)
}
