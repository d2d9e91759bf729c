//! Deterministic data-parallel loops.
//!
//! Every parallel pass of a step splits its index range into chunks of a fixed size
//! [`CHUNK`], independent of the thread count, and each index is written by exactly one
//! chunk. Per-element results are therefore identical on any number of threads, and
//! sums are taken per chunk and then over the chunks in order, so they are too.

/// Automata or pairs per parallel task.
pub(super) const CHUNK: usize = 2048;

/// Sums per-chunk partial sums in chunk order.
#[inline]
pub(super) fn ordered_sum(parts: &[f64]) -> f64 {
    parts.iter().fold(0.0, |s, x| s + x)
}

/// A slice that the chunks of one parallel pass write at disjoint index ranges (the
/// incidence entries of each chunk's automata), without a per-step list of sub-slices.
pub(super) struct DisjointSlice<'a, T> {
    ptr: *mut T,
    len: usize,
    _borrow: std::marker::PhantomData<&'a mut [T]>,
}

// SAFETY: the slice is only reached through `range`, whose callers take disjoint
// ranges, so no element is accessed from two threads.
unsafe impl<T: Send> Sync for DisjointSlice<'_, T> {}

impl<'a, T> DisjointSlice<'a, T> {
    /// Borrows `s` for one parallel pass.
    pub(super) fn new(s: &'a mut [T]) -> Self {
        DisjointSlice {
            ptr: s.as_mut_ptr(),
            len: s.len(),
            _borrow: std::marker::PhantomData,
        }
    }

    /// The elements `lo..hi`.
    ///
    /// # Safety
    /// Ranges taken during one pass must not overlap.
    #[allow(clippy::mut_from_ref)]
    pub(super) unsafe fn range(&self, lo: usize, hi: usize) -> &'a mut [T] {
        assert!(
            lo <= hi && hi <= self.len,
            "range {lo}..{hi} outside 0..{}",
            self.len
        );
        // SAFETY: in bounds (checked above); disjoint from other ranges of the pass
        // (the caller's contract), and the borrow lives as long as `'a`.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(lo), hi - lo) }
    }
}
