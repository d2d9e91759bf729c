//! Sine and cosine of the small rotation angles of one time step (the twirl of the
//! stored pair vectors, formulation 7.3), by their Taylor series where that is as exact
//! as the library's functions and much cheaper, in one expression that scalar and
//! vector code evaluate alike.

use super::Real;
use std::ops::{Add, Mul};

/// Below this magnitude, rad, [`sin_cos`] sums the series: the first omitted terms,
/// `x^9 / 9!` and `x^10 / 10!`, are below `1e-20` of the values, far under half an ulp,
/// so only the rounding of the evaluation (about one ulp) remains.
pub const SERIES_BELOW: Real = 1.0 / 64.0;

/// `(sin x, cos x)` by the Taylor series to `x^7` and `x^8` (Horner in `x^2`), for any
/// number type with the IEEE operations; `k` makes a number of that type from a
/// constant. The same operations in the same order for every type, so a lane of a
/// vector type gets the bits of the scalar. Accurate for `|x| <` [`SERIES_BELOW`].
#[inline(always)]
pub fn series_sin_cos<T>(x: T, k: impl Fn(Real) -> T) -> (T, T)
where
    T: Copy + Add<Output = T> + Mul<Output = T>,
{
    let x2 = x * x;
    let s = x + x * (x2 * (k(-1.0 / 6.0) + x2 * (k(1.0 / 120.0) + x2 * k(-1.0 / 5040.0))));
    let c = k(1.0)
        + x2 * (k(-0.5) + x2 * (k(1.0 / 24.0) + x2 * (k(-1.0 / 720.0) + x2 * k(1.0 / 40320.0))));
    (s, c)
}

/// `(sin x, cos x)` of an angle `x`, rad: the series below [`SERIES_BELOW`], the
/// library's functions above.
#[inline]
pub fn sin_cos(x: Real) -> (Real, Real) {
    if x.abs() < SERIES_BELOW {
        series_sin_cos(x, |v| v)
    } else {
        x.sin_cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in ulps between two finite values of one sign.
    fn ulps(a: Real, b: Real) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn series_is_within_one_ulp_of_the_library_below_the_switch() {
        let mut worst = [0u64; 2];
        let n = 200_000;
        for k in 0..=n {
            // Magnitudes from 1e-12 rad up to the switch, both signs.
            let t = k as Real / n as Real;
            let m = 1e-12 * (SERIES_BELOW / 1e-12).powf(t) * (1.0 - 1e-15);
            for x in [m, -m] {
                let (s, c) = sin_cos(x);
                let (s_lib, c_lib) = x.sin_cos();
                worst[0] = worst[0].max(ulps(s, s_lib));
                worst[1] = worst[1].max(ulps(c, c_lib));
            }
        }
        println!("worst ulps (sin, cos): {worst:?}");
        assert!(
            worst[0] <= 1 && worst[1] <= 1,
            "worst ulps (sin, cos) {worst:?}"
        );
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    #[test]
    fn library_values_above_the_switch() {
        for x in [SERIES_BELOW, -SERIES_BELOW, 0.3, -2.0, 7.5] {
            assert_eq!(sin_cos(x), x.sin_cos());
        }
    }
}
