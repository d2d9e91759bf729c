//! Re-bonding of closed unlinked pairs (formulation 8.3): a compressive contact stress
//! held for a number of steps welds the pair.

use super::positive;
use mca_core::error::Result;
use mca_core::math::{Dim, Real};
use mca_core::switching::{PairView, SwitchingCriterion};

/// Adds bonding to a fracture criterion `C`: a closed unlinked pair becomes linked
/// again when its normal specific force is at least `stress` in compression
/// (`-sigma_p >= sigma_bond`) and it has been closed and compressed for at least
/// `steps` consecutive steps. Breaking is decided by `C`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bonding<C> {
    /// The fracture criterion.
    pub fracture: C,
    stress: Real,
    steps: u32,
}

impl<C> Bonding<C> {
    /// Bonding stress `sigma_bond > 0` (Pa, compression) held for `steps >= 1` steps.
    pub fn new(fracture: C, stress: Real, steps: u32) -> Result<Self> {
        let stress = positive("bonding stress", stress)?;
        if steps == 0 {
            return Err(super::invalid("bonding steps", "must be >= 1".into()));
        }
        Ok(Bonding {
            fracture,
            stress,
            steps,
        })
    }
}

impl<D: Dim, C: SwitchingCriterion<D>> SwitchingCriterion<D> for Bonding<C> {
    const CAN_BOND: bool = true;
    #[inline]
    fn breaks(&self, pair: &PairView<'_, D>) -> bool {
        self.fracture.breaks(pair)
    }
    #[inline]
    fn bonds(&self, pair: &PairView<'_, D>) -> bool {
        -pair.sigma >= self.stress && pair.closed_steps >= self.steps
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{uniaxial_y, view};
    use super::super::MaxNormalStress;
    use super::*;
    use mca_core::math::D2;

    #[test]
    fn bonds_only_when_compressed_enough_for_long_enough() {
        let c = Bonding::new(MaxNormalStress::new(1e6).unwrap(), 5e6, 10).unwrap();
        let s = uniaxial_y::<D2>(-6e6);
        let mut v = view::<D2>(&s, D2::vector(&[0.0, 1.0]));
        assert_eq!(v.sigma, -6e6);
        v.closed_steps = 9;
        assert!(!SwitchingCriterion::<D2>::bonds(&c, &v));
        v.closed_steps = 10;
        assert!(SwitchingCriterion::<D2>::bonds(&c, &v));
        v.sigma = -4.9e6;
        assert!(!SwitchingCriterion::<D2>::bonds(&c, &v));
        assert!(Bonding::new(c.fracture, 5e6, 0).is_err());
        assert!(Bonding::new(c.fracture, -5e6, 3).is_err());
    }
}
