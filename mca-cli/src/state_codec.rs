//! How the constitutive state of each model goes into a checkpoint: a fixed number of
//! `f64` values per automaton, and the model's name to refuse a checkpoint of another
//! model.

use mca_core::math::Real;
use mca_models::plastic::PlasticState;

/// A constitutive state that checkpoints can hold.
pub trait StateCodec: Sized {
    /// Name of the model whose state this is (`elastic`, `elastic-plastic`).
    const MODEL: &'static str;
    /// Appends the values of a state.
    fn encode(&self, out: &mut Vec<Real>);
    /// Reads a state back from the values [`StateCodec::encode`] wrote.
    fn decode(values: &[Real]) -> Self;
}

impl StateCodec for () {
    const MODEL: &'static str = "elastic";
    fn encode(&self, _out: &mut Vec<Real>) {}
    fn decode(_values: &[Real]) -> Self {}
}

impl StateCodec for PlasticState {
    const MODEL: &'static str = "elastic-plastic";
    fn encode(&self, out: &mut Vec<Real>) {
        out.push(self.eps_p);
    }
    fn decode(values: &[Real]) -> Self {
        PlasticState {
            eps_p: values.first().copied().unwrap_or(0.0),
        }
    }
}
