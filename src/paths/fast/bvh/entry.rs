//! The box test of a quad's four children at once: SSE2, AVX and portable forms of `Bvh::entry_of`.

use super::*;

/// [`Bvh::entry_of`] of a quad's four children at once, for a ray
/// without a zero component in `d` (its other branch): the same `f64`
/// operations on the same values, lane by lane, so the same results
/// (bit `c` of the mask set where child `c` exists and `entry_of` gives
/// `Some`, its value in lane `c`). The selects map onto `minpd`/`maxpd`,
/// which are `a < b ? a : b` and `a > b ? a : b` exactly (NaN and signed
/// zeros included): `t1 < t2 ? t1 : t2` is `min(t1, t2)`,
/// `t1 < t2 ? t2 : t1` is `max(t2, t1)`, `a1 > t_near ? a1 : t_near` is
/// `max(a1, t_near)` and `a2 < t_far ? a2 : t_far` is `min(a2, t_far)`;
/// `cmpltpd` and `cmpgtpd` are `<` and `>` (false on NaN).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(super) fn entry4(q: &Quad, rb: &RayBounds, limit: f64) -> ([f64; 4], u32) {
    use std::arch::x86_64::*;
    // SAFETY: SSE2 is part of x86_64; the loads read two `f64` of
    // `[f64; 4]` arrays (at offsets 0 and 2), the stores write two.
    unsafe {
        let shrink = _mm_set1_pd(1.0 - T_REL);
        let t_abs = _mm_set1_pd(rb.t_abs);
        let far_min = _mm_set1_pd(rb.far_min);
        let limit = _mm_set1_pd(limit);
        let mut out = [0.0f64; 4];
        let mut reject = 0;
        for half in [0, 2] {
            let mut t_near = _mm_set1_pd(f64::NEG_INFINITY);
            let mut t_far = _mm_set1_pd(f64::INFINITY);
            for a in 0..3 {
                let lo_o = _mm_set1_pd(rb.lo_o[a]);
                let hi_o = _mm_set1_pd(rb.hi_o[a]);
                let inv = _mm_set1_pd(rb.inv[a]);
                let lo = _mm_loadu_pd(q.lo[a][half..].as_ptr());
                let hi = _mm_loadu_pd(q.hi[a][half..].as_ptr());
                let t1 = _mm_mul_pd(_mm_sub_pd(lo, lo_o), inv);
                let t2 = _mm_mul_pd(_mm_sub_pd(hi, hi_o), inv);
                let a1 = _mm_min_pd(t1, t2);
                let a2 = _mm_max_pd(t2, t1);
                t_near = _mm_max_pd(a1, t_near);
                t_far = _mm_min_pd(a2, t_far);
            }
            let lower = _mm_sub_pd(_mm_mul_pd(t_near, shrink), t_abs);
            // Rejected: `t_near > t_far`, `t_far < far_min`,
            // `lower > limit`.
            let r = _mm_or_pd(
                _mm_or_pd(_mm_cmpgt_pd(t_near, t_far), _mm_cmplt_pd(t_far, far_min)),
                _mm_cmpgt_pd(lower, limit),
            );
            reject |= (_mm_movemask_pd(r) as u32) << half;
            _mm_storeu_pd(out[half..].as_mut_ptr(), lower);
        }
        (out, !reject & q.used)
    }
}

/// [`entry4`] in 256-bit registers: the same operations on the same
/// values in the same lanes (`vminpd`/`vmaxpd` are `minpd`/`maxpd` lane
/// for lane; the ordered comparisons give `false` on NaN as `cmpltpd`
/// and `cmpgtpd` do), so the same results.
///
/// # Safety
///
/// The CPU must support AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
pub(super) unsafe fn entry4_avx(q: &Quad, rb: &RayBounds, limit: f64) -> ([f64; 4], u32) {
    use std::arch::x86_64::*;
    let shrink = _mm256_set1_pd(1.0 - T_REL);
    let t_abs = _mm256_set1_pd(rb.t_abs);
    let far_min = _mm256_set1_pd(rb.far_min);
    let mut t_near = _mm256_set1_pd(f64::NEG_INFINITY);
    let mut t_far = _mm256_set1_pd(f64::INFINITY);
    for a in 0..3 {
        let lo_o = _mm256_set1_pd(rb.lo_o[a]);
        let hi_o = _mm256_set1_pd(rb.hi_o[a]);
        let inv = _mm256_set1_pd(rb.inv[a]);
        // SAFETY: four `f64` of a `[f64; 4]`.
        let (lo, hi) = unsafe {
            (
                _mm256_loadu_pd(q.lo[a].as_ptr()),
                _mm256_loadu_pd(q.hi[a].as_ptr()),
            )
        };
        let t1 = _mm256_mul_pd(_mm256_sub_pd(lo, lo_o), inv);
        let t2 = _mm256_mul_pd(_mm256_sub_pd(hi, hi_o), inv);
        let a1 = _mm256_min_pd(t1, t2);
        let a2 = _mm256_max_pd(t2, t1);
        t_near = _mm256_max_pd(a1, t_near);
        t_far = _mm256_min_pd(a2, t_far);
    }
    let lower = _mm256_sub_pd(_mm256_mul_pd(t_near, shrink), t_abs);
    let reject = _mm256_or_pd(
        _mm256_or_pd(
            _mm256_cmp_pd::<_CMP_GT_OQ>(t_near, t_far),
            _mm256_cmp_pd::<_CMP_LT_OQ>(t_far, far_min),
        ),
        _mm256_cmp_pd::<_CMP_GT_OQ>(lower, _mm256_set1_pd(limit)),
    );
    let mut out = [0.0f64; 4];
    // SAFETY: four `f64` into a `[f64; 4]`.
    unsafe { _mm256_storeu_pd(out.as_mut_ptr(), lower) };
    (out, !(_mm256_movemask_pd(reject) as u32) & q.used)
}

/// The portable form of the four-lane test.
#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
pub(super) fn entry4(q: &Quad, rb: &RayBounds, limit: f64) -> ([f64; 4], u32) {
    entry4_each(q, rb, limit)
}

/// [`Bvh::entry_of`] of a quad's four children one by one (for rays with
/// a zero direction component, and where there are no lanes).
#[inline(always)]
pub(super) fn entry4_each(q: &Quad, rb: &RayBounds, limit: f64) -> ([f64; 4], u32) {
    let mut lowers = [0.0; 4];
    let mut accept = 0;
    for (c, l) in lowers.iter_mut().enumerate() {
        if q.used & (1 << c) != 0 {
            if let Some(e) = Bvh::entry_of(&q.node(c), rb, limit) {
                *l = e;
                accept |= 1 << c;
            }
        }
    }
    (lowers, accept)
}
