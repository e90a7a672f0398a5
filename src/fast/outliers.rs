//! The bulk of a set of spheres and its outliers: the few spheres far
//! from all the others (or huge), which would stretch the error bounds of
//! a [`super::bvh::Bvh`] or the reach of a [`super::pencil::Pencil`] over
//! the whole set.
//!
//! The bounds of both grow with the distances they must cover: one sphere
//! of radius 1 at `y = 1e9` among spheres a few thousand units across
//! makes every box of a tree over all of them, and every cell rectangle of
//! a pencil, cover everything. Measured from a reference point, a sphere's
//! extent is `|c - p| + |r|`; the bulk is the spheres whose extent is at
//! most [`OUTLIER_FACTOR`] times the 90th percentile of the extents, so at
//! most a tenth of the spheres are outliers, and none in a set without a
//! far or huge sphere. Leaving spheres out of a structure never changes a
//! result: the callers test the outliers on their own, with the same tie
//! rule.

use super::bvh::Ball;

/// A sphere belongs to the bulk when its extent is at most this multiple
/// of the 90th percentile of the extents.
pub const OUTLIER_FACTOR: f64 = 4.0;

/// The largest extent of the bulk of `extents` (`OUTLIER_FACTOR` times
/// their 90th percentile); `NaN` or infinite when too many are.
pub fn bulk_limit(extents: &[f64]) -> f64 {
    if extents.is_empty() {
        return 0.0;
    }
    let mut scratch = extents.to_vec();
    let k = (9 * (scratch.len() - 1)) / 10;
    let (_, q, _) = scratch.select_nth_unstable_by(k, f64::total_cmp);
    OUTLIER_FACTOR * *q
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

    #[test]
    fn an_even_spread_has_no_outliers() {
        let balls: Vec<Ball> = (0..1000).map(|k| ball((k * k) as f64, 3.0)).collect();
        let items: Vec<u32> = (0..1000).collect();
        assert_eq!(split(&balls, &items).1, Vec::<u32>::new());
        assert_eq!(split(&balls, &[]), (vec![], vec![]));
    }
}
