//! Integration and property tests of the MCA workspace (one test binary).
//!
//! * [`lattice`]: lattice generation invariants (coordination, consistency, pair list,
//!   volume, rigid-motion invariance).
//! * Solver invariants of formulation 11, property tests over random lattices, sizes,
//!   orientations, materials and initial states, in 3D, plane strain and plane stress
//!   ([`support`] holds the strategy and set-up):
//!   [`momentum`] (linear and angular momentum), [`energy`] (bounded energy, second
//!   order in `dt`), [`third_law`] (per pair), [`symmetry`] (average stress at
//!   rotational equilibrium), [`rigid`] (zero stress under a driven rigid motion),
//!   [`affine`] (patch test), [`permutation`] (renumbered automata and pairs),
//!   [`frame`] (the whole problem rotated, or scaled in lengths and times).
//! * Numerical stability: [`stable_dt`] (the stable-step estimate against the exact
//!   critical step of small systems), [`watch`] (blow-up detection), [`plastic_return`]
//!   (the consistent return on states far beyond yield).

// Index loops mirror the component formulas of the formulation.
#![allow(clippy::needless_range_loop)]

mod lattice;

mod support;

mod affine;
mod energy;
mod frame;
mod momentum;
mod permutation;
mod plastic_return;
mod rigid;
mod stable_dt;
mod surface;
mod symmetry;
mod third_law;
mod watch;
