//! The routes of a [`FastTracer`]'s secondary rays, each written once and
//! taken by the one-ray tracer and by every lane of the packets: the
//! shadow router ([`FastTracer::shadow_route`]: the first light pencil,
//! the wider pencil, the trees) and the mirror router
//! ([`FastTracer::reflection_closest_with`]: the mirror pencil, the trees).

use super::*;

/// Where [`FastTracer::shadow_route`] sends a shadow ray.
pub(in crate::paths::fast) enum Route<'p> {
    /// A pencil that serves the ray, with the ray's candidate lists there.
    Lists(&'p Pencil, [&'p [u32]; 2]),
    /// The casters' trees.
    Trees,
}

impl<R: FastReal, K: Kernel<R>> FastTracer<R, K> {
    /// The listing's shadow test for a shadow ray `v` towards a light at
    /// distance `dist`: `true` when the point is in shadow.
    pub fn shadowed(&self, v: &Vector<R>, dist: R) -> bool {
        self.casters.any_hit::<K>(v, dist)
    }

    /// [`FastTracer::shadowed`] for a shadow ray towards light `light`
    /// from a hit point at distance `dist` (`us.Length()`), through the
    /// light's [`Pencil`] when it serves the ray.
    #[inline]
    pub(in crate::paths::fast) fn shadowed_towards(
        &self,
        light: usize,
        v: &Vector<R>,
        dist: R,
    ) -> bool {
        // SAFETY: without AVX.
        unsafe { self.shadowed_towards_with::<false>(light, v, dist) }
    }

    /// [`FastTracer::shadowed_towards`]; `AVX`: the trees' box tests in
    /// 256-bit registers (the same results), for callers compiled with
    /// AVX2, into which this is inlined.
    ///
    /// # Safety
    ///
    /// With `AVX`, the CPU must support AVX.
    #[inline(always)]
    pub(in crate::paths::fast) unsafe fn shadowed_towards_with<const AVX: bool>(
        &self,
        light: usize,
        v: &Vector<R>,
        dist: R,
    ) -> bool {
        let first = self.light_pencil(light).and_then(|first| {
            let (o, d) = origin_direction(v);
            Some((first, first.candidates(o, d)?))
        });
        match self.shadow_route(light, v, first) {
            Route::Lists(_, c) => self.casters.any_hit_in::<K>(v, dist, c),
            Route::Trees => self.casters.any_hit_with::<K, AVX>(v, dist),
        }
    }

    /// The first pencil of light `light`'s shadow rays, if it has one.
    #[inline(always)]
    pub(in crate::paths::fast) fn light_pencil(&self, light: usize) -> Option<&Pencil> {
        self.pencils.get(light)?.first()
    }

    /// The first of light `light`'s wider pencils ([`Pencil::wider`])
    /// that serves the shadow ray `v`, with the ray's candidate lists.
    #[inline(always)]
    pub(in crate::paths::fast) fn wider_light_lists(
        &self,
        light: usize,
        v: &Vector<R>,
    ) -> Option<(&Pencil, [&[u32]; 2])> {
        let [_, wider @ ..] = self.pencils.get(light)?.as_slice() else {
            return None;
        };
        let (o, d) = origin_direction(v);
        wider_serving(wider, o, d)
    }

    /// The shadow router, the one way a shadow ray `v` towards light
    /// `light` is routed, by the one-ray tracer and by each lane of the
    /// packets: the light's first pencil when it serves the ray (`first`:
    /// the pencil and the ray's lists there, which the caller finds, one
    /// ray at a time or a packet's lanes at once), else the first wider
    /// pencil that serves it, else the casters' trees. The caller tests
    /// the lists its way (the one-ray tracer: planes and listed spheres; a
    /// packet: the listed spheres, its planes tested in lanes before);
    /// a decision, not a call through a closure, so that the tests stay
    /// inlined in the callers compiled with AVX2.
    #[inline(always)]
    pub(in crate::paths::fast) fn shadow_route<'p>(
        &'p self,
        light: usize,
        v: &Vector<R>,
        first: Option<(&'p Pencil, [&'p [u32]; 2])>,
    ) -> Route<'p> {
        if let Some((pencil, c)) = first {
            return Route::Lists(pencil, c);
        }
        match self.wider_light_lists(light, v) {
            Some((wider, c)) => Route::Lists(wider, c),
            None => Route::Trees,
        }
    }

    /// The mirror router, the one way a reflection ray is traced, by the
    /// one-ray tracer and by each lane of the packets
    /// ([`FastTracer::reflection_closest_with`]): the mirror pencil of the
    /// object the ray leaves when it serves the ray, else the trees.
    ///
    /// `ClosestIntersect` of the reflection ray `v` off object `from`,
    /// through the object's mirror [`Pencil`] when it serves the ray.
    #[inline]
    pub(in crate::paths::fast) fn reflection_closest(
        &self,
        from: usize,
        v: &Vector<R>,
    ) -> (R, Option<usize>) {
        // SAFETY: without AVX.
        unsafe { self.reflection_closest_with::<false>(from, v) }
    }

    /// [`FastTracer::reflection_closest`]; `AVX` as for
    /// [`FastTracer::shadowed_towards_with`].
    ///
    /// # Safety
    ///
    /// With `AVX`, the CPU must support AVX.
    #[inline(always)]
    pub(in crate::paths::fast) unsafe fn reflection_closest_with<const AVX: bool>(
        &self,
        from: usize,
        v: &Vector<R>,
    ) -> (R, Option<usize>) {
        if let Some(Some(pencil)) = self.mirrors.get(from) {
            let (o, d) = origin_direction(v);
            if let Some(c) = pencil.candidates(o, d) {
                return self.all.closest_in::<K>(v, c);
            }
        }
        self.all.closest_with::<K, AVX>(v)
    }
}
