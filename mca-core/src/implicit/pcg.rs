//! Preconditioned conjugate gradients for symmetric positive definite operators.

use super::vector::{dot, update, update2};
use crate::math::Real;

/// Outcome of a conjugate-gradient solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CgOutcome {
    /// Iterations done.
    pub iterations: usize,
    /// Relative residual `|b - A x|_2 / |b|_2` of the recurrence at the end.
    pub residual: Real,
    /// True when `residual <= tolerance`.
    pub converged: bool,
}

/// Solves `A x = b` for symmetric positive definite `A` by conjugate gradients with the
/// symmetric positive definite preconditioner `m` (`z = M^-1 r`), starting from `x`.
/// Stops when `|r|_2 <= tol |b|_2` or after `max_iter` iterations. `a(x, y)` sets
/// `y = A x`; `m(r, z)` sets `z = M^-1 r`.
pub fn pcg(
    mut a: impl FnMut(&[Real], &mut [Real]),
    m: impl FnMut(&[Real], &mut [Real]),
    b: &[Real],
    x: &mut [Real],
    tol: Real,
    max_iter: usize,
) -> CgOutcome {
    let mut r = vec![0.0; b.len()];
    a(x, &mut r);
    update(&mut r, |i, r| *r = b[i] - *r);
    pcg_from_residual(|x, y, _| a(x, y), m, b, x, r, tol, max_iter)
}

/// [`pcg`] with the residual `r = b - A x` of the start `x` given (saves a product
/// when the caller has it). The operator `a(x, y, rel)` is also told the relative
/// residual `rel` the iteration has reached, so an operator that is itself an inner
/// solve can be less accurate as the outer iteration converges (the residual gap of
/// an inexact product `A p + e` grows by `alpha |e|`, and `alpha |A p|` is of the
/// order of the residual, so an error `|e| <= eta |A p|` with `eta` proportional to
/// `tol / rel` keeps the gap proportional to `tol`).
pub fn pcg_from_residual(
    mut a: impl FnMut(&[Real], &mut [Real], Real),
    mut m: impl FnMut(&[Real], &mut [Real]),
    b: &[Real],
    x: &mut [Real],
    mut r: Vec<Real>,
    tol: Real,
    max_iter: usize,
) -> CgOutcome {
    let n = b.len();
    let bn = dot(b, b).sqrt();
    if bn == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return CgOutcome {
            iterations: 0,
            residual: 0.0,
            converged: true,
        };
    }
    let mut rel = dot(&r, &r).sqrt() / bn;
    if rel <= tol {
        // Converged from the start (a warm start): no preconditioner application.
        return CgOutcome {
            iterations: 0,
            residual: rel,
            converged: true,
        };
    }
    let mut z = vec![0.0; n];
    m(&r, &mut z);
    let mut p = z.clone();
    let mut q = vec![0.0; n];
    let mut rz = dot(&r, &z);
    let mut it = 0;
    while rel > tol && it < max_iter {
        a(&p, &mut q, rel);
        let pq = dot(&p, &q);
        if pq.is_nan() || pq <= 0.0 {
            // Not positive definite (or broken down): report as not converged.
            break;
        }
        let alpha = rz / pq;
        update2(x, &mut r, |i, x, r| {
            *x += alpha * p[i];
            *r -= alpha * q[i];
        });
        it += 1;
        rel = dot(&r, &r).sqrt() / bn;
        if rel <= tol {
            break;
        }
        m(&r, &mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        update(&mut p, |i, p| *p = z[i] + beta * *p);
    }
    CgOutcome {
        iterations: it,
        residual: rel,
        converged: rel <= tol,
    }
}
