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
use super::par::CHUNK;
use super::Solver;
use crate::math::{Dim, Real};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;
use std::borrow::Cow;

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
        if self.stress_current {
            Cow::Borrowed(&self.automata.stress[..])
        } else {
            Cow::Owned(self.gather_all(|g| g.stress))
        }
    }

    /// The axial vectors of the skew parts of the average stresses (5.2) after the last
    /// step, Pa.
    pub fn skews(&self) -> Cow<'_, [D::AngVector]> {
        if self.stress_current {
            Cow::Borrowed(&self.automata.skew[..])
        } else {
            Cow::Owned(self.gather_all(|g| g.skew))
        }
    }

    /// The pivot mean stresses `p` after the last step, Pa.
    pub fn pivots(&self) -> Cow<'_, [Real]> {
        if self.stress_current {
            Cow::Borrowed(&self.automata.pivot[..])
        } else {
            Cow::Owned(self.gather_all(|g| g.pivot))
        }
    }

    /// Stores the average stresses, skew axial vectors and pivots (Pa) of the owned
    /// automata (the first `owned` entries of each slice) from an outside solution (the
    /// static solver's), whose forces the caller stores with them.
    pub fn set_stresses(&mut self, stress: &[D::Sym], skew: &[D::AngVector], pivot: &[Real]) {
        if !self.stress_current {
            // The ghost copies (and any automaton not given) keep their gathered values.
            let (s, k, p) = (
                self.stresses().into_owned(),
                self.skews().into_owned(),
                self.pivots().into_owned(),
            );
            (
                self.automata.stress,
                self.automata.skew,
                self.automata.pivot,
            ) = (s, k, p);
        }
        let a = &mut self.automata;
        let n = a.owned.min(stress.len()).min(skew.len()).min(pivot.len());
        a.stress[..n].copy_from_slice(&stress[..n]);
        a.skew[..n].copy_from_slice(&skew[..n]);
        a.pivot[..n].copy_from_slice(&pivot[..n]);
        self.stress_current = true;
    }

    fn gather_at(&self, a: usize) -> super::gather::Gathered<D> {
        let au = &self.automata;
        gather_one::<D, true, false, false>(
            a,
            au.volume[a],
            au.sigma_zz[a],
            self.config.mode,
            &self.pairs,
            &self.incidence,
        )
    }

    fn gather_all<T: Send>(&self, pick: impl Fn(super::gather::Gathered<D>) -> T + Sync) -> Vec<T> {
        (0..self.automata.len())
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|a| pick(self.gather_at(a)))
            .collect()
    }
}
