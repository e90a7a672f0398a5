//! [`Pencil`]: for the lines that pass near one point, the spheres each
//! direction can meet, so that such a ray tests only those.
//!
//! Shadow rays start at a hit point and point at their light: their lines
//! pass (as computed, within a few units of roundoff) through the light.
//! Reflection rays of the primary rays off a plane pass near the camera's
//! mirror image in that plane. A pencil is built around such a point `Q`
//! with a distance `δ`, and serves a ray only after measuring (in `f64`,
//! from the ray's own values) that its line passes within `δ` of `Q`, that
//! its origin lies within `reach` of `Q`, and that its direction has
//! `||v|² - 1| <= η`: nothing about how the ray was made is assumed.
//!
//! The listing's sphere test can only succeed when the ray's line passes
//! within `sqrt(R² + err)` of the centre `c`, `err` the BVH's bound on the
//! rounding error of `tdc2` ([`super::bvh`]) with `D = reach + |c - Q|`
//! bounding `|OC|` and `η` bounding `||v|² - 1|`; so the parallel line through `Q` passes within `ρ =
//! sqrt(R² + err) + δ` of the centre.
//!
//! Directions are cells of a cube around `Q`: face `m` holds the
//! directions whose largest component (in absolute value) is axis `m`, at
//! face coordinates `d_j/d_m`, `d_k/d_m` in `[-1, 1]` (the same for `d` and
//! `-d`, as lines need). Projected onto the `(j, m)` plane (and the `(k,
//! m)` plane), the line must still pass within `ρ` of the projected
//! centre, which bounds each face coordinate to an interval (the
//! computation [`super::tiles::Tiles`] makes for pixel columns and rows);
//! the sphere goes into every cell of that rectangle (widened by `1e-9`
//! for the `f64` arithmetic), in the order of the caller's list.

use super::bvh::Ball;
use super::cells::CellLists;
use super::outliers::{bulk_limit, extent};
use super::tiles::interval;
use crate::ray::real::not_greater;

#[cfg(target_arch = "x86_64")]
mod avx2;

/// A pencil is not built when a ray could get more candidates than this
/// plus an eighth of the spheres.
pub const MAX_CANDIDATES_BASE: usize = 64;

/// A [`Pencil::wider`] pencil has this many times fewer cells per face
/// side than the pencil it widens: it serves the few rays from far
/// origins, for which a few more candidates cost less than building the
/// finer lists.
pub const WIDER_SIDE_DIVISOR: usize = 8;

/// Cells per face side for `spheres` spheres: about four per sphere
/// across the three faces' width.
fn side(spheres: usize) -> usize {
    ((spheres as f64).sqrt() * 4.0).clamp(16.0, 256.0) as usize
}

/// The spheres that the lines through a point can meet, per direction.
#[derive(Debug, Clone)]
pub struct Pencil {
    point: [f64; 3],
    /// Largest distance from `point` of the origin of a ray served.
    reach: f64,
    /// Largest `||v|² - 1|` of a ray served.
    eta: f64,
    side: usize,
    /// `reach² (1 - 1e-9)`, `delta²` (`delta` the largest distance from
    /// `point` of the line of a ray served) and `side / 2` (for
    /// [`Pencil::candidates`] and [`Pencil::cell`]).
    reach2: f64,
    delta2: f64,
    half_side: f64,
    /// `side - 1`, the last cell of a face coordinate.
    last_cell: f64,
    /// Per cell `(m * side + i) * side + j`, positions in the caller's
    /// sphere list, ascending.
    lists: CellLists,
    /// The spheres a served ray of any cell may meet (those in most
    /// cells), ascending, in none of the cells' lists.
    wide: Vec<u32>,
    /// The number of spheres it was built over.
    spheres: usize,
}

impl Pencil {
    /// The pencil of lines within `delta` of `point` whose origin is at
    /// most `reach` from it and whose direction has `||v|² - 1| <= eta`,
    /// over `spheres`, for a float type of unit roundoff `u`; `None` when a
    /// value is not finite, when its lists would take more than `budget`
    /// bytes ([`Pencil::bytes`]), or when a cell would hold more than
    /// [`MAX_CANDIDATES_BASE`] plus an eighth of the spheres: the caller's
    /// rays then go through the BVH.
    pub fn new(
        point: [f64; 3],
        bounds: PencilBounds,
        spheres: &[Ball],
        u: f64,
        budget: usize,
    ) -> Option<Pencil> {
        Pencil::with_side(point, bounds, spheres, u, budget, side(spheres.len()))
    }

    /// [`Pencil::new`] with `side` cells per face side (at least 1).
    fn with_side(
        point: [f64; 3],
        bounds: PencilBounds,
        spheres: &[Ball],
        u: f64,
        budget: usize,
        side: usize,
    ) -> Option<Pencil> {
        let PencilBounds { reach, delta, eta } = bounds;
        let finite = point.iter().all(|x| x.is_finite())
            && reach.is_finite()
            && delta.is_finite()
            && eta.is_finite();
        if !finite {
            return None;
        }
        if spheres
            .iter()
            .any(|b| !b.center.iter().all(|x| x.is_finite()) || !b.radius.is_finite())
        {
            return None;
        }
        let side = side.max(1);
        let cells = 3 * side * side;
        // The fixed part first: a pencil whose cell starts alone do not
        // fit is not built at all.
        if 4 * (cells + 1) > budget {
            return None;
        }
        let mut rects = Vec::with_capacity(spheres.len());
        for &Ball {
            center: c,
            radius: r,
        } in spheres
        {
            let p = [0, 1, 2].map(|a| c[a] - point[a]);
            let dc = dist(c, point);
            let d = (reach + dc) * (1.0 + 1e-9);
            let r2 = r * r;
            let err = 32.0 * u * (r2 + d * d) + 4.0 * eta * (d * d + r2);
            let rho = (r2 + err).sqrt() * (1.0 + 1e-9) + delta;
            if !rho.is_finite() {
                return None;
            }
            let mut faces = [None; 3];
            for (m, face) in faces.iter_mut().enumerate() {
                *face = if not_greater(dc, rho) {
                    // The point is (nearly) inside the sphere.
                    Some(((0, side - 1), (0, side - 1)))
                } else {
                    let (j, k) = others(m);
                    face_range(p[j], p[m], rho, side).zip(face_range(p[k], p[m], rho, side))
                };
            }
            rects.push(faces);
        }
        // A sphere in more than a quarter of the cells goes into the one
        // list every served ray tests instead.
        let wide: Vec<u32> = (0..spheres.len() as u32)
            .filter(|&k| 4 * area(&rects[k as usize]) > cells)
            .collect();
        let mut entries = 0usize;
        for (k, faces) in rects.iter_mut().enumerate() {
            if wide.binary_search(&(k as u32)).is_ok() {
                *faces = [None; 3];
            }
            entries += area(faces);
        }
        if 4 * (cells + 1 + entries + wide.len()) > budget {
            return None;
        }
        let lists = cell_lists(&rects, side)?;
        // A pencil whose rays may meet most spheres anyway (around a point
        // far from all of them, each sphere's rectangle widened by the
        // rounding there, they share a few cells) is slower than the BVH.
        let longest = lists.longest();
        if longest + wide.len() > MAX_CANDIDATES_BASE + spheres.len() / 8 {
            return None;
        }
        Some(Pencil {
            point,
            reach,
            eta,
            side,
            reach2: reach * reach * (1.0 - 1e-9),
            delta2: delta * delta,
            half_side: 0.5 * side as f64,
            last_cell: (side - 1) as f64,
            lists,
            wide,
            spheres: spheres.len(),
        })
    }

    /// The pencil around `point` for rays from the spheres and what lies
    /// among them: `reach` the farthest extent `|c - point| + |r|` of the
    /// bulk of the spheres ([`super::outliers`]: a far or huge sphere does
    /// not stretch it, rays from it are not served), and one more; `delta
    /// = 64u(|point| + reach + 1)`, a generous bound on how far the
    /// computed line of a shadow ray misses its light (the rounding of `L -
    /// p`, of `!us` and of the `0.01` offset, each a few `u` of the
    /// coordinates); `eta` and `budget` as [`Pencil::new`] takes them.
    /// Rays outside these bounds are not served.
    pub fn around(
        point: [f64; 3],
        spheres: &[Ball],
        u: f64,
        eta: f64,
        budget: usize,
    ) -> Option<Pencil> {
        let extents: Vec<f64> = spheres.iter().map(|b| extent(b, point)).collect();
        let reach = bulk_limit(&extents) + 1.0;
        let delta = line_miss(point, reach, u);
        Pencil::new(
            point,
            PencilBounds { reach, delta, eta },
            spheres,
            u,
            budget,
        )
    }

    /// The pencil around the same point for rays whose origin is up to
    /// `factor` times as far as this one's `reach` (`delta` as
    /// [`Pencil::around`] makes it for that reach, the same `eta`), over
    /// the same `spheres`: shadow rays from hit points beyond the spheres
    /// (a floor towards its horizon) test its lists instead of a tree.
    /// `None` as for [`Pencil::new`] (its lists grow with the reach, by
    /// the rounding of `tdc2` and `delta`: far enough, every cell holds
    /// too many spheres).
    pub fn wider(&self, factor: f64, spheres: &[Ball], u: f64, budget: usize) -> Option<Pencil> {
        let reach = self.reach * factor;
        let delta = line_miss(self.point, reach, u);
        let bounds = PencilBounds {
            reach,
            delta,
            eta: self.eta,
        };
        Pencil::with_side(
            self.point,
            bounds,
            spheres,
            u,
            budget,
            self.side / WIDER_SIDE_DIVISOR,
        )
    }

    /// Bytes of the candidate lists (cell starts, entries and the wide
    /// list), which [`Pencil::new`] keeps within its budget.
    pub fn bytes(&self) -> usize {
        4 * (3 * self.side * self.side + 1 + self.lists.entries() + self.wide.len())
    }

    /// The number of spheres this pencil was built over: every position
    /// in its lists is below it.
    pub fn spheres(&self) -> usize {
        self.spheres
    }

    /// The distance from the point of the farthest ray origin served.
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// The spheres that the ray with origin `o` and direction `d` can
    /// meet, as two lists (its cell's and the wide list, each ascending,
    /// disjoint), or `None` when the ray is not one this pencil serves.
    #[inline(always)]
    pub fn candidates(&self, o: [f64; 3], d: [f64; 3]) -> Option<[&[u32]; 2]> {
        let [d2, w2, x2] = self.line_terms(o, d);
        let served = (d2 - 1.0).abs() <= self.eta
            && w2 <= self.reach2
            && x2 * (1.0 + 1e-9) + 1e-18 * w2 <= self.delta2 * d2;
        if !served {
            return None;
        }
        let (ax, ay, az) = (d[0].abs(), d[1].abs(), d[2].abs());
        let m = if ax >= ay && ax >= az {
            0
        } else if ay >= az {
            1
        } else {
            2
        };
        let (j, k) = others(m);
        let (a, b) = (d[j] / d[m], d[k] / d[m]);
        if !(a.abs() <= 1.0 && b.abs() <= 1.0) {
            return None;
        }
        let cell = |a: f64| cell_of(a, self.half_side, self.side);
        let c = (m * self.side + cell(a)) * self.side + cell(b);
        Some([self.lists.get(c), &self.wide])
    }

    /// [`Pencil::cell`] of `N` rays at once, ray `k` with origin and
    /// direction `ray(k)`: the same operations on each, without branches,
    /// so that callers compiled with AVX2 test four rays per instruction.
    #[inline(always)]
    pub fn cells<const N: usize>(&self, ray: impl Fn(usize) -> ([f64; 3], [f64; 3])) -> [u32; N] {
        let mut out = [NOT_SERVED; N];
        for (k, c) in out.iter_mut().enumerate() {
            let (o, d) = ray(k);
            *c = self.cell(o, d);
        }
        out
    }

    /// The two candidate lists ([`Pencil::candidates`]) of `cell`, a cell
    /// [`Pencil::cell`] or [`Pencil::cells`] gave.
    #[inline(always)]
    pub fn lists(&self, cell: u32) -> [&[u32]; 2] {
        [self.lists.get(cell as usize), &self.wide]
    }

    /// The cell of the ray with origin `o` and direction `d` (for
    /// [`Pencil::lists`]), or [`NOT_SERVED`] when the ray is not one this
    /// pencil serves: the cell [`Pencil::candidates`] takes the lists of,
    /// by the same operations, without branches (selects only), so that
    /// [`Pencil::cells`] vectorises (the scalar callers keep the branches
    /// of [`Pencil::candidates`], which skip the rest of the work for the
    /// many rays a pencil does not serve).
    #[inline(always)]
    pub fn cell(&self, o: [f64; 3], d: [f64; 3]) -> u32 {
        self.cell_of_served(d, self.serves(o, d))
    }

    /// The terms [`Pencil::candidates`] and [`Pencil::serves`] test for
    /// the ray with origin `o` and direction `d`: `|d|²`, `|w|²` (`w` the
    /// origin less the pencil's point) and `|w x d|²`, so that the line's
    /// squared distance from the point is `|w x d|² / |d|²` (tested with a
    /// margin for this f64 arithmetic).
    #[inline(always)]
    fn line_terms(&self, o: [f64; 3], d: [f64; 3]) -> [f64; 3] {
        let w = [
            o[0] - self.point[0],
            o[1] - self.point[1],
            o[2] - self.point[2],
        ];
        let d2 = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2];
        let w2 = (w[0] * w[0] + w[1] * w[1]) + w[2] * w[2];
        let x = [
            w[1] * d[2] - w[2] * d[1],
            w[2] * d[0] - w[0] * d[2],
            w[0] * d[1] - w[1] * d[0],
        ];
        let x2 = (x[0] * x[0] + x[1] * x[1]) + x[2] * x[2];
        [d2, w2, x2]
    }

    /// Whether this pencil serves the ray with origin `o` and direction
    /// `d` as far as its origin and line go (its direction must also lie
    /// on a face's cells: [`Pencil::cell_of_served`]).
    #[inline(always)]
    fn serves(&self, o: [f64; 3], d: [f64; 3]) -> bool {
        let [d2, w2, x2] = self.line_terms(o, d);
        // `&` rather than `&&` here and below: no branches.
        ((d2 - 1.0).abs() <= self.eta)
            & (w2 <= self.reach2)
            & (x2 * (1.0 + 1e-9) + 1e-18 * w2 <= self.delta2 * d2)
    }

    /// The cell of direction `d` if `served` ([`Pencil::serves`]) and
    /// `d` lies on a face's cells, else [`NOT_SERVED`].
    #[inline(always)]
    fn cell_of_served(&self, d: [f64; 3], served: bool) -> u32 {
        // The face `m` of the largest component (the first of equals),
        // and the other two axes `j < k` (as `others(m)`).
        let (ax, ay, az) = (d[0].abs(), d[1].abs(), d[2].abs());
        let m0 = (ax >= ay) & (ax >= az);
        let m1 = !m0 & (ay >= az);
        let dm = if m0 {
            d[0]
        } else if m1 {
            d[1]
        } else {
            d[2]
        };
        let dj = if m0 { d[1] } else { d[0] };
        let dk = if m0 | m1 { d[2] } else { d[1] };
        let m = if m0 {
            0.0
        } else if m1 {
            1.0
        } else {
            2.0
        };
        let (a, b) = (dj / dm, dk / dm);
        let on_face = (a.abs() <= 1.0) & (b.abs() <= 1.0);
        let ok = served & on_face;
        // All in `f64` (no conversions of masks between lane widths): the
        // cells' numbers are integers below `3 * 256²`, exact.
        let cell = |a: f64| -> f64 {
            // `cell_of`: on a served ray `a` is in `[-1, 1]`, so `(a + 1)
            // * half_side` in `[0, side]` (not NaN), and taking the
            // smaller of it and `side - 1` before truncating gives the
            // same cell as after (`side - 1` is an integer).
            let x = if ok { (a + 1.0) * self.half_side } else { 0.0 };
            let x = if x < self.last_cell {
                x
            } else {
                self.last_cell
            };
            x.trunc()
        };
        let side = self.last_cell + 1.0;
        let c = (m * side + cell(a)) * side + cell(b);
        // `NOT_SERVED` is `-1 as u32`.
        let c = if ok { c } else { -1.0 };
        // SAFETY: `c` is an integer from -1 to `3 * 256² - 1`, an `i32`.
        unsafe { c.to_int_unchecked::<i32>() as u32 }
    }
}

/// [`Pencil::cell`] of a ray a pencil does not serve.
pub const NOT_SERVED: u32 = u32::MAX;

/// The cells along one face coordinate `d_a/d_m` whose lines can pass
/// within `rho` of the point `(pa, pm)` of the `(a, m)` plane (the
/// interval widened by `1e-9`); `None` when there is none.
fn face_range(pa: f64, pm: f64, rho: f64, side: usize) -> Option<(usize, usize)> {
    let Some(pieces) = interval(pa, pm, 1.0, rho) else {
        return Some((0, side - 1));
    };
    let mut out: Option<(usize, usize)> = None;
    for (lo, hi) in pieces.into_iter().flatten() {
        let (lo, hi) = (lo.max(-1.0), hi.min(1.0));
        if lo <= hi {
            let c0 = cell(lo - 1e-9, side);
            let c1 = cell(hi + 1e-9, side);
            out = Some(out.map_or((c0, c1), |(a, b)| (a.min(c0), b.max(c1))));
        }
    }
    out
}

/// Cells `(i0, i1)` by `(j0, j1)` of a face, inclusive.
type CellRect = ((usize, usize), (usize, usize));

/// The rays a [`Pencil`] serves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PencilBounds {
    /// Largest distance of a ray's origin from the point.
    pub reach: f64,
    /// Largest distance of a ray's line from the point.
    pub delta: f64,
    /// Largest `||v|² - 1|` of a ray's direction.
    pub eta: f64,
}

/// The two axes other than `m`, in order.
#[inline]
fn others(m: usize) -> (usize, usize) {
    match m {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// The cell of face coordinate `a` in `[-1, 1]`.
#[inline]
fn cell(a: f64, side: usize) -> usize {
    cell_of(a, 0.5 * side as f64, side)
}

/// [`cell`] with `half_side = side / 2` given: `(a + 1) * 0.5` is exact
/// (a halving), so `(a + 1) * half_side` is the same single rounding of
/// the same product as `(a + 1) * 0.5 * side`. The conversion to `u32`
/// saturates as the one to `usize` does (negative and NaN to 0), and
/// `side` (at most 256) is far below `u32::MAX`.
#[inline(always)]
fn cell_of(a: f64, half_side: f64, side: usize) -> usize {
    (((a + 1.0) * half_side) as u32 as usize).min(side - 1)
}

/// The number of cells of the per-face rectangles `faces`.
fn area(faces: &[Option<CellRect>; 3]) -> usize {
    faces
        .iter()
        .flatten()
        .map(|&((i0, i1), (j0, j1))| (i1 - i0 + 1) * (j1 - j0 + 1))
        .sum()
}

/// `delta = 64u(|point| + reach + 1)`: how far the computed line of a
/// ray from within `reach` of `point` may miss it ([`Pencil::around`]).
fn line_miss(point: [f64; 3], reach: f64, u: f64) -> f64 {
    64.0 * u * (dist(point, [0.0; 3]) + reach + 1.0)
}

/// The cells' lists of sphere indices: sphere `k` in every cell of its
/// rectangles `rects[k]`, in index order. Each list's length comes from
/// the rectangles' rows (a +1 where a row of a rectangle starts, a -1
/// after it ends, summed along each row of cells), then the entries are
/// filled in one pass; `None` if they do not match (not expected).
fn cell_lists(rects: &[[Option<CellRect>; 3]], side: usize) -> Option<CellLists> {
    let lengths = |lengths: &mut [u32]| {
        for faces in rects {
            for (m, face) in faces.iter().enumerate() {
                let Some(((i0, i1), (j0, j1))) = *face else {
                    continue;
                };
                for i in i0..=i1 {
                    let row = &mut lengths[(m * side + i) * side..][..side];
                    row[j0] = row[j0].wrapping_add(1);
                    if let Some(after) = row.get_mut(j1 + 1) {
                        *after = after.wrapping_sub(1);
                    }
                }
            }
        }
        for row in lengths.chunks_mut(side) {
            let mut sum = 0u32;
            for l in row {
                sum = sum.wrapping_add(*l);
                *l = sum;
            }
        }
    };
    CellLists::with_lengths(3 * side * side, lengths, |fill| {
        for (k, faces) in rects.iter().enumerate() {
            for_cells(faces, side, |c| fill.push(c, k as u32));
        }
    })
}

/// Calls `f` with every cell of the per-face rectangles `faces`.
fn for_cells(faces: &[Option<CellRect>; 3], side: usize, mut f: impl FnMut(usize)) {
    for (m, face) in faces.iter().enumerate() {
        if let Some(((i0, i1), (j0, j1))) = *face {
            for i in i0..=i1 {
                for j in j0..=j1 {
                    f((m * side + i) * side + j);
                }
            }
        }
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    ((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]).sqrt()
}

#[cfg(test)]
mod tests;
