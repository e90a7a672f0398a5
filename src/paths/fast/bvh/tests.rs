use super::*;

#[test]
fn every_item_is_in_exactly_one_leaf() {
    let balls: Vec<Ball> = (0..100)
        .map(|k| Ball {
            center: [(k * 37 % 101) as f64, (k * 11 % 13) as f64, k as f64],
            radius: 1.0 + (k % 5) as f64,
        })
        .collect();
    let bvh = Bvh::new(&balls, 2f64.powi(-24), &[]);
    let mut seen = vec![0; balls.len()];
    bvh.visit_all(&mut |first, count| {
        for &i in &bvh.items[first..first + count] {
            seen[i as usize] += 1;
        }
        Visit::Continue
    });
    assert!(seen.iter().all(|&n| n == 1));
}

#[test]
fn a_ray_through_a_centre_reaches_its_leaf() {
    let balls: Vec<Ball> = (0..64)
        .map(|k| Ball {
            center: [(k % 8) as f64 * 10.0, 100.0, (k / 8) as f64 * 10.0],
            radius: 2.0,
        })
        .collect();
    let bvh = Bvh::new(&balls, 2f64.powi(-24), &[]);
    let rb = bvh.bounds([30.0, 0.0, 40.0], [0.0, 1.0, 0.0]).unwrap();
    let mut seen = Vec::new();
    bvh.traverse(&rb, f64::INFINITY, |i| {
        seen.push(i);
        Visit::Continue
    });
    assert!(seen.contains(&(4 * 8 + 3)));
    assert!(seen.len() <= 2 * LEAF, "{seen:?}");
}

/// The four-lane test (and its AVX form) gives bit for bit what the
/// scalar one gives, on every child, for rays in all directions (tiny components whose
/// inverse overflows included), origins inside, on and outside the
/// boxes, and limits below, inside and above them; absent children are
/// never accepted.
#[test]
fn four_lane_test_is_the_scalar_test() {
    let mut rng = crate::test_rng::XorShift(0x2545_f491_4f6c_dd1d);
    let mut next = move || rng.unit();
    let bits = |o: Option<f64>| o.map(f64::to_bits);
    for k in 0..200_000 {
        let mut quad = Quad::EMPTY;
        let used = 1 + k % 4;
        for c in 0..used {
            for a in 0..3 {
                let lo = next() * 200.0 - 100.0;
                let hi = if k % 7 == 0 { lo } else { lo + next() * 50.0 };
                quad.lo[a][c] = lo;
                quad.hi[a][c] = hi;
            }
            quad.used |= 1 << c;
        }
        let mut d = [0.0; 3].map(|_| next() * 2.0 - 1.0);
        match k % 11 {
            0 => d[k % 3] = 1e-310,
            1 => d[k % 3] = -1e-300,
            2 => d[(k + 1) % 3] = 1e-12,
            _ => {}
        }
        if d.contains(&0.0) {
            continue;
        }
        let o = if k % 5 == 0 {
            [quad.lo[0][0], quad.hi[1][0], quad.lo[2][used - 1]]
        } else {
            [0.0; 3].map(|_| next() * 300.0 - 150.0)
        };
        let rb = RayBounds::new(o, d, [0.0, 1e-6, 0.5][k % 3], [0.0, 1e-5][k % 2]);
        let limit = [f64::INFINITY, next() * 100.0, -1.0, 0.0][k % 4];
        let (lowers, accept) = entry4(&quad, &rb, limit);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX.
            let (l, a) = unsafe { entry4_avx(&quad, &rb, limit) };
            assert_eq!(a, accept, "{k}");
            assert_eq!(l.map(f64::to_bits), lowers.map(f64::to_bits), "{k}");
        }
        for (c, &lower) in lowers.iter().enumerate() {
            let got = (accept & (1 << c) != 0).then_some(lower);
            let want = if c < used {
                Bvh::entry_of(&quad.node(c), &rb, limit)
            } else {
                None
            };
            assert_eq!(bits(got), bits(want), "{k} {c}");
        }
    }
}

/// The first items of the leaves the binary tree's walk from node `k`
/// reaches (each box tested with [`Bvh::entry_of`]), in visiting order.
fn binary_walk(bvh: &Bvh, k: usize, rb: &RayBounds, out: &mut Vec<usize>) {
    let node = &bvh.nodes[k];
    if Bvh::entry_of(node, rb, f64::INFINITY).is_none() {
        return;
    }
    if node.count > 0 {
        out.push(node.start as usize);
    } else {
        binary_walk(bvh, k + 1, rb, out);
        binary_walk(bvh, node.start as usize, rb, out);
    }
}

/// The first items of the leaves the four-wide traversal visits (no
/// limit, every leaf continued), in visiting order.
fn quad_walk(bvh: &Bvh, rb: &RayBounds) -> Vec<usize> {
    let mut got = Vec::new();
    bvh.traverse_leaves(
        rb,
        f64::INFINITY,
        &mut LeafFn(|first: usize, _| {
            got.push(first);
            Visit::Continue
        }),
    );
    got
}

/// The leaves the four-wide traversal visits (no limit, every leaf
/// continued) include every leaf the binary tree's walk reaches (each
/// node's [`Bvh::entry_of`] on the way accepting it) and only leaves
/// whose own test accepts them; rays with zero components included.
#[test]
fn quads_visit_the_leaves_the_binary_tree_reaches() {
    let mut rng = crate::test_rng::XorShift(0x1234_5678_9abc_def1);
    let mut next = move || rng.unit();
    for n in [1usize, 8, 9, 20, 100, 1000] {
        let balls: Vec<Ball> = (0..n)
            .map(|_| Ball {
                center: [0.0; 3].map(|_| next() * 1000.0 - 500.0),
                radius: 1.0 + next() * 30.0,
            })
            .collect();
        let bvh = Bvh::new(&balls, 2f64.powi(-24), &[]);
        let mut reached = 0;
        for k in 0..2000 {
            let o = [0.0; 3].map(|_| next() * 1400.0 - 700.0);
            let mut d = [0.0; 3].map(|_| next() * 2.0 - 1.0);
            if k % 5 == 0 {
                d[k % 3] = 0.0;
            }
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let d = d.map(|x| x / len);
            let Some(rb) = bvh.bounds(o, d) else {
                continue;
            };
            let mut want = Vec::new();
            binary_walk(&bvh, 0, &rb, &mut want);
            let mut got = quad_walk(&bvh, &rb);
            want.sort_unstable();
            got.sort_unstable();
            got.dedup();
            reached += want.len();
            assert!(want.iter().all(|w| got.binary_search(w).is_ok()), "{n} {k}");
            let leaf = |first: usize| {
                bvh.nodes
                    .iter()
                    .find(|m| m.count > 0 && m.start as usize == first)
            };
            assert!(got
                .iter()
                .all(|&f| Bvh::entry_of(leaf(f).unwrap(), &rb, f64::INFINITY).is_some()));
        }
        assert!(reached > 0, "{n}");
    }
}

/// The builder before the sort-once [`build`]: a sort per axis at every
/// node. The tree must come out the same.
fn build_by_sorting(balls: &[Ball], items: &mut [u32], base: usize, nodes: &mut Vec<Node>) {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for &i in items.iter() {
        let b = balls[i as usize];
        let r = b.radius.abs();
        for a in 0..3 {
            lo[a] = lo[a].min(b.center[a] - r);
            hi[a] = hi[a].max(b.center[a] + r);
        }
    }
    // Round outwards, so that the box holds the exact ball.
    for a in 0..3 {
        lo[a] -= lo[a].abs() * 1e-12;
        hi[a] += hi[a].abs() * 1e-12;
    }
    let me = nodes.len();
    if items.len() <= LEAF {
        nodes.push(Node {
            lo,
            hi,
            start: base as u32,
            count: items.len() as u16,
        });
        return;
    }
    // Surface area heuristic over the three axes (sorted by centre,
    // ties by item so the tree does not depend on the sort).
    let n = items.len();
    let mut best = (f64::INFINITY, 0usize, n / 2);
    let mut right_area = vec![0.0; n];
    for axis in 0..3 {
        sort_axis(balls, items, axis);
        let mut bx = Bounds::EMPTY;
        for k in (1..n).rev() {
            bx.add(&balls[items[k] as usize]);
            right_area[k] = bx.area();
        }
        let mut bx = Bounds::EMPTY;
        for k in 1..n {
            bx.add(&balls[items[k - 1] as usize]);
            let cost = bx.area() * k as f64 + right_area[k] * (n - k) as f64;
            if cost < best.0 {
                best = (cost, axis, k);
            }
        }
    }
    let (_, axis, mid) = best;
    if axis != 2 {
        // (The last sort above was along axis 2.)
        sort_axis(balls, items, axis);
    }
    nodes.push(Node {
        lo,
        hi,
        start: 0,
        count: 0,
    });
    let (left, right) = items.split_at_mut(mid);
    build_by_sorting(balls, left, base, nodes);
    nodes[me].start = nodes.len() as u32;
    build_by_sorting(balls, right, base + mid, nodes);
}

fn sort_axis(balls: &[Ball], items: &mut [u32], axis: usize) {
    // A total order (ties broken by item): the unstable sort gives the
    // one sorted permutation.
    items.sort_unstable_by(|&x, &y| {
        balls[x as usize].center[axis]
            .total_cmp(&balls[y as usize].center[axis])
            .then(x.cmp(&y))
    });
}

#[test]
fn sorting_once_builds_the_same_tree_as_sorting_per_node() {
    let mut rng = crate::test_rng::XorShift(0x9e37_79b9_7f4a_7c15);
    let mut next = move || rng.unit();
    for n in [0usize, 1, 7, 8, 9, 17, 100, 333, 1024] {
        for grid in [false, true] {
            // Grids give ties along every axis.
            let balls: Vec<Ball> = (0..n)
                .map(|k| Ball {
                    center: if grid {
                        [(k % 5) as f64, (k / 5 % 4) as f64, (k / 20) as f64]
                    } else {
                        [0.0; 3].map(|_| next() * 1000.0 - 500.0)
                    },
                    radius: if grid { 0.5 } else { next() * 40.0 - 10.0 },
                })
                .collect();
            let mut balls = balls;
            if n == 100 && !grid {
                // Non-finite values sort and bound as before, too.
                balls[3].center[1] = f64::NAN;
                balls[50].center[0] = f64::INFINITY;
                balls[70].radius = -0.0;
                balls[80].center[2] = -0.0;
                balls[81].center[2] = 0.0;
                balls[82].center[2] = -f64::NAN;
            }
            let bvh = Bvh::new(&balls, 2f64.powi(-24), &[]);
            let mut items: Vec<u32> = (0..n as u32).collect();
            let mut nodes = Vec::new();
            if n > 0 {
                build_by_sorting(&balls, &mut items, 0, &mut nodes);
            }
            assert_eq!(bvh.items, items, "{n} {grid}");
            assert_eq!(bvh.nodes.len(), nodes.len(), "{n} {grid}");
            for (a, b) in bvh.nodes.iter().zip(&nodes) {
                assert_eq!((a.start, a.count), (b.start, b.count), "{n} {grid}");
                assert_eq!(a.lo.map(f64::to_bits), b.lo.map(f64::to_bits));
                assert_eq!(a.hi.map(f64::to_bits), b.hi.map(f64::to_bits));
            }
        }
    }
}

#[test]
fn no_bounds_for_non_finite_or_long_directions() {
    let bvh = Bvh::new(
        &[Ball {
            center: [0.0; 3],
            radius: 1.0,
        }],
        2f64.powi(-24),
        &[],
    );
    assert!(bvh.bounds([f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0]).is_none());
    assert!(bvh.bounds([0.0; 3], [2.0, 0.0, 0.0]).is_none());
    assert!(bvh.bounds([0.0; 3], [f64::NAN, 0.0, 0.0]).is_none());
}

/// A tree deeper than the traversal stack holds (spheres along a line at
/// exponentially growing distances: the splits peel off the farthest
/// ones): the traversal still visits every leaf the binary tree's walk
/// reaches (each once), through its visits without tests once the stack
/// is full, and never indexes past the stack.
#[test]
fn a_tree_deeper_than_the_stack_is_walked_whole() {
    let balls: Vec<Ball> = (0..300)
        .map(|k| Ball {
            center: [2f64.powi(k), 0.0, 0.0],
            radius: 1.0,
        })
        .collect();
    let bvh = Bvh::new(&balls, 2f64.powi(-24), &[]);
    fn depth(bvh: &Bvh, q: usize) -> usize {
        let quad = &bvh.quads[q];
        1 + (0..4)
            .filter(|&c| quad.used & (1 << c) != 0 && quad.count(c) == 0)
            .map(|c| depth(bvh, quad.start(c) as usize))
            .max()
            .unwrap_or(0)
    }
    let d = depth(&bvh, 0);
    assert!(3 * d + 1 > Stack::DEPTH, "quad depth {d}");
    for dir in [[1.0f64, 1e-3, -2e-3], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]] {
        let len = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
        let dir = dir.map(|x| x / len);
        let o = if dir[0] > 0.0 {
            [0.5, 0.0, 0.0]
        } else {
            [2f64.powi(299) * 1.5, 0.0, 0.0]
        };
        let rb = bvh.bounds(o, dir).expect("bounds");
        let mut want = Vec::new();
        binary_walk(&bvh, 0, &rb, &mut want);
        let mut got = quad_walk(&bvh, &rb);
        got.sort_unstable();
        let visits = got.len();
        got.dedup();
        assert_eq!(visits, got.len(), "{dir:?}: a leaf visited twice");
        let leaves = bvh.nodes.iter().filter(|m| m.count > 0).count();
        assert!(
            2 * want.len() > leaves,
            "{dir:?}: {} of {leaves}",
            want.len()
        );
        assert!(want.iter().all(|w| got.binary_search(w).is_ok()), "{dir:?}");
    }
}

/// The listing's sphere test in `f32` (`Sphere::Intersect`): the valid
/// `t` of ray `(o, d)` against the ball, if any.
fn listing_t(b: &Ball, o: [f32; 3], d: [f32; 3]) -> Option<f32> {
    let c = b.center.map(|x| x as f32);
    let r = b.radius as f32;
    let oc = [c[0] - o[0], c[1] - o[1], c[2] - o[2]];
    let tpp = (oc[0] * d[0] + oc[1] * d[1]) + oc[2] * d[2];
    let tdc2 = r * r - (((oc[0] * oc[0] + oc[1] * oc[1]) + oc[2] * oc[2]) - tpp * tpp);
    if tdc2 > 0.0 {
        let s = tdc2.sqrt();
        let t = if tpp - s < tpp + s { tpp - s } else { tpp + s };
        (t > 0.0).then_some(t)
    } else {
        None
    }
}

/// Every sphere that the listing's `f32` test hits is in a leaf the
/// traversal visits with the limit at that hit's `t` (the boxes grown by
/// the ray's `pad`, entry and exit from `o ± pad`, the exit compared with
/// `far_min`, the lower bound from `t_near` alone): for rays from among,
/// on and far outside the spheres, in all directions, grazing ones
/// included (aimed at a sphere's rim).
#[test]
fn the_traversal_visits_every_sphere_the_listing_hits() {
    let mut rng = crate::test_rng::XorShift(0x9e37_79b9_7f4a_7c15);
    let mut next = move || rng.unit();
    let balls: Vec<Ball> = (0..400)
        .map(|_| Ball {
            center: [0; 3].map(|_| next() * 2000.0 - 1000.0),
            radius: 2.0 + next() * 120.0,
        })
        .collect();
    let bvh = Bvh::new(&balls, 2f64.powi(-24), &[[0.0, -5000.0, 0.0]]);
    let (mut hits, mut rays) = (0usize, 0usize);
    for k in 0..6000 {
        let scale = [1500.0, 1e5][k % 2];
        let o: [f32; 3] = [0; 3].map(|_| ((next() * 2.0 - 1.0) * scale) as f32);
        // Half the rays aimed at a point near some sphere's surface.
        let aim = if k % 4 < 2 {
            let b = &balls[k % balls.len()];
            let w = [0; 3].map(|_| next() * 2.0 - 1.0);
            let n = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            [0, 1, 2].map(|a| (b.center[a] + w[a] / n * b.radius) as f32)
        } else {
            [0; 3].map(|_| ((next() * 2.0 - 1.0) * 1000.0) as f32)
        };
        let v = [aim[0] - o[0], aim[1] - o[1], aim[2] - o[2]];
        let n = ((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]).sqrt();
        let d = v.map(|x| x / n);
        let rb = bvh
            .bounds(o.map(f64::from), d.map(f64::from))
            .expect("bounds for a unit direction");
        rays += 1;
        for (i, b) in balls.iter().enumerate() {
            let Some(t) = listing_t(b, o, d) else {
                continue;
            };
            hits += 1;
            let mut found = false;
            bvh.traverse(&rb, f64::from(t), |item| {
                found |= item as usize == i;
                Visit::Continue
            });
            assert!(found, "ray {k}: sphere {i} at t = {t} skipped");
        }
    }
    assert!(hits > rays, "{hits} hits of {rays} rays");
}
