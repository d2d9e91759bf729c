//! Errors of lattice construction and specimen generation.

use mca_core::math::Real;
use thiserror::Error;

/// What can go wrong while building a lattice or generating a specimen.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LatticeError {
    /// The nearest-neighbour distance `d` is not a positive finite number.
    #[error("invalid lattice spacing d = {value} m: it must be positive and finite")]
    InvalidSpacing {
        /// The refused spacing, m.
        value: Real,
    },
    /// The out-of-plane thickness `h` of a 2D lattice is not a positive finite number.
    #[error("invalid thickness h = {value} m: it must be positive and finite")]
    InvalidThickness {
        /// The refused thickness, m.
        value: Real,
    },
    /// A lattice name that is not one of `sc`, `fcc`, `hcp`, `square`, `hex`.
    #[error("unknown lattice `{name}` (expected one of sc, fcc, hcp, square, hex)")]
    UnknownLattice {
        /// The refused name.
        name: String,
    },
    /// A lattice asked for in the wrong number of dimensions (e.g. `fcc` in 2D).
    #[error("lattice `{lattice}` is {lattice_dim}D, but a {wanted_dim}D lattice was asked for")]
    WrongDimension {
        /// Lattice name.
        lattice: &'static str,
        /// Dimension of the lattice (2 or 3).
        lattice_dim: usize,
        /// Dimension that was asked for (2 or 3).
        wanted_dim: usize,
    },
    /// The specimen shape has no finite bounding box (a half space not cut by a
    /// bounded shape).
    #[error("the specimen shape is unbounded: intersect half spaces with a bounded shape")]
    UnboundedShape,
    /// A shape parameter is out of range (negative radius, non-unit axis, ...).
    #[error("invalid shape: {why}")]
    InvalidShape {
        /// What is wrong, with the offending value.
        why: String,
    },
    /// The lattice orientation is not an orthonormal matrix.
    #[error("invalid lattice orientation: {why}")]
    InvalidOrientation {
        /// What is wrong, with the offending value.
        why: String,
    },
    /// No lattice site falls inside the shape.
    #[error(
        "the specimen is empty: no lattice site of spacing d = {spacing} m lies inside the shape"
    )]
    EmptySpecimen {
        /// Nearest-neighbour distance, m.
        spacing: Real,
    },
    /// More automata than a `u32` index can address.
    #[error("too many automata: {count} (at least) exceed the limit {limit}")]
    TooManyAutomata {
        /// Number of automata found or estimated (a lower bound when generation stopped).
        count: u64,
        /// Largest supported number of automata (`u32::MAX`).
        limit: u64,
    },
    /// The specimen spans more neighbour-search cells along one axis than a Morton key
    /// can encode.
    #[error("the specimen spans {cells} cells of size ~d along axis {axis}; at most {limit} are supported")]
    TooManyCells {
        /// Axis index (0 = x, 1 = y, 2 = z).
        axis: usize,
        /// Number of cells needed along that axis.
        cells: u64,
        /// Largest supported number (2^21 in 3D, 2^31 in 2D).
        limit: u64,
    },
}
