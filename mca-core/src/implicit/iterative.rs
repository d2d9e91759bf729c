//! The iterative solution of the reduced static system: preconditioned conjugate
//! gradients on the stiffness of the motion `S = A_mm - A_mp A_pp^-1 A_pm` (the Schur
//! complement of the pivot block), the pivot block solved inside each product.
//!
//! The augmented matrix `[A_mm A_mp; A_pm A_pp]` is symmetric but indefinite for
//! `nu > 0` (`A_pp = -N` negative definite), so conjugate gradients do not apply to it;
//! `S` is the condensed stiffness `K_uu + K_up N^-1 K_up^T` (module docs of
//! [`crate::implicit`]), symmetric positive definite once the constraints remove the
//! rigid-body modes, for `nu > 0` and `nu < 0` alike. `N^-1` is dense but `N` is
//! strictly diagonally dominant and well conditioned (one unknown per automaton), so
//! `A_pp^-1 v` is an inner Jacobi-preconditioned conjugate-gradient solve, a few tens
//! of cheap products: to [`INNER_TOL`] where a product must be exact, to a tolerance
//! that grows as the outer residual falls inside the outer iteration ([`INNER_RELAX`]).
//! A right-hand side proportional to the previous one is answered by the same multiple
//! of the previous solution. Specimens mixing `c > 0` and `c < 0`
//! (an indefinite `N`) are refused: the direct solver handles them.
//!
//! Everything runs on the symmetrically equilibrated matrix (`D A D`,
//! `D = |diag A|^-1/2`) so translations, rotations and pivots share one scale; the
//! preconditioner is block Jacobi or smoothed-aggregation multigrid
//! ([`super::precond_amg`]) on `A_mm`, the stiffness without the pivot coupling
//! (sparse, spectrally close to `S`).

use super::csr::Csr;
use super::pcg::{pcg, pcg_from_residual, CgOutcome};
use super::precond_amg::Amg;
use super::precond_jacobi::BlockJacobi;
use super::sparse::SparseMatrix;
use super::vector::{dot, update};
use crate::error::{Error, Result};
use crate::math::Real;
use std::sync::Arc;
use std::time::Instant;

/// Relative residual of the inner pivot solves: the strictest, for the products that
/// start a solve and for the pivots of its answer.
pub const INNER_TOL: Real = 1e-13;
/// Inner tolerance of the products of the outer iteration at relative residual `rel`:
/// `INNER_RELAX * tol / rel` (see [`pcg_from_residual`]), between [`INNER_TOL`] and
/// [`INNER_LOOSEST`]. Summed over the outer iterations the residual gap stays below
/// about `2 INNER_RELAX` times the iterations of the outer tolerance.
pub const INNER_RELAX: Real = 1e-3;
/// Loosest inner tolerance of a relaxed product.
pub const INNER_LOOSEST: Real = 1e-4;
/// Inner tolerance of the products that choose the start of a first solve within its
/// start space: the start only has to be good, its residual is then computed to
/// [`INNER_TOL`].
pub const START_INNER_TOL: Real = 1e-8;
/// Most iterations of an inner pivot solve.
const INNER_MAX: usize = 1000;

/// Preconditioner of the conjugate gradients.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Preconditioner {
    /// Inverse diagonal blocks of each automaton's unknowns.
    BlockJacobi,
    /// Smoothed-aggregation multigrid, rigid-body modes as near-nullspace (default).
    #[default]
    Amg,
}

impl Preconditioner {
    /// `"block-jacobi"` or `"amg"`.
    pub fn name(self) -> &'static str {
        match self {
            Preconditioner::BlockJacobi => "block-jacobi",
            Preconditioner::Amg => "amg",
        }
    }
}

/// Settings of the iterative solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterativeOptions {
    /// Relative residual `|r|_2 / |b|_2` of the equilibrated condensed system at which
    /// the iteration stops (default `1e-10`).
    pub tolerance: Real,
    /// Most iterations (default 5000); more is a convergence error.
    pub max_iterations: usize,
    /// Preconditioner.
    pub preconditioner: Preconditioner,
}

impl Default for IterativeOptions {
    fn default() -> Self {
        IterativeOptions {
            tolerance: 1e-10,
            max_iterations: 5000,
            preconditioner: Preconditioner::Amg,
        }
    }
}

/// What an iterative solve did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IterativeReport {
    /// Outer conjugate-gradient iterations.
    pub iterations: usize,
    /// Inner pivot iterations, summed.
    pub inner_iterations: usize,
    /// Relative residual of the outer iteration.
    pub residual: Real,
    /// Where the solve's time went.
    pub times: IterativeTimes,
}

/// Wall time of an iterative solve by part, s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IterativeTimes {
    /// Choosing the start (previous solution or start space), s.
    pub start_seconds: Real,
    /// In the preconditioner (V-cycles or block Jacobi), s.
    pub precondition_seconds: Real,
    /// In the products with the condensed stiffness of the outer iteration (their
    /// inner pivot solves included), s.
    pub product_seconds: Real,
}

/// A solve kept for the next one (equilibrated unknowns).
struct Previous {
    /// Right-hand side.
    b: Vec<Real>,
    /// Solution, motion and pivots.
    x: Vec<Real>,
    /// Relative residual of the outer iteration.
    residual: Real,
}

/// Largest entry of `b - alpha a` relative to the largest of `b` below which `b` counts
/// as the multiple `alpha a` of a previous right-hand side (round-off of the load
/// scaling).
const PROPORTIONAL: Real = 1e-14;

/// `alpha` with `b = alpha a` to [`PROPORTIONAL`], if there is one (`a` not zero).
fn multiple_of(b: &[Real], a: &[Real]) -> Option<Real> {
    let aa = dot(a, a);
    if b.len() != a.len() || aa <= 0.0 {
        return None;
    }
    let alpha = dot(a, b) / aa;
    let big = b.iter().fold(0.0 as Real, |m, v| m.max(v.abs()));
    let off = b
        .iter()
        .zip(a)
        .fold(0.0 as Real, |m, (b, a)| m.max((b - alpha * a).abs()));
    (alpha.is_finite() && off <= PROPORTIONAL * big).then_some(alpha)
}

enum Precond {
    Jacobi(BlockJacobi),
    Amg(Amg),
}

/// The condensed system and its preconditioner, set up once for many right-hand sides.
pub struct IterativeSolver {
    n_m: usize,
    scale: Vec<Real>,
    /// Shared with the multigrid set-up (its levels keep single-precision copies).
    a_mm: Arc<Csr>,
    a_mp: Csr,
    a_pm: Csr,
    a_pp: Csr,
    /// `1 / |diag A_pp|` and the sign of `diag A_pp`.
    pp_dinv: Vec<Real>,
    pp_sign: Real,
    precond: Precond,
    opts: IterativeOptions,
    /// Set-up time (blocks and preconditioner), s.
    pub setup_seconds: Real,
    /// Part of [`IterativeSolver::setup_seconds`] spent taking the equilibrated blocks
    /// out of the matrix, s.
    pub blocks_seconds: Real,
    /// The previous solve: the start of the next, or its answer for a proportional
    /// right-hand side.
    last: std::sync::Mutex<Option<Previous>>,
    /// Start space of a solve without a previous solution (equilibrated, `k` vectors
    /// row by row) and `k`.
    start: Option<(Vec<Real>, usize)>,
}

impl core::fmt::Debug for IterativeSolver {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "IterativeSolver({})", self.method())
    }
}

impl IterativeSolver {
    /// Sets up the solver of the principal sub-matrix `a[keep, keep]` of the symmetric
    /// `a` (`keep` increasing, not formed: its blocks are taken from `a` directly, and
    /// `a` is dropped before the preconditioner is built), whose
    /// first `n_m` unknowns are motion components (automaton `b` owning
    /// `node_ptr[b]..node_ptr[b + 1]`) and the rest pivots; `null` holds `modes`
    /// rigid-body modes at the motion unknowns, row by row.
    pub fn new(
        a: SparseMatrix,
        keep: &[usize],
        n_m: usize,
        node_ptr: Vec<usize>,
        null: &[Real],
        modes: usize,
        opts: IterativeOptions,
    ) -> Result<Self> {
        let t0 = Instant::now();
        let n = keep.len();
        let scale: Vec<Real> = keep
            .iter()
            .map(|&i| {
                let d = a.get(i, i).abs();
                if d > 0.0 && d.is_finite() {
                    1.0 / d.sqrt()
                } else {
                    1.0
                }
            })
            .collect();
        let mut pos = vec![usize::MAX; a.n];
        for (q, &i) in keep.iter().enumerate() {
            pos[i] = q;
        }
        let block = |rows: std::ops::Range<usize>, cols: std::ops::Range<usize>| {
            Csr::select(&a, keep, &pos, Some(&scale), rows, cols)
        };
        let a_mm = Arc::new(block(0..n_m, 0..n_m));
        let a_mp = block(0..n_m, n_m..n);
        let a_pm = block(n_m..n, 0..n_m);
        let a_pp = block(n_m..n, n_m..n);
        drop(pos);
        drop(a);
        let blocks_seconds = t0.elapsed().as_secs_f64();
        let dpp = a_pp.diagonal();
        let pp_sign = if dpp.first().is_some_and(|&d| d < 0.0) {
            -1.0
        } else {
            1.0
        };
        if dpp.iter().any(|&d| d * pp_sign <= 0.0) {
            return Err(Error::Invalid {
                what: "iterative linear solver".into(),
                why: "the specimen mixes materials with nu > 0 and nu < 0 (or has a \
                      pivot without stiffness): the pivot block is indefinite; use \
                      linear_solver = \"direct\""
                    .into(),
            });
        }
        let pp_dinv: Vec<Real> = dpp.iter().map(|d| 1.0 / d.abs()).collect();
        // The preconditioners approximate A_mm, the stiffness without the pivot
        // coupling (S - A_mm = -A_mp A_pp^-1 A_pm is positive semi-definite and small
        // against A_mm; adding its diagonal-block approximation doubled the stored
        // entries and the set-up time without saving iterations: 31 against 31 on a
        // 3.3e4-automaton FCC block).
        let precond = match opts.preconditioner {
            Preconditioner::BlockJacobi => Precond::Jacobi(BlockJacobi::new(&a_mm, &node_ptr)?),
            Preconditioner::Amg => {
                let null: Vec<Real> = (0..n_m * modes)
                    .map(|k| null[k] / scale[k / modes])
                    .collect();
                Precond::Amg(Amg::new(Arc::clone(&a_mm), node_ptr, null, modes)?)
            }
        };
        Ok(IterativeSolver {
            n_m,
            scale,
            a_mm,
            a_mp,
            a_pm,
            a_pp,
            pp_dinv,
            pp_sign,
            precond,
            opts,
            setup_seconds: t0.elapsed().as_secs_f64(),
            blocks_seconds,
            last: std::sync::Mutex::new(None),
            start: None,
        })
    }

    /// Starts a solve without a previous solution from the best combination (in the
    /// energy norm of `S`) of the `k` vectors `space` at the motion unknowns, row by
    /// row (`space[i * k + j]`: vector `j` at unknown `i`); the affine fields of the
    /// static problem. Costs `k` products with `S`; a near-affine answer then needs
    /// fewer iterations.
    pub fn with_start_space(mut self, space: &[Real], k: usize) -> Self {
        assert_eq!(space.len(), self.n_m * k, "start space: wrong length");
        let eq: Vec<Real> = (0..space.len())
            .map(|q| space[q] / self.scale[q / k])
            .collect();
        self.start = (k > 0).then_some((eq, k));
        self
    }

    /// `"PCG+AMG"` or `"PCG+block-Jacobi"`.
    pub fn method(&self) -> &'static str {
        match self.precond {
            Precond::Jacobi(_) => "PCG+block-Jacobi",
            Precond::Amg(_) => "PCG+AMG",
        }
    }

    /// Multigrid unknowns per level (empty for block Jacobi).
    pub fn levels(&self) -> Vec<usize> {
        match &self.precond {
            Precond::Amg(m) => m.sizes().to_vec(),
            Precond::Jacobi(_) => Vec::new(),
        }
    }

    /// Stored entries of the operator and preconditioner matrices (memory estimate).
    pub fn stored_entries(&self) -> usize {
        let base = self.nonzeros();
        match &self.precond {
            Precond::Amg(m) => base + ((m.complexity() - 1.0) * self.a_mm.nnz() as Real) as usize,
            Precond::Jacobi(_) => base,
        }
    }

    /// Order of the reduced system (motion and pivot unknowns).
    pub fn len(&self) -> usize {
        self.n_m + self.a_pp.rows
    }

    /// True for a system without unknowns.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Stored entries of the reduced matrix (its four blocks).
    pub fn nonzeros(&self) -> usize {
        self.a_mm.nnz() + self.a_mp.nnz() + self.a_pm.nnz() + self.a_pp.nnz()
    }

    /// `y = A x` with the reduced matrix itself (not equilibrated), from its blocks.
    pub fn apply(&self, x: &[Real], y: &mut [Real]) {
        let n_m = self.n_m;
        let xs: Vec<Real> = x.iter().zip(&self.scale).map(|(x, s)| x / s).collect();
        let (xm, xp) = xs.split_at(n_m);
        let (ym, yp) = y.split_at_mut(n_m);
        self.a_mm.mul(xm, ym);
        if !xp.is_empty() {
            let mut t = vec![0.0; n_m];
            self.a_mp.mul(xp, &mut t);
            ym.iter_mut().zip(&t).for_each(|(y, t)| *y += t);
            let mut t = vec![0.0; yp.len()];
            self.a_pm.mul(xm, yp);
            self.a_pp.mul(xp, &mut t);
            yp.iter_mut().zip(&t).for_each(|(y, t)| *y += t);
        }
        y.iter_mut().zip(&self.scale).for_each(|(y, s)| *y /= s);
    }

    /// `y = A_pp^-1 v` by inner conjugate gradients to the relative residual `tol`;
    /// returns the iterations.
    fn pivot_solve(&self, v: &[Real], y: &mut [Real], tol: Real) -> Result<usize> {
        if v.is_empty() {
            return Ok(0);
        }
        let s = self.pp_sign;
        let mut sv = vec![0.0; v.len()];
        update(&mut sv, |i, x| *x = v[i] * s);
        update(y, |_, x| *x = 0.0);
        let out: CgOutcome = pcg(
            |x, q| {
                self.a_pp.mul(x, q);
                update(q, |_, q| *q *= s);
            },
            |r, z| update(z, |i, z| *z = r[i] * self.pp_dinv[i]),
            &sv,
            y,
            tol,
            INNER_MAX,
        );
        if !out.converged {
            return Err(Error::Invalid {
                what: "iterative linear solver".into(),
                why: format!(
                    "the inner pivot solve did not converge: {} iterations, relative \
                     residual {:.3e} (tolerance {tol:.0e})",
                    out.iterations, out.residual
                ),
            });
        }
        Ok(out.iterations)
    }

    /// `y = S x`, the pivot block solved to [`INNER_TOL`]; adds the inner iterations to
    /// `inner`.
    fn schur(&self, x: &[Real], y: &mut [Real], inner: &mut usize) -> Result<()> {
        self.schur_to(x, y, inner, INNER_TOL)
    }

    /// [`IterativeSolver::schur`] with the pivot block solved to `tol`.
    fn schur_to(&self, x: &[Real], y: &mut [Real], inner: &mut usize, tol: Real) -> Result<()> {
        self.a_mm.mul(x, y);
        let np = self.a_pp.rows;
        if np == 0 {
            return Ok(());
        }
        let mut t = vec![0.0; np];
        self.a_pm.mul(x, &mut t);
        let mut w = vec![0.0; np];
        *inner += self.pivot_solve(&t, &mut w, tol)?;
        self.a_mp.mul_sub(&w, y);
        Ok(())
    }

    /// `u = V alpha` minimising the energy `u^T S u / 2 - u^T rhs` over the span of the
    /// `k` vectors `V` (`space`, row by row); directions of `V^T S V` below `1e-12` of
    /// its largest eigenvalue (dependent or constrained-away vectors) are left out.
    fn ritz_start(
        &self,
        space: &[Real],
        k: usize,
        rhs: &[Real],
        u: &mut [Real],
        inner: &mut usize,
    ) -> Result<()> {
        let n_m = self.n_m;
        let cols: Vec<Vec<Real>> = (0..k)
            .map(|j| (0..n_m).map(|i| space[i * k + j]).collect())
            .collect();
        let mut g = nalgebra::DMatrix::<Real>::zeros(k, k);
        let mut w = vec![0.0; n_m];
        for (b, cb) in cols.iter().enumerate() {
            self.schur_to(cb, &mut w, inner, START_INNER_TOL)?;
            for (a, ca) in cols.iter().enumerate() {
                g[(a, b)] = dot(ca, &w);
            }
        }
        let g = (&g + g.transpose()) * 0.5;
        let f = nalgebra::DVector::from_iterator(k, cols.iter().map(|c| dot(c, rhs)));
        let eig = g.symmetric_eigen();
        let top = eig.eigenvalues.iter().copied().fold(0.0, Real::max);
        let mut alpha = nalgebra::DVector::<Real>::zeros(k);
        for (l, &lam) in eig.eigenvalues.iter().enumerate() {
            if lam > 1e-12 * top {
                let q = eig.eigenvectors.column(l);
                alpha += q * (q.dot(&f) / lam);
            }
        }
        update(u, |i, u| {
            *u = (0..k).map(|j| alpha[j] * space[i * k + j]).sum();
        });
        Ok(())
    }

    /// Solves `A x = b`; a convergence failure is an error naming the iterations and the
    /// residual reached.
    pub fn solve(&self, b: &[Real]) -> Result<(Vec<Real>, IterativeReport)> {
        let n_m = self.n_m;
        let np = self.a_pp.rows;
        let bs: Vec<Real> = b.iter().zip(&self.scale).map(|(b, s)| b * s).collect();
        // A right-hand side proportional to the previous one (the load steps of a
        // linear scene): the solution is the same multiple, with the same relative
        // residual, and no product is needed. Otherwise the previous motion is the
        // start (read under the lock, nothing else copied).
        let mut prev_motion: Option<Vec<Real>> = None;
        if let Some(prev) = self.last.lock().ok().as_deref().and_then(Option::as_ref) {
            if let Some(alpha) = multiple_of(&bs, &prev.b) {
                let x = prev
                    .x
                    .iter()
                    .zip(&self.scale)
                    .map(|(x, s)| alpha * x * s)
                    .collect();
                let report = IterativeReport {
                    residual: prev.residual,
                    ..IterativeReport::default()
                };
                return Ok((x, report));
            }
            prev_motion = Some(prev.x[..n_m].to_vec());
        }
        let (bm, bp) = bs.split_at(n_m);
        let mut inner = 0;
        // Condensed right-hand side bm - A_mp A_pp^-1 bp.
        let mut rhs = bm.to_vec();
        if np > 0 && bp.iter().any(|&v| v != 0.0) {
            let mut w = vec![0.0; np];
            inner += self.pivot_solve(bp, &mut w, INNER_TOL)?;
            let mut c = vec![0.0; n_m];
            self.a_mp.mul(&w, &mut c);
            rhs.iter_mut().zip(&c).for_each(|(r, c)| *r -= c);
        }
        // Start: the previous solution scaled to the best multiple in the energy norm
        // (exact for proportional load steps), else zero.
        let t_start = Instant::now();
        let mut u = vec![0.0; n_m];
        // The start's residual rhs - S u, when known without a further product.
        let mut r0: Option<Vec<Real>> = None;
        if let Some(prev) = prev_motion {
            let mut sp = vec![0.0; n_m];
            self.schur(&prev, &mut sp, &mut inner)?;
            let den = dot(&prev, &sp);
            if den > 0.0 {
                let alpha = dot(&prev, &rhs) / den;
                update(&mut u, |i, u| *u = alpha * prev[i]);
                update(&mut sp, |i, s| *s = rhs[i] - alpha * *s);
                r0 = Some(sp);
            }
        } else if let Some((space, k)) = &self.start {
            self.ritz_start(space, *k, &rhs, &mut u, &mut inner)?;
        } else {
            r0 = Some(rhs.clone()); // zero start
        }
        let r0 = match r0 {
            Some(r) => r,
            None => {
                let mut r = vec![0.0; n_m];
                self.schur(&u, &mut r, &mut inner)?;
                update(&mut r, |i, r| *r = rhs[i] - *r);
                r
            }
        };
        let start_seconds = t_start.elapsed().as_secs_f64();
        let mut failure: Option<Error> = None;
        let tol = self.opts.tolerance;
        let (mut product_seconds, mut precondition_seconds) = (0.0, 0.0);
        let out = pcg_from_residual(
            |x, y, rel| {
                let t = Instant::now();
                let eta = (INNER_RELAX * tol / rel).clamp(INNER_TOL, INNER_LOOSEST);
                if failure.is_some() {
                    y.iter_mut().for_each(|v| *v = 0.0);
                } else if let Err(e) = self.schur_to(x, y, &mut inner, eta) {
                    failure = Some(e);
                    y.iter_mut().for_each(|v| *v = 0.0);
                }
                product_seconds += t.elapsed().as_secs_f64();
            },
            |r, z| {
                let t = Instant::now();
                match &self.precond {
                    Precond::Jacobi(j) => j.apply(r, z),
                    Precond::Amg(m) => m.apply(r, z),
                }
                precondition_seconds += t.elapsed().as_secs_f64();
            },
            &rhs,
            &mut u,
            r0,
            self.opts.tolerance,
            self.opts.max_iterations,
        );
        if let Some(e) = failure {
            return Err(e);
        }
        if !out.converged {
            return Err(Error::Invalid {
                what: "iterative linear solver".into(),
                why: format!(
                    "conjugate gradients ({}) did not converge: {} iterations, relative \
                     residual {:.3e} above the tolerance {:.1e} (run.linear_tolerance, \
                     run.linear_max_iterations; or run.linear_solver = \"direct\")",
                    self.method(),
                    out.iterations,
                    out.residual,
                    self.opts.tolerance
                ),
            });
        }
        // Pivots: A_pp p = bp - A_pm u.
        let mut x = u;
        if np > 0 {
            let mut t = vec![0.0; np];
            self.a_pm.residual(bp, &x, &mut t);
            let mut p = vec![0.0; np];
            inner += self.pivot_solve(&t, &mut p, INNER_TOL)?;
            x.extend(p);
        }
        if let Ok(mut g) = self.last.lock() {
            *g = Some(Previous {
                x: x.clone(),
                b: bs,
                residual: out.residual,
            });
        }
        x.iter_mut().zip(&self.scale).for_each(|(x, s)| *x *= s);
        Ok((
            x,
            IterativeReport {
                iterations: out.iterations,
                inner_iterations: inner,
                residual: out.residual,
                times: IterativeTimes {
                    start_seconds,
                    precondition_seconds,
                    product_seconds,
                },
            },
        ))
    }
}
