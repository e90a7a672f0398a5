use super::*;
use crate::ray::trace::World;
use crate::scene::Scene;

#[test]
fn packets_equal_the_listing_on_figure1() {
    let world: World<f32> = Scene::figure1().world();
    let fast = FastTracer::<f32, Listing>::new(&world);
    for z in (1..=480).step_by(5) {
        // Packets from unaligned columns too.
        for x0 in (0..640).step_by(LANES + 8) {
            // The dispatched form, each form this CPU can run, and the
            // portable one give the same bits.
            let got = fast.packet(x0, z);
            let bits = |c: &[Color<f32>; LANES]| c.map(|c| [c.r, c.g, c.b].map(f32::to_bits));
            assert!(
                bits(&got) == bits(&fast.packet_generic(x0, z)),
                "({x0},{z})"
            );
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU supports AVX2.
                    let avx2 = unsafe { fast.packet_avx2(x0, z) };
                    assert!(bits(&got) == bits(&avx2), "({x0},{z})");
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU supports AVX-512F.
                    let avx512 = unsafe { fast.packet_avx512(x0, z) };
                    assert!(bits(&got) == bits(&avx512), "({x0},{z})");
                }
            }
            for (k, g) in got.iter().enumerate() {
                let want = world.pixel(x0 + k as i32, z);
                assert!(
                    g.r.to_bits() == want.r.to_bits()
                        && g.g.to_bits() == want.g.to_bits()
                        && g.b.to_bits() == want.b.to_bits(),
                    "({},{z}) {g:?} {want:?}",
                    x0 + k as i32
                );
            }
        }
    }
}

#[test]
fn avx2_is_preferred_and_a_forced_choice_needs_the_cpu() {
    use isa::{choose, Isa};
    assert_eq!(choose(None, true, true), Isa::Avx2);
    assert_eq!(choose(None, true, false), Isa::Avx2);
    assert_eq!(choose(None, false, true), Isa::Avx512);
    assert_eq!(choose(None, false, false), Isa::Portable);
    assert_eq!(choose(Some("avx512"), true, true), Isa::Avx512);
    assert_eq!(choose(Some("avx512"), true, false), Isa::Avx2);
    assert_eq!(choose(Some("avx2"), false, true), Isa::Avx512);
    assert_eq!(choose(Some("portable"), true, true), Isa::Portable);
    assert_eq!(choose(Some("sse9"), true, true), Isa::Avx2);
}

/// `(int)` of lanes is the C conversion of each, NaN and out of range
/// included.
#[test]
fn lane_conversion_is_the_c_conversion() {
    use crate::ray::real::Real;
    let special = [
        f32::NAN,
        -f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        2_147_483_648.0,
        2_147_483_520.0,
        -2_147_483_648.0,
        -2_147_483_904.0,
        -0.99,
        -1.0,
        0.99,
        255.999,
        1e12,
        -1e12,
        f32::MIN_POSITIVE,
    ];
    let mut rng = crate::test_rng::XorShift(0x9e37_79b9_7f4a_7c15);
    for round in 0..2000 {
        let mut l = [0.0f32; LANES];
        for (k, x) in l.iter_mut().enumerate() {
            *x = if round == 0 {
                special[k % special.len()]
            } else {
                f32::from_bits(rng.next_u64() as u32)
            };
        }
        let got = bytes::to_c_int_lanes(&l);
        for k in 0..LANES {
            assert_eq!(got[k], l[k].to_c_int(), "{:e}", l[k]);
        }
    }
}

/// A packet's bytes made from its lanes are `prepare_row`'s bytes of its
/// colours (Figure 1 and its mirror-free variant, several palettes).
#[test]
fn packet_bytes_are_prepare_rows_bytes() {
    use crate::ray::palette::CellIndexer;
    use crate::ray::raytrace::{prepare_row, Prepare};
    let world: World<f32> = Scene::figure1().world();
    let fast = FastTracer::<f32, Listing>::new(&world);
    let mut short = Vec::new();
    for (a, a0) in [(63, 10), (1, 0), (255, 255), (17, 3)] {
        let indexer = CellIndexer::new(a, a0);
        for z in (1..=480).step_by(7) {
            for x0 in (0..640).step_by(LANES) {
                let (mut colors, mut tga, mut cells) =
                    ([Color::default(); LANES], [0u8; 3 * LANES], [0u32; LANES]);
                // A short packet (a row's last) gives the first lanes of
                // the whole one, and leaves the rest alone.
                for n in [1, 13, LANES - 1] {
                    let (mut c, mut t, mut k) =
                        ([Color::default(); LANES], [7u8; 3 * LANES], [7u32; LANES]);
                    let out = bytes::PacketBytes {
                        indexer: &indexer,
                        colors: &mut c[..n],
                        tga: &mut t[..3 * n],
                        cells: &mut k[..n],
                    };
                    fast.packet_prepared(x0, z, out);
                    short.push((n, c, t, k));
                }
                let out = bytes::PacketBytes {
                    indexer: &indexer,
                    colors: &mut colors,
                    tga: &mut tga,
                    cells: &mut cells,
                };
                fast.packet_prepared(x0, z, out);
                for (n, c, t, k) in short.drain(..) {
                    let bits = |c: &[Color<f32>]| -> Vec<u32> {
                        c.iter()
                            .flat_map(|c| [c.r, c.g, c.b].map(f32::to_bits))
                            .collect()
                    };
                    assert!(bits(&c[..n]) == bits(&colors[..n]), "({x0},{z}) n {n}");
                    assert!(t[..3 * n] == tga[..3 * n] && t[3 * n..].iter().all(|&b| b == 7));
                    assert!(k[..n] == cells[..n] && k[n..].iter().all(|&b| b == 7));
                }
                let want = fast.packet(x0, z);
                let (mut want_tga, mut want_cells) = ([0u8; 3 * LANES], [0u32; LANES]);
                prepare_row(
                    &Prepare::Color(indexer),
                    &want,
                    &mut want_tga,
                    &mut want_cells,
                );
                let bits = |c: &[Color<f32>; LANES]| c.map(|c| [c.r, c.g, c.b].map(f32::to_bits));
                assert!(bits(&colors) == bits(&want), "({x0},{z})");
                assert!(tga == want_tga && cells == want_cells, "({x0},{z}) A {a}");
            }
        }
    }
}

/// Values that reach the edges of the intersection tests: signed zeros,
/// infinities, NaN, subnormals, and ordinary numbers.
fn edge_value(rng: &mut crate::test_rng::XorShift) -> f32 {
    const SPECIAL: [f32; 12] = [
        0.0,
        -0.0,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        1e-45,
        -1e-45,
        1.0,
        -1.0,
        3.0,
        -2.5,
        1e30,
    ];
    let r = rng.next_u64();
    match r % 4 {
        0 => SPECIAL[(r >> 8) as usize % SPECIAL.len()],
        1 => f32::from_bits((r >> 16) as u32),
        _ => ((r >> 11) as f64 / (1u64 << 53) as f64 * 8.0 - 4.0) as f32,
    }
}

/// `sphere_t` and `plane_t` without their skips: the port's one-ray
/// forms ([`crate::ray::trace::sphere_t`], [`crate::ray::trace::plane_t`])
/// in every lane.
fn sphere_t_every_lane(tpp: L, tdc2: L) -> L {
    std::array::from_fn(|k| crate::ray::trace::sphere_t(tpp[k], tdc2[k]))
}

fn plane_t_every_lane(num: L, denom: L) -> L {
    std::array::from_fn(|k| crate::ray::trace::plane_t(num[k], denom[k]))
}

/// The tests skip the square root or the division only where no lane that
/// counts can have a valid `t`, and give the listing's bits in every lane
/// that counts (edge values, random bits, lanes that count at random;
/// packets where a single lane may hit, so that both outcomes are met).
#[test]
fn skipped_sphere_and_plane_tests_are_misses() {
    let mut rng = crate::test_rng::XorShift(0x2545_f491_4f6c_dd1d);
    let (mut skipped, mut traced) = (0, 0);
    for round in 0..20_000 {
        let (mut a, mut b, mut care) = ([0.0f32; LANES], [0.0f32; LANES], [false; LANES]);
        // Few candidate lanes in most packets: skips happen.
        let lanes = if round % 2 == 0 { 1 } else { LANES };
        for k in 0..lanes {
            a[k] = edge_value(&mut rng);
            b[k] = edge_value(&mut rng);
            care[k] = !rng.next_u64().is_multiple_of(4);
        }
        for (got, want) in [
            (sphere_t(a, b, &care), sphere_t_every_lane(a, b)),
            (plane_t(a, b, &care), plane_t_every_lane(a, b)),
        ] {
            match got {
                None => skipped += 1,
                Some(_) => traced += 1,
            }
            let got = got.unwrap_or([f32::INFINITY; LANES]);
            for k in 0..LANES {
                assert!(
                    !care[k] || got[k].to_bits() == want[k].to_bits(),
                    "lane {k}: ({:e}, {:e}) gives {:e}, not {:e}",
                    a[k],
                    b[k],
                    got[k],
                    want[k]
                );
            }
        }
    }
    assert!(skipped > 5000 && traced > 5000, "{skipped} {traced}");
}

/// A lane `dark_lanes` calls dark has no highlight: `max(0, !Ur * -V)` is
/// under `POW20_ZERO_BELOW` (vectors around the bound's edge, of every
/// magnitude, and edge values); and the bound is not empty.
#[test]
fn dark_lanes_have_no_highlight() {
    let mut rng = crate::test_rng::XorShift(0x9e37_79b9_7f4a_7c15);
    let below = <f32 as super::super::FastReal>::POW20_ZERO_BELOW;
    let (mut dark, mut undecided) = (0, 0);
    for round in 0..20_000 {
        let mut ur = Rays::default();
        let mut neg_v = Rays::default();
        for k in 0..LANES {
            // A unit `-V`, and `Ur` at a cosine near the bound with it,
            // scaled by a power of ten from 1e-20 to 1e20.
            let w = [rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() - 0.5];
            let wn = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            let w = w.map(|c| c / wn);
            let p = [rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() - 0.5];
            let pw = p[0] * w[0] + p[1] * w[1] + p[2] * w[2];
            let p = [0, 1, 2].map(|i| p[i] - pw * w[i]);
            let pn = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            let cos = 0.01 * (rng.unit() - 0.3);
            let sin = (1.0 - cos * cos).sqrt();
            let scale = 10f64.powi((rng.next_u64() % 41) as i32 - 20);
            let r = [0, 1, 2].map(|i| (cos * w[i] + sin * p[i] / pn) * scale);
            let mut r = r.map(|c| c as f32);
            let mut w = w.map(|c| c as f32);
            if round % 10 == 0 {
                // Edge values in one component.
                r[(rng.next_u64() % 3) as usize] = edge_value(&mut rng);
                w[(rng.next_u64() % 3) as usize] = edge_value(&mut rng);
            }
            (ur.dx[k], ur.dy[k], ur.dz[k]) = (r[0], r[1], r[2]);
            (neg_v.dx[k], neg_v.dy[k], neg_v.dz[k]) = (w[0], w[1], w[2]);
        }
        let spec = ur.unit().dot(&neg_v);
        for k in 0..LANES {
            let mut one = [false; LANES];
            one[k] = true;
            let ms = if 0.0 > spec[k] { 0.0 } else { spec[k] };
            let lit = not_greater(below, ms);
            if dark_lanes(&ur, &neg_v, &one) {
                dark += 1;
                assert!(
                    !lit,
                    "Ur ({:e},{:e},{:e}) -V ({:e},{:e},{:e}): Spec {:e}",
                    ur.dx[k], ur.dy[k], ur.dz[k], neg_v.dx[k], neg_v.dy[k], neg_v.dz[k], spec[k]
                );
            } else if !lit {
                undecided += 1;
            }
        }
        assert!(dark_lanes(&ur, &neg_v, &[false; LANES]));
    }
    // Most lanes below 0.004 are proved dark, and some between the
    // bound and the threshold are not.
    assert!(dark > 300_000 && undecided > 10_000, "{dark} {undecided}");
}

/// Scenes that reach the skipped tests' edges: the camera inside a
/// sphere, shadow rays leaving a sphere inward, planes edge on to rows of
/// rays (`Denom == 0`), highlights, mixed objects in a packet; packets
/// equal the listing pixel by pixel.
#[test]
fn packets_equal_the_listing_on_edge_scenes() {
    use crate::ray::trace::{Light, Object};
    let figure1: World<f32> = Scene::figure1().world();
    let object = |shape, rs, rr| Object {
        shape,
        color: Color::new(120.0, 80.0, 200.0),
        rd: 0.9,
        rs,
        rr,
        max_ref: 2,
        make_shadow: true,
    };
    let mut worlds = Vec::new();
    // The camera inside a big sphere, with a small one and a plane.
    let mut w = figure1.clone();
    w.objects.push(object(
        Shape::Sphere {
            center: [300.0, 100.0, 250.0],
            radius: 5000.0,
        },
        0.5,
        0.5,
    ));
    worlds.push(w);
    // A plane edge on to the primary rays of row 240 (`Z - CamZ == 0`),
    // lights in every direction.
    let mut w = figure1.clone();
    w.objects.push(object(
        Shape::Plane {
            normal: [0.0, 0.0, 1.0],
            d: -240.0,
        },
        0.9,
        0.0,
    ));
    w.lights.push(Light {
        position: [320.0, 3000.0, -3000.0],
        color: Color::new(90.0, 90.0, 90.0),
    });
    w.lights.push(Light {
        position: [-900.0, 2700.0, 240.0],
        color: Color::new(50.0, 10.0, 10.0),
    });
    worlds.push(w);
    // Many small spheres: mixed packets, shadows between them.
    let mut w = figure1.clone();
    let mut rng = crate::test_rng::XorShift(0x1234_5678_9abc_def1);
    for _ in 0..12 {
        let c = [
            (rng.unit() * 1600.0 - 400.0) as f32,
            (rng.unit() * 2000.0 + 500.0) as f32,
            (rng.unit() * 900.0 - 300.0) as f32,
        ];
        let r = (rng.unit() * 150.0 + 20.0) as f32;
        w.objects.push(object(
            Shape::Sphere {
                center: c,
                radius: r,
            },
            0.9,
            0.7,
        ));
    }
    worlds.push(w);
    for world in &worlds {
        let fast = FastTracer::<f32, Listing>::with_bvh_threshold(world, usize::MAX);
        for z in (1..=480).step_by(3) {
            for x0 in (0..640).step_by(LANES) {
                let got = fast.packet(x0, z);
                let bits = |c: &[Color<f32>; LANES]| c.map(|c| [c.r, c.g, c.b].map(f32::to_bits));
                // Each instruction set gives the same bits.
                assert!(bits(&got) == bits(&fast.packet_generic(x0, z)));
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU supports AVX-512F.
                    assert!(bits(&got) == bits(&unsafe { fast.packet_avx512(x0, z) }));
                }
                assert_packet_is_pixels(&got, world, x0, z);
            }
        }
    }
}

/// Packets whose lanes hit many objects, each with its own colour,
/// `Rd`, `Rs`, `Rr` and `MaxRef`, spheres and planes mixed in one packet,
/// at every depth: each lane takes its own object's values (the packet
/// writes only the lanes that hit another object than the first active
/// lane's), so each pixel is the listing's.
#[test]
fn packets_of_many_objects_take_each_lanes_own_values() {
    use crate::ray::trace::Object;
    let mut w: World<f32> = Scene::figure1().world();
    let mut rng = crate::test_rng::XorShift(0x0dd_ba11_5eed_cafe);
    let mut unit = || rng.unit() as f32;
    for k in 0..60 {
        let shape = if k % 15 == 7 {
            Shape::Plane {
                normal: [unit() - 0.5, unit() - 0.5, unit() - 0.5],
                d: unit() * 3000.0 - 1500.0,
            }
        } else {
            Shape::Sphere {
                center: [
                    unit() * 1400.0 - 400.0,
                    unit() * 1500.0 + 400.0,
                    unit() * 900.0 - 300.0,
                ],
                radius: unit() * 60.0 + 10.0,
            }
        };
        w.objects.push(Object {
            shape,
            color: Color::new(unit() * 255.0, unit() * 255.0, unit() * 255.0),
            rd: unit(),
            rs: if k % 3 == 0 { 0.0 } else { unit() },
            rr: if k % 4 == 0 { 0.0 } else { unit() },
            max_ref: k % 4,
            make_shadow: k % 5 != 0,
        });
    }
    // Without trees and with them (the closest hits lane by lane).
    for threshold in [usize::MAX, 1] {
        let fast = FastTracer::<f32, Listing>::with_bvh_threshold(&w, threshold);
        for z in (1..=480).step_by(7) {
            for x0 in (0..640).step_by(LANES) {
                assert_packet_is_pixels(&fast.packet(x0, z), &w, x0, z);
            }
        }
    }
}

/// Each lane of the packet of pixels `x0 ..` of row `z` has the bits of
/// the listing's pixel (`World::pixel`).
fn assert_packet_is_pixels(got: &[Color<f32>; LANES], world: &World<f32>, x0: i32, z: i32) {
    for (k, g) in got.iter().enumerate() {
        let want = world.pixel(x0 + k as i32, z);
        assert!(
            [g.r, g.g, g.b].map(f32::to_bits) == [want.r, want.g, want.b].map(f32::to_bits),
            "({},{z}) {g:?} {want:?}",
            x0 + k as i32
        );
    }
}

/// Where no highlight is lit the packet leaves the highlight's `+ 0 *
/// (rs * lc)` out; these scenes are the ones where that addition changes
/// bits: an ambient of `-0` with negative colours (`-0 + +0` is `+0`),
/// and products `rs * lc` that overflow (`0 * inf` is NaN).
#[test]
fn dark_highlights_left_out_only_where_they_add_nothing() {
    let mut worlds = Vec::new();
    let mut negative = Scene::figure1();
    negative.ambient = [-0.0, -0.0, 0.0];
    for o in &mut negative.objects {
        o.color = [-200.0, -100.0, 50.0];
    }
    worlds.push(negative.world::<f32>());
    let mut big_rs = Scene::figure1();
    big_rs.objects[3].rs = 3e38;
    worlds.push(big_rs.world::<f32>());
    let mut big_light = Scene::figure1();
    big_light.lights[0].color = [200.0, 3e20, 200.0];
    worlds.push(big_light.world::<f32>());
    for world in &worlds {
        let fast = FastTracer::<f32, Listing>::new(world);
        for z in (1..=480).step_by(7) {
            for x0 in (0..640).step_by(LANES) {
                let got = fast.packet(x0, z);
                assert_packet_is_pixels(&got, world, x0, z);
            }
        }
    }
}

/// `pow20_lanes` is `(Col)pow(x, 20)` in the lanes of the mask and 0 in
/// the others, bit for bit: arguments from the highlight threshold to past
/// 1 (normal and subnormal powers), next to rounding boundaries, edge
/// values, and masks of every density.
#[test]
fn pow20_lanes_is_pow20_lane_by_lane() {
    let mut rng = crate::test_rng::XorShift(0x5851_f42d_4c95_7f2d);
    let mut x = 0.004f32;
    let mut round = 0u64;
    let edges = crate::paths::fast::tests::POW20_EDGES;
    while x < 1.5 {
        let mut xs = [0.0f32; LANES];
        let mut lit = [false; LANES];
        for k in 0..LANES {
            xs[k] = x;
            x = f32::from_bits(x.to_bits() + 11);
            lit[k] = match round % 3 {
                0 => true,
                1 => rng.next_u64().is_multiple_of(2),
                _ => rng.next_u64().is_multiple_of(16),
            };
        }
        if round.is_multiple_of(50) {
            xs[(rng.next_u64() % LANES as u64) as usize] =
                edges[(round / 50) as usize % edges.len()];
        }
        let pw = pow20_lanes(&xs, &lit);
        for k in 0..LANES {
            let want = if lit[k] {
                crate::ray::real::Real::pow20(xs[k])
            } else {
                0.0
            };
            assert_eq!(pw[k].to_bits(), want.to_bits(), "{:e} {}", xs[k], lit[k]);
        }
        round += 1;
    }
}
