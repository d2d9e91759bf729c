//! Response functions and switching criteria of the MCA method.
//!
//! * [`elastic::LinearElastic`]: the many-body linear elastic law;
//! * [`plastic`]: isotropic hardening curves ([`plastic::Hardening`]) and von Mises
//!   plasticity by Wilkins' radial return ([`plastic::VonMisesWilkins`]);
//! * [`fracture`]: switching criteria (maximum normal stress, Mohr-Coulomb,
//!   Drucker-Prager) and re-bonding.
//!
//! Writing another material model: see `docs/writing-a-material-model.md` and the
//! example `examples/drucker_prager_plasticity.rs`.

pub mod elastic;
pub mod fracture;
pub mod plastic;

pub use elastic::LinearElastic;
pub use plastic::{
    AnyHardening, Hardening, HardeningSlope, LinearHardening, PerfectlyPlastic, PlasticMaterial,
    PlasticState, PowerLaw, Tabulated, VonMisesWilkins,
};
