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
        self.heap_parts().iter().map(|(_, b)| b).sum()
    }

    /// [`Solver::heap_bytes`] by array: `(name, bytes)`, automaton arrays first
    /// (`automata.*`), then pair arrays (`pairs.*`), the incidence and the scratch.
    pub fn heap_parts(&self) -> Vec<(&'static str, usize)> {
        let a = &self.automata;
        let p = &self.pairs;
        let bcs: usize = self
            .velocity_bcs
            .iter()
            .map(|b| cap(&b.group))
            .chain(self.force_bcs.iter().map(|b| cap(&b.group)))
            .sum();
        vec![
            ("automata.pos", cap(&a.pos)),
            ("automata.ref_pos", cap(&a.ref_pos)),
            ("automata.vel", cap(&a.vel)),
            ("automata.angvel", cap(&a.angvel)),
            ("automata.force", cap(&a.force)),
            ("automata.torque", cap(&a.torque)),
            ("automata.inv_mass", cap(&a.inv_mass)),
            ("automata.mass", cap(&a.mass)),
            ("automata.inertia", cap(&a.inertia)),
            ("automata.volume", cap(&a.volume)),
            ("automata.material", cap(&a.material)),
            ("automata.stress", cap(&a.stress)),
            ("automata.skew", cap(&a.skew)),
            ("automata.pivot", cap(&a.pivot)),
            ("automata.dpivot", cap(&a.dpivot)),
            ("automata.sigma_zz", cap(&a.sigma_zz)),
            ("automata.return_factor", cap(&a.return_factor)),
            ("automata.state", cap(&a.state)),
            ("automata.broken", cap(&a.broken)),
            ("pairs.ij", cap(&p.ij)),
            ("pairs.class", cap(&p.class)),
            ("pairs.classes", p.classes.heap_bytes()),
            ("pairs.lever", cap(&p.lever)),
            ("pairs.dist0", cap(&p.dist0)),
            ("pairs.dist", cap(&p.dist)),
            ("pairs.normal", cap(&p.normal)),
            ("pairs.sigma", cap(&p.sigma)),
            ("pairs.tau", cap(&p.tau)),
            ("pairs.couple", cap(&p.couple)),
            ("pairs.state", cap(&p.state)),
            ("pairs.gap", cap(&p.gap)),
            ("pairs.closed_steps", cap(&p.closed_steps)),
            ("pairs.dr", cap(&p.dr)),
            ("pairs.dl", cap(&p.dl)),
            ("pairs.tau_dl", cap(&p.tau_dl)),
            ("pairs.dphi", cap(&p.dphi)),
            ("pairs.active", cap(&p.active)),
            (
                "incidence",
                cap(&self.incidence.offsets) + cap(&self.incidence.entries),
            ),
            ("boundary groups", bcs),
            ("split constants", cap(&self.consts)),
            ("pivot scratch", self.pivot_work.heap_bytes()),
            ("plastic scratch", self.plastic_work.heap_bytes()),
            (
                "scatter scratch",
                cap(&self.inv_volume) + self.scatter_plan.heap_bytes(),
            ),
            (
                "boundary masks",
                cap(&self.prescribed) + cap(&self.rotation_fixed) + cap(&self.external_force),
            ),
            ("reactions", cap(&self.reactions)),
            (
                "switching scratch",
                cap(&self.switch_list) + cap(&self.switch_flags),
            ),
            ("contact search", self.contacts.heap_bytes()),
        ]
    }
}
