//! Eight `f32` lanes in a 256-bit AVX register, as a [`Num`], so that the
//! listing's expressions (written once in [`crate::ray::trace`]) run on
//! them as on one ray.
//!
//! A value of [`F32x8`] exists only where the CPU has AVX: making one is
//! `unsafe` ([`F32x8::splat`], [`F32x8::gather`]), and every operation on
//! it is one AVX instruction per eight lanes, with the IEEE result of
//! each lane.

use std::arch::x86_64::*;

use crate::ray::num::{Num, Truth};

/// Eight `f32` lanes.
#[derive(Clone, Copy)]
pub(in crate::paths::fast) struct F32x8(__m256);

/// Eight comparison outcomes (all ones or all zeros per lane).
#[derive(Clone, Copy)]
pub(in crate::paths::fast) struct Mask8(__m256);

impl F32x8 {
    /// `x` in every lane.
    ///
    /// # Safety
    ///
    /// The CPU must support AVX.
    #[inline(always)]
    pub(in crate::paths::fast) unsafe fn splat(x: f32) -> F32x8 {
        // SAFETY: the CPU has AVX (this function's contract).
        F32x8(unsafe { _mm256_set1_ps(x) })
    }

    /// `a[at[k]]` in lane `k`.
    ///
    /// # Safety
    ///
    /// The CPU must support AVX2, and every lane of `at` must be an index
    /// of `a`.
    #[inline(always)]
    pub(in crate::paths::fast) unsafe fn gather(a: &[f32], at: __m256i) -> F32x8 {
        // SAFETY: AVX2 and the indices (this function's contract).
        F32x8(unsafe { _mm256_i32gather_ps::<4>(a.as_ptr(), at) })
    }
}

impl Mask8 {
    /// The lanes of `live` (all ones or all zeros per 32-bit lane).
    #[inline(always)]
    pub(in crate::paths::fast) fn from_bits(live: __m256i) -> Mask8 {
        // SAFETY: a cast, no instruction; a value of `__m256i` exists only
        // where AVX does.
        Mask8(unsafe { _mm256_castsi256_ps(live) })
    }
}

/// One AVX instruction per operation. SAFETY (every `unsafe` block): an
/// `F32x8` or a `Mask8` exists only where the CPU has AVX.
macro_rules! avx {
    ($e:expr) => {
        unsafe { $e }
    };
}

impl Truth for Mask8 {
    #[inline(always)]
    fn and(self, other: Mask8) -> Mask8 {
        Mask8(avx!(_mm256_and_ps(self.0, other.0)))
    }
    #[inline(always)]
    fn any(self) -> bool {
        avx!(_mm256_movemask_ps(self.0)) != 0
    }
}

impl Num for F32x8 {
    type Truth = Mask8;
    // SAFETY: a constant's bits, no instruction (all zeros; eight
    // `f32::INFINITY`).
    const ZERO: Self = F32x8(unsafe { std::mem::transmute::<[f32; 8], __m256>([0.0; 8]) });
    const NO_INTERSECTION: Self =
        F32x8(unsafe { std::mem::transmute::<[f32; 8], __m256>([f32::INFINITY; 8]) });
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        F32x8(avx!(_mm256_add_ps(self.0, b.0)))
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        F32x8(avx!(_mm256_sub_ps(self.0, b.0)))
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        F32x8(avx!(_mm256_mul_ps(self.0, b.0)))
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        F32x8(avx!(_mm256_div_ps(self.0, b.0)))
    }
    #[inline(always)]
    fn neg(self) -> Self {
        F32x8(avx!(_mm256_xor_ps(self.0, _mm256_set1_ps(-0.0))))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F32x8(avx!(_mm256_sqrt_ps(self.0)))
    }
    #[inline(always)]
    fn gt(self, b: Self) -> Mask8 {
        Mask8(avx!(_mm256_cmp_ps::<_CMP_GT_OQ>(self.0, b.0)))
    }
    #[inline(always)]
    fn lt(self, b: Self) -> Mask8 {
        Mask8(avx!(_mm256_cmp_ps::<_CMP_LT_OQ>(self.0, b.0)))
    }
    #[inline(always)]
    fn ne(self, b: Self) -> Mask8 {
        Mask8(avx!(_mm256_cmp_ps::<_CMP_NEQ_UQ>(self.0, b.0)))
    }
    #[inline(always)]
    fn not_greater(self, b: Self) -> Mask8 {
        Mask8(avx!(_mm256_cmp_ps::<_CMP_NGT_UQ>(self.0, b.0)))
    }
    #[inline(always)]
    fn select(c: Mask8, a: Self, b: Self) -> Self {
        F32x8(avx!(_mm256_blendv_ps(b.0, a.0, c.0)))
    }
    /// `vminps`: the second operand where either is NaN or they are
    /// equal, as the listing's `min`.
    #[inline(always)]
    fn c_min(self, b: Self) -> Self {
        F32x8(avx!(_mm256_min_ps(self.0, b.0)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ray::trace::{blocks_within, plane_t, plane_t_lanes, sphere_t, sphere_t_lanes};

    fn lanes(x: F32x8) -> [f32; 8] {
        // SAFETY: a cast of the same size.
        unsafe { std::mem::transmute(x.0) }
    }
    fn truths(m: Mask8) -> [bool; 8] {
        // SAFETY: AVX, checked by the caller.
        let bits = unsafe { _mm256_movemask_ps(m.0) };
        std::array::from_fn(|k| bits >> k & 1 == 1)
    }

    /// The listing's sphere and plane ends and the shadow test in eight
    /// AVX lanes give, lane by lane, the one-ray forms' bits (edge values
    /// and random bits).
    #[test]
    fn avx_lanes_are_the_one_ray_forms() {
        if !is_x86_feature_detected!("avx2") {
            return;
        }
        let mut rng = crate::test_rng::XorShift(0x9e37_79b9_7f4a_7c15);
        let edges = [0.0f32, -0.0, 1.0, -1.0, f32::INFINITY, f32::NAN, 1e-45, 3.0];
        for round in 0..20_000 {
            let mut a = [0.0f32; 8];
            let mut b = [0.0f32; 8];
            for k in 0..8 {
                let r = rng.next_u64();
                a[k] = if round % 2 == 0 {
                    edges[(r % 8) as usize]
                } else {
                    f32::from_bits(r as u32)
                };
                b[k] = edges[(r >> 32) as usize % 8] * ((r >> 40) as f32 / 1e6);
            }
            // SAFETY: the CPU has AVX2 (checked above).
            let (wa, wb) = unsafe {
                let load = |x: [f32; 8]| F32x8(_mm256_loadu_ps(x.as_ptr()));
                (load(a), load(b))
            };
            let s = lanes(sphere_t_lanes(wa, wb));
            let p = lanes(plane_t_lanes(wa, wb));
            let h = truths(blocks_within(wa, wb));
            for k in 0..8 {
                assert_eq!(
                    s[k].to_bits(),
                    sphere_t(a[k], b[k]).to_bits(),
                    "{a:?} {b:?}"
                );
                assert_eq!(p[k].to_bits(), plane_t(a[k], b[k]).to_bits(), "{a:?} {b:?}");
                assert_eq!(h[k], blocks_within(a[k], b[k]), "{a:?} {b:?}");
            }
        }
    }
}
