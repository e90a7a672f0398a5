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

/// The first `(int)` channel value [`AssociativePalette::lut`] holds.
const LUT_LO: i32 = -512;
/// How many values [`AssociativePalette::lut`] holds: colours of up to
/// 1535 per channel (far above 255: highlights add up) take the table.
const LUT_LEN: usize = 2048;

/// The top bit of each byte of `x` that is zero (and no other bit).
fn zero_bytes(x: u64) -> u64 {
    const LOW7: u64 = 0x7F7F_7F7F_7F7F_7F7F;
    // The top bit of `(b & 0x7F) + 0x7F` is set when `b & 0x7F` is not
    // zero (no carry crosses bytes); or-ed with `b`: when `b` is not.
    let nonzero = ((x & LOW7) + LOW7) | x;
    !nonzero & !LOW7
}

/// The bits `bs` of a row of [`AssociativePalette::row_bits`] (a range
/// inside `0..64`).
fn bits_of(bs: Range<usize>) -> u64 {
    if bs.is_empty() {
        return 0;
    }
    let len = (bs.end - bs.start) as u32;
    (u64::MAX >> (64 - len)) << bs.start
}

/// The C loop `for(i=lo;i<=hi;i++)` as a range (empty when `hi < lo`).
fn inclusive(lo: i64, hi: i64) -> Range<usize> {
    if hi < lo {
        0..0
    } else {
        lo as usize..hi as usize + 1
    }
}

/// `len` zero bytes whose pages are present and writable. The table is
/// read before it is written, and a page of a zeroed allocation that is
/// read first maps the shared zero page, so that the first write then
/// costs a copy-on-write fault and a TLB flush on every core running the
/// process. So the pages are made present at once, in one system call
/// ([`crate::pages::prefault_for_writing`]), instead of by a fault on
/// each (what writing the zeros did: 64 faults at `A` = 63); where the
/// call is refused, one zero written into each page makes it present.
fn present_zeros(len: usize) -> Vec<u8> {
    let mut v = vec![0u8; len];
    if crate::pages::prefault_for_writing(&mut v) {
        return v;
    }
    for byte in v.iter_mut().step_by(PAGE_STRIDE) {
        // SAFETY: `byte` is a valid, exclusive reference; the volatile
        // write (of the zero it holds) is not optimised away.
        unsafe { std::ptr::write_volatile(byte, 0) };
    }
    v
}

/// The distance between the bytes [`present_zeros`] writes: the smallest
/// page size of the systems the crate runs on.
const PAGE_STRIDE: usize = 4096;

/// `out[k] = table[cells[k]]` for the `out.len()` (= `cells.len()`)
/// cells, eight at a time: each byte is taken out of the aligned four
/// bytes that hold it (one `vpgatherdd` for eight), so that no read goes
/// past the table.
///
/// # Safety
///
/// The CPU supports AVX2, `cells.len() == out.len()`, every cell is below
/// `table.len()`, and `table.len()` is a multiple of four.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn gather_avx2(table: &[u8], cells: &[u32], out: &mut [u8]) {
    use std::arch::x86_64::*;
    let whole = cells.len() / 8 * 8;
    let base = table.as_ptr().cast::<i32>();
    let low = _mm256_set1_epi32(3);
    // The low byte of each 32-bit lane to the first four bytes of its half.
    let pick = _mm256_setr_epi8(
        0, 4, 8, 12, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 0, 4, 8, 12, -1, -1, -1, -1,
        -1, -1, -1, -1, -1, -1, -1, -1,
    );
    for k in (0..whole).step_by(8) {
        // SAFETY (all the block): `k + 8 <= cells.len() == out.len()`;
        // the cells are below the table's length, a multiple of four, so
        // that the aligned four bytes of each are inside the table.
        unsafe {
            let at = _mm256_loadu_si256(cells.as_ptr().add(k).cast());
            let word = _mm256_andnot_si256(low, at);
            let shift = _mm256_slli_epi32::<3>(_mm256_and_si256(at, low));
            let words = _mm256_i32gather_epi32::<1>(base, word);
            let bytes = _mm256_shuffle_epi8(_mm256_srlv_epi32(words, shift), pick);
            let eight = _mm_unpacklo_epi32(
                _mm256_castsi256_si128(bytes),
                _mm256_extracti128_si256::<1>(bytes),
            );
            _mm_storel_epi64(out.as_mut_ptr().add(k).cast(), eight);
        }
    }
    for (o, &at) in out[whole..].iter_mut().zip(&cells[whole..]) {
        // SAFETY: the cell is inside the table.
        *o = unsafe { *table.get_unchecked(at as usize) };
    }
}

/// The full palette's answers per cell ([`AssociativePalette::associate`]),
/// `index + 1` or 0, kept by block of [`MEMO_BLOCK`] consecutive cells of
/// the table: a block's bytes exist once one of its cells has an answer.
/// A full palette answers for few blocks of the table, so this touches a
/// few pages where a dense copy of the table (256 KiB at `A` = 63)
/// faulted in every one; the block of a cell is a shift of its offset
/// (a division by `A + 1` per look-up cost tens of cycles).
#[derive(Debug, Clone, Default)]
struct Memo {
    /// Per block, its chunk in `chunks` plus one (0: no answers yet);
    /// empty before [`Memo::new`].
    blocks: Vec<u32>,
    /// The blocks that have answers, [`MEMO_BLOCK`] bytes each.
    chunks: Vec<u8>,
}

/// log2 of [`MEMO_BLOCK`].
const MEMO_SHIFT: u32 = 8;
/// Cells per block of the [`Memo`] (four table rows at `A` = 63).
const MEMO_BLOCK: usize = 1 << MEMO_SHIFT;

impl Memo {
    /// An empty memo for a table of `cells` cells.
    fn new(cells: usize) -> Memo {
        Memo {
            blocks: vec![0; cells.div_ceil(MEMO_BLOCK)],
            chunks: Vec::new(),
        }
    }

    /// Whether it has not been made yet.
    fn is_empty(&self) -> bool {
        self.blocks.is_empty()
    }

    /// The answer kept for cell `at` (0: none).
    #[inline(always)]
    fn get(&self, at: usize) -> u8 {
        match self.blocks[at >> MEMO_SHIFT] {
            0 => 0,
            k => self.chunks[(k as usize - 1) << MEMO_SHIFT | (at & (MEMO_BLOCK - 1))],
        }
    }

    /// Keeps `answer` for cell `at`.
    fn set(&mut self, at: usize, answer: u8) {
        let block = at >> MEMO_SHIFT;
        if self.blocks[block] == 0 {
            self.chunks.resize(self.chunks.len() + MEMO_BLOCK, 0);
            // At most 256³ / 256 = 65,536 blocks: the count fits.
            self.blocks[block] = (self.chunks.len() >> MEMO_SHIFT) as u32;
        }
        let k = self.blocks[block] as usize - 1;
        self.chunks[k << MEMO_SHIFT | (at & (MEMO_BLOCK - 1))] = answer;
    }

    /// Bytes of answers held (blocks with answers times [`MEMO_BLOCK`]).
    #[cfg(test)]
    fn held(&self) -> usize {
        self.chunks.len()
    }
}

/// Bits `lo ..= hi` of a row (`lo <= hi < 64`).
#[inline(always)]
fn run_bits(lo: usize, hi: usize) -> u64 {
    (u64::MAX >> (63 - (hi - lo))) << lo
}

/// The cells a full palette searches (with one `Search`) before it makes
/// [`PlaneMasks`]: making them costs about as much as 2,000 searches row
/// by row (two 64x64 bit transposes a plane; about 0.7M instructions at
/// `A` = 63), each search by plane saving about 300 instructions;
/// Figure 1 searches about 120 cells, many-1024 about 12,400.
const PLANES_AFTER: u32 = 1024;

/// For a full palette's table with row bits (`A` <= 63) and a `Search`
/// `s` >= 0, per plane `R` and cell coordinate `B0`: the rows `G` (a bit
/// each) that hold an index somewhere in `B0 ..= min(A, B0+s)` (the
/// upper box's run of `B`) and in `max(0, B0-s) ..= B0` (the lower
/// box's). One test of a plane's mask stands for the tests of the box's
/// rows in that plane. Each row's bits smeared over the `s+1` cells of a
/// run (bit `B0` set when the run from `B0` meets a set bit), then each
/// plane's 64 rows of those bits transposed.
#[derive(Debug, Clone, Default)]
struct PlaneMasks {
    /// `masks[R * side + B0]` for the upper runs, then
    /// `masks[side² + R * side + B0]` for the lower ones; empty: not made.
    masks: Vec<u64>,
}

impl PlaneMasks {
    /// The masks of the table whose `row_bits` (rows of `side` <= 64
    /// cells) are given, for `Search` = `search` >= 0.
    fn new(row_bits: &[u64], side: usize, search: i32) -> PlaneMasks {
        let mut masks = vec![0u64; 2 * side * side];
        // SAFETY: any bytes of a `u64` are `u8`s (and back).
        let (_, bytes, _) = unsafe { masks.align_to_mut::<u8>() };
        // Present in one call, not a fault a page (16 at `A` = 63).
        crate::pages::prefault_for_writing(bytes);
        // Runs longer than a row are the whole row.
        let s = (search as u32).min(63);
        let (ups, lows) = masks.split_at_mut(side * side);
        for r in 0..side {
            let mut up = [0u64; 64];
            let mut low = [0u64; 64];
            for g in 0..side {
                let x = row_bits[r * side + g];
                up[g] = smear(x, s, |y, k| y >> k);
                low[g] = smear(x, s, |y, k| y << k);
            }
            transpose64(&mut up);
            transpose64(&mut low);
            ups[r * side..(r + 1) * side].copy_from_slice(&up[..side]);
            lows[r * side..(r + 1) * side].copy_from_slice(&low[..side]);
        }
        PlaneMasks { masks }
    }

    /// Whether they are not made.
    fn is_empty(&self) -> bool {
        self.masks.is_empty()
    }
}

/// `x | shift(x, 1) | ... | shift(x, s)` for `s` <= 63, in doublings.
#[inline(always)]
fn smear(x: u64, s: u32, shift: impl Fn(u64, u32) -> u64) -> u64 {
    // `y` holds the shifts `0 .. covered`.
    let (mut y, mut covered) = (x, 1u32);
    while 2 * covered <= s + 1 {
        y |= shift(y, covered);
        covered *= 2;
    }
    // The shifts `s+1-covered .. s+1`: with `0 .. covered`, all of
    // `0 ..= s` (`covered` >= `(s+1)/2`).
    y | shift(y, s + 1 - covered)
}

/// Transposes the 64x64 bit matrix `m` (bit `j` of `m[i]` becomes bit
/// `i` of `m[j]`): the quadrants swapped across the diagonal, in blocks
/// of 32, 16, ... 1.
fn transpose64(m: &mut [u64; 64]) {
    let mut j = 32usize;
    let mut mask = 0x0000_0000_FFFF_FFFFu64;
    while j != 0 {
        for k in (0..64).filter(|k| k & j == 0) {
            let t = ((m[k] >> j) ^ m[k | j]) & mask;
            m[k | j] ^= t;
            m[k] ^= t << j;
        }
        j >>= 1;
        mask ^= mask << j;
    }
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

    /// [`associate`](Self::associate), also saying how the index was found.
    pub fn associate_explained<R: Real>(
        &mut self,
        color: &Color<R>,
        spread: i32,
        search: i32,
        sink: &mut impl PaletteSink,
    ) -> Association {
        let cell = self.cell_of(color);
        let [r0, g0, b0] = cell;
        let found = self.cell(r0, g0, b0);
        if found != 0 {
            return Association {
                index: found,
                cell,
                decision: Decision::Hit,
            };
        }
        if self.allocated == FULL {
            let (index, decision) = self.search_full(cell, search);
            return Association {
                index,
                cell,
                decision,
            };
        }
        let a = self.a as i64;
        // Allocate a new one: min(63,R/4) is a Col, passed as an int.
        let n = self.allocated as u8;
        let four = R::from_f64(4.0);
        let sixty_three = R::from_f64(63.0);
        let dac = [
            c_min(sixty_three, color.r / four).to_c_int(),
            c_min(sixty_three, color.g / four).to_c_int(),
            c_min(sixty_three, color.b / four).to_c_int(),
        ];
        sink.load_color(n, dac[0], dac[1], dac[2]);
        let activated = self.allocated % 10 == 1;
        if activated {
            sink.activate_palette();
        }
        let spread = spread as i64;
        let reach = |c0: usize| inclusive(c0 as i64, c_min(a, c0 as i64 + spread));
        let (rs, gs, bs) = (reach(r0), reach(g0), reach(b0));
        if !self.row_bits.is_empty() {
            // Row by row, the empty cells of the run are the bits of the
            // run not set yet: only they are written.
            let filled = bits_of(bs.clone());
            for r1 in rs {
                for g1 in gs.clone() {
                    let row = r1 * self.side + g1;
                    let mut empty = filled & !self.row_bits[row];
                    self.row_bits[row] |= filled;
                    while empty != 0 {
                        let b1 = empty.trailing_zeros() as usize;
                        empty &= empty - 1;
                        self.table[row * self.side + b1] = n;
                    }
                }
            }
        } else {
            for r1 in rs {
                for g1 in gs.clone() {
                    let row = (r1 * self.side + g1) * self.side;
                    for c in &mut self.table[row + bs.start..row + bs.end] {
                        if *c == 0 {
                            *c = n;
                        }
                    }
                }
            }
        }
        self.allocated += 1;
        Association {
            index: n,
            cell,
            decision: Decision::Allocated { dac, activated },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct Log(Vec<String>);
    impl PaletteSink for Log {
        fn load_color(&mut self, i: u8, r: i32, g: i32, b: i32) {
            self.0.push(format!("load {i} {r} {g} {b}"));
        }
        fn activate_palette(&mut self) {
            self.0.push("activate".into());
        }
    }

    fn c(r: f32, g: f32, b: f32) -> Color<f32> {
        Color::new(r, g, b)
    }

    /// `look_up` gives each cell's index, and 0 for an offset outside the
    /// table, whether the or of the offsets bounds them inside the table
    /// (`A` = 63: 64³ cells, gathered eight at a time where AVX2 is) or
    /// not (`A` = 62, or an offset outside), in tables of 8 and 64 cells
    /// too, and fills only as many bytes as there are cells (1003: a
    /// tail); the table starts zero.
    #[test]
    fn look_up_gives_the_cells_with_and_without_the_bound() {
        for (a, a0) in [(63usize, 10), (62, 10), (1, 0), (3, 0)] {
            let mut p = AssociativePalette::new(a, a0).unwrap();
            let len = p.table.len();
            assert!(p.table.iter().all(|&b| b == 0));
            for (k, cell) in p.table.iter_mut().enumerate() {
                *cell = (k % 251) as u8;
            }
            let inside: Vec<u32> = (0..1003u32).map(|k| (k * 7919) % len as u32).collect();
            let mut outside = inside.clone();
            outside[500] = len as u32;
            outside[501] = u32::MAX;
            for cells in [&inside, &outside] {
                let mut out = vec![0xAAu8; cells.len() + 3];
                p.look_up(cells, &mut out);
                for (k, &at) in cells.iter().enumerate() {
                    let want = p.table.get(at as usize).copied().unwrap_or(0);
                    assert_eq!(out[k], want, "A {a}, cell {k} at {at}");
                }
                assert_eq!(&out[cells.len()..], &[0xAA; 3]);
            }
        }
    }

    /// The memo of [`AssociativePalette::associate`] for a full palette
    /// gives what the port (`associate_explained`) gives, colour after
    /// colour, for several `Search` values.
    #[test]
    fn full_palette_memo_matches_the_port() {
        let mut fast = AssociativePalette::new(63, 10).unwrap();
        let mut port = fast.clone();
        let (mut lf, mut lp) = (Log::default(), Log::default());
        let mut rng = crate::test_rng::XorShift(0x9e37_79b9_7f4a_7c15);
        let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
        let (mut approximate, mut black) = (0, 0);
        for k in 0..60_000 {
            let col = c(next() * 300.0 - 20.0, next() * 280.0, next() * 256.0);
            let search = [3, 3, 0, 7][(k / 15_000) % 4];
            let spread = 2;
            let a = fast.associate(&col, spread, search, &mut lf);
            let b = port.associate_explained(&col, spread, search, &mut lp);
            match b.decision {
                Decision::Approximate { .. } => approximate += 1,
                Decision::Black => black += 1,
                _ => {}
            }
            assert_eq!(a, b.index, "colour {k}");
        }
        assert!(approximate > 1000 && black > 1000, "{approximate} {black}");
        assert_eq!(fast.allocated(), FULL);
        assert_eq!(lf.0, lp.0);
        assert_eq!(fast.table, port.table);
    }

    /// RAYOBJ.CPP's full-palette search, cell by cell over the table (the
    /// C loops, nothing kept): what a full palette must answer for an
    /// empty cell.
    fn naive_search(p: &AssociativePalette, [r0, g0, b0]: [usize; 3], search: i32) -> u8 {
        let (a, s) = (p.a as i64, search as i64);
        let (r0, g0, b0) = (r0 as i64, g0 as i64, b0 as i64);
        let cell = |r: i64, g: i64, b: i64| p.cell(r as usize, g as usize, b as usize);
        for r1 in r0..=a.min(r0 + s) {
            for g1 in g0..=a.min(g0 + s) {
                for b1 in b0..=a.min(b0 + s) {
                    if cell(r1, g1, b1) != 0 {
                        return cell(r1, g1, b1);
                    }
                }
            }
        }
        for r1 in 0.max(r0 - s)..=r0 {
            for g1 in 0.max(g0 - s)..=g0 {
                for b1 in 0.max(b0 - s)..=b0 {
                    if cell(r1, g1, b1) != 0 {
                        return cell(r1, g1, b1);
                    }
                }
            }
        }
        0
    }

    /// A palette of size `a`, `a0` filled up with random colours (spread
    /// `spread`), the colours drawn by `next`.
    fn filled(
        a: usize,
        a0: usize,
        spread: i32,
        next: &mut impl FnMut() -> f32,
    ) -> AssociativePalette {
        let mut p = AssociativePalette::new(a, a0).unwrap();
        let mut log = Log::default();
        while !p.is_full() {
            let col = c(next() * 256.0, next() * 256.0, next() * 256.0);
            p.associate(&col, spread, 3, &mut log);
        }
        p
    }

    /// The table is the one RAYOBJ.CPP's spread loop makes, and the row
    /// bits kept along with it say which cells hold an index, cell by
    /// cell, at every step of filling tables of 64 cells a row and fewer
    /// (written through the bits) and of 101 (by the loop, without bits).
    #[test]
    fn row_bits_follow_the_table() {
        let mut rng = crate::test_rng::XorShift(0x51_7cc1_b727_220a);
        let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
        for (a, a0, spread) in [
            (63usize, 10, 7),
            (63, 0, 0),
            (40, 5, 2),
            (1, 0, 1),
            (62, 3, 63),
        ] {
            let mut p = AssociativePalette::new(a, a0).unwrap();
            let mut log = Log::default();
            let side = a + 1;
            // (Small tables, or wide spreads, fill before the palette.)
            let mut reference = p.table.clone();
            for _ in 0..600 {
                let col = c(next() * 300.0, next() * 256.0, next() * 256.0);
                let got = p.associate_explained(&col, spread, 3, &mut log);
                if let Decision::Allocated { .. } = got.decision {
                    // RAYOBJ.CPP's spread loop, cell by cell.
                    let reach = |c0: usize| c0..=(c0 + spread as usize).min(a);
                    let [r0, g0, b0] = got.cell;
                    for r1 in reach(r0) {
                        for g1 in reach(g0) {
                            for b1 in reach(b0) {
                                let at = (r1 * side + g1) * side + b1;
                                if reference[at] == 0 {
                                    reference[at] = got.index;
                                }
                            }
                        }
                    }
                }
                assert_eq!(p.table, reference, "A {a}, spread {spread}");
                for row in 0..p.row_bits.len() {
                    for b in 0..side {
                        let set = p.row_bits[row] >> b & 1 == 1;
                        assert_eq!(set, p.table[row * side + b] != 0, "A {a}, row {row}, B {b}");
                    }
                    assert_eq!(p.row_bits[row] >> side.min(63) >> (side / 64), 0);
                }
            }
        }
        assert!(AssociativePalette::new(64, 0).unwrap().row_bits.is_empty());
    }

    /// A full palette answers every empty cell as the C loops do: through
    /// `associate` (kept answers) and `answer_full` (a row of cells at a
    /// time), for tables with row bits (`A` <= 63) and without, and for
    /// `Search` 0, 3, 7 and wider than the table; an offset outside the
    /// table is left at 0 and said so.
    #[test]
    fn full_palette_answers_are_the_c_search() {
        let mut rng = crate::test_rng::XorShift(0x2545_f491_4f6c_dd1d);
        let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
        let mut log = Log::default();
        let (mut found, mut black) = (0, 0);
        for (a, a0, spread) in [(63usize, 10, 2), (63, 0, 0), (20, 3, 1), (100, 10, 3)] {
            let indexer = CellIndexer::new(a, a0);
            for search in [3, 0, 7, 300] {
                let mut p = filled(a, a0, spread, &mut next);
                let mut q = p.clone();
                for _ in 0..40 {
                    let colors: Vec<Color<f32>> = (0..203)
                        .map(|_| c(next() * 300.0, next() * 270.0, next() * 256.0))
                        .collect();
                    let mut k = [[0i32; 203]; 3];
                    for (i, col) in colors.iter().enumerate() {
                        k[0][i] = col.r as i32;
                        k[1][i] = col.g as i32;
                        k[2][i] = col.b as i32;
                    }
                    let cells = indexer.offsets(&k);
                    let mut out = vec![0u8; 203];
                    p.look_up(&cells, &mut out);
                    assert!(p.answer_full(&cells, search, &mut out));
                    for (i, col) in colors.iter().enumerate() {
                        let cell = p.cell_of(col);
                        let want = match p.cell(cell[0], cell[1], cell[2]) {
                            0 => naive_search(&p, cell, search),
                            hit => hit,
                        };
                        match want {
                            0 => black += 1,
                            _ => found += 1,
                        }
                        assert_eq!(out[i], want, "A {a}, Search {search}, pixel {i}");
                        assert_eq!(q.associate(col, spread, search, &mut log), want);
                    }
                }
                let mut cells = vec![0u32, p.table.len() as u32, 7];
                cells[0] = indexer.offsets(&[[0], [0], [0]])[0];
                let mut out = vec![0u8; 3];
                p.look_up(&cells, &mut out);
                assert!(!p.answer_full(&cells, search, &mut out));
                assert_eq!(out[1], 0);
            }
        }
        assert!(found > 10_000 && black > 1_000, "{found} {black}");
        // Not full: nothing done.
        let mut p = AssociativePalette::new(63, 10).unwrap();
        let mut out = [0u8; 2];
        assert!(!p.answer_full(&[0, 1], 3, &mut out));
    }

    /// `answer_full` over runs of pixels of one cell (answered once per
    /// run), with offsets outside the table among them (left at 0, and
    /// said so), gives each pixel what the C loops give.
    #[test]
    fn answer_full_of_runs_of_one_cell() {
        let mut rng = crate::test_rng::XorShift(0x4f6c_dd1d_9e37_79b9);
        let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
        let indexer = CellIndexer::new(63, 10);
        let mut p = filled(63, 10, 2, &mut next);
        for round in 0..30 {
            let (mut cells, mut want) = (Vec::new(), Vec::new());
            let mut outside = false;
            while cells.len() < 200 + round {
                let col = c(next() * 300.0, next() * 270.0, next() * 256.0);
                let k = [[col.r as i32], [col.g as i32], [col.b as i32]];
                let (at, answer) = if next() < 0.05 {
                    outside = true;
                    (p.table.len() as u32 + (next() * 100.0) as u32, 0)
                } else {
                    let cell = p.cell_of(&col);
                    let answer = match p.cell(cell[0], cell[1], cell[2]) {
                        0 => naive_search(&p, cell, 3),
                        hit => hit,
                    };
                    (indexer.offsets(&k)[0], answer)
                };
                for _ in 0..1 + (next() * 6.0) as usize {
                    cells.push(at);
                    want.push(answer);
                }
            }
            let mut out = vec![0u8; cells.len()];
            p.look_up(&cells, &mut out);
            assert_eq!(p.answer_full(&cells, 3, &mut out), !outside);
            assert_eq!(out, want, "round {round}");
        }
    }

    /// The search in plain integer steps gives, for every empty cell of
    /// full tables of several sizes (sides a power of two and not, with
    /// row bits and without), what the C loops give, for `Search` 0 to 7,
    /// 40, 63, wider than the table and negative.
    #[test]
    fn search_rows_is_the_c_search() {
        let mut rng = crate::test_rng::XorShift(0x7f4a_7c15_2545_f491);
        let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
        // And a side of 71 (no row bits), a negative `Search`.
        let tables = [&SEARCH_TABLES[..], &[(70, 5, 2)]].concat();
        let searches = [&SEARCHES[..], &[-1]].concat();
        let prepare = |_: &mut AssociativePalette, _: i32| {};
        let search = |p: &AssociativePalette, at: usize, search: i32| p.search_rows(at, search);
        assert_searches_are_the_c_search(&tables, &searches, &mut next, prepare, search);
    }

    /// The full tables the searches are checked on: `filled(a, a0,
    /// spread)` with sides a power of two and not.
    const SEARCH_TABLES: [(usize, usize, i32); 5] =
        [(63, 10, 2), (63, 0, 1), (20, 3, 1), (7, 0, 0), (47, 5, 0)];

    /// The `Search` values they are checked for: 0 to 7, 40, 63 and wider
    /// than any table.
    const SEARCHES: [i32; 11] = [0, 1, 2, 3, 4, 5, 6, 7, 40, 63, 300];

    /// For every empty cell of full tables `filled(a, a0, spread)` (every
    /// 37th for a `Search` over 7: the C loops are slow), `search` after
    /// `prepare` gives what the C loops give; enough cells find a colour
    /// and enough find none.
    fn assert_searches_are_the_c_search(
        tables: &[(usize, usize, i32)],
        searches: &[i32],
        next: &mut impl FnMut() -> f32,
        prepare: impl Fn(&mut AssociativePalette, i32),
        search: impl Fn(&AssociativePalette, usize, i32) -> u8,
    ) {
        let (mut found, mut black) = (0, 0);
        for &(a, a0, spread) in tables {
            for &s in searches {
                let mut p = filled(a, a0, spread, &mut *next);
                prepare(&mut p, s);
                let side = a + 1;
                let step = if s > 7 { 37 } else { 1 };
                for at in (0..p.table.len()).step_by(step) {
                    if p.table[at] != 0 {
                        continue;
                    }
                    let cell = [at / (side * side), at / side % side, at % side];
                    let want = naive_search(&p, cell, s);
                    match want {
                        0 => black += 1,
                        _ => found += 1,
                    }
                    assert_eq!(search(&p, at, s), want, "A {a}, Search {s}, cell {cell:?}");
                }
            }
        }
        assert!(found > 10_000 && black > 1_000, "{found} {black}");
    }

    /// The search by plane gives, for every empty cell of full tables
    /// with row bits, what the C loops give, for `Search` 0 to 7, 40, 63
    /// and wider than the table; and a full palette makes the masks after
    /// [`PLANES_AFTER`] searches and answers through them as the C loops.
    #[test]
    fn search_planes_is_the_c_search() {
        let mut rng = crate::test_rng::XorShift(0x2545_f491_7f4a_7c15);
        let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
        let prepare = |p: &mut AssociativePalette, search: i32| {
            p.planes = PlaneMasks::new(&p.row_bits, p.side, search);
        };
        let search = |p: &AssociativePalette, at: usize, search: i32| p.search_planes(at, search);
        assert_searches_are_the_c_search(&SEARCH_TABLES, &SEARCHES, &mut next, prepare, search);
        // Through `associate`: rows first, then planes.
        let mut p = filled(63, 10, 2, &mut next);
        let mut log = Log::default();
        let mut empty = 0;
        for at in 0..p.table.len() {
            if p.table[at] != 0 {
                continue;
            }
            empty += 1;
            let side = p.side;
            let cell = [at / (side * side), at / side % side, at % side];
            let want = naive_search(&p, cell, 3);
            // A colour of the cell (A0 = 10 clamps the low cells).
            let col = c(
                (cell[0] * 4) as f32,
                (cell[1] * 4) as f32,
                (cell[2] * 4) as f32,
            );
            if p.cell_of(&col) != cell {
                continue;
            }
            assert_eq!(p.associate(&col, 2, 3, &mut log), want, "cell {cell:?}");
        }
        assert!(empty > 2 * PLANES_AFTER as usize && !p.planes.is_empty());
    }

    /// `transpose64` moves bit `j` of word `i` to bit `i` of word `j`.
    #[test]
    fn transpose64_transposes() {
        let mut rng = crate::test_rng::XorShift(0x2545_f491_4f6c_dd1d);
        for _ in 0..50 {
            let m: [u64; 64] = std::array::from_fn(|_| rng.next_u64() & rng.next_u64());
            let mut t = m;
            transpose64(&mut t);
            for (i, row) in m.iter().enumerate() {
                for (j, column) in t.iter().enumerate() {
                    assert_eq!(row >> j & 1, column >> i & 1, "{i} {j}");
                }
            }
        }
    }

    /// `smear` ors the `s+1` shifts `0 ..= s` of a word.
    #[test]
    fn smear_ors_the_shifts() {
        let mut rng = crate::test_rng::XorShift(0x51_7cc1_b727_220a);
        for _ in 0..200 {
            let x = rng.next_u64() & rng.next_u64() & rng.next_u64();
            for s in 0..64u32 {
                let (mut up, mut low) = (0u64, 0u64);
                for k in 0..=s {
                    up |= x >> k;
                    low |= x << k;
                }
                assert_eq!(smear(x, s, |y, k| y >> k), up, "{x:x} {s}");
                assert_eq!(smear(x, s, |y, k| y << k), low, "{x:x} {s}");
            }
        }
    }

    /// `zero_bytes` marks exactly the zero bytes of a word.
    #[test]
    fn zero_bytes_marks_the_zero_bytes() {
        let mut rng = crate::test_rng::XorShift(0x9e37_79b9_7f4a_7c15);
        let mut words: Vec<u64> = (0..20_000).map(|_| rng.next_u64()).collect();
        for b in 0..=255u64 {
            for at in 0..8 {
                words.push(b << (8 * at));
                words.push(!(0xFF << (8 * at)) | b << (8 * at));
            }
        }
        for (k, &w) in words.iter().enumerate() {
            let w = if k % 3 == 0 {
                w & 0x00FF_00FF_FF00_80FF
            } else {
                w
            };
            let want = (0..8).fold(0u64, |m, i| match w >> (8 * i) & 0xFF {
                0 => m | 0x80 << (8 * i),
                _ => m,
            });
            assert_eq!(zero_bytes(w), want, "{w:#x}");
        }
    }

    /// The full palette's memo holds the table rows it has answers for,
    /// not a copy of the whole table (it was `side³` bytes, all written).
    #[test]
    fn full_palette_memo_holds_only_rows_with_answers() {
        let mut p = AssociativePalette::new(63, 10).unwrap();
        let mut log = Log::default();
        let mut rng = crate::test_rng::XorShift(0x2545_f491_4f6c_dd1d);
        let mut next = || (rng.next_u64() >> 40) as f32 / 16_777_216.0;
        while p.allocated() != FULL {
            p.associate(
                &c(next() * 256.0, next() * 256.0, next() * 256.0),
                2,
                3,
                &mut log,
            );
        }
        // Dark reds only: a few rows of the table.
        for _ in 0..5_000 {
            p.associate(
                &c(next() * 40.0, next() * 8.0, next() * 256.0),
                2,
                3,
                &mut log,
            );
        }
        assert!(!p.memo.is_empty());
        assert!(p.memo.held() > 0);
        assert!(
            p.memo.held() <= 16 * p.side,
            "{} bytes held for a table of {}",
            p.memo.held(),
            p.table.len()
        );
    }

    #[test]
    fn first_colour_allocates_index_one_and_activates() {
        let mut p = AssociativePalette::new(63, 10).unwrap();
        let mut log = Log::default();
        assert_eq!(p.associate(&c(40.0, 40.0, 40.0), 7, 3, &mut log), 1);
        assert_eq!(log.0, vec!["load 1 10 10 10", "activate"]);
        assert_eq!(p.allocated(), 2);
        // The cell is (10,10,10): below A0, clamped to A0.
        assert_eq!(p.cell_of(&c(0.0, 0.0, 0.0)), [10, 10, 10]);
        assert_eq!(p.associate(&c(0.0, 0.0, 0.0), 7, 3, &mut log), 1);
    }

    #[test]
    fn spread_grows_only_upwards() {
        let mut p = AssociativePalette::new(63, 0).unwrap();
        let mut log = Log::default();
        p.associate(&c(80.0, 80.0, 80.0), 2, 1, &mut log); // cell 20
        assert_eq!(p.cell(20, 20, 20), 1);
        assert_eq!(p.cell(22, 22, 22), 1);
        assert_eq!(p.cell(23, 22, 22), 0);
        assert_eq!(p.cell(19, 20, 20), 0);
    }

    #[test]
    fn activation_every_tenth_allocation() {
        let mut p = AssociativePalette::new(63, 0).unwrap();
        let mut log = Log::default();
        for k in 0..12 {
            p.associate(&c(k as f32 * 20.0, 0.0, 0.0), 0, 1, &mut log);
        }
        let activations = log.0.iter().filter(|l| *l == "activate").count();
        assert_eq!(activations, 2); // after entries 1 and 11
    }

    #[test]
    fn full_palette_searches_then_goes_black() {
        let mut p = AssociativePalette::new(63, 0).unwrap();
        let mut log = Log::default();
        let mut k = 0;
        while p.allocated() < 255 {
            let (r, g) = (k % 64, k / 64);
            p.associate(&c(r as f32 * 4.0, g as f32 * 4.0, 0.0), 0, 1, &mut log);
            k += 1;
        }
        assert_eq!(p.allocated(), 255);
        // A colour whose cell is empty but whose neighbour below is set.
        let a = p.associate_explained(&c(4.0, 4.0, 4.0), 0, 1, &mut log);
        assert_eq!(a.decision, Decision::Approximate { cell: [0, 0, 0] });
        assert_eq!(a.index, 1);
        // Far away from every allocated cell: black.
        let a = p.associate_explained(&c(250.0, 250.0, 250.0), 0, 1, &mut log);
        assert_eq!((a.index, a.decision), (0, Decision::Black));
        assert_eq!(p.allocated(), 255);
    }

    #[test]
    fn dac_value_is_quarter_in_float_truncated() {
        let mut p = AssociativePalette::new(63, 10).unwrap();
        let mut log = Log::default();
        p.associate(&c(255.9, 300.0, 47.99), 0, 1, &mut log);
        assert_eq!(log.0[0], "load 1 63 63 11");
    }

    #[test]
    fn bad_configuration_is_an_error() {
        assert!(AssociativePalette::new(0, 0).is_err());
        assert!(AssociativePalette::new(256, 0).is_err());
        assert!(AssociativePalette::new(31, 32).is_err());
        assert!(AssociativePalette::new(31, 31).is_ok());
    }
}

/// `R0=(int)R*(A+1)/256; R0=min(A,R0); R0=max(A0,R0);` in `int`
/// arithmetic, for the channel whose `(int)` value is `x`.
fn channel_of_int(a: usize, a0: usize, x: i32) -> usize {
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
