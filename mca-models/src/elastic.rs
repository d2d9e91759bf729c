//! [`LinearElastic`]: the many-body linear isotropic elastic law (formulation 3).
//!
//! Pair normal and shear specific forces follow
//! `d sigma_ij = 2 G d eps_ij + c d p_i`, `d tau_ij = 2 G d gamma_ij` with
//! `c = lambda_d / K_d` (3D `3 nu / (1 + nu)`, plane strain `3 nu / (1 + nu)` with the 3D
//! pivot, plane stress `2 nu / (1 + nu)`); the solver carries the split. There is no
//! internal state and no correction, so an elastic scene runs no plasticity code.

use mca_core::material::IsotropicElastic;
use mca_core::math::Dim;
use mca_core::response::ResponseFunction;

/// Linear isotropic elasticity for a table of materials.
#[derive(Clone, Debug)]
pub struct LinearElastic {
    materials: Vec<IsotropicElastic>,
}

impl LinearElastic {
    /// From a non-empty table of validated materials.
    pub fn new(materials: Vec<IsotropicElastic>) -> mca_core::error::Result<Self> {
        if materials.is_empty() {
            return Err(mca_core::Error::Invalid {
                what: "materials".into(),
                why: "at least one material is needed".into(),
            });
        }
        for m in &materials {
            m.validate()?;
        }
        Ok(LinearElastic { materials })
    }

    /// One material.
    pub fn single(material: IsotropicElastic) -> Self {
        LinearElastic {
            materials: vec![material],
        }
    }
}

impl<D: Dim> ResponseFunction<D> for LinearElastic {
    type State = ();

    #[inline]
    fn materials(&self) -> usize {
        self.materials.len()
    }

    #[inline]
    fn elastic(&self, id: u16) -> &IsotropicElastic {
        &self.materials[id as usize]
    }
}
