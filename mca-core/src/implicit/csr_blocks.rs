//! Compressed rows whose entries are dense segments of column blocks: the prolongators
//! and Galerkin products of the multigrid set-up.
//!
//! The columns are partitioned into blocks (the unknowns of one coarse node, at most
//! six); a row stores, per block it touches, the values of all the block's columns.
//! In a product `A B` with `B` in this form, each entry of `A` meets a row of `B` a
//! block at a time: one index lookup and up to six contiguous multiply-adds, where a
//! scalar sparse product pays a lookup for every column.

use super::csr::Csr;
use crate::math::Real;
use rayon::prelude::*;

/// Rows per parallel task of a product.
const ROW_CHUNK: usize = 1024;
/// Widest column block handled by the fixed-size kernel.
const WIDE: usize = 6;

/// A sparse matrix in compressed rows of column-block segments.
#[derive(Clone, Debug, Default)]
pub struct BlockRows {
    /// Rows.
    pub rows: usize,
    /// Column partition: block `J` holds columns `col_start[J]..col_start[J + 1]`.
    pub col_start: Vec<usize>,
    /// Row pointers into `blk` (`rows + 1`).
    pub ptr: Vec<usize>,
    /// Column block of each stored segment, increasing along a row.
    pub blk: Vec<u32>,
    /// Row pointers into `val` (`rows + 1`).
    pub vptr: Vec<usize>,
    /// The segments' values, each segment the full width of its block.
    pub val: Vec<Real>,
}

/// One chunk of rows of a product: segments per row, blocks, values per row, values.
type Part = (Vec<usize>, Vec<u32>, Vec<usize>, Vec<Real>);

impl BlockRows {
    /// Number of columns.
    pub fn cols(&self) -> usize {
        *self.col_start.last().unwrap_or(&0)
    }

    /// Width of column block `j`.
    #[inline]
    fn width(&self, j: usize) -> usize {
        self.col_start[j + 1] - self.col_start[j]
    }

    /// Joins the chunks of a product.
    fn from_parts(rows: usize, col_start: Vec<usize>, parts: Vec<Part>) -> Self {
        let (mut ptr, mut vptr) = (Vec::with_capacity(rows + 1), Vec::with_capacity(rows + 1));
        ptr.push(0);
        vptr.push(0);
        let nb: usize = parts.iter().map(|p| p.1.len()).sum();
        let nv: usize = parts.iter().map(|p| p.3.len()).sum();
        let (mut blk, mut val) = (Vec::with_capacity(nb), Vec::with_capacity(nv));
        for (len, b, vlen, v) in parts {
            for (l, vl) in len.into_iter().zip(vlen) {
                ptr.push(ptr.last().unwrap() + l);
                vptr.push(vptr.last().unwrap() + vl);
            }
            blk.extend(b);
            val.extend(v);
        }
        BlockRows {
            rows,
            col_start,
            ptr,
            blk,
            vptr,
            val,
        }
    }

    /// As scalar compressed rows, exact zeros left out.
    pub fn to_csr(&self) -> Csr {
        let parts: Vec<(Vec<usize>, Vec<u32>, Vec<Real>)> = (0..self.rows.div_ceil(ROW_CHUNK))
            .into_par_iter()
            .map(|c| {
                let (r0, r1) = (c * ROW_CHUNK, ((c + 1) * ROW_CHUNK).min(self.rows));
                let (mut len, mut idx, mut val) = (Vec::with_capacity(r1 - r0), vec![], vec![]);
                for r in r0..r1 {
                    let start = idx.len();
                    let mut v = self.vptr[r];
                    for &j in &self.blk[self.ptr[r]..self.ptr[r + 1]] {
                        let (c0, w) = (self.col_start[j as usize], self.width(j as usize));
                        for (t, &x) in self.val[v..v + w].iter().enumerate() {
                            if x != 0.0 {
                                idx.push((c0 + t) as u32);
                                val.push(x);
                            }
                        }
                        v += w;
                    }
                    len.push(idx.len() - start);
                }
                (len, idx, val)
            })
            .collect();
        let mut ptr = Vec::with_capacity(self.rows + 1);
        ptr.push(0);
        let total: usize = parts.iter().map(|p| p.1.len()).sum();
        let (mut idx, mut val) = (Vec::with_capacity(total), Vec::with_capacity(total));
        for (len, i, v) in parts {
            for l in len {
                ptr.push(ptr.last().unwrap() + l);
            }
            idx.extend(i);
            val.extend(v);
        }
        Csr {
            rows: self.rows,
            cols: self.cols(),
            ptr,
            idx,
            val,
        }
    }
}

/// Row accumulator of a product: the segments touched so far, dense.
struct Accumulator {
    /// `mark[J] == r`: block `J` is touched in row `r`.
    mark: Vec<usize>,
    /// Offset of block `J`'s segment in `acc`.
    pos: Vec<usize>,
    acc: Vec<Real>,
    touched: Vec<u32>,
}

impl Accumulator {
    fn new(blocks: usize) -> Self {
        Accumulator {
            mark: vec![usize::MAX; blocks],
            pos: vec![0; blocks],
            acc: Vec::new(),
            touched: Vec::new(),
        }
    }

    /// The segment of block `j` in row `r`, zero when first touched.
    #[inline]
    fn segment(&mut self, r: usize, j: u32, w: usize) -> &mut [Real] {
        let ju = j as usize;
        if self.mark[ju] != r {
            self.mark[ju] = r;
            self.pos[ju] = self.acc.len();
            self.acc.resize(self.acc.len() + w, 0.0);
            self.touched.push(j);
        }
        let p = self.pos[ju];
        &mut self.acc[p..p + w]
    }
}

/// `dst += a * src`, the common six-wide case unrolled.
#[inline]
fn axpy(dst: &mut [Real], a: Real, src: &[Real]) {
    if let (Ok(d), Ok(s)) = (
        <&mut [Real; WIDE]>::try_from(&mut *dst),
        <&[Real; WIDE]>::try_from(src),
    ) {
        for q in 0..WIDE {
            d[q] += a * s[q];
        }
    } else {
        for (d, s) in dst.iter_mut().zip(src) {
            *d += a * s;
        }
    }
}

impl Csr {
    /// The product `self * b`, or `c - diag(w) self * b` with `Some((c, w))` (`c` of
    /// the product's shape and column partition), in column-block rows. Each output
    /// row is summed sequentially in the stored order (deterministic for any number of
    /// threads); segments are the full width of their blocks.
    pub fn mul_blocks(&self, b: &BlockRows, minus: Option<(&BlockRows, &[Real])>) -> BlockRows {
        assert_eq!(self.cols, b.rows, "mul_blocks: inner dimensions differ");
        let blocks = b.col_start.len().saturating_sub(1);
        let parts: Vec<Part> = (0..self.rows.div_ceil(ROW_CHUNK))
            .into_par_iter()
            .map_init(
                || Accumulator::new(blocks),
                |ac, ch| {
                    let (r0, r1) = (ch * ROW_CHUNK, ((ch + 1) * ROW_CHUNK).min(self.rows));
                    let mut part: Part = (Vec::with_capacity(r1 - r0), vec![], vec![], vec![]);
                    for r in r0..r1 {
                        ac.acc.clear();
                        ac.touched.clear();
                        let f = match minus {
                            Some((c, w)) => {
                                let mut v = c.vptr[r];
                                for &j in &c.blk[c.ptr[r]..c.ptr[r + 1]] {
                                    let wd = c.width(j as usize);
                                    ac.segment(r, j, wd).copy_from_slice(&c.val[v..v + wd]);
                                    v += wd;
                                }
                                -w[r]
                            }
                            None => 1.0,
                        };
                        for k in self.ptr[r]..self.ptr[r + 1] {
                            let (row, a) = (self.idx[k] as usize, f * self.val[k]);
                            let mut v = b.vptr[row];
                            for &j in &b.blk[b.ptr[row]..b.ptr[row + 1]] {
                                let wd = b.width(j as usize);
                                axpy(ac.segment(r, j, wd), a, &b.val[v..v + wd]);
                                v += wd;
                            }
                        }
                        let mut touched = std::mem::take(&mut ac.touched);
                        touched.sort_unstable();
                        let start = part.3.len();
                        for &j in &touched {
                            let p = ac.pos[j as usize];
                            part.3
                                .extend_from_slice(&ac.acc[p..p + b.width(j as usize)]);
                        }
                        part.0.push(touched.len());
                        part.1.extend_from_slice(&touched);
                        part.2.push(part.3.len() - start);
                        ac.touched = touched;
                    }
                    part
                },
            )
            .collect();
        BlockRows::from_parts(self.rows, b.col_start.clone(), parts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pseudo-random sparse matrix with about `fill` of its entries set.
    fn random(rows: usize, cols: usize, fill: Real, seed: u64) -> Csr {
        let mut s = seed | 1;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as Real / (1u64 << 53) as Real
        };
        let (mut ptr, mut idx, mut val) = (vec![0], vec![], vec![]);
        for _ in 0..rows {
            for c in 0..cols {
                if next() < fill {
                    idx.push(c as u32);
                    val.push(next() - 0.5);
                }
            }
            ptr.push(idx.len());
        }
        Csr {
            rows,
            cols,
            ptr,
            idx,
            val,
        }
    }

    /// `a` in column-block rows of the partition `col_start` (segments of every block
    /// a row touches, zeros filled in).
    fn blocked(a: &Csr, col_start: &[usize]) -> BlockRows {
        let block_of = |c: usize| col_start.partition_point(|&s| s <= c) - 1;
        let (mut ptr, mut blk, mut vptr, mut val) = (vec![0], vec![], vec![0], vec![]);
        for r in 0..a.rows {
            let mut row: Vec<u32> = (a.ptr[r]..a.ptr[r + 1])
                .map(|k| block_of(a.idx[k] as usize) as u32)
                .collect();
            row.dedup();
            for &j in &row {
                let j = j as usize;
                for c in col_start[j]..col_start[j + 1] {
                    let k = (a.ptr[r]..a.ptr[r + 1]).find(|&k| a.idx[k] as usize == c);
                    val.push(k.map_or(0.0, |k| a.val[k]));
                }
            }
            blk.extend(row);
            ptr.push(blk.len());
            vptr.push(val.len());
        }
        BlockRows {
            rows: a.rows,
            col_start: col_start.to_vec(),
            ptr,
            blk,
            vptr,
            val,
        }
    }

    fn dense(a: &Csr) -> Vec<Vec<Real>> {
        let mut d = vec![vec![0.0; a.cols]; a.rows];
        for (r, row) in d.iter_mut().enumerate() {
            for k in a.ptr[r]..a.ptr[r + 1] {
                row[a.idx[k] as usize] = a.val[k];
            }
        }
        d
    }

    /// The dense product of dense matrices.
    fn times(x: &[Vec<Real>], y: &[Vec<Real>]) -> Vec<Vec<Real>> {
        x.iter()
            .map(|row| {
                (0..y[0].len())
                    .map(|c| row.iter().zip(y).map(|(a, yr)| a * yr[c]).sum())
                    .collect()
            })
            .collect()
    }

    fn assert_close(x: &Csr, dy: &[Vec<Real>]) {
        let dx = dense(x);
        let mut worst: Real = 0.0;
        for (rx, ry) in dx.iter().zip(dy) {
            for (a, b) in rx.iter().zip(ry) {
                worst = worst.max((a - b).abs());
            }
        }
        assert!(worst < 1e-13, "products differ by {worst:e}");
    }

    /// Blocks of widths 6, 1, 3, 6, 2, 6, 5 (the fixed and the general kernel).
    fn partition() -> Vec<usize> {
        let mut s = vec![0];
        for w in [6, 1, 3, 6, 2, 6, 5] {
            s.push(s.last().unwrap() + w);
        }
        s
    }

    #[test]
    fn block_product_equals_the_dense_product() {
        let cs = partition();
        let a = random(40, 33, 0.2, 7);
        let b = random(33, *cs.last().unwrap(), 0.15, 11);
        let got = a.mul_blocks(&blocked(&b, &cs), None).to_csr();
        assert_close(&got, &times(&dense(&a), &dense(&b)));
    }

    #[test]
    fn smoothed_block_product_equals_the_dense_one() {
        let cs = partition();
        let n = *cs.last().unwrap();
        let a = random(29, 29, 0.25, 3);
        let p = random(29, n, 0.1, 5);
        let w: Vec<Real> = (0..29).map(|i| 0.1 + 0.01 * i as Real).collect();
        let pb = blocked(&p, &cs);
        let got = a.mul_blocks(&pb, Some((&pb, &w))).to_csr();
        let (dp, ap) = (dense(&p), times(&dense(&a), &dense(&p)));
        let expected: Vec<Vec<Real>> = (0..29)
            .map(|r| (0..n).map(|c| dp[r][c] - w[r] * ap[r][c]).collect())
            .collect();
        assert_close(&got, &expected);
    }
}
