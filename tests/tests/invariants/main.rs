//! Integration and property tests of the MCA workspace (one test binary).
//!
//! * [`lattice`]: lattice generation invariants (coordination, consistency, pair list,
//!   volume, rigid-motion invariance).

mod lattice;
