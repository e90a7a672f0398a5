//! The listing's object tests for a packet of rays: `Sphere::Intersect` and `Plane::Intersect` (skipping the square root or the division where no lane can hit), and `ClosestIntersect`'s step.

use super::*;

/// `ClosestIntersect`'s step: where `t` is valid (`> 0`) and smaller than
/// the closest so far, object `i` is the closest (selects, no branches).
#[inline(always)]
pub(super) fn closer(t: &L, tmin: &mut L, hit: &mut [u32; LANES], i: u32) {
    for k in 0..LANES {
        let m = (t[k] < tmin[k]) & (t[k] > 0.0);
        tmin[k] = if m { t[k] } else { tmin[k] };
        hit[k] = if m { i } else { hit[k] };
    }
}

/// A mask of every lane.
pub(super) const EVERY_LANE: M = [true; LANES];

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
pub(super) fn sphere_t(tpp: L, tdc2: L, care: &M) -> Option<L> {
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
pub(super) fn plane_t(num: L, denom: L, care: &M) -> Option<L> {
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
pub(super) fn shape_t(shape: &Shape<f32>, v: &Rays, care: &M) -> Option<L> {
    match *shape {
        Shape::Sphere { center, radius } => {
            let oc = sphere_oc(splat3(center), v.origin());
            let (tpp, tdc2) = sphere_tpp_tdc2(oc, v.direction(), splat(radius * radius));
            sphere_t(tpp, tdc2, care)
        }
        Shape::Plane { normal, d } => {
            let normal = splat3(normal);
            let denom = dot3(normal, v.direction());
            plane_t(plane_num(normal, splat(d), v.origin()), denom, care)
        }
    }
}
