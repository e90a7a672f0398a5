//! The associative palette: port of `Color::Associate`,
//! `Init_AssociativePalette`, `AssociativePalette` and
//! `AssociativeAllocated` of RAYOBJ.CPP.
//!
//! A true colour is quantised to a cell `(R0,G0,B0)` of an `(A+1)^3` table.
//! An empty cell allocates the next of 254 palette entries, loads it into
//! the memory palette (`VESA_LoadColor`), activates the palette every tenth
//! allocation, and "spreads" the new index into the empty cells up to
//! `Spread` steps above the cell on each axis (upwards only). Once the
//! palette is full, a colour whose cell is empty takes the first non-zero
//! cell found in a `Search` neighbourhood, or black.

use std::ops::Range;

use crate::ray::real::{c_max, c_min, Real};
use crate::ray::trace::Color;

mod accel;
mod cells;
mod explain;
use accel::*;
pub use cells::CellIndexer;
use cells::*;

/// The two calls `Associate` makes to RAY's VESA layer.
pub trait PaletteSink {
    /// `VESA_LoadColor(i, R, G, B)`: write the memory palette (6-bit values,
    /// as `int`s; see [`AssociativePalette::associate`]).
    fn load_color(&mut self, index: u8, r: i32, g: i32, b: i32);
    /// `VESA_ActivatePalette()`: copy the memory palette to the DAC.
    fn activate_palette(&mut self);
}

/// What `Associate` decided for one colour, for tools that explain it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decision {
    /// The cell already held an index.
    Hit,
    /// A new entry was allocated (and loaded with these 6-bit values).
    Allocated {
        /// The values passed to `VESA_LoadColor`.
        dac: [i32; 3],
        /// Whether this allocation activated the palette (`n % 10 == 1`).
        activated: bool,
    },
    /// The palette was full; `Search` found this cell's index.
    Approximate {
        /// The cell `(R1, G1, B1)` that held the index.
        cell: [usize; 3],
    },
    /// The palette was full and nothing was found: black (index 0).
    Black,
}

/// The outcome of one `Associate` call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Association {
    /// The screen byte.
    pub index: u8,
    /// The cell `(R0, G0, B0)` of the colour.
    pub cell: [usize; 3],
    /// How the index was found.
    pub decision: Decision,
}

/// Error for an impossible palette configuration.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PaletteError {
    /// `A` outside 1..=255.
    #[error("palette_size (A) must be between 1 and 255, not {0}")]
    Size(i64),
    /// `A0` outside 0..=A.
    #[error("visibility (A0) must be between 0 and palette_size ({a}), not {a0}")]
    Visibility {
        /// `A`.
        a: i64,
        /// `A0`.
        a0: i64,
    },
}

/// The associative palette of RAYOBJ.CPP: the `(A+1)^3` table of indices
/// and the allocation counter.
#[derive(Debug, Clone)]
pub struct AssociativePalette {
    a: usize,
    a0: usize,
    side: usize,
    /// `AssociativePalette[A+1][A+1][A+1]`, indexed `[R][G][B]`.
    table: Vec<u8>,
    /// `AssociativeAllocated`.
    allocated: u32,
    /// Per table row (`[R][G]`), bit `B` set where the cell holds an
    /// index, kept along with the table (only the allocation writes it)
    /// for tables of at most 64 cells a row (`A` <= 63; empty for larger
    /// ones): a full palette's `Search` tests a row of its box at once.
    row_bits: Vec<u64>,
    /// Once the palette is full the table never changes, so what
    /// `Associate` answers for an empty cell depends on the cell (and
    /// `Search`) only: [`associate`](Self::associate) keeps it here, per
    /// cell, as `index + 1` (0: not known yet). Allocated (zeroed) when
    /// the palette becomes full; `memo_search` is the `Search` it holds
    /// answers for.
    memo: Memo,
    memo_search: i32,
    /// The cells searched since the memo was made: from
    /// [`PLANES_AFTER`] on, the search goes by [`PlaneMasks`] (made
    /// then, for `memo_search`).
    searched: u32,
    /// Empty until made.
    planes: PlaneMasks,
    /// The cell coordinate of a channel whose `(int)` value is `x`, for
    /// `x` in `LUT_LO..LUT_LO + LUT_LEN` (at `x - LUT_LO`): what
    /// [`channel_of_int`](Self::channel_of_int) gives, computed once.
    lut: Vec<u8>,
}

/// The palette is full when the counter reaches this value.
const FULL: u32 = 255;

impl AssociativePalette {
    /// `A` of RAY.H.
    pub const DEFAULT_A: usize = 63;
    /// `A0` of RAY.H.
    pub const DEFAULT_A0: usize = 10;

    /// `Init_AssociativePalette()` with table size `A` and visibility
    /// threshold `A0`.
    pub fn new(a: usize, a0: usize) -> Result<Self, PaletteError> {
        if !(1..=255).contains(&a) {
            return Err(PaletteError::Size(a as i64));
        }
        if a0 > a {
            return Err(PaletteError::Visibility {
                a: a as i64,
                a0: a0 as i64,
            });
        }
        let side = a + 1;
        let mut palette = AssociativePalette {
            a,
            a0,
            side,
            table: present_zeros(side * side * side),
            allocated: 1,
            row_bits: if side <= 64 {
                vec![0; side * side]
            } else {
                Vec::new()
            },
            memo: Memo::default(),
            memo_search: 0,
            searched: 0,
            planes: PlaneMasks::default(),
            lut: Vec::new(),
        };
        palette.lut = (0..LUT_LEN as i32)
            .map(|k| palette.channel_of_int(LUT_LO + k) as u8)
            .collect();
        Ok(palette)
    }

    /// `AssociativeAllocated`: the next index to allocate, printed at the
    /// end as `Colors used : N` (255 when the palette is full).
    pub fn allocated(&self) -> u32 {
        self.allocated
    }

    /// `A`.
    pub fn size(&self) -> usize {
        self.a
    }

    /// `A0`.
    pub fn visibility(&self) -> usize {
        self.a0
    }

    /// The index stored in cell `(r, g, b)` (0: empty).
    #[inline]
    pub fn cell(&self, r: usize, g: usize, b: usize) -> u8 {
        self.table[(r * self.side + g) * self.side + b]
    }

    /// The first non-zero cell in nested R, G, B order over the ranges.
    fn first_set(
        &self,
        rs: Range<usize>,
        gs: Range<usize>,
        bs: Range<usize>,
    ) -> Option<([usize; 3], u8)> {
        if !self.row_bits.is_empty() {
            // A test per row of the box, not per cell.
            let want = bits_of(bs.clone());
            for r1 in rs {
                for g1 in gs.clone() {
                    let row = r1 * self.side + g1;
                    let set = self.row_bits[row] & want;
                    if set != 0 {
                        let b1 = set.trailing_zeros() as usize;
                        return Some(([r1, g1, b1], self.table[row * self.side + b1]));
                    }
                }
            }
            return None;
        }
        for r1 in rs {
            for g1 in gs.clone() {
                let row = (r1 * self.side + g1) * self.side;
                let run = &self.table[row + bs.start..row + bs.end];
                if let Some(k) = run.iter().position(|&c| c != 0) {
                    return Some(([r1, g1, bs.start + k], run[k]));
                }
            }
        }
        None
    }

    /// The cell of one channel: `R0=(int)R*(A+1)/256; R0=min(A,R0);
    /// R0=max(A0,R0);` in `int` arithmetic (looked up in
    /// [`lut`](Self::lut) for the usual values).
    #[inline(always)]
    fn channel<R: Real>(&self, c: R) -> usize {
        let x = c.to_c_int();
        match self.lut.get(x.wrapping_sub(LUT_LO) as u32 as usize) {
            Some(&cell) => cell as usize,
            None => self.channel_of_int(x),
        }
    }

    /// [`channel`](Self::channel) of a channel whose `(int)` value is `x`.
    fn channel_of_int(&self, x: i32) -> usize {
        channel_of_int(self.a, self.a0, x)
    }

    /// The cell `(R0, G0, B0)` of a colour.
    #[inline(always)]
    pub fn cell_of<R: Real>(&self, color: &Color<R>) -> [usize; 3] {
        [
            self.channel(color.r),
            self.channel(color.g),
            self.channel(color.b),
        ]
    }

    /// Port of `Color::Associate(Spread, Search)`: the screen byte of
    /// `color`, allocating and loading palette entries through `sink`.
    ///
    /// The common case, a cell that already holds an index, is answered
    /// here inline (the first lines of
    /// [`associate_explained`](Self::associate_explained), which does
    /// everything else).
    #[inline(always)]
    pub fn associate<R: Real>(
        &mut self,
        color: &Color<R>,
        spread: i32,
        search: i32,
        sink: &mut impl PaletteSink,
    ) -> u8 {
        let [r0, g0, b0] = self.cell_of(color);
        let at = (r0 * self.side + g0) * self.side + b0;
        match self.table[at] {
            0 => self.associate_empty(at, color, spread, search, sink),
            found => found,
        }
    }

    /// [`associate`](Self::associate) of `color` whose cell is at `at` in
    /// the table, as [`CellIndexer::offsets`] gives it for this palette's
    /// `A` and `A0` (worked out ahead, on the thread that traced the
    /// colour). Another `at` is ignored: the cell is found here.
    #[inline(always)]
    pub fn associate_at<R: Real>(
        &mut self,
        at: usize,
        color: &Color<R>,
        spread: i32,
        search: i32,
        sink: &mut impl PaletteSink,
    ) -> u8 {
        match self.table.get(at) {
            Some(0) => self.associate_empty(at, color, spread, search, sink),
            Some(&found) => found,
            None => self.associate(color, spread, search, sink),
        }
    }

    /// What the table holds now at each of `cells` (offsets as
    /// [`CellIndexer::offsets`] gives them), into `out`: a cell's index, or
    /// 0 for an empty cell (and for an offset outside the table). A cell
    /// that holds an index keeps it, so only the pixels given 0 here need
    /// [`associate_at`](Self::associate_at), in order.
    pub fn look_up(&self, cells: &[u32], out: &mut [u8]) {
        let n = cells.len().min(out.len());
        let (cells, out) = (&cells[..n], &mut out[..n]);
        // One pass or-ing the offsets (an instruction per four) bounds
        // them all, and lets the gather go without a test per pixel when
        // the bound is inside the table (always when its length is a
        // power of two, as at `A` = 63).
        let bound = cells.iter().fold(0, |acc, &at| acc | at);
        if (bound as usize) < self.table.len() {
            #[cfg(target_arch = "x86_64")]
            if self.table.len().is_multiple_of(4) && std::is_x86_feature_detected!("avx2") {
                // SAFETY: AVX2 is there; every offset is inside the table,
                // whose length is a multiple of four.
                unsafe { gather_avx2(&self.table, cells, out) };
                return;
            }
            for (o, &at) in out.iter_mut().zip(cells) {
                // SAFETY: every offset is at most `bound` (its bits are a
                // subset of the or's), which is inside the table.
                *o = unsafe { *self.table.get_unchecked(at as usize) };
            }
            return;
        }
        for (o, &at) in out.iter_mut().zip(cells) {
            *o = self.table.get(at as usize).copied().unwrap_or(0);
        }
    }

    /// [`associate`](Self::associate) of a colour whose cell (at `at` in
    /// the table) is empty.
    #[inline(never)]
    fn associate_empty<R: Real>(
        &mut self,
        at: usize,
        color: &Color<R>,
        spread: i32,
        search: i32,
        sink: &mut impl PaletteSink,
    ) -> u8 {
        if self.allocated != FULL {
            return self.associate_explained(color, spread, search, sink).index;
        }
        // Full: a `Search` (or black), the same for every colour of the
        // cell.
        self.memo_for(search);
        self.full_answer(at, search)
    }

    /// Makes the memo hold answers for `Search` = `search` (made, or made
    /// afresh if it held another's).
    #[inline(always)]
    fn memo_for(&mut self, search: i32) {
        if self.memo.is_empty() || self.memo_search != search {
            self.memo = Memo::new(self.table.len());
            self.memo_search = search;
            self.searched = 0;
            self.planes = PlaneMasks::default();
        }
    }

    /// What a full palette answers for a colour of the empty cell at `at`
    /// ([`memo_for`](Self::memo_for) `search` made first): kept, or
    /// searched and kept.
    #[inline(always)]
    fn full_answer(&mut self, at: usize, search: i32) -> u8 {
        match self.memo.get(at) {
            0 => self.search_and_keep(at, search),
            known => known - 1,
        }
    }

    /// [`full_answer`](Self::full_answer) of a cell without an answer
    /// yet: the port's search, kept.
    #[inline(never)]
    fn search_and_keep(&mut self, at: usize, search: i32) -> u8 {
        self.searched += 1;
        if self.searched == PLANES_AFTER && !self.row_bits.is_empty() && search >= 0 {
            self.planes = PlaneMasks::new(&self.row_bits, self.side, search);
        }
        let index = if self.planes.is_empty() {
            self.search_rows(at, search)
        } else {
            self.search_planes(at, search)
        };
        // Indices are 0..=254: `index + 1` fits.
        self.memo.set(at, index + 1);
        index
    }

    /// Whether the palette is full (`AssociativeAllocated` = 255): the
    /// table never changes again, and `Associate` calls nothing.
    pub fn is_full(&self) -> bool {
        self.allocated == FULL
    }

    /// For a full palette ([`is_full`](Self::is_full)): completes what
    /// [`look_up`](Self::look_up) gave in `out` for `cells`, the
    /// `Search` answer (or black) of each empty cell, i.e. each pixel's
    /// [`associate_at`](Self::associate_at) with `search` (order does not
    /// matter: nothing changes). Returns whether every pixel is done;
    /// `false` (the palette not full, some offset outside the table, or
    /// fewer cells than bytes) leaves those pixels at 0 for
    /// [`associate_at`](Self::associate_at).
    pub fn answer_full(&mut self, cells: &[u32], search: i32, out: &mut [u8]) -> bool {
        if !self.is_full() {
            return false;
        }
        self.memo_for(search);
        let n = cells.len().min(out.len());
        let mut all = n == out.len();
        let table_len = self.table.len();
        // The last empty cell answered and its answer: neighbouring
        // pixels often share a cell, and then the memo is not asked again
        // (`u32::MAX` is no cell: tables have at most 256³ cells).
        let (mut last_at, mut last_answer) = (u32::MAX, 0u8);
        // Eight bytes at a time: a mask of the zero ones, then a step per
        // zero byte (a quarter of many-1024's pixels).
        for (chunk, cells) in out[..n].chunks_mut(8).zip(cells[..n].chunks(8)) {
            let word = match <[u8; 8]>::try_from(&*chunk) {
                Ok(word) => word,
                // The row's last, short chunk: the missing bytes are not
                // zero.
                Err(_) => {
                    let mut word = [0xFFu8; 8];
                    word[..chunk.len()].copy_from_slice(chunk);
                    word
                }
            };
            let mut zeros = zero_bytes(u64::from_le_bytes(word));
            while zeros != 0 {
                let x = (zeros.trailing_zeros() / 8) as usize;
                zeros &= zeros - 1;
                let at = cells[x];
                if at != last_at {
                    if at as usize >= table_len {
                        all = false;
                        continue;
                    }
                    (last_at, last_answer) = (at, self.full_answer(at as usize, search));
                }
                chunk[x] = last_answer;
            }
        }
        all
    }

    /// What a full palette answers for a colour of the empty cell `cell`
    /// (`(R0, G0, B0)`): the first non-zero cell of the `Search` box
    /// above it, else of the box below it (nested R, G, B order), else
    /// black.
    fn search_full(&self, cell: [usize; 3], search: i32) -> (u8, Decision) {
        let [r0, g0, b0] = cell;
        let a = self.a as i64;
        let search = search as i64;
        let upper = |c0: usize| inclusive(c0 as i64, c_min(a, c0 as i64 + search));
        let lower = |c0: usize| inclusive(c_max(0, c0 as i64 - search), c0 as i64);
        for (rs, gs, bs) in [
            (upper(r0), upper(g0), upper(b0)),
            (lower(r0), lower(g0), lower(b0)),
        ] {
            if let Some((found, index)) = self.first_set(rs, gs, bs) {
                return (index, Decision::Approximate { cell: found });
            }
        }
        (0, Decision::Black)
    }

    /// [`search_full`](Self::search_full)'s index for the cell at `at`,
    /// in plain integer steps: the same boxes, a row's bits tested at a
    /// time, nothing kept but the answer (the generic search spent most of
    /// its ~350 instructions a cell setting up its ranges and closures).
    /// For tables without row bits, or a negative `Search` (empty boxes),
    /// [`search_full`](Self::search_full) itself.
    fn search_rows(&self, at: usize, search: i32) -> u8 {
        let side = self.side;
        let cell = self.cell_at(at);
        if self.row_bits.is_empty() || search < 0 {
            return self.search_full(cell, search).0;
        }
        for [rs, gs, bs] in self.search_boxes(cell, search as usize) {
            let want = run_bits(bs.0, bs.1);
            for r1 in rs.0..=rs.1 {
                let plane = r1 * side;
                let rows = &self.row_bits[plane + gs.0..=plane + gs.1];
                if let Some((g, set)) = rows
                    .iter()
                    .enumerate()
                    .map(|(g, &bits)| (g, bits & want))
                    .find(|&(_, set)| set != 0)
                {
                    let row = plane + gs.0 + g;
                    return self.table[row * side + set.trailing_zeros() as usize];
                }
            }
        }
        0
    }

    /// [`search_rows`](Self::search_rows) a plane `R` of each box at a
    /// time: the first plane whose rows of the box meet the box's run of
    /// `B` ([`PlaneMasks`], made for this `search` over this table,
    /// which has row bits and no longer changes), its first such row, the
    /// first cell of the run in it: the cell the nested R, G, B loops
    /// find first.
    fn search_planes(&self, at: usize, search: i32) -> u8 {
        let side = self.side;
        let cell = self.cell_at(at);
        let b0 = cell[2];
        let (ups, lows) = self.planes.masks.split_at(side * side);
        let boxes = self.search_boxes(cell, search as usize);
        for ([rs, gs, bs], masks) in boxes.into_iter().zip([ups, lows]) {
            let want_g = run_bits(gs.0, gs.1);
            let want_b = run_bits(bs.0, bs.1);
            for r1 in rs.0..=rs.1 {
                let set = masks[r1 * side + b0] & want_g;
                if set != 0 {
                    let row = r1 * side + set.trailing_zeros() as usize;
                    let b1 = (self.row_bits[row] & want_b).trailing_zeros() as usize;
                    return self.table[row * side + b1];
                }
            }
        }
        0
    }

    /// The two boxes `Search` = `s` >= 0 looks in around `cell`, as
    /// inclusive ranges of R, G and B: from the cell up to `min(A, c0 +
    /// s)`, then from `max(0, c0 - s)` up to the cell.
    #[inline(always)]
    fn search_boxes(&self, [r0, g0, b0]: [usize; 3], s: usize) -> [[(usize, usize); 3]; 2] {
        let up = |c0: usize| (c0, c0.saturating_add(s).min(self.a));
        let down = |c0: usize| (c0.saturating_sub(s), c0);
        [[up(r0), up(g0), up(b0)], [down(r0), down(g0), down(b0)]]
    }

    /// The cell `[R0, G0, B0]` at offset `at` of the table.
    #[inline(always)]
    fn cell_at(&self, at: usize) -> [usize; 3] {
        let side = self.side;
        if side.is_power_of_two() {
            // `A` = 63: shifts, not three divisions.
            let shift = side.trailing_zeros();
            let low = side - 1;
            [at >> (2 * shift), (at >> shift) & low, at & low]
        } else {
            [at / (side * side), at / side % side, at % side]
        }
    }
}

#[cfg(test)]
mod tests;
