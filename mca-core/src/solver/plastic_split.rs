//! The pair-consistent plastic corrector (formulation 6.3): each pair touching a
//! yielding automaton is re-split from its start-of-step values with the secant side
//! stiffnesses `2 G M` and the side laws `a_k + b_k x_k`,
//! `a_k = p_3k + M_k (sigma_p^n + c_k Delta p_k - p_3k)`, `b_k = 2 G_k M_k`, so both
//! sides carry one shared force (Newton's third law). The start-of-step normal force and
//! lever arm are recovered from the elastic update the first time a pair is re-split in
//! a step and kept for the further passes of the consistent return
//! ([`super::plastic`]), with the factors of the last re-split on the shear and the
//! couple increment, which the next pass rescales, in a list of the pairs re-split in
//! the step (so a specimen pays for the pairs near yielding automata only, 40 bytes
//! each). Runs in parallel over pairs; each fixed chunk of pairs keeps the
//! list of its own pairs, and the work is summed per chunk, then over chunks in order,
//! so nothing depends on the thread count.

use super::par::{ordered_sum, CHUNK};
use super::plastic::{StartValues, NO_START};
use super::update::{couple_increment, normal_increment};
use super::Solver;
use crate::math::{Dim, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Re-splits every force-transmitting pair with a side of `M < 1`, or re-split
    /// before in this step (it has start-of-step values, so an automaton that stops
    /// yielding gets its elastic split back), with the current factors `M` and side
    /// pivots `p_3`; adds the change of the pair work.
    pub(super) fn resplit_pairs(&mut self) {
        let dt = self.config.dt;
        let au = &self.automata;
        let consts = &self.consts;
        let rf = &au.return_factor;
        let w = &mut self.plastic_work;
        let p = &mut self.pairs;
        let (ij, active, class, rows) = (&p.ij, &p.active, &p.class, p.classes.rows());
        let pivot3 = &w.pivot3;
        let (dr_all, tau_dl, normal) = (&p.dr, &p.tau_dl, &p.normal);
        let mut parts = std::mem::take(&mut self.chunk_sums);
        (
            p.sigma.par_chunks_mut(CHUNK),
            p.lever.par_chunks_mut(CHUNK),
            p.tau.par_chunks_mut(CHUNK),
            p.couple.par_chunks_mut(CHUNK),
            w.slot.par_chunks_mut(CHUNK),
            w.starts.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .map(|(chunk, (sigma, lever, tau, couple, slot, starts))| {
                let base = chunk * CHUNK;
                let mut work = 0.0;
                for l in 0..sigma.len() {
                    let k = base + l;
                    if !active[k] {
                        continue;
                    }
                    let [i, j] = ij[k];
                    let (i, j) = (i as usize, j as usize);
                    let (mi, mj) = (rf[i], rf[j]);
                    if mi >= 1.0 && mj >= 1.0 && slot[l] == NO_START {
                        continue;
                    }
                    let ci = &consts[au.material[i] as usize];
                    let cj = &consts[au.material[j] as usize];
                    let pc = &rows[class[k] as usize];
                    let [qi, qj] = pc.q0;
                    let dpi = ci.c * au.dpivot[i];
                    let dpj = cj.c * au.dpivot[j];
                    let dr = dr_all[k];
                    // The kinematics' rotation increment: the spins are unchanged until
                    // the second half kick.
                    let dphi = (au.angvel[j] - au.angvel[i]) * dt;
                    let dm_el = couple_increment::<D>(&normal[k], &dphi, pc.couple_stiffness);
                    let sv = if slot[l] == NO_START {
                        // First re-split of the step: the values are still the elastic
                        // update's; undo it to recover the start-of-step values.
                        let (c, w) = (pc.compliance, pc.weight);
                        let ds_el = normal_increment(dr, c, w, dpi, dpj);
                        let sv = StartValues {
                            start: [sigma[l] - ds_el, lever[l] - qi * (ds_el - dpi) / ci.two_g],
                            shear_factor: 1.0,
                            couple_factor: 1.0,
                            pair: k as u32,
                        };
                        if starts.len() == starts.capacity() {
                            // Geometric growth (few reallocations while the plastic zone
                            // grows), never beyond one entry per pair of the chunk.
                            let want = (2 * starts.len()).max(16).min(sigma.len());
                            starts.reserve_exact(want - starts.len());
                        }
                        slot[l] = starts.len() as u32;
                        starts.push(sv);
                        sv
                    } else {
                        starts[slot[l] as usize]
                    };
                    let [s_old, lever_old] = sv.start;
                    let (pi3, pj3) = (pivot3[i], pivot3[j]);
                    let ai = pi3 + mi * (s_old + dpi - pi3);
                    let aj = pj3 + mj * (s_old + dpj - pj3);
                    let (bi, bj) = (ci.two_g * mi, cj.two_g * mj);
                    let soft = qi / bi + qj / bj;
                    let s_new = (dr + ai * qi / bi + aj * qj / bj) / soft;
                    // The shear is the elastic update's, rescaled from the compliance
                    // `C` to the secant `soft`: `(dl + tau_0 C) / soft`; its work changes
                    // with the factor, along the sliding increment. The couple
                    // increment is the elastic one times the mean factor `M`. Both
                    // rescale the last re-split's values (`M > 0`, so `soft` is finite).
                    let shear_factor = pc.compliance / soft;
                    let couple_factor = 0.5 * (mi + mj);
                    let t_new = tau[l] * (shear_factor / sv.shear_factor);
                    let m_new = couple[l] + dm_el * (couple_factor - sv.couple_factor);
                    let kept = &mut starts[slot[l] as usize];
                    (kept.shear_factor, kept.couple_factor) = (shear_factor, couple_factor);
                    lever[l] = lever_old + qi * (s_new - ai) / bi;
                    work += pc.area
                        * (0.5 * (s_new - sigma[l]) * dr
                            + (shear_factor - sv.shear_factor) * tau_dl[k] * 0.5)
                        + (m_new - couple[l]).dot(&dphi) * 0.5;
                    sigma[l] = s_new;
                    tau[l] = t_new;
                    couple[l] = m_new;
                }
                work
            })
            .collect_into_vec(&mut parts);
        self.energy.pair_work += ordered_sum(&parts);
        self.chunk_sums = parts;
    }
}
