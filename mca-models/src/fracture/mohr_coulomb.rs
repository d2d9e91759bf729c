//! Mohr-Coulomb fracture criterion with an optional tension cut-off (formulation 8.2,
//! F2 on the pair's contact plane, F3 on the pair stress tensor).

use super::{invalid, pair_stress, positive};
use mca_core::error::Result;
use mca_core::math::{Dim, Real, VectorSpace};
use mca_core::switching::{PairView, SwitchingCriterion};

/// Where the Mohr-Coulomb condition is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plane {
    /// On the pair's contact plane, with the pair's own specific forces (F2): break if
    /// `sigma_p >= sigma_t0` or `|tau_p| >= c - sigma_p tan phi`. Cracks follow faces;
    /// the strength of a lattice depends on the orientation of its faces to the load.
    Face,
    /// On the pair stress tensor (F3): break if
    /// `(sigma_1 - sigma_3) + (sigma_1 + sigma_3) sin phi >= 2 c cos phi` or
    /// `sigma_1 >= sigma_t0`. The most critical plane of the tensor, whatever the faces.
    Tensor,
}

/// Mohr-Coulomb with cohesion `c` (Pa), friction angle `phi` (rad) and an optional
/// tension cut-off `sigma_t0` (Pa), tension positive.
///
/// Uniaxial strengths (isotropic, F3): compression `2 c cos phi / (1 - sin phi)`,
/// tension `min(sigma_t0, 2 c cos phi / (1 + sin phi))`. The failure plane's normal
/// makes `45 deg + phi / 2` with the most compressive principal direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MohrCoulomb {
    cohesion: Real,
    tan_phi: Real,
    sin_phi: Real,
    cos_phi: Real,
    cutoff: Option<Real>,
    plane: Plane,
}

impl MohrCoulomb {
    /// Cohesion `c > 0` (Pa), friction angle `phi` in `[0, 90)` degrees, tension
    /// cut-off `sigma_t0 > 0` (Pa) or none, and the plane of evaluation.
    pub fn new(
        cohesion: Real,
        friction_angle_deg: Real,
        cutoff: Option<Real>,
        plane: Plane,
    ) -> Result<Self> {
        let cohesion = positive("cohesion", cohesion)?;
        if !(friction_angle_deg.is_finite() && (0.0..90.0).contains(&friction_angle_deg)) {
            return Err(invalid(
                "friction angle",
                format!("{friction_angle_deg} deg must be in [0, 90)"),
            ));
        }
        let cutoff = match cutoff {
            Some(t) => Some(positive("tension cut-off", t)?),
            None => None,
        };
        let phi = friction_angle_deg.to_radians();
        Ok(MohrCoulomb {
            cohesion,
            tan_phi: phi.tan(),
            sin_phi: phi.sin(),
            cos_phi: phi.cos(),
            cutoff,
            plane,
        })
    }

    /// Isotropic uniaxial compressive strength `2 c cos phi / (1 - sin phi)`, Pa.
    pub fn compressive_strength(&self) -> Real {
        2.0 * self.cohesion * self.cos_phi / (1.0 - self.sin_phi)
    }

    /// Isotropic uniaxial tensile strength `min(sigma_t0, 2 c cos phi / (1 + sin phi))`,
    /// Pa.
    pub fn tensile_strength(&self) -> Real {
        let mc = 2.0 * self.cohesion * self.cos_phi / (1.0 + self.sin_phi);
        self.cutoff.map_or(mc, |t| t.min(mc))
    }

    /// Angle between the failure plane's normal and the most compressive principal
    /// direction, `45 deg + phi / 2`, in degrees.
    pub fn failure_normal_angle_deg(&self) -> Real {
        45.0 + 0.5 * self.sin_phi.asin().to_degrees()
    }

    /// Uniaxial strength (Pa) of a face whose normal makes `theta` (rad) with the load
    /// axis, under compression (`compression = true`) or tension; infinite if the face
    /// never fails. The [`Plane::Face`] strength of a lattice is the minimum over its
    /// face orientations.
    pub fn face_strength(&self, theta: Real, compression: bool) -> Real {
        let (s, c) = theta.sin_cos();
        let shear = s * c;
        let normal = c * c;
        let sign = if compression { -1.0 } else { 1.0 };
        // Failure of |tau| = m |s c| >= c0 - sigma_n tan phi with sigma_n = sign m cos^2.
        let denom = shear.abs() + sign * normal * self.tan_phi;
        let mut m = if denom > 0.0 {
            self.cohesion / denom
        } else {
            Real::INFINITY
        };
        if !compression {
            if let Some(t) = self.cutoff {
                if normal > 0.0 {
                    m = m.min(t / normal);
                }
            }
        }
        m
    }

    /// The Mohr-Coulomb function on face tractions: `>= 0` at failure, Pa.
    #[inline]
    fn face(&self, sigma: Real, tau: Real) -> bool {
        if self.cutoff.is_some_and(|t| sigma >= t) {
            return true;
        }
        tau >= self.cohesion - sigma * self.tan_phi
    }
}

impl<D: Dim> SwitchingCriterion<D> for MohrCoulomb {
    #[inline]
    fn breaks(&self, pair: &PairView<'_, D>) -> bool {
        match self.plane {
            Plane::Face => self.face(pair.sigma, pair.tau.norm()),
            Plane::Tensor => {
                let [s1, _, s3] = pair_stress(pair).principal();
                if self.cutoff.is_some_and(|t| s1 >= t) {
                    return true;
                }
                (s1 - s3) + (s1 + s3) * self.sin_phi >= 2.0 * self.cohesion * self.cos_phi
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{threshold, uniaxial_y, view};
    use super::*;
    use mca_core::math::{D2, D3};

    fn section_12_7(cutoff: Option<Real>, plane: Plane) -> MohrCoulomb {
        MohrCoulomb::new(100e6, 30.0, cutoff, plane).unwrap()
    }

    /// Tensor form: sigma_c = 346.41 MPa, sigma_t = 115.47 MPa (12.7); a cut-off
    /// below that governs tension.
    #[test]
    fn tensor_form_uniaxial_strengths() {
        for cutoff in [None, Some(50e6)] {
            let c = section_12_7(cutoff, Plane::Tensor);
            let n = D3::vector(&[1.0, 0.0, 0.0]);
            let fails = |m: Real| {
                let s = uniaxial_y::<D3>(m);
                SwitchingCriterion::<D3>::breaks(&c, &view::<D3>(&s, n))
            };
            let t = threshold(1e10, fails).unwrap();
            let comp = threshold(1e10, |m| fails(-m)).unwrap();
            let t_exp = cutoff.unwrap_or(115.4701e6);
            assert!((t - t_exp).abs() < 1e-5 * t_exp, "tension {t}");
            assert!(
                (comp - 346.4102e6).abs() < 1e-5 * 346.41e6,
                "compression {comp}"
            );
            assert!((c.tensile_strength() - t_exp).abs() < 1e-5 * t_exp);
            assert!((c.compressive_strength() - 346.4102e6).abs() < 1e-5 * 346.41e6);
        }
    }

    /// Face form: scanning the face orientation, the weakest face in compression has
    /// its normal at 45 + phi/2 = 60 deg from the load and fails at sigma_c; in
    /// tension at 45 - phi/2 = 30 deg and sigma_t.
    #[test]
    fn face_form_weakest_plane_and_strength() {
        let c = section_12_7(None, Plane::Face);
        for (compression, angle, strength) in [(true, 60.0, 346.4102e6), (false, 30.0, 115.4701e6)]
        {
            let mut best = (Real::INFINITY, 0.0);
            for k in 1..900 {
                let theta = (k as Real * 0.1).to_radians();
                let n = D2::vector(&[theta.sin(), theta.cos()]);
                let sign = if compression { -1.0 } else { 1.0 };
                let m = threshold(1e11, |m| {
                    let s = uniaxial_y::<D2>(sign * m);
                    SwitchingCriterion::<D2>::breaks(&c, &view::<D2>(&s, n))
                })
                .unwrap_or(Real::INFINITY);
                let analytic = c.face_strength(theta, compression);
                assert!(
                    (m - analytic).abs() <= 1e-6 * analytic || m == analytic,
                    "theta {k}: {m} vs {analytic}"
                );
                if m < best.0 {
                    best = (m, k as Real * 0.1);
                }
            }
            assert!(
                (best.1 - angle).abs() <= 0.1,
                "weakest normal at {}",
                best.1
            );
            assert!(
                (best.0 - strength).abs() <= 1e-5 * strength,
                "strength {}",
                best.0
            );
        }
        assert!((c.failure_normal_angle_deg() - 60.0).abs() < 1e-9);
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(MohrCoulomb::new(-1.0, 30.0, None, Plane::Face).is_err());
        assert!(MohrCoulomb::new(1e6, 90.0, None, Plane::Face).is_err());
        assert!(MohrCoulomb::new(1e6, 30.0, Some(0.0), Plane::Face).is_err());
    }
}
