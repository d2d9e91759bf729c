//! Step 7 (switching): linked to unlinked (fracture) and unlinked to linked (bonding)
//! transitions decided by the scene's [`SwitchingCriterion`] (formulation 8.2, 8.3).
//!
//! Every pair is evaluated on the same pre-switch state (the average stresses are
//! gathered from the forces after the plastic corrector and the contact law), then the
//! switches are applied, so results do not depend on the pair order. A pair switches at
//! most once per step.

use super::contact::friction_cap;
use super::par::CHUNK;
use super::state::pair_state;
use super::Solver;
use crate::math::{Dim, Real, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::{PairView, SwitchingCriterion};
use rayon::prelude::*;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// The criterion's view of pair `k` on the current state.
    pub fn pair_view(&self, k: usize) -> PairView<'_, D> {
        let p = &self.pairs;
        let a = &self.automata;
        let [i, j] = p.ij[k];
        let (i, j) = (i as usize, j as usize);
        PairView {
            pair: k,
            ij: [i, j],
            materials: [a.material[i], a.material[j]],
            sigma: p.sigma[k],
            tau: p.tau[k],
            normal: p.normal[k],
            stress: [&a.stress[i], &a.stress[j]],
            plastic_strain: [
                R::plastic_strain(&a.state[i]),
                R::plastic_strain(&a.state[j]),
            ],
            stretch: p.dist[k] / p.dist0[k] - 1.0,
            closed_steps: p.closed_steps[k],
        }
    }

    /// Whether pair `k` switches this step: a linked pair that the criterion breaks, or
    /// a closed, compressed unlinked pair that it bonds.
    fn switches(&self, k: usize) -> bool {
        if self.pairs.state[k] == pair_state::LINKED {
            self.criterion.breaks(&self.pair_view(k))
        } else {
            S::CAN_BOND
                && self.pairs.active[k]
                && self.pairs.sigma[k] < 0.0
                && self.criterion.bonds(&self.pair_view(k))
        }
    }

    /// Number of pairs broken so far and not bonded again (half the sum of the
    /// per-automaton counts `automata.broken`).
    pub fn broken_pairs(&self) -> u64 {
        self.automata.broken.iter().map(|&b| b as u64).sum::<u64>() / 2
    }

    /// Evaluates the criterion on every pair and applies the switches.
    ///
    /// A breaking pair in tension (`sigma > 0`) loses its forces and opens with the gap
    /// `sigma C` (its elastic stretch, as the contact law 9.1 opens a tensile trial); a
    /// breaking pair in compression keeps `sigma` and has its shear capped by friction.
    /// Couples are always dropped. The released elastic energy
    /// `S C (sigma^2 + |tau|^2) / 2 + |m_b|^2 / 2 k_b + |m_t|^2 / 2 k_t` (of the parts
    /// removed) moves from the pair work to the fracture account; the pair work of the
    /// step is re-booked with the post-switch forces (mid-point rule, as velocity
    /// Verlet applies them in the second half kick). A bonding pair keeps
    /// its forces (continuity) and resumes the linked law.
    pub(super) fn switch_pairs(&mut self) {
        self.gather_stress();
        // The decisions in parallel (each pair reads the shared pre-switch state and
        // writes its own flag), then the list in pair order.
        let mut flags = std::mem::take(&mut self.switch_flags);
        flags.resize(self.pairs.len(), false);
        {
            let this = &*self;
            flags
                .par_chunks_mut(CHUNK)
                .enumerate()
                .for_each(|(c, chunk)| {
                    for (o, flag) in chunk.iter_mut().enumerate() {
                        *flag = this.switches(c * CHUNK + o);
                    }
                });
        }
        let mut list = std::mem::take(&mut self.switch_list);
        list.clear();
        list.extend(
            flags
                .iter()
                .enumerate()
                .filter(|(_, &f)| f)
                .map(|(k, _)| k as u32),
        );
        self.switch_flags = flags;
        let fr = self.config.friction;
        let mut released: Real = 0.0;
        let mut work: Real = 0.0;
        for &k in &list {
            let k = k as usize;
            let p = &mut self.pairs;
            let [i, j] = p.ij[k];
            let (i, j) = (i as usize, j as usize);
            // Only packing pairs count as broken; new contacts (formulation 9.2) that
            // bond and break again do not.
            let counted = k < self.contacts.lattice_pairs;
            if p.state[k] != pair_state::LINKED {
                p.state[k] = pair_state::LINKED;
                p.closed_steps[k] = 0;
                if counted {
                    let b = &mut self.automata.broken;
                    b[i] = b[i].saturating_sub(1);
                    b[j] = b[j].saturating_sub(1);
                }
                continue;
            }
            let pc = *p.constants(k);
            let (area, c) = (pc.area, pc.compliance);
            let n = p.normal[k];
            let m = p.couple[k];
            let twist = D::ang_from_axis(&n, D::ang_along(&m, &n));
            let bend = m - twist;
            let [kb, kt] = pc.couple_stiffness;
            if kb > 0.0 {
                released += 0.5 * bend.norm_squared() / kb;
            }
            if kt > 0.0 {
                released += 0.5 * twist.norm_squared() / kt;
            }
            p.couple[k] = D::AngVector::zero();
            work -= 0.5 * m.dot(&p.dphi[k]);
            let (s, t) = (p.sigma[k], p.tau[k]);
            let (dr, dl) = (p.dr[k], p.dl[k]);
            if s > 0.0 {
                released += 0.5 * area * c * (s * s + t.norm_squared());
                work -= 0.5 * area * (s * dr + t.dot(&dl));
                p.sigma[k] = 0.0;
                p.tau[k] = D::Vector::zero();
                p.gap[k] = s * c;
                p.active[k] = false;
                p.state[k] = pair_state::UNLINKED;
            } else {
                let (t_new, slips) = friction_cap(t, s, false, &fr);
                released += 0.5 * area * c * (t.norm_squared() - t_new.norm_squared());
                work += 0.5 * area * (t_new - t).dot(&dl);
                p.tau[k] = t_new;
                p.gap[k] = 0.0;
                p.state[k] = if slips {
                    pair_state::SLIDING
                } else {
                    pair_state::UNLINKED
                };
            }
            p.closed_steps[k] = 0;
            if counted {
                self.automata.broken[i] += 1;
                self.automata.broken[j] += 1;
            }
        }
        self.energy.pair_work += work - released;
        self.energy.fracture += released;
        self.switch_list = list;
    }
}
