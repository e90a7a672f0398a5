//! [`Pencil::cells`] in 256-bit registers: four rays per instruction.

use super::*;

impl Pencil {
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
}
