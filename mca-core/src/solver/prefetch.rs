//! Software prefetch of the automaton state the pair passes touch out of order.
//!
//! The pair kinematics and the force scatter run over the pairs in order, so the `i`
//! ends of the pairs follow each other, but their `j` ends come as about seven
//! interleaved sequences, one per neighbour direction (automata are in Morton order).
//! That is more than the hardware prefetcher follows, so past the cache (from about 1e5
//! automata) those accesses wait on memory; asking for them some pairs ahead hides part
//! of that wait. The kinematics fetches the motion of the `j` ends, the scatter the
//! force, torque and stress sums it adds the pair to (which took the scatter from
//! 0.48-0.58 s to 0.37-0.39 s of a 1e5 and 1e6 FCC bench run, about 5 % of the step). A
//! prefetch only warms the cache: no value changes.
//!
//! The gathers over automata read the pairs an automaton is side `j` of in the same
//! way, but prefetching those made the force gather 6-27 % slower once the arrays were
//! on huge pages (measured in one process), so they do not.

/// Pairs above which the pair passes prefetch. Below, the pair and automaton state
/// (about 1 KB an automaton, 6 pairs an automaton in 3D) stays in the last-level cache,
/// where a prefetch only adds instructions (alternated runs at 1e3 and 1e4 automata
/// looked 6-7 % slower with it; not resolved in one process).
pub(super) const ABOVE_PAIRS: usize = 1 << 17;

/// Whether a pair pass over `pairs` pairs prefetches (see [`ABOVE_PAIRS`]).
#[inline]
pub(super) fn worth_it(pairs: usize) -> bool {
    pairs > ABOVE_PAIRS
}

/// How many pairs ahead of the ones being worked on the pair passes fetch the state of
/// their `j` ends.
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
