//! The faithful port of RAYOBJ.H / RAYOBJ.CPP: vectors, colours, spheres,
//! planes and the light model of `Scene::Ray`.
//!
//! Everything here is pure: no I/O, no global state. Each operator performs
//! exactly the floating-point operations of the listing, in the listing's
//! order, each rounded to the [`Real`] type (`f32` is the faithful instance,
//! `f64` the reference). Never `mul_add`, never `normalize` (which multiplies
//! by `1/N` where the listing divides by `N`).

use crate::ray::raytrace::RowBytes;
use crate::ray::real::{c_max, c_min, Real};
use bitflags::bitflags;

mod light;
mod shape;
pub use light::*;
pub use shape::*;

bitflags! {
    /// The four `#define`s of RAY.H, chosen at run time.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
    pub struct Features: u8 {
        /// `#define Diffuse`: wraps the whole light model; without it a
        /// pixel is the ambient colour.
        const DIFFUSE = 1;
        /// `#define Specular`: the specular highlight (primary rays only).
        const SPECULAR = 2;
        /// `#define Shadow`: shadow rays towards each light.
        const SHADOW = 4;
        /// `#define Reflections`: mirror reflection rays.
        const REFLECTIONS = 8;
    }
}

impl Features {
    /// The names used in scene files and on the command line, in RAY.H order.
    pub const NAMES: [(&'static str, Features); 4] = [
        ("diffuse", Features::DIFFUSE),
        ("specular", Features::SPECULAR),
        ("shadow", Features::SHADOW),
        ("reflections", Features::REFLECTIONS),
    ];

    /// Parses one feature name (`diffuse`, `specular`, `shadow`, `reflections`).
    pub fn from_feature_name(name: &str) -> Option<Features> {
        Self::NAMES
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|&(_, f)| f)
    }

    /// The names of the features in the set, in RAY.H order.
    pub fn names(self) -> Vec<&'static str> {
        Self::NAMES
            .iter()
            .filter(|(_, f)| self.contains(*f))
            .map(|&(n, _)| n)
            .collect()
    }
}

/// Port of `class Vector`: an origin (`X,Y,Z`) and a direction (`dX,dY,dZ`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vector<R> {
    /// `X`
    pub x: R,
    /// `Y`
    pub y: R,
    /// `Z`
    pub z: R,
    /// `dX`
    pub dx: R,
    /// `dY`
    pub dy: R,
    /// `dZ`
    pub dz: R,
}

impl<R: Real> Vector<R> {
    /// Port of the `Vector` constructor.
    #[inline(always)]
    pub fn new(x: R, y: R, z: R, dx: R, dy: R, dz: R) -> Self {
        Vector {
            x,
            y,
            z,
            dx,
            dy,
            dz,
        }
    }

    /// Port of `Vector::Length`: `sqrt(dX*dX+dY*dY+dZ*dZ)`, summed left to right.
    #[inline(always)]
    pub fn length(self) -> R {
        ((self.dx * self.dx + self.dy * self.dy) + self.dz * self.dz).sqrt()
    }

    /// Port of `Vector::operator*(Coord f)`: the direction scaled by `f`
    /// (`f*dX`), the origin kept.
    #[inline(always)]
    pub fn scale(self, f: R) -> Self {
        Vector::new(
            self.x,
            self.y,
            self.z,
            f * self.dx,
            f * self.dy,
            f * self.dz,
        )
    }

    /// Port of `Vector::operator^(Coord f)`, the point `V(t)`: the origin
    /// moved to `X + f*dX/N` (that is `(f*dX)/N`), the direction kept as it
    /// is, NOT normalised.
    #[inline(always)]
    pub fn advance(self, f: R) -> Self {
        let n = self.length();
        Vector::new(
            self.x + (f * self.dx) / n,
            self.y + (f * self.dy) / n,
            self.z + (f * self.dz) / n,
            self.dx,
            self.dy,
            self.dz,
        )
    }

    /// Port of `Vector::operator*(Vector V)`, the scalar product of the
    /// directions: `(dX*V.dX + dY*V.dY) + dZ*V.dZ`.
    #[inline(always)]
    pub fn dot(self, v: Self) -> R {
        (self.dx * v.dx + self.dy * v.dy) + self.dz * v.dz
    }

    /// Port of `Vector::operator+`: directions added, origin of `self` kept.
    #[inline(always)]
    pub fn plus(self, v: Self) -> Self {
        Vector::new(
            self.x,
            self.y,
            self.z,
            self.dx + v.dx,
            self.dy + v.dy,
            self.dz + v.dz,
        )
    }

    /// Port of `Vector::operator-(Vector V)`: directions subtracted, origin
    /// of `self` kept.
    #[inline(always)]
    pub fn minus(self, v: Self) -> Self {
        Vector::new(
            self.x,
            self.y,
            self.z,
            self.dx - v.dx,
            self.dy - v.dy,
            self.dz - v.dz,
        )
    }

    /// Port of `Vector::operator!`, the "norm": each direction component
    /// divided by `N` (`dX/N`), the origin kept. Not `v * (1/N)`.
    #[inline(always)]
    pub fn unit(self) -> Self {
        let n = self.length();
        Vector::new(
            self.x,
            self.y,
            self.z,
            self.dx / n,
            self.dy / n,
            self.dz / n,
        )
    }

    /// Port of unary `Vector::operator-`: the direction negated.
    #[inline(always)]
    pub fn negated(self) -> Self {
        Vector::new(self.x, self.y, self.z, -self.dx, -self.dy, -self.dz)
    }
}

/// Port of `class Color`: red, green, blue as `Col`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Color<R> {
    /// `R`
    pub r: R,
    /// `G`
    pub g: R,
    /// `B`
    pub b: R,
}

impl<R: Real> Color<R> {
    /// Port of the `Color` constructor.
    #[inline(always)]
    pub fn new(r: R, g: R, b: R) -> Self {
        Color { r, g, b }
    }

    /// Port of `Color::operator+`.
    #[inline(always)]
    pub fn plus(self, c: Self) -> Self {
        Color::new(self.r + c.r, self.g + c.g, self.b + c.b)
    }

    /// Port of `Color::operator*(Col f)`: `Color(f*R, f*G, f*B)`.
    #[inline(always)]
    pub fn scale(self, f: R) -> Self {
        Color::new(f * self.r, f * self.g, f * self.b)
    }

    /// Port of `Color::GrayScale`: `Col W=0.39*R+0.50*G+0.11*B` computed in
    /// `double` and rounded once to `Col`, then `min(255,W)`.
    #[inline]
    pub fn gray_scale(self) -> R {
        let w = 0.39 * self.r.to_f64() + 0.50 * self.g.to_f64() + 0.11 * self.b.to_f64();
        c_min(R::from_f64(255.0), R::from_f64(w))
    }

    /// The grey-mode screen and TGA byte: `ScreenLine[X] = I.GrayScale()`,
    /// a `Col` stored in a `char`.
    ///
    /// As the reference compiler builds it: a computed `W` is converted at
    /// run time (`cvttss2si`, then the low byte), but when `min(255,W)`
    /// takes its constant branch (`W > 255`) the compiler folds
    /// `(char)255.0f` to 127, saturating to the range of `signed char`.
    /// So pixels brighter than 255 come out mid-grey (127), not white: a
    /// quirk of the reference, kept because its bytes are the target.
    #[inline]
    pub fn gray_byte(self) -> u8 {
        let w =
            R::from_f64(0.39 * self.r.to_f64() + 0.50 * self.g.to_f64() + 0.11 * self.b.to_f64());
        if R::from_f64(255.0) < w {
            i8::MAX as u8
        } else {
            w.to_c_int() as u8
        }
    }

    /// The three TGA bytes of a colour-mode pixel, B, G, R:
    /// `TGALine[3*X] = min(255,(int) I.B)` etc., stored in a `char`.
    #[inline]
    pub fn tga_bgr(self) -> [u8; 3] {
        let byte = |c: R| c_min(255, c.to_c_int()) as u8;
        [byte(self.b), byte(self.g), byte(self.r)]
    }
}

/// Port of `class Point` and its descendants: one object of the scene with
/// its material (the constructor arguments of `Sphere` / `Plane`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Object<R> {
    /// Sphere or plane.
    pub shape: Shape<R>,
    /// `Point::C`, the object colour (used by the diffuse term).
    pub color: Color<R>,
    /// `Rd`, diffuse reflection factor (default 0.9).
    pub rd: R,
    /// `Rs`, specular reflection factor (default 0).
    pub rs: R,
    /// `Rr`, reflection factor (default 0).
    pub rr: R,
    /// `MaxRef`, maximum number of reflections (default 0).
    pub max_ref: i32,
    /// `MakeShadow`: whether the object casts shadows (default true).
    pub make_shadow: bool,
}

/// A light: the origin of the `Vector` passed to `Scene::AddLight` (its
/// direction is never used) and `LightColor`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light<R> {
    /// `LightV[i].X, .Y, .Z`.
    pub position: [R; 3],
    /// `LightColor[i]`.
    pub color: Color<R>,
}

/// `MAX_LIGHT` of RAYOBJ.H.
pub const MAX_LIGHT: usize = 10;

/// Watches `Scene::Ray` and `Scene::ClosestIntersect` at work, for tools
/// that explain a pixel (`vesaray inspect`).
///
/// Every method has an empty default; [`NoObserver`] keeps them all, so
/// [`World::ray`] compiles to the plain port. Observers receive values the
/// port has already computed and cannot change them.
pub trait TraceObserver<R: Real> {
    /// `Scene::Ray(N, V, f, I)` was entered with depth `n`, ray `v` and
    /// factor `f`.
    #[inline(always)]
    fn ray(&mut self, _n: i32, _v: &Vector<R>, _f: R) {}
    /// One `Intersect` call of `ClosestIntersect`: object `object` (index
    /// in declaration order) answered `t` (`NO_INTERSECTION` for a miss).
    /// `shadow` is the `ClosestIntersect` flag: objects without
    /// `MakeShadow` are not tested then.
    #[inline(always)]
    fn intersect(&mut self, _shadow: bool, _object: usize, _t: R) {}
    /// `ClosestIntersect` returned `tmin` and `ObjectMin`.
    #[inline(always)]
    fn closest(&mut self, _shadow: bool, _tmin: R, _object: Option<usize>) {}
    /// The hit point `P = V^t` and the unit normal `Un = !GetNormal(P)`.
    #[inline(always)]
    fn surface(&mut self, _object: usize, _p: &Vector<R>, _un: &Vector<R>) {}
    /// Light `light` begins: `Us`, from `P` to the light, unnormalised.
    #[inline(always)]
    fn light(&mut self, _light: usize, _us: &Vector<R>) {}
    /// The shadow test of the current light: the shadow ray `(!Us)^0.01`
    /// (its `ClosestIntersect` was reported just before), `Dist = |Us|`,
    /// and whether the light reaches `P`.
    #[inline(always)]
    fn shadow(&mut self, _ray: &Vector<R>, _dist: R, _lit: bool) {}
    /// The diffuse term: `Diff = (!Us)*Un`, the colour added
    /// (`((C*f)*Rd)*max(0,Diff)`) and `I` after the addition.
    #[inline(always)]
    fn diffuse(&mut self, _diff: R, _added: &Color<R>, _i: &Color<R>) {}
    /// The specular term: `Ur`, `Spec = (!Ur)*(-V)`, the colour added
    /// (`((LightColor*f)*Rs)*pow(max(0,Spec),20)`) and `I` after it.
    #[inline(always)]
    fn specular(&mut self, _ur: &Vector<R>, _spec: R, _added: &Color<R>, _i: &Color<R>) {}
    /// A reflection ray `Uw` (already moved by `^0.01`) is about to be
    /// traced with factor `f*Rr`.
    #[inline(always)]
    fn reflection(&mut self, _uw: &Vector<R>, _f: R) {}
    /// `Scene::Ray` of depth `n` returned; `i` is `I` now.
    #[inline(always)]
    fn ray_done(&mut self, _n: i32, _i: &Color<R>) {}
}

/// The observer that watches nothing: plain rendering.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl<R: Real> TraceObserver<R> for NoObserver {}

/// The geometry and light model of `class Scene`, ready to trace:
/// camera, ambient, lights and objects in declaration order (the order of
/// RAYOBJ.CPP's linked list, which decides ties).
#[derive(Debug, Clone, PartialEq)]
pub struct World<R> {
    /// `CameraX, CameraY, CameraZ`.
    pub camera: [R; 3],
    /// `Ambient`.
    pub ambient: Color<R>,
    /// `LightV` / `LightColor`, at most [`MAX_LIGHT`].
    pub lights: Vec<Light<R>>,
    /// The linked list of `Point`s from `Head` to `Trail`.
    pub objects: Vec<Object<R>>,
    /// RAY.H's switches.
    pub features: Features,
}

impl<R: Real> World<R> {
    /// Port of `Scene::ClosestIntersect`: the smallest `t` over the objects
    /// in declaration order (only shadow casters when `shadow` is set), with
    /// `t < tmin && t > 0`, so the first declared object wins ties. Returns
    /// `(tmin, index of ObjectMin)`.
    #[inline]
    pub fn closest_intersect(&self, v: &Vector<R>, shadow: bool) -> (R, Option<usize>) {
        self.closest_intersect_observed(v, shadow, &mut NoObserver)
    }

    /// [`closest_intersect`](Self::closest_intersect), reporting each
    /// `Intersect` call and the result to `obs`. The same operations in
    /// the same order: with [`NoObserver`] it compiles to the same code.
    #[inline(always)]
    pub fn closest_intersect_observed<O: TraceObserver<R>>(
        &self,
        v: &Vector<R>,
        shadow: bool,
        obs: &mut O,
    ) -> (R, Option<usize>) {
        let mut tmin = R::NO_INTERSECTION;
        let mut hit = None;
        for (i, object) in self.objects.iter().enumerate() {
            if !shadow || object.make_shadow {
                let t = object.shape.intersect(v);
                obs.intersect(shadow, i, t);
                if t < tmin && t > R::ZERO {
                    tmin = t;
                    hit = Some(i);
                }
            }
        }
        obs.closest(shadow, tmin, hit);
        (tmin, hit)
    }

    /// Port of `Scene::Ray(N, V, f, I)`: adds to `i` the light that ray `v`
    /// carries at recursion depth `n` with attenuation `f`.
    #[inline]
    pub fn ray(&self, n: i32, v: Vector<R>, f: R, i: &mut Color<R>) {
        self.ray_observed(n, v, f, i, &mut NoObserver);
    }

    /// [`ray`](Self::ray), telling `obs` every step: the intersection
    /// tests, the hit point and normal, each light's shadow ray, `Diff`,
    /// `Spec` and the colour added, and each reflection ray (recursively).
    ///
    /// The observer only looks: every floating-point operation of the
    /// port is performed exactly as in [`ray`](Self::ray) (which is this
    /// function with [`NoObserver`]), in the same order.
    pub fn ray_observed<O: TraceObserver<R>>(
        &self,
        n: i32,
        v: Vector<R>,
        f: R,
        i: &mut Color<R>,
        obs: &mut O,
    ) {
        obs.ray(n, &v, f);
        let (t, hit) = self.closest_intersect_observed(&v, false, obs);
        if let Some(index) = hit.filter(|_| self.features.contains(Features::DIFFUSE)) {
            self.shade(n, v, f, (t, index), i, obs);
        }
        obs.ray_done(n, i);
    }

    /// The rest of `Scene::Ray` for ray `v` that hit object `index` at
    /// `t` (with `#define Diffuse`): the lights, then the reflection.
    #[inline(always)]
    fn shade<O: TraceObserver<R>>(
        &self,
        n: i32,
        v: Vector<R>,
        f: R,
        (t, index): (R, usize),
        i: &mut Color<R>,
        obs: &mut O,
    ) {
        let object = &self.objects[index];
        let p = v.advance(t);
        let un = object.shape.normal(&p).unit();
        obs.surface(index, &p, &un);
        let offset = R::from_f64(0.01);
        for (l, light) in self.lights.iter().enumerate() {
            let us = towards_light(&p, light);
            obs.light(l, &us);
            if self.features.contains(Features::SHADOW) {
                let shadow_ray = us.unit().advance(offset);
                let (tshadow, blocker) = self.closest_intersect_observed(&shadow_ray, true, obs);
                let dist = us.length();
                let lit = blocker.is_none() || tshadow > dist;
                obs.shadow(&shadow_ray, dist, lit);
                if !lit {
                    continue;
                }
            }
            let diff = us.unit().dot(un);
            let added = diffuse_term(object, f, diff);
            *i = i.plus(added);
            obs.diffuse(diff, &added, i);
            if self.features.contains(Features::SPECULAR) && n == 0 && object.rs > R::ZERO {
                let (ur, spec) = highlight(un, us, v);
                let added = specular_term(light, object, f, c_max(R::ZERO, spec).pow20());
                *i = i.plus(added);
                obs.specular(&ur, spec, &added, i);
            }
        }
        if self.features.contains(Features::REFLECTIONS)
            && n < object.max_ref
            && object.rr > R::ZERO
        {
            let uw = reflected(v, un).advance(offset);
            let fr = f * object.rr;
            obs.reflection(&uw, fr);
            self.ray_observed(n + 1, uw, fr, i, obs);
        }
    }

    /// The primary ray of `RayTrace` for screen column `x` and world height
    /// `z` (`Z` runs from `GetMaxY` down to 1): `!Vector(Camera,
    /// X-CameraX, 0-CameraY, Z-CameraZ)`.
    #[inline]
    pub fn primary_ray(&self, x: i32, z: i32) -> Vector<R> {
        let [cx, cy, cz] = self.camera;
        Vector::new(
            cx,
            cy,
            cz,
            R::from_i32(x) - cx,
            R::ZERO - cy,
            R::from_i32(z) - cz,
        )
        .unit()
    }

    /// The true colour of one pixel: `Color I=Ambient; Ray(0,!V,1.0,I);`.
    #[inline]
    pub fn pixel(&self, x: i32, z: i32) -> Color<R> {
        let mut i = self.ambient;
        self.ray(0, self.primary_ray(x, z), R::ONE, &mut i);
        i
    }
}

/// The one seam for tracing: the true colour of pixel `(X, Z)`, from
/// something that may be shared between threads. [`World`] is the plain
/// port; the fast tracer (`paths::fast::FastTracer`) implements it too,
/// its rows by packets of rays where it can. Every implementation gives
/// the port's values (or, for the robust kernel, says it does not).
pub trait Tracer<R>: Sync {
    /// The colour of column `x` at world height `z`.
    fn pixel(&self, x: i32, z: i32) -> Color<R>;
    /// The colours of row `z`, one per column.
    fn row_into(&self, z: i32, row: &mut [Color<R>]) {
        for (x, c) in row.iter_mut().enumerate() {
            *c = self.pixel(x as i32, z);
        }
    }
    /// The colour of every pixel, when the source knows them all to be
    /// this one (`None`: they have to be traced). A source that gives
    /// `Some(c)` gives `c` for every pixel of every row.
    fn uniform(&self) -> Option<Color<R>> {
        None
    }
    /// [`row_into`](Self::row_into), and the row's `bytes`.
    fn row_into_prepared(&self, z: i32, row: &mut [Color<R>], bytes: RowBytes<'_>)
    where
        R: Real,
    {
        self.row_into(z, row);
        bytes.fill(row);
    }
}

impl<R: Real> Tracer<R> for World<R> {
    #[inline]
    fn pixel(&self, x: i32, z: i32) -> Color<R> {
        World::pixel(self, x, z)
    }
}

#[cfg(test)]
mod tests;
