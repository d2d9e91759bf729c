//! Step 8: forces, torques (formulation 7.1) and average stresses (5.1) gathered per
//! automaton through the incidence, so each automaton writes only its own entries.

use super::Solver;
use crate::material::StressMode;
use crate::math::{Dim, Real, SymTensor, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Average stress of automaton `a` from the current pair forces: the symmetric part,
    /// the axial vector of the skew part, and the pivot.
    #[inline]
    fn automaton_stress(&self, a: usize) -> (D::Sym, D::AngVector, Real) {
        let au = &self.automata;
        let p = &self.pairs;
        let mut s = D::Sym::default();
        let mut skew = D::AngVector::zero();
        let inv = 1.0 / au.volume[a];
        for &e in self.incidence.of(a) {
            let k = (e >> 1) as usize;
            if !p.active[k] {
                continue;
            }
            let side = (e & 1) as usize;
            let n = p.normal[k];
            let f = n * p.sigma[k] + p.tau[k];
            let wgt = p.area[k] * p.q0[k][side] * inv;
            s += D::sym_dyad(&n, &f) * wgt;
            skew -= D::cross(&n, &f) * (0.5 * wgt);
        }
        if self.config.mode.has_virtual_zz() {
            s.set_zz(au.sigma_zz[a]);
        }
        let pivot = match self.config.mode {
            StressMode::PlaneStress => 0.5 * s.kinematic_trace(),
            _ => s.trace() / 3.0,
        };
        (s, skew, pivot)
    }

    /// Average stresses and pivots only (the trial state of the plastic pass).
    pub(super) fn gather_stress(&mut self) {
        for a in 0..self.automata.len() {
            let (s, skew, pivot) = self.automaton_stress(a);
            let au = &mut self.automata;
            au.stress[a] = s;
            au.skew[a] = skew;
            au.pivot[a] = pivot;
        }
    }

    /// Internal forces and torques, average stresses and pivots of every automaton.
    pub(super) fn gather(&mut self) {
        for a in 0..self.automata.len() {
            let (s, skew, pivot) = self.automaton_stress(a);
            let p = &self.pairs;
            let mut f = D::Vector::zero();
            let mut t = D::AngVector::zero();
            for &e in self.incidence.of(a) {
                let k = (e >> 1) as usize;
                if !p.active[k] {
                    continue;
                }
                let n = p.normal[k];
                let st = p.tau[k] * p.area[k];
                let fk = n * (p.sigma[k] * p.area[k]) + st;
                if e & 1 == 0 {
                    f += fk;
                    t += D::cross(&(n * p.lever[k]), &st) + p.couple[k];
                } else {
                    f -= fk;
                    t += D::cross(&(n * (p.dist[k] - p.lever[k])), &st) - p.couple[k];
                }
            }
            let au = &mut self.automata;
            au.force[a] = f;
            au.torque[a] = t;
            au.stress[a] = s;
            au.skew[a] = skew;
            au.pivot[a] = pivot;
        }
    }
}
