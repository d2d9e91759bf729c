//! Errors of the core crate.

use thiserror::Error;

/// What can go wrong while setting up or running a simulation.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// An input value is outside its physical range.
    #[error("invalid input `{what}`: {why}")]
    Invalid {
        /// The offending key or quantity.
        what: String,
        /// Why it is refused, with the limit.
        why: String,
    },
    /// A value became NaN or infinite during the run.
    #[error("non-finite {quantity} at step {step}, automaton {automaton}: {hint}")]
    NonFinite {
        /// Step number.
        step: u64,
        /// Automaton index.
        automaton: usize,
        /// What became non-finite.
        quantity: &'static str,
        /// Probable cause.
        hint: String,
    },
    /// The run became unstable (energy growth, excessive overlap).
    #[error("unstable at step {step}, automaton {automaton}: {why}; likely cause: {hint}")]
    Unstable {
        /// Step number.
        step: u64,
        /// The automaton where it was detected.
        automaton: usize,
        /// What was detected.
        why: String,
        /// Probable cause.
        hint: String,
    },
}

/// Result with the core [`Error`].
pub type Result<T> = core::result::Result<T, Error>;
