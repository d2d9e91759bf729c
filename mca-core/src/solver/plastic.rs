//! Step 6: radial return per automaton and the pair-consistent plastic corrector
//! (formulation 6.1-6.3), which keeps one shared force per pair (Newton's third law).
//! Both passes run in parallel (over automata, then over pairs), each index written by
//! one task; the work is summed per fixed chunk, then over chunks in order.

use super::par::{ordered_sum, CHUNK};
use super::Solver;
use crate::math::{Dim, SymTensor, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Computes each automaton's return factor `M` from its trial stress and re-solves
    /// the series split of every pair touching a yielding automaton with the secant
    /// stiffnesses `2 G M` (6.3). Returns whether any automaton yielded (when none did,
    /// no pair changed and the trial stresses are final).
    pub(super) fn plastic_correction(&mut self) -> bool {
        let dt = self.config.dt;
        let zz = self.config.mode.has_virtual_zz();
        let any = {
            let au = &mut self.automata;
            let owned = au.owned;
            let response = &self.response;
            let (material, stress) = (&au.material, &au.stress);
            (
                au.return_factor[..owned].par_chunks_mut(CHUNK),
                au.state[..owned].par_chunks_mut(CHUNK),
                au.sigma_zz[..owned].par_chunks_mut(CHUNK),
            )
                .into_par_iter()
                .enumerate()
                .map(|(c, (rf, state, szz))| {
                    let base = c * CHUNK;
                    let mut any = false;
                    for l in 0..rf.len() {
                        let a = base + l;
                        let m = response.return_factor(material[a], &stress[a], &mut state[l], dt);
                        rf[l] = m;
                        if m < 1.0 {
                            any = true;
                            if zz {
                                let p3 = stress[a].mean();
                                szz[l] = p3 + m * (szz[l] - p3);
                            }
                        }
                    }
                    any
                })
                .reduce(|| false, |x, y| x || y)
        };
        if !any {
            return false;
        }
        let au = &self.automata;
        let consts = &self.consts;
        let p = &mut self.pairs;
        let (ij, active, q0, compliance, weight) =
            (&p.ij, &p.active, &p.q0, &p.compliance, &p.weight);
        let (dr_all, dl_all, dphi_all, normal, cs, area) = (
            &p.dr,
            &p.dl,
            &p.dphi,
            &p.normal,
            &p.couple_stiffness,
            &p.area,
        );
        let mut parts = std::mem::take(&mut self.chunk_sums);
        (
            p.sigma.par_chunks_mut(CHUNK),
            p.lever.par_chunks_mut(CHUNK),
            p.tau.par_chunks_mut(CHUNK),
            p.couple.par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .map(|(c, (sigma, lever, tau, couple))| {
                let base = c * CHUNK;
                let mut work = 0.0;
                for l in 0..sigma.len() {
                    let k = base + l;
                    if !active[k] {
                        continue;
                    }
                    let [i, j] = ij[k];
                    let (i, j) = (i as usize, j as usize);
                    let (mi, mj) = (au.return_factor[i], au.return_factor[j]);
                    if mi >= 1.0 && mj >= 1.0 {
                        continue;
                    }
                    let ci = &consts[au.material[i] as usize];
                    let cj = &consts[au.material[j] as usize];
                    let [qi, qj] = q0[k];
                    let c = compliance[k];
                    let w = weight[k];
                    let dr = dr_all[k];
                    // Undo the elastic update to recover the start-of-step values.
                    let dpi = ci.c * au.dpivot[i];
                    let dpj = cj.c * au.dpivot[j];
                    let s_el = sigma[l];
                    let ds_el = dr / c + w * dpi + (1.0 - w) * dpj;
                    let s_old = s_el - ds_el;
                    let lever_old = lever[l] - qi * (ds_el - dpi) / ci.two_g;
                    let (pi3, pj3) = (au.stress[i].mean(), au.stress[j].mean());
                    let ai = pi3 + mi * (s_old + dpi - pi3);
                    let aj = pj3 + mj * (s_old + dpj - pj3);
                    let (bi, bj) = (ci.two_g * mi, cj.two_g * mj);
                    let s_new = (dr + ai * qi / bi + aj * qj / bj) / (qi / bi + qj / bj);
                    let dl = dl_all[k];
                    let t_el = tau[l];
                    let t_old = t_el - dl * (1.0 / c);
                    let t_new = (dl + t_old * c) * (1.0 / (qi / bi + qj / bj));
                    let dphi = dphi_all[k];
                    let dm_el = {
                        let n = normal[k];
                        let twist = D::ang_from_axis(&n, D::ang_along(&dphi, &n));
                        let [kb, kt] = cs[k];
                        (dphi - twist) * kb + twist * kt
                    };
                    let m_el = couple[l];
                    let m_old = m_el - dm_el;
                    let m_new = m_old + dm_el * (0.5 * (mi + mj));
                    let xi = (s_new - ai) / bi;
                    lever[l] = lever_old + qi * xi;
                    work += area[k] * (0.5 * (s_new - s_el) * dr + (t_new - t_el).dot(&dl) * 0.5)
                        + (m_new - m_el).dot(&dphi) * 0.5;
                    sigma[l] = s_new;
                    tau[l] = t_new;
                    couple[l] = m_new;
                }
                work
            })
            .collect_into_vec(&mut parts);
        self.energy.pair_work += ordered_sum(&parts);
        self.chunk_sums = parts;
        true
    }
}
