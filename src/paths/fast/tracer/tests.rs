use super::*;
use crate::paths::fast::Listing;
use crate::scene::Scene;

fn same(a: Color<f32>, b: Color<f32>) -> bool {
    a.r.to_bits() == b.r.to_bits()
        && a.g.to_bits() == b.g.to_bits()
        && a.b.to_bits() == b.b.to_bits()
}

#[test]
fn figure1_rows_match_the_listing() {
    let world: World<f32> = Scene::figure1().world();
    for threshold in [default_bvh_threshold::<f32>(), 1] {
        let fast = FastTracer::<f32, Listing>::with_bvh_threshold(&world, threshold);
        for z in (1..=480).step_by(7) {
            for x in (0..640).step_by(3) {
                let (a, b) = (world.pixel(x, z), fast.pixel(x, z));
                assert!(same(a, b), "({x},{z}) {a:?} {b:?} bvh {threshold}");
            }
        }
    }
}

/// A scene of `n` spheres on a grid over a floor plane.
fn spheres(n: usize) -> Scene {
    let mut src = String::from("camera = [320.0, -150.0, 240.0]\nambient = [40, 40, 40]\n");
    src += "[[light]]\nposition = [700, -400, 800]\ncolor = [200, 200, 200]\n";
    src += "[[object]]\nkind = \"plane\"\nnormal = [0.0, 0.0, 1.0]\nd = 0.0\n";
    src += "color = [90.0, 90.0, 90.0]\n";
    for k in 0..n {
        let (x, y) = ((k % 10) as f64 * 150.0, 500.0 + (k / 10) as f64 * 150.0);
        src += &format!(
            "[[object]]\nkind = \"sphere\"\ncenter = [{x}, {y}, 60.0]\nradius = 50.0\n\
             color = [200.0, 40.0, 40.0]\n"
        );
    }
    Scene::parse(&src, "t.toml").unwrap()
}

/// The measured crossover: an `f32` tracer keeps the linear loop below
/// [`F32_BVH_THRESHOLD`] spheres, an `f64` one gets trees from
/// [`DEFAULT_BVH_THRESHOLD`] on; the linear loop traces what the listing
/// traces.
#[test]
fn bvh_threshold_depends_on_the_float_type() {
    let world: World<f32> = spheres(96).world();
    let fast = FastTracer::<f32, Listing>::new(&world);
    assert!(fast.trees().0.is_empty(), "96 spheres in f32: linear");
    let big: World<f32> = spheres(F32_BVH_THRESHOLD).world();
    assert!(!FastTracer::<f32, Listing>::new(&big).trees().0.is_empty());
    let world64: World<f64> = spheres(96).world();
    assert!(!FastTracer::<f64, Listing>::new(&world64)
        .trees()
        .0
        .is_empty());
    for z in (1..=480).step_by(23) {
        for x in (0..640).step_by(17) {
            let (a, b) = (world.pixel(x, z), fast.pixel(x, z));
            assert!(same(a, b), "({x},{z}) {a:?} {b:?}");
        }
    }
}

/// The shadow test of eight candidates at once
/// ([`Accel::any_sphere_hit_in_avx2`]) gives the answer of the one by one
/// test ([`Accel::any_sphere_hit_in`]): rays from the spheres' surfaces,
/// from inside them and from far away, directions not unit, zero or NaN,
/// distances at a hit's exact `t` (the `!(t > dist)` edge), just below
/// it, zero, infinite and NaN, lists of 0 to 20 positions (more than one
/// group of eight, repeats).
#[cfg(target_arch = "x86_64")]
#[test]
fn shadow_tests_in_lanes_give_the_one_by_one_answers() {
    use crate::test_rng::XorShift;
    if !std::arch::is_x86_feature_detected!("avx2") {
        return;
    }
    let world: World<f32> = spheres(120).world();
    let accel = Accel::new(&world, |_| true, &sphere_balls(&world, |_| true), 1);
    let balls: Vec<([f32; 3], f32)> = world
        .objects
        .iter()
        .filter_map(|o| match o.shape {
            Shape::Sphere { center, radius } => Some((center, radius)),
            Shape::Plane { .. } => None,
        })
        .collect();
    let n = accel.sphere_count();
    assert_eq!(n, balls.len());
    let mut rng = XorShift(0x5bad_0009_aa11_f00d);
    let mut r = move || rng.unit() as f32;
    let (mut blocked, mut edges) = (0usize, 0usize);
    for case in 0..20_000 {
        let (c, radius) = balls[(r() * n as f32) as usize % n];
        let mut d = [r() - 0.5, r() - 0.5, r() - 0.5];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        d = d.map(|x| x / len);
        let o = match case % 4 {
            // On a sphere's surface, inside it, far away.
            0 => [0, 1, 2].map(|a| c[a] + radius * d[a]),
            1 => [0, 1, 2].map(|a| c[a] + 0.5 * radius * (r() - 0.5)),
            _ => [0, 1, 2].map(|a| c[a] + 3000.0 * (r() - 0.5)),
        };
        let towards = (r() * n as f32) as usize % n;
        let aim = [0, 1, 2].map(|a| balls[towards].0[a] - o[a]);
        let dir = match case % 7 {
            0 => aim,
            1 => [0.0; 3],
            2 => [f32::NAN, d[1], d[2]],
            _ => {
                let l = (aim[0] * aim[0] + aim[1] * aim[1] + aim[2] * aim[2]).sqrt();
                aim.map(|x| x / l)
            }
        };
        let v = Vector::new(o[0], o[1], o[2], dir[0], dir[1], dir[2]);
        let count = (r() * 21.0) as usize;
        let mut list: Vec<u32> = (0..count)
            .map(|_| (r() * n as f32) as u32 % n as u32)
            .collect();
        if case % 5 == 0 {
            list.push(towards as u32);
        }
        let split = (r() * (list.len() + 1) as f32) as usize % (list.len() + 1);
        let (a, b) = list.split_at(split);
        let hit = crate::ray::trace::sphere_intersect(balls[towards].0, balls[towards].1, &v);
        let dist = match case % 6 {
            0 => hit,
            1 => f32::from_bits(hit.to_bits().wrapping_sub(1)),
            2 => 0.0,
            3 => f32::INFINITY,
            4 => f32::NAN,
            _ => 5000.0 * r(),
        };
        edges += (case % 6 < 2 && hit < f32::INFINITY) as usize;
        let one = accel.any_sphere_hit_in::<Listing>(&v, dist, [a, b]);
        // SAFETY: the CPU has AVX2 (checked above); every position is
        // below `n`.
        let lanes = unsafe { accel.any_sphere_hit_in_avx2(&v, dist, [a, b]) };
        assert_eq!(lanes, one, "case {case}: {v:?} {dist} {a:?} {b:?}");
        blocked += one as usize;
    }
    assert!(blocked > 2_000 && blocked < 18_000, "{blocked} blocked");
    assert!(edges > 1_000, "{edges} rays at a hit's edge");
}

/// A tracer built for an image at once has the blocks' lists that
/// [`FastTracer::for_image`] gives the same tracer afterwards (none for
/// the robust kernel, as there), and traces the same bits: Figure 1, a
/// scene with trees and pencils (whose lists are made beside them), and
/// sizes the lists cannot be made for.
#[test]
fn built_for_an_image_is_built_then_for_the_image() {
    use crate::paths::robust::Robust;
    for scene in [Scene::figure1(), spheres(150)] {
        let world: World<f32> = scene.world();
        for (w, h) in [(640, 480), (33, 7), (0, 480)] {
            let at_once = FastTracer::<f32, Listing>::new_for_image(&world, w, h);
            let after = FastTracer::<f32, Listing>::new(&world).for_image(w, h);
            let lists = |t: &FastTracer<f32, Listing>| format!("{:?}", t.tiles());
            assert_eq!(lists(&at_once), lists(&after), "{w}x{h}");
            assert_eq!(at_once.tiles().is_some(), w > 0, "{w}x{h}");
            for z in (1..=h as i32).step_by(11) {
                for x in (0..w as i32).step_by(13) {
                    let (a, b) = (at_once.pixel(x, z), after.pixel(x, z));
                    assert!(same(a, b), "({x},{z}) {a:?} {b:?}");
                }
            }
            let robust = FastTracer::<f32, Robust>::new_for_image(&world, w, h);
            assert!(robust.tiles().is_none());
        }
    }
}
