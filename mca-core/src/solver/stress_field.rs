//! The average stresses of the automata (formulation 5.1) as the rest of the code reads
//! them.
//!
//! Plastic scenes and scenes with switching need every automaton's stress inside a step
//! and gather it there. An elastic scene without switching does not: its step gathers
//! forces and torques only, and the stresses are gathered here when something asks for
//! them (an output frame, a series row, a checkpoint, a measurement), from the same pair
//! forces with the same operations, so they are the values the step would have stored.
//! Between frames the stresses then cost nothing, and such a solver stores none.

use super::gather::gather_one;
use super::Solver;
use crate::math::{Dim, Real};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use std::borrow::Cow;

/// Stresses (Pa) and pivots (Pa) of all automata.
pub(super) type StressState<'a, D> = (Cow<'a, [<D as Dim>::Sym]>, Cow<'a, [Real]>);

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Whether a step of this solver leaves the average stresses ungathered (elastic,
    /// no switching): they are gathered on demand.
    pub(super) const STRESS_ON_DEMAND: bool = !R::HAS_CORRECTION && !S::ACTIVE;

    /// The average stress of automaton `a` after the last step, Pa (`zz` is
    /// `sigma_zz` in 2D).
    pub fn stress_of(&self, a: usize) -> D::Sym {
        if self.stress_current {
            self.automata.stress[a]
        } else {
            self.gather_at(a).stress
        }
    }

    /// The average stresses of all automata (owned and ghost copies) after the last
    /// step, Pa: the stored ones, or gathered now (in parallel) when the step did not.
    pub fn stresses(&self) -> Cow<'_, [D::Sym]> {
        self.stress_state().0
    }

    /// The axial vectors of the skew parts of the average stresses (5.2) after the last
    /// step, Pa: gathered now (no step stores them), or as set by
    /// [`Solver::set_stresses`].
    pub fn skews(&self) -> Cow<'_, [D::AngVector]> {
        let a = &self.automata;
        if self.stress_current && a.skew.len() == a.len() {
            Cow::Borrowed(&a.skew[..])
        } else {
            Cow::Owned(self.gather_skews())
        }
    }

    /// The pivot mean stresses `p` after the last step, Pa.
    pub fn pivots(&self) -> Cow<'_, [Real]> {
        self.stress_state().1
    }

    /// Stresses and pivots together (one gather when they are not stored).
    pub(super) fn stress_state(&self) -> StressState<'_, D> {
        let a = &self.automata;
        if self.stress_current {
            return (Cow::Borrowed(&a.stress[..]), Cow::Borrowed(&a.pivot[..]));
        }
        let n = a.len();
        let (mut stress, mut pivot) = (vec![D::Sym::default(); n], vec![0.0; n]);
        self.gather_stress_into(&mut stress, &mut pivot);
        (Cow::Owned(stress), Cow::Owned(pivot))
    }

    /// Stores the average stresses, skew axial vectors and pivots (Pa) of the owned
    /// automata (the first `owned` entries of each slice) from an outside solution (the
    /// static solver's), whose forces the caller stores with them. They stand until the
    /// next step.
    pub fn set_stresses(&mut self, stress: &[D::Sym], skew: &[D::AngVector], pivot: &[Real]) {
        if !self.stress_current {
            // The ghost copies (and any automaton not given) keep their gathered values.
            let a = &mut self.automata;
            let n = a.len();
            a.stress.resize(n, D::Sym::default());
            a.pivot.resize(n, 0.0);
            self.gather_stress();
        }
        if self.automata.skew.len() != self.automata.len() {
            // The ghost copies (and any automaton not given) keep their gathered values.
            self.automata.skew = self.gather_skews();
        }
        let a = &mut self.automata;
        let n = a.owned.min(stress.len()).min(skew.len()).min(pivot.len());
        a.stress[..n].copy_from_slice(&stress[..n]);
        a.skew[..n].copy_from_slice(&skew[..n]);
        a.pivot[..n].copy_from_slice(&pivot[..n]);
        self.stress_current = true;
    }

    pub(super) fn gather_at(&self, a: usize) -> super::gather::Gathered<D> {
        let au = &self.automata;
        gather_one::<D, true, false, false>(
            a,
            au.volume[a],
            au.sigma_zz_of(a),
            self.config.mode,
            &self.pairs,
            &self.incidence,
            None,
        )
    }
}
