//! The palette's accelerations: the channel table's range, bit tricks on the presence bits, the AVX2 look-up gather, the memo of full-palette answers, the plane masks.

use super::*;

/// The first `(int)` channel value [`AssociativePalette::lut`] holds.
pub(super) const LUT_LO: i32 = -512;
/// How many values [`AssociativePalette::lut`] holds: colours of up to
/// 1535 per channel (far above 255: highlights add up) take the table.
pub(super) const LUT_LEN: usize = 2048;

/// The top bit of each byte of `x` that is zero (and no other bit).
pub(super) fn zero_bytes(x: u64) -> u64 {
    pub(super) const LOW7: u64 = 0x7F7F_7F7F_7F7F_7F7F;
    // The top bit of `(b & 0x7F) + 0x7F` is set when `b & 0x7F` is not
    // zero (no carry crosses bytes); or-ed with `b`: when `b` is not.
    let nonzero = ((x & LOW7) + LOW7) | x;
    !nonzero & !LOW7
}

/// The bits `bs` of a row of [`AssociativePalette::row_bits`] (a range
/// inside `0..64`).
pub(super) fn bits_of(bs: Range<usize>) -> u64 {
    if bs.is_empty() {
        return 0;
    }
    let len = (bs.end - bs.start) as u32;
    (u64::MAX >> (64 - len)) << bs.start
}

/// The C loop `for(i=lo;i<=hi;i++)` as a range (empty when `hi < lo`).
pub(super) fn inclusive(lo: i64, hi: i64) -> Range<usize> {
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
pub(super) fn present_zeros(len: usize) -> Vec<u8> {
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
pub(super) const PAGE_STRIDE: usize = 4096;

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
pub(super) unsafe fn gather_avx2(table: &[u8], cells: &[u32], out: &mut [u8]) {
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
pub(super) struct Memo {
    /// Per block, its chunk in `chunks` plus one (0: no answers yet);
    /// empty before [`Memo::new`].
    pub(super) blocks: Vec<u32>,
    /// The blocks that have answers, [`MEMO_BLOCK`] bytes each.
    pub(super) chunks: Vec<u8>,
}

/// log2 of [`MEMO_BLOCK`].
pub(super) const MEMO_SHIFT: u32 = 8;
/// Cells per block of the [`Memo`] (four table rows at `A` = 63).
pub(super) const MEMO_BLOCK: usize = 1 << MEMO_SHIFT;

impl Memo {
    /// An empty memo for a table of `cells` cells.
    pub(super) fn new(cells: usize) -> Memo {
        Memo {
            blocks: vec![0; cells.div_ceil(MEMO_BLOCK)],
            chunks: Vec::new(),
        }
    }

    /// Whether it has not been made yet.
    pub(super) fn is_empty(&self) -> bool {
        self.blocks.is_empty()
    }

    /// The answer kept for cell `at` (0: none).
    #[inline(always)]
    pub(super) fn get(&self, at: usize) -> u8 {
        match self.blocks[at >> MEMO_SHIFT] {
            0 => 0,
            k => self.chunks[(k as usize - 1) << MEMO_SHIFT | (at & (MEMO_BLOCK - 1))],
        }
    }

    /// Keeps `answer` for cell `at`.
    pub(super) fn set(&mut self, at: usize, answer: u8) {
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
    pub(super) fn held(&self) -> usize {
        self.chunks.len()
    }
}

/// Bits `lo ..= hi` of a row (`lo <= hi < 64`).
#[inline(always)]
pub(super) fn run_bits(lo: usize, hi: usize) -> u64 {
    (u64::MAX >> (63 - (hi - lo))) << lo
}

/// The cells a full palette searches (with one `Search`) before it makes
/// [`PlaneMasks`]: making them costs about as much as 2,000 searches row
/// by row (two 64x64 bit transposes a plane; about 0.7M instructions at
/// `A` = 63), each search by plane saving about 300 instructions;
/// Figure 1 searches about 120 cells, many-1024 about 12,400.
pub(super) const PLANES_AFTER: u32 = 1024;

/// For a full palette's table with row bits (`A` <= 63) and a `Search`
/// `s` >= 0, per plane `R` and cell coordinate `B0`: the rows `G` (a bit
/// each) that hold an index somewhere in `B0 ..= min(A, B0+s)` (the
/// upper box's run of `B`) and in `max(0, B0-s) ..= B0` (the lower
/// box's). One test of a plane's mask stands for the tests of the box's
/// rows in that plane. Each row's bits smeared over the `s+1` cells of a
/// run (bit `B0` set when the run from `B0` meets a set bit), then each
/// plane's 64 rows of those bits transposed.
#[derive(Debug, Clone, Default)]
pub(super) struct PlaneMasks {
    /// `masks[R * side + B0]` for the upper runs, then
    /// `masks[side² + R * side + B0]` for the lower ones; empty: not made.
    pub(super) masks: Vec<u64>,
}

impl PlaneMasks {
    /// The masks of the table whose `row_bits` (rows of `side` <= 64
    /// cells) are given, for `Search` = `search` >= 0.
    pub(super) fn new(row_bits: &[u64], side: usize, search: i32) -> PlaneMasks {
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
    pub(super) fn is_empty(&self) -> bool {
        self.masks.is_empty()
    }
}

/// `x | shift(x, 1) | ... | shift(x, s)` for `s` <= 63, in doublings.
#[inline(always)]
pub(super) fn smear(x: u64, s: u32, shift: impl Fn(u64, u32) -> u64) -> u64 {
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
pub(super) fn transpose64(m: &mut [u64; 64]) {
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
