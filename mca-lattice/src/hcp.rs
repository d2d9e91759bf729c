//! Hexagonal close-packed lattice with the ideal axial ratio (trapezo-rhombic
//! dodecahedral Voronoi cells).

use crate::error::LatticeError;
use crate::sites::RectCell;
use crate::validate_positive;
use mca_core::lattice::Lattice;
use mca_core::math::{Real, D3};
use nalgebra::Vector3;

/// Hexagonal close-packed (HCP) lattice of nearest-neighbour distance `d`, ideal
/// `c / a = sqrt(8/3)`.
///
/// In the lattice frame the close-packed (basal) planes are normal to z, with `a = d`
/// along x; stacking `ABAB` with `A` sites at `i a1 + j a2 + k c` (`a1 = (d, 0, 0)`,
/// `a2 = (d/2, sqrt(3) d/2, 0)`, `c = sqrt(8/3) d` along z) and `B` sites shifted by
/// `(d/2, sqrt(3) d/6, c/2)`. Each Voronoi cell is a trapezo-rhombic dodecahedron with 12
/// faces of equal area (formulation 1.3): `Omega = d^3 / sqrt(2)`,
/// `S = d^2 / (2 sqrt(2))`, `q0 = d / 2`; face moments of the disc of equal area,
/// `I_S = S^2 / (4 pi)`, `J_S = 2 I_S`. Consistency (C) is exact: `sum_j n (x) n = 4 I`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hcp {
    d: Real,
}

impl Hcp {
    /// HCP lattice with nearest-neighbour distance `d` (= basal lattice constant `a`), m.
    ///
    /// # Errors
    /// [`LatticeError::InvalidSpacing`] unless `d` is positive and finite.
    pub fn new(d: Real) -> Result<Self, LatticeError> {
        validate_positive(d, |value| LatticeError::InvalidSpacing { value })?;
        Ok(Hcp { d })
    }

    /// Basal lattice constant `a = d`, m.
    pub fn lattice_constant(&self) -> Real {
        self.d
    }

    /// Axial lattice constant `c = sqrt(8/3) d` (the `ABAB` repeat distance), m.
    pub fn axial_constant(&self) -> Real {
        (8.0f64 / 3.0).sqrt() * self.d
    }

    /// Circumradius of the Voronoi cell (the octahedral-hole vertices, `d / sqrt(2)`), m.
    pub fn cell_circumradius(&self) -> Real {
        self.d / 2f64.sqrt()
    }

    /// Orthorhombic repeat cell `(a, sqrt(3) a, c)` with four sites.
    fn cell(&self) -> RectCell<4> {
        let a = self.d;
        let b = 3f64.sqrt() * a;
        let c = self.axial_constant();
        RectCell {
            edges: [a, b, c],
            motif: [
                [0.0, 0.0, 0.0],
                [0.5 * a, 0.5 * b, 0.0],
                [0.5 * a, b / 6.0, 0.5 * c],
                [0.0, b * (2.0 / 3.0), 0.5 * c],
            ],
        }
    }
}

impl Lattice<D3> for Hcp {
    fn name(&self) -> &'static str {
        "hcp"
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
        let l = Hcp::new(1.0).unwrap();
        assert_eq!(Lattice::<D3>::name(&l), "hcp");
        assert_eq!(Lattice::<D3>::coordination(&l), 12);
        assert!((l.cell_volume() - 0.707_106_781_186_547_5).abs() < 1e-15);
        assert!((l.face_area() - 0.353_553_390_593_273_8).abs() < 1e-15);
        let (i, j) = l.face_moments();
        assert!((i - 1.0 / (32.0 * core::f64::consts::PI)).abs() < 1e-16);
        assert!((j - 2.0 * i).abs() < 1e-17);
        assert!((l.axial_constant() / l.lattice_constant() - 1.632_993_161_855_452).abs() < 1e-14);
    }

    #[test]
    fn coordination_and_cell() {
        let l = Hcp::new(2.5e-3).unwrap();
        let (n1, r2) = neighbour_shells(&l);
        assert_eq!(n1, 12);
        assert!((r2 - 2f64.sqrt() * 2.5e-3).abs() < 1e-12);
        // The 6 basal-plane faces are trapezoids whose centroids lie off the bond
        // (tangentially, in the basal plane); (C) still holds exactly because opposite
        // faces have the same offset and cancel in sum S n (x) (c_f - q n).
        let off = check_cell(&l, l.cell_circumradius());
        // measured: d / (18 sqrt 3) = 0.0320750 d
        assert!((off - 1.0 / (18.0 * 3f64.sqrt())).abs() < 1e-9, "{off}");
    }

    #[test]
    fn cell_volume_times_count_is_box_volume() {
        let d = 1e-3;
        let l = Hcp::new(d).unwrap();
        let cell = l.cell();
        let [a, b, c] = cell.edges;
        // 6 x 4 x 5 orthorhombic repeat cells, 4 sites each; the box is shifted by
        // a quarter of the smallest motif spacing so no site lies on its faces.
        let lo = nalgebra::Vector3::new(-0.25 * a, -b / 12.0, -0.25 * c);
        let hi = lo + nalgebra::Vector3::new(6.0 * a, 4.0 * b, 5.0 * c);
        let mut n = 0usize;
        l.for_each_site(&lo, &hi, &mut |_| n += 1);
        assert_eq!(n, 4 * 6 * 4 * 5);
        let v = n as Real * l.cell_volume();
        assert!((v - 120.0 * a * b * c).abs() < 1e-12 * v);
        assert!((cell.density(3) * l.cell_volume() - 1.0).abs() < 1e-15);
        // a cube gives the right density up to the surface layer
        let n = count_in_box(&l, 0.0, 20.0 * d) as Real;
        let rel = (n * l.cell_volume() / (20.0 * d).powi(3) - 1.0).abs();
        assert!(rel < 0.1, "{rel}");
    }
}
