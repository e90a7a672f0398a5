//! Lane-wise arithmetic on a packet's 32 lanes: one IEEE operation per lane, no FMA.

use super::*;

#[inline(always)]
pub(super) fn map1(a: L, f: impl Fn(f32) -> f32) -> L {
    let mut o = [0.0; LANES];
    for k in 0..LANES {
        o[k] = f(a[k]);
    }
    o
}

#[inline(always)]
fn map2(a: L, b: L, f: impl Fn(f32, f32) -> f32) -> L {
    let mut o = [0.0; LANES];
    for k in 0..LANES {
        o[k] = f(a[k], b[k]);
    }
    o
}

#[inline(always)]
pub(super) fn add(a: L, b: L) -> L {
    map2(a, b, |x, y| x + y)
}
#[inline(always)]
pub(super) fn sub(a: L, b: L) -> L {
    map2(a, b, |x, y| x - y)
}
#[inline(always)]
pub(super) fn mul(a: L, b: L) -> L {
    map2(a, b, |x, y| x * y)
}
#[inline(always)]
pub(super) fn div(a: L, b: L) -> L {
    map2(a, b, |x, y| x / y)
}
#[inline(always)]
pub(super) fn splat(x: f32) -> L {
    [x; LANES]
}
/// `splat` of each of three values (spelled out: `.map(splat)` was
/// sometimes left a call, outside the packet code's vector registers).
#[inline(always)]
pub(super) fn splat3(x: [f32; 3]) -> [L; 3] {
    [splat(x[0]), splat(x[1]), splat(x[2])]
}
