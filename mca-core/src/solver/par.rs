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
pub(super) fn ordered_sum(parts: Vec<f64>) -> f64 {
    parts.into_iter().fold(0.0, |s, x| s + x)
}
