//! Core of the Movable Cellular Automata (MCA) method.
//!
//! * [`math`]: the dimension abstraction ([`math::D2`], [`math::D3`]) and symmetric tensors;
//! * [`packing`]: a discretised specimen (automata and pairs with their face geometry);
//! * [`lattice`], [`response`], [`switching`]: the traits the solver is generic over;
//! * [`solver`]: the explicit many-body MCA solver;
//! * [`implicit`] (feature `implicit`): the linearised system on faer: quasi-static
//!   solve and the stable time step from the stiffness.
//!
//! The reference formulation is `shared/design/formulation.md` of the project; section
//! numbers in the docs refer to it.

pub mod error;
#[cfg(feature = "implicit")]
pub mod implicit;
pub mod lattice;
pub mod math;
pub mod packing;

pub use error::Error;
pub mod material;
pub mod response;
pub mod solver;
pub mod switching;

#[cfg(test)]
mod test_packings;
