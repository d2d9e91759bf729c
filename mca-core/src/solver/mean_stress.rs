//! The implicit pivot (mean-stress) coupling of a step (formulation 4).
//!
//! Unknowns are the pivot increments `dp_i`. With `a_ij = S_ij q0_ij / (d_p Omega_i)`
//! over the pairs that transmit force, `b_i = sum_j a_ij dr_ij / C_ij` and the series
//! weights `w`, the relation (4.2) is
//! `dp_i = b_i + c_i (sum_j a_ij w_i + z) dp_i + sum_j a_ij w_j c_j dp_j`,
//! where `z = 1/3` for the virtual `zz` face of plane strain (PE-3) and 0 otherwise.
//!
//! The off-diagonal coefficients `a_ij w_j c_j` do not change between sweeps: the first
//! pass of a step stores them, with the neighbour index, per incidence entry, so each
//! Jacobi sweep is one sparse matrix-vector product over the incidence. Both passes run
//! in parallel over automata, each writing only its own entries.
//!
//! Without switching (pairs never start or stop transmitting force) the coefficients
//! and the diagonal are the same every step: the first step stores them and each
//! further step only gathers the right-hand side, with `a_ij` recomputed from the pair
//! constants (the same operations as the first step, so the same values). Such kept
//! coefficients are stored as their distinct values and a 16-bit index per entry
//! (`CoefTable`; a lattice block has a handful of distinct values), 6 bytes an entry
//! with the neighbour index instead of 12.

use super::config::MeanStressScheme;
use super::par::{DisjointSlice, CHUNK};
use super::Solver;
use crate::math::{Dim, Real};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;
use std::collections::HashMap;

/// Scratch of the pivot solve, reused every step.
#[derive(Clone, Debug, Default)]
pub(super) struct PivotWork {
    /// Right-hand side `b_i`, Pa.
    rhs: Vec<Real>,
    /// Diagonal factor `c_i (sum_j a_ij w_i + z)`.
    diag: Vec<Real>,
    /// Next iterate, Pa.
    next: Vec<Real>,
    /// Off-diagonal coefficient `a_ij w_j c_j` per incidence entry (0 for pairs that
    /// transmit no force); empty while `table` holds them.
    coef: Vec<Real>,
    /// The coefficients kept between steps, as distinct values and a 16-bit index per
    /// incidence entry (empty while `coef` holds them).
    table: CoefTable,
    /// Neighbour automaton per incidence entry.
    other: Vec<u32>,
    /// Sum of the off-diagonal coefficients of each automaton, kept between steps when
    /// the coefficients are (empty otherwise).
    off: Vec<Real>,
    /// Whether `coef`, `other`, `diag` and `off` hold this solver's pairs.
    pub(super) fresh: bool,
}

impl PivotWork {
    /// Scratch for `n` automata.
    pub(super) fn new(n: usize) -> Self {
        PivotWork {
            rhs: vec![0.0; n],
            diag: vec![0.0; n],
            next: vec![0.0; n],
            coef: Vec::new(),
            table: CoefTable::default(),
            other: Vec::new(),
            off: Vec::new(),
            fresh: false,
        }
    }

    /// Heap bytes, bytes.
    pub(super) fn heap_bytes(&self) -> usize {
        (self.rhs.capacity()
            + self.diag.capacity()
            + self.next.capacity()
            + self.coef.capacity()
            + self.off.capacity())
            * size_of::<Real>()
            + self.other.capacity() * size_of::<u32>()
            + self.table.heap_bytes()
    }
}

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Step 5: solves for the pivot increments into `automata.dpivot`; returns the
    /// number of sweeps made.
    pub(super) fn solve_pivot(&mut self) -> u32 {
        let n = self.automata.len();
        let z = if self.config.mode.has_virtual_zz() {
            1.0 / 3.0
        } else {
            0.0
        };
        let explicit = matches!(self.config.mean_stress, MeanStressScheme::Explicit);
        // Coefficients that stay valid between steps (no switching, no contacts); the
        // explicit scheme needs the unscaled face factors and builds them every step.
        let keep = !S::ACTIVE && !explicit;
        let w = &mut self.pivot_work;
        if keep && w.fresh {
            self.pivot_rhs();
        } else {
            let ne = self.incidence.entries.len();
            w.rhs.resize(n, 0.0);
            w.diag.resize(n, 0.0);
            w.next.resize(n, 0.0);
            w.table = CoefTable::default();
            w.coef.resize(ne, 0.0);
            w.other.resize(ne, 0);
            w.off.resize(if keep { n } else { 0 }, 0.0);
            w.fresh = keep;
            let au = &self.automata;
            let p = &self.pairs;
            let consts = &self.consts;
            let inc = &self.incidence;
            let dpd = self.config.mode.pivot_dim();
            let offsets = &inc.offsets;
            // Each chunk of automata writes the entries of its own automata.
            let (coef_all, other_all, off_all) = (
                DisjointSlice::new(&mut w.coef[..]),
                DisjointSlice::new(&mut w.other[..]),
                DisjointSlice::new(&mut w.off[..]),
            );
            w.rhs
                .par_chunks_mut(CHUNK)
                .zip(w.diag.par_chunks_mut(CHUNK))
                .zip(w.next.par_chunks_mut(CHUNK))
                .enumerate()
                .for_each(|(c, ((rhs, diag), next))| {
                    let base = c * CHUNK;
                    let e0 = offsets[base] as usize;
                    let e1 = offsets[base + rhs.len()] as usize;
                    // SAFETY: the entry ranges of different automaton chunks are
                    // disjoint (the incidence offsets increase), and so are their
                    // automaton ranges.
                    let (coef, other) =
                        unsafe { (coef_all.range(e0, e1), other_all.range(e0, e1)) };
                    let off_kept = if keep {
                        unsafe { off_all.range(base, base + rhs.len()) }
                    } else {
                        Default::default()
                    };
                    for l in 0..rhs.len() {
                        let a = base + l;
                        let ca = consts[au.material[a] as usize];
                        let inv = 1.0 / (dpd * au.volume[a]);
                        let mut b = 0.0;
                        let mut dsum = 0.0;
                        let mut theta = 0.0;
                        let mut off = 0.0;
                        for e in offsets[a] as usize..offsets[a + 1] as usize {
                            let ent = inc.entries[e];
                            let k = (ent >> 1) as usize;
                            let side = (ent & 1) as usize;
                            let o = p.ij[k][1 - side];
                            other[e - e0] = o;
                            if !p.active[k] {
                                coef[e - e0] = 0.0;
                                continue;
                            }
                            let pc = p.constants(k);
                            let s = pc.area * pc.q0[side];
                            let (w_self, w_other) = if side == 0 {
                                (pc.weight, 1.0 - pc.weight)
                            } else {
                                (1.0 - pc.weight, pc.weight)
                            };
                            let dr_c = p.dr[k] / pc.compliance;
                            let si = s * inv;
                            b += si * dr_c;
                            dsum += si * w_self;
                            theta += s * dr_c / ca.two_g;
                            let cf = si * w_other * consts[au.material[o as usize] as usize].c;
                            coef[e - e0] = cf;
                            off += cf;
                        }
                        rhs[l] = b;
                        diag[l] = ca.c * (dsum + z);
                        if keep {
                            off_kept[l] = off;
                        }
                        next[l] = if explicit {
                            ca.k_d * theta / au.volume[a]
                        } else {
                            // Local predictor, exact for uniform increments: dp_j = dp_i.
                            b / (1.0 - diag[l] - off)
                        };
                    }
                });
            if keep {
                if let Some(table) = CoefTable::of(&w.coef) {
                    w.table = table;
                    w.coef = Vec::new();
                }
            }
        }
        let w = &mut self.pivot_work;
        std::mem::swap(&mut self.automata.dpivot, &mut w.next);
        match self.config.mean_stress {
            MeanStressScheme::Explicit => 0,
            MeanStressScheme::PredictorCorrector => {
                // One plain Jacobi sweep (the seed's corrector).
                self.sweep(false);
                1
            }
            MeanStressScheme::Converged { tol, max_sweeps } => {
                let mut sweeps = 0;
                while sweeps < max_sweeps {
                    let (change, scale) = self.sweep(true);
                    sweeps += 1;
                    if change <= tol * scale || scale == 0.0 {
                        break;
                    }
                }
                sweeps
            }
        }
    }

    /// The right-hand side `b_i` and the local predictor of every automaton (the
    /// coefficients are those of the last full pass, whose factors `a_ij` this
    /// recomputes with the same operations).
    fn pivot_rhs(&mut self) {
        let w = &mut self.pivot_work;
        let p = &self.pairs;
        let inc = &self.incidence;
        let volume = &self.automata.volume;
        let dpd = self.config.mode.pivot_dim();
        let (diag, off) = (&w.diag, &w.off);
        w.rhs
            .par_chunks_mut(CHUNK)
            .zip(w.next.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, (rhs, next))| {
                let base = c * CHUNK;
                for l in 0..rhs.len() {
                    let a = base + l;
                    let (lo, hi) = (inc.offsets[a] as usize, inc.offsets[a + 1] as usize);
                    let inv = 1.0 / (dpd * volume[a]);
                    let mut b = 0.0;
                    for &ent in &inc.entries[lo..hi] {
                        let k = (ent >> 1) as usize;
                        if !p.active[k] {
                            continue;
                        }
                        let pc = p.constants(k);
                        let si = pc.area * pc.q0[(ent & 1) as usize] * inv;
                        if si == 0.0 {
                            continue;
                        }
                        b += si * (p.dr[k] / pc.compliance);
                    }
                    rhs[l] = b;
                    next[l] = b / (1.0 - diag[a] - off[a]);
                }
            });
    }

    /// One Jacobi sweep from `automata.dpivot` into it: diagonal-solved
    /// (`(b + off) / (1 - diag)`) or plain (`b + diag dp + off`). Returns the largest
    /// change and the largest new value, Pa.
    fn sweep(&mut self, solved: bool) -> (Real, Real) {
        let w = &mut self.pivot_work;
        let m = SweepMatrix {
            offsets: &self.incidence.offsets,
            rhs: &w.rhs,
            diag: &w.diag,
            other: &w.other,
        };
        let dp = &self.automata.dpivot;
        let (change, scale) = if w.table.index.is_empty() {
            m.sweep(solved, dp, &mut w.next, &w.coef[..])
        } else {
            m.sweep(solved, dp, &mut w.next, &w.table)
        };
        std::mem::swap(&mut self.automata.dpivot, &mut w.next);
        (change, scale)
    }
}

/// What a sweep reads besides the coefficients.
struct SweepMatrix<'a> {
    offsets: &'a [u32],
    rhs: &'a [Real],
    diag: &'a [Real],
    other: &'a [u32],
}

impl SweepMatrix<'_> {
    /// One sweep from `dp` into `next` with the off-diagonal coefficients `coef`;
    /// returns the largest change and the largest new value, Pa.
    #[inline(always)]
    fn sweep(
        &self,
        solved: bool,
        dp: &[Real],
        next: &mut [Real],
        coef: &(impl Coefficients + ?Sized),
    ) -> (Real, Real) {
        let SweepMatrix {
            offsets,
            rhs,
            diag,
            other,
        } = *self;
        next.par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, out)| {
                let base = c * CHUNK;
                let mut change: Real = 0.0;
                let mut scale: Real = 0.0;
                for (l, o) in out.iter_mut().enumerate() {
                    let a = base + l;
                    let (lo, hi) = (offsets[a] as usize, offsets[a + 1] as usize);
                    let s = coef.row_dot(lo..hi, &other[lo..hi], dp);
                    let next = if solved {
                        (rhs[a] + s) / (1.0 - diag[a])
                    } else {
                        rhs[a] + diag[a] * dp[a] + s
                    };
                    change = change.max((next - dp[a]).abs());
                    scale = scale.max(next.abs());
                    *o = next;
                }
                (change, scale)
            })
            .reduce(|| (0.0, 0.0), |x, y| (x.0.max(y.0), x.1.max(y.1)))
    }
}

/// Off-diagonal coefficients by incidence entry.
trait Coefficients: Sync {
    /// `sum_e coef_e dp[other_e]` over the entries `range` (in order), Pa.
    fn row_dot(&self, range: std::ops::Range<usize>, other: &[u32], dp: &[Real]) -> Real;
}

impl Coefficients for [Real] {
    #[inline(always)]
    fn row_dot(&self, range: std::ops::Range<usize>, other: &[u32], dp: &[Real]) -> Real {
        let mut s = 0.0;
        for (cf, &j) in self[range].iter().zip(other) {
            s += cf * dp[j as usize];
        }
        s
    }
}

impl Coefficients for CoefTable {
    #[inline(always)]
    fn row_dot(&self, range: std::ops::Range<usize>, other: &[u32], dp: &[Real]) -> Real {
        let mut s = 0.0;
        for (&i, &j) in self.index[range].iter().zip(other) {
            s += self.values[i as usize] * dp[j as usize];
        }
        s
    }
}

/// Coefficients kept between steps as their distinct values (bit for bit) and a 16-bit
/// index per incidence entry: a lattice block has a handful of distinct coefficients, so
/// each sweep streams 2 bytes an entry instead of 8.
#[derive(Clone, Debug, Default)]
struct CoefTable {
    /// The distinct coefficients.
    values: Vec<Real>,
    /// Index into `values` per incidence entry.
    index: Vec<u16>,
}

impl CoefTable {
    /// The table of `coef`, or `None` when it has more distinct values than a 16-bit
    /// index reaches.
    fn of(coef: &[Real]) -> Option<Self> {
        let mut values = Vec::new();
        let mut slot: HashMap<u64, u16> = HashMap::new();
        let mut index = Vec::with_capacity(coef.len());
        let mut last: Option<(u64, u16)> = None;
        for c in coef {
            let bits = c.to_bits();
            let i = match last {
                Some((b, i)) if b == bits => i,
                _ => match slot.get(&bits) {
                    Some(&i) => i,
                    None => {
                        let i = u16::try_from(values.len()).ok()?;
                        values.push(*c);
                        slot.insert(bits, i);
                        i
                    }
                },
            };
            last = Some((bits, i));
            index.push(i);
        }
        Some(CoefTable { values, index })
    }

    /// Heap bytes, bytes.
    fn heap_bytes(&self) -> usize {
        self.values.capacity() * size_of::<Real>() + self.index.capacity() * size_of::<u16>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficient_table_keeps_every_bit_and_gives_up_past_16_bits() {
        let coef = [1.5, -0.0, 0.0, 1.5, 2.0e-9, -0.0, 1.5];
        let t = CoefTable::of(&coef).expect("seven values fit");
        assert_eq!(t.values.len(), 4);
        for (c, &i) in coef.iter().zip(&t.index) {
            assert_eq!(t.values[i as usize].to_bits(), c.to_bits());
        }
        let dp = [3.0, 5.0, 7.0];
        let other = [2, 0, 1, 1, 0, 2, 0];
        let full = coef[..].row_dot(0..7, &other, &dp);
        assert_eq!(t.row_dot(0..7, &other, &dp).to_bits(), full.to_bits());
        let many: Vec<Real> = (0..=u16::MAX as u32 + 1).map(Real::from).collect();
        assert!(CoefTable::of(&many).is_none());
        assert!(CoefTable::of(&many[..many.len() - 1]).is_some());
    }
}
