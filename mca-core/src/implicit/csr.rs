//! Compressed-sparse-row matrices for the iterative path: parallel products and
//! transposes (the multigrid's sparse matrix products are in `csr_blocks`).
//!
//! Products are deterministic: each output row is summed sequentially in the stored
//! order, whatever the number of threads.

use super::sparse::SparseMatrix;
use super::vector::update2;
use crate::math::Real;
use rayon::prelude::*;

/// Rows per parallel task of a matrix-vector product.
const ROW_CHUNK: usize = 2048;

/// The type of a stored value: [`Real`] for the operators, `f32` for the multigrid
/// hierarchy, whose products (bound by memory traffic) then read 8 bytes an entry
/// instead of 12. Products always sum in [`Real`].
pub trait Entry: Copy + Default + Send + Sync + 'static {
    /// The value in [`Real`].
    fn widen(self) -> Real;
    /// The nearest value of this type.
    fn narrow(v: Real) -> Self;
}

impl Entry for f64 {
    #[inline]
    fn widen(self) -> Real {
        self
    }
    #[inline]
    fn narrow(v: Real) -> Self {
        v
    }
}

impl Entry for f32 {
    #[inline]
    fn widen(self) -> Real {
        Real::from(self)
    }
    #[inline]
    fn narrow(v: Real) -> Self {
        v as f32
    }
}

/// A rectangular sparse matrix in compressed-row form, column indices sorted per row,
/// values of type `V`.
#[derive(Clone, Debug, Default)]
pub struct Csr<V: Entry = Real> {
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Row pointers (`rows + 1`).
    pub ptr: Vec<usize>,
    /// Column index of each stored entry (32 bits: a quarter less memory traffic in
    /// the products, which are bound by it).
    pub idx: Vec<u32>,
    /// Value of each stored entry.
    pub val: Vec<V>,
}

impl<V: Entry> Csr<V> {
    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.val.len()
    }

    /// Row `r` of `A` times each of the `K` vectors `xs`, reading the row once; each in
    /// four partial sums (a single running sum waits for each addition to finish: four
    /// let the products of a row overlap), added in a fixed order, so a product's value
    /// does not depend on `K`.
    #[inline]
    fn row_dots<const K: usize>(&self, r: usize, xs: [&[Real]; K]) -> [Real; K] {
        let span = self.ptr[r]..self.ptr[r + 1];
        let (val, idx) = (&self.val[span.clone()], &self.idx[span]);
        let mut acc = [[0.0; 4]; K];
        let (vq, iq) = (val.chunks_exact(4), idx.chunks_exact(4));
        let (vr, ir) = (vq.remainder(), iq.remainder());
        for (v, i) in vq.zip(iq) {
            for q in 0..4 {
                let (a, c) = (v[q].widen(), i[q] as usize);
                for (acc, x) in acc.iter_mut().zip(&xs) {
                    acc[q] += a * x[c];
                }
            }
        }
        let mut s = acc.map(|a| (a[0] + a[1]) + (a[2] + a[3]));
        for (v, &i) in vr.iter().zip(ir) {
            for (s, x) in s.iter_mut().zip(&xs) {
                *s += v.widen() * x[i as usize];
            }
        }
        s
    }

    /// `y1 = A x1` and `y2 = A x2` in one pass over the matrix (rows in parallel): two
    /// products for the memory traffic of one.
    pub fn mul_pair(&self, x1: &[Real], x2: &[Real], y1: &mut [Real], y2: &mut [Real]) {
        update2(&mut y1[..self.rows], &mut y2[..self.rows], |r, a, b| {
            [*a, *b] = self.row_dots(r, [x1, x2]);
        });
    }

    /// `y[r] = f(r, y[r], (A x)[r])` for every row, rows in parallel.
    fn rows_with(&self, x: &[Real], y: &mut [Real], f: impl Fn(usize, Real, Real) -> Real + Sync) {
        y[..self.rows]
            .par_chunks_mut(ROW_CHUNK)
            .enumerate()
            .for_each(|(c, out)| {
                let r0 = c * ROW_CHUNK;
                for (q, v) in out.iter_mut().enumerate() {
                    let r = r0 + q;
                    *v = f(r, *v, self.row_dots(r, [x])[0]);
                }
            });
    }

    /// `y = A x` (rows in parallel).
    pub fn mul(&self, x: &[Real], y: &mut [Real]) {
        self.rows_with(x, y, |_, _, ax| ax);
    }

    /// `y = b - A x` (rows in parallel).
    pub fn residual(&self, b: &[Real], x: &[Real], y: &mut [Real]) {
        self.rows_with(x, y, |r, _, ax| b[r] - ax);
    }

    /// `y -= A x` (rows in parallel).
    pub fn mul_sub(&self, x: &[Real], y: &mut [Real]) {
        self.rows_with(x, y, |_, v, ax| v - ax);
    }
}

impl Csr {
    /// A block of the sub-matrix `a[keep, cols]` of a symmetric [`SparseMatrix`] (its
    /// columns read as rows): row `r` is row `keep[r]` of `a` for `r` in `rows`; `pos`
    /// maps a column of `a` to its new index (`usize::MAX`: dropped, and it must be
    /// increasing, so the columns stay sorted), of which the range `cols` is kept
    /// (shifted to start at 0). With the symmetric scaling `s` (indexed by new index,
    /// rows and columns alike: a principal sub-matrix), entry `(r, c)` is
    /// `s_r a[keep_r, .] s_c`. Rows are built in parallel.
    pub fn select(
        a: &SparseMatrix,
        keep: &[usize],
        pos: &[usize],
        s: Option<&[Real]>,
        rows: std::ops::Range<usize>,
        cols: std::ops::Range<usize>,
    ) -> Csr {
        #[inline]
        fn each(
            (a, keep, pos, s): (&SparseMatrix, &[usize], &[usize], Option<&[Real]>),
            cols: &std::ops::Range<usize>,
            r: usize,
            mut f: impl FnMut(usize, Real),
        ) {
            let g = keep[r];
            for k in a.col_ptr[g]..a.col_ptr[g + 1] {
                let c = pos[a.row_idx[k]];
                if cols.contains(&c) {
                    let v = match s {
                        Some(s) => a.values[k] * s[r] * s[c],
                        None => a.values[k],
                    };
                    f(c - cols.start, v);
                }
            }
        }
        assert!(cols.len() <= u32::MAX as usize, "select: too many columns");
        let ctx = (a, keep, pos, s);
        let nr = rows.len();
        let mut len = vec![0usize; nr];
        len.par_chunks_mut(ROW_CHUNK)
            .enumerate()
            .for_each(|(ch, out)| {
                for (q, l) in out.iter_mut().enumerate() {
                    each(ctx, &cols, rows.start + ch * ROW_CHUNK + q, |_, _| *l += 1);
                }
            });
        let mut ptr = Vec::with_capacity(nr + 1);
        ptr.push(0usize);
        for l in len {
            ptr.push(ptr.last().unwrap() + l);
        }
        let nnz = *ptr.last().unwrap();
        let mut idx = vec![0u32; nnz];
        let mut val = vec![0.0; nnz];
        let mut parts = Vec::with_capacity(nr.div_ceil(ROW_CHUNK));
        let (mut ri, mut rv) = (&mut idx[..], &mut val[..]);
        for ch in 0..nr.div_ceil(ROW_CHUNK) {
            let (r0, r1) = (ch * ROW_CHUNK, ((ch + 1) * ROW_CHUNK).min(nr));
            let l = ptr[r1] - ptr[r0];
            let (hi, ti) = std::mem::take(&mut ri).split_at_mut(l);
            let (hv, tv) = std::mem::take(&mut rv).split_at_mut(l);
            (ri, rv) = (ti, tv);
            parts.push((r0, r1, hi, hv));
        }
        parts.into_par_iter().for_each(|(r0, r1, hi, hv)| {
            let mut w = 0;
            for r in r0..r1 {
                each(ctx, &cols, rows.start + r, |c, v| {
                    hi[w] = c as u32;
                    hv[w] = v;
                    w += 1;
                });
            }
        });
        Csr {
            rows: nr,
            cols: cols.len(),
            ptr,
            idx,
            val,
        }
    }

    /// The same matrix with single-precision values (the pattern copied).
    pub fn to_single(&self) -> Csr<f32> {
        Csr {
            rows: self.rows,
            cols: self.cols,
            ptr: self.ptr.clone(),
            idx: self.idx.clone(),
            val: self.val.iter().map(|&v| f32::narrow(v)).collect(),
        }
    }

    /// The diagonal (square matrices).
    pub fn diagonal(&self) -> Vec<Real> {
        (0..self.rows)
            .map(|r| {
                (self.ptr[r]..self.ptr[r + 1])
                    .find(|&k| self.idx[k] as usize == r)
                    .map_or(0.0, |k| self.val[k])
            })
            .collect()
    }

    /// The transpose.
    pub fn transpose(&self) -> Csr {
        let mut count = vec![0usize; self.cols + 1];
        for &c in &self.idx {
            count[c as usize + 1] += 1;
        }
        for c in 0..self.cols {
            count[c + 1] += count[c];
        }
        let mut next = count.clone();
        let mut idx = vec![0u32; self.nnz()];
        let mut val = vec![0.0; self.nnz()];
        for r in 0..self.rows {
            for k in self.ptr[r]..self.ptr[r + 1] {
                let c = self.idx[k] as usize;
                idx[next[c]] = r as u32;
                val[next[c]] = self.val[k];
                next[c] += 1;
            }
        }
        Csr {
            rows: self.cols,
            cols: self.rows,
            ptr: count,
            idx,
            val,
        }
    }

    /// As a [`SparseMatrix`] (square matrices; the compressed-column form of a
    /// symmetric matrix is its compressed-row form).
    pub fn to_sparse(&self) -> SparseMatrix {
        SparseMatrix {
            n: self.rows,
            col_ptr: self.ptr.clone(),
            row_idx: self.idx.iter().map(|&c| c as usize).collect(),
            values: self.val.clone(),
        }
    }
}
