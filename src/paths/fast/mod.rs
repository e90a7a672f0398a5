//! Holds: the fast path (analysis, BVH, tiles, pencils, packets, rows ahead, memory budget).
//! May use: [`crate::ray`] (the operations it reproduces), [`crate::scene`], [`crate::paths::robust`] (its kernel).
//!
//! The fast path: the same floating-point operations as the faithful port
//! ([`crate::ray::trace`]), organised for speed, and byte-identical to it.
//!
//! ## Where each expression of the listing is written
//!
//! Each is written once, generic over [`crate::ray::num::Num`] (one ray:
//! `f32`, `f64`, the cost model's counting type; lanes: `[f32; N]`,
//! `[f64; N]`, the AVX register type of `wide`), and called by the plain
//! port, the one-ray fast tracer and the packets. Where a second form
//! stays for speed, the one definition's doc says why and a test pins the
//! two forms to each other.
//!
//! | Listing | Written in | Pinned by |
//! |---|---|---|
//! | `Sphere::Intersect` (`OC`, `tpp`, `tdc2`) | [`crate::ray::trace::sphere_oc`], [`crate::ray::trace::sphere_tpp_tdc2`], [`crate::ray::trace::sphere_tdc2`] | fixtures (`tests/fixtures.rs`), `tests/fast_path.rs`, `ray::trace::tests` |
//! | its end (`tdc2 > 0`, `min`, `t > 0`) | [`crate::ray::trace::sphere_t`] (one ray, branches) and [`crate::ray::trace::sphere_t_lanes`] (lanes, selects) | `sphere_and_plane_ends_agree`, `avx_lanes_are_the_one_ray_forms`, `skipped_sphere_and_plane_tests_are_misses` |
//! | `Plane::Intersect` (`Denom`, numerator) | [`crate::ray::trace::plane_num`], [`crate::ray::num::dot3`] | as `Sphere::Intersect` |
//! | its end (`Denom == 0`, `t > 0`) | [`crate::ray::trace::plane_t`] and [`crate::ray::trace::plane_t_lanes`] | as the sphere's end |
//! | the shadow test `blocker == None \|\| tshadow > Dist` as an any-hit test | [`crate::ray::trace::blocks_within`] | `sphere_and_plane_ends_agree`, `avx_lanes_are_the_one_ray_forms` |
//! | `US`, the diffuse and specular terms, `UR`, `Spec`, `UW` (one ray) | [`crate::ray::trace::towards_light`], [`crate::ray::trace::diffuse_term`], [`crate::ray::trace::highlight`], [`crate::ray::trace::specular_term`], [`crate::ray::trace::reflected`] | fixtures; the packets' lane forms (`packet::light`, not yet generic) by `packets_equal_the_listing_on_figure1`, `packets_equal_the_listing_on_edge_scenes` |
//! | `pow(max(0,Spec),20)` | [`crate::ray::real::Real::pow20`]; call-free [`pow20_call_free`] | `pow20_fast_is_pow20`, `pow20_lanes_is_pow20_lane_by_lane` |
//! | the pencil cell (the fast path's own) | [`pencil::Pencil::candidates`] (branches), [`pencil::Pencil::cell`] (selects), `Pencil::cells_avx2` | `cells_of_rays_in_lanes_are_the_branching_cells` |
//!
//! The routes of secondary rays are written once too, in `tracer::routes`:
//! the shadow router (the light's first pencil, its wider pencil, the
//! trees) and the mirror router (the mirror pencil, the trees), taken by
//! the one-ray tracer and by each lane of the packets.
//!
//! What makes it fast, and why each step keeps every bit:
//!
//! - [`rows::pipelined`] traces blocks of rows ahead on all cores (worker
//!   threads and the driver itself) and hands them to the `RayTrace`
//!   driver in raster order; the palette, the screen writes and the TGA
//!   rows stay sequential.
//! - [`analysis::Plan`] removes work a scene cannot use: without
//!   `#define Diffuse` a pixel is the ambient; shadow rays are traced only
//!   when the light's contribution (diffuse plus specular, computed before
//!   the test, as they do not depend on it) would change the pixel; the
//!   `pow` of the specular term is skipped where its result rounds to 0.
//! - Shadow rays are any-hit tests against the shadow casters only: the
//!   listing's test `blocker == None || tshadow > Dist`, with `tshadow`
//!   the closest caster, is false exactly when some caster has a valid `t`
//!   with `!(t > Dist)`, so the search stops at the first such caster.
//! - Primary rays start at the camera: per object, `OC`, `OC*OC`, `R*R`
//!   and a plane's numerator are the same bits for every pixel and are
//!   computed once ([`tracer`]).
//! - [`packet`]: in `f32`, 32 neighbouring pixels of a row go through the
//!   light model together, lane by lane the same IEEE operations (no FMA,
//!   no estimates), compiled for AVX2 where the CPU has it (AVX-512 on request,
//!   [`packet::isa`]); the TGA bytes and palette cells are made from the
//!   lanes by the thread that traced them;
//!   with a BVH, each lane's rays go through the tree and the pencils on
//!   their own.
//! - [`bvh::Bvh`] culls spheres of many-object scenes with boxes inflated
//!   by a bound on the rounding error of the listing's sphere test, so it
//!   never culls a sphere the listing would hit; leaves run the listing's
//!   test and the result is the smallest valid `t`, ties going to the first
//!   declared object, as `Scene::ClosestIntersect` gives. Planes are
//!   unbounded and tested linearly. A leaf's spheres are tested together,
//!   lane by lane the listing's operations.
//! - [`tiles::Tiles`] lists, per block of pixels (a packet wide, 8 rows
//!   high), the objects its primary rays can hit (the same rounding bound,
//!   turned into a pixel rectangle per sphere); a primary ray tests only
//!   those.
//! - [`pencil::Pencil`] does the same for rays whose lines pass near one
//!   point: shadow rays (through their light) and reflections off a plane
//!   (through the camera's mirror image), with directions as cells of a
//!   cube around the point. A ray is served only after its own line,
//!   origin and direction are measured to be within the pencil's bounds;
//!   other rays go through the BVH.
//! - [`outliers`] keeps a far or huge sphere from stretching the bounds
//!   of the trees and the pencils over the whole scene: the bulk of the
//!   spheres gets a tree of its own, the outliers further trees or, when
//!   few, a test each; a pencil's reach covers the bulk only.
//! - [`budget::MemoryBudget`] holds the pencils' and the blocks' lists to
//!   `O(objects + pixels)` bytes: a pencil that does not fit is not built
//!   (the BVH serves its rays), objects that do not fit in the blocks'
//!   lists are tested by every primary ray; both ways give the same hits,
//!   the first declared object winning ties.
//!
//! The same machinery, generic over [`Real`] and a [`Kernel`], runs the
//! `f64` reference (the [`Listing`] kernel on `f64`) and the robust `f32` path
//! ([`crate::paths::robust::Robust`] kernel).

pub mod analysis;
pub mod budget;
pub mod bvh;
pub mod cells;
pub mod outliers;
pub mod packet;
pub mod pencil;
pub mod rows;
pub mod tiles;
pub mod tracer;
#[cfg(target_arch = "x86_64")]
mod wide;

pub use tracer::FastTracer;

use crate::ray::raytrace::{Prepare, RowBytes};
use crate::ray::real::Real;
use crate::ray::trace::{sphere_intersect, Color, Shape, Vector};

/// What the fast path needs to know about a float type beyond [`Real`].
pub trait FastReal: Real {
    /// The unit roundoff `u` (half an ulp of 1): `2^-24` or `2^-53`.
    const UNIT_ROUNDOFF: f64;
    /// Below this value of `max(0,Spec)`, `(Col)pow((double)x, 20.0)` is
    /// `+0` in this type (the power underflows), so the call can be
    /// skipped. Chosen with a wide margin: `0.005^20` is `9.5e-47`, far
    /// under half the smallest `f32` subnormal (`7e-46`); `1e-17^20` is
    /// `1e-340`, under half the smallest `f64` subnormal.
    const POW20_ZERO_BELOW: Self;
    /// The bit pattern, for "adds nothing" tests.
    fn bits(self) -> u64;
    /// [`Real::pow20`], the same bits, possibly by a faster route.
    #[inline(always)]
    fn pow20_fast(self) -> Self {
        self.pow20()
    }
    /// How many pixels of a row the listing's fast tracer traces together:
    /// 1, or (`f32`) a packet's [`packet::LANES`].
    const FAITHFUL_ROW_LANES: usize = 1;
    /// A row of the listing's fast tracer: pixel by pixel, or a packet at a
    /// time ([`packet`]), as [`FastReal::FAITHFUL_ROW_LANES`] says.
    fn trace_row_listing(tracer: &FastTracer<Self, Listing>, z: i32, row: &mut [Color<Self>]) {
        for (x, c) in row.iter_mut().enumerate() {
            *c = tracer.pixel(x as i32, z);
        }
    }
    /// [`FastReal::trace_row_listing`] with the row's bytes.
    fn trace_row_listing_prepared(
        tracer: &FastTracer<Self, Listing>,
        z: i32,
        row: &mut [Color<Self>],
        bytes: RowBytes<'_>,
    ) {
        Self::trace_row_listing(tracer, z, row);
        bytes.fill(row);
    }
}

impl FastReal for f32 {
    const UNIT_ROUNDOFF: f64 = 1.0 / 16_777_216.0;
    const POW20_ZERO_BELOW: Self = 0.005;
    #[inline(always)]
    fn bits(self) -> u64 {
        self.to_bits() as u64
    }
    /// `(Col)pow((double)x, 20.0)` without the call where that is safe
    /// ([`pow20_call_free`]).
    #[inline(always)]
    fn pow20_fast(self) -> Self {
        match pow20_call_free(self) {
            (r, true) => r,
            _ => self.pow20(),
        }
    }
    /// With a BVH too: its hits are found lane by lane, but the light
    /// model in lanes costs less CPU than pixel by pixel
    /// (docs/measurements.md).
    const FAITHFUL_ROW_LANES: usize = packet::LANES;
    fn trace_row_listing(tracer: &FastTracer<f32, Listing>, z: i32, row: &mut [Color<f32>]) {
        for (k, chunk) in row.chunks_mut(packet::LANES).enumerate() {
            let colors = tracer.packet((k * packet::LANES) as i32, z);
            chunk.copy_from_slice(&colors[..chunk.len()]);
        }
    }
    /// In colour mode the bytes are made from each packet's lanes.
    fn trace_row_listing_prepared(
        tracer: &FastTracer<f32, Listing>,
        z: i32,
        row: &mut [Color<f32>],
        bytes: RowBytes<'_>,
    ) {
        let RowBytes {
            prepare: Prepare::Color(indexer),
            tga,
            cells,
        } = bytes
        else {
            Self::trace_row_listing(tracer, z, row);
            bytes.fill(row);
            return;
        };
        let out = packet::bytes::PacketBytes {
            indexer,
            colors: row,
            tga,
            cells,
        };
        tracer.run_prepared(0, z, out);
    }
}

/// `(Col)pow((double)x, 20.0)` without the call where that is safe:
/// `y = ((x²)²·x)²)²` in `double` is `x^20` within a relative `19.1u`
/// (`u = 2^-53`, one rounding per multiplication, 19 in all counted
/// with their powers), glibc's `pow` within 0.52 ulp, so the two are
/// less than `2^-47` apart relatively. When no rounding boundary of
/// `float` (a midpoint between neighbours, exact in `double`) lies
/// within `2^-40·y` of `y`, and `2^-150 <= y < FLT_MAX`, both round to
/// the same `float`; otherwise (and for NaN, 0, overflow) `pow` itself
/// must be called.
///
/// Returns `(float)y` and whether it is `pow`'s, without branches, so
/// that a packet's lanes compute it in vector registers.
///
/// The results may be subnormal `float`s (`0.005 <= x < 0.0127`, the
/// dimmest highlights): `y >= 2^-150`, half the least `float`, keeps `y`, the
/// products before it and the true `x^20` far above `double`'s
/// subnormals, so the relative bounds above hold; rounding to a
/// subnormal `float` is still to the nearer of two neighbours, the
/// midpoint between them the boundary (exact in `double`: both are
/// multiples of `2^-149`). Where `(float)y` is 0 its lower neighbour's
/// bit pattern wraps to a NaN, which fails that comparison; instead
/// `y + 2^-40·y < 2^-150` (half the least `float`) gives +0: had the true
/// `x^20` been at least `2^-150`, every product would be a normal
/// `double` and `y` within `2^-47` of it, so it is under `2^-150` by
/// more than `pow`'s error, and `pow`'s result rounds to +0 as `y` does
/// (`x^20` is never negative; NaN fails every comparison).
#[inline(always)]
pub fn pow20_call_free(x: f32) -> (f32, bool) {
    let x = x as f64;
    let x2 = x * x;
    let x4 = x2 * x2;
    let x5 = x4 * x;
    let x10 = x5 * x5;
    let y = x10 * x10;
    let r = y as f32;
    let bits = r.to_bits();
    let below = (r as f64 + f32::from_bits(bits.wrapping_sub(1)) as f64) * 0.5;
    let above = (r as f64 + f32::from_bits(bits.wrapping_add(1)) as f64) * 0.5;
    let margin = y * (1.0 / 1_099_511_627_776.0);
    let least = f32::from_bits(1) as f64;
    let rounded =
        (y >= 0.5 * least) & (y < f32::MAX as f64) & (y - margin > below) & (y + margin < above);
    let zero = y + margin < 0.5 * least;
    (r, rounded | zero)
}

impl FastReal for f64 {
    const UNIT_ROUNDOFF: f64 = 1.0 / 9_007_199_254_740_992.0;
    const POW20_ZERO_BELOW: Self = 1e-17;
    #[inline(always)]
    fn bits(self) -> u64 {
        self.to_bits()
    }
}

/// The ray/object arithmetic a tracer uses: the listing's ([`Listing`])
/// or an improved one ([`crate::paths::robust::Robust`]).
pub trait Kernel<R: FastReal>: Send + Sync + Sized + 'static {
    /// `true` when [`Kernel::sphere`] is the listing's `Sphere::Intersect`,
    /// so that the per-sphere values of primary rays may be hoisted.
    const LISTING_SPHERE: bool;
    /// The `t` of the hit of ray `v` with a sphere, or `NO_INTERSECTION`.
    fn sphere(center: [R; 3], radius: R, v: &Vector<R>) -> R;
    /// The hit point `V^t` on `shape` (the listing: `v.advance(t)`).
    fn hit_point(shape: &Shape<R>, v: &Vector<R>, t: R) -> Vector<R>;
    /// A secondary ray (shadow or reflection) whose direction `dir` has its
    /// origin at the hit point `p` of `shape`, with unit normal `un`
    /// (the listing: `dir ^ 0.01`).
    fn spawn(shape: &Shape<R>, un: &Vector<R>, dir: Vector<R>) -> Vector<R>;
    /// How many pixels of a row [`Kernel::trace_row`] traces together.
    const ROW_LANES: usize = 1;
    /// Row `z` of `tracer` (one colour per column): pixel by pixel unless
    /// the kernel has a faster form with the same bits.
    fn trace_row(tracer: &FastTracer<R, Self>, z: i32, row: &mut [Color<R>]) {
        for (x, c) in row.iter_mut().enumerate() {
            *c = tracer.pixel(x as i32, z);
        }
    }
    /// [`Kernel::trace_row`] with the row's bytes.
    fn trace_row_prepared(
        tracer: &FastTracer<R, Self>,
        z: i32,
        row: &mut [Color<R>],
        bytes: RowBytes<'_>,
    ) {
        Self::trace_row(tracer, z, row);
        bytes.fill(row);
    }
}

/// The listing's arithmetic: `Sphere::Intersect`, `V^t`, and the `^0.01`
/// offset of shadow and reflection rays.
#[derive(Debug, Clone, Copy, Default)]
pub struct Listing;

impl<R: FastReal> Kernel<R> for Listing {
    const LISTING_SPHERE: bool = true;
    #[inline(always)]
    fn sphere(center: [R; 3], radius: R, v: &Vector<R>) -> R {
        sphere_intersect(center, radius, v)
    }
    #[inline(always)]
    fn hit_point(_shape: &Shape<R>, v: &Vector<R>, t: R) -> Vector<R> {
        v.advance(t)
    }
    #[inline(always)]
    fn spawn(_shape: &Shape<R>, _un: &Vector<R>, dir: Vector<R>) -> Vector<R> {
        dir.advance(R::from_f64(0.01))
    }
    const ROW_LANES: usize = R::FAITHFUL_ROW_LANES;
    fn trace_row(tracer: &FastTracer<R, Self>, z: i32, row: &mut [Color<R>]) {
        R::trace_row_listing(tracer, z, row)
    }
    fn trace_row_prepared(
        tracer: &FastTracer<R, Self>,
        z: i32,
        row: &mut [Color<R>],
        bytes: RowBytes<'_>,
    ) {
        R::trace_row_listing_prepared(tracer, z, row, bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Arguments of the highlight's power at its edges: zeros of both
    /// signs, 1, NaN, infinity, huge ones, the threshold and the end of
    /// the subnormal powers.
    pub(super) const POW20_EDGES: [f32; 9] = [
        0.0,
        -0.0,
        1.0,
        f32::NAN,
        f32::INFINITY,
        1e10,
        88.0,
        0.005,
        0.0127,
    ];

    /// The call-free `pow(x, 20)` of `f32` gives `pow`'s bits: on a dense
    /// grid of the arguments that occur (`max(0,Spec)` from the threshold
    /// up to past 1), every `float` near 1, and random bit patterns.
    #[test]
    fn pow20_fast_is_pow20() {
        let check = |x: f32| {
            assert_eq!(x.pow20_fast().to_bits(), x.pow20().to_bits(), "{x:e}");
        };
        let mut x = 0.004f32;
        while x < 1.5 {
            check(x);
            x = f32::from_bits(x.to_bits() + 7);
        }
        for b in 0x3f70_0000u32..0x3f80_0100 {
            check(f32::from_bits(b));
        }
        let mut rng = crate::test_rng::XorShift(0x2545_f491_4f6c_dd1d);
        for _ in 0..2_000_000 {
            check(f32::from_bits(rng.next_u64() as u32));
        }
        for v in POW20_EDGES {
            check(v);
        }
    }
    /// The dimmest highlights (`0.005 <= max(0,Spec) < 0.0127`, whose
    /// powers are subnormal `float`s or +0) are powered without calling
    /// `pow` too (nearly all: only arguments whose power lies next to a
    /// rounding boundary call it), with `pow`'s bits (also
    /// `pow20_fast_is_pow20`).
    #[test]
    fn subnormal_powers_are_call_free() {
        let (mut free, mut all) = (0u32, 0u32);
        let mut x = 0.005f32;
        while x < 0.01269 {
            let (r, safe) = pow20_call_free(x);
            assert!(r < f32::MIN_POSITIVE, "{x:e}");
            if safe {
                assert_eq!(r.to_bits(), x.pow20().to_bits(), "{x:e}");
                free += 1;
            }
            all += 1;
            x = f32::from_bits(x.to_bits() + 1);
        }
        assert!(free as f64 >= 0.99 * all as f64, "{free} of {all}");
    }
}
