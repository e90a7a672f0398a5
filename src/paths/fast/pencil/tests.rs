//! Tests of `pencil`.

use super::*;
use crate::ray::trace::{sphere_intersect, Vector};
use crate::test_rng::XorShift;

/// The one-pass lists are the lists of the two passes of
/// [`CellLists::new`], on random rectangles (some faces empty, some
/// rectangles whole faces or single cells).
#[test]
fn cell_lists_are_the_two_pass_lists() {
    let mut rng = XorShift(0x5eed_0015);
    let range = |rng: &mut XorShift, side: usize| {
        let a = (rng.unit() * side as f64) as usize % side;
        let b = (rng.unit() * side as f64) as usize % side;
        match (rng.unit() * 8.0) as u32 {
            0 => (0, side - 1),
            1 => (a, a),
            _ => (a.min(b), a.max(b)),
        }
    };
    for side in [1, 2, 16, 37] {
        for n in [0, 1, 5, 200] {
            let rects: Vec<[Option<CellRect>; 3]> = (0..n)
                .map(|_| {
                    [0; 3].map(|_| {
                        (rng.unit() < 0.7).then(|| (range(&mut rng, side), range(&mut rng, side)))
                    })
                })
                .collect();
            let one = cell_lists(&rects, side).unwrap();
            let two = CellLists::new(3 * side * side, |push| {
                for (k, faces) in rects.iter().enumerate() {
                    for_cells(faces, side, |c| push(c, k as u32));
                }
            });
            assert_eq!(one.cells(), two.cells());
            assert_eq!(one.entries(), two.entries());
            for c in 0..one.cells() {
                assert_eq!(one.get(c), two.get(c), "side {side}, {n} rects, cell {c}");
            }
        }
    }
}

/// The listing's shadow ray from `p` towards the light `l`,
/// `(!Us)^0.01`, and its origin and direction in `f64`.
fn shadow_ray(p: [f32; 3], l: [f32; 3]) -> (Vector<f32>, [f64; 3], [f64; 3]) {
    let us = Vector::new(p[0], p[1], p[2], l[0] - p[0], l[1] - p[1], l[2] - p[2]);
    let v = us.unit().advance(0.01);
    let o = [v.x, v.y, v.z].map(f64::from);
    let d = [v.dx, v.dy, v.dz].map(f64::from);
    (v, o, d)
}

/// How many of the spheres `s32` ray `v` hits (the listing's test gives
/// a valid `t`), each asserted to be in the candidate lists `c`.
fn hits_listed(s32: &[([f32; 3], f32)], v: &Vector<f32>, c: [&[u32]; 2]) -> usize {
    let mut hits = 0;
    for (i, (center, radius)) in s32.iter().enumerate() {
        let t = sphere_intersect(*center, *radius, v);
        if t > 0.0 && t < f32::INFINITY {
            hits += 1;
            let i = i as u32;
            assert!(c[0].contains(&i) || c[1].contains(&i), "sphere {i}");
        }
    }
    hits
}

fn point(rng: &mut XorShift, lo: f64, hi: f64) -> [f64; 3] {
    [0; 3].map(|_| lo + (hi - lo) * rng.unit())
}

/// 300 spheres of radius 5 to 155 with centres in the cube of side
/// 4,000 around the origin.
fn scattered_balls(rng: &mut XorShift) -> Vec<Ball> {
    (0..300)
        .map(|_| Ball {
            center: point(rng, -2000.0, 2000.0),
            radius: 5.0 + 150.0 * rng.unit(),
        })
        .collect()
}

/// Shadow rays made as the listing makes them (`us = L - p`, `!us`,
/// `^0.01`) from points on the spheres and on a floor, towards a light
/// among them: for every ray the pencil serves, every sphere whose
/// listing test gives a valid `t` is a candidate; most rays are served
/// and their lists are short.
#[test]
fn served_shadow_rays_list_every_sphere_they_hit() {
    let mut rng = XorShift(0x2545_f491_4f6c_dd1d);
    let spheres = scattered_balls(&mut rng);
    let light = [700.0, -400.0, 800.0];
    let u = <f32 as crate::paths::fast::FastReal>::UNIT_ROUNDOFF;
    let pencil = Pencil::around(light, &spheres, u, 8.0 * u, usize::MAX).unwrap();
    let s32: Vec<([f32; 3], f32)> = spheres
        .iter()
        .map(|b| (b.center.map(|x| x as f32), b.radius as f32))
        .collect();
    let (mut served, mut listed, mut hits) = (0usize, 0usize, 0usize);
    let rays = 40_000;
    for k in 0..rays {
        // A point on a sphere's surface or on the floor z = -1500.
        let p: [f32; 3] = if k % 3 == 0 {
            let q = point(&mut rng, -3000.0, 3000.0);
            [q[0] as f32, q[1] as f32, -1500.0]
        } else {
            let (c, r) = s32[k % s32.len()];
            let d = point(&mut rng, -1.0, 1.0);
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            [0, 1, 2].map(|a| c[a] + r * (d[a] / n) as f32)
        };
        let (v, o, d) = shadow_ray(p, light.map(|x| x as f32));
        let Some(c) = pencil.candidates(o, d) else {
            continue;
        };
        served += 1;
        listed += c[0].len() + c[1].len();
        hits += hits_listed(&s32, &v, c);
    }
    assert!(served * 10 > rays * 9, "{served} of {rays} served");
    assert!(hits > 5_000, "{hits} hits");
    assert!(listed < 4 * served, "{listed} candidates for {served} rays");
}

/// Shadow rays from a floor out to 16 times the reach of a light's
/// pencil (many-1024's floor towards its horizon), made as the listing
/// makes them: the pencil serves none from beyond its reach, the wider
/// pencil ([`Pencil::wider`], with fewer cells) serves most of them,
/// and every sphere whose listing test gives a valid `t` is among
/// their candidates; their lists stay short (here about 40 of the
/// 1,024 spheres on average, the spheres denser than many-1024's).
#[test]
fn the_wider_pencil_serves_far_origins() {
    let mut rng = XorShift(0x0bad_5eed_f10a_7001);
    let spheres: Vec<Ball> = (0..1024)
        .map(|_| Ball {
            center: [
                -1500.0 + 3600.0 * rng.unit(),
                900.0 + 5100.0 * rng.unit(),
                -1200.0 + 1880.0 * rng.unit(),
            ],
            radius: 10.0 + 190.0 * rng.unit(),
        })
        .collect();
    let light = [700.0, -400.0, 800.0];
    let u = <f32 as crate::paths::fast::FastReal>::UNIT_ROUNDOFF;
    let near = Pencil::around(light, &spheres, u, 8.0 * u, usize::MAX).unwrap();
    let wide = near.wider(16.0, &spheres, u, usize::MAX).unwrap();
    assert_eq!(wide.side, near.side / WIDER_SIDE_DIVISOR);
    assert!(wide.reach() == 16.0 * near.reach());
    let s32: Vec<([f32; 3], f32)> = spheres
        .iter()
        .map(|b| (b.center.map(|x| x as f32), b.radius as f32))
        .collect();
    let l = light.map(|x| x as f32);
    let (mut far, mut served, mut listed, mut hits) = (0usize, 0usize, 0usize, 0usize);
    while far < 20_000 {
        // A point of the floor z = -1500 in front of the camera.
        let q = [-60_000.0 + 120_000.0 * rng.unit(), 120_000.0 * rng.unit()];
        let p = [q[0] as f32, q[1] as f32, -1500.0f32];
        let (v, o, d) = shadow_ray(p, l);
        if dist(o, light) <= near.reach() * 1.001 {
            continue;
        }
        far += 1;
        assert!(near.candidates(o, d).is_none());
        let Some(c) = wide.candidates(o, d) else {
            continue;
        };
        served += 1;
        listed += c[0].len() + c[1].len();
        hits += hits_listed(&s32, &v, c);
    }
    assert!(served * 10 > far * 7, "{served} of {far} served");
    assert!(hits > 2_000, "{hits} hits");
    assert!(
        listed < 48 * served,
        "{listed} candidates for {served} rays"
    );
}

/// [`Pencil::cells`] and [`Pencil::cells_avx2`] (32 rays at once, as
/// the packets call them) and [`Pencil::cell`] give the cell whose
/// lists [`Pencil::candidates`] gives (it branches), for rays through the point in every
/// direction (components equal in size, faces' edges and corners,
/// cells' edges), rays that miss it or start too far, directions not
/// unit, zero, infinite or NaN.
#[test]
fn cells_of_rays_in_lanes_are_the_branching_cells() {
    // The cell `candidates` computes, by its own branches.
    let reference_cell = |p: &Pencil, o: [f64; 3], d: [f64; 3]| -> Option<usize> {
        p.candidates(o, d)?;
        let (ax, ay, az) = (d[0].abs(), d[1].abs(), d[2].abs());
        let m = if ax >= ay && ax >= az {
            0
        } else if ay >= az {
            1
        } else {
            2
        };
        let (j, k) = others(m);
        let cell = |a: f64| cell_of(a, p.half_side, p.side);
        Some((m * p.side + cell(d[j] / d[m])) * p.side + cell(d[k] / d[m]))
    };
    let mut rng = XorShift(0x0c31_1a9e_5eed_0009);
    let spheres = scattered_balls(&mut rng);
    let light = [700.0, -400.0, 800.0];
    let u = <f32 as crate::paths::fast::FastReal>::UNIT_ROUNDOFF;
    let near = Pencil::around(light, &spheres, u, 8.0 * u, usize::MAX).unwrap();
    let wide = near.wider(16.0, &spheres, u, usize::MAX).unwrap();
    let picks = [
        0.0,
        1.0,
        -1.0,
        0.5,
        -0.5,
        0.25,
        1.0 / 3.0,
        f64::NAN,
        f64::INFINITY,
    ];
    let direction = |rng: &mut XorShift| -> [f64; 3] {
        let mut d = point(rng, -1.0, 1.0);
        match (rng.unit() * 6.0) as u32 {
            // Components equal in size (ties between faces), or on
            // cells' and faces' edges.
            0 => d[1] = d[0],
            1 => d[2] = -d[(rng.unit() * 2.0) as usize],
            2 => d = d.map(|x| picks[(x.abs() * picks.len() as f64) as usize % 9]),
            _ => {}
        }
        let n = ((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]).sqrt();
        match (rng.unit() * 10.0) as u32 {
            0 => d,
            1 => d.map(|x| 2.0 * x / n),
            _ => d.map(|x| x / n),
        }
    };
    let mut served = 0;
    for pencil in [&near, &wide] {
        for _ in 0..2_000 {
            let rays: Vec<([f64; 3], [f64; 3])> = (0..32)
                .map(|_| {
                    let d = direction(&mut rng);
                    let back = [5.0, 500.0, 5e4][(rng.unit() * 3.0) as usize] * rng.unit();
                    let o = [0, 1, 2].map(|a| light[a] - back * d[a]);
                    if rng.unit() < 0.2 {
                        // Off the line by up to a few units.
                        (o.map(|x| x + 4.0 * (rng.unit() - 0.5)), d)
                    } else {
                        (o, d)
                    }
                })
                .collect();
            // In `f32`, as the packets' rays are.
            let rays: Vec<([f64; 3], [f64; 3])> = rays
                .iter()
                .map(|(o, d)| {
                    let f = |x: f64| x as f32 as f64;
                    (o.map(f), d.map(f))
                })
                .collect();
            let cells: [u32; 32] = pencil.cells(|k| rays[k]);
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                let part = |a: usize, o: bool| -> [f32; 32] {
                    std::array::from_fn(|k| if o { rays[k].0[a] } else { rays[k].1[a] } as f32)
                };
                let (ox, oy, oz) = (part(0, true), part(1, true), part(2, true));
                let (dx, dy, dz) = (part(0, false), part(1, false), part(2, false));
                // SAFETY: the CPU has AVX2.
                let lanes = unsafe { pencil.cells_avx2([&ox, &oy, &oz], [&dx, &dy, &dz]) };
                assert_eq!(lanes, cells);
            }
            for (k, &(o, d)) in rays.iter().enumerate() {
                let want = pencil.candidates(o, d);
                let got = (cells[k] != NOT_SERVED).then(|| pencil.lists(cells[k]));
                assert_eq!(got, want, "{o:?} {d:?}");
                // The same cell, not only the same lists.
                let direct = reference_cell(pencil, o, d);
                assert_eq!(direct.map(|c| c as u32).unwrap_or(NOT_SERVED), cells[k]);
                assert_eq!(pencil.cell(o, d), cells[k]);
                served += want.is_some() as usize;
            }
        }
    }
    assert!(served > 40_000, "{served} served");
}

/// Rays whose line misses the point, whose origin is too far or whose
/// direction is not unit are not served.
#[test]
fn other_rays_are_not_served() {
    let spheres = [Ball {
        center: [0.0, 1000.0, 0.0],
        radius: 50.0,
    }];
    let u = <f32 as crate::paths::fast::FastReal>::UNIT_ROUNDOFF;
    let pencil = Pencil::around([0.0; 3], &spheres, u, 8.0 * u, usize::MAX).unwrap();
    // Served: the line through the point; not served: a line 1 away,
    // an origin beyond reach, a direction too long, a NaN.
    for (origin, dir, served) in [
        ([0.0, 500.0, 0.0], [0.0, -1.0, 0.0], true),
        ([1.0, 500.0, 0.0], [0.0, -1.0, 0.0], false),
        ([0.0, 5000.0, 0.0], [0.0, -1.0, 0.0], false),
        ([0.0, 500.0, 0.0], [0.0, -1.001, 0.0], false),
        ([0.0, 500.0, 0.0], [f64::NAN, -1.0, 0.0], false),
    ] {
        assert_eq!(
            pencil.candidates(origin, dir).is_some(),
            served,
            "{origin:?} {dir:?}"
        );
    }
    assert!(Pencil::around([f64::NAN; 3], &spheres, u, u, usize::MAX).is_none());
}

/// One far sphere among many does not stretch the pencil (its reach,
/// and so every sphere's rectangle); a sphere around the light is in
/// the wide list, not in every cell; the budget is kept, and a pencil
/// that does not fit is not built.
#[test]
fn far_and_enclosing_spheres_keep_the_lists_small() {
    let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
    let light = [700.0, -400.0, 800.0];
    let mut spheres: Vec<Ball> = (0..1000)
        .map(|_| Ball {
            center: point(&mut rng, -2000.0, 2000.0),
            radius: 5.0 + 100.0 * rng.unit(),
        })
        .collect();
    let u = <f32 as crate::paths::fast::FastReal>::UNIT_ROUNDOFF;
    let near = Pencil::around(light, &spheres, u, 8.0 * u, usize::MAX).unwrap();
    spheres.insert(
        500,
        Ball {
            center: [320.0, 1e9, 240.0],
            radius: 1.0,
        },
    );
    spheres.push(Ball {
        center: light,
        radius: 10.0,
    });
    let far = Pencil::around(light, &spheres, u, 8.0 * u, usize::MAX).unwrap();
    assert!(far.reach() < 1e4, "{}", far.reach());
    assert_eq!(far.wide, vec![1001]);
    let cells = 4 * (3 * far.side * far.side + 1);
    let (a, b) = (near.bytes() - cells, far.bytes() - cells);
    assert!(b < a + a / 10 + 64, "{a} bytes, with the far sphere {b}");
    let fits = Pencil::around(light, &spheres, u, 8.0 * u, far.bytes()).unwrap();
    assert_eq!(fits.bytes(), far.bytes());
    assert!(Pencil::around(light, &spheres, u, 8.0 * u, far.bytes() - 1).is_none());
    // A ray served before the light's own sphere: its lists name it.
    let c = far
        .candidates([700.0, -400.0, 0.0], [0.0, 0.0, 1.0])
        .unwrap();
    assert!(c[1].contains(&1001));
}
