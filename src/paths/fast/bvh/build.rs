//! Building the tree: the split of the balls into nodes and their inflated boxes.

use super::*;

pub(super) fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    ((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]).sqrt()
}

/// What [`build`] works on: the items of the subtree being built, sorted
/// along each axis, in `sorted[a][range]` for the same range on all
/// three axes.
struct Builder {
    /// Per item: its box (centre minus and plus the absolute radius).
    boxes: Vec<([f64; 3], [f64; 3])>,
    /// Per axis: the items by centre along it, ties by item (a total
    /// order, so the items of any subtree, as a subsequence, are in the
    /// order a sort of just them would give).
    sorted: [Vec<u32>; 3],
    /// Per item: whether it goes to the left child of the split being
    /// made.
    left: Vec<bool>,
    /// Scratch: the area of the right part per split position; the other
    /// side's items while partitioning.
    right_area: Vec<f64>,
    scratch: Vec<u32>,
}

/// Builds the tree over `balls` into `nodes` and `items` (depth-first,
/// left child first) by splits chosen by the surface area heuristic over
/// the three axes. The items of each node are sorted once per axis for
/// the whole tree and kept sorted by stable partitions, so every node
/// sees exactly the orders a sort of its own items would give.
pub(super) fn build(balls: &[Ball], items: &mut [u32], nodes: &mut Vec<Node>) {
    let n = items.len();
    let mut b = Builder {
        boxes: balls
            .iter()
            .map(|b| {
                let r = b.radius.abs();
                (b.center.map(|c| c - r), b.center.map(|c| c + r))
            })
            .collect(),
        sorted: [0, 1, 2].map(|axis| {
            // `f64::total_cmp`'s order as an integer key, ties by item.
            let mut keyed: Vec<(i64, u32)> = balls
                .iter()
                .zip(0..n as u32)
                .map(|(b, i)| {
                    let bits = b.center[axis].to_bits() as i64;
                    (bits ^ (((bits >> 63) as u64) >> 1) as i64, i)
                })
                .collect();
            keyed.sort_unstable();
            keyed.into_iter().map(|(_, i)| i).collect()
        }),
        left: vec![false; n],
        right_area: vec![0.0; n],
        scratch: Vec::with_capacity(n),
    };
    b.node(items, 0..n, None, nodes);
}

impl Builder {
    /// Builds the subtree over the items in `range`; `order` is the axis
    /// along which the parent split them (`None` at the root, whose items
    /// are in `items`' order): the order in which a leaf lists them and in
    /// which the node's box is accumulated.
    fn node(
        &mut self,
        items: &mut [u32],
        range: Range<usize>,
        order: Option<usize>,
        nodes: &mut Vec<Node>,
    ) {
        let list = match order {
            Some(a) => &self.sorted[a][range.clone()],
            None => &items[range.clone()],
        };
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &i in list {
            let (blo, bhi) = &self.boxes[i as usize];
            for a in 0..3 {
                lo[a] = lo[a].min(blo[a]);
                hi[a] = hi[a].max(bhi[a]);
            }
        }
        // Round outwards, so that the box holds the exact ball.
        for a in 0..3 {
            lo[a] -= lo[a].abs() * 1e-12;
            hi[a] += hi[a].abs() * 1e-12;
        }
        let me = nodes.len();
        let n = range.len();
        if n <= LEAF {
            if let Some(a) = order {
                items[range.clone()].copy_from_slice(&self.sorted[a][range.clone()]);
            }
            nodes.push(Node {
                lo,
                hi,
                start: range.start as u32,
                count: n as u16,
            });
            return;
        }
        // Surface area heuristic over the three axes.
        let mut best = (f64::INFINITY, 0usize, n / 2);
        for axis in 0..3 {
            let list = &self.sorted[axis][range.clone()];
            let mut bx = Bounds::EMPTY;
            for k in (1..n).rev() {
                bx.add_box(&self.boxes[list[k] as usize]);
                self.right_area[k] = bx.area();
            }
            let mut bx = Bounds::EMPTY;
            for k in 1..n {
                bx.add_box(&self.boxes[list[k - 1] as usize]);
                let cost = bx.area() * k as f64 + self.right_area[k] * (n - k) as f64;
                if cost < best.0 {
                    best = (cost, axis, k);
                }
            }
        }
        let (_, axis, mid) = best;
        // Split the other two axes' lists the same way, keeping their
        // orders.
        for (k, &i) in self.sorted[axis][range.clone()].iter().enumerate() {
            self.left[i as usize] = k < mid;
        }
        for other in (0..3).filter(|&a| a != axis) {
            let list = &mut self.sorted[other][range.clone()];
            self.scratch.clear();
            let mut to = 0;
            for k in 0..n {
                let i = list[k];
                if self.left[i as usize] {
                    list[to] = i;
                    to += 1;
                } else {
                    self.scratch.push(i);
                }
            }
            list[to..].copy_from_slice(&self.scratch);
        }
        nodes.push(Node {
            lo,
            hi,
            start: 0,
            count: 0,
        });
        let split = range.start + mid;
        self.node(items, range.start..split, Some(axis), nodes);
        nodes[me].start = nodes.len() as u32;
        self.node(items, split..range.end, Some(axis), nodes);
    }
}

/// A box under construction.
pub(super) struct Bounds {
    pub(super) lo: [f64; 3],
    pub(super) hi: [f64; 3],
}

impl Bounds {
    pub(super) const EMPTY: Bounds = Bounds {
        lo: [f64::INFINITY; 3],
        hi: [f64::NEG_INFINITY; 3],
    };

    pub(super) fn add(&mut self, b: &Ball) {
        let r = b.radius.abs();
        for a in 0..3 {
            self.lo[a] = self.lo[a].min(b.center[a] - r);
            self.hi[a] = self.hi[a].max(b.center[a] + r);
        }
    }

    /// [`Bounds::add`] of a ball given by its box, up to the sign of a
    /// zero bound (`a < b ? a : b` is one `minsd`; `f64::min` is not):
    /// for the split costs, whose areas and comparisons do not see it.
    fn add_box(&mut self, (lo, hi): &([f64; 3], [f64; 3])) {
        for a in 0..3 {
            // NaN is skipped as by `min` and `max` (the bounds start
            // infinite, never NaN).
            self.lo[a] = if lo[a] < self.lo[a] {
                lo[a]
            } else {
                self.lo[a]
            };
            self.hi[a] = if hi[a] > self.hi[a] {
                hi[a]
            } else {
                self.hi[a]
            };
        }
    }

    pub(super) fn area(&self) -> f64 {
        let e = [0, 1, 2].map(|a| (self.hi[a] - self.lo[a]).max(0.0));
        e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
    }
}
