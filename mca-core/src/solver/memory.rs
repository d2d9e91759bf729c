//! Heap memory held by a solver, from the capacities of its arrays.

use super::Solver;
use crate::math::Dim;
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;

/// Bytes of a vector's allocation.
#[inline]
fn cap<T>(v: &Vec<T>) -> usize {
    v.capacity() * size_of::<T>()
}

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Heap bytes of all automaton and pair state, the incidence, boundary masks and
    /// scratch arrays (allocated capacities, not lengths), bytes.
    pub fn heap_bytes(&self) -> usize {
        let a = &self.automata;
        let p = &self.pairs;
        let automata = cap(&a.pos)
            + cap(&a.ref_pos)
            + cap(&a.vel)
            + cap(&a.angvel)
            + cap(&a.force)
            + cap(&a.torque)
            + cap(&a.inv_mass)
            + cap(&a.mass)
            + cap(&a.inertia)
            + cap(&a.volume)
            + cap(&a.material)
            + cap(&a.stress)
            + cap(&a.skew)
            + cap(&a.pivot)
            + cap(&a.dpivot)
            + cap(&a.sigma_zz)
            + cap(&a.return_factor)
            + cap(&a.state)
            + cap(&a.broken);
        let pairs = cap(&p.ij)
            + cap(&p.area)
            + cap(&p.q0)
            + cap(&p.lever)
            + cap(&p.dist0)
            + cap(&p.dist)
            + cap(&p.normal)
            + cap(&p.sigma)
            + cap(&p.tau)
            + cap(&p.couple)
            + cap(&p.compliance)
            + cap(&p.weight)
            + cap(&p.couple_stiffness)
            + cap(&p.state)
            + cap(&p.gap)
            + cap(&p.closed_steps)
            + cap(&p.dr)
            + cap(&p.dl)
            + cap(&p.dphi)
            + cap(&p.active);
        let incidence = cap(&self.incidence.offsets) + cap(&self.incidence.entries);
        let bcs: usize = self
            .velocity_bcs
            .iter()
            .map(|b| cap(&b.group))
            .chain(self.force_bcs.iter().map(|b| cap(&b.group)))
            .sum();
        let scratch = cap(&self.consts)
            + self.pivot_work.heap_bytes()
            + self.plastic_work.heap_bytes()
            + cap(&self.prescribed)
            + cap(&self.rotation_fixed)
            + cap(&self.external_force)
            + cap(&self.reactions)
            + cap(&self.switch_list)
            + cap(&self.switch_flags)
            + self.contacts.heap_bytes();
        automata + pairs + incidence + bcs + scratch
    }
}
