//! Smoothed-aggregation algebraic multigrid (Vaněk, Mandel, Brezina 1996) with the
//! rigid-body modes as near-nullspace: a symmetric V-cycle for the conjugate
//! gradients of the static problem.
//!
//! * **Aggregation** on the graph of the nodes (automata at the finest level,
//!   aggregates below): a node whose neighbours are all free starts an aggregate with
//!   them; left-over nodes join the aggregate of a neighbour.
//! * **Tentative prolongator**: per aggregate, the near-nullspace rows of its unknowns
//!   orthonormalised (modified Gram-Schmidt, dependent columns dropped); the
//!   coefficients become the coarse near-nullspace, so every level carries the rigid
//!   modes (3 translations + 3 rotations in 3D, 2 + 1 in 2D).
//! * **Smoothed prolongator** `P = (I - omega D^-1 A) P_tent`, `omega = 4 / (3 lambda)`,
//!   `lambda` the largest eigenvalue of `D^-1 A` (`D` the diagonal); coarse matrix
//!   `P^T A P`. The prolongators and the products `A P`, `P^T (A P)` are held in rows
//!   of column-block segments (`csr_blocks`), a coarse node's columns at a time.
//! * **Smoother**: Chebyshev polynomial of degree [`CHEB_DEGREE`] in `B^-1 A`, `B` the
//!   block diagonal (node blocks), on `[lambda / CHEB_RATIO, 1.1 lambda]`; the same
//!   polynomial before and after the coarse correction, so the V-cycle is symmetric
//!   positive definite.
//! * **Coarsest level**: the sparse `LDL^T` of [`super::sparse::Factorization`].
//! * **Precision**: the hierarchy is built in double precision and its levels keep
//!   single-precision copies of their matrices, prolongators and block inverses (the
//!   products still sum in double precision); the coarsest factor stays in double
//!   precision. At 1e5 FCC automata the iterations to `1e-10` are the same (26).

use super::csr::Csr;
use super::csr_blocks::BlockRows;
use super::precond_jacobi::BlockJacobi;
use super::sparse::{FactorKind, Factorization};
use super::vector::{dot, update};
use crate::error::Result;
use crate::math::Real;
use rayon::prelude::*;
use std::sync::{Arc, Mutex};

/// Degree of the Chebyshev smoother.
pub const CHEB_DEGREE: usize = 3;
/// Ratio of the upper to the lower end of the smoothed spectrum.
pub const CHEB_RATIO: Real = 30.0;
/// Levels with at most this many unknowns are factored directly.
pub const COARSE_SIZE: usize = 3000;
/// Power iterations for the largest eigenvalues.
const POWER_STEPS: usize = 20;
/// Most levels.
const MAX_LEVELS: usize = 12;
/// Nodes per parallel task of the aggregation.
const NODE_CHUNK: usize = 1024;

/// One level of the V-cycle, its matrices in single precision: the cycle is a
/// preconditioner, and its products read a third fewer bytes (the outer iteration's
/// operator stays in double precision, so the answer's accuracy is unchanged).
struct Level {
    /// The level's matrix (scalar rows: its node blocks are sparse at the finest
    /// level, where the lattice directions leave exact zeros).
    a: Csr<f32>,
    smoother: BlockJacobi<f32>,
    /// Largest eigenvalue of `B^-1 A` (block-diagonal `B`), estimated.
    lambda: Real,
    p: Csr<f32>,
    r: Csr<f32>,
}

/// A smoothed-aggregation multigrid hierarchy.
pub struct Amg {
    levels: Vec<Level>,
    coarse: Factorization,
    /// Unknowns per level, finest first (the last is the coarsest).
    sizes: Vec<usize>,
    /// Stored entries per level.
    nonzeros: Vec<usize>,
    /// Work vectors of every level, kept between V-cycles (fresh vectors of millions of
    /// entries cost a page fault per 4 KiB on every cycle).
    work: Mutex<Vec<Work>>,
}

/// Work vectors of one level: the smoother's `r`, `d`, `z`, the residual, and the
/// coarse right-hand side and correction.
struct Work {
    r: Vec<Real>,
    d: Vec<Real>,
    z: Vec<Real>,
    res: Vec<Real>,
    bc: Vec<Real>,
    xc: Vec<Real>,
}

impl core::fmt::Debug for Amg {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "Amg(levels = {:?})", self.sizes)
    }
}

/// A fixed pseudo-random start vector (the same on every run).
fn start_vector(n: usize) -> Vec<Real> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as Real / (1u64 << 53) as Real - 0.5
        })
        .collect()
}

/// Largest eigenvalues of `M1^-1 A` and `M2^-1 A` by power iteration, both iterations
/// sharing each pass over `A` (`m1(r, z)`: `z = M1^-1 r`).
fn largest_eigenvalues(
    a: &Csr,
    m1: impl Fn(&[Real], &mut [Real]),
    m2: impl Fn(&[Real], &mut [Real]),
) -> [Real; 2] {
    let n = a.rows;
    let mut x = [start_vector(n), start_vector(n)];
    let [mut y1, mut y2] = [vec![0.0; n], vec![0.0; n]];
    let mut z = [vec![0.0; n], vec![0.0; n]];
    let mut lambda = [0.0; 2];
    for _ in 0..POWER_STEPS {
        for xk in &mut x {
            let xn = dot(xk, xk).sqrt();
            if xn > 0.0 {
                update(xk, |_, v| *v /= xn);
            }
        }
        a.mul_pair(&x[0], &x[1], &mut y1, &mut y2);
        m1(&y1, &mut z[0]);
        m2(&y2, &mut z[1]);
        for (l, zk) in lambda.iter_mut().zip(&z) {
            *l = dot(zk, zk).sqrt();
        }
        std::mem::swap(&mut x, &mut z);
    }
    lambda
}

/// Aggregates of the node graph of `a` (`node_of[dof]`); returns the aggregate of each
/// node and the number of aggregates.
fn aggregate(a: &Csr, node_ptr: &[usize], node_of: &[usize]) -> (Vec<usize>, usize) {
    let nodes = node_ptr.len() - 1;
    // Neighbour lists (the node itself left out), chunks of nodes in parallel; a mark
    // array per task set (node numbers are unique, so marks never need resetting).
    let parts: Vec<(Vec<usize>, Vec<usize>)> = (0..nodes.div_ceil(NODE_CHUNK))
        .into_par_iter()
        .map_init(
            || vec![usize::MAX; nodes],
            |mark, ch| {
                let (b0, b1) = (ch * NODE_CHUNK, ((ch + 1) * NODE_CHUNK).min(nodes));
                let (mut len, mut list) = (Vec::with_capacity(b1 - b0), Vec::new());
                for b in b0..b1 {
                    mark[b] = b;
                    let start = list.len();
                    for r in node_ptr[b]..node_ptr[b + 1] {
                        for k in a.ptr[r]..a.ptr[r + 1] {
                            let c = node_of[a.idx[k] as usize];
                            if mark[c] != b {
                                mark[c] = b;
                                list.push(c);
                            }
                        }
                    }
                    len.push(list.len() - start);
                }
                (len, list)
            },
        )
        .collect();
    let mut nbr_ptr = Vec::with_capacity(nodes + 1);
    nbr_ptr.push(0usize);
    let mut nbr = Vec::new();
    for (len, list) in parts {
        for l in len {
            nbr_ptr.push(nbr_ptr.last().unwrap() + l);
        }
        nbr.extend(list);
    }
    let none = usize::MAX;
    let mut agg = vec![none; nodes];
    let mut count = 0;
    // Phase 1: a node and its free neighbourhood.
    for b in 0..nodes {
        if agg[b] != none {
            continue;
        }
        let hood = &nbr[nbr_ptr[b]..nbr_ptr[b + 1]];
        if hood.iter().all(|&c| agg[c] == none) {
            agg[b] = count;
            for &c in hood {
                agg[c] = count;
            }
            count += 1;
        }
    }
    // Phase 2: join a neighbouring aggregate of phase 1 (the one with most links).
    let first = agg.clone();
    for b in 0..nodes {
        if agg[b] != none {
            continue;
        }
        let mut best = (0usize, none);
        let hood = &nbr[nbr_ptr[b]..nbr_ptr[b + 1]];
        for &c in hood {
            let g = first[c];
            if g == none {
                continue;
            }
            let links = hood.iter().filter(|&&d| first[d] == g).count();
            if links > best.0 || (links == best.0 && g < best.1) {
                best = (links, g);
            }
        }
        if best.1 != none {
            agg[b] = best.1;
        }
    }
    // Phase 3: whatever is left (isolated nodes) forms its own aggregates.
    for b in 0..nodes {
        if agg[b] == none {
            agg[b] = count;
            for &c in &nbr[nbr_ptr[b]..nbr_ptr[b + 1]] {
                if agg[c] == none {
                    agg[c] = count;
                }
            }
            count += 1;
        }
    }
    (agg, count)
}

/// Tentative prolongator of the aggregates (one column block per aggregate) and the
/// coarse near-nullspace; returns `(P_tent, coarse node_ptr, coarse nullspace)`.
/// Aggregates are orthonormalised in parallel.
fn tentative(
    node_ptr: &[usize],
    agg: &[usize],
    n_agg: usize,
    null: &[Real],
    modes: usize,
) -> (BlockRows, Vec<Real>) {
    let n = *node_ptr.last().unwrap();
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); n_agg];
    for (b, &g) in agg.iter().enumerate() {
        members[g].push(b);
    }
    // Per aggregate: its unknowns, the orthonormal columns and the coefficients.
    let bases: Vec<AggregateBasis> = members
        .par_iter()
        .map(|mem| aggregate_basis(mem, node_ptr, null, modes))
        .collect();
    let mut cptr = Vec::with_capacity(n_agg + 1);
    cptr.push(0usize);
    let mut cnull = Vec::new();
    for g in &bases {
        for rc in &g.rcoef {
            cnull.extend_from_slice(rc);
        }
        cptr.push(cptr.last().unwrap() + g.q.len());
    }
    // Each fine unknown lies in one aggregate: row d is that aggregate's segment.
    let mut vptr = vec![0usize; n + 1];
    for g in &bases {
        for &d in &g.dofs {
            vptr[d + 1] = g.q.len();
        }
    }
    for d in 0..n {
        vptr[d + 1] += vptr[d];
    }
    let mut blk = vec![0u32; n];
    let mut val = vec![0.0; vptr[n]];
    for (j, g) in bases.iter().enumerate() {
        for (k, &d) in g.dofs.iter().enumerate() {
            blk[d] = j as u32;
            for (l, ql) in g.q.iter().enumerate() {
                val[vptr[d] + l] = ql[k];
            }
        }
    }
    (
        BlockRows {
            rows: n,
            col_start: cptr,
            ptr: (0..=n).collect(),
            blk,
            vptr,
            val,
        },
        cnull,
    )
}

/// The orthonormalised near-nullspace of one aggregate.
struct AggregateBasis {
    /// The aggregate's unknowns.
    dofs: Vec<usize>,
    /// Orthonormal columns over `dofs`.
    q: Vec<Vec<Real>>,
    /// `rcoef[l][m]`: coefficient of column `l` in mode `m` (the coarse nullspace).
    rcoef: Vec<Vec<Real>>,
}

/// Modified Gram-Schmidt on the near-nullspace rows of the aggregate `mem` (its nodes),
/// dependent columns dropped.
fn aggregate_basis(
    mem: &[usize],
    node_ptr: &[usize],
    null: &[Real],
    modes: usize,
) -> AggregateBasis {
    let dofs: Vec<usize> = mem
        .iter()
        .flat_map(|&b| node_ptr[b]..node_ptr[b + 1])
        .collect();
    let mut q: Vec<Vec<Real>> = Vec::new();
    let mut rcoef: Vec<Vec<Real>> = Vec::new();
    for m in 0..modes {
        let mut v: Vec<Real> = dofs.iter().map(|&d| null[d * modes + m]).collect();
        let norm0 = dot(&v, &v).sqrt();
        let mut coef = vec![0.0; q.len()];
        for (l, ql) in q.iter().enumerate() {
            let c = dot(ql, &v);
            coef[l] = c;
            v.iter_mut().zip(ql).for_each(|(x, y)| *x -= c * y);
        }
        for (l, c) in coef.into_iter().enumerate() {
            rcoef[l][m] = c;
        }
        let nv = dot(&v, &v).sqrt();
        if norm0 > 0.0 && nv > 1e-10 * norm0 {
            v.iter_mut().for_each(|x| *x /= nv);
            q.push(v);
            let mut rc = vec![0.0; modes];
            rc[m] = nv;
            rcoef.push(rc);
        }
    }
    AggregateBasis { dofs, q, rcoef }
}

impl Amg {
    /// Builds the hierarchy of the symmetric positive definite `a`, whose node `b` owns
    /// the unknowns `node_ptr[b]..node_ptr[b + 1]`; `null` holds `modes` near-nullspace
    /// vectors row by row (`null[i * modes + m]`: mode `m` at unknown `i`).
    pub fn new(a: Arc<Csr>, node_ptr: Vec<usize>, null: Vec<Real>, modes: usize) -> Result<Self> {
        let mut levels = Vec::new();
        let mut sizes = vec![a.rows];
        let mut nonzeros = vec![a.nnz()];
        let (mut a, mut node_ptr, mut null) = (a, node_ptr, null);
        while a.rows > COARSE_SIZE && levels.len() < MAX_LEVELS {
            let mut node_of = vec![0usize; a.rows];
            for b in 0..node_ptr.len() - 1 {
                for d in node_ptr[b]..node_ptr[b + 1] {
                    node_of[d] = b;
                }
            }
            let (agg, n_agg) = aggregate(&a, &node_ptr, &node_of);
            let (pt, cnull) = tentative(&node_ptr, &agg, n_agg, &null, modes);
            if pt.cols() * 10 > a.rows * 8 {
                break; // coarsening stalled
            }
            let dinv: Vec<Real> = a.diagonal().iter().map(|d| 1.0 / d).collect();
            let smoother = BlockJacobi::<f32>::new(&a, &node_ptr)?;
            let [lam_d, lambda] = largest_eigenvalues(
                &a,
                |r, z| update(z, |i, z| *z = r[i] * dinv[i]),
                |r, z| smoother.apply(r, z),
            );
            let omega = 4.0 / (3.0 * lam_d);
            let w: Vec<Real> = dinv.iter().map(|d| omega * d).collect();
            let mut pb = a.mul_blocks(&pt, Some((&pt, &w)));
            drop(pt);
            let ap = a.mul_blocks(&pb, None);
            let p = pb.to_csr();
            let cptr = std::mem::take(&mut pb.col_start);
            drop(pb);
            let r = p.transpose();
            // Each operand is released as soon as it is used, and the single-precision
            // copies of `P` and `R` replace the double ones before `A`'s is made: the
            // set-up's peak memory is that of a few matrices, not of all of them.
            let acb = r.mul_blocks(&ap, None);
            drop(ap);
            let ac = acb.to_csr();
            drop(acb);
            sizes.push(ac.rows);
            nonzeros.push(ac.nnz());
            let (p, r) = (p.to_single(), r.to_single());
            levels.push(Level {
                a: a.to_single(),
                smoother,
                lambda,
                p,
                r,
            });
            node_ptr = cptr;
            a = Arc::new(ac);
            null = cnull;
        }
        let coarse = Factorization::new(&a.to_sparse(), FactorKind::Ldlt)?;
        let work = levels
            .iter()
            .map(|lv| {
                let (n, nc) = (lv.a.rows, lv.r.rows);
                Work {
                    r: vec![0.0; n],
                    d: vec![0.0; n],
                    z: vec![0.0; n],
                    res: vec![0.0; n],
                    bc: vec![0.0; nc],
                    xc: vec![0.0; nc],
                }
            })
            .collect();
        Ok(Amg {
            levels,
            coarse,
            sizes,
            nonzeros,
            work: Mutex::new(work),
        })
    }

    /// Unknowns per level, finest first.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// Operator complexity: stored entries of all levels over those of the finest.
    pub fn complexity(&self) -> Real {
        self.nonzeros.iter().sum::<usize>() as Real / self.nonzeros[0] as Real
    }

    /// One V-cycle from zero: `z ~ A^-1 r`.
    pub fn apply(&self, r: &[Real], z: &mut [Real]) {
        let mut work = self.work.lock().unwrap_or_else(|e| e.into_inner());
        self.cycle(0, r, z, &mut work);
    }

    fn cycle(&self, l: usize, b: &[Real], x: &mut [Real], work: &mut [Work]) {
        if l == self.levels.len() {
            x.copy_from_slice(b);
            self.coarse.solve_in_place(x);
            return;
        }
        let lv = &self.levels[l];
        let (w, rest) = work.split_first_mut().expect("one work set per level");
        update(x, |_, v| *v = 0.0);
        chebyshev(lv, b, x, true, w);
        lv.a.residual(b, x, &mut w.res);
        lv.r.mul(&w.res, &mut w.bc);
        self.cycle(l + 1, &w.bc, &mut w.xc, rest);
        lv.p.mul(&w.xc, &mut w.res);
        let res = &w.res;
        update(x, |i, x| *x += res[i]);
        chebyshev(lv, b, x, false, w);
    }
}

/// Chebyshev smoothing of `A x = b` in `B^-1 A` on `[lambda / ratio, 1.1 lambda]`;
/// `zero` when `x` is zero on entry (the first residual is then `b`, no product).
fn chebyshev(lv: &Level, b: &[Real], x: &mut [Real], zero: bool, w: &mut Work) {
    let hi = 1.1 * lv.lambda;
    let lo = lv.lambda / CHEB_RATIO;
    let theta = 0.5 * (hi + lo);
    let delta = 0.5 * (hi - lo);
    let sigma = theta / delta;
    let mut rho = 1.0 / sigma;
    let (r, d, z) = (&mut w.r, &mut w.d, &mut w.z);
    if zero {
        r.copy_from_slice(b);
    } else {
        lv.a.residual(b, x, r);
    }
    lv.smoother.apply(r, d);
    update(d, |_, v| *v /= theta);
    for _ in 1..CHEB_DEGREE {
        update(x, |i, x| *x += d[i]);
        lv.a.residual(b, x, r);
        lv.smoother.apply(r, z);
        let rho_new = 1.0 / (2.0 * sigma - rho);
        let (cd, cz) = (rho_new * rho, 2.0 * rho_new / delta);
        let z = &*z;
        update(d, |i, d| *d = cd * *d + cz * z[i]);
        rho = rho_new;
    }
    update(x, |i, x| *x += d[i]);
}
