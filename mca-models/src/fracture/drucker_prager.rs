//! Drucker-Prager fracture criterion on the pair stress tensor (formulation 8.2, F1).

use super::{invalid, pair_stress, positive};
use mca_core::error::Result;
use mca_core::math::{Dim, Real};
use mca_core::switching::{PairView, SwitchingCriterion};

/// Breaks a linked pair when
/// `sigma_eq = (alpha + 1)/2 sigma_int + 3 (alpha - 1)/2 p >= sigma_c`
/// on the pair stress tensor, with `sigma_int` the von Mises intensity, `p` the 3D mean
/// stress (tension positive) and `alpha = sigma_c / sigma_t >= 1`. Equivalent to
/// `sqrt(J2) + alpha_DP I1 >= k` with `alpha_DP = (alpha - 1) / (sqrt 3 (alpha + 1))`,
/// `k = 2 sigma_c / (sqrt 3 (alpha + 1))`. Uniaxial strengths: `sigma_c` in
/// compression, `sigma_c / alpha` in tension; `alpha = 1` is von Mises.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DruckerPrager {
    compressive: Real,
    ratio: Real,
}

impl DruckerPrager {
    /// Uniaxial compressive strength `sigma_c > 0` (Pa) and strength ratio
    /// `alpha = sigma_c / sigma_t >= 1`.
    pub fn new(compressive_strength: Real, ratio: Real) -> Result<Self> {
        let compressive = positive("compressive strength", compressive_strength)?;
        if !(ratio.is_finite() && ratio >= 1.0) {
            return Err(invalid(
                "strength ratio",
                format!("alpha = sigma_c / sigma_t = {ratio} must be finite and >= 1"),
            ));
        }
        Ok(DruckerPrager { compressive, ratio })
    }

    /// Uniaxial compressive strength `sigma_c`, Pa.
    pub fn compressive_strength(&self) -> Real {
        self.compressive
    }

    /// Uniaxial tensile strength `sigma_c / alpha`, Pa.
    pub fn tensile_strength(&self) -> Real {
        self.compressive / self.ratio
    }

    /// Pure-shear strength `k = 2 sigma_c / (sqrt 3 (alpha + 1))`, Pa.
    pub fn shear_strength(&self) -> Real {
        2.0 * self.compressive / (3f64.sqrt() * (self.ratio + 1.0))
    }

    /// Friction angle of the Mohr-Coulomb criterion with the same uniaxial strengths,
    /// `sin phi = (alpha - 1) / (alpha + 1)`, rad.
    pub fn equivalent_friction_angle(&self) -> Real {
        ((self.ratio - 1.0) / (self.ratio + 1.0)).asin()
    }

    /// The equivalent stress `sigma_eq` of a stress tensor, Pa.
    pub fn equivalent_stress(&self, s: &mca_core::math::Sym3) -> Real {
        let a = self.ratio;
        0.5 * (a + 1.0) * s.von_mises() + 1.5 * (a - 1.0) * s.mean()
    }
}

impl<D: Dim> SwitchingCriterion<D> for DruckerPrager {
    #[inline]
    fn breaks(&self, pair: &PairView<'_, D>) -> bool {
        self.equivalent_stress(&pair_stress(pair)) >= self.compressive
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{threshold, uniaxial_y, view};
    use super::*;
    use mca_core::math::{Sym3, SymTensor, D2, D3};

    /// Formulation 12.7: alpha = 3, sigma_c = 346.41 MPa gives sigma_t = 115.47 MPa,
    /// pure shear 100.00 MPa.
    #[test]
    fn strengths_of_section_12_7() {
        let sc = 2.0 * 100e6 * (30f64.to_radians().cos()) / (1.0 - 0.5);
        let c = DruckerPrager::new(sc, 3.0).unwrap();
        let n = D3::vector(&[0.0, 1.0, 0.0]);
        let fails = |s: Sym3| SwitchingCriterion::<D3>::breaks(&c, &view::<D3>(&s, n));
        let t = threshold(1e10, |m| fails(uniaxial_y::<D3>(m))).unwrap();
        let comp = threshold(1e10, |m| fails(uniaxial_y::<D3>(-m))).unwrap();
        let shear = threshold(1e10, |m| fails(Sym3::new(0.0, 0.0, 0.0, m, 0.0, 0.0))).unwrap();
        assert!((t - 115.4701e6).abs() < 1e-5 * 115.47e6, "tension {t}");
        assert!(
            (comp - 346.4102e6).abs() < 1e-5 * 346.41e6,
            "compression {comp}"
        );
        assert!((shear - 100e6).abs() < 1e-6 * 100e6, "shear {shear}");
        assert!((c.shear_strength() - 100e6).abs() < 1e-6 * 100e6);
        assert!((c.equivalent_friction_angle().to_degrees() - 30.0).abs() < 1e-9);
        // Hydrostatic compression never fails for alpha > 1.
        assert!(!fails(Sym3::isotropic(-1e12)));
        // Plane stress 2D (zz = 0) gives the same uniaxial strengths.
        let n2 = D2::vector(&[1.0, 0.0]);
        let t2 = threshold(1e10, |m| {
            let s = uniaxial_y::<D2>(m);
            SwitchingCriterion::<D2>::breaks(&c, &view::<D2>(&s, n2))
        })
        .unwrap();
        assert!((t2 - t).abs() < 1e-9 * t);
        assert!(DruckerPrager::new(1e6, 0.5).is_err());
        assert!(DruckerPrager::new(0.0, 2.0).is_err());
    }
}
