//! A small compressed-sparse-column matrix (full storage of both triangles) and the
//! sparse factorizations of faer behind one type.
//!
//! [`SparseMatrix`] is what the assembly produces: sorted row indices per column,
//! duplicates summed. It converts to a faer [`SparseColMat`] for factoring; products
//! and sub-matrices are done here directly on the arrays.
//!
//! [`Factorization`] equilibrates the matrix symmetrically (`D A D` with
//! `D = |diag A|^-1/2`, which keeps symmetry and brings translations, rotations and
//! pivot unknowns of very different units to one scale), then factors it by a sparse
//! `LDL^T` (AMD or a given elimination order, no pivoting: exact for the
//! quasi-definite augmented MCA system, see the module docs of [`crate::implicit`])
//! or, on request or when `LDL^T` fails, by a sparse `LU` with partial pivoting.

use crate::error::{Error, Result};
use crate::math::Real;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::prelude::*;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LdltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::linalg::solvers::Lu;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, Side};

/// A square sparse matrix in compressed-column form, both triangles stored.
#[derive(Clone, Debug, Default)]
pub struct SparseMatrix {
    /// Order.
    pub n: usize,
    /// Column pointers (`n + 1`).
    pub col_ptr: Vec<usize>,
    /// Row index of each stored entry, sorted within a column.
    pub row_idx: Vec<usize>,
    /// Value of each stored entry.
    pub values: Vec<Real>,
}

impl SparseMatrix {
    /// From `(row, col, value)` triplets; duplicates are summed, exact zeros kept.
    pub fn from_triplets(n: usize, mut t: Vec<(usize, usize, Real)>) -> Self {
        t.sort_unstable_by_key(|e| (e.1, e.0));
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = Vec::with_capacity(t.len());
        let mut values: Vec<Real> = Vec::with_capacity(t.len());
        let mut last: Option<(usize, usize)> = None;
        for (r, c, v) in t {
            debug_assert!(r < n && c < n);
            if last == Some((r, c)) {
                *values.last_mut().unwrap() += v;
            } else {
                row_idx.push(r);
                values.push(v);
                col_ptr[c + 1] += 1;
                last = Some((r, c));
            }
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        SparseMatrix {
            n,
            col_ptr,
            row_idx,
            values,
        }
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// Entry `(r, c)` (0 when not stored).
    pub fn get(&self, r: usize, c: usize) -> Real {
        let rows = &self.row_idx[self.col_ptr[c]..self.col_ptr[c + 1]];
        match rows.binary_search(&r) {
            Ok(k) => self.values[self.col_ptr[c] + k],
            Err(_) => 0.0,
        }
    }

    /// Diagonal.
    pub fn diagonal(&self) -> Vec<Real> {
        (0..self.n).map(|i| self.get(i, i)).collect()
    }

    /// `y = A x`.
    pub fn mul_vec(&self, x: &[Real], y: &mut [Real]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for (c, &xc) in x.iter().enumerate().take(self.n) {
            if xc == 0.0 {
                continue;
            }
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                y[self.row_idx[k]] += self.values[k] * xc;
            }
        }
    }

    /// Largest `|a_ij - a_ji|` relative to the largest `|a_ij|`.
    pub fn asymmetry(&self) -> Real {
        let mut worst: Real = 0.0;
        let mut big: Real = 0.0;
        for c in 0..self.n {
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[k];
                let v = self.values[k];
                big = big.max(v.abs());
                worst = worst.max((v - self.get(c, r)).abs());
            }
        }
        if big == 0.0 {
            0.0
        } else {
            worst / big
        }
    }

    /// The principal sub-matrix on the indices `keep` (in that order): row/column `k` of
    /// the result is row/column `keep[k]` of `self`.
    pub fn principal(&self, keep: &[usize]) -> SparseMatrix {
        let mut map = vec![usize::MAX; self.n];
        for (k, &i) in keep.iter().enumerate() {
            map[i] = k;
        }
        let mut col_ptr = Vec::with_capacity(keep.len() + 1);
        col_ptr.push(0);
        let mut row_idx = Vec::new();
        let mut values = Vec::new();
        let mut col: Vec<(usize, Real)> = Vec::new();
        for &c in keep {
            col.clear();
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = map[self.row_idx[k]];
                if r != usize::MAX {
                    col.push((r, self.values[k]));
                }
            }
            col.sort_unstable_by_key(|e| e.0);
            for &(r, v) in &col {
                row_idx.push(r);
                values.push(v);
            }
            col_ptr.push(row_idx.len());
        }
        SparseMatrix {
            n: keep.len(),
            col_ptr,
            row_idx,
            values,
        }
    }

    /// `y += A[rows, cols] x` for the sub-matrix of rows `rows` (a mask over all rows,
    /// giving the output position) and the columns listed in `cols` with values `x`.
    pub fn mul_sub_add(&self, row_pos: &[usize], cols: &[usize], x: &[Real], y: &mut [Real]) {
        for (&c, &xc) in cols.iter().zip(x) {
            if xc == 0.0 {
                continue;
            }
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = row_pos[self.row_idx[k]];
                if r != usize::MAX {
                    y[r] += self.values[k] * xc;
                }
            }
        }
    }

    fn to_faer(&self, scale: &[Real], lower_only: bool) -> Result<SparseColMat<usize, Real>> {
        let mut col_ptr = Vec::with_capacity(self.n + 1);
        col_ptr.push(0usize);
        let mut row_idx = Vec::with_capacity(self.nnz());
        let mut values = Vec::with_capacity(self.nnz());
        for c in 0..self.n {
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[k];
                if lower_only && r < c {
                    continue;
                }
                row_idx.push(r);
                values.push(self.values[k] * scale[r] * scale[c]);
            }
            col_ptr.push(row_idx.len());
        }
        let symbolic = SymbolicSparseColMat::new_checked(self.n, self.n, col_ptr, None, row_idx);
        Ok(SparseColMat::new(symbolic, values))
    }
}

fn faer_error(what: &str, e: impl core::fmt::Debug) -> Error {
    Error::Invalid {
        what: "sparse factorization".into(),
        why: format!("{what}: {e:?}"),
    }
}

/// Which factorization to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FactorKind {
    /// Sparse `LDL^T` without pivoting (AMD or the given order), LU if it fails. The default:
    /// the augmented MCA matrix is symmetric and quasi-definite.
    #[default]
    Auto,
    /// Sparse `LDL^T` only (error if it fails).
    Ldlt,
    /// Sparse `LU` with partial pivoting.
    Lu,
}

enum Inner {
    Ldlt {
        symbolic: Box<SymbolicCholesky<usize>>,
        values: Vec<Real>,
    },
    Lu(Box<Lu<usize, Real>>),
}

/// A factorization of a [`SparseMatrix`], with symmetric equilibration.
pub struct Factorization {
    inner: Inner,
    scale: Vec<Real>,
    n: usize,
}

impl core::fmt::Debug for Factorization {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "Factorization({}, n = {})", self.method(), self.n)
    }
}

impl Factorization {
    /// Factors `a` (square, symmetric for `LDL^T`) with the AMD ordering.
    pub fn new(a: &SparseMatrix, kind: FactorKind) -> Result<Self> {
        Self::with_order(a, kind, None)
    }

    /// Factors `a` with an elimination order for `LDL^T` (`order[k]` is the unknown
    /// eliminated `k`-th; `None`: AMD). `LU` always orders itself.
    pub fn with_order(a: &SparseMatrix, kind: FactorKind, order: Option<&[usize]>) -> Result<Self> {
        let scale: Vec<Real> = a
            .diagonal()
            .iter()
            .map(|d| {
                let d = d.abs();
                if d > 0.0 && d.is_finite() {
                    1.0 / d.sqrt()
                } else {
                    1.0
                }
            })
            .collect();
        if kind != FactorKind::Lu {
            match Self::ldlt(a, &scale, order) {
                Ok(inner) => {
                    return Ok(Factorization {
                        inner,
                        scale,
                        n: a.n,
                    })
                }
                Err(e) if kind == FactorKind::Ldlt => return Err(e),
                Err(_) => {}
            }
        }
        let m = a.to_faer(&scale, false)?;
        let lu = m.sp_lu().map_err(|e| faer_error("LU", e))?;
        Ok(Factorization {
            inner: Inner::Lu(Box::new(lu)),
            scale,
            n: a.n,
        })
    }

    fn ldlt(a: &SparseMatrix, scale: &[Real], order: Option<&[usize]>) -> Result<Inner> {
        let m = a.to_faer(scale, true)?;
        let (fwd, inv) = match order {
            Some(o) => {
                if o.len() != a.n {
                    return Err(faer_error("ordering", "wrong length"));
                }
                let mut inv = vec![usize::MAX; a.n];
                for (k, &i) in o.iter().enumerate() {
                    inv[i] = k;
                }
                if inv.contains(&usize::MAX) {
                    return Err(faer_error("ordering", "not a permutation"));
                }
                (o.to_vec(), inv)
            }
            None => (Vec::new(), Vec::new()),
        };
        let ordering = if order.is_some() {
            SymmetricOrdering::Custom(faer::perm::PermRef::new_checked(&fwd, &inv, a.n))
        } else {
            SymmetricOrdering::Amd
        };
        let symbolic =
            factorize_symbolic_cholesky(m.symbolic(), Side::Lower, ordering, Default::default())
                .map_err(|e| faer_error("symbolic LDLT", e))?;
        let mut values = vec![0.0; symbolic.len_val()];
        let par = faer::get_global_parallelism();
        let mut mem = MemBuffer::try_new(
            symbolic.factorize_numeric_ldlt_scratch::<Real>(par, Default::default()),
        )
        .map_err(|e| faer_error("LDLT workspace", e))?;
        symbolic
            .factorize_numeric_ldlt(
                &mut values,
                m.as_ref(),
                Side::Lower,
                LdltRegularization::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| faer_error("numeric LDLT", e))?;
        if values.iter().any(|v| !v.is_finite()) {
            return Err(faer_error("numeric LDLT", "non-finite factor"));
        }
        Ok(Inner::Ldlt {
            symbolic: Box::new(symbolic),
            values,
        })
    }

    /// `"LDLT"` or `"LU"`.
    pub fn method(&self) -> &'static str {
        match self.inner {
            Inner::Ldlt { .. } => "LDLT",
            Inner::Lu(_) => "LU",
        }
    }

    /// Order of the factored matrix.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True for an empty matrix.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Solves `A x = b` in place (`b` on entry, `x` on exit).
    pub fn solve_in_place(&self, b: &mut [Real]) {
        let n = self.n;
        let mut rhs = Mat::<Real>::zeros(n, 1);
        for i in 0..n {
            rhs[(i, 0)] = b[i] * self.scale[i];
        }
        match &self.inner {
            Inner::Ldlt { symbolic, values } => {
                let par = faer::get_global_parallelism();
                let mut mem = MemBuffer::new(symbolic.solve_in_place_scratch::<Real>(1, par));
                LdltRef::new(symbolic, values).solve_in_place_with_conj(
                    Conj::No,
                    rhs.as_mut(),
                    par,
                    MemStack::new(&mut mem),
                );
            }
            Inner::Lu(lu) => lu.solve_in_place(rhs.as_mut()),
        }
        for i in 0..n {
            b[i] = rhs[(i, 0)] * self.scale[i];
        }
    }

    /// Solves `A x = b` with iterative refinement against `a` (the matrix that was
    /// factored) until the relative residual `|A x - b|_inf / |b|_inf` stops falling
    /// or is below `1e-14`; returns `x` and that residual.
    pub fn solve_refined(&self, a: &SparseMatrix, b: &[Real], max_steps: u32) -> (Vec<Real>, Real) {
        let n = self.n;
        let norm = |v: &[Real]| v.iter().fold(0.0 as Real, |m, x| m.max(x.abs()));
        let bn = norm(b);
        let mut x = b.to_vec();
        self.solve_in_place(&mut x);
        if bn == 0.0 {
            return (x, 0.0);
        }
        let mut ax = vec![0.0; n];
        let mut res = |x: &[Real], r: &mut Vec<Real>| {
            a.mul_vec(x, &mut ax);
            r.clear();
            r.extend(b.iter().zip(&ax).map(|(b, a)| b - a));
        };
        let mut r = Vec::with_capacity(n);
        res(&x, &mut r);
        let mut rel = norm(&r) / bn;
        for _ in 0..max_steps {
            if rel < 1e-14 {
                break;
            }
            let mut d = r.clone();
            self.solve_in_place(&mut d);
            let trial: Vec<Real> = x.iter().zip(&d).map(|(x, d)| x + d).collect();
            let mut rt = Vec::with_capacity(n);
            res(&trial, &mut rt);
            let rel_t = norm(&rt) / bn;
            if rel_t >= rel {
                break;
            }
            x = trial;
            r = rt;
            rel = rel_t;
        }
        (x, rel)
    }
}
