//! Packets of rays: the fast `f32` tracer over [`LANES`] neighbouring
//! pixels of a row at a time, lane by lane the same operations as the scalar
//! code (only `+ - * / sqrt`, comparisons and selects, each lane on its
//! own; no fused multiply-add, no reciprocal estimates, no horizontal
//! reductions), so every lane's bits are the scalar path's.
//!
//! `Scene::Ray` recurses only at its end (the reflection ray after all
//! lights), so the recursion becomes a loop over depths with a mask of
//! the lanes still active; the order of additions into each pixel is the
//! scalar order.

// Lane loops `for k in 0..LANES` over several arrays are what vectorises.
#![allow(clippy::needless_range_loop)]

use super::pencil::{Pencil, NOT_SERVED};
use super::tracer::{FastTracer, Primary, Route, TreeIsa};
use super::Listing;
use crate::ray::num::dot3;
use crate::ray::real::not_greater;
use crate::ray::trace::{
    blocks_within, plane_num, plane_t_lanes, sphere_oc, sphere_t_lanes, sphere_tdc2,
    sphere_tpp_tdc2, Color, Shape, Vector,
};

pub mod bytes;
pub mod isa;
mod lanes;
mod light;
use isa::Isa;
use lanes::*;
use light::*;
mod hits;
mod trees;
use hits::*;
mod rays;
use rays::*;

/// Lanes per packet. 32 measured faster than 8 and 16
/// (docs/measurements.md): with AVX2 each step is four independent
/// 8-lane operations, which keep the divider and the square root unit
/// busy while one result is awaited, and an object's values are loaded
/// once for more rays. Every row width of the five modes is a multiple.
pub const LANES: usize = 32;

type L = [f32; LANES];
type M = [bool; LANES];

impl FastTracer<f32, Listing> {
    /// The true colours of pixels `x0 .. x0 + LANES` of row `z` (lanes past
    /// `width` are traced too and ignored by the caller).
    ///
    /// On x86-64 with AVX2 (or AVX-512) the same code is compiled for
    /// 256-bit (512-bit) registers: the same IEEE operations per lane
    /// (neither implies FMA, and Rust never contracts `a*b+c`), so the same
    /// bits. Which one runs is [`isa::chosen`]: AVX2 where the CPU has it
    /// (faster than AVX-512 on this divider-bound code, see [`isa`]).
    pub fn packet(&self, x0: i32, z: i32) -> [Color<f32>; LANES] {
        match isa::chosen() {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: chosen only if the CPU supports AVX-512F.
            Isa::Avx512 => unsafe { self.packet_avx512(x0, z) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: chosen only if the CPU supports AVX2.
            Isa::Avx2 => unsafe { self.packet_avx2(x0, z) },
            _ => self.packet_generic(x0, z),
        }
    }

    /// [`packet`](Self::packet) into `colors` (its first
    /// `colors.len()` lanes), with their TGA bytes (B,G,R) and palette
    /// cells made from the lanes ([`crate::ray::raytrace::prepare_row`]'s
    /// bytes, in the same instruction set as the packet).
    pub fn packet_prepared(&self, x0: i32, z: i32, out: bytes::PacketBytes<'_>) {
        self.run_prepared(x0, z, out)
    }

    /// [`packet_prepared`](Self::packet_prepared) of the packets of a run
    /// of `out.colors.len()` pixels from column `x0` (a row: `x0` = 0),
    /// [`LANES`] at a time, the instruction set chosen once for the run.
    pub fn run_prepared(&self, x0: i32, z: i32, out: bytes::PacketBytes<'_>) {
        match isa::chosen() {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: chosen only if the CPU supports AVX-512F.
            Isa::Avx512 => unsafe { self.run_prepared_avx512(x0, z, out) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: chosen only if the CPU supports AVX2.
            Isa::Avx2 => unsafe { self.run_prepared_avx2(x0, z, out) },
            _ => self.run_prepared_generic(x0, z, out),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn run_prepared_avx512(&self, x0: i32, z: i32, out: bytes::PacketBytes<'_>) {
        self.run_prepared_generic(x0, z, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_prepared_avx2(&self, x0: i32, z: i32, out: bytes::PacketBytes<'_>) {
        self.run_prepared_generic(x0, z, out)
    }

    #[inline(always)]
    fn run_prepared_generic(&self, x0: i32, z: i32, out: bytes::PacketBytes<'_>) {
        let bytes::PacketBytes {
            indexer,
            colors,
            tga,
            cells,
        } = out;
        let no_neg_zero = self.never_negative_zero();
        for (k, ((colors, tga), cells)) in colors
            .chunks_mut(LANES)
            .zip(tga.chunks_mut(3 * LANES))
            .zip(cells.chunks_mut(LANES))
            .enumerate()
        {
            let out = bytes::PacketBytes {
                indexer,
                colors,
                tga,
                cells,
            };
            bytes::prepare_lanes(
                &self.packet_lanes(x0 + (k * LANES) as i32, z, no_neg_zero),
                out,
            );
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn packet_avx512(&self, x0: i32, z: i32) -> [Color<f32>; LANES] {
        self.packet_generic(x0, z)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn packet_avx2(&self, x0: i32, z: i32) -> [Color<f32>; LANES] {
        self.packet_generic(x0, z)
    }

    #[inline(always)]
    fn packet_generic(&self, x0: i32, z: i32) -> [Color<f32>; LANES] {
        let out = self.packet_lanes(x0, z, self.never_negative_zero());
        let mut colors = [Color::default(); LANES];
        for (k, c) in colors.iter_mut().enumerate() {
            *c = Color::new(out[0][k], out[1][k], out[2][k]);
        }
        colors
    }

    /// Whether no channel of a pixel is ever `-0`: true when the
    /// ambient's channels are not, for a sum is `-0` only when both terms
    /// are, and each channel starts at the ambient's and only ever has
    /// values added to it.
    fn never_negative_zero(&self) -> bool {
        let a = self.world().ambient;
        [a.r, a.g, a.b]
            .iter()
            .all(|c| c.to_bits() != (-0.0f32).to_bits())
    }

    /// The packet's colours, channel by channel (R, G, B lanes);
    /// `no_neg_zero`: [`Self::never_negative_zero`].
    #[inline(always)]
    fn packet_lanes(&self, x0: i32, z: i32, no_neg_zero: bool) -> [L; 3] {
        let world = self.world();
        let plan = *self.plan();
        if !plan.diffuse {
            return [
                splat(world.ambient.r),
                splat(world.ambient.g),
                splat(world.ambient.b),
            ];
        }
        // The pixels' colours, channel by channel (lanes), turned into
        // `Color`s once at the end.
        let mut out = [
            splat(world.ambient.r),
            splat(world.ambient.g),
            splat(world.ambient.b),
        ];
        let mut v = self.primary_rays(x0, z);
        let mut f = splat(1.0);
        let mut active = [true; LANES];
        let mut n = 0i32;
        let objects = &world.objects;
        let offset = splat(0.01f32);
        let candidates = self.tiles.as_ref().and_then(|t| t.candidates(x0, z, LANES));
        // Per lane, the object the rays of this depth leave (reflection
        // rays: its mirror pencil, if any, may serve them).
        let mut from = [u32::MAX; LANES];
        // `V.Length()` of this depth's rays when already computed: a
        // reflection ray `V = W^0.01` keeps `W`'s direction, whose length
        // `W^0.01` computed; `V^t` would compute it again.
        let mut v_len: Option<L> = None;
        loop {
            let (t, hit) = self.hits_at_depth(n, &v, candidates, &active, &from);
            from = hit;
            let mut any = false;
            for k in 0..LANES {
                active[k] &= hit[k] != u32::MAX;
            }
            for k in 0..LANES {
                any |= active[k];
            }
            if !any {
                break;
            }
            // Gather the hit objects' values (lane 0's object, or the
            // first active one, for inactive lanes: any valid values).
            let first = (0..LANES)
                .find(|&k| active[k])
                .map_or(0, |k| hit[k] as usize);
            // Most packets hit one object in every active lane: its values
            // are spread over the lanes at once.
            let uniform = (0..LANES).all(|k| !active[k] || hit[k] as usize == first);
            let mut o = ObjLanes::splat(&objects[first]);
            if !uniform {
                o.gather_others(objects, &hit, &active, first);
            }
            let p = match v_len {
                Some(len) => v.advance_by(t, len),
                None => v.advance(t),
            };
            let un = normal_lanes(&objects[first], uniform, &o, &p);
            let mut specular = [false; LANES];
            for k in 0..LANES {
                // Not in lanes that hit nothing: their colours are not
                // used, and their values (NaN) would defeat `dark_lanes`
                // and call `pow`.
                specular[k] = plan.specular & (n == 0) & (o.rs[k] > 0.0) & active[k];
            }
            let fr = [mul(f, o.color[0]), mul(f, o.color[1]), mul(f, o.color[2])];
            // Spelled out: `fr.map(..)` was sometimes left a call.
            let fr = [mul(o.rd, fr[0]), mul(o.rd, fr[1]), mul(o.rd, fr[2])];
            let neg_v = Rays {
                dx: map1(v.dx, |x| -x),
                dy: map1(v.dy, |x| -x),
                dz: map1(v.dz, |x| -x),
                ..v
            };
            for light_index in 0..world.lights.len() {
                let surface = Surface {
                    p: &p,
                    un: &un,
                    neg_v: &neg_v,
                    o: &o,
                    fr: &fr,
                    f: &f,
                    specular: &specular,
                    active: &active,
                };
                self.light_lanes(light_index, &surface, &mut out, no_neg_zero);
            }
            if !plan.reflections {
                break;
            }
            let mut next = [false; LANES];
            let mut any_next = false;
            for k in 0..LANES {
                next[k] = active[k] & (n < o.max_ref[k]) & (o.rr[k] > 0.0);
                any_next |= next[k];
            }
            if !any_next {
                break;
            }
            let uw = reflected_lanes(&v, &un);
            let uw_len = uw.length();
            v = uw.advance_by(offset, uw_len);
            v_len = Some(uw_len);
            f = mul(f, o.rr);
            active = next;
            n += 1;
        }
        out
    }

    /// The primary rays of the packet at `x0 .. x0 + LANES` of row `z`:
    /// `!Vector(Camera, X-CamX, 0-CamY, Z-CamZ)`.
    #[inline(always)]
    fn primary_rays(&self, x0: i32, z: i32) -> Rays {
        let [cx, cy, cz] = self.world().camera;
        let mut dx = [0.0; LANES];
        for (k, d) in dx.iter_mut().enumerate() {
            *d = (x0 + k as i32) as f32 - cx;
        }
        Rays {
            x: splat(cx),
            y: splat(cy),
            z: splat(cz),
            dx,
            dy: splat(0.0 - cy),
            dz: splat(z as f32 - cz),
        }
        .unit()
    }

    /// `ClosestIntersect` of the rays `v` of depth `n` (the primary rays
    /// from hoisted values and the blocks' lists), in the lanes `active`,
    /// each leaving object `from[k]`.
    #[inline(always)]
    fn hits_at_depth(
        &self,
        n: i32,
        v: &Rays,
        candidates: Option<[&[u32]; 2]>,
        active: &M,
        from: &[u32; LANES],
    ) -> (L, [u32; LANES]) {
        if n == 0 && !self.primary.is_empty() {
            match candidates {
                Some([block, wide]) => {
                    let (mut t, mut hit) = self.primary_lanes(v, block.iter().map(|&i| i as usize));
                    if !wide.is_empty() {
                        // The better of the two lists' closest hits.
                        let (tw, hw) = self.primary_lanes(v, wide.iter().map(|&i| i as usize));
                        for k in 0..LANES {
                            if hw[k] != u32::MAX
                                && (tw[k] < t[k] || (tw[k] == t[k] && hw[k] < hit[k]))
                            {
                                (t[k], hit[k]) = (tw[k], hw[k]);
                            }
                        }
                    }
                    (t, hit)
                }
                None => self.primary_lanes(v, 0..self.primary.len()),
            }
        } else {
            self.closest_lanes(v, active, from)
        }
    }

    /// `ClosestIntersect` of a packet of primary rays from hoisted values, over
    /// `candidates` (indices in declaration order, holding every object
    /// that can give a valid `t`).
    #[inline(always)]
    fn primary_lanes(
        &self,
        v: &Rays,
        candidates: impl Iterator<Item = usize>,
    ) -> (L, [u32; LANES]) {
        let mut tmin = splat(f32::INFINITY);
        let mut hit = [u32::MAX; LANES];
        for i in candidates {
            let t = match self.primary[i] {
                Primary::Sphere { oc, oc2, r2 } => {
                    let tpp = dot3(splat3(oc), v.direction());
                    sphere_t(tpp, sphere_tdc2(tpp, splat(oc2), splat(r2)), &EVERY_LANE)
                }
                Primary::Plane { normal, num } => {
                    plane_t(splat(num), dot3(splat3(normal), v.direction()), &EVERY_LANE)
                }
            };
            if let Some(t) = t {
                closer(&t, &mut tmin, &mut hit, i as u32);
            }
        }
        (tmin, hit)
    }

    /// `ClosestIntersect` of a packet of rays over all objects (with a
    /// BVH lane by lane, each ray leaving object `from[k]`).
    #[inline(always)]
    fn closest_lanes(&self, v: &Rays, active: &M, from: &[u32; LANES]) -> (L, [u32; LANES]) {
        let mut tmin = splat(f32::INFINITY);
        let mut hit = [u32::MAX; LANES];
        if self.all.accelerated() {
            return self.closest_lanes_trees(v, active, from);
        }
        for (i, shape) in &self.all.linear {
            // Inactive lanes' hits are not used.
            if let Some(t) = shape_t(shape, v, active) {
                closer(&t, &mut tmin, &mut hit, *i);
            }
        }
        (tmin, hit)
    }

    /// The shadow test of a packet of shadow rays (lanes in `need` only).
    #[inline(always)]
    fn any_hit_lanes(&self, light: usize, v: &Rays, dist: &L, need: &M) -> M {
        let mut blocked = [false; LANES];
        if self.casters.accelerated() {
            return self.any_hit_lanes_trees(light, v, dist, need);
        }
        for (_, shape) in &self.casters.linear {
            // Lanes not in `need` are not used.
            let Some(t) = shape_t(shape, v, need) else {
                continue;
            };
            for k in 0..LANES {
                blocked[k] |= blocks_within(t[k], dist[k]);
            }
            let mut all = true;
            for k in 0..LANES {
                all &= blocked[k] | !need[k];
            }
            if all {
                break;
            }
        }
        blocked
    }
}

/// `(Col)pow((double)x, 20.0)` of the lanes of `x` in `lit`, 0 in the
/// others: the call-free power ([`super::pow20_call_free`]) of every lane
/// at once, in vector registers, and `pow` called only for the lanes of
/// `lit` where that power is not safe (the same bits as
/// [`super::FastReal::pow20_fast`] lane by lane, which ran the products
/// in scalar registers and branched per lane).
#[inline(always)]
fn pow20_lanes(x: &L, lit: &M) -> L {
    let mut pw = [0.0f32; LANES];
    let mut call = [false; LANES];
    for k in 0..LANES {
        let (r, safe) = super::pow20_call_free(x[k]);
        pw[k] = if lit[k] & safe { r } else { 0.0 };
        call[k] = lit[k] & !safe;
    }
    if call.iter().any(|&c| c) {
        pow20_called(x, &call, &mut pw);
    }
    pw
}

/// `pw[k] = (Col)pow((double)x[k], 20.0)` for the lanes in `call`: rare
/// (powers next to a rounding boundary), so out of line, which keeps the
/// packet code small enough for the compiler to inline what it calls.
#[cold]
#[inline(never)]
fn pow20_called(x: &L, call: &M, pw: &mut L) {
    for k in 0..LANES {
        if call[k] {
            pw[k] = crate::ray::real::Real::pow20(x[k]);
        }
    }
}

/// The square of the bound [`dark_lanes`] proves `Spec` under:
/// `0.004^2`.
const DARK_SPEC2: f32 = 0.004 * 0.004;

/// `true` when no lane of `specular` can reach `POW20_ZERO_BELOW`
/// (0.005) in `Spec = !Ur * -V` (`neg_v`), shown without dividing.
///
/// Per lane, with `r = Ur`, `w = -V` as computed, `d = r*w` and `q =
/// r*r`, `vv = w*w` (rounded), a lane is dark when `1e-30 <= q <= 1e30`,
/// `vv <= 4` and `d <= 0` or `d*d < 0.004^2 * q`. Then `|w| < 2.001`
/// and every value below is finite; `!Ur = r/|r|` within `6u` per
/// component (`u = 2^-24`), so `Spec` is within `2e-6` of `T = r*w/|r|`
/// (three products and two sums of terms whose magnitudes add up to at
/// most `|w|`; underflow adds at most `2^-149` each, nothing next to `|r| >=
/// 1e-15`). `d` is `r*w` within `3u*|r|*|w|`, so `d <= 0` gives `T <=
/// 1e-6`, and `d*d < 0.004^2*q` gives `d < 0.004*|r|*(1+4u)` (if `d*d`
/// underflows, `d < 1e-19`: `T < 1e-4`), so `T < 0.00401`. Either way
/// `Spec < 0.0041 < 0.005`: `max(0,Spec)` is not lit and the power is 0.
/// A NaN anywhere fails a comparison: such lanes are not dark.
#[inline(always)]
fn dark_lanes(ur: &Rays, neg_v: &Rays, specular: &M) -> bool {
    let d = ur.dot(neg_v);
    let q = ur.dot(ur);
    let vv = neg_v.dot(neg_v);
    let mut may_light = false;
    for k in 0..LANES {
        let dark = (q[k] >= 1e-30)
            & (q[k] <= 1e30)
            & (vv[k] <= 4.0)
            & ((d[k] <= 0.0) | (d[k] * d[k] < DARK_SPEC2 * q[k]));
        may_light |= specular[k] & !dark;
    }
    !may_light
}

#[cfg(test)]
mod tests;
