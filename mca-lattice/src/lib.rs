//! Lattices and specimen shapes of the Movable Cellular Automata code.
//!
//! * lattices implementing [`mca_core::lattice::Lattice`]: [`Sc`], [`Fcc`], [`Hcp`] (3D),
//!   [`Square`], [`Hexagonal`] (2D), also selectable by name through [`LatticeKind`];
//!   cell volume, face area and face moments follow formulation 1.3 and 7.2;
//! * [`Shape`]: boxes, balls, cylinders, half spaces and their unions, intersections,
//!   differences and rigid motions, in 2D or 3D;
//! * [`SpecimenBuilder`] / [`generate`]: fill a shape with a (rotated) lattice, assign
//!   materials by region, order the automata along a Morton curve and find the
//!   nearest-neighbour pairs, giving a [`mca_core::packing::Packing`].
//!
//! All lengths are in m, areas in m^2, volumes in m^3 (2D: area times thickness).

mod error;
mod fcc;
mod generate;
mod geom;
mod grid;
mod hcp;
mod hexagonal;
mod kind;
mod sc;
mod shape;
mod sites;
mod square;
mod surface;
#[cfg(test)]
mod test_support;

pub use error::LatticeError;
pub use fcc::Fcc;
pub use generate::{generate, thickness_of, SpecimenBuilder, PAIR_TOLERANCE};
pub use hcp::Hcp;
pub use hexagonal::Hexagonal;
pub use kind::LatticeKind;
pub use sc::Sc;
pub use shape::Shape;
pub use square::Square;
pub use surface::{correct_surface, SurfaceReport};

use mca_core::math::Real;

/// `Ok` when `x` is positive and finite, else the error built from `x`.
pub(crate) fn validate_positive(
    x: Real,
    err: impl FnOnce(Real) -> LatticeError,
) -> Result<(), LatticeError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(err(x))
    }
}
