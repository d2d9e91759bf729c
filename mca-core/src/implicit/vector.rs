//! Vector kernels of the iterative path: dot products and element-wise updates, in
//! parallel over fixed chunks.
//!
//! A dot product sums each chunk of [`CHUNK`] entries sequentially and then the chunk
//! sums in order, so its value depends on the length alone, never on the number of
//! threads.

use crate::math::Real;
use rayon::prelude::*;

/// Entries per parallel task (and per partial sum of a dot product).
pub const CHUNK: usize = 8192;

/// `x . y`, the same value for any number of threads.
pub fn dot(x: &[Real], y: &[Real]) -> Real {
    debug_assert_eq!(x.len(), y.len());
    if x.len() <= CHUNK {
        return seq_dot(x, y);
    }
    let parts: Vec<Real> = x
        .par_chunks(CHUNK)
        .zip(y.par_chunks(CHUNK))
        .map(|(a, b)| seq_dot(a, b))
        .collect();
    parts.iter().sum()
}

fn seq_dot(x: &[Real], y: &[Real]) -> Real {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// `f(i, &mut x[i])` for every entry, chunks in parallel.
pub fn update(x: &mut [Real], f: impl Fn(usize, &mut Real) + Sync) {
    x.par_chunks_mut(CHUNK).enumerate().for_each(|(c, part)| {
        let i0 = c * CHUNK;
        for (q, v) in part.iter_mut().enumerate() {
            f(i0 + q, v);
        }
    });
}

/// `f(i, &mut x[i], &mut y[i])` for every entry of two vectors of one length, chunks
/// in parallel.
pub fn update2(x: &mut [Real], y: &mut [Real], f: impl Fn(usize, &mut Real, &mut Real) + Sync) {
    debug_assert_eq!(x.len(), y.len());
    x.par_chunks_mut(CHUNK)
        .zip(y.par_chunks_mut(CHUNK))
        .enumerate()
        .for_each(|(c, (px, py))| {
            let i0 = c * CHUNK;
            for (q, (a, b)) in px.iter_mut().zip(py.iter_mut()).enumerate() {
                f(i0 + q, a, b);
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chunked dot product equals the chunk-by-chunk sequential sum on every
    /// thread count (rayon pools of 1 and 3 threads).
    #[test]
    fn dot_is_independent_of_threads() {
        let n = 5 * CHUNK + 123;
        let x: Vec<Real> = (0..n)
            .map(|i| ((i * 7919) % 1000) as Real * 1e-3 - 0.4)
            .collect();
        let y: Vec<Real> = (0..n)
            .map(|i| ((i * 104_729) % 997) as Real * 1e-2)
            .collect();
        let expected: Real = x
            .chunks(CHUNK)
            .zip(y.chunks(CHUNK))
            .map(|(a, b)| a.iter().zip(b).map(|(a, b)| a * b).sum::<Real>())
            .sum();
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let got = pool.install(|| dot(&x, &y));
            assert_eq!(got.to_bits(), expected.to_bits(), "{threads} threads");
        }
    }

    #[test]
    fn updates_see_their_index() {
        let n = 3 * CHUNK + 5;
        let mut x = vec![0.0; n];
        let mut y = vec![1.0; n];
        update(&mut x, |i, v| *v = i as Real);
        update2(&mut x, &mut y, |i, a, b| {
            *b += *a;
            *a -= i as Real;
        });
        assert!(x.iter().all(|&v| v == 0.0));
        assert!(y.iter().enumerate().all(|(i, &v)| v == i as Real + 1.0));
    }
}
