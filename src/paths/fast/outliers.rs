//! The bulk of a set of spheres and its outliers: the few spheres far
//! from all the others (or huge), which would stretch the error bounds of
//! a [`super::bvh::Bvh`] or the reach of a [`super::pencil::Pencil`] over
//! the whole set.
//!
//! The bounds of both grow with the distances they must cover: one sphere
//! of radius 1 at `y = 1e9` among spheres a few thousand units across
//! makes every box of a tree over all of them, and every cell rectangle of
//! a pencil, cover everything. Measured from a reference point, a sphere's
//! extent is `|c - p| + |r|`; in ascending order, the bulk ends at the
//! first gap of more than a factor [`OUTLIER_FACTOR`] between neighbouring
//! extents past the median (so it holds at least half the spheres: one far
//! sphere, or a far cluster of half of them, is left out; a set without a
//! gap has no outliers). Leaving spheres out of a structure never changes
//! a result: the callers test the outliers on their own, with the same tie
//! rule.

use super::bvh::Ball;

/// The bulk ends where the next extent is more than this many times the
/// last one.
pub const OUTLIER_FACTOR: f64 = 4.0;

/// The largest extent of the bulk of `extents`: the finite ones, in
/// ascending order, up to the first gap of more than [`OUTLIER_FACTOR`]
/// past the median; 0 when none is finite.
pub fn bulk_limit(extents: &[f64]) -> f64 {
    let mut s: Vec<f64> = extents.iter().copied().filter(|e| e.is_finite()).collect();
    if s.is_empty() {
        return 0.0;
    }
    s.sort_unstable_by(f64::total_cmp);
    let first = (s.len() / 2).saturating_sub(1);
    for k in first..s.len() - 1 {
        if s[k + 1] > OUTLIER_FACTOR * s[k] {
            return s[k];
        }
    }
    s[s.len() - 1]
}

/// The extent `|c - p| + |r|` of `ball` seen from `p`.
pub fn extent(ball: &Ball, p: [f64; 3]) -> f64 {
    let d = [0, 1, 2].map(|a| ball.center[a] - p[a]);
    ((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]).sqrt() + ball.radius.abs()
}

/// The positions `items` of `balls` split into the bulk around the
/// spheres' per-axis median centre and the outliers (a sphere with a
/// non-finite extent among them), each in the order of `items`.
pub fn split(balls: &[Ball], items: &[u32]) -> (Vec<u32>, Vec<u32>) {
    if items.is_empty() {
        return (Vec::new(), Vec::new());
    }
    let median = [0, 1, 2].map(|a| {
        let mut c: Vec<f64> = items.iter().map(|&i| balls[i as usize].center[a]).collect();
        let k = c.len() / 2;
        *c.select_nth_unstable_by(k, f64::total_cmp).1
    });
    let extents: Vec<f64> = items
        .iter()
        .map(|&i| extent(&balls[i as usize], median))
        .collect();
    let limit = bulk_limit(&extents);
    let (mut bulk, mut out) = (Vec::new(), Vec::new());
    for (&i, &e) in items.iter().zip(&extents) {
        if e <= limit && e.is_finite() {
            bulk.push(i);
        } else {
            out.push(i);
        }
    }
    (bulk, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ball(x: f64, r: f64) -> Ball {
        Ball {
            center: [x, 0.5 * x, 0.0],
            radius: r,
        }
    }

    #[test]
    fn one_far_and_one_huge_sphere_are_the_outliers() {
        let mut balls: Vec<Ball> = (0..100).map(|k| ball(k as f64 * 10.0, 5.0)).collect();
        balls.insert(40, ball(1e9, 1.0));
        balls.push(ball(300.0, 1e8));
        balls.push(ball(f64::NAN, 1.0));
        let items: Vec<u32> = (0..balls.len() as u32).collect();
        let (bulk, out) = split(&balls, &items);
        assert_eq!(out, vec![40, 101, 102]);
        assert_eq!(bulk.len(), 100);
        assert!(bulk.windows(2).all(|w| w[0] < w[1]));
    }

    /// Half the spheres 1e9 away: the other half is the bulk.
    #[test]
    fn a_far_cluster_is_left_out() {
        let balls: Vec<Ball> = (0..200)
            .map(|k| ball(k as f64 + if k % 2 == 0 { 1e9 } else { 0.0 }, 5.0))
            .collect();
        let items: Vec<u32> = (0..200).collect();
        let (bulk, out) = split(&balls, &items);
        assert_eq!(bulk.len(), 100);
        assert!(bulk.iter().all(|&k| k % 2 == 0) || out.iter().all(|&k| k % 2 == 0));
        assert_eq!(bulk_limit(&[1.0, 2.0, 100.0, f64::NAN]), 2.0);
        assert_eq!(bulk_limit(&[1.0, 2.0, 3.0]), 3.0);
        assert_eq!(bulk_limit(&[f64::INFINITY]), 0.0);
    }

    #[test]
    fn an_even_spread_has_no_outliers() {
        let balls: Vec<Ball> = (0..1000).map(|k| ball((k * k) as f64, 3.0)).collect();
        let items: Vec<u32> = (0..1000).collect();
        assert_eq!(split(&balls, &items).1, Vec::<u32>::new());
        assert_eq!(split(&balls, &[]), (vec![], vec![]));
    }
}
