//! Restricting fracture to some materials (grips, platens, tough inclusions).

use mca_core::math::Dim;
use mca_core::switching::{PairView, SwitchingCriterion};

/// Lets a pair break only when both its automata are of a breakable material; pairs
/// touching any other material never break. Bonding is left to `C`.
#[derive(Clone, Debug, PartialEq)]
pub struct Breakable<C> {
    /// The criterion of breakable pairs.
    pub inner: C,
    mask: Vec<bool>,
}

impl<C> Breakable<C> {
    /// `mask[m]` tells whether material `m` can break; materials beyond the mask can.
    pub fn new(inner: C, mask: Vec<bool>) -> Self {
        Breakable { inner, mask }
    }

    /// Whether material `m` can break.
    #[inline]
    pub fn breakable(&self, m: u16) -> bool {
        self.mask.get(m as usize).copied().unwrap_or(true)
    }
}

impl<D: Dim, C: SwitchingCriterion<D>> SwitchingCriterion<D> for Breakable<C> {
    const ACTIVE: bool = C::ACTIVE;
    const CAN_BOND: bool = C::CAN_BOND;
    #[inline]
    fn breaks(&self, pair: &PairView<'_, D>) -> bool {
        self.breakable(pair.materials[0])
            && self.breakable(pair.materials[1])
            && self.inner.breaks(pair)
    }
    #[inline]
    fn bonds(&self, pair: &PairView<'_, D>) -> bool {
        self.inner.bonds(pair)
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{uniaxial_y, view};
    use super::super::MaxNormalStress;
    use super::*;
    use mca_core::math::D2;

    #[test]
    fn unbreakable_materials_hold() {
        let c = Breakable::new(MaxNormalStress::new(1e6).unwrap(), vec![true, false]);
        let s = uniaxial_y::<D2>(2e6);
        let mut v = view::<D2>(&s, D2::vector(&[0.0, 1.0]));
        assert!(SwitchingCriterion::<D2>::breaks(&c, &v));
        v.materials = [0, 1];
        assert!(!SwitchingCriterion::<D2>::breaks(&c, &v));
        v.materials = [2, 0];
        assert!(SwitchingCriterion::<D2>::breaks(&c, &v));
    }
}
