//! Geometric nested-dissection ordering of the automata, for the sparse `LDL^T` of the
//! static problem.
//!
//! Minimum-degree orderings (AMD) fill the factor of a 3D lattice badly; nested
//! dissection is the classical remedy: split the specimen at the median of its longest
//! extent, order both halves first (recursively) and the separator (the automata of one
//! half with a pair into the other) last, so the dense blocks of the factor are the
//! separators. The automata carry their coordinates, so the split needs no graph
//! partitioner.

use super::model::LinearModel;
use crate::math::{Dim, VectorSpace};

/// Automata below this count are not split further.
const LEAF: usize = 64;

impl<D: Dim> LinearModel<D> {
    /// The automata in nested-dissection elimination order (a permutation of
    /// `0..len()`).
    pub fn nested_dissection(&self) -> Vec<usize> {
        let mut out = Vec::with_capacity(self.len());
        let mut mark = vec![0u8; self.len()];
        let ids: Vec<usize> = (0..self.len()).collect();
        self.dissect(ids, &mut mark, &mut out);
        out
    }

    fn dissect(&self, mut ids: Vec<usize>, mark: &mut [u8], out: &mut Vec<usize>) {
        if ids.len() <= LEAF {
            out.extend(ids);
            return;
        }
        // Longest extent.
        let mut axis = 0;
        let mut best = -1.0;
        for k in 0..D::N {
            let (lo, hi) = ids
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &a| {
                    let x = self.positions[a].get(k);
                    (l.min(x), h.max(x))
                });
            if hi - lo > best {
                best = hi - lo;
                axis = k;
            }
        }
        let mid = ids.len() / 2;
        ids.select_nth_unstable_by(mid, |&a, &b| {
            self.positions[a]
                .get(axis)
                .total_cmp(&self.positions[b].get(axis))
        });
        let right = ids.split_off(mid);
        for &a in &right {
            mark[a] = 2;
        }
        // Separator: automata of the left half with a pair into the right half.
        let (mut left, mut sep) = (Vec::with_capacity(ids.len()), Vec::new());
        for &a in &ids {
            let crosses = self.incidence.of(a).iter().any(|&e| {
                let p = &self.pairs[(e >> 1) as usize];
                let other = p.ij[1 - (e & 1) as usize] as usize;
                mark[other] == 2
            });
            if crosses {
                sep.push(a);
            } else {
                left.push(a);
            }
        }
        for &a in &right {
            mark[a] = 0;
        }
        self.dissect(left, mark, out);
        self.dissect(right, mark, out);
        out.extend(sep);
    }
}
