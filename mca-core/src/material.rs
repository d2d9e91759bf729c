//! Isotropic elastic constants and the stress-state modes of 2D (formulation 3.3).

use crate::error::{Error, Result};
use crate::math::Real;
use serde::{Deserialize, Serialize};

/// How a two-dimensional scene treats the out-of-plane direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum StressMode {
    /// Three-dimensional kinematics.
    #[default]
    ThreeD,
    /// Plane strain with the 3D pivot and a virtual `zz` face of zero strain (PE-3).
    PlaneStrain,
    /// Plane stress (`sigma_zz = 0`).
    PlaneStress,
}

impl StressMode {
    /// Name used in outputs: `3d`, `2d-plane-strain`, `2d-plane-stress`.
    pub fn name(self) -> &'static str {
        match self {
            StressMode::ThreeD => "3d",
            StressMode::PlaneStrain => "2d-plane-strain",
            StressMode::PlaneStress => "2d-plane-stress",
        }
    }
    /// Number of stress components entering the pivot mean stress (3, except 2 in
    /// plane stress).
    pub fn pivot_dim(self) -> Real {
        match self {
            StressMode::PlaneStress => 2.0,
            _ => 3.0,
        }
    }
    /// True for PE-3 (the automaton carries `sigma_zz` through a virtual face).
    pub fn has_virtual_zz(self) -> bool {
        matches!(self, StressMode::PlaneStrain)
    }
}

/// Linear isotropic elastic solid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IsotropicElastic {
    /// Young's modulus `E`, Pa.
    pub young: Real,
    /// Poisson's ratio `nu`.
    pub poisson: Real,
    /// Density `rho`, kg/m^3.
    pub density: Real,
}

impl IsotropicElastic {
    /// From `E` (Pa), `nu` and `rho` (kg/m^3), validated.
    pub fn new(young: Real, poisson: Real, density: Real) -> Result<Self> {
        let m = IsotropicElastic {
            young,
            poisson,
            density,
        };
        m.validate()?;
        Ok(m)
    }
    /// From bulk `K` and shear `G` moduli (Pa) and density, validated.
    pub fn from_bulk_shear(bulk: Real, shear: Real, density: Real) -> Result<Self> {
        if !(bulk > 0.0 && shear > 0.0) {
            return Err(Error::Invalid {
                what: "bulk/shear modulus".into(),
                why: format!("K = {bulk} Pa and G = {shear} Pa must both be > 0"),
            });
        }
        let young = 9.0 * bulk * shear / (3.0 * bulk + shear);
        let poisson = (3.0 * bulk - 2.0 * shear) / (2.0 * (3.0 * bulk + shear));
        Self::new(young, poisson, density)
    }
    /// Checks `E > 0`, `-1 < nu < 0.5`, `rho > 0`, all finite.
    pub fn validate(&self) -> Result<()> {
        if !(self.young.is_finite() && self.young > 0.0) {
            return Err(Error::Invalid {
                what: "young".into(),
                why: format!("E = {} Pa; it must be a finite value > 0", self.young),
            });
        }
        if !(self.poisson.is_finite() && self.poisson > -1.0 && self.poisson < 0.5) {
            return Err(Error::Invalid {
                what: "poisson".into(),
                why: format!(
                    "nu = {}; an isotropic solid needs -1 < nu < 0.5",
                    self.poisson
                ),
            });
        }
        if !(self.density.is_finite() && self.density > 0.0) {
            return Err(Error::Invalid {
                what: "density".into(),
                why: format!("rho = {} kg/m^3; it must be > 0", self.density),
            });
        }
        Ok(())
    }
    /// Shear modulus `G = E / (2 (1 + nu))`, Pa.
    pub fn shear(&self) -> Real {
        self.young / (2.0 * (1.0 + self.poisson))
    }
    /// Bulk modulus `K = E / (3 (1 - 2 nu))`, Pa.
    pub fn bulk(&self) -> Real {
        self.young / (3.0 * (1.0 - 2.0 * self.poisson))
    }
    /// Lame's first parameter `lambda`, Pa.
    pub fn lambda(&self) -> Real {
        self.young * self.poisson / ((1.0 + self.poisson) * (1.0 - 2.0 * self.poisson))
    }
    /// The constants of the many-body split in a stress mode.
    pub fn split(&self, mode: StressMode) -> SplitConstants {
        let g = self.shear();
        let lambda = self.lambda();
        let (lambda_d, k_d) = match mode {
            StressMode::ThreeD | StressMode::PlaneStrain => (lambda, self.bulk()),
            StressMode::PlaneStress => {
                let ls = 2.0 * g * lambda / (lambda + 2.0 * g);
                (ls, ls + g)
            }
        };
        SplitConstants {
            two_g: 2.0 * g,
            c: lambda_d / k_d,
            k_d,
            p_wave: ((lambda_d + 2.0 * g) / self.density).sqrt(),
            density: self.density,
        }
    }
}

/// What the solver needs of a material in a given stress mode (formulation 3.1, 3.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplitConstants {
    /// `2 G`, Pa.
    pub two_g: Real,
    /// Pivot coefficient `c = lambda_d / K_d = 1 - 2G / (d K_d)`.
    pub c: Real,
    /// Pivot modulus `K_d` (relates the pivot to the volumetric strain), Pa.
    pub k_d: Real,
    /// P-wave speed `sqrt((lambda_d + 2G) / rho)`, m/s.
    pub p_wave: Real,
    /// Density, kg/m^3.
    pub density: Real,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aluminium_constants() {
        let al = IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap();
        assert!((al.shear() - 26.923077e9).abs() < 1e3);
        assert!((al.bulk() - 58.333333e9).abs() < 1e3);
        assert!((al.lambda() - 40.384615e9).abs() < 1e3);
        let s3 = al.split(StressMode::ThreeD);
        assert!((s3.c - 0.9 / 1.3).abs() < 1e-12);
        let pe = al.split(StressMode::PlaneStrain);
        assert!((pe.c - 0.9 / 1.3).abs() < 1e-12);
        let ps = al.split(StressMode::PlaneStress);
        assert!((ps.c - 0.6 / 1.3).abs() < 1e-12);
        assert!((ps.k_d - 50e9).abs() < 1e3);
        assert!((s3.p_wave - 5907.6).abs() < 0.1);
        assert!((ps.p_wave - 5337.6).abs() < 0.1);
    }

    #[test]
    fn refuses_impossible_values() {
        assert!(IsotropicElastic::new(-1.0, 0.3, 1.0).is_err());
        assert!(IsotropicElastic::new(1.0, 0.5, 1.0).is_err());
        assert!(IsotropicElastic::new(1.0, -1.0, 1.0).is_err());
        assert!(IsotropicElastic::new(1.0, 0.3, 0.0).is_err());
        assert!(IsotropicElastic::new(f64::NAN, 0.3, 1.0).is_err());
        let kg = IsotropicElastic::from_bulk_shear(58.333333333e9, 26.923076923e9, 1.0).unwrap();
        assert!((kg.young - 70e9).abs() < 1e2 && (kg.poisson - 0.3).abs() < 1e-9);
    }
}
