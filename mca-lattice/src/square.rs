//! Square lattice in 2D (square Voronoi cells).

use crate::error::LatticeError;
use crate::sites::RectCell;
use crate::validate_positive;
use mca_core::lattice::Lattice;
use mca_core::math::{Real, D2};
use nalgebra::Vector2;

/// Square lattice of nearest-neighbour distance `d` and out-of-plane thickness `h`:
/// sites at `d (i, j)`.
///
/// Each Voronoi cell is a square of side `d` with 4 faces of length `l = d`
/// (formulation 1.3): `Omega = d^2 h`, `S = d h`, `q0 = d / 2`; face moments
/// `I_S = h d^3 / 12`, `J_S = 0` (formulation 7.2). Consistency (C) is exact:
/// `sum_j n (x) n = 2 I_2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Square {
    d: Real,
    h: Real,
}

impl Square {
    /// Square lattice with nearest-neighbour distance `d` and thickness `h`, both m.
    ///
    /// # Errors
    /// [`LatticeError::InvalidSpacing`] or [`LatticeError::InvalidThickness`] unless
    /// both are positive and finite.
    pub fn new(d: Real, h: Real) -> Result<Self, LatticeError> {
        validate_positive(d, |value| LatticeError::InvalidSpacing { value })?;
        validate_positive(h, |value| LatticeError::InvalidThickness { value })?;
        Ok(Square { d, h })
    }

    /// Out-of-plane thickness `h`, m.
    pub fn thickness(&self) -> Real {
        self.h
    }

    /// Length `l = d` of one cell face in the plane, m.
    pub fn face_length(&self) -> Real {
        self.d
    }

    /// Circumradius of the Voronoi cell (`d / sqrt(2)`), m.
    pub fn cell_circumradius(&self) -> Real {
        self.d / 2f64.sqrt()
    }

    fn cell(&self) -> RectCell<1> {
        RectCell {
            edges: [self.d, self.d, 1.0],
            motif: [[0.0; 3]],
        }
    }
}

impl Lattice<D2> for Square {
    fn name(&self) -> &'static str {
        "square"
    }
    fn spacing(&self) -> Real {
        self.d
    }
    fn coordination(&self) -> usize {
        4
    }
    fn cell_volume(&self) -> Real {
        self.d * self.d * self.h
    }
    fn face_area(&self) -> Real {
        self.d * self.h
    }
    fn face_moments(&self) -> (Real, Real) {
        (self.h * self.d.powi(3) / 12.0, 0.0)
    }
    fn for_each_site(
        &self,
        lo: &Vector2<Real>,
        hi: &Vector2<Real>,
        f: &mut dyn FnMut(Vector2<Real>),
    ) {
        self.cell().for_each_site::<D2>(lo, hi, f);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{check_cell, count_in_box, neighbour_shells};

    #[test]
    fn numbers_match_formulation() {
        let (d, h) = (2e-3, 5e-3);
        let l = Square::new(d, h).unwrap();
        assert_eq!(l.name(), "square");
        assert_eq!(l.coordination(), 4);
        assert!((l.cell_volume() - d * d * h).abs() < 1e-22);
        assert!((l.face_area() - d * h).abs() < 1e-20);
        let (i, j) = l.face_moments();
        assert!((i - h * d.powi(3) / 12.0).abs() < 1e-25);
        assert_eq!(j, 0.0);
        assert!(Square::new(d, 0.0).is_err());
        assert!(matches!(
            Square::new(0.0, h),
            Err(LatticeError::InvalidSpacing { .. })
        ));
        assert!(matches!(
            Square::new(d, -h),
            Err(LatticeError::InvalidThickness { .. })
        ));
    }

    #[test]
    fn coordination_and_cell() {
        let l = Square::new(1.0, 0.1).unwrap();
        let (n1, r2) = neighbour_shells(&l);
        assert_eq!(n1, 4);
        assert!((r2 - 2f64.sqrt()).abs() < 1e-12);
        assert!(check_cell(&l, l.cell_circumradius()) < 1e-12);
    }

    #[test]
    fn cell_volume_times_count_is_box_volume() {
        let (d, h) = (1e-3, 2e-3);
        let l = Square::new(d, h).unwrap();
        let n = count_in_box(&l, -0.5 * d, 19.5 * d);
        assert_eq!(n, 400);
        let v = n as Real * l.cell_volume();
        assert!((v - (20.0 * d).powi(2) * h).abs() < 1e-12 * v);
        assert!((l.cell().density(2) * l.cell_volume() - h).abs() < 1e-15 * h);
    }
}
