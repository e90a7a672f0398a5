//! The acceleration structures a `FastTracer` holds: sphere groups (a BVH each, or a test each), leaf spheres in lanes, the planes.

use super::*;
use crate::ray::num::Truth;
use crate::ray::trace::{sphere_oc, sphere_t_lanes, sphere_tpp_tdc2};

/// A set of objects to intersect (all objects, or the shadow casters).
#[derive(Debug, Clone)]
pub(in crate::paths::fast) struct Accel<R> {
    /// `(index in World::objects, shape)`, in declaration order.
    pub(in crate::paths::fast) linear: Vec<(u32, Shape<R>)>,
    /// The spheres as `(index, centre, radius)`, in declaration order.
    spheres: Vec<(u32, [R; 3], R)>,
    /// The planes as `(index, normal, d)`, in declaration order.
    planes: Vec<(u32, [R; 3], R)>,
    /// `spheres` component by component (centre, `R*R`), for tests of
    /// several candidates at once ([`Accel::any_sphere_hit_in_avx2`]).
    sphere_lanes: SphereLanes<R>,
    /// Trees over the spheres, when there are enough of them: over their
    /// bulk, then over the bulk of the outliers, and so on. Empty: the
    /// listing's loop over `linear`.
    groups: Vec<Group<R>>,
    /// With `groups`, the spheres in none of them (fewer outliers than
    /// make a tree), tested one by one.
    loose: Vec<(u32, [R; 3], R)>,
}

/// A tree over some of a set's spheres.
#[derive(Debug, Clone)]
struct Group<R> {
    bvh: Bvh,
    /// Its spheres as `(index, centre, radius)`, in declaration order:
    /// item `k` of the tree is `spheres[k]`.
    spheres: Vec<(u32, [R; 3], R)>,
    /// The tree's spheres in its item order, for whole-leaf tests.
    leaves: LeafSpheres<R>,
}

/// The spheres of a [`Bvh`] in its item order, component by component,
/// padded so that every leaf can be read as [`Bvh::LEAF`] lanes: the
/// listing's `Sphere::Intersect` runs on a whole leaf at once, lane by lane
/// the same operations.
#[derive(Debug, Clone, Default)]
struct LeafSpheres<R> {
    lanes: SphereLanes<R>,
    /// Index in `World::objects`.
    index: Vec<u32>,
}

impl<R: FastReal> LeafSpheres<R> {
    pub(in crate::paths::fast) fn new(bvh: &Bvh, spheres: &[(u32, [R; 3], R)]) -> Self {
        let mut out = LeafSpheres::default();
        let pad = (u32::MAX, [R::ZERO; 3], R::ZERO);
        let items = bvh.items().iter().map(|&k| spheres[k as usize]);
        for (i, c, r) in items.chain(std::iter::repeat_n(pad, Bvh::LEAF - 1)) {
            out.lanes.push(c, r);
            out.index.push(i);
        }
        out
    }

    /// `Sphere::Intersect` of ray `v` with the spheres `first ..
    /// first + LEAF` (lanes past the leaf hold other spheres' values).
    #[inline(always)]
    #[allow(
        clippy::unwrap_used,
        reason = "a slice of exactly N elements converts to [R; N]"
    )]
    fn leaf_t(&self, first: usize, v: &Vector<R>) -> [R; Bvh::LEAF] {
        const N: usize = Bvh::LEAF;
        let s = &self.lanes;
        // One check for the four arrays, which `new` fills together (so
        // they have one length) and nothing changes after.
        assert!(first + N <= s.x.len());
        let lane = |a: &[R]| -> [R; N] {
            debug_assert_eq!(a.len(), s.x.len());
            // SAFETY: `first + N <= a.len()` (checked above for `x`, whose
            // length `a` has).
            unsafe { a.get_unchecked(first..first + N) }
                .try_into()
                .unwrap()
        };
        let (x, y, z, r2) = (lane(&s.x), lane(&s.y), lane(&s.z), lane(&s.r2));
        let oc = sphere_oc([x, y, z], [[v.x; N], [v.y; N], [v.z; N]]);
        let (tpp, tdc2) = sphere_tpp_tdc2(oc, [[v.dx; N], [v.dy; N], [v.dz; N]], r2);
        sphere_t_lanes(tpp, tdc2)
    }
}

/// Spheres component by component: centres and `R*R`.
#[derive(Debug, Clone, Default)]
struct SphereLanes<R> {
    x: Vec<R>,
    y: Vec<R>,
    z: Vec<R>,
    r2: Vec<R>,
}

impl<R: FastReal> SphereLanes<R> {
    /// The `(index, centre, radius)` spheres, in their order.
    fn new(spheres: &[(u32, [R; 3], R)]) -> Self {
        let mut out = SphereLanes::default();
        for &(_, c, r) in spheres {
            out.push(c, r);
        }
        out
    }

    /// Appends the sphere of centre `c` and radius `r`.
    fn push(&mut self, c: [R; 3], r: R) {
        self.x.push(c[0]);
        self.y.push(c[1]);
        self.z.push(c[2]);
        self.r2.push(r * r);
    }
}

/// The closest-hit test of whole leaves, `better` of each sphere into
/// `best`.
struct ClosestLeaves<'a, R> {
    leaves: &'a LeafSpheres<R>,
    v: &'a Vector<R>,
    best: &'a mut (R, u32),
}

impl<R: FastReal> LeafVisitor for ClosestLeaves<'_, R> {
    #[inline(always)]
    fn leaf(&mut self, first: usize, count: usize) -> Visit {
        let t = self.leaves.leaf_t(first, self.v);
        // Most leaves hold no hit: one vectorised test first.
        let mut any = false;
        for &t in &t {
            any |= t < R::NO_INTERSECTION;
        }
        if !any {
            return Visit::Continue;
        }
        let mut changed = false;
        for (&t, &i) in t.iter().zip(&self.leaves.index[first..first + count]) {
            changed |= better(self.best, t, i);
        }
        if changed {
            Visit::Limit(self.best.0.to_f64())
        } else {
            Visit::Continue
        }
    }
}

/// The shadow test of whole leaves: stops at the first sphere that
/// `blocks`.
struct BlockingLeaves<'a, R, B> {
    leaves: &'a LeafSpheres<R>,
    v: &'a Vector<R>,
    blocks: B,
    found: bool,
}

impl<R: FastReal, B: Fn(R) -> bool> LeafVisitor for BlockingLeaves<'_, R, B> {
    #[inline(always)]
    fn leaf(&mut self, first: usize, count: usize) -> Visit {
        let t = self.leaves.leaf_t(first, self.v);
        let mut any = false;
        for &t in &t[..count] {
            any |= (self.blocks)(t);
        }
        if any {
            self.found = true;
            Visit::Stop
        } else {
            Visit::Continue
        }
    }
}

impl<R: FastReal> Group<R> {
    /// `better` of every sphere of this tree with a valid `t` for ray `v`
    /// (origin `o`, direction `d` in `f64`) at most `limit`, into `best`;
    /// `AVX`: through [`Bvh::traverse_leaves_avx`] (only on a CPU with
    /// AVX).
    #[inline(always)]
    fn closest<K: Kernel<R>, const AVX: bool>(
        &self,
        v: &Vector<R>,
        (o, d): ([f64; 3], [f64; 3]),
        limit: f64,
        best: &mut (R, u32),
    ) {
        let Some(rb) = self.bvh.bounds(o, d) else {
            for &(i, c, r) in &self.spheres {
                better(best, K::sphere(c, r, v), i);
            }
            return;
        };
        if K::LISTING_SPHERE {
            let mut visitor = ClosestLeaves {
                leaves: &self.leaves,
                v,
                best,
            };
            if AVX {
                // SAFETY: `AVX` only on CPUs with AVX (see above).
                unsafe { self.bvh.traverse_leaves_avx(&rb, limit, &mut visitor) };
            } else {
                self.bvh.traverse_leaves(&rb, limit, &mut visitor);
            }
        } else {
            self.bvh.traverse(&rb, limit, |k| {
                let (i, c, r) = self.spheres[k as usize];
                if better(best, K::sphere(c, r, v), i) {
                    Visit::Limit(best.0.to_f64())
                } else {
                    Visit::Continue
                }
            });
        }
    }

    /// Some sphere of this tree blocks ray `v` (`blocks(t)`), found by a
    /// traversal up to `dist`; `AVX` as for [`Group::closest`].
    #[inline(always)]
    pub(in crate::paths::fast) fn any_hit<K: Kernel<R>, const AVX: bool>(
        &self,
        v: &Vector<R>,
        (o, d): ([f64; 3], [f64; 3]),
        dist: f64,
        blocks: impl Fn(R) -> bool,
    ) -> bool {
        let Some(rb) = self.bvh.bounds(o, d) else {
            return self
                .spheres
                .iter()
                .any(|&(_, c, r)| blocks(K::sphere(c, r, v)));
        };
        if K::LISTING_SPHERE {
            let mut visitor = BlockingLeaves {
                leaves: &self.leaves,
                v,
                blocks,
                found: false,
            };
            if AVX {
                // SAFETY: `AVX` only on CPUs with AVX (see above).
                unsafe { self.bvh.traverse_leaves_avx(&rb, dist, &mut visitor) };
            } else {
                self.bvh.traverse_leaves(&rb, dist, &mut visitor);
            }
            return visitor.found;
        }
        let mut found = false;
        self.bvh.traverse(&rb, dist, |k| {
            let (_, c, r) = self.spheres[k as usize];
            if blocks(K::sphere(c, r, v)) {
                found = true;
                Visit::Stop
            } else {
                Visit::Continue
            }
        });
        found
    }
}

impl<R: FastReal> Accel<R> {
    /// The objects `keep` selects; `balls` are their spheres in `f64`
    /// ([`sphere_balls`] of the same selection), for the trees.
    pub(in crate::paths::fast) fn new(
        world: &World<R>,
        keep: impl Fn(usize) -> bool,
        balls: &[Ball],
        bvh_threshold: usize,
    ) -> Self {
        let mut linear = Vec::new();
        let mut spheres = Vec::new();
        let mut planes = Vec::new();
        for (i, o) in world.objects.iter().enumerate() {
            if !keep(i) {
                continue;
            }
            linear.push((i as u32, o.shape));
            match o.shape {
                Shape::Sphere { center, radius } => spheres.push((i as u32, center, radius)),
                Shape::Plane { normal, d } => planes.push((i as u32, normal, d)),
            }
        }
        debug_assert_eq!(balls.len(), spheres.len());
        let mut groups = Vec::new();
        let mut rest: Vec<u32> = Vec::new();
        if spheres.len() >= bvh_threshold {
            let mut points = vec![world.camera.map(|x: R| x.to_f64())];
            points.extend(
                world
                    .lights
                    .iter()
                    .map(|l| l.position.map(|x: R| x.to_f64())),
            );
            rest = (0..spheres.len() as u32).collect();
            while !rest.is_empty() && rest.len() >= bvh_threshold {
                let (mut bulk, mut out) = if groups.len() + 1 < MAX_GROUPS {
                    split(balls, &rest)
                } else {
                    (Vec::new(), Vec::new())
                };
                if bulk.is_empty() {
                    (bulk, out) = (std::mem::take(&mut rest), Vec::new());
                }
                let group_balls: Vec<Ball> = bulk.iter().map(|&k| balls[k as usize]).collect();
                let group_spheres: Vec<_> = bulk.iter().map(|&k| spheres[k as usize]).collect();
                let bvh = Bvh::new(&group_balls, R::UNIT_ROUNDOFF, &points);
                let leaves = LeafSpheres::new(&bvh, &group_spheres);
                groups.push(Group {
                    bvh,
                    spheres: group_spheres,
                    leaves,
                });
                rest = out;
            }
        }
        let loose = rest.iter().map(|&k| spheres[k as usize]).collect();
        let sphere_lanes = SphereLanes::new(&spheres);
        Accel {
            linear,
            spheres,
            planes,
            sphere_lanes,
            groups,
            loose,
        }
    }

    /// Whether the spheres go through trees (else the listing's loop).
    #[inline]
    pub(in crate::paths::fast) fn accelerated(&self) -> bool {
        !self.groups.is_empty()
    }

    /// The trees over the spheres (for reports and tests).
    pub(in crate::paths::fast) fn trees(&self) -> impl Iterator<Item = &Bvh> {
        self.groups.iter().map(|g| &g.bvh)
    }

    #[inline(always)]
    fn intersect<K: Kernel<R>>(shape: &Shape<R>, v: &Vector<R>) -> R {
        match *shape {
            Shape::Sphere { center, radius } => K::sphere(center, radius, v),
            Shape::Plane { normal, d } => plane_intersect(normal, d, v),
        }
    }

    /// `Scene::ClosestIntersect` over this set: the smallest valid `t`
    /// (`0 < t < NO_INTERSECTION`), the first declared object on ties.
    #[inline]
    pub(in crate::paths::fast) fn closest<K: Kernel<R>>(
        &self,
        v: &Vector<R>,
    ) -> (R, Option<usize>) {
        self.closest_with::<K, false>(v)
    }

    /// [`Accel::closest`]; `AVX`: the trees' box tests in 256-bit
    /// registers (the same results), for callers compiled with AVX, into
    /// which this is inlined; only on a CPU with AVX.
    #[inline(always)]
    pub(in crate::paths::fast) fn closest_with<K: Kernel<R>, const AVX: bool>(
        &self,
        v: &Vector<R>,
    ) -> (R, Option<usize>) {
        if self.groups.is_empty() {
            // The listing's loop.
            let mut tmin = R::NO_INTERSECTION;
            let mut hit = None;
            for (i, shape) in &self.linear {
                let t = Self::intersect::<K>(shape, v);
                if t < tmin && t > R::ZERO {
                    tmin = t;
                    hit = Some(*i as usize);
                }
            }
            return (tmin, hit);
        }
        // Order-independent form of the listing's rule: smallest t, then
        // smallest index.
        let mut best = (R::NO_INTERSECTION, u32::MAX);
        // Planes and loose spheres first: their hit bounds the traversals
        // (the rule above does not depend on the order).
        for &(i, n, d) in &self.planes {
            better(&mut best, plane_intersect(n, d, v), i);
        }
        for &(i, c, r) in &self.loose {
            better(&mut best, K::sphere(c, r, v), i);
        }
        let ray = origin_direction(v);
        for g in &self.groups {
            let limit = if best.1 == u32::MAX {
                f64::INFINITY
            } else {
                best.0.to_f64()
            };
            g.closest::<K, AVX>(v, ray, limit, &mut best);
        }
        if best.1 == u32::MAX {
            (R::NO_INTERSECTION, None)
        } else {
            (best.0, Some(best.1 as usize))
        }
    }

    /// The listing's shadow test, `!(blocker == None || tshadow > dist)`,
    /// as an any-hit search: some object has a valid `t` with
    /// `!(t > dist)` (then the closest one has too).
    #[inline]
    pub(in crate::paths::fast) fn any_hit<K: Kernel<R>>(&self, v: &Vector<R>, dist: R) -> bool {
        self.any_hit_with::<K, false>(v, dist)
    }

    /// [`Accel::any_hit`]; `AVX` as for [`Accel::closest_with`].
    #[inline(always)]
    pub(in crate::paths::fast) fn any_hit_with<K: Kernel<R>, const AVX: bool>(
        &self,
        v: &Vector<R>,
        dist: R,
    ) -> bool {
        let blocks = |t: R| blocks_within(t, dist);
        if self.groups.is_empty() {
            return self
                .linear
                .iter()
                .any(|(_, shape)| blocks(Self::intersect::<K>(shape, v)));
        }
        if self
            .planes
            .iter()
            .any(|&(_, n, d)| blocks(plane_intersect(n, d, v)))
            || self
                .loose
                .iter()
                .any(|&(_, c, r)| blocks(K::sphere(c, r, v)))
        {
            return true;
        }
        let ray = origin_direction(v);
        self.groups
            .iter()
            .any(|g| g.any_hit::<K, AVX>(v, ray, dist.to_f64(), blocks))
    }
}

impl<R: FastReal> Accel<R> {
    /// [`Accel::any_hit`] over the planes and the spheres at positions
    /// `candidates` (two lists) of `spheres` (holding every sphere that
    /// can block).
    #[inline(always)]
    pub(in crate::paths::fast) fn any_hit_in<K: Kernel<R>>(
        &self,
        v: &Vector<R>,
        dist: R,
        candidates: [&[u32]; 2],
    ) -> bool {
        let blocks = |t: R| blocks_within(t, dist);
        self.planes
            .iter()
            .any(|&(_, n, d)| blocks(plane_intersect(n, d, v)))
            || self.any_sphere_hit_in::<K>(v, dist, candidates)
    }

    /// [`Accel::any_hit_in`] over the spheres only (callers test the
    /// planes, [`Accel::planes`], themselves).
    #[inline(always)]
    pub(in crate::paths::fast) fn any_sphere_hit_in<K: Kernel<R>>(
        &self,
        v: &Vector<R>,
        dist: R,
        candidates: [&[u32]; 2],
    ) -> bool {
        let blocks = |t: R| blocks_within(t, dist);
        candidates.iter().any(|list| {
            list.iter().any(|&k| {
                let (_, c, r) = self.spheres[k as usize];
                blocks(K::sphere(c, r, v))
            })
        })
    }

    /// The number of spheres (candidate lists' positions are below it).
    #[inline(always)]
    pub(in crate::paths::fast) fn sphere_count(&self) -> usize {
        self.spheres.len()
    }

    /// The planes as `(index in World::objects, normal, d)`, in
    /// declaration order.
    #[inline(always)]
    pub(in crate::paths::fast) fn planes(&self) -> &[(u32, [R; 3], R)] {
        &self.planes
    }

    /// [`Accel::closest`] over the planes and the spheres at positions
    /// `candidates` (two lists) of `spheres` (holding every sphere that
    /// can give a valid `t`): the smallest valid `t`, the first declared on
    /// ties.
    #[inline(always)]
    pub(in crate::paths::fast) fn closest_in<K: Kernel<R>>(
        &self,
        v: &Vector<R>,
        candidates: [&[u32]; 2],
    ) -> (R, Option<usize>) {
        let mut best = (R::NO_INTERSECTION, u32::MAX);
        for &(i, n, d) in &self.planes {
            better(&mut best, plane_intersect(n, d, v), i);
        }
        for list in candidates {
            for &k in list {
                let (i, c, r) = self.spheres[k as usize];
                better(&mut best, K::sphere(c, r, v), i);
            }
        }
        if best.1 == u32::MAX {
            (R::NO_INTERSECTION, None)
        } else {
            (best.0, Some(best.1 as usize))
        }
    }
}

/// The spheres among the objects `keep` selects, in `f64`, in
/// declaration order (the spheres of `Accel::new` for the same set).
pub(in crate::paths::fast) fn sphere_balls<R: Real>(
    world: &World<R>,
    keep: impl Fn(usize) -> bool,
) -> Vec<Ball> {
    world
        .objects
        .iter()
        .enumerate()
        .filter(|&(i, _)| keep(i))
        .filter_map(|(_, o)| match o.shape {
            Shape::Sphere { center, radius } => Some(Ball {
                center: center.map(|x| x.to_f64()),
                radius: radius.to_f64(),
            }),
            Shape::Plane { .. } => None,
        })
        .collect()
}

#[cfg(target_arch = "x86_64")]
impl Accel<f32> {
    /// [`Accel::any_sphere_hit_in`] with the listing's kernel, eight
    /// candidates at a time in 256-bit registers (their values gathered
    /// by position): lane by lane the operations of `Sphere::Intersect`
    /// and of the shadow test, so the same answer.
    ///
    /// # Safety
    ///
    /// The CPU must support AVX2, and every position in `candidates` must
    /// be below [`Accel::sphere_count`].
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(in crate::paths::fast) unsafe fn any_sphere_hit_in_avx2(
        &self,
        v: &Vector<f32>,
        dist: f32,
        candidates: [&[u32]; 2],
    ) -> bool {
        use super::super::wide::{F32x8, Mask8};
        use std::arch::x86_64::*;
        let s = &self.sphere_lanes;
        // SAFETY (the splats): the CPU has AVX2 (this function's contract).
        let splat = |x: f32| unsafe { F32x8::splat(x) };
        // Spelled out: `.map(splat)` may be left a call.
        let origin = [splat(v.x), splat(v.y), splat(v.z)];
        let direction = [splat(v.dx), splat(v.dy), splat(v.dz)];
        let dist = splat(dist);
        let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        for list in candidates {
            for chunk in list.chunks(8) {
                // Lanes past the chunk read position 0 (masked loads give
                // 0 there and touch no memory) and are masked off below.
                let live = _mm256_cmpgt_epi32(_mm256_set1_epi32(chunk.len() as i32), lane);
                // SAFETY: the lanes of `live` are within `chunk`.
                let at = unsafe { _mm256_maskload_epi32(chunk.as_ptr().cast(), live) };
                // SAFETY: every position is below `sphere_count` (this
                // function's contract), the length of each component, and
                // 0 is one when `chunk` is not empty.
                let gather = |a: &[f32]| unsafe { F32x8::gather(a, at) };
                let center = [gather(&s.x), gather(&s.y), gather(&s.z)];
                let oc = sphere_oc(center, origin);
                let (tpp, tdc2) = sphere_tpp_tdc2(oc, direction, gather(&s.r2));
                let t = sphere_t_lanes(tpp, tdc2);
                if blocks_within(t, dist).and(Mask8::from_bits(live)).any() {
                    return true;
                }
            }
        }
        false
    }
}
