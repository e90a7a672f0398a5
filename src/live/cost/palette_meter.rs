//! The palette's share of the work: a shadow copy of the associative
//! palette (`Color::Associate`) fed RAY's colours, counting the cells its
//! allocation and its search read.

use crate::ray::palette::{AssociativePalette, Decision, PaletteSink};
use crate::ray::real::{c_max, c_min, Real};
use crate::ray::trace::Color;
use crate::scene::RenderSettings;

use super::Work;

/// Counts the palette's work by feeding a shadow copy of the associative
/// palette the same colours as RAY's (same settings, so the same
/// decisions).
#[derive(Debug, Clone)]
pub struct PaletteMeter {
    palette: Option<AssociativePalette>,
    spread: i32,
    search: i32,
}

/// A palette sink that counts its calls.
#[derive(Default)]
struct CountingSink {
    loads: u64,
    activations: u64,
}

impl PaletteSink for CountingSink {
    fn load_color(&mut self, _: u8, _: i32, _: i32, _: i32) {
        self.loads += 1;
    }
    fn activate_palette(&mut self) {
        self.activations += 1;
    }
}

impl PaletteMeter {
    /// A meter for a run with `settings` (no palette work in grey mode).
    pub fn new(settings: &RenderSettings) -> PaletteMeter {
        let palette = if settings.bw {
            None
        } else {
            AssociativePalette::new(settings.palette_size, settings.visibility).ok()
        };
        PaletteMeter {
            palette,
            spread: settings.spread,
            search: settings.search,
        }
    }

    /// Adds the palette work of one row of colours to `w`.
    pub fn row<R: Real>(&mut self, colors: &[Color<R>], w: &mut Work) {
        let Some(p) = self.palette.as_mut() else {
            return;
        };
        let a = p.size() as i64;
        let mut sink = CountingSink::default();
        for c in colors {
            let assoc = p.associate_explained(c, self.spread, self.search, &mut sink);
            let [r0, g0, b0] = assoc.cell.map(|v| v as i64);
            let span = |c0: i64, d: i64| (c_min(a, c0 + d) - c0 + 1).max(0) as u64;
            w.palette_cells += match assoc.decision {
                Decision::Hit => 0,
                Decision::Allocated { .. } => {
                    let d = self.spread as i64;
                    span(r0, d) * span(g0, d) * span(b0, d)
                }
                Decision::Approximate { cell } => {
                    search_visits([r0, g0, b0], a, self.search as i64, Some(cell))
                }
                Decision::Black => search_visits([r0, g0, b0], a, self.search as i64, None),
            };
        }
        w.palette_loads += sink.loads;
        w.activations += sink.activations;
    }
}

/// The cells `Associate`'s search reads from cell `c0` (table size `a`,
/// radius `search`) until it reaches `found` (all of both boxes when
/// nothing is found): the order of RAYOBJ.CPP, the box above first, then
/// the box below, nested R, G, B.
pub(super) fn search_visits(c0: [i64; 3], a: i64, search: i64, found: Option<[usize; 3]>) -> u64 {
    let upper = |c: i64| c..=c_min(a, c + search);
    let lower = |c: i64| c_max(0, c - search)..=c;
    let mut n = 0;
    for (rs, gs, bs) in [
        (upper(c0[0]), upper(c0[1]), upper(c0[2])),
        (lower(c0[0]), lower(c0[1]), lower(c0[2])),
    ] {
        for r in rs {
            for g in gs.clone() {
                for b in bs.clone() {
                    n += 1;
                    if found == Some([r as usize, g as usize, b as usize]) {
                        return n;
                    }
                }
            }
        }
    }
    n
}
