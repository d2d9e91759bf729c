//! Step 6: radial return per automaton and the pair-consistent plastic corrector
//! (formulation 6.1-6.3), which keeps one shared force per pair (Newton's third law).

use super::Solver;
use crate::math::{Dim, Real, SymTensor};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Computes each automaton's return factor `M` from its trial stress and re-solves
    /// the series split of every pair touching a yielding automaton with the secant
    /// stiffnesses `2 G M` (6.3).
    pub(super) fn plastic_correction(&mut self) {
        let dt = self.config.dt;
        let mut any = false;
        {
            let au = &mut self.automata;
            for a in 0..au.owned {
                let m = self.response.return_factor(
                    au.material[a],
                    &au.stress[a],
                    &mut au.state[a],
                    dt,
                );
                au.return_factor[a] = m;
                if m < 1.0 {
                    any = true;
                    if self.config.mode.has_virtual_zz() {
                        let p3 = au.stress[a].mean();
                        au.sigma_zz[a] = p3 + m * (au.sigma_zz[a] - p3);
                    }
                }
            }
        }
        if !any {
            return;
        }
        let au = &self.automata;
        let p = &mut self.pairs;
        let mut work = 0.0;
        for k in 0..p.ij.len() {
            if !p.active[k] {
                continue;
            }
            let [i, j] = p.ij[k];
            let (i, j) = (i as usize, j as usize);
            let (mi, mj) = (au.return_factor[i], au.return_factor[j]);
            if mi >= 1.0 && mj >= 1.0 {
                continue;
            }
            let ci = &self.consts[au.material[i] as usize];
            let cj = &self.consts[au.material[j] as usize];
            let [qi, qj] = p.q0[k];
            let c = p.compliance[k];
            let w = p.weight[k];
            let dr = p.dr[k];
            // Undo the elastic update to recover the start-of-step values.
            let dpi = ci.c * au.dpivot[i];
            let dpj = cj.c * au.dpivot[j];
            let s_el = p.sigma[k];
            let ds_el = dr / c + w * dpi + (1.0 - w) * dpj;
            let s_old = s_el - ds_el;
            let lever_old = p.lever[k] - qi * (ds_el - dpi) / ci.two_g;
            let (pi3, pj3) = (au.stress[i].mean(), au.stress[j].mean());
            let ai = pi3 + mi * (s_old + dpi - pi3);
            let aj = pj3 + mj * (s_old + dpj - pj3);
            let (bi, bj) = (ci.two_g * mi, cj.two_g * mj);
            let s_new = (dr + ai * qi / bi + aj * qj / bj) / (qi / bi + qj / bj);
            let t_el = p.tau[k];
            let t_old = t_el - p.dl[k] * (1.0 / c);
            let t_new = (p.dl[k] + t_old * c) * (1.0 / (qi / bi + qj / bj));
            let dm_el = {
                let n = p.normal[k];
                let dphi = p.dphi[k];
                let twist = D::ang_from_axis(&n, D::ang_along(&dphi, &n));
                let [kb, kt] = p.couple_stiffness[k];
                (dphi - twist) * kb + twist * kt
            };
            let m_old = p.couple[k] - dm_el;
            let m_new = m_old + dm_el * (0.5 * (mi + mj));
            let xi = (s_new - ai) / bi;
            p.lever[k] = lever_old + qi * xi;
            work += p.area[k]
                * (0.5 * (s_new - s_el) * dr
                    + crate::math::VectorSpace::dot(&(t_new - t_el), &p.dl[k]) * 0.5)
                + crate::math::VectorSpace::dot(&(m_new - p.couple[k]), &p.dphi[k]) * 0.5;
            p.sigma[k] = s_new;
            p.tau[k] = t_new;
            p.couple[k] = m_new;
        }
        self.energy.pair_work += work;
        let _: Real = work;
    }
}
