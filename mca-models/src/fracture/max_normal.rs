//! Maximum normal stress criterion (tension cut-off).

use super::{pair_stress, positive};
use mca_core::error::Result;
use mca_core::math::{Dim, Real};
use mca_core::switching::{PairView, SwitchingCriterion};

/// Breaks a linked pair when the largest principal value of the pair stress tensor
/// reaches the tensile strength: `sigma_1(Sigma_ij) >= sigma_t`. Uniaxial tensile
/// strength `sigma_t`; never breaks in compression.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaxNormalStress {
    strength: Real,
}

impl MaxNormalStress {
    /// Tensile strength `sigma_t > 0`, Pa.
    pub fn new(strength: Real) -> Result<Self> {
        Ok(MaxNormalStress {
            strength: positive("tensile strength", strength)?,
        })
    }

    /// Uniaxial tensile strength, Pa.
    pub fn tensile_strength(&self) -> Real {
        self.strength
    }
}

impl<D: Dim> SwitchingCriterion<D> for MaxNormalStress {
    #[inline]
    fn breaks(&self, pair: &PairView<'_, D>) -> bool {
        let s = pair_stress(pair);
        // sigma_1 <= p + sqrt(2/3 s:s) for the deviator s, with equality in uniaxial
        // tension: below the strength by more than round-off, the eigenvalues are not
        // needed.
        let d = s.deviator();
        let bound = s.mean() + (2.0 / 3.0 * d.ddot(&d)).sqrt();
        if bound < self.strength * (1.0 - 1e-12) {
            return false;
        }
        s.principal()[0] >= self.strength
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{threshold, uniaxial_y, view};
    use super::*;
    use mca_core::math::{Sym3, SymTensor, D2, D3};

    #[test]
    fn uniaxial_tension_fails_at_the_strength_and_compression_never() {
        let c = MaxNormalStress::new(50e6).unwrap();
        let n = D3::vector(&[0.6, 0.8, 0.0]);
        let t = threshold(1e9, |m| {
            let s = uniaxial_y::<D3>(m);
            SwitchingCriterion::<D3>::breaks(&c, &view::<D3>(&s, n))
        })
        .unwrap();
        assert!((t - 50e6).abs() <= 1e-9 * 50e6, "{t}");
        let s = uniaxial_y::<D2>(-1e12);
        let v = view::<D2>(&s, D2::vector(&[0.0, 1.0]));
        assert!(!SwitchingCriterion::<D2>::breaks(&c, &v));
        // Hydrostatic tension: sigma_1 = p.
        let s = Sym3::isotropic(50.0001e6);
        assert!(SwitchingCriterion::<D3>::breaks(&c, &view::<D3>(&s, n)));
        assert!(MaxNormalStress::new(-1.0).is_err());
        assert!(MaxNormalStress::new(Real::NAN).is_err());
    }

    proptest::proptest! {
        /// The shortcut never changes a decision: on random pair stresses the criterion
        /// agrees with the largest eigenvalue against the strength.
        #[test]
        fn shortcut_agrees_with_the_eigenvalues(
            c in proptest::array::uniform6(-100e6..100e6f64),
            strength in 1e6..80e6f64,
        ) {
            let crit = MaxNormalStress::new(strength).unwrap();
            let s = Sym3 { c };
            let n = D3::vector(&[0.0, 1.0, 0.0]);
            let breaks = SwitchingCriterion::<D3>::breaks(&crit, &view::<D3>(&s, n));
            proptest::prop_assert_eq!(breaks, s.principal()[0] >= strength);
        }
    }
}
