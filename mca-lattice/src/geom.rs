//! Small dimension-generic vector helpers used by shapes and generation.

use mca_core::math::{Dim, Real, VectorSpace};

/// Unit vector along axis `k`.
#[inline]
pub(crate) fn unit<D: Dim>(k: usize) -> D::Vector {
    let mut c = [0.0; 3];
    c[k] = 1.0;
    D::vector(&c[..D::N])
}

/// Vector with every component equal to `s`.
#[inline]
pub(crate) fn splat<D: Dim>(s: Real) -> D::Vector {
    D::vector(&[s, s, s][..D::N])
}

/// Component-wise map of one vector.
#[inline]
pub(crate) fn map<D: Dim>(v: &D::Vector, f: impl Fn(usize, Real) -> Real) -> D::Vector {
    let mut out = *v;
    for k in 0..D::N {
        D::set_component(&mut out, k, f(k, D::component(v, k)));
    }
    out
}

/// Column `k` of the rotation matrix, `R e_k`.
#[inline]
pub(crate) fn column<D: Dim>(r: &D::Rotation, k: usize) -> D::Vector {
    D::rotate(r, &unit::<D>(k))
}

/// `R^T v`, using `(R^T v)_k = (R e_k) . v`.
#[inline]
pub(crate) fn rotate_inverse<D: Dim>(r: &D::Rotation, v: &D::Vector) -> D::Vector {
    let mut out = *v;
    for k in 0..D::N {
        D::set_component(&mut out, k, column::<D>(r, k).dot(v));
    }
    out
}

/// Axis-aligned box `(lo, hi)` covering the image `R [lo, hi] + t` of a box.
pub(crate) fn rotated_bounds<D: Dim>(
    r: &D::Rotation,
    t: &D::Vector,
    lo: &D::Vector,
    hi: &D::Vector,
) -> (D::Vector, D::Vector) {
    let centre = (*lo + *hi) * 0.5;
    let half = (*hi - *lo) * 0.5;
    let c = D::rotate(r, &centre) + *t;
    // half extent along world axis m: sum_k |R_mk| half_k
    let mut ext = D::Vector::zero();
    for k in 0..D::N {
        let col = column::<D>(r, k);
        let hk = D::component(&half, k);
        ext += map::<D>(&col, |_, x| x.abs() * hk);
    }
    (c - ext, c + ext)
}

/// Axis-aligned box `(lo, hi)` in the lattice frame covering `R^T ([lo, hi] - origin)`.
pub(crate) fn inverse_rotated_bounds<D: Dim>(
    r: &D::Rotation,
    origin: &D::Vector,
    lo: &D::Vector,
    hi: &D::Vector,
) -> (D::Vector, D::Vector) {
    let centre = (*lo + *hi) * 0.5 - *origin;
    let half = (*hi - *lo) * 0.5;
    let c = rotate_inverse::<D>(r, &centre);
    // half extent along lattice axis k: sum_m |R_mk| half_m = |R e_k| . half
    let mut ext = D::Vector::zero();
    for k in 0..D::N {
        let col = column::<D>(r, k);
        let e: Real = (0..D::N)
            .map(|m| D::component(&col, m).abs() * D::component(&half, m))
            .sum();
        D::set_component(&mut ext, k, e);
    }
    (c - ext, c + ext)
}

/// Largest deviation `max |(R e_k).(R e_l) - delta_kl|` from orthonormality.
pub(crate) fn orthonormality_error<D: Dim>(r: &D::Rotation) -> Real {
    let mut err: Real = 0.0;
    for k in 0..D::N {
        let ck = column::<D>(r, k);
        for l in 0..D::N {
            let cl = column::<D>(r, l);
            let delta = if k == l { 1.0 } else { 0.0 };
            let e = (ck.dot(&cl) - delta).abs();
            // NaN must be reported, not swallowed by `max`.
            err = if e.is_nan() { Real::NAN } else { err.max(e) };
            if err.is_nan() {
                return err;
            }
        }
    }
    err
}

/// True when every component is finite.
#[inline]
pub(crate) fn finite<D: Dim>(v: &D::Vector) -> bool {
    v.is_finite()
}
