//! Step 8 by pairs: the internal forces and torques (formulation 7.1) and the average
//! stresses (5.1) computed once per pair and added to both its automata, instead of once
//! per side through the incidence.
//!
//! Each task owns a contiguous run of automata and walks, in pair order, every pair that
//! has an end among them, adding the pair to whichever of its ends it owns
//! ([`ScatterPlan`]). An automaton's incidence lists its pairs in pair order, so every
//! automaton sums the same terms in the same order as the gather through the incidence:
//! the results are the gather's bits, on any number of threads. A pair whose ends lie in
//! two tasks' runs is computed by both.

use super::gather::finish_stress;
use super::pair_class::PairConstants;
use super::par::DisjointSlice;
use super::prefetch;
use super::state::{zz_of, Incidence, Pairs};
use super::Solver;
use crate::math::{Dim, Real, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;
use std::ops::Range;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Internal forces and torques of every automaton, scattered from the pairs (the
    /// values of the gather through the incidence, `Solver::gather_forces`).
    pub(super) fn scatter_forces(&mut self) {
        self.scatter::<false, true>();
    }

    /// Internal forces and torques, average stresses and pivots of every automaton,
    /// scattered from the pairs (the values of `Solver::gather`).
    pub(super) fn scatter_all(&mut self) {
        self.scatter::<true, true>();
    }

    /// Average stresses and pivots of every automaton, scattered from the pairs (the
    /// values of `Solver::gather_stress`).
    pub(super) fn scatter_stress(&mut self) {
        self.scatter::<true, false>();
    }

    /// The scatter of the stresses (with `STRESS`) and of the forces (with `FORCES`),
    /// [`TASKS_PER_THREAD`] tasks per thread (one on a single thread), each over a
    /// contiguous run of blocks of automata.
    fn scatter<const STRESS: bool, const FORCES: bool>(&mut self) {
        let (p, inc) = (&self.pairs, &self.incidence);
        let uniform = p.uniform();
        let mode = self.config.mode;
        let au = &mut self.automata;
        let n = au.len();
        if n == 0 {
            return;
        }
        let threads = rayon::current_num_threads();
        let tasks = if threads > 1 {
            TASKS_PER_THREAD * threads
        } else {
            1
        }
        .clamp(1, n.div_ceil(BLOCK));
        if !self.scatter_plan.fits(inc, tasks) {
            self.scatter_plan = ScatterPlan::new(inc, &p.ij, tasks);
        }
        let plan = &self.scatter_plan;
        let per = plan.per;
        if STRESS {
            self.inv_volume.resize(n, 0.0);
        }
        let (volume, sigma_zz) = (&au.volume, &au.sigma_zz);
        let out = Targets {
            force: DisjointSlice::new(&mut au.force),
            torque: DisjointSlice::new(&mut au.torque),
            stress: DisjointSlice::new(&mut au.stress),
            pivot: DisjointSlice::new(&mut au.pivot),
            inv_volume: DisjointSlice::new(&mut self.inv_volume),
        };
        (0..n.div_ceil(per)).into_par_iter().for_each(|t| {
            let (lo, hi) = (t * per, n.min((t + 1) * per));
            // SAFETY: the tasks' ranges `lo..hi` are disjoint.
            let mut ends = unsafe { out.range::<STRESS, FORCES>(lo, hi) };
            if STRESS {
                for (l, iv) in ends.inv_volume.iter_mut().enumerate() {
                    *iv = 1.0 / volume[lo + l];
                }
            }
            let (incoming, rest) = (&plan.incoming[t], plan.rest[t].clone());
            let walk = incoming.iter().map(|&k| k as usize).chain(rest);
            scatter_range::<D, STRESS, FORCES>(p, uniform, lo, hi - lo, &mut ends, walk);
            if STRESS {
                for (l, (s, pivot)) in ends.stress.iter_mut().zip(&mut *ends.pivot).enumerate() {
                    *pivot = finish_stress::<D>(s, zz_of(sigma_zz, lo + l), mode);
                }
            }
        });
    }
}

/// The arrays a scatter writes, borrowed for one parallel pass.
struct Targets<'a, D: Dim> {
    force: DisjointSlice<'a, D::Vector>,
    torque: DisjointSlice<'a, D::AngVector>,
    stress: DisjointSlice<'a, D::Sym>,
    pivot: DisjointSlice<'a, Real>,
    inv_volume: DisjointSlice<'a, Real>,
}

/// The entries of the automata `lo..hi` in the arrays one scatter writes (empty for the
/// others).
struct Ends<'a, D: Dim> {
    force: &'a mut [D::Vector],
    torque: &'a mut [D::AngVector],
    stress: &'a mut [D::Sym],
    pivot: &'a mut [Real],
    inv_volume: &'a mut [Real],
}

impl<'a, D: Dim> Targets<'a, D> {
    /// The entries of the automata `lo..hi`: forces and torques with `FORCES`, stresses,
    /// pivots and inverse volumes with `STRESS`.
    ///
    /// # Safety
    /// Ranges taken during one pass must not overlap.
    unsafe fn range<const STRESS: bool, const FORCES: bool>(
        &self,
        lo: usize,
        hi: usize,
    ) -> Ends<'a, D> {
        /// `lo..hi` of `s` when `on`, else nothing.
        ///
        /// # Safety
        /// As [`DisjointSlice::range`].
        unsafe fn part<'a, T>(
            s: &DisjointSlice<'a, T>,
            on: bool,
            lo: usize,
            hi: usize,
        ) -> &'a mut [T] {
            // SAFETY: the caller's contract.
            if on {
                unsafe { s.range(lo, hi) }
            } else {
                &mut []
            }
        }
        // SAFETY: disjoint from the other ranges of the pass (the caller's contract).
        unsafe {
            Ends {
                force: part(&self.force, FORCES, lo, hi),
                torque: part(&self.torque, FORCES, lo, hi),
                stress: part(&self.stress, STRESS, lo, hi),
                pivot: part(&self.pivot, STRESS, lo, hi),
                inv_volume: part(&self.inv_volume, STRESS, lo, hi),
            }
        }
    }
}

/// Adds the pairs `walk` (which must hold all pairs of the automata `lo..lo + len`, in
/// increasing order) to those automata's `ends`, from zero.
fn scatter_range<D: Dim, const STRESS: bool, const FORCES: bool>(
    p: &Pairs<D>,
    uniform: Option<&PairConstants>,
    lo: usize,
    len: usize,
    ends: &mut Ends<'_, D>,
    walk: impl Iterator<Item = usize>,
) {
    ends.force.fill(D::Vector::zero());
    ends.torque.fill(D::AngVector::zero());
    ends.stress.fill(D::Sym::default());
    let cut = p.cut();
    let fetch = prefetch::worth_it(cut.ij.len());
    for k in walk {
        let k = cut.index(k);
        if fetch {
            // The `j` end of the pair `AHEAD_PAIRS` on: its sums are read and written
            // out of order (the `i` ends follow each other).
            if let Some(&[_, ja]) = cut.ij.get(k + prefetch::AHEAD_PAIRS) {
                let la = (ja as usize).wrapping_sub(lo);
                if FORCES {
                    prefetch::element(ends.force, la);
                    prefetch::element(ends.torque, la);
                }
                if STRESS {
                    prefetch::element(ends.stress, la);
                }
            }
        }
        let [i, j] = cut.ij[k];
        // Local indices; an end outside the range wraps to a large value.
        let (li, lj) = ((i as usize).wrapping_sub(lo), (j as usize).wrapping_sub(lo));
        let (own_i, own_j) = (li < len, lj < len);
        if !(own_i || own_j) {
            continue;
        }
        let pc = match uniform {
            Some(u) => u,
            None if !cut.active[k] => continue,
            None => cut.constants(k),
        };
        // The terms and their association are those of `gather::gather_one`.
        let n = cut.normal[k];
        let (sigma, tau) = (cut.sigma[k], cut.tau[k]);
        if STRESS {
            let dyad = D::sym_dyad(&n, &(n * sigma + tau));
            if own_i {
                ends.stress[li] += dyad * (pc.area * pc.q0[0] * ends.inv_volume[li]);
            }
            if own_j {
                ends.stress[lj] += dyad * (pc.area * pc.q0[1] * ends.inv_volume[lj]);
            }
        }
        if FORCES {
            let area = pc.area;
            let st = tau * area;
            let fk = n * (sigma * area) + st;
            if own_i {
                ends.force[li] += fk;
                ends.torque[li] += D::cross(&(n * cut.lever[k]), &st) + cut.couple[k];
            }
            if own_j {
                ends.force[lj] -= fk;
                ends.torque[lj] +=
                    D::cross(&(n * (cut.dist[k] - cut.lever[k])), &st) - cut.couple[k];
            }
        }
    }
}

/// Automata per block: a task's run of automata is a whole number of blocks.
pub(super) const BLOCK: usize = 2048;

/// Tasks per thread of a scatter on more than one thread. A single task per thread
/// waits for the slowest: on two threads of a shared machine four tasks each cut the
/// scatter's time by 9-15 % (1e5 and 1e6 automata, elastic 3D FCC; one thread runs a
/// single task). The tasks' extra walks of the pairs between them are a few percent.
const TASKS_PER_THREAD: usize = 4;

/// The pairs each task of the scatter walks, for one incidence and task count.
#[derive(Clone, Debug, Default)]
pub(super) struct ScatterPlan {
    /// The incidence (its [`Incidence::id`]) and the task count the plan is for; `None`
    /// for no plan.
    key: Option<(u64, usize)>,
    /// Automata per task (the last task takes the rest).
    per: usize,
    /// Per task: the pairs with an end among its automata that come before the first pair
    /// whose first end is among them, in pair order (the pairs coming in from the tasks
    /// before, however the automata are numbered).
    incoming: Vec<Vec<u32>>,
    /// Per task: the pair range from that first pair to the task's last pair, walked in
    /// full (pairs without an end among its automata are skipped there).
    rest: Vec<Range<usize>>,
}

impl ScatterPlan {
    /// Whether the plan is the one for `inc` and `tasks` tasks.
    pub(super) fn fits(&self, inc: &Incidence, tasks: usize) -> bool {
        self.key == Some((inc.id(), tasks))
    }

    /// The plan of `tasks` tasks over the automata of `inc`, whose pairs are `ij`.
    pub(super) fn new(inc: &Incidence, ij: &[[u32; 2]], tasks: usize) -> Self {
        let n = inc.offsets.len().saturating_sub(1);
        let blocks = n.div_ceil(BLOCK).max(1);
        let per = blocks.div_ceil(tasks.clamp(1, blocks)) * BLOCK;
        let (incoming, rest): (Vec<Vec<u32>>, Vec<Range<usize>>) = (0..n.div_ceil(per))
            .into_par_iter()
            .map(|t| {
                let (lo, hi) = (t * per, n.min((t + 1) * per));
                let pairs = || (lo..hi).flat_map(|a| inc.of(a).iter().map(|&e| (e >> 1) as usize));
                let first_own = pairs()
                    .filter(|&k| (lo..hi).contains(&(ij[k][0] as usize)))
                    .min();
                let last = pairs().max().map_or(0, |k| k + 1);
                let start = first_own.unwrap_or(last);
                let mut incoming: Vec<u32> =
                    pairs().filter(|&k| k < start).map(|k| k as u32).collect();
                incoming.sort_unstable();
                incoming.dedup();
                (incoming, start..last)
            })
            .unzip();
        ScatterPlan {
            key: Some((inc.id(), tasks)),
            per,
            incoming,
            rest,
        }
    }

    /// Heap bytes, bytes.
    pub(super) fn heap_bytes(&self) -> usize {
        let lists: usize = self.incoming.iter().map(|v| v.capacity() * 4).sum();
        lists
            + self.incoming.capacity() * size_of::<Vec<u32>>()
            + self.rest.capacity() * size_of::<Range<usize>>()
    }
}
