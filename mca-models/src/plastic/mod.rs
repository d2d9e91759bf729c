//! Plasticity: isotropic hardening curves and the von Mises / Wilkins radial return
//! (formulation 6).
//!
//! * [`hardening`]: the [`Hardening`] trait (`sigma_y(eps_p)`, Pa) and the built-in curves
//!   [`PerfectlyPlastic`], [`LinearHardening`] (slope given with its kind,
//!   [`HardeningSlope`]), [`PowerLaw`], [`Tabulated`] and the static-dispatch
//!   [`AnyHardening`];
//! * [`tabulated`]: the piecewise-linear [`Tabulated`] curve and its CSV reader;
//! * [`von_mises`]: [`VonMisesWilkins`], the response function returning the factor
//!   `M = sigma_y(eps_p_{n+1}) / sigma_int^tr` that scales the deviator.

pub mod hardening;
pub mod plane_stress;
pub mod tabulated;
pub mod von_mises;

pub mod point;

pub use hardening::{
    newton_return, AnyHardening, Hardening, HardeningSlope, LinearHardening, PerfectlyPlastic,
    PowerLaw,
};
pub use tabulated::Tabulated;
pub use von_mises::{PlasticMaterial, PlasticState, VonMisesWilkins};
