//! The [`Lattice`] trait: where automata sit in an initial packing.
//!
//! Implementations (SC, FCC, HCP, square, hexagonal) live in the `mca-lattice` crate;
//! an implementation ties itself to a dimension through `impl Lattice<D3> for Fcc`, so a
//! 3D lattice in a 2D scene is a compile error.

use crate::math::{Dim, Real};

/// A regular lattice whose Voronoi cells satisfy the consistency condition
/// `sum_j S_ij q_ij n_ij (x) n_ij = Omega_i I` (formulation 1.3).
pub trait Lattice<D: Dim>: Send + Sync {
    /// Name used in outputs: `sc`, `fcc`, `hcp`, `square` or `hex`.
    fn name(&self) -> &'static str;
    /// Nearest-neighbour distance `d` (the automaton size), m.
    fn spacing(&self) -> Real;
    /// Number of faces of an interior cell (SC 6, FCC and HCP 12, square 4, hexagonal 6).
    fn coordination(&self) -> usize;
    /// Voronoi cell volume `Omega` of one automaton, m^3 (2D: area times thickness).
    fn cell_volume(&self) -> Real;
    /// Area `S` of one cell face, m^2 (2D: face length times thickness).
    fn face_area(&self) -> Real;
    /// Second moment `I_S` and polar moment `J_S` of one face about its centre, m^4
    /// (formulation 7.2; 2D: `h l^3 / 12` and 0).
    fn face_moments(&self) -> (Real, Real);
    /// Calls `f` for every site of the unrotated lattice inside the box `[lo, hi]`, in a
    /// deterministic order.
    fn for_each_site(&self, lo: &D::Vector, hi: &D::Vector, f: &mut dyn FnMut(D::Vector));
}
