//! Step 5 (second half): the elastic pair update with the solved pivot increments
//! (formulation 3.4, 3.5, 7.2), the lever-arm split and the pair work.

use super::Solver;
use crate::math::{Dim, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Updates the normal and shear specific forces and the couples of every pair that
    /// transmits force, the lever arms, `sigma_zz` of plane strain, and the pair work.
    pub(super) fn update_pairs(&mut self) {
        let au = &mut self.automata;
        let p = &mut self.pairs;
        let mut work = 0.0;
        for k in 0..p.ij.len() {
            if !p.active[k] {
                continue;
            }
            let [i, j] = p.ij[k];
            let (i, j) = (i as usize, j as usize);
            let ci = &self.consts[au.material[i] as usize];
            let cj = &self.consts[au.material[j] as usize];
            let w = p.weight[k];
            let c = p.compliance[k];
            let dr = p.dr[k];
            let pi = ci.c * au.dpivot[i];
            let ds = dr / c + w * pi + (1.0 - w) * cj.c * au.dpivot[j];
            let s_old = p.sigma[k];
            let s_new = s_old + ds;
            p.sigma[k] = s_new;
            p.lever[k] += p.q0[k][0] * (ds - pi) / ci.two_g;
            let t_old = p.tau[k];
            let t_new = t_old + p.dl[k] * (1.0 / c);
            p.tau[k] = t_new;
            let n = p.normal[k];
            let dphi = p.dphi[k];
            let twist = D::ang_from_axis(&n, D::ang_along(&dphi, &n));
            let [kb, kt] = p.couple_stiffness[k];
            let m_old = p.couple[k];
            let m_new = m_old + (dphi - twist) * kb + twist * kt;
            p.couple[k] = m_new;
            work += p.area[k] * (0.5 * (s_old + s_new) * dr + (t_old + t_new).dot(&p.dl[k]) * 0.5)
                + (m_old + m_new).dot(&dphi) * 0.5;
        }
        self.energy.pair_work += work;
        if self.config.mode.has_virtual_zz() {
            for a in 0..au.len() {
                au.sigma_zz[a] += self.consts[au.material[a] as usize].c * au.dpivot[a];
            }
        }
    }
}
