//! Response functions and switching criteria of the MCA method.
//!
//! * [`elastic::LinearElastic`]: the many-body linear elastic law.

pub mod elastic;

pub use elastic::LinearElastic;
