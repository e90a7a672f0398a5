//! The four-wide tree's nodes (`Quad`): four children's boxes side by side, and the node words that name a leaf or a quad.

use super::*;

/// A node of the four-wide tree that traversals walk: up to four
/// children of the binary tree's inner node (its children, an inner child
/// replaced by its own two), their boxes side by side (`[a][c]` child
/// `c`'s bound along axis `a`), so that one visit tests all of them with
/// lane-wise `f64` operations. The boxes are the binary tree's, so each
/// test is [`Bvh::entry_of`] of a binary node; skipping the test of the
/// replaced child only visits more (a child's box lies in its parent's).
#[derive(Debug, Clone, Copy)]
pub(super) struct Quad {
    pub(super) lo: [[f64; 4]; 3],
    pub(super) hi: [[f64; 4]; 3],
    /// Per child, its [`code_of`] word, as the traversal's stack holds
    /// it ([`Stack::set_code`]).
    pub(super) code: [u64; 4],
    /// Bit `c` set: child `c` exists (the children are `0 .. n`).
    pub(super) used: u32,
    /// The items under this quad: `items[first .. end]`.
    pub(super) first: u32,
    pub(super) end: u32,
}

impl Quad {
    pub(super) const EMPTY: Quad = Quad {
        lo: [[f64::INFINITY; 4]; 3],
        hi: [[f64::NEG_INFINITY; 4]; 3],
        code: [0; 4],
        used: 0,
        first: u32::MAX,
        end: 0,
    };

    /// Child `c` as a binary node (for [`Bvh::entry_of`]).
    #[inline(always)]
    pub(super) fn node(&self, c: usize) -> Node {
        Node {
            lo: [self.lo[0][c], self.lo[1][c], self.lo[2][c]],
            hi: [self.hi[0][c], self.hi[1][c], self.hi[2][c]],
            start: self.start(c),
            count: self.count(c) as u16,
        }
    }

    /// Child `c`'s first item (a leaf) or quad index.
    #[inline(always)]
    pub(super) fn start(&self, c: usize) -> u32 {
        code_parts(self.code[c]).0
    }

    /// Child `c`'s number of items (a leaf), or 0 (a quad).
    #[inline(always)]
    pub(super) fn count(&self, c: usize) -> u32 {
        code_parts(self.code[c]).1
    }
}

/// The word a quad and the traversal's stack hold for a node: a leaf's
/// first item or a quad's index (`start`) and a leaf's number of items or
/// 0 for a quad (`count`), as `start << 32 | count`.
#[inline(always)]
pub(super) fn code_of(start: u32, count: u32) -> u64 {
    (u64::from(start) << 32) | u64::from(count)
}

/// `(start, count)` of a [`code_of`] word.
#[inline(always)]
pub(super) fn code_parts(code: u64) -> (u32, u32) {
    ((code >> 32) as u32, code as u32)
}

/// The quads of the binary tree `nodes` (none when its root is a leaf):
/// quad 0 holds the root's children; depth first.
pub(super) fn quads_of(nodes: &[Node]) -> Vec<Quad> {
    let mut quads = Vec::with_capacity(nodes.len() / 3 + 1);
    if nodes.first().is_some_and(|n| n.count == 0) {
        quad_of(nodes, 0, &mut quads);
    }
    quads
}

/// Pushes the quad of inner node `b` (and those below it); its index.
pub(super) fn quad_of(nodes: &[Node], b: usize, quads: &mut Vec<Quad>) -> u32 {
    let me = quads.len();
    quads.push(Quad::EMPTY);
    let kids = |k: usize| [k + 1, nodes[k].start as usize];
    let mut list = [0usize; 4];
    let mut n = 0;
    for c in kids(b) {
        if nodes[c].count == 0 {
            for g in kids(c) {
                list[n] = g;
                n += 1;
            }
        } else {
            list[n] = c;
            n += 1;
        }
    }
    let mut q = Quad::EMPTY;
    for (slot, &c) in list[..n].iter().enumerate() {
        let node = &nodes[c];
        for a in 0..3 {
            q.lo[a][slot] = node.lo[a];
            q.hi[a][slot] = node.hi[a];
        }
        q.used |= 1 << slot;
        let (first, end) = if node.count > 0 {
            q.code[slot] = code_of(node.start, u32::from(node.count));
            (node.start, node.start + u32::from(node.count))
        } else {
            let k = quad_of(nodes, c, quads);
            q.code[slot] = code_of(k, 0);
            (quads[k as usize].first, quads[k as usize].end)
        };
        q.first = q.first.min(first);
        q.end = q.end.max(end);
    }
    quads[me] = q;
    me as u32
}
