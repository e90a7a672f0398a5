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
    /// Once the palette is full the table never changes, so what
    /// `Associate` answers for an empty cell depends on the cell (and
    /// `Search`) only: [`associate`](Self::associate) keeps it here, per
    /// cell, as `index + 1` (0: not known yet). Allocated (zeroed) when
    /// the palette becomes full; `memo_search` is the `Search` it holds
    /// answers for.
    memo: Memo,
    memo_search: i32,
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
/// `index + 1` or 0, kept by table row (`[R][G]`): a row's `side` bytes
/// exist once one of its cells has an answer. A full palette answers
/// for few rows of the table, so this touches a few pages where a dense
/// copy of the table (256 KiB at `A` = 63) faulted in every one.
#[derive(Debug, Clone, Default)]
struct Memo {
    /// Cells per row (`A + 1`); 0 before [`Memo::new`].
    side: usize,
    /// Per row, its chunk in `chunks` plus one (0: no answers yet).
    rows: Vec<u32>,
    /// The rows that have answers, `side` bytes each.
    chunks: Vec<u8>,
}

impl Memo {
    /// An empty memo for a table of `side³` cells.
    fn new(side: usize) -> Memo {
        Memo {
            side,
            rows: vec![0; side * side],
            chunks: Vec::new(),
        }
    }

    /// Whether it has not been made yet.
    fn is_empty(&self) -> bool {
        self.side == 0
    }

    /// The answer kept for cell `at` (0: none).
    fn get(&self, at: usize) -> u8 {
        match self.rows[at / self.side] {
            0 => 0,
            k => self.chunks[(k as usize - 1) * self.side + at % self.side],
        }
    }

    /// Keeps `answer` for cell `at`.
    fn set(&mut self, at: usize, answer: u8) {
        let row = at / self.side;
        if self.rows[row] == 0 {
            self.chunks.resize(self.chunks.len() + self.side, 0);
            // At most side² ≤ 65,536 rows: the count fits.
            self.rows[row] = (self.chunks.len() / self.side) as u32;
        }
        let k = self.rows[row] as usize - 1;
        self.chunks[k * self.side + at % self.side] = answer;
    }

    /// Bytes of answers held (rows with answers times `side`).
    #[cfg(test)]
    fn held(&self) -> usize {
        self.chunks.len()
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
            memo: Memo::default(),
            memo_search: 0,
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
        if self.memo.is_empty() || self.memo_search != search {
            self.memo = Memo::new(self.side);
            self.memo_search = search;
        }
        match self.memo.get(at) {
            0 => {
                let index = self.associate_explained(color, spread, search, sink).index;
                // Indices are 0..=254: `index + 1` fits.
                self.memo.set(at, index + 1);
                index
            }
            known => known - 1,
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
        let a = self.a as i64;
        if self.allocated == FULL {
            let search = search as i64;
            let upper = |c0: usize| inclusive(c0 as i64, c_min(a, c0 as i64 + search));
            let lower = |c0: usize| inclusive(c_max(0, c0 as i64 - search), c0 as i64);
            for (rs, gs, bs) in [
                (upper(r0), upper(g0), upper(b0)),
                (lower(r0), lower(g0), lower(b0)),
            ] {
                if let Some((found, index)) = self.first_set(rs, gs, bs) {
                    return Association {
                        index,
                        cell,
                        decision: Decision::Approximate { cell: found },
                    };
                }
            }
            return Association {
                index: 0,
                cell,
                decision: Decision::Black,
            };
        }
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
