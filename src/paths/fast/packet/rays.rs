//! A packet's rays (`Rays`, lane by lane `Vector`s with the listing's vector operations) and its objects' material values in lanes (`ObjLanes`).

use super::*;

/// [`LANES`] `Vector`s, component by component.
#[derive(Clone, Copy)]
pub(super) struct Rays {
    pub(super) x: L,
    pub(super) y: L,
    pub(super) z: L,
    pub(super) dx: L,
    pub(super) dy: L,
    pub(super) dz: L,
}

impl Rays {
    /// The origins `X, Y, Z`.
    #[inline(always)]
    pub(super) fn origin(&self) -> [L; 3] {
        [self.x, self.y, self.z]
    }
    /// The directions `dX, dY, dZ`.
    #[inline(always)]
    pub(super) fn direction(&self) -> [L; 3] {
        [self.dx, self.dy, self.dz]
    }
    /// `Vector::Length`.
    #[inline(always)]
    pub(super) fn length(&self) -> L {
        map1(
            add(
                add(mul(self.dx, self.dx), mul(self.dy, self.dy)),
                mul(self.dz, self.dz),
            ),
            f32::sqrt,
        )
    }
    /// `!V`.
    #[inline(always)]
    pub(super) fn unit(&self) -> Rays {
        let n = self.length();
        Rays {
            dx: div(self.dx, n),
            dy: div(self.dy, n),
            dz: div(self.dz, n),
            ..*self
        }
    }
    /// `V^f`.
    #[inline(always)]
    pub(super) fn advance(&self, f: L) -> Rays {
        self.advance_by(f, self.length())
    }
    /// `V^f` where `n` is `V.Length()`, already computed (the same
    /// operations on the same values: the same bits).
    #[inline(always)]
    pub(super) fn advance_by(&self, f: L, n: L) -> Rays {
        Rays {
            x: add(self.x, div(mul(f, self.dx), n)),
            y: add(self.y, div(mul(f, self.dy), n)),
            z: add(self.z, div(mul(f, self.dz), n)),
            ..*self
        }
    }
    /// `V*W`.
    #[inline(always)]
    pub(super) fn dot(&self, w: &Rays) -> L {
        add(
            add(mul(self.dx, w.dx), mul(self.dy, w.dy)),
            mul(self.dz, w.dz),
        )
    }
    /// `V*f` (direction scaled by `f`: `f*dX`).
    #[inline(always)]
    pub(super) fn scale(&self, f: L) -> Rays {
        Rays {
            dx: mul(f, self.dx),
            dy: mul(f, self.dy),
            dz: mul(f, self.dz),
            ..*self
        }
    }
    #[inline(always)]
    pub(super) fn lane(&self, k: usize) -> Vector<f32> {
        Vector::new(
            self.x[k], self.y[k], self.z[k], self.dx[k], self.dy[k], self.dz[k],
        )
    }
}

/// An object's values gathered per lane.
#[derive(Clone, Copy, Default)]
pub(super) struct ObjLanes {
    pub(super) sphere: M,
    /// Sphere centre, or plane `A, B, C`.
    pub(super) a: [L; 3],
    pub(super) color: [L; 3],
    pub(super) rd: L,
    pub(super) rs: L,
    pub(super) rr: L,
    pub(super) max_ref: [i32; LANES],
}

impl ObjLanes {
    /// The values of `obj` in every lane.
    #[inline(always)]
    pub(super) fn splat(obj: &crate::ray::trace::Object<f32>) -> ObjLanes {
        let (sphere, a) = shape_values(obj);
        ObjLanes {
            sphere: [sphere; LANES],
            a: [splat(a[0]), splat(a[1]), splat(a[2])],
            color: [splat(obj.color.r), splat(obj.color.g), splat(obj.color.b)],
            rd: splat(obj.rd),
            rs: splat(obj.rs),
            rr: splat(obj.rr),
            max_ref: [obj.max_ref; LANES],
        }
    }

    /// Over `self` holding object `first`'s values in every lane: per
    /// lane, the values of object `hit[k]` where `active[k]`, `first`'s
    /// elsewhere. Only the lanes of other objects are written, one by one
    /// (a mask of the lanes of `first` says which): in the packets that
    /// hit several objects, most lanes still hit the first one's
    /// (many-1024's packet kernel 34.3M -> 31.5M instructions, where
    /// every lane was written; spreading each other object's values with
    /// selects over all lanes measured slower at every threshold tried).
    #[inline(always)]
    pub(super) fn gather_others(
        &mut self,
        objects: &[crate::ray::trace::Object<f32>],
        hit: &[u32; LANES],
        active: &M,
        first: usize,
    ) {
        let mut idx = [0u32; LANES];
        for k in 0..LANES {
            idx[k] = if active[k] { hit[k] } else { first as u32 };
        }
        let mut others = !lanes_where(&idx, first as u32);
        while others != 0 {
            let k = others.trailing_zeros() as usize;
            others &= others - 1;
            self.set_lane(&objects[idx[k] as usize], k);
        }
    }

    /// `obj`'s values in lane `k`.
    #[inline(always)]
    pub(super) fn set_lane(&mut self, obj: &crate::ray::trace::Object<f32>, k: usize) {
        let (sphere, a) = shape_values(obj);
        self.sphere[k] = sphere;
        for c in 0..3 {
            self.a[c][k] = a[c];
        }
        self.color[0][k] = obj.color.r;
        self.color[1][k] = obj.color.g;
        self.color[2][k] = obj.color.b;
        self.rd[k] = obj.rd;
        self.rs[k] = obj.rs;
        self.rr[k] = obj.rr;
        self.max_ref[k] = obj.max_ref;
    }
}

/// Whether `obj` is a sphere, and its centre (a sphere) or its normal
/// `A, B, C` (a plane): the shape's values [`ObjLanes`] holds.
#[inline(always)]
pub(super) fn shape_values(obj: &crate::ray::trace::Object<f32>) -> (bool, [f32; 3]) {
    match obj.shape {
        Shape::Sphere { center, .. } => (true, center),
        Shape::Plane { normal, .. } => (false, normal),
    }
}

// A mask of the lanes is a `u32`.
const _: () = assert!(LANES == 32, "a lane mask is a u32");

/// Bit `k` set where `idx[k] == i`: four lanes a comparison and a
/// `movmskps` on x86-64 (a loop of shifts and ors is not vectorised).
#[inline(always)]
pub(super) fn lanes_where(idx: &[u32; LANES], i: u32) -> u32 {
    let mut bits = 0u32;
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{
            _mm_castsi128_ps, _mm_cmpeq_epi32, _mm_loadu_si128, _mm_movemask_ps, _mm_set1_epi32,
        };
        for (q, four) in idx.chunks_exact(4).enumerate() {
            // SAFETY: SSE2 is part of x86_64; `four` holds four values,
            // an unaligned load.
            let m = unsafe {
                let eq = _mm_cmpeq_epi32(
                    _mm_loadu_si128(four.as_ptr().cast()),
                    _mm_set1_epi32(i as i32),
                );
                _mm_movemask_ps(_mm_castsi128_ps(eq)) as u32
            };
            bits |= m << (4 * q);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    for k in 0..LANES {
        bits |= ((idx[k] == i) as u32) << k;
    }
    bits
}

impl Default for Rays {
    fn default() -> Self {
        Rays {
            x: splat(0.0),
            y: splat(0.0),
            z: splat(0.0),
            dx: splat(0.0),
            dy: splat(0.0),
            dz: splat(0.0),
        }
    }
}
