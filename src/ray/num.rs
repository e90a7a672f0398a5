//! The numbers the listing's expressions are written over: one ray's
//! ([`Real`]: `f32`, `f64`, the cost model's counting type) or a group of
//! rays side by side (lanes: `[f32; N]`, `[f64; N]`, and the fast path's
//! 256-bit registers).
//!
//! Each expression of the listing (`Sphere::Intersect`, `Plane::Intersect`,
//! the shadow test, ...) is written once, generic over [`Num`]; the port
//! calls it with its `Coord`, the fast path with lanes. Every operation
//! here is one IEEE operation per lane (never `mul_add`), so a lane holds
//! the bits one ray would.

use super::real::{not_greater, Real};

/// The outcome of a comparison: one `bool`, or one per lane.
pub trait Truth: Copy {
    /// Lane by lane `self && other` (without a branch).
    fn and(self, other: Self) -> Self;
    /// Whether some lane is true.
    fn any(self) -> bool;
}

impl Truth for bool {
    #[inline(always)]
    fn and(self, other: bool) -> bool {
        self & other
    }
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
}

impl<const N: usize> Truth for [bool; N] {
    #[inline(always)]
    fn and(mut self, other: Self) -> Self {
        for k in 0..N {
            self[k] &= other[k];
        }
        self
    }
    #[inline(always)]
    fn any(self) -> bool {
        let mut any = false;
        for x in self {
            any |= x;
        }
        any
    }
}

/// A number of the listing's expressions: one `Coord` or lanes of them.
///
/// The comparisons are IEEE's: false where a NaN takes part (so
/// [`Num::not_greater`] is true there).
pub trait Num: Copy {
    /// What a comparison gives.
    type Truth: Truth;
    /// `0` in every lane.
    const ZERO: Self;
    /// `NO_INTERSECTION` as `Coord` in every lane ([`Real::NO_INTERSECTION`]).
    const NO_INTERSECTION: Self;
    /// `a + b`.
    fn add(self, b: Self) -> Self;
    /// `a - b`.
    fn sub(self, b: Self) -> Self;
    /// `a * b`.
    fn mul(self, b: Self) -> Self;
    /// `a / b`.
    fn div(self, b: Self) -> Self;
    /// `-a`.
    fn neg(self) -> Self;
    /// `sqrt(a)`, correctly rounded.
    fn sqrt(self) -> Self;
    /// `a > b`.
    fn gt(self, b: Self) -> Self::Truth;
    /// `a < b`.
    fn lt(self, b: Self) -> Self::Truth;
    /// `a != b` (true on NaN).
    fn ne(self, b: Self) -> Self::Truth;
    /// `!(a > b)`: [`not_greater`].
    fn not_greater(self, b: Self) -> Self::Truth;
    /// `c ? a : b`, lane by lane, without a branch.
    fn select(c: Self::Truth, a: Self, b: Self) -> Self;
    /// The listing's `min(a,b)` macro, `a < b ? a : b` (the second on
    /// NaN: [`super::real::c_min`]).
    #[inline(always)]
    fn c_min(self, b: Self) -> Self {
        Self::select(self.lt(b), self, b)
    }
}

impl<R: Real> Num for R {
    type Truth = bool;
    const ZERO: Self = R::ZERO;
    const NO_INTERSECTION: Self = R::NO_INTERSECTION;
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        self + b
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        self - b
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        self * b
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        self / b
    }
    #[inline(always)]
    fn neg(self) -> Self {
        -self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Real::sqrt(self)
    }
    #[inline(always)]
    fn gt(self, b: Self) -> bool {
        self > b
    }
    #[inline(always)]
    fn lt(self, b: Self) -> bool {
        self < b
    }
    #[inline(always)]
    fn ne(self, b: Self) -> bool {
        self != b
    }
    #[inline(always)]
    fn not_greater(self, b: Self) -> bool {
        not_greater(self, b)
    }
    #[inline(always)]
    fn select(c: bool, a: Self, b: Self) -> Self {
        if c {
            a
        } else {
            b
        }
    }
}

/// Lanes: each operation lane by lane, as loops the compiler turns into
/// vector instructions.
impl<T: Num<Truth = bool>, const N: usize> Num for [T; N] {
    type Truth = [bool; N];
    const ZERO: Self = [T::ZERO; N];
    const NO_INTERSECTION: Self = [T::NO_INTERSECTION; N];
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        lanes2(self, b, T::add)
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        lanes2(self, b, T::sub)
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        lanes2(self, b, T::mul)
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        lanes2(self, b, T::div)
    }
    #[inline(always)]
    fn neg(mut self) -> Self {
        for x in &mut self {
            *x = x.neg();
        }
        self
    }
    #[inline(always)]
    fn sqrt(mut self) -> Self {
        for x in &mut self {
            *x = x.sqrt();
        }
        self
    }
    #[inline(always)]
    fn gt(self, b: Self) -> [bool; N] {
        truths(self, b, T::gt)
    }
    #[inline(always)]
    fn lt(self, b: Self) -> [bool; N] {
        truths(self, b, T::lt)
    }
    #[inline(always)]
    fn ne(self, b: Self) -> [bool; N] {
        truths(self, b, T::ne)
    }
    #[inline(always)]
    fn not_greater(self, b: Self) -> [bool; N] {
        truths(self, b, T::not_greater)
    }
    #[inline(always)]
    fn select(c: [bool; N], mut a: Self, b: Self) -> Self {
        for k in 0..N {
            a[k] = T::select(c[k], a[k], b[k]);
        }
        a
    }
}

/// `f` lane by lane.
#[inline(always)]
fn lanes2<T: Copy, const N: usize>(mut a: [T; N], b: [T; N], f: impl Fn(T, T) -> T) -> [T; N] {
    for k in 0..N {
        a[k] = f(a[k], b[k]);
    }
    a
}

/// The comparison `f` lane by lane.
#[inline(always)]
fn truths<T: Copy, const N: usize>(a: [T; N], b: [T; N], f: impl Fn(T, T) -> bool) -> [bool; N] {
    let mut out = [false; N];
    for k in 0..N {
        out[k] = f(a[k], b[k]);
    }
    out
}

/// `a.X*b.X + a.Y*b.Y + a.Z*b.Z`, grouped as the listing's
/// `Vector::operator*` (`(x + y) + z`).
#[inline(always)]
pub fn dot3<T: Num>(a: [T; 3], b: [T; 3]) -> T {
    a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2]))
}
