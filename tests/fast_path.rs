//! The fast path, the `f64` path and the robust path on whole renders:
//! Figure 1 against the fixtures of the original listing, byte for byte.

use std::path::PathBuf;

use vesaray::paths::engine::{Engine, TracePath};
use vesaray::ray::raytrace::Ending;
use vesaray::ray::RaySvga;
use vesaray::scene::Scene;
use vesaray::tga;
use vesaray::vesa::CardConfig;

fn fixture(name: &str) -> Vec<u8> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/ray1")
        .join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// TGA bytes, VRAM, DAC and the printed line of a run.
fn run(scene: &Scene, engine: &Engine) -> (Vec<u8>, Vec<u8>, Vec<u8>, String, Vec<u8>) {
    let mut svga = RaySvga::new(CardConfig::default());
    let (w, h) = scene.render.resolution();
    let kind = tga::Kind::for_bw(scene.render.bw);
    let mut writer = tga::Writer::new(Vec::new(), kind, w, h).unwrap();
    let (summary, rgb) = engine
        .trace(scene, &mut svga, &mut writer, true, Ending::File)
        .unwrap();
    let tga = writer.finish().unwrap();
    let cap = svga.capture().unwrap().clone();
    let dac: Vec<u8> = cap.dac.iter().flatten().copied().collect();
    (tga, cap.vram, dac, summary.colors_line(), rgb.unwrap())
}

#[test]
fn figure1_fast_and_plain_paths_are_the_original_bytes() {
    let scene = Scene::figure1();
    let want_line = String::from_utf8(fixture("ray1.out")).unwrap();
    for engine in [
        Engine::default(),
        Engine::PLAIN,
        Engine {
            threads: Some(1),
            ..Engine::default()
        },
        Engine {
            threads: Some(3),
            ..Engine::default()
        },
    ] {
        let (tga, vram, dac, line, _) = run(&scene, &engine);
        assert!(tga == fixture("ray1.tga"), "{} tga", engine.name());
        assert!(vram == fixture("ray1.vram"), "{} vram", engine.name());
        assert!(dac == fixture("ray1.dac"), "{} dac", engine.name());
        assert_eq!(line, want_line.trim(), "{}", engine.name());
    }
}

#[test]
fn figure1_grey_fast_path_is_the_original_bytes() {
    let mut scene = Scene::figure1();
    scene.render.bw = true;
    let (tga, vram, dac, line, _) = run(&scene, &Engine::default());
    assert!(tga == fixture("ray1-bw.tga"));
    assert!(vram == fixture("ray1-bw.vram"));
    assert!(dac == fixture("ray1-bw.dac"));
    assert_eq!(
        line,
        String::from_utf8(fixture("ray1-bw.out")).unwrap().trim()
    );
}

#[test]
fn f64_fast_path_equals_f64_plain_port() {
    let scene = Scene::figure1();
    let fast = run(&scene, &Engine::of(TracePath::F64));
    let plain = run(&scene, &Engine::of(TracePath::F64Plain));
    assert!(fast == plain);
}

#[test]
fn f64_is_the_same_image_and_robust_within_one_percent_at_every_scale() {
    use vesaray::study::bench::{scale_about_camera, ErrorStats};
    // The scales of issue 5's stability target.
    let base = run(&Scene::figure1(), &Engine::of(TracePath::F64)).4;
    for s in [0.01, 1.0, 3.7, 10.0, 1000.0, 1e5] {
        let scene = scale_about_camera(&Scene::figure1(), s);
        let reference = run(&scene, &Engine::of(TracePath::F64)).4;
        let robust = run(&scene, &Engine::of(TracePath::Robust)).4;
        let e = ErrorStats::compare(&robust, &reference);
        assert!(e.differing_pixels < 0.01, "scale {s}: {e:?}");
        // The f64 image does not depend on the scale: not one byte.
        let e = ErrorStats::compare(&reference, &base);
        assert!(reference == base, "f64 at scale {s}: {e:?}");
    }
}

/// A scene of `n` random spheres (seeded), `lights` lights and a floor,
/// with one sphere of radius 1 at `y = 1e9` when `far` (issue 11, item 11).
fn spheres_scene(n: usize, lights: usize, far: bool, seed: u64) -> Scene {
    use vesaray::scene::{LightDesc, ObjectDesc, ShapeDesc};
    let mut state = seed;
    let mut unit = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut scene = Scene::figure1();
    let template = scene.objects[0];
    let sphere = |center, radius| ObjectDesc {
        shape: ShapeDesc::Sphere { center, radius },
        rr: 0.5,
        max_ref: 1,
        make_shadow: true,
        ..template
    };
    let scale = (1024.0 / n as f64).sqrt();
    let mut objects: Vec<ObjectDesc> = (0..n)
        .map(|_| {
            let c = [
                -1500.0 + 3650.0 * unit(),
                900.0 + 5100.0 * unit(),
                -1200.0 + 1880.0 * unit(),
            ];
            sphere(c, (20.0 + 180.0 * unit()) * scale)
        })
        .collect();
    if far {
        objects.insert(n / 2, sphere([320.0, 1e9, 240.0], 1.0));
    }
    let plane = scene
        .objects
        .iter()
        .find(|o| matches!(o.shape, ShapeDesc::Plane { .. }))
        .copied();
    objects.extend(plane);
    scene.objects = objects;
    let first = scene.lights[0];
    scene.lights = (0..lights)
        .map(|k| LightDesc {
            position: if k == 0 {
                first.position
            } else {
                [
                    -2000.0 + 4700.0 * unit(),
                    -1000.0 + 4000.0 * unit(),
                    700.0 + 1800.0 * unit(),
                ]
            },
            ..first
        })
        .collect();
    scene
}

/// The memory bound, structurally: one far sphere among 1,000 does not
/// stretch the light pencils (before: 381 MB of candidate lists) or the
/// trees (it is left out of them), and 10 lights over 10,000 spheres keep
/// every list within its budget, which is `O(objects + pixels)`.
#[test]
fn far_sphere_and_many_lights_keep_the_lists_within_budget() {
    use vesaray::paths::fast::budget::MemoryBudget;
    use vesaray::paths::fast::{FastTracer, Listing};
    use vesaray::ray::trace::World;
    let pixels = 640 * 480;
    for (n, lights, far) in [(1000, 1, false), (1000, 1, true), (10_000, 10, true)] {
        let scene = spheres_scene(n, lights, far, 0x2545_f491_4f6c_dd1d);
        let world: World<f32> = scene.world();
        let tracer = FastTracer::<f32, Listing>::new(&world).for_image(640, 480);
        let budget = MemoryBudget::for_scene(world.objects.len(), lights, pixels);
        let pencils = tracer.pencil_bytes();
        let tiles = tracer.tiles().map_or(0, |t| t.bytes());
        // Light pencils and mirror pencils: a budget each.
        assert!(
            pencils <= 2 * budget.pencils,
            "{n}x{lights}: {pencils} bytes"
        );
        assert!(
            tiles <= budget.tiles,
            "{n}x{lights}: {tiles} bytes of blocks"
        );
        assert_eq!(tracer.light_pencils_built(), vec![true; lights]);
        let (all, casters) = tracer.trees();
        let in_trees: usize = all.iter().chain(&casters).map(|t| t.items().len()).sum();
        assert_eq!(in_trees, 2 * n, "{n}x{lights}: the far sphere is left out");
        if n == 1000 {
            // About 4 cells per sphere and a cube of 126 x 126 cells per
            // face, for the light and the floor's mirror image.
            assert!(pencils < 3 << 20, "{n}x{lights} far {far}: {pencils} bytes");
        }
    }
}

/// Without `#define Diffuse` every pixel is the ambient: the fast paths
/// (which then trace nothing) give the plain port's bytes, in colour and
/// grey mode, with any other switches and on any number of threads.
#[test]
fn without_diffuse_every_path_is_the_plain_ports_bytes() {
    use vesaray::ray::trace::Features;
    for features in [
        Features::empty(),
        Features::all() - Features::DIFFUSE,
        Features::SHADOW,
    ] {
        for bw in [false, true] {
            let mut scene = Scene::figure1();
            scene.render.features = features;
            scene.render.bw = bw;
            let want = run(&scene, &Engine::PLAIN);
            let f64_want = run(&scene, &Engine::of(TracePath::F64Plain));
            for (engine, want) in [
                (Engine::default(), &want),
                (
                    Engine {
                        threads: Some(1),
                        ..Engine::default()
                    },
                    &want,
                ),
                (Engine::of(TracePath::Robust), &want),
                (Engine::of(TracePath::F64), &f64_want),
            ] {
                assert!(
                    run(&scene, &engine) == *want,
                    "{features:?} bw {bw} {}",
                    engine.name()
                );
            }
        }
    }
}
