//! The [`SwitchingCriterion`] trait: when pairs break (linked to unlinked) or bond.

use crate::math::{Dim, Real};

/// What a criterion may look at for one pair, evaluated on the pre-switch state.
#[derive(Clone, Copy, Debug)]
pub struct PairView<'a, D: Dim> {
    /// Pair index.
    pub pair: usize,
    /// Automata of the pair (`i < j`).
    pub ij: [usize; 2],
    /// Material ids of the two automata.
    pub materials: [u16; 2],
    /// Normal specific force, Pa (tension positive).
    pub sigma: Real,
    /// Tangential specific force vector, Pa.
    pub tau: D::Vector,
    /// Unit normal from `i` to `j`.
    pub normal: D::Vector,
    /// Symmetrised average stress of `i` and of `j`, Pa.
    pub stress: [&'a D::Sym; 2],
    /// Equivalent plastic strain of the two automata.
    pub plastic_strain: [Real; 2],
    /// Current distance over the reference distance, minus one.
    pub stretch: Real,
    /// Consecutive steps the pair has been closed and compressed (unlinked pairs).
    pub closed_steps: u32,
}

/// Decides linked to unlinked (fracture) and unlinked to linked (bonding) transitions.
pub trait SwitchingCriterion<D: Dim>: Send + Sync {
    /// Whether the criterion can ever switch a pair; `false` compiles switching, contact
    /// search and unlinked-contact code away.
    const ACTIVE: bool = true;
    /// Whether [`SwitchingCriterion::bonds`] can return true.
    const CAN_BOND: bool = false;
    /// True when a linked pair breaks.
    fn breaks(&self, pair: &PairView<'_, D>) -> bool;
    /// True when a closed unlinked pair becomes linked.
    #[inline]
    fn bonds(&self, _pair: &PairView<'_, D>) -> bool {
        false
    }
}

/// The criterion of scenes without fracture: no pair ever switches.
#[derive(Clone, Copy, Debug, Default)]
pub struct Never;

impl<D: Dim> SwitchingCriterion<D> for Never {
    const ACTIVE: bool = false;
    #[inline]
    fn breaks(&self, _pair: &PairView<'_, D>) -> bool {
        false
    }
}
