use super::*;

fn v(x: f32, y: f32, z: f32, dx: f32, dy: f32, dz: f32) -> Vector<f32> {
    Vector::new(x, y, z, dx, dy, dz)
}

#[test]
fn unit_divides_where_normalize_multiplies() {
    // `!V` divides each component by N; glam's normalize multiplies by
    // 1/N. Find a direction where the two differ and check we divide.
    let mut found = false;
    for k in 1..200 {
        let d = v(0.0, 0.0, 0.0, k as f32 * 0.37 + 1.0, -3.0, 7.1);
        let n = d.length();
        let u = d.unit();
        assert_eq!(u.dx, d.dx / n);
        assert_eq!(u.dy, d.dy / n);
        assert_eq!(u.dz, d.dz / n);
        let g = glam::Vec3::new(d.dx, d.dy, d.dz).normalize();
        if g.x != u.dx || g.y != u.dy || g.z != u.dz {
            found = true;
        }
    }
    assert!(found, "normalize() and division never differed");
}

#[test]
fn advance_keeps_direction_unnormalised() {
    let w = v(1.0, 2.0, 3.0, 0.0, 0.0, 10.0).advance(0.01);
    assert_eq!((w.dx, w.dy, w.dz), (0.0, 0.0, 10.0));
    assert_eq!(w.z, 3.0 + (0.01f32 * 10.0) / 10.0);
}

#[test]
fn vector_ops_keep_left_origin() {
    let a = v(1.0, 2.0, 3.0, 1.0, 1.0, 1.0);
    let b = v(9.0, 9.0, 9.0, 2.0, 3.0, 4.0);
    assert_eq!(a.plus(b), v(1.0, 2.0, 3.0, 3.0, 4.0, 5.0));
    assert_eq!(a.minus(b), v(1.0, 2.0, 3.0, -1.0, -2.0, -3.0));
    assert_eq!(a.scale(2.0), v(1.0, 2.0, 3.0, 2.0, 2.0, 2.0));
    assert_eq!(a.negated(), v(1.0, 2.0, 3.0, -1.0, -1.0, -1.0));
}

#[test]
fn dot_sums_left_to_right() {
    // (1e8 + -1e8) + 1 = 1, whereas 1e8 + (-1e8 + 1) = 0 in f32.
    let a = v(0.0, 0.0, 0.0, 1e8, -1e8, 1.0);
    let one = v(0.0, 0.0, 0.0, 1.0, 1.0, 1.0);
    assert_eq!(a.dot(one), 1.0);
}

#[test]
fn ray_starting_inside_sphere_never_hits_it() {
    let r = v(0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
    assert_eq!(sphere_intersect([0.0, 0.0, 0.0], 5.0, &r), f32::INFINITY);
    // From outside, the near side is hit.
    let r = v(-10.0, 0.0, 0.0, 1.0, 0.0, 0.0);
    assert_eq!(sphere_intersect([0.0, 0.0, 0.0], 5.0, &r), 5.0);
    // Behind the observer: no hit.
    let r = v(10.0, 0.0, 0.0, 1.0, 0.0, 0.0);
    assert_eq!(sphere_intersect([0.0, 0.0, 0.0], 5.0, &r), f32::INFINITY);
}

#[test]
fn tangent_ray_misses_sphere() {
    // tdc2 == 0 is not a hit (strict `tdc2 > 0`).
    let r = v(-10.0, 5.0, 0.0, 1.0, 0.0, 0.0);
    assert_eq!(sphere_intersect([0.0, 0.0, 0.0], 5.0, &r), f32::INFINITY);
}

#[test]
fn plane_parallel_ray_misses_and_normal_is_never_flipped() {
    let r = v(0.0, 0.0, 5.0, 1.0, 0.0, 0.0);
    assert_eq!(plane_intersect([0.0, 0.0, 1.0], 0.0, &r), f32::INFINITY);
    let down = v(0.0, 0.0, 5.0, 0.0, 0.0, -1.0);
    assert_eq!(plane_intersect([0.0, 0.0, 1.0], 0.0, &down), 5.0);
    let plane: Shape<f32> = Shape::Plane {
        normal: [0.0, 0.0, 1.0],
        d: 0.0,
    };
    let n = plane.normal(&v(0.0, 0.0, -3.0, 0.0, 0.0, 0.0));
    assert_eq!((n.dx, n.dy, n.dz), (0.0, 0.0, 1.0));
}

fn sphere(x: f32, radius: f32, make_shadow: bool) -> Object<f32> {
    Object {
        shape: Shape::Sphere {
            center: [x, 10.0, 0.0],
            radius,
        },
        color: Color::new(100.0, 0.0, 0.0),
        rd: 0.9,
        rs: 0.0,
        rr: 0.0,
        max_ref: 0,
        make_shadow,
    }
}

/// `objects` seen from the origin, with no lights.
fn unlit(objects: Vec<Object<f32>>) -> World<f32> {
    World {
        camera: [0.0, 0.0, 0.0],
        ambient: Color::default(),
        lights: vec![],
        objects,
        features: Features::all(),
    }
}

#[test]
fn closest_intersect_first_declared_wins_ties() {
    let world = unlit(vec![sphere(0.0, 2.0, true), sphere(0.0, 2.0, true)]);
    let r = v(0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    assert_eq!(world.closest_intersect(&r, false), (8.0, Some(0)));
}

#[test]
fn shadow_test_skips_objects_without_make_shadow() {
    let world = unlit(vec![sphere(0.0, 2.0, false), sphere(0.0, 3.0, true)]);
    let r = v(0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    assert_eq!(world.closest_intersect(&r, false).1, Some(1));
    assert_eq!(world.closest_intersect(&r, true), (7.0, Some(1)));
}

#[test]
fn without_diffuse_a_pixel_is_the_ambient() {
    let mut world = World {
        camera: [0.0, 0.0, 0.0],
        ambient: Color::new(1.0, 2.0, 3.0),
        lights: vec![Light {
            position: [0.0, 0.0, 0.0],
            color: Color::new(200.0, 200.0, 200.0),
        }],
        objects: vec![sphere(0.0, 2.0, true)],
        features: Features::all() - Features::DIFFUSE,
    };
    let r = v(0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    let mut i = world.ambient;
    world.ray(0, r, 1.0, &mut i);
    assert_eq!(i, Color::new(1.0, 2.0, 3.0));
    world.features = Features::all();
    let mut i = world.ambient;
    world.ray(0, r, 1.0, &mut i);
    assert!(i.r > 1.0);
}

#[test]
fn tga_bytes_clamp_and_truncate() {
    let c = Color::new(300.7f32, 254.9, 0.2);
    assert_eq!(c.tga_bgr(), [0, 254, 255]);
}

#[test]
fn gray_scale_is_computed_in_double() {
    let c = Color::new(100.0f32, 50.0, 10.0);
    let w = (0.39 * 100.0 + 0.50 * 50.0 + 0.11 * 10.0) as f32;
    assert_eq!(c.gray_scale(), w);
    assert_eq!(c.gray_byte(), w as u8);
    // The constant branch of min(255,W) folds to (char)255.0f == 127.
    assert_eq!(Color::new(1000.0f32, 1000.0, 1000.0).gray_byte(), 127);
    // A computed value of 200 keeps its low byte.
    assert_eq!(Color::new(200.0f32, 200.0, 200.0).gray_byte(), 200);
}

#[test]
fn feature_names_round_trip() {
    for (name, f) in Features::NAMES {
        assert_eq!(Features::from_feature_name(name), Some(f));
    }
    assert_eq!(Features::all().names().len(), 4);
    assert_eq!(Features::from_feature_name("glossy"), None);
}

/// Edge values of the ends of `Sphere::Intersect` and `Plane::Intersect`:
/// zeros of both signs, 1, NaN, infinities, the least subnormal, a
/// value near the square root's rounding.
const END_EDGES: [f32; 9] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    1e-45,
    3.0,
];

/// The one-ray (branching) and lane (selecting) forms of the ends of
/// `Sphere::Intersect` and `Plane::Intersect`, and the shadow test in
/// lanes, give the same bits in every lane: on every pair of edge values
/// and on random bit patterns, in `f32` and `f64`.
#[test]
fn sphere_and_plane_ends_agree() {
    use crate::ray::num::Num;
    fn check<R: Real + Num<Truth = bool>>(a: [R; 8], b: [R; 8], bits: impl Fn(R) -> u64) {
        let (s, p, h) = (
            sphere_t_lanes(a, b),
            plane_t_lanes(a, b),
            blocks_within(a, b),
        );
        for k in 0..8 {
            assert_eq!(
                bits(s[k]),
                bits(sphere_t(a[k], b[k])),
                "{:?} {:?}",
                a[k],
                b[k]
            );
            assert_eq!(
                bits(p[k]),
                bits(plane_t(a[k], b[k])),
                "{:?} {:?}",
                a[k],
                b[k]
            );
            assert_eq!(h[k], blocks_within(a[k], b[k]), "{:?} {:?}", a[k], b[k]);
            // The listing: the caster at `t` is the blocker when `t` is
            // below `NO_INTERSECTION`, and the point is lit when there is
            // none or `tshadow > Dist`.
            let t = s[k];
            let lit = t >= <R as Real>::NO_INTERSECTION || t > b[k];
            assert_eq!(blocks_within(t, b[k]), !lit, "{:?} {:?}", t, b[k]);
        }
    }
    for (i, &x) in END_EDGES.iter().enumerate() {
        let a = [x; 8];
        let b: [f32; 8] = std::array::from_fn(|k| END_EDGES[(i + k) % END_EDGES.len()]);
        check(a, b, |v: f32| v.to_bits() as u64);
        check(a.map(f64::from), b.map(f64::from), f64::to_bits);
    }
    let mut rng = crate::test_rng::XorShift(0x2545_f491_4f6c_dd1d);
    for _ in 0..100_000 {
        let a: [f32; 8] = std::array::from_fn(|_| f32::from_bits(rng.next_u64() as u32));
        let b: [f32; 8] = std::array::from_fn(|_| f32::from_bits(rng.next_u64() as u32));
        check(a, b, |v: f32| v.to_bits() as u64);
        check(a.map(f64::from), b.map(f64::from), f64::to_bits);
    }
}
