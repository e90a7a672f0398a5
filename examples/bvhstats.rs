use vesaray::fast::bvh::{Ball, Bvh, Visit};
use vesaray::scene::Scene;
use vesaray::trace::{Shape, World};
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let scene = Scene::load(std::path::Path::new(&path)).unwrap();
    let w: World<f32> = scene.world();
    let balls: Vec<Ball> = w.objects.iter().filter_map(|o| match o.shape { Shape::Sphere{center, radius} => Some(Ball{center: center.map(|x| x as f64), radius: radius as f64}), _ => None }).collect();
    let bvh = Bvh::new(&balls, 2f64.powi(-24), &[]);
    let (mut rays, mut none, mut visits) = (0u64, 0u64, 0u64);
    for z in (1..=480).step_by(4) { for x in (0..640).step_by(4) {
        let v = w.primary_ray(x, z);
        rays += 1;
        match bvh.bounds([v.x as f64, v.y as f64, v.z as f64], [v.dx as f64, v.dy as f64, v.dz as f64]) {
            None => none += 1,
            Some(rb) => bvh.traverse(&rb, f64::INFINITY, |_| { visits += 1; Visit::Continue }),
        }
    }}
    println!("nodes {} rays {rays} none {none} leaf items visited/ray {:.1}", bvh.len(), visits as f64 / rays as f64);
}
