//! Assembly of the augmented tangent straight into compressed rows, automata in
//! parallel.
//!
//! Every row of the augmented matrix belongs to one automaton (its motion components
//! and its pivot), and its entries come from that automaton's pairs only, so each
//! automaton's rows are summed by one task from its own pairs: no triplet list, no
//! sort, no shared writes. Two passes over the automata: the first counts the entries
//! of every row (the pattern depends on which couplings are exactly zero), the second
//! writes them into the slices the counts reserve. Each row is summed sequentially in
//! the automaton's incidence order, so the matrix is the same for any number of
//! threads.

use super::model::{LinearModel, Tangent};
use super::sparse::SparseMatrix;
use crate::math::{Dim, Real};
use rayon::prelude::*;

/// Automata per parallel task.
const CHUNK: usize = 512;

/// The rows of one automaton over the columns of its neighbourhood, dense.
struct Local {
    /// The automaton and its neighbours, sorted.
    nodes: Vec<usize>,
    /// Position of each node's pivot among the pivot columns (`usize::MAX`: none).
    pivot_col: Vec<usize>,
    /// Columns: `nodes.len() * nd` motion components, then the pivots.
    cols: usize,
    /// Rows: the `nd` motion components, then the pivot (row-major, `rows x cols`).
    val: Vec<Real>,
    /// Whether an entry was assembled (exact zeros of single terms are not stored).
    present: Vec<bool>,
}

impl Local {
    fn new() -> Self {
        Local {
            nodes: Vec::new(),
            pivot_col: Vec::new(),
            cols: 0,
            val: Vec::new(),
            present: Vec::new(),
        }
    }

    #[inline]
    fn add(&mut self, r: usize, c: usize, v: Real) {
        let e = r * self.cols + c;
        self.val[e] += v;
        self.present[e] = true;
    }
}

/// Splits the first `len` elements off `rest` (the rest stays in `rest`).
fn take_front<'a, T>(rest: &mut &'a mut [T], len: usize) -> &'a mut [T] {
    let (front, back) = std::mem::take(rest).split_at_mut(len);
    *rest = back;
    front
}

impl<D: Dim> LinearModel<D> {
    /// Sums the rows of automaton `a` into `loc` (`slot`: pivot slot of every automaton).
    fn local_rows(&self, a: usize, slot: &[u32], loc: &mut Local) {
        let nd = self.dofs_per_automaton();
        let m = 2 * nd;
        let pairs = self.incidence.of(a);
        loc.nodes.clear();
        loc.nodes.push(a);
        for &e in pairs {
            let (k, side) = ((e >> 1) as usize, (e & 1) as usize);
            loc.nodes.push(self.pairs[k].ij[1 - side] as usize);
        }
        loc.nodes.sort_unstable();
        loc.nodes.dedup();
        let nn = loc.nodes.len();
        loc.pivot_col.clear();
        let mut np = 0;
        for &b in &loc.nodes {
            if slot[b] == u32::MAX {
                loc.pivot_col.push(usize::MAX);
            } else {
                loc.pivot_col.push(nn * nd + np);
                np += 1;
            }
        }
        loc.cols = nn * nd + np;
        let size = (nd + 1) * loc.cols;
        loc.val.clear();
        loc.val.resize(size, 0.0);
        loc.present.clear();
        loc.present.resize(size, false);
        let node_pos = |nodes: &[usize], b: usize| nodes.binary_search(&b).unwrap_or(0);
        for &e in pairs {
            let (k, s) = ((e >> 1) as usize, (e & 1) as usize);
            let p = &self.pairs[k];
            let (g, jac, kphi) = self.pair_operators(k);
            let ks = p.area / p.compliance;
            let li = [
                node_pos(&loc.nodes, p.ij[0] as usize),
                node_pos(&loc.nodes, p.ij[1] as usize),
            ];
            let lcol = |l: usize| li[l / nd] * nd + l % nd;
            // Motion rows of side s against both sides' motion.
            for r in s * nd..(s + 1) * nd {
                for c in 0..m {
                    let mut v = g[r] * g[c];
                    for row in &jac {
                        v += row[r] * row[c];
                    }
                    let v = ks * v + kphi[r * m + c];
                    if v != 0.0 {
                        loc.add(r - s * nd, lcol(c), v);
                    }
                }
            }
            // Pivot coupling: sigma gets w_t c_t p_t from each side t.
            let mut wc = [0.0; 2];
            for t in 0..2 {
                let b = p.ij[t] as usize;
                if slot[b] != u32::MAX {
                    wc[t] = p.weight[t] * self.constants(b).c;
                }
            }
            for t in 0..2 {
                let pc = loc.pivot_col[li[t]];
                if pc == usize::MAX {
                    continue;
                }
                for l in s * nd..(s + 1) * nd {
                    if g[l] != 0.0 {
                        loc.add(l - s * nd, pc, p.area * wc[t] * g[l]);
                    }
                }
            }
            if loc.pivot_col[li[s]] != usize::MAX {
                for (l, &gl) in g.iter().enumerate() {
                    if gl != 0.0 {
                        loc.add(nd, lcol(l), p.area * wc[s] * gl);
                    }
                }
                let sc = p.area * p.compliance;
                for t in 0..2 {
                    let pc = loc.pivot_col[li[t]];
                    if pc != usize::MAX {
                        loc.add(nd, pc, sc * wc[s] * wc[t]);
                    }
                }
            }
        }
        if slot[a] != u32::MAX {
            let ca = self.constants(a);
            let lambda = self.mode.pivot_dim() * self.volume[a] * ca.c / ca.two_g;
            let pc = loc.pivot_col[node_pos(&loc.nodes, a)];
            loc.add(nd, pc, -lambda * (1.0 - ca.c * self.zz_share()));
        }
    }

    /// Assembles the augmented tangent (see [`Tangent`]).
    pub fn assemble(&self) -> Tangent {
        let nd = self.dofs_per_automaton();
        let nm = self.n_motion();
        let n = self.len();
        let (slot, np) = self.pivot_slots();
        // Pass 1: entries per motion row, and per pivot row (0 without a pivot).
        let mut motion_len = vec![0usize; nm];
        let mut pivot_len = vec![0usize; n];
        motion_len
            .par_chunks_mut(CHUNK * nd)
            .zip(pivot_len.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, (ml, pl))| {
                let mut loc = Local::new();
                for (q, plen) in pl.iter_mut().enumerate() {
                    let a = c * CHUNK + q;
                    self.local_rows(a, &slot, &mut loc);
                    for r in 0..=nd {
                        let cnt = loc.present[r * loc.cols..(r + 1) * loc.cols]
                            .iter()
                            .filter(|&&x| x)
                            .count();
                        if r < nd {
                            ml[q * nd + r] = cnt;
                        } else if slot[a] != u32::MAX {
                            *plen = cnt;
                        }
                    }
                }
            });
        let mut ptr = Vec::with_capacity(nm + np + 1);
        ptr.push(0usize);
        for &l in &motion_len {
            ptr.push(ptr.last().unwrap() + l);
        }
        for a in 0..n {
            if slot[a] != u32::MAX {
                ptr.push(ptr.last().unwrap() + pivot_len[a]);
            }
        }
        drop(motion_len);
        drop(pivot_len);
        let nnz = *ptr.last().unwrap();
        let mut idx = vec![0usize; nnz];
        let mut val = vec![0.0; nnz];
        // Pass 2: each chunk of automata writes its motion rows and its pivot rows.
        let chunks = n.div_ceil(CHUNK);
        let mut pivots_before = Vec::with_capacity(chunks + 1);
        let mut count = 0usize;
        for a in 0..n {
            if a % CHUNK == 0 {
                pivots_before.push(count);
            }
            if slot[a] != u32::MAX {
                count += 1;
            }
        }
        pivots_before.push(count);
        let (mut idx_m, mut idx_p) = idx.split_at_mut(ptr[nm]);
        let (mut val_m, mut val_p) = val.split_at_mut(ptr[nm]);
        let mut parts = Vec::with_capacity(chunks);
        for c in 0..chunks {
            let (a0, a1) = (c * CHUNK, ((c + 1) * CHUNK).min(n));
            let mlen = ptr[a1 * nd] - ptr[a0 * nd];
            let plen = ptr[nm + pivots_before[c + 1]] - ptr[nm + pivots_before[c]];
            parts.push((
                c,
                take_front(&mut idx_m, mlen),
                take_front(&mut val_m, mlen),
                take_front(&mut idx_p, plen),
                take_front(&mut val_p, plen),
            ));
        }
        parts.into_par_iter().for_each(|(c, im, vm, ip, vp)| {
            let mut loc = Local::new();
            let (a0, a1) = (c * CHUNK, ((c + 1) * CHUNK).min(n));
            let (mut wm, mut wp) = (0usize, 0usize);
            for a in a0..a1 {
                self.local_rows(a, &slot, &mut loc);
                let nn = loc.nodes.len();
                let global = |lc: usize| {
                    if lc < nn * nd {
                        loc.nodes[lc / nd] * nd + lc % nd
                    } else {
                        let q = loc.pivot_col.iter().position(|&p| p == lc).unwrap_or(0);
                        nm + slot[loc.nodes[q]] as usize
                    }
                };
                for r in 0..=nd {
                    if r == nd && slot[a] == u32::MAX {
                        continue;
                    }
                    let (ix, vx, w) = if r < nd {
                        (&mut *im, &mut *vm, &mut wm)
                    } else {
                        (&mut *ip, &mut *vp, &mut wp)
                    };
                    for lc in 0..loc.cols {
                        let e = r * loc.cols + lc;
                        if loc.present[e] {
                            ix[*w] = global(lc);
                            vx[*w] = loc.val[e];
                            *w += 1;
                        }
                    }
                }
            }
        });
        Tangent {
            matrix: SparseMatrix {
                n: nm + np,
                col_ptr: ptr,
                row_idx: idx,
                values: val,
            },
            n_motion: nm,
            pivot_slot: slot,
        }
    }
}
