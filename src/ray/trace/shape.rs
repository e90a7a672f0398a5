//! Shapes and their ray tests: `Sphere::Intersect` and `Plane::Intersect` of the listing.

use super::*;
use crate::ray::num::{dot3, Num, Truth};

/// The geometry of an object: `Sphere` or `Plane` of RAYOBJ.H.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape<R> {
    /// Port of `class Sphere`: centre (`Point::X,Y,Z`) and radius `R`.
    Sphere {
        /// Centre (`X,Y,Z` of the `Point` base).
        center: [R; 3],
        /// `Sphere::R`.
        radius: R,
    },
    /// Port of `class Plane`: `A x + B y + C z + D = 0`, with `A,B,C`
    /// stored as the `Point`'s `X,Y,Z`.
    Plane {
        /// `A, B, C` (the `Point`'s `X,Y,Z`): the normal, never flipped.
        normal: [R; 3],
        /// `Plane::D`.
        d: R,
    },
}

impl<T: Copy> Shape<T> {
    /// The same shape with its points (centre, normal) passed through
    /// `point` and its numbers (radius, `D`) through `number`.
    #[inline]
    pub fn map<U>(self, point: impl Fn([T; 3]) -> [U; 3], number: impl Fn(T) -> U) -> Shape<U> {
        match self {
            Shape::Sphere { center, radius } => Shape::Sphere {
                center: point(center),
                radius: number(radius),
            },
            Shape::Plane { normal, d } => Shape::Plane {
                normal: point(normal),
                d: number(d),
            },
        }
    }
}

impl<R: Real> Shape<R> {
    /// Port of `Sphere::Intersect` and `Plane::Intersect`: the ray
    /// parameter `t` of the hit, or `NO_INTERSECTION`.
    #[inline(always)]
    pub fn intersect(&self, v: &Vector<R>) -> R {
        match *self {
            Shape::Sphere { center, radius } => sphere_intersect(center, radius, v),
            Shape::Plane { normal, d } => plane_intersect(normal, d, v),
        }
    }

    /// Port of `Sphere::GetNormal` (`P - centre`) and `Plane::GetNormal`
    /// (`A,B,C`), with the origin at `P`. Not normalised.
    #[inline(always)]
    pub fn normal(&self, p: &Vector<R>) -> Vector<R> {
        match *self {
            Shape::Sphere { center, .. } => Vector::new(
                p.x,
                p.y,
                p.z,
                p.x - center[0],
                p.y - center[1],
                p.z - center[2],
            ),
            Shape::Plane { normal, .. } => {
                Vector::new(p.x, p.y, p.z, normal[0], normal[1], normal[2])
            }
        }
    }
}

/// Port of `Sphere::Intersect`.
///
/// `OC = centre - V.origin`; `tpp = OC*V`; `tdc2 = R*R-(OC*OC-tpp*tpp)`;
/// a hit only if `tdc2 > 0`; `t = min(tpp-sqrt, tpp+sqrt)`, returned only if
/// `t > 0`. A ray that starts inside the sphere has `tpp - sqrt < 0` and
/// therefore never hits it.
#[inline(always)]
pub fn sphere_intersect<R: Real>(center: [R; 3], radius: R, v: &Vector<R>) -> R {
    let (tpp, tdc2) = sphere_tpp_tdc2(
        sphere_oc(center, [v.x, v.y, v.z]),
        [v.dx, v.dy, v.dz],
        radius * radius,
    );
    sphere_t(tpp, tdc2)
}

/// `Sphere::Intersect`'s `OC`: the centre minus the ray's origin
/// (`Vector(X-V.X, Y-V.Y, Z-V.Z)`), for one ray or lanes.
#[inline(always)]
pub fn sphere_oc<T: Num>(center: [T; 3], origin: [T; 3]) -> [T; 3] {
    [
        center[0].sub(origin[0]),
        center[1].sub(origin[1]),
        center[2].sub(origin[2]),
    ]
}

/// `Sphere::Intersect`'s `tpp = OC*V` and `tdc2 = R*R-(OC*OC-tpp*tpp)`
/// from `OC`, the direction `d` and `R*R`, for one ray or lanes.
#[inline(always)]
pub fn sphere_tpp_tdc2<T: Num>(oc: [T; 3], d: [T; 3], r2: T) -> (T, T) {
    let tpp = dot3(oc, d);
    (tpp, sphere_tdc2(tpp, dot3(oc, oc), r2))
}

/// `Sphere::Intersect`'s `tdc2 = R*R-(OC*OC-tpp*tpp)` with `OC*OC` known
/// (the fast path computes it once for every ray from the camera).
#[inline(always)]
pub fn sphere_tdc2<T: Num>(tpp: T, oc2: T, r2: T) -> T {
    r2.sub(oc2.sub(tpp.mul(tpp)))
}

/// The end of `Sphere::Intersect` once `tpp` and `tdc2` are known: a hit
/// only if `tdc2 > 0`; `t = min(tpp-sqrt, tpp+sqrt)`, returned only if
/// `t > 0`.
///
/// Two forms: this one branches (one ray; the cost model counts its
/// operations as the listing makes them, no square root on a miss), and
/// [`sphere_t_lanes`] selects (lanes, where a branch per lane cannot be
/// taken; it computes the square root in every lane). The test
/// `sphere_and_plane_ends_agree` (`ray::trace::tests`) pins them to each
/// other on edge values and random bits.
#[inline(always)]
pub fn sphere_t<R: Real>(tpp: R, tdc2: R) -> R {
    if tdc2 > R::ZERO {
        let s = tdc2.sqrt();
        let t = c_min(tpp - s, tpp + s);
        if t > R::ZERO {
            t
        } else {
            R::NO_INTERSECTION
        }
    } else {
        R::NO_INTERSECTION
    }
}

/// [`sphere_t`] without branches, for lanes: where `tdc2 > 0` fails
/// the square root is NaN or 0 and its `t` is replaced by
/// `NO_INTERSECTION`, so every lane gets [`sphere_t`]'s bits.
#[inline(always)]
pub fn sphere_t_lanes<T: Num>(tpp: T, tdc2: T) -> T {
    let s = tdc2.sqrt();
    let m = tpp.sub(s).c_min(tpp.add(s));
    T::select(tdc2.gt(T::ZERO).and(m.gt(T::ZERO)), m, T::NO_INTERSECTION)
}

/// Port of `Plane::Intersect`.
///
/// `Denom = A*dX+B*dY+C*dZ`; parallel rays (`Denom == 0`) miss;
/// `t = -(A*X+B*Y+C*Z+D)/Denom`, returned only if `t > 0`.
#[inline(always)]
pub fn plane_intersect<R: Real>(n: [R; 3], d: R, v: &Vector<R>) -> R {
    let denom = dot3(n, [v.dx, v.dy, v.dz]);
    plane_t(plane_num(n, d, [v.x, v.y, v.z]), denom)
}

/// `Plane::Intersect`'s numerator `-(A*X+B*Y+C*Z+D)` at the ray's
/// origin, for one ray or lanes (`Denom` is [`dot3`] of the normal and
/// the direction).
#[inline(always)]
pub fn plane_num<T: Num>(n: [T; 3], d: T, origin: [T; 3]) -> T {
    dot3(n, origin).add(d).neg()
}

/// The end of `Plane::Intersect` once the numerator `num =
/// -(A*X+B*Y+C*Z+D)` and `Denom` are known: parallel rays (`Denom == 0`)
/// miss; `t = num/Denom`, returned only if `t > 0`.
///
/// Two forms, as for [`sphere_t`]: this one branches (one ray, no
/// division for a parallel ray), [`plane_t_lanes`] selects.
#[inline(always)]
pub fn plane_t<R: Real>(num: R, denom: R) -> R {
    if denom == R::ZERO {
        return R::NO_INTERSECTION;
    }
    let t = num / denom;
    if t > R::ZERO {
        t
    } else {
        R::NO_INTERSECTION
    }
}

/// [`plane_t`] without branches, for lanes: the quotient of a lane with
/// `Denom == 0` is replaced by `NO_INTERSECTION`.
#[inline(always)]
pub fn plane_t_lanes<T: Num>(num: T, denom: T) -> T {
    let q = num.div(denom);
    T::select(denom.ne(T::ZERO).and(q.gt(T::ZERO)), q, T::NO_INTERSECTION)
}

/// Whether an object whose `t` the shadow ray to a light at `dist` gave
/// blocks the light, for one ray or lanes.
///
/// The listing (`Scene::Ray`) takes the closest caster's `tshadow` and
/// lights the point when `blocker == None || tshadow > Dist`; that is
/// false exactly when some caster has a hit (`t > 0`, `t <
/// NO_INTERSECTION`) not beyond the light (`!(t > Dist)`), which is this
/// test, so an any-hit search may stop at the first caster it holds for.
/// Branch-free (`&`), so that lanes vectorise.
#[inline(always)]
pub fn blocks_within<T: Num>(t: T, dist: T) -> T::Truth {
    t.gt(T::ZERO)
        .and(t.lt(T::NO_INTERSECTION))
        .and(t.not_greater(dist))
}
