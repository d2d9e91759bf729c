//! Simple cubic lattice (cubic Voronoi cells).

use crate::error::LatticeError;
use crate::sites::RectCell;
use crate::validate_positive;
use mca_core::lattice::Lattice;
use mca_core::math::{Real, D3};
use nalgebra::Vector3;

/// Simple cubic (SC) lattice of nearest-neighbour distance `d`: sites at `d (i, j, k)`.
///
/// Each Voronoi cell is a cube of side `a = d` with 6 square faces (formulation 1.3):
/// `Omega = d^3`, `S = d^2`, `q0 = d / 2`, `I_S = d^4 / 12`, `J_S = d^4 / 6`.
/// Consistency (C) is exact: `sum_j n (x) n = 2 I`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sc {
    d: Real,
}

impl Sc {
    /// SC lattice with nearest-neighbour distance (= lattice constant) `d`, m.
    ///
    /// # Errors
    /// [`LatticeError::InvalidSpacing`] unless `d` is positive and finite.
    pub fn new(d: Real) -> Result<Self, LatticeError> {
        validate_positive(d, |value| LatticeError::InvalidSpacing { value })?;
        Ok(Sc { d })
    }

    /// Cubic lattice constant `a = d`, m.
    pub fn lattice_constant(&self) -> Real {
        self.d
    }

    /// Circumradius of the Voronoi cell (half the cube diagonal, `sqrt(3) d / 2`), m:
    /// every point of a cell lies within this distance of its site.
    pub fn cell_circumradius(&self) -> Real {
        0.5 * 3f64.sqrt() * self.d
    }

    fn cell(&self) -> RectCell<1> {
        RectCell {
            edges: [self.d; 3],
            motif: [[0.0; 3]],
        }
    }
}

impl Lattice<D3> for Sc {
    fn name(&self) -> &'static str {
        "sc"
    }
    fn spacing(&self) -> Real {
        self.d
    }
    fn coordination(&self) -> usize {
        6
    }
    fn cell_volume(&self) -> Real {
        self.d.powi(3)
    }
    fn face_area(&self) -> Real {
        self.d * self.d
    }
    fn face_moments(&self) -> (Real, Real) {
        let a4 = self.d.powi(4);
        (a4 / 12.0, a4 / 6.0)
    }
    fn for_each_site(
        &self,
        lo: &Vector3<Real>,
        hi: &Vector3<Real>,
        f: &mut dyn FnMut(Vector3<Real>),
    ) {
        self.cell().for_each_site::<D3>(lo, hi, f);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{check_cell, count_in_box, neighbour_shells};

    #[test]
    fn numbers_match_formulation() {
        let d = 2e-3;
        let l = Sc::new(d).unwrap();
        assert_eq!(Lattice::<D3>::name(&l), "sc");
        assert_eq!(Lattice::<D3>::coordination(&l), 6);
        assert!((l.cell_volume() - 8e-9).abs() < 1e-22);
        assert!((l.face_area() - 4e-6).abs() < 1e-19);
        let (i, j) = l.face_moments();
        assert!((i - d.powi(4) / 12.0).abs() < 1e-25);
        assert!((j - d.powi(4) / 6.0).abs() < 1e-25);
        assert!((j - 2.0 * i).abs() < 1e-25);
        assert!(Sc::new(0.0).is_err());
        assert!(Sc::new(-1.0).is_err());
        assert!(Sc::new(Real::NAN).is_err());
        assert!(Sc::new(Real::INFINITY).is_err());
    }

    #[test]
    fn coordination_and_cell() {
        let l = Sc::new(1.5).unwrap();
        let (n1, _) = neighbour_shells(&l);
        assert_eq!(n1, 6);
        assert!(check_cell(&l, l.cell_circumradius()) < 1e-12);
    }

    #[test]
    fn cell_volume_times_count_is_box_volume() {
        let d = 1e-3;
        let l = Sc::new(d).unwrap();
        // sites at 0, d, ..., 9d along each axis: box [-d/2, 9.5 d]^3 of volume (10 d)^3
        let n = count_in_box(&l, -0.5 * d, 9.5 * d);
        assert_eq!(n, 1000);
        let v = n as Real * l.cell_volume();
        assert!((v - (10.0 * d).powi(3)).abs() < 1e-12 * v);
        assert!((l.cell().density(3) * l.cell_volume() - 1.0).abs() < 1e-15);
    }
}
