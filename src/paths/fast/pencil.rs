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

    /// [`Pencil::cells`] of `N` rays (`N` a multiple of 4) given as `f32`
    /// components, origins `o` and directions `d`, in 256-bit registers:
    /// four rays per instruction, lane by lane the operations of
    /// [`Pencil::cell`] on the rays' values in `f64`.
    ///
    /// # Safety
    ///
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline]
    pub unsafe fn cells_avx2<const N: usize>(
        &self,
        o: [&[f32; N]; 3],
        d: [&[f32; N]; 3],
    ) -> [u32; N] {
        use std::arch::x86_64::*;
        assert!(N.is_multiple_of(4), "{N} rays: not a multiple of 4");
        let set = _mm256_set1_pd;
        let (one, eta, reach2, delta2) =
            (set(1.0), set(self.eta), set(self.reach2), set(self.delta2));
        let (half_side, last) = (set(self.half_side), set(self.last_cell));
        let side = set(self.last_cell + 1.0);
        let abs_mask = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX));
        let abs = |x: __m256d| _mm256_and_pd(x, abs_mask);
        let (add, sub, mul) = (_mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd);
        let (and, blend) = (_mm256_and_pd, _mm256_blendv_pd);
        let le = |a, b| _mm256_cmp_pd::<_CMP_LE_OQ>(a, b);
        let ge = |a, b| _mm256_cmp_pd::<_CMP_GE_OQ>(a, b);
        let mut out = [NOT_SERVED; N];
        for i in (0..N).step_by(4) {
            // SAFETY: `i + 4 <= N` (`N` a multiple of 4).
            let load = |a: &[f32; N]| _mm256_cvtps_pd(unsafe { _mm_loadu_ps(a.as_ptr().add(i)) });
            let (dx, dy, dz) = (load(d[0]), load(d[1]), load(d[2]));
            // `Pencil::serves`.
            let wx = sub(load(o[0]), set(self.point[0]));
            let wy = sub(load(o[1]), set(self.point[1]));
            let wz = sub(load(o[2]), set(self.point[2]));
            let d2 = add(add(mul(dx, dx), mul(dy, dy)), mul(dz, dz));
            let w2 = add(add(mul(wx, wx), mul(wy, wy)), mul(wz, wz));
            let x0 = sub(mul(wy, dz), mul(wz, dy));
            let x1 = sub(mul(wz, dx), mul(wx, dz));
            let x2 = sub(mul(wx, dy), mul(wy, dx));
            let xx = add(add(mul(x0, x0), mul(x1, x1)), mul(x2, x2));
            let line = le(
                add(mul(xx, set(1.0 + 1e-9)), mul(set(1e-18), w2)),
                mul(delta2, d2),
            );
            let served = and(and(le(abs(sub(d2, one)), eta), le(w2, reach2)), line);
            // `Pencil::cell_of_served`.
            let (ax, ay, az) = (abs(dx), abs(dy), abs(dz));
            let m0 = and(ge(ax, ay), ge(ax, az));
            let m1 = _mm256_andnot_pd(m0, ge(ay, az));
            let dm = blend(blend(dz, dy, m1), dx, m0);
            let dj = blend(dx, dy, m0);
            let dk = blend(dy, dz, _mm256_or_pd(m0, m1));
            let m = blend(blend(set(2.0), one, m1), _mm256_setzero_pd(), m0);
            let (a, b) = (_mm256_div_pd(dj, dm), _mm256_div_pd(dk, dm));
            let ok = and(served, and(le(abs(a), one), le(abs(b), one)));
            let cell = |a| {
                let x = and(mul(add(a, one), half_side), ok);
                let x = blend(last, x, _mm256_cmp_pd::<_CMP_LT_OQ>(x, last));
                _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(x)
            };
            let c = add(mul(add(mul(m, side), cell(a)), side), cell(b));
            let c = _mm256_cvttpd_epi32(blend(set(-1.0), c, ok));
            // SAFETY: `i + 4 <= N`.
            unsafe { _mm_storeu_si128(out.as_mut_ptr().add(i).cast(), c) };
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
mod tests {
    use super::*;
    use crate::ray::trace::{sphere_intersect, Vector};
    use crate::test_rng::XorShift;

    /// The one-pass lists are the lists of the two passes of
    /// [`CellLists::new`], on random rectangles (some faces empty, some
    /// rectangles whole faces or single cells).
    #[test]
    fn cell_lists_are_the_two_pass_lists() {
        let mut rng = XorShift(0x5eed_0015);
        let range = |rng: &mut XorShift, side: usize| {
            let a = (rng.unit() * side as f64) as usize % side;
            let b = (rng.unit() * side as f64) as usize % side;
            match (rng.unit() * 8.0) as u32 {
                0 => (0, side - 1),
                1 => (a, a),
                _ => (a.min(b), a.max(b)),
            }
        };
        for side in [1, 2, 16, 37] {
            for n in [0, 1, 5, 200] {
                let rects: Vec<[Option<CellRect>; 3]> = (0..n)
                    .map(|_| {
                        [0; 3].map(|_| {
                            (rng.unit() < 0.7)
                                .then(|| (range(&mut rng, side), range(&mut rng, side)))
                        })
                    })
                    .collect();
                let one = cell_lists(&rects, side).unwrap();
                let two = CellLists::new(3 * side * side, |push| {
                    for (k, faces) in rects.iter().enumerate() {
                        for_cells(faces, side, |c| push(c, k as u32));
                    }
                });
                assert_eq!(one.cells(), two.cells());
                assert_eq!(one.entries(), two.entries());
                for c in 0..one.cells() {
                    assert_eq!(one.get(c), two.get(c), "side {side}, {n} rects, cell {c}");
                }
            }
        }
    }

    /// The listing's shadow ray from `p` towards the light `l`,
    /// `(!Us)^0.01`, and its origin and direction in `f64`.
    fn shadow_ray(p: [f32; 3], l: [f32; 3]) -> (Vector<f32>, [f64; 3], [f64; 3]) {
        let us = Vector::new(p[0], p[1], p[2], l[0] - p[0], l[1] - p[1], l[2] - p[2]);
        let v = us.unit().advance(0.01);
        let o = [v.x, v.y, v.z].map(f64::from);
        let d = [v.dx, v.dy, v.dz].map(f64::from);
        (v, o, d)
    }

    /// How many of the spheres `s32` ray `v` hits (the listing's test gives
    /// a valid `t`), each asserted to be in the candidate lists `c`.
    fn hits_listed(s32: &[([f32; 3], f32)], v: &Vector<f32>, c: [&[u32]; 2]) -> usize {
        let mut hits = 0;
        for (i, (center, radius)) in s32.iter().enumerate() {
            let t = sphere_intersect(*center, *radius, v);
            if t > 0.0 && t < f32::INFINITY {
                hits += 1;
                let i = i as u32;
                assert!(c[0].contains(&i) || c[1].contains(&i), "sphere {i}");
            }
        }
        hits
    }

    fn point(rng: &mut XorShift, lo: f64, hi: f64) -> [f64; 3] {
        [0; 3].map(|_| lo + (hi - lo) * rng.unit())
    }

    /// 300 spheres of radius 5 to 155 with centres in the cube of side
    /// 4,000 around the origin.
    fn scattered_balls(rng: &mut XorShift) -> Vec<Ball> {
        (0..300)
            .map(|_| Ball {
                center: point(rng, -2000.0, 2000.0),
                radius: 5.0 + 150.0 * rng.unit(),
            })
            .collect()
    }

    /// Shadow rays made as the listing makes them (`us = L - p`, `!us`,
    /// `^0.01`) from points on the spheres and on a floor, towards a light
    /// among them: for every ray the pencil serves, every sphere whose
    /// listing test gives a valid `t` is a candidate; most rays are served
    /// and their lists are short.
    #[test]
    fn served_shadow_rays_list_every_sphere_they_hit() {
        let mut rng = XorShift(0x2545_f491_4f6c_dd1d);
        let spheres = scattered_balls(&mut rng);
        let light = [700.0, -400.0, 800.0];
        let u = <f32 as crate::paths::fast::FastReal>::UNIT_ROUNDOFF;
        let pencil = Pencil::around(light, &spheres, u, 8.0 * u, usize::MAX).unwrap();
        let s32: Vec<([f32; 3], f32)> = spheres
            .iter()
            .map(|b| (b.center.map(|x| x as f32), b.radius as f32))
            .collect();
        let (mut served, mut listed, mut hits) = (0usize, 0usize, 0usize);
        let rays = 40_000;
        for k in 0..rays {
            // A point on a sphere's surface or on the floor z = -1500.
            let p: [f32; 3] = if k % 3 == 0 {
                let q = point(&mut rng, -3000.0, 3000.0);
                [q[0] as f32, q[1] as f32, -1500.0]
            } else {
                let (c, r) = s32[k % s32.len()];
                let d = point(&mut rng, -1.0, 1.0);
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                [0, 1, 2].map(|a| c[a] + r * (d[a] / n) as f32)
            };
            let (v, o, d) = shadow_ray(p, light.map(|x| x as f32));
            let Some(c) = pencil.candidates(o, d) else {
                continue;
            };
            served += 1;
            listed += c[0].len() + c[1].len();
            hits += hits_listed(&s32, &v, c);
        }
        assert!(served * 10 > rays * 9, "{served} of {rays} served");
        assert!(hits > 5_000, "{hits} hits");
        assert!(listed < 4 * served, "{listed} candidates for {served} rays");
    }

    /// Shadow rays from a floor out to 16 times the reach of a light's
    /// pencil (many-1024's floor towards its horizon), made as the listing
    /// makes them: the pencil serves none from beyond its reach, the wider
    /// pencil ([`Pencil::wider`], with fewer cells) serves most of them,
    /// and every sphere whose listing test gives a valid `t` is among
    /// their candidates; their lists stay short (here about 40 of the
    /// 1,024 spheres on average, the spheres denser than many-1024's).
    #[test]
    fn the_wider_pencil_serves_far_origins() {
        let mut rng = XorShift(0x0bad_5eed_f10a_7001);
        let spheres: Vec<Ball> = (0..1024)
            .map(|_| Ball {
                center: [
                    -1500.0 + 3600.0 * rng.unit(),
                    900.0 + 5100.0 * rng.unit(),
                    -1200.0 + 1880.0 * rng.unit(),
                ],
                radius: 10.0 + 190.0 * rng.unit(),
            })
            .collect();
        let light = [700.0, -400.0, 800.0];
        let u = <f32 as crate::paths::fast::FastReal>::UNIT_ROUNDOFF;
        let near = Pencil::around(light, &spheres, u, 8.0 * u, usize::MAX).unwrap();
        let wide = near.wider(16.0, &spheres, u, usize::MAX).unwrap();
        assert_eq!(wide.side, near.side / WIDER_SIDE_DIVISOR);
        assert!(wide.reach() == 16.0 * near.reach());
        let s32: Vec<([f32; 3], f32)> = spheres
            .iter()
            .map(|b| (b.center.map(|x| x as f32), b.radius as f32))
            .collect();
        let l = light.map(|x| x as f32);
        let (mut far, mut served, mut listed, mut hits) = (0usize, 0usize, 0usize, 0usize);
        while far < 20_000 {
            // A point of the floor z = -1500 in front of the camera.
            let q = [-60_000.0 + 120_000.0 * rng.unit(), 120_000.0 * rng.unit()];
            let p = [q[0] as f32, q[1] as f32, -1500.0f32];
            let (v, o, d) = shadow_ray(p, l);
            if dist(o, light) <= near.reach() * 1.001 {
                continue;
            }
            far += 1;
            assert!(near.candidates(o, d).is_none());
            let Some(c) = wide.candidates(o, d) else {
                continue;
            };
            served += 1;
            listed += c[0].len() + c[1].len();
            hits += hits_listed(&s32, &v, c);
        }
        assert!(served * 10 > far * 7, "{served} of {far} served");
        assert!(hits > 2_000, "{hits} hits");
        assert!(
            listed < 48 * served,
            "{listed} candidates for {served} rays"
        );
    }

    /// [`Pencil::cells`] and [`Pencil::cells_avx2`] (32 rays at once, as
    /// the packets call them) and [`Pencil::cell`] give the cell whose
    /// lists [`Pencil::candidates`] gives (it branches), for rays through the point in every
    /// direction (components equal in size, faces' edges and corners,
    /// cells' edges), rays that miss it or start too far, directions not
    /// unit, zero, infinite or NaN.
    #[test]
    fn cells_of_rays_in_lanes_are_the_branching_cells() {
        // The cell `candidates` computes, by its own branches.
        let reference_cell = |p: &Pencil, o: [f64; 3], d: [f64; 3]| -> Option<usize> {
            p.candidates(o, d)?;
            let (ax, ay, az) = (d[0].abs(), d[1].abs(), d[2].abs());
            let m = if ax >= ay && ax >= az {
                0
            } else if ay >= az {
                1
            } else {
                2
            };
            let (j, k) = others(m);
            let cell = |a: f64| cell_of(a, p.half_side, p.side);
            Some((m * p.side + cell(d[j] / d[m])) * p.side + cell(d[k] / d[m]))
        };
        let mut rng = XorShift(0x0c31_1a9e_5eed_0009);
        let spheres = scattered_balls(&mut rng);
        let light = [700.0, -400.0, 800.0];
        let u = <f32 as crate::paths::fast::FastReal>::UNIT_ROUNDOFF;
        let near = Pencil::around(light, &spheres, u, 8.0 * u, usize::MAX).unwrap();
        let wide = near.wider(16.0, &spheres, u, usize::MAX).unwrap();
        let picks = [
            0.0,
            1.0,
            -1.0,
            0.5,
            -0.5,
            0.25,
            1.0 / 3.0,
            f64::NAN,
            f64::INFINITY,
        ];
        let direction = |rng: &mut XorShift| -> [f64; 3] {
            let mut d = point(rng, -1.0, 1.0);
            match (rng.unit() * 6.0) as u32 {
                // Components equal in size (ties between faces), or on
                // cells' and faces' edges.
                0 => d[1] = d[0],
                1 => d[2] = -d[(rng.unit() * 2.0) as usize],
                2 => d = d.map(|x| picks[(x.abs() * picks.len() as f64) as usize % 9]),
                _ => {}
            }
            let n = ((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]).sqrt();
            match (rng.unit() * 10.0) as u32 {
                0 => d,
                1 => d.map(|x| 2.0 * x / n),
                _ => d.map(|x| x / n),
            }
        };
        let mut served = 0;
        for pencil in [&near, &wide] {
            for _ in 0..2_000 {
                let rays: Vec<([f64; 3], [f64; 3])> = (0..32)
                    .map(|_| {
                        let d = direction(&mut rng);
                        let back = [5.0, 500.0, 5e4][(rng.unit() * 3.0) as usize] * rng.unit();
                        let o = [0, 1, 2].map(|a| light[a] - back * d[a]);
                        if rng.unit() < 0.2 {
                            // Off the line by up to a few units.
                            (o.map(|x| x + 4.0 * (rng.unit() - 0.5)), d)
                        } else {
                            (o, d)
                        }
                    })
                    .collect();
                // In `f32`, as the packets' rays are.
                let rays: Vec<([f64; 3], [f64; 3])> = rays
                    .iter()
                    .map(|(o, d)| {
                        let f = |x: f64| x as f32 as f64;
                        (o.map(f), d.map(f))
                    })
                    .collect();
                let cells: [u32; 32] = pencil.cells(|k| rays[k]);
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx2") {
                    let part = |a: usize, o: bool| -> [f32; 32] {
                        std::array::from_fn(|k| if o { rays[k].0[a] } else { rays[k].1[a] } as f32)
                    };
                    let (ox, oy, oz) = (part(0, true), part(1, true), part(2, true));
                    let (dx, dy, dz) = (part(0, false), part(1, false), part(2, false));
                    // SAFETY: the CPU has AVX2.
                    let lanes = unsafe { pencil.cells_avx2([&ox, &oy, &oz], [&dx, &dy, &dz]) };
                    assert_eq!(lanes, cells);
                }
                for (k, &(o, d)) in rays.iter().enumerate() {
                    let want = pencil.candidates(o, d);
                    let got = (cells[k] != NOT_SERVED).then(|| pencil.lists(cells[k]));
                    assert_eq!(got, want, "{o:?} {d:?}");
                    // The same cell, not only the same lists.
                    let direct = reference_cell(pencil, o, d);
                    assert_eq!(direct.map(|c| c as u32).unwrap_or(NOT_SERVED), cells[k]);
                    assert_eq!(pencil.cell(o, d), cells[k]);
                    served += want.is_some() as usize;
                }
            }
        }
        assert!(served > 40_000, "{served} served");
    }

    /// Rays whose line misses the point, whose origin is too far or whose
    /// direction is not unit are not served.
    #[test]
    fn other_rays_are_not_served() {
        let spheres = [Ball {
            center: [0.0, 1000.0, 0.0],
            radius: 50.0,
        }];
        let u = <f32 as crate::paths::fast::FastReal>::UNIT_ROUNDOFF;
        let pencil = Pencil::around([0.0; 3], &spheres, u, 8.0 * u, usize::MAX).unwrap();
        // Served: the line through the point; not served: a line 1 away,
        // an origin beyond reach, a direction too long, a NaN.
        for (origin, dir, served) in [
            ([0.0, 500.0, 0.0], [0.0, -1.0, 0.0], true),
            ([1.0, 500.0, 0.0], [0.0, -1.0, 0.0], false),
            ([0.0, 5000.0, 0.0], [0.0, -1.0, 0.0], false),
            ([0.0, 500.0, 0.0], [0.0, -1.001, 0.0], false),
            ([0.0, 500.0, 0.0], [f64::NAN, -1.0, 0.0], false),
        ] {
            assert_eq!(
                pencil.candidates(origin, dir).is_some(),
                served,
                "{origin:?} {dir:?}"
            );
        }
        assert!(Pencil::around([f64::NAN; 3], &spheres, u, u, usize::MAX).is_none());
    }

    /// One far sphere among many does not stretch the pencil (its reach,
    /// and so every sphere's rectangle); a sphere around the light is in
    /// the wide list, not in every cell; the budget is kept, and a pencil
    /// that does not fit is not built.
    #[test]
    fn far_and_enclosing_spheres_keep_the_lists_small() {
        let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
        let light = [700.0, -400.0, 800.0];
        let mut spheres: Vec<Ball> = (0..1000)
            .map(|_| Ball {
                center: point(&mut rng, -2000.0, 2000.0),
                radius: 5.0 + 100.0 * rng.unit(),
            })
            .collect();
        let u = <f32 as crate::paths::fast::FastReal>::UNIT_ROUNDOFF;
        let near = Pencil::around(light, &spheres, u, 8.0 * u, usize::MAX).unwrap();
        spheres.insert(
            500,
            Ball {
                center: [320.0, 1e9, 240.0],
                radius: 1.0,
            },
        );
        spheres.push(Ball {
            center: light,
            radius: 10.0,
        });
        let far = Pencil::around(light, &spheres, u, 8.0 * u, usize::MAX).unwrap();
        assert!(far.reach() < 1e4, "{}", far.reach());
        assert_eq!(far.wide, vec![1001]);
        let cells = 4 * (3 * far.side * far.side + 1);
        let (a, b) = (near.bytes() - cells, far.bytes() - cells);
        assert!(b < a + a / 10 + 64, "{a} bytes, with the far sphere {b}");
        let fits = Pencil::around(light, &spheres, u, 8.0 * u, far.bytes()).unwrap();
        assert_eq!(fits.bytes(), far.bytes());
        assert!(Pencil::around(light, &spheres, u, 8.0 * u, far.bytes() - 1).is_none());
        // A ray served before the light's own sphere: its lists name it.
        let c = far
            .candidates([700.0, -400.0, 0.0], [0.0, 0.0, 1.0])
            .unwrap();
        assert!(c[1].contains(&1001));
    }
}
