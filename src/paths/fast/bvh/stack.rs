//! A traversal's stack: two arrays of 8-byte words, uninitialised, read only below its top.

use super::*;

/// A traversal's stack: entries `(start, count, lower)`, a leaf
/// (`count > 0`) or a quad (`count == 0`, `start` its index) with a lower
/// bound of its valid `t`, held as two arrays of 8-byte words (the
/// entries are written and read a word at a time, so each read is served
/// from the write before it; a 16-byte read of two narrower writes stalls
/// the CPU). Made uninitialised (zeroing its 1 KiB cost each ray about 35
/// instructions): the traversal reads only entries below its top, each
/// written before (the reads are `unsafe` for that reason), and each
/// access is within the arrays (checked; the traversal pushes only with
/// four free entries).
pub(super) struct Stack {
    /// [`code_of`] words.
    pub(super) code: [MaybeUninit<u64>; Stack::DEPTH],
    pub(super) lower: [MaybeUninit<f64>; Stack::DEPTH],
}

impl Stack {
    pub(super) const DEPTH: usize = 64;

    #[inline(always)]
    pub(super) fn new() -> Stack {
        Stack {
            code: [MaybeUninit::uninit(); Stack::DEPTH],
            lower: [MaybeUninit::uninit(); Stack::DEPTH],
        }
    }

    /// Writes entry `k` (checked).
    #[inline(always)]
    pub(super) fn set(&mut self, k: usize, start: u32, count: u32, lower: f64) {
        assert!(k < Stack::DEPTH);
        // SAFETY: `k` is within the arrays (checked above).
        unsafe { self.set_code(k, code_of(start, count), lower) };
    }

    /// Writes entry `k` with its `start` and `count` as one word
    /// ([`code_of`]).
    ///
    /// # Safety
    ///
    /// `k < Stack::DEPTH` (not checked: the traversal's pushes are within
    /// the four free entries it makes sure of).
    #[inline(always)]
    pub(super) unsafe fn set_code(&mut self, k: usize, code: u64, lower: f64) {
        debug_assert!(k < Stack::DEPTH);
        // SAFETY: `k` is within the arrays (this function's contract).
        unsafe {
            *self.code.get_unchecked_mut(k) = MaybeUninit::new(code);
            *self.lower.get_unchecked_mut(k) = MaybeUninit::new(lower);
        }
    }

    /// Entry `k`.
    ///
    /// # Safety
    ///
    /// `k < Stack::DEPTH`, and entry `k` was written ([`Stack::set`],
    /// [`Stack::set_code`], [`Stack::lift`]).
    #[inline(always)]
    pub(super) unsafe fn get(&self, k: usize) -> (u32, u32, f64) {
        debug_assert!(k < Stack::DEPTH);
        // SAFETY: within the arrays and written (this function's
        // contract).
        let (code, lower) = unsafe {
            (
                self.code.get_unchecked(k).assume_init(),
                self.lower.get_unchecked(k).assume_init(),
            )
        };
        let (start, count) = code_parts(code);
        (start, count, lower)
    }

    /// The lower bound of entry `k`.
    ///
    /// # Safety
    ///
    /// As for [`Stack::get`].
    #[inline(always)]
    pub(super) unsafe fn lower(&self, k: usize) -> f64 {
        debug_assert!(k < Stack::DEPTH);
        // SAFETY: within the array and written (this function's contract).
        unsafe { self.lower.get_unchecked(k).assume_init() }
    }

    /// Copies entry `k` to `k + 1` (a copy of the words as they are: no
    /// read of their values).
    ///
    /// # Safety
    ///
    /// `k + 1 < Stack::DEPTH`.
    #[inline(always)]
    pub(super) unsafe fn lift(&mut self, k: usize) {
        debug_assert!(k + 1 < Stack::DEPTH);
        // SAFETY: `k` and `k + 1` are within the arrays (this function's
        // contract).
        unsafe {
            *self.code.get_unchecked_mut(k + 1) = *self.code.get_unchecked(k);
            *self.lower.get_unchecked_mut(k + 1) = *self.lower.get_unchecked(k);
        }
    }
}
