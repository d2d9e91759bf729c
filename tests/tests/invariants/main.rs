//! Integration and property tests of the MCA workspace (one test binary).
//!
//! * [`lattice`]: lattice generation invariants (coordination, consistency, pair list,
//!   volume, rigid-motion invariance).

mod lattice;

// Solver invariants of formulation 11 (property tests over random lattices, sizes,
// orientations, materials and initial states, in 3D, plane strain and plane stress):
mod support;

mod affine;
mod energy;
mod momentum;
mod permutation;
mod rigid;
mod stable_dt;
mod symmetry;
mod third_law;
mod watch;
