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
use super::tracer::{FastTracer, Primary, TreeIsa};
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
use isa::Isa;
use lanes::*;

/// Lanes per packet. 32 measured faster than 8 and 16 (whole process,
/// CPU time: Figure 1 17.7 ms with 8 lanes, 14.1 with 16, 12.2 with 32;
/// many-16 28.5, 23.1, 17.2): with AVX2 each step is four independent
/// 8-lane operations, which keep the divider and the square root unit
/// busy while one result is awaited, and an object's values are loaded
/// once for more rays. Every row width of the five modes is a multiple.
pub const LANES: usize = 32;

type L = [f32; LANES];
type M = [bool; LANES];

/// [`LANES`] `Vector`s, component by component.
#[derive(Clone, Copy)]
struct Rays {
    x: L,
    y: L,
    z: L,
    dx: L,
    dy: L,
    dz: L,
}

impl Rays {
    /// The origins `X, Y, Z`.
    #[inline(always)]
    fn origin(&self) -> [L; 3] {
        [self.x, self.y, self.z]
    }
    /// The directions `dX, dY, dZ`.
    #[inline(always)]
    fn direction(&self) -> [L; 3] {
        [self.dx, self.dy, self.dz]
    }
    /// `Vector::Length`.
    #[inline(always)]
    fn length(&self) -> L {
        map1(
            add(
                add(mul(self.dx, self.dx), mul(self.dy, self.dy)),
                mul(self.dz, self.dz),
            ),
            f32::sqrt,
        )
    }
    /// `!V`.
    #[inline(always)]
    fn unit(&self) -> Rays {
        let n = self.length();
        Rays {
            dx: div(self.dx, n),
            dy: div(self.dy, n),
            dz: div(self.dz, n),
            ..*self
        }
    }
    /// `V^f`.
    #[inline(always)]
    fn advance(&self, f: L) -> Rays {
        self.advance_by(f, self.length())
    }
    /// `V^f` where `n` is `V.Length()`, already computed (the same
    /// operations on the same values: the same bits).
    #[inline(always)]
    fn advance_by(&self, f: L, n: L) -> Rays {
        Rays {
            x: add(self.x, div(mul(f, self.dx), n)),
            y: add(self.y, div(mul(f, self.dy), n)),
            z: add(self.z, div(mul(f, self.dz), n)),
            ..*self
        }
    }
    /// `V*W`.
    #[inline(always)]
    fn dot(&self, w: &Rays) -> L {
        add(
            add(mul(self.dx, w.dx), mul(self.dy, w.dy)),
            mul(self.dz, w.dz),
        )
    }
    /// `V*f` (direction scaled by `f`: `f*dX`).
    #[inline(always)]
    fn scale(&self, f: L) -> Rays {
        Rays {
            dx: mul(f, self.dx),
            dy: mul(f, self.dy),
            dz: mul(f, self.dz),
            ..*self
        }
    }
    #[inline(always)]
    fn lane(&self, k: usize) -> Vector<f32> {
        Vector::new(
            self.x[k], self.y[k], self.z[k], self.dx[k], self.dy[k], self.dz[k],
        )
    }
}

/// An object's values gathered per lane.
#[derive(Clone, Copy, Default)]
struct ObjLanes {
    sphere: M,
    /// Sphere centre, or plane `A, B, C`.
    a: [L; 3],
    color: [L; 3],
    rd: L,
    rs: L,
    rr: L,
    max_ref: [i32; LANES],
}

impl ObjLanes {
    /// The values of `obj` in every lane.
    #[inline(always)]
    fn splat(obj: &crate::ray::trace::Object<f32>) -> ObjLanes {
        let (sphere, a) = shape_values(obj);
        ObjLanes {
            sphere: [sphere; LANES],
            a: [splat(a[0]), splat(a[1]), splat(a[2])],
            color: [splat(obj.color.r), splat(obj.color.g), splat(obj.color.b)],
            rd: splat(obj.rd),
            rs: splat(obj.rs),
            rr: splat(obj.rr),
            max_ref: [obj.max_ref; LANES],
        }
    }

    /// Over `self` holding object `first`'s values in every lane: per
    /// lane, the values of object `hit[k]` where `active[k]`, `first`'s
    /// elsewhere. Only the lanes of other objects are written, one by one
    /// (a mask of the lanes of `first` says which): in the packets that
    /// hit several objects, most lanes still hit the first one's
    /// (many-1024's packet kernel 34.3M -> 31.5M instructions, where
    /// every lane was written; spreading each other object's values with
    /// selects over all lanes measured slower at every threshold tried).
    #[inline(always)]
    fn gather_others(
        &mut self,
        objects: &[crate::ray::trace::Object<f32>],
        hit: &[u32; LANES],
        active: &M,
        first: usize,
    ) {
        let mut idx = [0u32; LANES];
        for k in 0..LANES {
            idx[k] = if active[k] { hit[k] } else { first as u32 };
        }
        let mut others = !lanes_where(&idx, first as u32);
        while others != 0 {
            let k = others.trailing_zeros() as usize;
            others &= others - 1;
            self.set_lane(&objects[idx[k] as usize], k);
        }
    }

    /// `obj`'s values in lane `k`.
    #[inline(always)]
    fn set_lane(&mut self, obj: &crate::ray::trace::Object<f32>, k: usize) {
        let (sphere, a) = shape_values(obj);
        self.sphere[k] = sphere;
        for c in 0..3 {
            self.a[c][k] = a[c];
        }
        self.color[0][k] = obj.color.r;
        self.color[1][k] = obj.color.g;
        self.color[2][k] = obj.color.b;
        self.rd[k] = obj.rd;
        self.rs[k] = obj.rs;
        self.rr[k] = obj.rr;
        self.max_ref[k] = obj.max_ref;
    }
}

/// Whether `obj` is a sphere, and its centre (a sphere) or its normal
/// `A, B, C` (a plane): the shape's values [`ObjLanes`] holds.
#[inline(always)]
fn shape_values(obj: &crate::ray::trace::Object<f32>) -> (bool, [f32; 3]) {
    match obj.shape {
        Shape::Sphere { center, .. } => (true, center),
        Shape::Plane { normal, .. } => (false, normal),
    }
}

// A mask of the lanes is a `u32`.
const _: () = assert!(LANES == 32, "a lane mask is a u32");

/// Bit `k` set where `idx[k] == i`: four lanes a comparison and a
/// `movmskps` on x86-64 (a loop of shifts and ors is not vectorised).
#[inline(always)]
fn lanes_where(idx: &[u32; LANES], i: u32) -> u32 {
    let mut bits = 0u32;
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{
            _mm_castsi128_ps, _mm_cmpeq_epi32, _mm_loadu_si128, _mm_movemask_ps, _mm_set1_epi32,
        };
        for (q, four) in idx.chunks_exact(4).enumerate() {
            // SAFETY: SSE2 is part of x86_64; `four` holds four values,
            // an unaligned load.
            let m = unsafe {
                let eq = _mm_cmpeq_epi32(
                    _mm_loadu_si128(four.as_ptr().cast()),
                    _mm_set1_epi32(i as i32),
                );
                _mm_movemask_ps(_mm_castsi128_ps(eq)) as u32
            };
            bits |= m << (4 * q);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    for k in 0..LANES {
        bits |= ((idx[k] == i) as u32) << k;
    }
    bits
}

impl Default for Rays {
    fn default() -> Self {
        Rays {
            x: splat(0.0),
            y: splat(0.0),
            z: splat(0.0),
            dx: splat(0.0),
            dy: splat(0.0),
            dz: splat(0.0),
        }
    }
}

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
        let [cx, cy, cz] = world.camera;
        // The primary rays: `!Vector(Camera, X-CamX, 0-CamY, Z-CamZ)`.
        let mut dx = [0.0; LANES];
        for (k, d) in dx.iter_mut().enumerate() {
            *d = (x0 + k as i32) as f32 - cx;
        }
        let mut v = Rays {
            x: splat(cx),
            y: splat(cy),
            z: splat(cz),
            dx,
            dy: splat(0.0 - cy),
            dz: splat(z as f32 - cz),
        }
        .unit();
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
            let (t, hit) = if n == 0 && !self.primary.is_empty() {
                match candidates {
                    Some([block, wide]) => {
                        let (mut t, mut hit) =
                            self.primary_lanes(&v, block.iter().map(|&i| i as usize));
                        if !wide.is_empty() {
                            // The better of the two lists' closest hits.
                            let (tw, hw) = self.primary_lanes(&v, wide.iter().map(|&i| i as usize));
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
                    None => self.primary_lanes(&v, 0..self.primary.len()),
                }
            } else {
                self.closest_lanes(&v, &active, &from)
            };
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
            let un = match objects[first].shape {
                // Every lane's normal is this plane's `(A, B, C)`: its
                // unit vector once, the same operations as in each lane.
                Shape::Plane { normal, .. } if uniform => {
                    let u = Vector::new(0.0, 0.0, 0.0, normal[0], normal[1], normal[2]).unit();
                    Rays {
                        dx: splat(u.dx),
                        dy: splat(u.dy),
                        dz: splat(u.dz),
                        ..p
                    }
                }
                _ => {
                    let mut nrm = p;
                    for k in 0..LANES {
                        if o.sphere[k] {
                            nrm.dx[k] = p.x[k] - o.a[0][k];
                            nrm.dy[k] = p.y[k] - o.a[1][k];
                            nrm.dz[k] = p.z[k] - o.a[2][k];
                        } else {
                            nrm.dx[k] = o.a[0][k];
                            nrm.dy[k] = o.a[1][k];
                            nrm.dz[k] = o.a[2][k];
                        }
                    }
                    nrm.unit()
                }
            };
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
            for (light_index, light) in world.lights.iter().enumerate() {
                let us = Rays {
                    dx: sub(splat(light.position[0]), p.x),
                    dy: sub(splat(light.position[1]), p.y),
                    dz: sub(splat(light.position[2]), p.z),
                    ..p
                };
                let usu = us.unit();
                let diff = usu.dot(&un);
                let m = map1(diff, |d| if 0.0 > d { 0.0 } else { d });
                let mut j = [
                    add(out[0], mul(m, fr[0])),
                    add(out[1], mul(m, fr[1])),
                    add(out[2], mul(m, fr[2])),
                ];
                if specular.iter().any(|&s| s) {
                    let two = splat(2.0);
                    let ur = un.scale(two);
                    let ur = ur.scale(us.dot(&un));
                    let ur = Rays {
                        dx: sub(ur.dx, us.dx),
                        dy: sub(ur.dy, us.dy),
                        dz: sub(ur.dz, us.dz),
                        ..ur
                    };
                    let mut pw = [0.0f32; LANES];
                    let mut pw_zero = true;
                    // Most packets have no highlight: where no specular
                    // lane can reach `POW20_ZERO_BELOW` (`dark_lanes`,
                    // without dividing), `!Ur` and the power are skipped
                    // and the power is 0 in every lane, as it would be.
                    if !dark_lanes(&ur, &neg_v, &specular) {
                        let spec = ur.unit().dot(&neg_v);
                        let ms = map1(spec, |s| if 0.0 > s { 0.0 } else { s });
                        let mut lit = [false; LANES];
                        for k in 0..LANES {
                            lit[k] = specular[k]
                                & not_greater(<f32 as super::FastReal>::POW20_ZERO_BELOW, ms[k]);
                        }
                        if lit.iter().any(|&l| l) {
                            pw = pow20_lanes(&ms, &lit);
                            pw_zero = false;
                        }
                    }
                    let lc = [light.color.r, light.color.g, light.color.b];
                    // A power of 0 in every lane adds nothing: at depth 0
                    // (the only one with highlights) `f` is 1, so a lane
                    // adds `0 * (rs * lc)` (`1 * lc = lc` exactly), which
                    // is `±0` when `rs <= 1e18` and `|lc| <= 1e18` (the
                    // product is finite), and `j + ±0 = j` when `j` is
                    // not `-0` (`no_neg_zero`).
                    let mut adds = !pw_zero || !no_neg_zero || !lc.iter().all(|c| c.abs() <= 1e18);
                    if !adds {
                        for k in 0..LANES {
                            // `rs > 0` in a specular lane: not NaN.
                            adds |= specular[k] & (o.rs[k] > 1e18);
                        }
                    }
                    for c in 0..if adds { 3 } else { 0 } {
                        let s = mul(pw, mul(o.rs, mul(f, splat(lc[c]))));
                        for k in 0..LANES {
                            j[c][k] = if specular[k] { j[c][k] + s[k] } else { j[c][k] };
                        }
                    }
                }
                let mut need = [false; LANES];
                let mut any_need = false;
                for k in 0..LANES {
                    need[k] = active[k]
                        & ((j[0][k].to_bits() != out[0][k].to_bits())
                            | (j[1][k].to_bits() != out[1][k].to_bits())
                            | (j[2][k].to_bits() != out[2][k].to_bits()));
                    any_need |= need[k];
                }
                if !any_need {
                    continue;
                }
                if plan.shadow {
                    let sv = usu.advance(offset);
                    let dist = us.length();
                    let blocked = self.any_hit_lanes(light_index, &sv, &dist, &need);
                    for k in 0..LANES {
                        need[k] &= !blocked[k];
                    }
                }
                for c in 0..3 {
                    for k in 0..LANES {
                        out[c][k] = if need[k] { j[c][k] } else { out[c][k] };
                    }
                }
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
            let neg_un = Rays {
                dx: map1(un.dx, |x| -x),
                dy: map1(un.dy, |x| -x),
                dz: map1(un.dz, |x| -x),
                ..un
            };
            let uw = neg_un.scale(splat(2.0)).scale(v.dot(&un));
            let uw = Rays {
                dx: add(uw.dx, v.dx),
                dy: add(uw.dy, v.dy),
                dz: add(uw.dz, v.dz),
                ..uw
            };
            let uw_len = uw.length();
            v = uw.advance_by(offset, uw_len);
            v_len = Some(uw_len);
            f = mul(f, o.rr);
            active = next;
            n += 1;
        }
        out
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
                    let tpp = dot3(oc.map(splat), v.direction());
                    sphere_t(tpp, sphere_tdc2(tpp, splat(oc2), splat(r2)), &EVERY_LANE)
                }
                Primary::Plane { normal, num } => plane_t(
                    splat(num),
                    dot3(normal.map(splat), v.direction()),
                    &EVERY_LANE,
                ),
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

impl FastTracer<f32, Listing> {
    /// [`FastTracer::closest_lanes`] over objects with trees, lane by
    /// lane, with the code [`TreeIsa`] chooses; out of line, so that it
    /// leaves the packet code of scenes without trees as it is.
    #[inline(never)]
    fn closest_lanes_trees(&self, v: &Rays, active: &M, from: &[u32; LANES]) -> (L, [u32; LANES]) {
        #[cfg(target_arch = "x86_64")]
        if TreeIsa::detect().avx2() {
            // SAFETY: the CPU has AVX2 (`TreeIsa::avx2`).
            return unsafe { self.closest_lanes_trees_avx2(v, active, from) };
        }
        // SAFETY: without AVX.
        unsafe { self.closest_lanes_trees_with::<false>(v, active, from) }
    }

    /// [`FastTracer::closest_lanes_trees`] compiled with AVX2 (the lanes'
    /// values stay in registers: passed through memory to a per-ray
    /// function, they were stored 4 bytes and loaded 8 at a time, which
    /// stalls on store forwarding).
    ///
    /// # Safety
    ///
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn closest_lanes_trees_avx2(
        &self,
        v: &Rays,
        active: &M,
        from: &[u32; LANES],
    ) -> (L, [u32; LANES]) {
        // SAFETY: the CPU has AVX2 (this function's contract).
        unsafe { self.closest_lanes_trees_with::<true>(v, active, from) }
    }

    /// # Safety
    ///
    /// With `AVX`, the CPU must support AVX.
    #[inline(always)]
    unsafe fn closest_lanes_trees_with<const AVX: bool>(
        &self,
        v: &Rays,
        active: &M,
        from: &[u32; LANES],
    ) -> (L, [u32; LANES]) {
        let mut tmin = splat(f32::INFINITY);
        let mut hit = [u32::MAX; LANES];
        for k in 0..LANES {
            if active[k] {
                // SAFETY: passed on from this function's contract.
                let (t, h) =
                    unsafe { self.reflection_closest_with::<AVX>(from[k] as usize, &v.lane(k)) };
                if let Some(h) = h {
                    tmin[k] = t;
                    hit[k] = h as u32;
                }
            }
        }
        (tmin, hit)
    }

    /// [`FastTracer::any_hit_lanes`] over casters with trees, lane by lane
    /// (as [`FastTracer::closest_lanes_trees`]).
    #[inline(never)]
    fn any_hit_lanes_trees(&self, light: usize, v: &Rays, dist: &L, need: &M) -> M {
        #[cfg(target_arch = "x86_64")]
        if TreeIsa::detect().avx2() {
            // SAFETY: the CPU has AVX2 (`TreeIsa::avx2`).
            return unsafe { self.any_hit_lanes_trees_avx2(light, v, dist, need) };
        }
        // SAFETY: without AVX.
        unsafe { self.any_hit_lanes_trees_with::<false>(light, v, dist, need) }
    }

    /// [`FastTracer::any_hit_lanes_trees`] compiled with AVX2.
    ///
    /// # Safety
    ///
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn any_hit_lanes_trees_avx2(&self, light: usize, v: &Rays, dist: &L, need: &M) -> M {
        // SAFETY: the CPU has AVX2 (this function's contract).
        unsafe { self.any_hit_lanes_trees_with::<true>(light, v, dist, need) }
    }

    /// # Safety
    ///
    /// With `AVX`, the CPU must support AVX2 (the pencil's cells and the
    /// candidates' tests use it).
    #[inline(always)]
    unsafe fn any_hit_lanes_trees_with<const AVX: bool>(
        &self,
        light: usize,
        v: &Rays,
        dist: &L,
        need: &M,
    ) -> M {
        let mut blocked = [false; LANES];
        let Some(pencil) = self.light_pencil(light) else {
            for k in 0..LANES {
                if need[k] {
                    // SAFETY: passed on from this function's contract.
                    blocked[k] =
                        unsafe { self.shadowed_towards_with::<AVX>(light, &v.lane(k), dist[k]) };
                }
            }
            return blocked;
        };
        // The steps of `shadowed_towards_with` in three loops: the
        // planes' tests of all lanes at once, the first pencil's cells of
        // all lanes at once (four per instruction with AVX2), then the
        // lists' spheres lane by lane where no plane blocks (an any-hit
        // test: the order of the objects does not change its answer).
        for &(_, normal, d) in self.casters.planes() {
            if let Some(t) = shape_t(&Shape::Plane { normal, d }, v, need) {
                for k in 0..LANES {
                    blocked[k] |= blocks_within(t[k], dist[k]);
                }
            }
        }
        let portable = || {
            pencil.cells(|k| {
                let f = f64::from;
                (
                    [f(v.x[k]), f(v.y[k]), f(v.z[k])],
                    [f(v.dx[k]), f(v.dy[k]), f(v.dz[k])],
                )
            })
        };
        let cells: [u32; LANES] = {
            #[cfg(target_arch = "x86_64")]
            if AVX {
                // SAFETY: with `AVX` the CPU has AVX2 (this function's
                // contract).
                unsafe { pencil.cells_avx2([&v.x, &v.y, &v.z], [&v.dx, &v.dy, &v.dz]) }
            } else {
                portable()
            }
            #[cfg(not(target_arch = "x86_64"))]
            portable()
        };
        for k in 0..LANES {
            if need[k] & !blocked[k] {
                let lane = v.lane(k);
                // SAFETY (both): passed on from this function's contract.
                blocked[k] = if cells[k] != NOT_SERVED {
                    let lists = pencil.lists(cells[k]);
                    unsafe { self.spheres_block::<AVX>(pencil, &lane, dist[k], lists) }
                } else if let Some((wider, lists)) = self.wider_light_lists(light, &lane) {
                    unsafe { self.spheres_block::<AVX>(wider, &lane, dist[k], lists) }
                } else {
                    // With `AVX` the CPU has AVX2, so AVX.
                    self.casters.any_hit_with::<Listing, AVX>(&lane, dist[k])
                };
            }
        }
        blocked
    }

    /// Whether a sphere at positions `lists` (of `pencil`) blocks the
    /// shadow ray `v` towards a light at distance `dist`
    /// ([`super::tracer::Accel::any_sphere_hit_in`]); `AVX`: eight
    /// candidates at a time when the pencil's positions are those of the
    /// casters' spheres (as the tracer builds its pencils).
    ///
    /// # Safety
    ///
    /// With `AVX`, the CPU must support AVX2.
    #[inline(always)]
    unsafe fn spheres_block<const AVX: bool>(
        &self,
        pencil: &Pencil,
        v: &Vector<f32>,
        dist: f32,
        lists: [&[u32]; 2],
    ) -> bool {
        #[cfg(target_arch = "x86_64")]
        if AVX && pencil.spheres() <= self.casters.sphere_count() {
            // SAFETY: the CPU has AVX2 (this function's contract); the
            // lists' positions are below `pencil.spheres()`.
            return unsafe { self.casters.any_sphere_hit_in_avx2(v, dist, lists) };
        }
        self.casters.any_sphere_hit_in::<Listing>(v, dist, lists)
    }
}

/// `ClosestIntersect`'s step: where `t` is valid (`> 0`) and smaller than
/// the closest so far, object `i` is the closest (selects, no branches).
#[inline(always)]
fn closer(t: &L, tmin: &mut L, hit: &mut [u32; LANES], i: u32) {
    for k in 0..LANES {
        let m = (t[k] < tmin[k]) & (t[k] > 0.0);
        tmin[k] = if m { t[k] } else { tmin[k] };
        hit[k] = if m { i } else { hit[k] };
    }
}

/// A mask of every lane.
const EVERY_LANE: M = [true; LANES];

/// The end of `Sphere::Intersect`: `tdc2 > 0`, `t = min(tpp-s, tpp+s)`,
/// `t > 0`; lanes outside `care` may be `NO_INTERSECTION` instead, and
/// `None` is `NO_INTERSECTION` in every lane.
///
/// Without the square root where no lane of `care` has `tdc2 > 0` and
/// `tpp > 0`, for every other lane's `t` is `NO_INTERSECTION` (infinity):
/// `tdc2 > 0` fails, or NaN is in `tpp` (then `m` is NaN), or `tpp <= 0`
/// and `s = sqrt(tdc2) > 0`: rounding is monotonic, so `a = tpp-s <=
/// tpp <= 0` and `a <= b = tpp+s` (or `b` is NaN), and `m`, `a` or `b`,
/// is `<= 0` or NaN, never `> 0`.
#[inline(always)]
fn sphere_t(tpp: L, tdc2: L, care: &M) -> Option<L> {
    let mut may_hit = false;
    for k in 0..LANES {
        may_hit |= care[k] & (tdc2[k] > 0.0) & (tpp[k] > 0.0);
    }
    if !may_hit {
        return None;
    }
    Some(sphere_t_lanes(tpp, tdc2))
}

/// The end of `Plane::Intersect`: `Denom == 0` misses; `t = num/Denom`;
/// `t > 0`; lanes outside `care` may be `NO_INTERSECTION` instead, and
/// `None` is `NO_INTERSECTION` in every lane.
///
/// Without the division where no lane of `care` has `num` and `Denom`
/// both `> 0` or both `< 0`: the sign of an IEEE quotient is the
/// exclusive or of the operands' signs, so otherwise `num/Denom` is
/// negative, a zero or NaN, never `> 0`.
#[inline(always)]
fn plane_t(num: L, denom: L, care: &M) -> Option<L> {
    let mut may_hit = false;
    for k in 0..LANES {
        may_hit |=
            care[k] & (((num[k] > 0.0) & (denom[k] > 0.0)) | ((num[k] < 0.0) & (denom[k] < 0.0)));
    }
    if !may_hit {
        return None;
    }
    Some(plane_t_lanes(num, denom))
}

/// `Sphere::Intersect` / `Plane::Intersect` for a packet of rays (lanes
/// outside `care` may be `NO_INTERSECTION` instead; `None`: in every lane).
#[inline(always)]
fn shape_t(shape: &Shape<f32>, v: &Rays, care: &M) -> Option<L> {
    match *shape {
        Shape::Sphere { center, radius } => {
            let oc = sphere_oc(center.map(splat), v.origin());
            let (tpp, tdc2) = sphere_tpp_tdc2(oc, v.direction(), splat(radius * radius));
            sphere_t(tpp, tdc2, care)
        }
        Shape::Plane { normal, d } => {
            let normal = normal.map(splat);
            let denom = dot3(normal, v.direction());
            plane_t(plane_num(normal, splat(d), v.origin()), denom, care)
        }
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
