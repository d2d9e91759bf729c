//! Software prefetch of values a pass reads out of order, a little ahead of their use.
//!
//! The gathers over automata read, for each automaton, the pairs it is side `j` of:
//! pairs of lower automata, one sequence per neighbour direction and per pair array.
//! The pair kinematics reads the motion of each pair's `j` end, again one sequence per
//! neighbour direction. There are more such sequences than the hardware prefetcher
//! follows, so past the cache (from about 1e5 automata) such reads wait on memory.
//! Asking for them a few automata or pairs ahead hides part of that wait. A prefetch
//! only warms the cache: no value changes.

use super::state::{Incidence, Pairs};
use crate::math::Dim;

/// Pairs above which the passes prefetch. Below, the pair and automaton state (about
/// 1 KB an automaton, 6 pairs an automaton in 3D) stays in the last-level cache, and
/// prefetching only adds instructions: it made 1e3 and 1e4 automata 6-7 % slower.
pub(super) const ABOVE_PAIRS: usize = 1 << 17;

/// Whether the passes over `pairs` pairs prefetch (see [`ABOVE_PAIRS`]).
#[inline]
pub(super) fn worth_it(pairs: usize) -> bool {
    pairs > ABOVE_PAIRS
}

/// How many automata ahead of the one being gathered the pair values are fetched.
pub(super) const AHEAD: usize = 16;

/// How many pairs ahead of the ones being updated the pair kinematics fetches the
/// motion of their `j` ends.
pub(super) const AHEAD_PAIRS: usize = 64;

/// Asks the cache for element `k` of `s` (both ends, so an element across two lines is
/// fetched whole); nothing when `k` is out of range or on other architectures.
#[inline(always)]
pub(super) fn element<T>(s: &[T], k: usize) {
    #[cfg(target_arch = "x86_64")]
    if k < s.len() {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        // SAFETY: `k` is in range, so both addresses lie inside the slice's allocation;
        // a prefetch reads nothing and cannot fault.
        unsafe {
            let p = s.as_ptr().add(k).cast::<i8>();
            _mm_prefetch::<_MM_HINT_T0>(p);
            if size_of::<T>() > 8 {
                _mm_prefetch::<_MM_HINT_T0>(p.add(size_of::<T>() - 1));
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (s, k);
}

/// Fetches what a gather of automaton `a` reads of the pairs it is side `j` of (the
/// pairs it is side `i` of follow each other in memory, which the hardware fetches by
/// itself); nothing when `a` is past the last automaton.
#[inline(always)]
pub(super) fn pairs_of<D: Dim>(a: usize, p: &Pairs<D>, inc: &Incidence) {
    if a + 1 >= inc.offsets.len() {
        return;
    }
    for &e in inc.of(a) {
        if e & 1 == 1 {
            let k = (e >> 1) as usize;
            element(&p.normal, k);
            element(&p.tau, k);
            element(&p.couple, k);
            element(&p.sigma, k);
            element(&p.lever, k);
            element(&p.dist, k);
        }
    }
}
