//! Hexagonal (triangular) lattice in 2D (hexagonal Voronoi cells).

use crate::error::LatticeError;
use crate::sites::RectCell;
use crate::validate_positive;
use mca_core::lattice::Lattice;
use mca_core::math::{Real, D2};
use nalgebra::Vector2;

/// Triangular lattice of sites with nearest-neighbour distance `d` and out-of-plane
/// thickness `h`, whose Voronoi cells are regular hexagons (name `hex`).
///
/// Sites at `i (d, 0) + j (d/2, sqrt(3) d/2)`: rows along x, 6 neighbours at 60 degree
/// intervals starting on the x axis. Each cell is a regular hexagon of side
/// `l = d / sqrt(3)` (formulation 1.3): `Omega = sqrt(3)/2 d^2 h`, `S = d h / sqrt(3)`,
/// `q0 = d / 2`; face moments `I_S = h l^3 / 12`, `J_S = 0` (formulation 7.2).
/// Consistency (C) is exact: `sum_j n (x) n = 3 I_2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hexagonal {
    d: Real,
    h: Real,
}

impl Hexagonal {
    /// Hexagonal lattice with nearest-neighbour distance `d` and thickness `h`, both m.
    ///
    /// # Errors
    /// [`LatticeError::InvalidSpacing`] or [`LatticeError::InvalidThickness`] unless
    /// both are positive and finite.
    pub fn new(d: Real, h: Real) -> Result<Self, LatticeError> {
        validate_positive(d, |value| LatticeError::InvalidSpacing { value })?;
        validate_positive(h, |value| LatticeError::InvalidThickness { value })?;
        Ok(Hexagonal { d, h })
    }

    /// Out-of-plane thickness `h`, m.
    pub fn thickness(&self) -> Real {
        self.h
    }

    /// Length `l = d / sqrt(3)` of one cell face (the hexagon side), m.
    pub fn face_length(&self) -> Real {
        self.d / 3f64.sqrt()
    }

    /// Circumradius of the Voronoi cell (the hexagon side `d / sqrt(3)`), m.
    pub fn cell_circumradius(&self) -> Real {
        self.face_length()
    }

    /// Rectangular repeat cell `(d, sqrt(3) d)` with two sites.
    fn cell(&self) -> RectCell<2> {
        let b = 3f64.sqrt() * self.d;
        RectCell {
            edges: [self.d, b, 1.0],
            motif: [[0.0, 0.0, 0.0], [0.5 * self.d, 0.5 * b, 0.0]],
        }
    }
}

impl Lattice<D2> for Hexagonal {
    fn name(&self) -> &'static str {
        "hex"
    }
    fn spacing(&self) -> Real {
        self.d
    }
    fn coordination(&self) -> usize {
        6
    }
    fn cell_volume(&self) -> Real {
        0.5 * 3f64.sqrt() * self.d * self.d * self.h
    }
    fn face_area(&self) -> Real {
        self.face_length() * self.h
    }
    fn face_moments(&self) -> (Real, Real) {
        (self.h * self.face_length().powi(3) / 12.0, 0.0)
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
    use crate::test_support::{check_cell, neighbour_shells};

    #[test]
    fn numbers_match_formulation() {
        let l = Hexagonal::new(1.0, 1.0).unwrap();
        assert_eq!(l.name(), "hex");
        assert_eq!(l.coordination(), 6);
        assert!((l.cell_volume() - 0.866_025_403_784_438_6).abs() < 1e-15);
        assert!((l.face_area() - 0.577_350_269_189_625_8).abs() < 1e-15);
        let (i, j) = l.face_moments();
        // l^3 / 12 with l = 1/sqrt(3): 1 / (36 sqrt(3))
        assert!((i - 1.0 / (36.0 * 3f64.sqrt())).abs() < 1e-16);
        assert_eq!(j, 0.0);
        let h = Hexagonal::new(2e-3, 3e-3).unwrap();
        assert!((h.face_area() - 2e-3 * 3e-3 / 3f64.sqrt()).abs() < 1e-20);
        assert!(Hexagonal::new(1.0, Real::NAN).is_err());
    }

    #[test]
    fn coordination_and_cell() {
        let l = Hexagonal::new(0.3, 1.0).unwrap();
        let (n1, r2) = neighbour_shells(&l);
        assert_eq!(n1, 6);
        assert!((r2 - 3f64.sqrt() * 0.3).abs() < 1e-12);
        assert!(check_cell(&l, l.cell_circumradius()) < 1e-12);
    }

    #[test]
    fn cell_volume_times_count_is_box_volume() {
        let (d, h) = (1e-3, 1e-3);
        let l = Hexagonal::new(d, h).unwrap();
        let b = 3f64.sqrt() * d;
        // 10 x 7 rectangular repeat cells of two sites each
        let lo = Vector2::new(-0.25 * d, -0.25 * b);
        let hi = lo + Vector2::new(10.0 * d, 7.0 * b);
        let mut n = 0usize;
        l.for_each_site(&lo, &hi, &mut |_| n += 1);
        assert_eq!(n, 140);
        let v = n as Real * l.cell_volume();
        assert!((v - 70.0 * d * b * h).abs() < 1e-12 * v);
        assert!((l.cell().density(2) * l.cell_volume() - h).abs() < 1e-18);
    }
}
