//! [`Tiles`]: per block of pixels, the objects a primary ray of that
//! block can hit, so that `ClosestIntersect` of a ray from the camera tests
//! only those.
//!
//! Pixel `(X, Z)` is traced along `!Vector(Camera, X-CamX, 0-CamY,
//! Z-CamZ)`: every primary ray starts at the camera. The listing's sphere
//! test can only succeed (`tdc2 > 0` as computed) when the ray's line
//! passes within `R' = sqrt(R² + err)` of the centre, `err` being the bound
//! on the rounding error of `tdc2` that the BVH uses too
//! ([`super::bvh`]), with `D = |centre - camera|`. The computed direction
//! differs from the exact `(X-CamX, -CamY, Z-CamZ)` by a few units of
//! roundoff in angle, which moves the line by at most `64u·D` near the
//! centre; so a hit needs the exact line within `ρ = R' + 64u·D + 1e-300`
//! of the centre.
//!
//! Projecting onto the `x,y` plane (and the `z,y` plane) shortens
//! distances, so the projected line must pass within `ρ` of the projected
//! centre too: that bounds the columns (the rows) of the pixels whose ray
//! can hit the sphere (the roots of a quadratic, see `interval`), turned
//! into pixels with a margin of one pixel for the `f64` arithmetic.
//! Planes (unbounded), spheres with non-finite values and spheres around
//! the camera go into every block. Skipping an object whose test cannot
//! succeed changes nothing in the listing's loop, and each block's list
//! keeps declaration order, so the first declared object still wins ties.

use super::cells::CellLists;
use super::FastReal;
use crate::ray::real::not_greater;
use crate::ray::trace::{Shape, World};

/// Rows per block; columns per block are the caller's choice (a packet's
/// width, so that its pixels lie in one block, or [`SCALAR_WIDTH`]).
pub const BLOCK_HEIGHT: usize = 8;
/// Columns per block for rays traced one by one: the narrower the block,
/// the shorter its list.
pub const SCALAR_WIDTH: usize = 8;

/// The candidate objects of each block of a `width` x `height` image.
#[derive(Debug, Clone)]
pub struct Tiles {
    width: usize,
    height: usize,
    /// Columns per block.
    block_width: usize,
    /// Blocks per row.
    across: usize,
    /// Per block (row-major from the top left), object indices in
    /// declaration order.
    lists: CellLists,
    /// The objects that did not fit in the budget, tested by every
    /// block's rays instead, in declaration order (in no block's list).
    wide: Vec<u32>,
}

/// A range of pixel columns or rows, inclusive.
type Span = (usize, usize);

impl Tiles {
    /// The blocks, `block_width` columns by [`BLOCK_HEIGHT`] rows, of an
    /// image of `width` columns (`X = 0 .. width-1`) and `height` rows (`Z
    /// = 1 ..= height`), or `None` when the camera gives no bounds (a
    /// non-finite coordinate, or the camera on the screen plane `Y = 0`),
    /// a size is 0, or the blocks alone would take more than `budget`
    /// bytes ([`Tiles::bytes`]). Within the budget, the objects in the
    /// most blocks are moved to the wide list, tested by every block,
    /// until the rest fit.
    pub fn new<R: FastReal>(
        world: &World<R>,
        width: usize,
        height: usize,
        block_width: usize,
        budget: usize,
    ) -> Option<Tiles> {
        let camera = world.camera.map(|c| c.to_f64());
        let h = -camera[1];
        if width == 0
            || height == 0
            || block_width == 0
            || !camera.iter().all(|c| c.is_finite())
            || h == 0.0
        {
            return None;
        }
        let u = R::UNIT_ROUNDOFF;
        let across = width.div_ceil(block_width);
        let down = height.div_ceil(BLOCK_HEIGHT);
        let blocks = across * down;
        if 4 * (blocks + 1) > budget {
            return None;
        }
        // Where each object's primary hits can lie.
        let rects: Vec<Footprint> = world
            .objects
            .iter()
            .map(|o| match o.shape {
                Shape::Plane { .. } => Footprint::All,
                Shape::Sphere { center, radius } => {
                    let c = center.map(|x| x.to_f64());
                    footprint(c, radius.to_f64(), camera, u, width, height)
                }
            })
            .collect();
        // Blocks as half-open ranges; `Empty` as an empty one.
        let block_span = |r: &Footprint| match *r {
            Footprint::All => ((0, across), (0, down)),
            Footprint::Empty => ((0, 0), (0, 0)),
            Footprint::Rect((x0, x1), (z0, z1)) => (
                (x0 / block_width, x1 / block_width + 1),
                (z0 / BLOCK_HEIGHT, z1 / BLOCK_HEIGHT + 1),
            ),
        };
        let area = |r: &Footprint| {
            let ((bx0, bx1), (bz0, bz1)) = block_span(r);
            (bx1 - bx0) * (bz1 - bz0)
        };
        // The objects by the number of their blocks, most first (ties:
        // the last declared first), moved to the wide list while the
        // lists do not fit.
        let mut entries: usize = rects.iter().map(area).sum();
        let fits = |entries: usize, wide: usize| 4 * (blocks + 1 + entries + wide) <= budget;
        let mut wide = Vec::new();
        // (Sorted only when something must move: usually all fits.)
        if !fits(entries, 0) {
            let mut order: Vec<u32> = (0..rects.len() as u32).collect();
            order.sort_by_key(|&i| std::cmp::Reverse((area(&rects[i as usize]), i)));
            for &i in &order {
                if fits(entries, wide.len()) {
                    break;
                }
                entries -= area(&rects[i as usize]);
                wide.push(i);
            }
            wide.sort_unstable();
        }
        let lists = CellLists::new(blocks, |push| {
            for (i, r) in rects.iter().enumerate() {
                if wide.binary_search(&(i as u32)).is_ok() {
                    continue;
                }
                let ((bx0, bx1), (bz0, bz1)) = block_span(r);
                for bz in bz0..bz1 {
                    for bx in bx0..bx1 {
                        push(bz * across + bx, i as u32);
                    }
                }
            }
        });
        Some(Tiles {
            width,
            height,
            block_width,
            across,
            lists,
            wide,
        })
    }

    /// The candidates of the block holding pixels `x .. x + span` of row
    /// `z`, as two lists (the block's and the wide list, each in
    /// declaration order, disjoint), or `None` when they are not all in
    /// one block of the image.
    #[inline]
    pub fn candidates(&self, x: i32, z: i32, span: usize) -> Option<[&[u32]; 2]> {
        if x < 0 || z < 1 || z as usize > self.height || x as usize >= self.width {
            return None;
        }
        let (x, row) = (x as usize, self.height - z as usize);
        if x / self.block_width != (x + span.max(1) - 1) / self.block_width {
            return None;
        }
        Some([
            self.lists
                .get((row / BLOCK_HEIGHT) * self.across + x / self.block_width),
            &self.wide,
        ])
    }

    /// Number of entries over all blocks (for reports and tests).
    pub fn entries(&self) -> usize {
        self.lists.entries()
    }

    /// Bytes of the lists (block starts, entries and the wide list), which
    /// [`Tiles::new`] keeps within its budget.
    pub fn bytes(&self) -> usize {
        4 * (self.lists.cells() + 1 + self.lists.entries() + self.wide.len())
    }
}

/// Where the primary rays that can hit a sphere lie.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Footprint {
    /// Anywhere (no bound).
    All,
    /// Nowhere on the screen.
    Empty,
    /// Within these columns and rows (rows counted from the top: row
    /// `height - Z`), inclusive.
    Rect(Span, Span),
}

/// The pixels whose primary ray can hit the sphere.
fn footprint(
    center: [f64; 3],
    radius: f64,
    camera: [f64; 3],
    u: f64,
    width: usize,
    height: usize,
) -> Footprint {
    if !center.iter().all(|c| c.is_finite()) || !radius.is_finite() {
        return Footprint::All;
    }
    let p = [0, 1, 2].map(|a| center[a] - camera[a]);
    let d = ((p[0] * p[0] + p[1] * p[1]) + p[2] * p[2]).sqrt() * (1.0 + 1e-9);
    let r2 = radius * radius;
    // The BVH's bound on the error of `tdc2`, with `||v|² - 1|` below
    // 1e-6.
    let err = 32.0 * u * (r2 + d * d) + 4.0 * 1e-6 * (d * d + r2);
    let rho = (r2 + err).sqrt() * (1.0 + 1e-9) + 64.0 * u * d + 1e-300;
    if !rho.is_finite() {
        return Footprint::All;
    }
    let h = -camera[1];
    // Pixel coordinates: X = CamX + s, Z = CamZ + s; no bound in one
    // projection leaves that axis whole.
    let whole = [Some((f64::NEG_INFINITY, f64::INFINITY)), None];
    let columns = interval(p[0], p[1], h, rho).unwrap_or(whole);
    let rows = interval(p[2], p[1], h, rho).unwrap_or(whole);
    let x = pixels(columns, camera[0], 0.0, width as f64 - 1.0);
    let z = pixels(rows, camera[2], 1.0, height as f64);
    match (x, z) {
        (Some(x), Some((zlo, zhi))) => Footprint::Rect(x, (height - zhi, height - zlo)),
        _ => Footprint::Empty,
    }
}

/// The values `s` of directions `(s, h)` (in one of the two projections)
/// whose line through the origin passes within `rho` of `(a, b)`: at most
/// two intervals (possibly unbounded), or `None` when every line may.
///
/// With `σ = s/h` the condition `(a·h - s·b)² <= rho²(s² + h²)` reads
/// `(b² - rho²)σ² - 2abσ + (a² - rho²) <= 0`, whose roots are `(ab ±
/// rho·sqrt(a² + b² - rho²)) / (b² - rho²)`: between them when `b² > rho²`,
/// outside them when `b² < rho²`. The roots are widened by far more than
/// their `f64` rounding, and a leading coefficient near 0 (where that
/// rounding is not small) gives no bound.
pub(super) fn interval(a: f64, b: f64, h: f64, rho: f64) -> Option<[Option<(f64, f64)>; 2]> {
    let r2 = a * a + b * b;
    if not_greater(r2, rho * rho) || !(h != 0.0) {
        return None;
    }
    let lead = b * b - rho * rho;
    let scale = b * b + rho * rho;
    if not_greater(lead.abs(), 1e-6 * scale) {
        return None;
    }
    let mid = a * b;
    let half = rho * (r2 - rho * rho).sqrt();
    let slack = 1e-8 * (mid.abs() + half) / lead.abs();
    let (r0, r1) = ((mid - half) / lead, (mid + half) / lead);
    let (lo, hi) = if r0 <= r1 { (r0, r1) } else { (r1, r0) };
    let (lo, hi) = (lo - slack - 1e-8 * lo.abs(), hi + slack + 1e-8 * hi.abs());
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    // σ pieces, then s = hσ (which reverses them when h < 0).
    let pieces = if lead > 0.0 {
        [Some((lo, hi)), None]
    } else {
        [Some((f64::NEG_INFINITY, lo)), Some((hi, f64::INFINITY))]
    };
    Some(pieces.map(|p| {
        p.map(|(x, y)| {
            let (x, y) = (h * x, h * y);
            if x <= y {
                (x, y)
            } else {
                (y, x)
            }
        })
    }))
}

/// The smallest range of integer coordinates `q` in `[first, last]` that
/// holds every `q` with `q - origin` in one of the intervals `s`, each
/// widened by one pixel and a relative `1e-9` (for the `f64`
/// arithmetic), or `None` when there is none.
fn pixels(s: [Option<(f64, f64)>; 2], origin: f64, first: f64, last: f64) -> Option<Span> {
    let slack = |v: f64| 1.0 + 1e-9 * (v.abs() + origin.abs());
    let mut out: Option<Span> = None;
    for (lo, hi) in s.into_iter().flatten() {
        let q0 = (origin + lo - slack(lo)).ceil().max(first);
        let q1 = (origin + hi + slack(hi)).floor().min(last);
        if q0 <= q1 {
            let (q0, q1) = (q0 as usize, q1 as usize);
            out = Some(out.map_or((q0, q1), |(a, b)| (a.min(q0), b.max(q1))));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paths::fast::packet::LANES;
    use crate::ray::trace::sphere_intersect;
    use crate::scene::{ObjectDesc, Scene, ShapeDesc};

    /// Every object whose listing test gives a valid `t` for the primary
    /// ray of a pixel is among the candidates of the pixel's block, and
    /// the pixel lies in the sphere's footprint; the footprints are tight
    /// (at most six pixels wider than the hits on each side, for spheres
    /// whose hits do not reach the screen's edge). Blocks as the scalar
    /// rays and as the packets use them. Returns the number of hits.
    fn check(scene: &Scene) -> usize {
        let world: World<f32> = scene.world();
        let (w, h) = scene.render.resolution();
        let (w, h) = (w as usize, h as usize);
        let tiles = [SCALAR_WIDTH, LANES]
            .map(|bw| Tiles::new(&world, w, h, bw, usize::MAX).expect("bounds"));
        let camera = world.camera.map(f64::from);
        let u = f32::UNIT_ROUNDOFF;
        let mut hits = 0;
        for (i, o) in world.objects.iter().enumerate() {
            let Shape::Sphere { center, radius } = o.shape else {
                continue;
            };
            let fp = footprint(center.map(f64::from), radius.into(), camera, u, w, h);
            // The hits' bounding box: columns, rows from the top.
            let mut bbox = (usize::MAX, 0, usize::MAX, 0);
            for z in 1..=h as i32 {
                for x in 0..w as i32 {
                    let v = world.primary_ray(x, z);
                    let t = sphere_intersect(center, radius, &v);
                    if !(t > 0.0 && t < f32::INFINITY) {
                        continue;
                    }
                    hits += 1;
                    let (col, row) = (x as usize, h - z as usize);
                    bbox = (
                        bbox.0.min(col),
                        bbox.1.max(col),
                        bbox.2.min(row),
                        bbox.3.max(row),
                    );
                    for t in &tiles {
                        let [c, wide] = t.candidates(x, z, 1).unwrap();
                        assert!(wide.is_empty());
                        assert!(c.contains(&(i as u32)), "({x},{z}) object {i}");
                    }
                    if let Footprint::Rect((x0, x1), (r0, r1)) = fp {
                        assert!((x0..=x1).contains(&col) && (r0..=r1).contains(&row));
                    } else {
                        assert_eq!(fp, Footprint::All, "({x},{z}) object {i}");
                    }
                }
            }
            let inner = bbox.1 > 0 && bbox.0 > 0 && bbox.1 < w - 1 && bbox.2 > 0 && bbox.3 < h - 1;
            if let (true, Footprint::Rect((x0, x1), (r0, r1))) = (inner, fp) {
                assert!(
                    bbox.0 - x0 <= 6 && x1 - bbox.1 <= 6 && bbox.2 - r0 <= 6 && r1 - bbox.3 <= 6,
                    "object {i}: footprint {fp:?}, hits {bbox:?}"
                );
            }
        }
        hits
    }

    fn sphere(center: [f64; 3], radius: f64) -> ObjectDesc {
        ObjectDesc {
            shape: ShapeDesc::Sphere { center, radius },
            color: [100.0; 3],
            rd: 0.9,
            rs: 0.0,
            rr: 0.0,
            max_ref: 0,
            make_shadow: true,
        }
    }

    #[test]
    fn figure1_blocks_hold_every_hit() {
        assert!(check(&Scene::figure1()) > 40_000);
    }

    /// Small spheres all over the view, behind the camera and around it,
    /// from cameras in front of and behind the screen plane, off centre
    /// and far away: their silhouettes cross many block edges.
    #[test]
    fn random_small_spheres_are_found() {
        let mut rng = crate::test_rng::XorShift(0x9e37_79b9_7f4a_7c15);
        let mut next = move || rng.unit();
        let cameras = [
            [320.0, -150.0, 240.0],
            [320.0, 150.0, 240.0],
            [100.5, -400.25, 500.0],
            [320.0, -3000.0, 240.0],
        ];
        for camera in cameras {
            let mut scene = Scene::figure1();
            scene.camera = camera;
            scene.objects = (0..60)
                .map(|_| {
                    let c = [
                        next() * 2600.0 - 1000.0,
                        next() * 4000.0 - 1000.0,
                        next() * 2000.0 - 800.0,
                    ];
                    sphere(c, next() * 60.0 + 0.5)
                })
                .collect();
            scene.objects.push(sphere(camera, 10.0));
            let hits = check(&scene);
            assert!(hits > 1000, "{camera:?}: {hits}");
        }
    }

    /// A sphere nowhere near the view has no block; one around the camera
    /// has all of them; planes are everywhere.
    #[test]
    fn empty_and_full_footprints() {
        let mut scene = Scene::figure1();
        scene.objects = vec![
            sphere([5320.0, -150.0, 240.0], 10.0),
            sphere([320.0, -150.0, 240.0], 1.0),
        ];
        let world: World<f32> = scene.world();
        for w in [SCALAR_WIDTH, LANES] {
            let tiles = Tiles::new(&world, 640, 480, w, usize::MAX).unwrap();
            let blocks = (640 / w) * (480 / BLOCK_HEIGHT);
            assert_eq!(tiles.entries(), blocks);
            assert_eq!(tiles.bytes(), 4 * (2 * blocks + 1));
            let one: &[u32] = &[1];
            assert_eq!(tiles.candidates(0, 480, w), Some([one, &[]]));
            assert_eq!(tiles.candidates(w as i32, 1, w), Some([one, &[]]));
            assert_eq!(tiles.candidates(4, 480, w), None);
            assert_eq!(tiles.candidates(640, 480, 1), None);
            // Without room for the entries, the sphere around the camera
            // is tested by every block; without room for the blocks, there
            // are none.
            let tiles = Tiles::new(&world, 640, 480, w, 4 * (blocks + 2)).unwrap();
            assert_eq!(tiles.entries(), 0);
            assert_eq!(tiles.candidates(0, 480, w), Some([&[][..], one]));
            assert!(Tiles::new(&world, 640, 480, w, 4 * blocks).is_none());
        }
    }

    /// With a budget too small for all of them, the objects in the most
    /// blocks are tested by every block instead, and the lists fit.
    #[test]
    fn the_budget_moves_the_widest_objects_out() {
        let mut scene = Scene::figure1();
        let world: World<f32> = scene.world();
        let full = Tiles::new(&world, 640, 480, LANES, usize::MAX).unwrap();
        for budget in [full.bytes(), full.bytes() - 1, full.bytes() / 2, 30_000] {
            let tiles = Tiles::new(&world, 640, 480, LANES, budget).unwrap();
            assert!(tiles.bytes() <= budget, "{budget}");
            for z in (1..=480).step_by(8) {
                for x in (0..640).step_by(LANES) {
                    let [a, b] = full.candidates(x, z, LANES).unwrap();
                    assert!(b.is_empty());
                    let [c, d] = tiles.candidates(x, z, LANES).unwrap();
                    assert!(c.iter().all(|i| a.contains(i) && !d.contains(i)));
                    assert!(a.iter().all(|i| c.contains(i) || d.contains(i)));
                }
            }
        }
        scene.objects.clear();
        assert!(Tiles::new(&scene.world::<f32>(), 640, 480, LANES, 0).is_none());
    }
}
