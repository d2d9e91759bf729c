//! Preconditioned conjugate gradients for symmetric positive definite operators.

use super::csr::dot;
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
    mut m: impl FnMut(&[Real], &mut [Real]),
    b: &[Real],
    x: &mut [Real],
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
    let mut r = vec![0.0; n];
    a(x, &mut r);
    r.iter_mut().zip(b).for_each(|(r, b)| *r = b - *r);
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
        a(&p, &mut q);
        let pq = dot(&p, &q);
        if pq.is_nan() || pq <= 0.0 {
            // Not positive definite (or broken down): report as not converged.
            break;
        }
        let alpha = rz / pq;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * q[i];
        }
        it += 1;
        rel = dot(&r, &r).sqrt() / bn;
        if rel <= tol {
            break;
        }
        m(&r, &mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    CgOutcome {
        iterations: it,
        residual: rel,
        converged: rel <= tol,
    }
}
