//! The palette's cell numbers for whole rows (`CellIndexer`): the cells the fast path's lanes look up.

use super::*;

/// `R0=(int)R*(A+1)/256; R0=min(A,R0); R0=max(A0,R0);` in `int`
/// arithmetic, for the channel whose `(int)` value is `x`.
pub(super) fn channel_of_int(a: usize, a0: usize, x: i32) -> usize {
    let a = a as i32;
    let q = x.wrapping_mul(a + 1) / 256;
    c_max(a0 as i32, c_min(a, q)) as usize
}

/// The cell of a colour as an offset in the table of a palette of size
/// `A` and visibility `A0`, without the table: what the threads that trace
/// rows ahead work out for [`AssociativePalette::associate_at`], so that
/// the sequential palette loop only looks cells up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellIndexer {
    a: i32,
    a0: i32,
}

impl CellIndexer {
    /// The cells of a palette of size `a` and visibility `a0` (values
    /// [`AssociativePalette::new`] accepts).
    pub fn new(a: usize, a0: usize) -> CellIndexer {
        CellIndexer {
            a: a as i32,
            a0: a0 as i32,
        }
    }

    /// `A` and `A0`.
    pub fn size_and_visibility(&self) -> (usize, usize) {
        (self.a as usize, self.a0 as usize)
    }

    /// The offsets of the cells of `N` colours whose `(int)` channels are
    /// `k` (R, G, B, each a lane array) in the table: the arithmetic of
    /// `channel_of_int`, lane by lane (it vectorises).
    #[inline(always)]
    pub fn offsets<const N: usize>(&self, k: &[[i32; N]; 3]) -> [u32; N] {
        let (a, a0, side) = (self.a, self.a0, self.a + 1);
        let channel = |x: i32| {
            let q = x.wrapping_mul(side) / 256;
            a0.max(a.min(q))
        };
        let mut at = [0u32; N];
        for (i, at) in at.iter_mut().enumerate() {
            let [r, g, b] = [channel(k[0][i]), channel(k[1][i]), channel(k[2][i])];
            *at = ((r * side + g) * side + b) as u32;
        }
        at
    }
}
