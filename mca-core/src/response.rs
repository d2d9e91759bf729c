//! The [`ResponseFunction`] trait: the constitutive law of an automaton.
//!
//! The many-body elastic predictor (formulation 3-4) is the solver's: it needs only the
//! elastic constants of each material. A response function may add an automaton-level
//! correction of the average stress, the radial return of plasticity (formulation 6):
//! it returns the factor `M` that scales the deviator of the trial stress. Elastic models
//! set `HAS_CORRECTION = false` and `State = ()`, and the solver compiles the plastic pass
//! away.

use crate::material::IsotropicElastic;
use crate::math::{Dim, Real, SymTensor};
use core::fmt::Debug;

/// Constitutive law of the automata of a scene (one table of materials).
pub trait ResponseFunction<D: Dim>: Send + Sync {
    /// Per-automaton internal variables (`()` for elastic models).
    type State: Copy + Clone + Default + Debug + Send + Sync + 'static;
    /// Whether [`ResponseFunction::return_factor`] can return anything but 1.
    const HAS_CORRECTION: bool = false;

    /// Number of materials in the table.
    fn materials(&self) -> usize;
    /// Elastic constants of material `id`.
    fn elastic(&self, id: u16) -> &IsotropicElastic;
    /// Radial-return factor `M` in `(0, 1]` for the trial average stress of an automaton
    /// (3D tensor including `zz` in plane strain), updating its state (e.g. the
    /// equivalent plastic strain). The solver then scales the deviatoric part of the
    /// automaton's specific forces by `M` (formulation 6.2-6.3). `dt` is the step, s.
    #[inline]
    fn return_factor(
        &self,
        _id: u16,
        _trial: &D::Sym,
        _state: &mut Self::State,
        _dt: Real,
    ) -> Real {
        1.0
    }
    /// Whether [`ResponseFunction::plane_stress_return`] is implemented: plane-stress
    /// scenes refuse a model with a correction without it.
    const PLANE_STRESS: bool = false;
    /// The return of a trial average stress in plane stress (formulation 6.5), whose
    /// `sigma_zz = 0` a radial return of the 3D deviator would not keep: the returned
    /// in-plane stress as `p I + M (trial - p I)` (Pa, with `zz` staying 0), given as
    /// `(M, p)`, updating the state. The solver maps the automaton's specific forces
    /// with that factor about that pivot (formulation 6.2-6.3). The default is the
    /// radial return about the 3D mean; implement it together with
    /// [`ResponseFunction::PLANE_STRESS`].
    #[inline]
    fn plane_stress_return(
        &self,
        id: u16,
        trial: &D::Sym,
        state: &mut Self::State,
        dt: Real,
    ) -> (Real, Real) {
        (self.return_factor(id, trial, state, dt), trial.mean())
    }
    /// Equivalent plastic strain held in a state (0 for elastic models).
    #[inline]
    fn plastic_strain(_state: &Self::State) -> Real {
        0.0
    }
    /// Current yield stress (Pa) of material `id` in a state; `None` for elastic models.
    #[inline]
    fn yield_stress(&self, _id: u16, _state: &Self::State) -> Option<Real> {
        None
    }
}
