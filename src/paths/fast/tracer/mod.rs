//! [`FastTracer`]: `Scene::Ray` with the scene's unused work removed,
//! hoisted primary-ray values, any-hit shadow rays and a BVH.

use std::marker::PhantomData;

use super::analysis::Plan;
use super::budget::MemoryBudget;
use super::bvh::{Ball, Bvh, LeafVisitor, Visit};
use super::outliers::split;
use super::pencil::Pencil;
use super::tiles::{Tiles, SCALAR_WIDTH};
use super::{FastReal, Kernel};
use crate::ray::num::dot3;
use crate::ray::raytrace::RowBytes;
use crate::ray::real::{c_max, Real};
use crate::ray::trace::{
    blocks_within, diffuse_term, highlight, plane_intersect, plane_num, plane_t, reflected,
    specular_term, sphere_oc, sphere_t, sphere_tdc2, towards_light, Color, Object, Shape, Tracer,
    Vector, World,
};

mod accel;
mod routes;
use accel::*;
pub(in crate::paths::fast) use routes::Route;

/// Scenes with at least this many spheres (in a set: all objects, or the
/// shadow casters) get a BVH in an `f64` tracer; below it, the linear
/// loop over packets of rays is faster, the BVH's traversal costing more
/// than the tests it saves (docs/measurements.md).
pub const DEFAULT_BVH_THRESHOLD: usize = 64;

/// [`DEFAULT_BVH_THRESHOLD`] for `f32` tracers, whose linear loop tests
/// twice the lanes per instruction: with the four-wide tree it is still
/// the faster below about 104 spheres (docs/measurements.md).
pub const F32_BVH_THRESHOLD: usize = 104;

/// The BVH threshold of [`FastTracer::new`] for float type `R`.
pub fn default_bvh_threshold<R>() -> usize {
    if std::mem::size_of::<R>() == 4 {
        F32_BVH_THRESHOLD
    } else {
        DEFAULT_BVH_THRESHOLD
    }
}

/// At most this many pencils per light besides its first
/// ([`Pencil::wider`]).
pub const WIDER_LIGHT_PENCILS: usize = 1;

/// The reach of each light pencil after the first, over the reach of the
/// one before.
pub const WIDER_REACH_FACTOR: f64 = 16.0;

/// At most this many trees per set of objects: the bulk of the spheres,
/// the bulk of the outliers, and so on ([`super::outliers`]); the last
/// takes all that is left.
pub const MAX_GROUPS: usize = 4;

/// An object's values for rays that start at the camera, computed once
/// with the listing's operations.
#[derive(Debug, Clone, Copy)]
pub(super) enum Primary<R> {
    /// `OC = centre - Camera`, `OC*OC`, `R*R`.
    Sphere { oc: [R; 3], oc2: R, r2: R },
    /// `-(A*X+B*Y+C*Z+D)` at the camera.
    Plane { normal: [R; 3], num: R },
}

/// `Scene::Ray` organised for speed: same operations, same bits.
///
/// `K` is the ray/object arithmetic: [`super::Listing`] (the listing) or
/// [`crate::paths::robust::Robust`].
#[derive(Debug, Clone)]
pub struct FastTracer<R, K> {
    world: World<R>,
    plan: Plan,
    pub(super) all: Accel<R>,
    pub(super) casters: Accel<R>,
    /// Hoisted primary-ray values, in declaration order (empty when the
    /// kernel is not the listing's).
    pub(super) primary: Vec<Primary<R>>,
    /// The objects each block of pixels can hit with its primary rays
    /// (from [`FastTracer::for_image`]; needs `primary`).
    pub(super) tiles: Option<Tiles>,
    /// Per light, the casters each shadow-ray direction can meet (with
    /// the listing's kernel, when the casters have a BVH): pencils of
    /// growing reach ([`FastTracer::light_pencils`]), none when even the
    /// first is not built.
    pencils: Vec<Vec<Pencil>>,
    /// Per object, for reflective planes: the objects that reflection
    /// rays through the camera's mirror image can meet (with the
    /// listing's kernel, when the objects have a BVH).
    mirrors: Vec<Option<Pencil>>,
    /// The budget given to [`FastTracer::with_budget`]; `None`:
    /// [`MemoryBudget::for_scene`].
    budget: Option<MemoryBudget>,
    kernel: PhantomData<K>,
}

impl<R: FastReal, K: Kernel<R>> FastTracer<R, K> {
    /// Prepares `world` (analysis, BVH, hoisting).
    pub fn new(world: &World<R>) -> Self {
        Self::with_bvh_threshold(world, default_bvh_threshold::<R>())
    }

    /// [`FastTracer::new`] followed by [`FastTracer::for_image`], the
    /// blocks' lists made meanwhile: the same tracer, built sooner.
    pub fn new_for_image(world: &World<R>, width: usize, height: usize) -> Self {
        Self::build(
            world,
            default_bvh_threshold::<R>(),
            None,
            Some((width, height)),
        )
    }

    /// As [`FastTracer::new`], with a BVH from `threshold` spheres on
    /// (tests use 1 to exercise the tree on small scenes).
    pub fn with_bvh_threshold(world: &World<R>, threshold: usize) -> Self {
        Self::build(world, threshold, None, None)
    }

    /// As [`FastTracer::with_bvh_threshold`], with the candidate lists
    /// held to `budget` instead of [`MemoryBudget::for_scene`] (tests use
    /// small budgets to exercise what does not fit).
    pub fn with_budget(world: &World<R>, threshold: usize, budget: MemoryBudget) -> Self {
        Self::build(world, threshold, Some(budget), None)
    }

    /// The tracer of `world`, with the blocks' lists of an `image`
    /// (width, height) if given ([`FastTracer::for_image`]); the trees,
    /// the pencils and the blocks' lists do not depend on each other and
    /// are made on two threads besides this one.
    fn build(
        world: &World<R>,
        threshold: usize,
        budget: Option<MemoryBudget>,
        image: Option<(usize, usize)>,
    ) -> Self {
        let pencil_budget = budget
            .unwrap_or_else(|| MemoryBudget::for_scene(world.objects.len(), world.lights.len(), 0))
            .pencils;
        let plan = Plan::new(world);
        let is_caster = |i: usize| world.objects[i].make_shadow;
        let every_caster = world.objects.iter().all(|o| o.make_shadow);
        // The spheres of both sets in `f64`, for their trees and pencils
        // (pencils with the listing's kernel, over sets that get a BVH).
        let all_balls = sphere_balls(world, |_| true);
        let some_casters = (!every_caster).then(|| sphere_balls(world, is_caster));
        let casters_balls = some_casters.as_deref().unwrap_or(&all_balls);
        let light_pencils =
            K::LISTING_SPHERE && plan.diffuse && plan.shadow && casters_balls.len() >= threshold;
        let mirror_pencils = K::LISTING_SPHERE
            && plan.diffuse
            && plan.reflections
            && all_balls.len() >= threshold
            && world.objects.iter().any(is_mirror);
        // The trees, the pencils and the blocks' lists do not depend on
        // each other: the pencils are built on threads of their own
        // meanwhile, the blocks' lists here after the trees.
        let (all, casters, pencils, mirrors, tiles) = std::thread::scope(|s| {
            let pencils = light_pencils
                .then(|| s.spawn(|| Self::light_pencils(world, casters_balls, pencil_budget)));
            let mirrors = mirror_pencils
                .then(|| s.spawn(|| Self::mirror_pencils(world, &all_balls, pencil_budget)));
            let all = Accel::new(world, |_| true, &all_balls, threshold);
            // Every object casting shadows (the usual case): the same
            // set, the same tree.
            let casters = if every_caster {
                all.clone()
            } else {
                Accel::new(world, is_caster, casters_balls, threshold)
            };
            let tiles = image
                .and_then(|(width, height)| Self::tiles_for(world, &plan, budget, width, height));
            fn join<T>(h: Option<std::thread::ScopedJoinHandle<'_, Vec<T>>>) -> Vec<T> {
                h.map_or_else(Vec::new, |h| {
                    h.join().unwrap_or_else(|e| std::panic::resume_unwind(e))
                })
            }
            (all, casters, join(pencils), join(mirrors), tiles)
        });
        let primary = if K::LISTING_SPHERE {
            world
                .objects
                .iter()
                .map(|o| match o.shape {
                    Shape::Sphere { center, radius } => {
                        let oc = sphere_oc(center, world.camera);
                        Primary::Sphere {
                            oc,
                            oc2: dot3(oc, oc),
                            r2: radius * radius,
                        }
                    }
                    Shape::Plane { normal, d } => Primary::Plane {
                        normal,
                        num: plane_num(normal, d, world.camera),
                    },
                })
                .collect()
        } else {
            Vec::new()
        };
        FastTracer {
            world: world.clone(),
            plan,
            all,
            casters,
            primary,
            tiles,
            pencils,
            mirrors,
            budget,
            kernel: PhantomData,
        }
    }

    /// Per light, the casters each direction of its shadow rays can meet
    /// (`balls`: the casters' spheres), within `budget` bytes for all:
    /// the lights in order while they fit, the others without a pencil.
    /// A light's first pencil serves origins among the spheres
    /// ([`Pencil::around`]); once every light has had its first, up to
    /// [`WIDER_LIGHT_PENCILS`] more each, each for origins
    /// [`WIDER_REACH_FACTOR`] times as far as the one before
    /// ([`Pencil::wider`]), while they are built and fit.
    fn light_pencils(world: &World<R>, balls: &[Ball], mut budget: usize) -> Vec<Vec<Pencil>> {
        let u = R::UNIT_ROUNDOFF;
        // Every light's first pencil before any wider one: the budget
        // serves the many rays among the spheres first.
        let mut chains: Vec<Vec<Pencil>> = world
            .lights
            .iter()
            .map(|l| {
                // `!us` is a unit vector within 6u: allow 8u.
                let p = Pencil::around(l.position.map(|x| x.to_f64()), balls, u, 8.0 * u, budget);
                budget -= p.as_ref().map_or(0, Pencil::bytes);
                p.into_iter().collect()
            })
            .collect();
        for round in 0..WIDER_LIGHT_PENCILS {
            for chain in &mut chains {
                // A chain that stopped (or never started) stays so.
                let Some(last) = chain.last().filter(|_| chain.len() == round + 1) else {
                    continue;
                };
                if let Some(p) = last.wider(WIDER_REACH_FACTOR, balls, u, budget) {
                    budget -= p.bytes();
                    chain.push(p);
                }
            }
        }
        chains
    }

    /// Per object, for reflective planes: the objects (`balls`: all the
    /// spheres) that reflections of primary rays, whose lines pass near
    /// the camera's mirror image, can meet; within `budget` bytes for all,
    /// as [`FastTracer::light_pencils`].
    fn mirror_pencils(world: &World<R>, balls: &[Ball], mut budget: usize) -> Vec<Option<Pencil>> {
        let u = R::UNIT_ROUNDOFF;
        let camera = world.camera.map(|x| x.to_f64());
        world
            .objects
            .iter()
            .map(|o| match o.shape {
                Shape::Plane { normal, d } if is_mirror(o) => {
                    let n = normal.map(|x| x.to_f64());
                    let n2 = (n[0] * n[0] + n[1] * n[1]) + n[2] * n[2];
                    let s =
                        (n[0] * camera[0] + n[1] * camera[1] + n[2] * camera[2] + d.to_f64()) / n2;
                    let image = [0, 1, 2].map(|a| camera[a] - 2.0 * s * n[a]);
                    // The reflected direction of two unit vectors.
                    let p = Pencil::around(image, balls, u, 64.0 * u, budget);
                    budget -= p.as_ref().map_or(0, Pencil::bytes);
                    p
                }
                _ => None,
            })
            .collect()
    }

    /// This tracer for an image of `width` columns and `height` rows:
    /// primary rays test only the objects their block of pixels can hit
    /// ([`Tiles`]; with the listing's kernel only, whose sphere test the
    /// bounds are made for).
    pub fn for_image(mut self, width: usize, height: usize) -> Self {
        self.tiles = Self::tiles_for(&self.world, &self.plan, self.budget, width, height);
        self
    }

    /// The blocks' lists of [`FastTracer::for_image`] for `world`: with
    /// the listing's kernel (whose sphere test the bounds are made for,
    /// and whose primary values are hoisted) and diffuse light only.
    fn tiles_for(
        world: &World<R>,
        plan: &Plan,
        budget: Option<MemoryBudget>,
        width: usize,
        height: usize,
    ) -> Option<Tiles> {
        // (`primary` is empty without the listing's kernel or objects.)
        if !K::LISTING_SPHERE || world.objects.is_empty() || !plan.diffuse {
            return None;
        }
        // As wide as the pixels traced together, at least
        // `SCALAR_WIDTH`.
        let block_width = K::ROW_LANES.max(SCALAR_WIDTH);
        let budget = budget.map_or_else(
            || {
                let pixels = width.saturating_mul(height);
                let (objects, lights) = (world.objects.len(), world.lights.len());
                MemoryBudget::for_scene(objects, lights, pixels).tiles
            },
            |b| b.tiles,
        );
        Tiles::new(world, width, height, block_width, budget)
    }

    /// Bytes held by the pencils' candidate lists (lights and mirrors).
    pub fn pencil_bytes(&self) -> usize {
        let lights = self.pencils.iter().flatten();
        lights
            .chain(self.mirrors.iter().flatten())
            .map(Pencil::bytes)
            .sum()
    }

    /// The trees over the spheres of all objects and of the shadow
    /// casters (for reports and tests).
    pub fn trees(&self) -> (Vec<&Bvh>, Vec<&Bvh>) {
        (self.all.trees().collect(), self.casters.trees().collect())
    }

    /// Per light, whether its shadow rays have a pencil.
    pub fn light_pencils_built(&self) -> Vec<bool> {
        self.pencils.iter().map(|chain| !chain.is_empty()).collect()
    }

    /// The candidate lists of the pixel blocks, if any.
    pub fn tiles(&self) -> Option<&Tiles> {
        self.tiles.as_ref()
    }

    /// The scene analysis.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The world traced.
    pub fn world(&self) -> &World<R> {
        &self.world
    }

    /// `Scene::ClosestIntersect(V, shadow)` with this tracer's kernel.
    pub fn closest_intersect(&self, v: &Vector<R>, shadow: bool) -> (R, Option<usize>) {
        if shadow {
            self.casters.closest::<K>(v)
        } else {
            self.all.closest::<K>(v)
        }
    }

    /// `ClosestIntersect` for a ray from the camera, from hoisted values,
    /// over the objects `candidates` (indices in declaration order; all
    /// objects that can give a valid `t` must be among them).
    #[inline]
    fn primary_closest(
        &self,
        v: &Vector<R>,
        candidates: impl Iterator<Item = usize>,
    ) -> (R, Option<usize>) {
        let mut tmin = R::NO_INTERSECTION;
        let mut hit = None;
        for i in candidates {
            let t = match self.primary[i] {
                Primary::Sphere { oc, oc2, r2 } => {
                    let tpp = dot3(oc, [v.dx, v.dy, v.dz]);
                    sphere_t(tpp, sphere_tdc2(tpp, oc2, r2))
                }
                Primary::Plane { normal, num } => plane_t(num, dot3(normal, [v.dx, v.dy, v.dz])),
            };
            if t < tmin && t > R::ZERO {
                tmin = t;
                hit = Some(i);
            }
        }
        (tmin, hit)
    }

    /// `ClosestIntersect` of the primary ray `v` of pixel `(x, z)`.
    #[inline]
    fn primary_hit(&self, x: i32, z: i32, v: &Vector<R>) -> (R, Option<usize>) {
        if self.primary.is_empty() {
            return self.all.closest::<K>(v);
        }
        match self.tiles.as_ref().and_then(|t| t.candidates(x, z, 1)) {
            Some([block, wide]) => {
                let a = self.primary_closest(v, block.iter().map(|&i| i as usize));
                if wide.is_empty() {
                    return a;
                }
                let b = self.primary_closest(v, wide.iter().map(|&i| i as usize));
                // Each is the smallest valid `t` of its list, the first
                // declared on ties: so is the better of the two.
                let key = |h: Option<usize>| h.map_or(usize::MAX, |i| i);
                if b.1.is_some() && (b.0 < a.0 || (b.0 == a.0 && key(b.1) < key(a.1))) {
                    b
                } else {
                    a
                }
            }
            None => self.primary_closest(v, 0..self.primary.len()),
        }
    }

    /// Port of `Scene::Ray(N, V, f, I)`, organised for speed, once
    /// `ClosestIntersect` gave `(t, hit)`.
    #[inline]
    fn shade(&self, n: i32, v: Vector<R>, f: R, i: &mut Color<R>, t: R, hit: Option<usize>) {
        let Some(index) = hit else { return };
        if !self.plan.diffuse {
            return;
        }
        let object = &self.world.objects[index];
        let p = K::hit_point(&object.shape, &v, t);
        let un = object.shape.normal(&p).unit();
        let specular = self.plan.specular && n == 0 && object.rs > R::ZERO;
        for (li, light) in self.world.lights.iter().enumerate() {
            let us = towards_light(&p, light);
            let usu = us.unit();
            // The light's contribution does not depend on the shadow test:
            // compute it first, and trace the shadow ray only if adding it
            // would change a bit of the pixel.
            let diff = usu.dot(un);
            let mut j = i.plus(diffuse_term(object, f, diff));
            if specular {
                let (_, spec) = highlight(un, us, v);
                let m = c_max(R::ZERO, spec);
                // (Col)pow(m, 20) is +0 below the threshold (also for
                // m = -0); NaN fails the test and goes to pow.
                let pw = if m < R::POW20_ZERO_BELOW {
                    R::ZERO
                } else {
                    m.pow20_fast()
                };
                j = j.plus(specular_term(light, object, f, pw));
            }
            if same_bits(&j, i) {
                continue;
            }
            if self.plan.shadow {
                let shadow_ray = K::spawn(&object.shape, &un, usu);
                if self.shadowed_towards(li, &shadow_ray, us.length()) {
                    continue;
                }
            }
            *i = j;
        }
        if self.plan.reflections && n < object.max_ref && object.rr > R::ZERO {
            let uw = K::spawn(&object.shape, &un, reflected(v, un));
            let (t, hit) = self.reflection_closest(index, &uw);
            self.shade(n + 1, uw, f * object.rr, i, t, hit);
        }
    }

    /// The true colours of row `z` (one per column), a packet of pixels
    /// at a time where the kernel and float type allow it
    /// ([`super::packet`]).
    pub fn row_into(&self, z: i32, row: &mut [Color<R>]) {
        K::trace_row(self, z, row)
    }

    /// The true colour of one pixel: `Color I=Ambient; Ray(0,!V,1.0,I);`.
    #[inline]
    pub fn pixel(&self, x: i32, z: i32) -> Color<R> {
        let mut i = self.world.ambient;
        if self.plan.diffuse {
            let v = self.world.primary_ray(x, z);
            let (t, hit) = self.primary_hit(x, z, &v);
            self.shade(0, v, R::ONE, &mut i, t, hit);
        }
        i
    }
}

/// The fast path as a [`Tracer`] of `RayTrace`: pixels, rows (a packet at
/// a time where the kernel has one, [`Kernel::trace_row_prepared`]).
impl<R: FastReal, K: Kernel<R>> Tracer<R> for FastTracer<R, K> {
    #[inline]
    fn pixel(&self, x: i32, z: i32) -> Color<R> {
        FastTracer::pixel(self, x, z)
    }
    fn row_into(&self, z: i32, row: &mut [Color<R>]) {
        FastTracer::row_into(self, z, row)
    }
    fn row_into_prepared(&self, z: i32, row: &mut [Color<R>], bytes: RowBytes<'_>) {
        K::trace_row_prepared(self, z, row, bytes)
    }
    /// Without `#define Diffuse` every pixel is `I = Ambient`: `Scene::Ray`
    /// adds nothing to it ([`Plan::diffuse`]; `pixel` and
    /// the packets return the ambient as it is).
    fn uniform(&self) -> Option<Color<R>> {
        (!self.plan().diffuse).then(|| self.world().ambient)
    }
}

/// Which code the traversals of the trees run: AVX2 (box tests in
/// 256-bit registers, leaves' sphere tests in 8-lane ones) where the CPU
/// has it, unless the portable code is asked for (`VESARAY_ISA=portable`,
/// [`super::packet::isa`]); both give the same results. Made only by
/// [`TreeIsa::detect`], so `avx2` is set only on a CPU with AVX2.
#[derive(Debug, Clone, Copy)]
pub(super) struct TreeIsa {
    avx2: bool,
}

impl TreeIsa {
    /// The choice for this CPU and environment.
    #[inline]
    pub(super) fn detect() -> TreeIsa {
        #[cfg(target_arch = "x86_64")]
        let avx2 = super::packet::isa::chosen() != super::packet::isa::Isa::Portable
            && std::arch::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let avx2 = false;
        TreeIsa { avx2 }
    }

    /// Whether the traversals run the AVX2 code (then the CPU has AVX2).
    #[inline]
    pub(super) fn avx2(self) -> bool {
        self.avx2
    }
}

/// Takes `(t, i)` as the new closest hit if `t` is valid (`0 < t <
/// NO_INTERSECTION`) and smaller, or equal with a smaller index. `best.0`
/// is `NO_INTERSECTION` or a valid `t` (every caller starts from
/// `NO_INTERSECTION`), so `t < best.0` bounds `t` above by itself and
/// `t < NO_INTERSECTION` is needed on a tie only: written beside
/// `t > 0`, the two bounds became a classification of `t`'s bits (about
/// 20 instructions for each plane and each sphere hit).
#[inline(always)]
fn better<R: Real>(best: &mut (R, u32), t: R, i: u32) -> bool {
    debug_assert!(best.0 <= R::NO_INTERSECTION);
    if t > R::ZERO && (t < best.0 || (t == best.0 && i < best.1 && t < R::NO_INTERSECTION)) {
        *best = (t, i);
        true
    } else {
        false
    }
}

/// A reflective plane: one whose reflection rays a mirror pencil serves.
fn is_mirror<R: Real>(o: &Object<R>) -> bool {
    matches!(o.shape, Shape::Plane { .. }) && o.max_ref > 0 && o.rr > R::ZERO
}

/// The first of `pencils` that serves the ray with origin `o` and
/// direction `d`, with its candidates (out of line: most rays are served
/// by a light's first pencil, which is tested inline).
#[inline(never)]
fn wider_serving(pencils: &[Pencil], o: [f64; 3], d: [f64; 3]) -> Option<(&Pencil, [&[u32]; 2])> {
    pencils.iter().find_map(|p| Some((p, p.candidates(o, d)?)))
}

/// A ray's origin and direction in `f64`.
#[inline(always)]
fn origin_direction<R: Real>(v: &Vector<R>) -> ([f64; 3], [f64; 3]) {
    (
        [v.x.to_f64(), v.y.to_f64(), v.z.to_f64()],
        [v.dx.to_f64(), v.dy.to_f64(), v.dz.to_f64()],
    )
}

#[inline(always)]
fn same_bits<R: FastReal>(a: &Color<R>, b: &Color<R>) -> bool {
    a.r.bits() == b.r.bits() && a.g.bits() == b.g.bits() && a.b.bits() == b.b.bits()
}

#[cfg(test)]
mod tests;
