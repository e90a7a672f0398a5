//! The light model of `Scene::Ray` for a packet's lanes: each light's diffuse and specular terms, the shadow test where they change a lane, the normals and the reflected rays.

use super::*;

impl FastTracer<f32, Listing> {
    /// The light `light_index` adds to the lanes of `out` at `surface`:
    /// the diffuse and specular terms, where they change a lane the
    /// shadow test, and the sum where the light is not blocked.
    #[inline(always)]
    pub(super) fn light_lanes(
        &self,
        light_index: usize,
        surface: &Surface<'_>,
        out: &mut [L; 3],
        no_neg_zero: bool,
    ) {
        let Surface {
            p,
            un,
            fr,
            specular,
            active,
            ..
        } = *surface;
        let light = &self.world().lights[light_index];
        let offset = splat(0.01f32);
        let us = Rays {
            dx: sub(splat(light.position[0]), p.x),
            dy: sub(splat(light.position[1]), p.y),
            dz: sub(splat(light.position[2]), p.z),
            ..*p
        };
        let usu = us.unit();
        let diff = usu.dot(un);
        let m = map1(diff, |d| if 0.0 > d { 0.0 } else { d });
        let mut j = [
            add(out[0], mul(m, fr[0])),
            add(out[1], mul(m, fr[1])),
            add(out[2], mul(m, fr[2])),
        ];
        if specular.iter().any(|&s| s) {
            self.highlight_lanes(light, &us, surface, &mut j, no_neg_zero);
        }
        let mut need = [false; LANES];
        let mut any_need = false;
        for k in 0..LANES {
            need[k] = active[k]
                & ((j[0][k].to_bits() != out[0][k].to_bits())
                    | (j[1][k].to_bits() != out[1][k].to_bits())
                    | (j[2][k].to_bits() != out[2][k].to_bits()));
            any_need |= need[k];
        }
        if !any_need {
            return;
        }
        if self.plan().shadow {
            let sv = usu.advance(offset);
            let dist = us.length();
            let blocked = self.any_hit_lanes(light_index, &sv, &dist, &need);
            for k in 0..LANES {
                need[k] &= !blocked[k];
            }
        }
        for c in 0..3 {
            for k in 0..LANES {
                out[c][k] = if need[k] { j[c][k] } else { out[c][k] };
            }
        }
    }

    /// The specular highlight of `light` (`us` the ray towards it) added
    /// to the lanes of `j` that have one.
    #[inline(always)]
    pub(super) fn highlight_lanes(
        &self,
        light: &crate::ray::trace::Light<f32>,
        us: &Rays,
        surface: &Surface<'_>,
        j: &mut [L; 3],
        no_neg_zero: bool,
    ) {
        let Surface {
            un,
            neg_v,
            o,
            f,
            specular,
            ..
        } = *surface;
        let two = splat(2.0);
        let ur = un.scale(two);
        let ur = ur.scale(us.dot(un));
        let ur = Rays {
            dx: sub(ur.dx, us.dx),
            dy: sub(ur.dy, us.dy),
            dz: sub(ur.dz, us.dz),
            ..ur
        };
        let mut pw = [0.0f32; LANES];
        let mut pw_zero = true;
        // Most packets have no highlight: where no specular
        // lane can reach `POW20_ZERO_BELOW` (`dark_lanes`,
        // without dividing), `!Ur` and the power are skipped
        // and the power is 0 in every lane, as it would be.
        if !dark_lanes(&ur, neg_v, specular) {
            let spec = ur.unit().dot(neg_v);
            let ms = map1(spec, |s| if 0.0 > s { 0.0 } else { s });
            let mut lit = [false; LANES];
            for k in 0..LANES {
                lit[k] = specular[k]
                    & not_greater(
                        <f32 as crate::paths::fast::FastReal>::POW20_ZERO_BELOW,
                        ms[k],
                    );
            }
            if lit.iter().any(|&l| l) {
                pw = pow20_lanes(&ms, &lit);
                pw_zero = false;
            }
        }
        let lc = [light.color.r, light.color.g, light.color.b];
        // A power of 0 in every lane adds nothing: at depth 0
        // (the only one with highlights) `f` is 1, so a lane
        // adds `0 * (rs * lc)` (`1 * lc = lc` exactly), which
        // is `±0` when `rs <= 1e18` and `|lc| <= 1e18` (the
        // product is finite), and `j + ±0 = j` when `j` is
        // not `-0` (`no_neg_zero`).
        let mut adds = !pw_zero || !no_neg_zero || !lc.iter().all(|c| c.abs() <= 1e18);
        if !adds {
            for k in 0..LANES {
                // `rs > 0` in a specular lane: not NaN.
                adds |= specular[k] & (o.rs[k] > 1e18);
            }
        }
        for c in 0..if adds { 3 } else { 0 } {
            let s = mul(pw, mul(o.rs, mul(*f, splat(lc[c]))));
            for k in 0..LANES {
                j[c][k] = if specular[k] { j[c][k] + s[k] } else { j[c][k] };
            }
        }
    }
}

/// The lanes' hit points of one depth, as the lights see them.
pub(super) struct Surface<'a> {
    /// The hit points `P`.
    pub(super) p: &'a Rays,
    /// `UN`, the unit normals at `P`.
    pub(super) un: &'a Rays,
    /// `-V`.
    pub(super) neg_v: &'a Rays,
    /// The hit objects' values.
    pub(super) o: &'a ObjLanes,
    /// `ObjColor*f*Rd`, channel by channel.
    pub(super) fr: &'a [L; 3],
    /// The attenuation `f`.
    pub(super) f: &'a L,
    /// The lanes with a specular highlight.
    pub(super) specular: &'a M,
    /// The lanes that hit an object.
    pub(super) active: &'a M,
}

/// `UN`: the unit normals at the hit points `p` on the objects of `o`
/// (`uniform`: every lane hit `first`).
#[inline(always)]
pub(super) fn normal_lanes(
    first: &crate::ray::trace::Object<f32>,
    uniform: bool,
    o: &ObjLanes,
    p: &Rays,
) -> Rays {
    match first.shape {
        // Every lane's normal is this plane's `(A, B, C)`: its
        // unit vector once, the same operations as in each lane.
        Shape::Plane { normal, .. } if uniform => {
            let u = Vector::new(0.0, 0.0, 0.0, normal[0], normal[1], normal[2]).unit();
            Rays {
                dx: splat(u.dx),
                dy: splat(u.dy),
                dz: splat(u.dz),
                ..*p
            }
        }
        _ => {
            let mut nrm = *p;
            for k in 0..LANES {
                if o.sphere[k] {
                    nrm.dx[k] = p.x[k] - o.a[0][k];
                    nrm.dy[k] = p.y[k] - o.a[1][k];
                    nrm.dz[k] = p.z[k] - o.a[2][k];
                } else {
                    nrm.dx[k] = o.a[0][k];
                    nrm.dy[k] = o.a[1][k];
                    nrm.dz[k] = o.a[2][k];
                }
            }
            nrm.unit()
        }
    }
}

/// `UW = -UN*2*(V*UN)+V` in lanes: the reflection of the rays `v` off
/// the surfaces with normals `un`.
#[inline(always)]
pub(super) fn reflected_lanes(v: &Rays, un: &Rays) -> Rays {
    let neg_un = Rays {
        dx: map1(un.dx, |x| -x),
        dy: map1(un.dy, |x| -x),
        dz: map1(un.dz, |x| -x),
        ..*un
    };
    let uw = neg_un.scale(splat(2.0)).scale(v.dot(un));
    Rays {
        dx: add(uw.dx, v.dx),
        dy: add(uw.dy, v.dy),
        dz: add(uw.dz, v.dz),
        ..uw
    }
}
