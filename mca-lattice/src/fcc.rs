//! Face-centred cubic lattice (rhombic-dodecahedral Voronoi cells).

use crate::error::LatticeError;
use crate::sites::RectCell;
use crate::validate_positive;
use mca_core::lattice::Lattice;
use mca_core::math::{Real, D3};
use nalgebra::Vector3;

/// Face-centred cubic (FCC) lattice of nearest-neighbour distance `d`.
///
/// Cubic lattice constant `a = sqrt(2) d`; the conventional cube holds the sites
/// `(0,0,0)`, `(0,a/2,a/2)`, `(a/2,0,a/2)`, `(a/2,a/2,0)`, with the cube axes along x, y, z
/// of the lattice frame. Each Voronoi cell is a rhombic dodecahedron with 12 equal
/// faces (formulation 1.3): `Omega = d^3 / sqrt(2)`, `S = d^2 / (2 sqrt(2))`,
/// `q0 = d / 2`; face moments of the disc of equal area, `I_S = S^2 / (4 pi)`,
/// `J_S = 2 I_S` (formulation 7.2). Consistency (C) is exact: `sum_j n (x) n = 4 I`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fcc {
    d: Real,
}

impl Fcc {
    /// FCC lattice with nearest-neighbour distance `d`, m.
    ///
    /// # Errors
    /// [`LatticeError::InvalidSpacing`] unless `d` is positive and finite.
    pub fn new(d: Real) -> Result<Self, LatticeError> {
        validate_positive(d, |value| LatticeError::InvalidSpacing { value })?;
        Ok(Fcc { d })
    }

    /// Cubic lattice constant `a = sqrt(2) d`, m.
    pub fn lattice_constant(&self) -> Real {
        2f64.sqrt() * self.d
    }

    /// Circumradius of the Voronoi cell (the octahedral-hole vertices, `d / sqrt(2)`), m.
    pub fn cell_circumradius(&self) -> Real {
        self.d / 2f64.sqrt()
    }

    fn cell(&self) -> RectCell<4> {
        let a = self.lattice_constant();
        let h = 0.5 * a;
        RectCell {
            edges: [a; 3],
            motif: [[0.0, 0.0, 0.0], [0.0, h, h], [h, 0.0, h], [h, h, 0.0]],
        }
    }
}

impl Lattice<D3> for Fcc {
    fn name(&self) -> &'static str {
        "fcc"
    }
    fn spacing(&self) -> Real {
        self.d
    }
    fn coordination(&self) -> usize {
        12
    }
    fn cell_volume(&self) -> Real {
        self.d.powi(3) / 2f64.sqrt()
    }
    fn face_area(&self) -> Real {
        self.d * self.d / (2.0 * 2f64.sqrt())
    }
    fn face_moments(&self) -> (Real, Real) {
        let s = self.face_area();
        let i = s * s / (4.0 * core::f64::consts::PI);
        (i, 2.0 * i)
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
        let d = 1.0;
        let l = Fcc::new(d).unwrap();
        assert_eq!(Lattice::<D3>::name(&l), "fcc");
        assert_eq!(Lattice::<D3>::coordination(&l), 12);
        assert!((l.cell_volume() - 0.707_106_781_186_547_5).abs() < 1e-15);
        assert!((l.face_area() - 0.353_553_390_593_273_8).abs() < 1e-15);
        let (i, j) = l.face_moments();
        // S^2 / (4 pi) = (1/8) / (4 pi) = 1 / (32 pi)
        assert!((i - 1.0 / (32.0 * core::f64::consts::PI)).abs() < 1e-16);
        assert!((j - 2.0 * i).abs() < 1e-17);
        assert!(Fcc::new(-1e-3).is_err());
    }

    #[test]
    fn coordination_and_cell() {
        let l = Fcc::new(0.7).unwrap();
        let (n1, r2) = neighbour_shells(&l);
        assert_eq!(n1, 12);
        assert!((r2 - 2f64.sqrt() * 0.7).abs() < 1e-12);
        assert!(check_cell(&l, l.cell_circumradius()) < 1e-12);
    }

    #[test]
    fn cell_volume_times_count_is_box_volume() {
        let l = Fcc::new(1e-3).unwrap();
        let a = l.lattice_constant();
        // a half-open cube of 8^3 conventional cells holds 4 * 512 sites
        let n = count_in_box(&l, -0.25 * a, 7.75 * a);
        assert_eq!(n, 4 * 512);
        let v = n as Real * l.cell_volume();
        assert!((v - (8.0 * a).powi(3)).abs() < 1e-12 * v);
        assert!((l.cell().density(3) * l.cell_volume() - 1.0).abs() < 1e-15);
    }
}
