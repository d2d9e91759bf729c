//! The largest eigenvalue of `M^-1/2 K M^-1/2` by restarted Lanczos, and the critical
//! time step of velocity Verlet `dt_crit = 2 / sqrt(lambda_max)` (formulation 10.2).

use super::model::LinearModel;
use super::sparse::{FactorKind, Factorization};
use crate::error::{Error, Result};
use crate::math::{Dim, Real};

/// Settings of the Lanczos iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LanczosOptions {
    /// Krylov subspace size per cycle (full reorthogonalisation inside a cycle; the next
    /// cycle restarts from the Ritz vector of the largest Ritz value).
    pub krylov: usize,
    /// Limit on operator applications.
    pub max_products: usize,
    /// Stop when the Ritz residual `|H y - theta y|` is below `tol * theta` (then
    /// `|theta - lambda_max| <= tol * theta` for the eigenvalue nearest `theta`).
    pub tol: Real,
    /// Seed of the deterministic start vector.
    pub seed: u64,
}

impl Default for LanczosOptions {
    fn default() -> Self {
        LanczosOptions {
            krylov: 60,
            max_products: 5000,
            tol: 1e-7,
            seed: 0x5eed_1a2c,
        }
    }
}

/// An extreme eigenvalue estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EigenEstimate {
    /// Largest Ritz value (a lower bound of the largest eigenvalue).
    pub value: Real,
    /// Ritz residual relative to `value`.
    pub residual: Real,
    /// Operator applications made.
    pub products: usize,
    /// Whether the residual reached the tolerance (else the Ritz value stagnated or the
    /// product limit was hit).
    pub converged: bool,
}

/// The critical time step of the linearised system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalTimeStep {
    /// Largest eigenvalue of `M^-1/2 K M^-1/2`, 1/s^2.
    pub lambda_max: Real,
    /// Largest angular frequency `sqrt(lambda_max)`, rad/s.
    pub omega_max: Real,
    /// `2 / omega_max`, s: velocity Verlet is unstable above it.
    pub dt_crit: Real,
    /// The eigenvalue estimate.
    pub estimate: EigenEstimate,
}

/// Deterministic start vector in `[-1, 1]` (splitmix64).
fn start_vector(n: usize, seed: u64) -> Vec<Real> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            (z >> 11) as Real / (1u64 << 53) as Real * 2.0 - 1.0
        })
        .collect()
}

fn dot(a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn normalise(v: &mut [Real]) -> Real {
    let n = dot(v, v).sqrt();
    if n > 0.0 {
        v.iter_mut().for_each(|x| *x /= n);
    }
    n
}

/// Largest eigenvalue of a symmetric operator of order `n` given by `apply(x, y)`
/// (`y = H x`), by explicitly restarted Lanczos with full reorthogonalisation.
pub fn largest_eigenvalue(
    n: usize,
    mut apply: impl FnMut(&[Real], &mut [Real]),
    opts: &LanczosOptions,
) -> EigenEstimate {
    let m = opts.krylov.clamp(2, n.max(2)).min(n.max(1));
    let mut v = start_vector(n, opts.seed);
    normalise(&mut v);
    let mut products = 0usize;
    let mut best = EigenEstimate {
        value: 0.0,
        residual: Real::INFINITY,
        products: 0,
        converged: false,
    };
    let mut last_theta: Real = 0.0;
    let mut stagnant = 0;
    let mut w = vec![0.0; n];
    while products < opts.max_products {
        let mut q: Vec<Vec<Real>> = vec![v.clone()];
        let mut alpha = Vec::with_capacity(m);
        let mut beta: Vec<Real> = Vec::with_capacity(m);
        for j in 0..m {
            apply(&q[j], &mut w);
            products += 1;
            let a = dot(&q[j], &w);
            alpha.push(a);
            // Full reorthogonalisation (twice is enough).
            for _ in 0..2 {
                for qi in &q {
                    let c = dot(qi, &w);
                    w.iter_mut().zip(qi).for_each(|(x, y)| *x -= c * y);
                }
            }
            let b = dot(&w, &w).sqrt();
            beta.push(b);
            if j + 1 == m || b <= 1e-14 * a.abs().max(Real::MIN_POSITIVE) {
                break;
            }
            let next: Vec<Real> = w.iter().map(|x| x / b).collect();
            q.push(next);
        }
        let k = alpha.len();
        let mut t = nalgebra::DMatrix::<Real>::zeros(k, k);
        for i in 0..k {
            t[(i, i)] = alpha[i];
            if i + 1 < k {
                t[(i, i + 1)] = beta[i];
                t[(i + 1, i)] = beta[i];
            }
        }
        let eig = t.symmetric_eigen();
        let (imax, theta) = eig.eigenvalues.iter().cloned().enumerate().fold(
            (0, Real::NEG_INFINITY),
            |b, (i, x)| if x > b.1 { (i, x) } else { b },
        );
        let s = eig.eigenvectors.column(imax);
        let res = (beta[k - 1] * s[k - 1]).abs() / theta.abs().max(Real::MIN_POSITIVE);
        best = EigenEstimate {
            value: theta,
            residual: res,
            products,
            converged: res <= opts.tol,
        };
        if best.converged || k < m {
            best.converged = true;
            break;
        }
        if (theta - last_theta).abs() <= 1e-13 * theta.abs() {
            stagnant += 1;
            if stagnant >= 2 {
                break;
            }
        } else {
            stagnant = 0;
        }
        last_theta = theta;
        // Restart from the Ritz vector.
        v.iter_mut().for_each(|x| *x = 0.0);
        for (i, qi) in q.iter().enumerate().take(k) {
            let c = s[i];
            v.iter_mut().zip(qi).for_each(|(x, y)| *x += c * y);
        }
        normalise(&mut v);
    }
    best
}

impl<D: Dim> LinearModel<D> {
    /// Critical time step `2 / sqrt(lambda_max(M^-1/2 K M^-1/2))` of the free
    /// (unsupported) linearised system, with `K` the exact stiffness (pivots
    /// eliminated through a sparse factorization of the pivot block).
    pub fn critical_time_step(&self, opts: &LanczosOptions) -> Result<CriticalTimeStep> {
        let tangent = self.assemble();
        let nm = tangent.n_motion;
        let np = tangent.n_pivot();
        let a = &tangent.matrix;
        let pivots: Vec<usize> = (nm..nm + np).collect();
        let app = a.principal(&pivots);
        let fact = if np > 0 {
            Some(Factorization::new(&app, FactorKind::Auto)?)
        } else {
            None
        };
        let inv_sqrt_m: Vec<Real> = self
            .mass_diagonal()
            .iter()
            .map(|m| 1.0 / m.sqrt())
            .collect();
        let mut full = vec![0.0; a.n];
        let mut out = vec![0.0; a.n];
        let apply = |x: &[Real], y: &mut [Real]| {
            full.iter_mut().for_each(|v| *v = 0.0);
            for i in 0..nm {
                full[i] = x[i] * inv_sqrt_m[i];
            }
            a.mul_vec(&full, &mut out);
            let kuu: Vec<Real> = out[..nm].to_vec();
            if let Some(f) = &fact {
                let mut z: Vec<Real> = out[nm..].to_vec();
                f.solve_in_place(&mut z);
                full.iter_mut().for_each(|v| *v = 0.0);
                full[nm..].copy_from_slice(&z);
                a.mul_vec(&full, &mut out);
                for i in 0..nm {
                    y[i] = (kuu[i] - out[i]) * inv_sqrt_m[i];
                }
            } else {
                for i in 0..nm {
                    y[i] = kuu[i] * inv_sqrt_m[i];
                }
            }
        };
        let est = largest_eigenvalue(nm, apply, opts);
        if !(est.value.is_finite() && est.value > 0.0) {
            return Err(Error::Invalid {
                what: "critical time step".into(),
                why: format!("the largest eigenvalue estimate is {}", est.value),
            });
        }
        let omega = est.value.sqrt();
        Ok(CriticalTimeStep {
            lambda_max: est.value,
            omega_max: omega,
            dt_crit: 2.0 / omega,
            estimate: est,
        })
    }
}
