//! A packet's rays that go through trees and pencils (many-object scenes): lane by lane, with the one-ray tracer's routes, the first light pencil's cells of all lanes at once.

use super::*;

impl FastTracer<f32, Listing> {
    /// [`FastTracer::closest_lanes`] over objects with trees, lane by
    /// lane, with the code [`TreeIsa`] chooses; out of line, so that it
    /// leaves the packet code of scenes without trees as it is.
    #[inline(never)]
    pub(super) fn closest_lanes_trees(
        &self,
        v: &Rays,
        active: &M,
        from: &[u32; LANES],
    ) -> (L, [u32; LANES]) {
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
    pub(super) unsafe fn closest_lanes_trees_avx2(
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
    pub(super) unsafe fn closest_lanes_trees_with<const AVX: bool>(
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
    pub(super) fn any_hit_lanes_trees(&self, light: usize, v: &Rays, dist: &L, need: &M) -> M {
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
    pub(super) unsafe fn any_hit_lanes_trees_avx2(
        &self,
        light: usize,
        v: &Rays,
        dist: &L,
        need: &M,
    ) -> M {
        // SAFETY: the CPU has AVX2 (this function's contract).
        unsafe { self.any_hit_lanes_trees_with::<true>(light, v, dist, need) }
    }

    /// # Safety
    ///
    /// With `AVX`, the CPU must support AVX2 (the pencil's cells and the
    /// candidates' tests use it).
    #[inline(always)]
    pub(super) unsafe fn any_hit_lanes_trees_with<const AVX: bool>(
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
                let first = (cells[k] != NOT_SERVED).then(|| (pencil, pencil.lists(cells[k])));
                // SAFETY (both): passed on from this function's contract
                // (with `AVX` the CPU has AVX2, so AVX).
                blocked[k] = match self.shadow_route(light, &lane, first) {
                    Route::Lists(p, c) => unsafe {
                        self.spheres_block::<AVX>(p, &lane, dist[k], c)
                    },
                    Route::Trees => self.casters.any_hit_with::<Listing, AVX>(&lane, dist[k]),
                };
            }
        }
        blocked
    }

    /// Whether a sphere at positions `lists` (of `pencil`) blocks the
    /// shadow ray `v` towards a light at distance `dist`
    /// ([`crate::paths::fast::tracer::Accel::any_sphere_hit_in`]); `AVX`: eight
    /// candidates at a time when the pencil's positions are those of the
    /// casters' spheres (as the tracer builds its pencils).
    ///
    /// # Safety
    ///
    /// With `AVX`, the CPU must support AVX2.
    #[inline(always)]
    pub(super) unsafe fn spheres_block<const AVX: bool>(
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
