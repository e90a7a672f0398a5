//! A bounding volume hierarchy over spheres that never culls a sphere the
//! listing's `Sphere::Intersect` would hit.
//!
//! The listing's test `tdc2 = R*R-(OC*OC-tpp*tpp) > 0` is evaluated in the
//! tracer's float type, and its rounding error grows with the distance
//! `|OC|` between ray origin and centre: a ray that misses the exact
//! sphere by a little can still hit it. So boxes are tested in `f64`,
//! inflated per ray by a bound on that error:
//!
//! - with `u` the unit roundoff, `D` a bound on `|OC|` for every sphere
//!   of the tree and `|v|² = 1 + η`, the computed `tdc2` exceeds the exact
//!   `R² - l²` (`l` the distance from the centre to the ray's line) by at
//!   most `err = 32u(R_max² + D²) + 4|η|(D² + R_max²)` (summing the
//!   standard bounds of each rounding gives `12uD² + 2uR²`; the factor
//!   leaves a wide margin);
//! - so a hit needs `l² < R² + err`: the ray meets the ball of radius
//!   `R' = sqrt(R² + err)`, which lies in the sphere's box grown by
//!   `R' - R <= err / (sqrt(R_min² + err) + R_min)`;
//! - the hit's `t` is at least the box's entry parameter, less a relative
//!   `1e-3` and an absolute `32u(D + R_max)`, and at most its exit
//!   parameter plus the same.
//!
//! A node is skipped only when one of these bounds proves that no sphere
//! in it can give a valid `t` (`0 < t`, `t <= limit`); a ray with a
//! non-finite component or a direction far from unit length gets no
//! bounds at all ([`Bvh::bounds`] returns `None`) and the caller tests
//! every sphere.

use std::mem::MaybeUninit;
use std::ops::Range;

use super::outliers::OUTLIER_FACTOR;

mod build;
use build::*;
mod stack;
use stack::*;
mod entry;
use entry::*;
mod quad;
use quad::*;

/// A sphere as the tree sees it (`f64` copies of the tracer's values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ball {
    /// Centre.
    pub center: [f64; 3],
    /// Radius (its absolute value is used).
    pub radius: f64,
}

#[derive(Debug, Clone, Copy)]
struct Node {
    lo: [f64; 3],
    hi: [f64; 3],
    /// Leaf: first item in `items`; inner: index of the right child (the
    /// left child follows the node).
    start: u32,
    /// Leaf: number of items (> 0); inner: 0.
    count: u16,
}

/// What a traversal callback tells the tree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Visit {
    /// Go on with the same limit.
    Continue,
    /// Go on; no `t` above this value is of interest any more.
    Limit(f64),
    /// Stop the traversal.
    Stop,
}

/// What [`Bvh::traverse_leaves`] calls for each leaf it visits: a trait
/// rather than a closure so that an implementation can ask for its body
/// to be inlined into the traversal loop (`#[inline(always)]` on the
/// method), which the compiler did not do for a large closure.
pub trait LeafVisitor {
    /// The leaf's items are `items()[first .. first + count]`; the answer
    /// may lower the limit or stop the traversal.
    fn leaf(&mut self, first: usize, count: usize) -> Visit;
}

/// A closure as a [`LeafVisitor`].
pub struct LeafFn<F>(pub F);

impl<F: FnMut(usize, usize) -> Visit> LeafVisitor for LeafFn<F> {
    #[inline(always)]
    fn leaf(&mut self, first: usize, count: usize) -> Visit {
        (self.0)(first, count)
    }
}

/// The per-ray values of a traversal.
///
/// A box grown by `pad` is tested as it is: its slab `[lo - pad, hi +
/// pad]` along axis `a` is entered at `(lo - (o + pad)) / d` and left at
/// `(hi - (o - pad)) / d` (`o ± pad` once per ray, not once per box), and
/// the bounds on `t` of the module doc are folded into two per-ray values:
///
/// - a box is behind the origin when its exit `t_far` is below
///   `-t_abs (1 + 2·T_REL)`, less than `-t_abs / (1 - T_REL)`, where the
///   module doc's upper bound `t_far (1 - T_REL) + t_abs` of a hit's `t`
///   is `<= 0` (so this skips a subset of what that bound skips);
/// - the lower bound of a hit's `t` is `t_near (1 - T_REL) - t_abs`, the
///   module doc's bound for `t_near >= 0`; for `t_near < 0` it is below
///   zero, and so below every valid `t` (`t > 0`), as a lower bound must
///   be (the order it gives the boxes is still the order of `t_near`).
///
/// The `f64` roundings of these operations (a few units of `2^-53` of the
/// coordinates and of `t`) lie far inside the margins they are compared
/// with: the boxes' outward rounding by `1e-12` of their coordinates,
/// the `8u(D + R_max)` in `pad` and the relative `T_REL` on `t`.
#[derive(Debug, Clone, Copy)]
pub struct RayBounds {
    /// `o + pad` and `o - pad`: the slabs' entry and exit are measured
    /// from these.
    lo_o: [f64; 3],
    hi_o: [f64; 3],
    d: [f64; 3],
    inv: [f64; 3],
    t_abs: f64,
    /// `-t_abs (1 + 2·T_REL)`: a box whose exit is below it is behind the
    /// origin.
    far_min: f64,
    /// Some component of `d` is zero: [`Bvh::entry_of`] takes its other
    /// branch, so the four-lane test is not used.
    any_zero: bool,
}

impl RayBounds {
    /// The values for origin `o`, direction `d`, boxes grown by `pad` and
    /// the absolute margin `t_abs` on `t`.
    #[inline(always)]
    fn new(o: [f64; 3], d: [f64; 3], pad: f64, t_abs: f64) -> RayBounds {
        RayBounds {
            lo_o: o.map(|x| x + pad),
            hi_o: o.map(|x| x - pad),
            d,
            inv: d.map(|x| if x != 0.0 { 1.0 / x } else { 0.0 }),
            t_abs,
            far_min: -(t_abs * (1.0 + 2.0 * T_REL)),
            any_zero: d.contains(&0.0),
        }
    }
}

/// Relative margin on `t` (covers `|v|` off unit length and the relative
/// rounding of `tpp - sqrt(tdc2)`).
const T_REL: f64 = 1e-3;
/// Largest `||v|² - 1|` for which bounds are given.
const MAX_ETA: f64 = 1e-4;
impl Bvh {
    /// Items per leaf at most: the fastest of the sizes tried
    /// (docs/measurements.md).
    pub const LEAF: usize = 8;
}
const LEAF: usize = Bvh::LEAF;

/// The hierarchy: nodes in depth-first order and a permutation of the
/// caller's items.
#[derive(Debug, Clone)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// The four-wide tree over the same boxes, which traversals walk
    /// (empty when the root is a leaf).
    quads: Vec<Quad>,
    items: Vec<u32>,
    center: [f64; 3],
    spread: f64,
    r_min: f64,
    r_max: f64,
    unit_roundoff: f64,
    /// A box (the spheres' boxes and the caller's points) for whose
    /// points the bounds are precomputed.
    region: ([f64; 3], [f64; 3]),
    /// For origins in `region`: `err` with `eta = 0`, its `eta`
    /// coefficient, `1 / (sqrt(R_min² + err0) + R_min)`, the centre
    /// perturbation term of `pad`, and `t_abs`.
    region_err0: f64,
    region_err_eta: f64,
    region_inv_den: f64,
    region_pad_extra: f64,
    region_t_abs: f64,
}

impl Bvh {
    /// Builds the tree over `balls` (item `k` is `balls[k]`) for a tracer
    /// whose float type has unit roundoff `unit_roundoff`; `points` (the
    /// camera, the lights) widen the region of ray origins whose bounds
    /// are precomputed (any origin is allowed), those not too far from
    /// the spheres ([`OUTLIER_FACTOR`] times their spread).
    pub fn new(balls: &[Ball], unit_roundoff: f64, points: &[[f64; 3]]) -> Bvh {
        let mut items: Vec<u32> = (0..balls.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * balls.len() / LEAF + 1);
        let (mut clo, mut chi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        let (mut r_min, mut r_max) = (f64::INFINITY, 0.0f64);
        for b in balls {
            for a in 0..3 {
                clo[a] = clo[a].min(b.center[a]);
                chi[a] = chi[a].max(b.center[a]);
            }
            r_min = r_min.min(b.radius.abs());
            r_max = r_max.max(b.radius.abs());
        }
        let center = [0, 1, 2].map(|a| 0.5 * (clo[a] + chi[a]));
        let spread = balls
            .iter()
            .map(|b| dist(b.center, center))
            .fold(0.0, f64::max)
            * (1.0 + 1e-9);
        if !balls.is_empty() {
            build(balls, &mut items, &mut nodes);
        }
        let mut region = Bounds::EMPTY;
        for b in balls {
            region.add(b);
        }
        // A point far from the spheres (a light at 1e9) would make the
        // region, and so the bounds of every ray from it, as large: rays
        // from such a point get bounds of their own instead.
        let near = (spread + r_max) * OUTLIER_FACTOR;
        for p in points
            .iter()
            .filter(|p| p.iter().all(|x| x.is_finite()) && dist(**p, center) <= near)
        {
            region.add(&Ball {
                center: *p,
                radius: 0.0,
            });
        }
        let r_min = if balls.is_empty() { 0.0 } else { r_min };
        let quads = quads_of(&nodes);
        let mut bvh = Bvh {
            nodes,
            quads,
            items,
            center,
            spread,
            r_min,
            r_max,
            unit_roundoff,
            region: (region.lo, region.hi),
            region_err0: f64::NAN,
            region_err_eta: f64::NAN,
            region_inv_den: f64::NAN,
            region_pad_extra: f64::NAN,
            region_t_abs: f64::NAN,
        };
        // The farthest point of the region from `center` is a corner.
        let mut dmax = 0.0f64;
        for k in 0..8 {
            let corner = [0, 1, 2].map(|a| {
                if k & (1 << a) == 0 {
                    region.lo[a]
                } else {
                    region.hi[a]
                }
            });
            dmax = dmax.max(dist(corner, center));
        }
        let dmax = dmax * (1.0 + 1e-9) + bvh.spread;
        let u = unit_roundoff;
        let r2 = r_max * r_max;
        bvh.region_err0 = 32.0 * u * (r2 + dmax * dmax);
        bvh.region_err_eta = 4.0 * (dmax * dmax + r2);
        bvh.region_inv_den = 1.0 / ((r_min * r_min + bvh.region_err0).sqrt() + r_min);
        bvh.region_pad_extra = 8.0 * u * (dmax + r_max);
        bvh.region_t_abs = 32.0 * u * (dmax + r_max);
        bvh
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// `true` for a tree without items.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The traversal values for the ray with origin `o` and direction `d`,
    /// or `None` when no safe bound exists (non-finite values, a direction
    /// far from unit length): then every sphere must be tested.
    #[inline(always)]
    pub fn bounds(&self, o: [f64; 3], d: [f64; 3]) -> Option<RayBounds> {
        let nv2 = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2];
        let eta = (nv2 - 1.0).abs();
        if eta.is_nan() || eta > MAX_ETA {
            return None;
        }
        let (lo, hi) = self.region;
        let inside = (0..3).all(|a| o[a] >= lo[a] && o[a] <= hi[a]);
        if inside && self.region_inv_den.is_finite() {
            // `pad` is monotonic in `err`; the denominator at `eta = 0` is
            // the smaller one, so this bounds the exact expression.
            let pad = (self.region_err0 + self.region_err_eta * eta) * self.region_inv_den
                + self.region_pad_extra;
            if pad.is_finite() && self.region_t_abs.is_finite() {
                return Some(RayBounds::new(o, d, pad, self.region_t_abs));
            }
        }
        let u = self.unit_roundoff;
        let dmax = dist(o, self.center) + self.spread;
        let r2 = self.r_max * self.r_max;
        let err = 32.0 * u * (r2 + dmax * dmax) + 4.0 * eta * (dmax * dmax + r2);
        let pad = err / ((self.r_min * self.r_min + err).sqrt() + self.r_min)
            + 8.0 * u * (dmax + self.r_max);
        let t_abs = 32.0 * u * (dmax + self.r_max);
        if !(o.iter().all(|x| x.is_finite()) && pad.is_finite() && t_abs.is_finite()) {
            return None;
        }
        Some(RayBounds::new(o, d, pad, t_abs))
    }

    /// Visits the items of every leaf whose box may hold a sphere with a
    /// valid `t` in `(0, limit]` (in `f64`; NaN means no limit), in
    /// roughly front-to-back order. The callback gets the item index and
    /// may lower the limit or stop.
    #[inline]
    pub fn traverse(&self, rb: &RayBounds, limit: f64, mut visit: impl FnMut(u32) -> Visit) {
        self.traverse_leaves(
            rb,
            limit,
            &mut LeafFn(|first: usize, count: usize| {
                let mut out = Visit::Continue;
                for &item in &self.items[first..first + count] {
                    match visit(item) {
                        Visit::Continue => {}
                        Visit::Limit(l) => out = Visit::Limit(l),
                        Visit::Stop => return Visit::Stop,
                    }
                }
                out
            }),
        );
    }

    /// The item order: leaf `(first, count)` of [`Bvh::traverse_leaves`]
    /// holds `items()[first .. first + count]`.
    pub fn items(&self) -> &[u32] {
        &self.items
    }

    /// [`Bvh::traverse`] a leaf at a time: the visitor gets the leaf's
    /// range `(first, count)` in [`Bvh::items`] (`count` at most
    /// [`Bvh::LEAF`]) and may lower the limit or stop.
    #[inline]
    pub fn traverse_leaves(&self, rb: &RayBounds, limit: f64, visit: &mut impl LeafVisitor) {
        self.walk::<false>(rb, limit, visit);
    }

    /// [`Bvh::traverse_leaves`] with the box tests in 256-bit registers
    /// (the same operations lane by lane, so the same leaves in the same
    /// order), for callers compiled with AVX enabled, into which it is
    /// inlined.
    ///
    /// # Safety
    ///
    /// The CPU must support AVX.
    #[inline(always)]
    pub unsafe fn traverse_leaves_avx(
        &self,
        rb: &RayBounds,
        limit: f64,
        visit: &mut impl LeafVisitor,
    ) {
        self.walk::<true>(rb, limit, visit);
    }

    /// The traversal; `AVX`: the box tests of [`entry4_avx`] (only on a
    /// CPU with AVX).
    #[inline(always)]
    fn walk<const AVX: bool>(&self, rb: &RayBounds, mut limit: f64, visit: &mut impl LeafVisitor) {
        if self.nodes.is_empty() {
            return;
        }
        if limit.is_nan() {
            limit = f64::INFINITY;
        }
        let root = &self.nodes[0];
        let mut stack = Stack::new();
        let mut top = if root.count > 0 {
            // A root leaf: its box test, then its visit as a leaf entry.
            let Some(lower) = Self::entry_of(root, rb, limit) else {
                return;
            };
            stack.set(0, root.start, u32::from(root.count), lower);
            1
        } else {
            // An inner root is quad 0, entered without a test of the
            // root's box (the rays traced from among the spheres start
            // inside it, and the quad's tests of the root's children are
            // the ones that skip: testing less never skips a leaf) and
            // without a trip through the stack: its children are pushed
            // at once.
            // SAFETY: the stack is empty, `Stack::DEPTH >= 4` free
            // entries.
            unsafe { Self::push_children::<AVX>(&self.quads[0], rb, limit, &mut stack, 0) }
        };
        // Items of a subtree visited without tests, a leaf's worth at a
        // time (when the stack is full: deeper than any tree built here,
        // but safe anyway); the one place that calls `visit`.
        let mut untested = 0u32..0u32;
        loop {
            let (first, count) = if !untested.is_empty() {
                let count = (untested.end - untested.start).min(LEAF as u32);
                untested.start += count;
                (untested.start - count, count)
            } else {
                if top == 0 {
                    return;
                }
                top -= 1;
                // SAFETY: the top never exceeds `Stack::DEPTH` (pushes only
                // with four free entries), and the entries below it were
                // written (by `set` above and in `push_children`, or moved
                // up by its `lift` from written ones).
                let (start, count, lower) = unsafe { stack.get(top) };
                if lower > limit {
                    continue;
                }
                if count > 0 {
                    (start, count)
                } else {
                    let quad = &self.quads[start as usize];
                    if top + 4 > Stack::DEPTH {
                        untested = quad.first..quad.end;
                    } else {
                        // SAFETY: four free entries (checked above).
                        top =
                            unsafe { Self::push_children::<AVX>(quad, rb, limit, &mut stack, top) };
                    }
                    continue;
                }
            };
            match visit.leaf(first as usize, count as usize) {
                Visit::Continue => {}
                Visit::Limit(l) => {
                    if l < limit {
                        limit = l;
                    }
                }
                Visit::Stop => return,
            }
        }
    }

    /// Pushes the children of `quad` that may hold a valid `t` onto
    /// `stack` above `top`, the nearest on top; the new top.
    ///
    /// # Safety
    ///
    /// At least four free entries: `top + 4 <= Stack::DEPTH`.
    #[inline(always)]
    unsafe fn push_children<const AVX: bool>(
        quad: &Quad,
        rb: &RayBounds,
        limit: f64,
        stack: &mut Stack,
        mut top: usize,
    ) -> usize {
        let (lowers, accept) = if rb.any_zero {
            entry4_each(quad, rb, limit)
        } else if AVX {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `walk::<true>` runs only on CPUs with AVX (the
            // contract of `traverse_leaves_avx`).
            unsafe {
                entry4_avx(quad, rb, limit)
            }
            #[cfg(not(target_arch = "x86_64"))]
            entry4(quad, rb, limit)
        } else {
            entry4(quad, rb, limit)
        };
        // The accepted children, farthest first, so that the nearest
        // is on top and visited first (NaN bounds sort anywhere): an
        // insertion sort in place, on the stack itself.
        let base = top;
        for (c, &lower) in lowers.iter().enumerate() {
            if accept & (1 << c) != 0 {
                let mut j = top;
                // SAFETY (here and below): `base <= j <= top < base + 4 <=
                // Stack::DEPTH` (this function's contract; at most four
                // pushes), and `j - 1` is below the top, so written.
                while j > base && unsafe { stack.lower(j - 1) } < lower {
                    unsafe { stack.lift(j - 1) };
                    j -= 1;
                }
                unsafe { stack.set_code(j, quad.code[c], lower) };
                top += 1;
            }
        }
        top
    }

    /// Visits every leaf, ignoring what the callback returns.
    #[cfg(test)]
    fn visit_all(&self, visit: &mut impl FnMut(usize, usize) -> Visit) {
        match self.nodes.first() {
            Some(root) if root.count > 0 => {
                visit(root.start as usize, root.count as usize);
            }
            Some(_) => self.visit_quad(0, visit),
            None => {}
        }
    }

    #[cfg(test)]
    fn visit_quad(&self, index: usize, visit: &mut impl FnMut(usize, usize) -> Visit) {
        let quad = &self.quads[index];
        for c in 0..4 {
            if quad.used & (1 << c) == 0 {
                continue;
            }
            if quad.count(c) > 0 {
                visit(quad.start(c) as usize, quad.count(c) as usize);
            } else {
                self.visit_quad(quad.start(c) as usize, visit);
            }
        }
    }

    /// `None` only when no sphere under `node` can have a valid `t`
    /// (`t > 0`, `t <= limit`); otherwise a lower bound of such a `t`
    /// (NaN counts as no bound: it never exceeds a limit). The box is
    /// grown by the ray's `pad` and its `t` bounded as [`RayBounds`]
    /// describes.
    #[inline(always)]
    fn entry_of(node: &Node, rb: &RayBounds, limit: f64) -> Option<f64> {
        let mut t_near = f64::NEG_INFINITY;
        let mut t_far = f64::INFINITY;
        for a in 0..3 {
            if rb.d[a] == 0.0 {
                // `o` outside `[lo - pad, hi + pad]`.
                if node.lo[a] > rb.lo_o[a] || node.hi[a] < rb.hi_o[a] {
                    return None;
                }
            } else {
                let t1 = (node.lo[a] - rb.lo_o[a]) * rb.inv[a];
                let t2 = (node.hi[a] - rb.hi_o[a]) * rb.inv[a];
                let (a1, a2) = if t1 < t2 { (t1, t2) } else { (t2, t1) };
                if a1 > t_near {
                    t_near = a1;
                }
                if a2 < t_far {
                    t_far = a2;
                }
            }
        }
        if t_near > t_far || t_far < rb.far_min {
            return None;
        }
        let lower = t_near * (1.0 - T_REL) - rb.t_abs;
        if lower > limit {
            None
        } else {
            Some(lower)
        }
    }
}

#[cfg(test)]
mod tests;
