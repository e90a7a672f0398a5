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
