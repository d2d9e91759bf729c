//! Block Jacobi: the inverse of the diagonal blocks of one automaton's (or one
//! aggregate's) unknowns, up to 6 x 6 in 3D, 3 x 3 in 2D.

use super::csr::{Csr, Entry};
use crate::error::{Error, Result};
use crate::math::Real;
use nalgebra::DMatrix;
use rayon::prelude::*;

/// Nodes per parallel task.
const NODE_CHUNK: usize = 512;

/// Inverses of the diagonal blocks of a square matrix, stored as `V` (inverted in
/// [`Real`]); node `b` owns the unknowns `node_ptr[b]..node_ptr[b + 1]`.
#[derive(Clone, Debug)]
pub struct BlockJacobi<V: Entry = Real> {
    node_ptr: Vec<usize>,
    /// Start of each node's inverse (row-major) in `inv`.
    off: Vec<usize>,
    inv: Vec<V>,
}

impl<V: Entry> BlockJacobi<V> {
    /// Inverts the diagonal blocks of `a`. Fails on a block that is not positive
    /// definite.
    pub fn new(a: &Csr, node_ptr: &[usize]) -> Result<Self> {
        let mut off = Vec::with_capacity(node_ptr.len());
        let mut total = 0;
        for w in node_ptr.windows(2) {
            off.push(total);
            total += (w[1] - w[0]).pow(2);
        }
        let nodes = node_ptr.len() - 1;
        let blocks: Vec<Result<Vec<V>>> = (0..nodes.div_ceil(NODE_CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut out = Vec::new();
                for b in c * NODE_CHUNK..((c + 1) * NODE_CHUNK).min(nodes) {
                    let inv = inverse_block(a, node_ptr[b], node_ptr[b + 1])?;
                    out.extend(inv.into_iter().map(V::narrow));
                }
                Ok(out)
            })
            .collect();
        let mut inv = Vec::with_capacity(total);
        for b in blocks {
            inv.extend(b?);
        }
        Ok(BlockJacobi {
            node_ptr: node_ptr.to_vec(),
            off,
            inv,
        })
    }

    /// `z = D^-1 r` (nodes in parallel).
    pub fn apply(&self, r: &[Real], z: &mut [Real]) {
        let nodes = self.node_ptr.len() - 1;
        // Split z at node boundaries of each chunk.
        let mut parts: Vec<&mut [Real]> = Vec::with_capacity(nodes.div_ceil(NODE_CHUNK));
        let mut rest = &mut z[..*self.node_ptr.last().unwrap()];
        let mut start = 0;
        for c in (0..nodes).step_by(NODE_CHUNK) {
            let end = self.node_ptr[(c + NODE_CHUNK).min(nodes)];
            let (head, tail) = rest.split_at_mut(end - start);
            parts.push(head);
            rest = tail;
            start = end;
        }
        parts.into_par_iter().enumerate().for_each(|(c, out)| {
            let b0 = c * NODE_CHUNK;
            let base = self.node_ptr[b0];
            for b in b0..(b0 + NODE_CHUNK).min(nodes) {
                let (s, e) = (self.node_ptr[b], self.node_ptr[b + 1]);
                let m = e - s;
                // The inverse is symmetric: column `j` is row `j`, and the outputs
                // are summed side by side, column after column.
                let inv = &self.inv[self.off[b]..self.off[b] + m * m];
                let o = &mut out[s - base..e - base];
                o.fill(0.0);
                for (j, col) in inv.chunks_exact(m).enumerate() {
                    let rj = r[s + j];
                    for (o, c) in o.iter_mut().zip(col) {
                        *o += c.widen() * rj;
                    }
                }
            }
        });
    }
}

/// The inverse (row-major) of the diagonal block of unknowns `s..e` of `a`.
fn inverse_block(a: &Csr, s: usize, e: usize) -> Result<Vec<Real>> {
    let m = e - s;
    let mut blk = DMatrix::<Real>::zeros(m, m);
    for r in s..e {
        for k in a.ptr[r]..a.ptr[r + 1] {
            let c = a.idx[k] as usize;
            if c >= s && c < e {
                blk[(r - s, c - s)] = a.val[k];
            }
        }
    }
    let sym = (&blk + blk.transpose()) * 0.5;
    let chol = sym.cholesky().ok_or_else(|| Error::Invalid {
        what: "block Jacobi preconditioner".into(),
        why: format!(
            "the diagonal block of unknowns {s}..{e} is not positive definite \
             (an automaton without pairs?)"
        ),
    })?;
    let bi = chol.inverse();
    // Exactly symmetric, as `apply` reads it by columns.
    let mut out = Vec::with_capacity(m * m);
    for r in 0..m {
        for c in 0..m {
            out.push(0.5 * (bi[(r, c)] + bi[(c, r)]));
        }
    }
    Ok(out)
}
