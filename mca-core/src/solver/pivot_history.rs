//! The start of the pivot sweeps from the last steps' solutions.
//!
//! The sweeps of a step start from the local predictor `b_i / (1 - diag_i - off_i)`,
//! exact for uniform increments (formulation 4.2). What the sweeps add to it, the
//! correction `c_i = dp_i - pred_i`, is the non-uniform part of the increment field,
//! and it changes little from one step to the next: under quasi-static loading it is
//! nearly constant, in a wave it turns by a small angle per step. So the sweeps of
//! step `n` start from `pred + 2 c_{n-1} - c_{n-2}` (the correction extrapolated
//! linearly in time; `pred + c_{n-1}` after one step of history, `pred` on the first
//! step). Only the start moves: the stopping test and the fixed point are those of
//! the sweeps from the local predictor.

use super::par::{DisjointSlice, CHUNK};
use crate::math::Real;
use rayon::prelude::*;

/// The corrections of the last two steps, per automaton.
#[derive(Clone, Debug, Default)]
pub(super) struct PivotHistory {
    /// Correction of the last step, Pa; between the start of a step's sweeps and
    /// [`PivotHistory::finish`], this step's local predictor.
    last: Vec<Real>,
    /// Correction of the step before, Pa.
    before: Vec<Real>,
    /// Steps of history held (0, 1 or 2).
    depth: u8,
}

impl PivotHistory {
    /// Makes room for `n` automata; history of another size is dropped.
    pub(super) fn fit(&mut self, n: usize) {
        if self.last.len() != n || self.before.len() != n {
            self.last = vec![0.0; n];
            self.before = vec![0.0; n];
            self.depth = 0;
        }
    }

    /// Drops the history and its arrays (a scheme that starts from the predictor).
    pub(super) fn clear(&mut self) {
        *self = PivotHistory::default();
    }

    /// The per-automaton slots of the starts, for the chunks of a parallel pass to take
    /// their automata's ranges; with `on` false the starts are the local predictors
    /// (with `on`, call [`PivotHistory::fit`] first).
    pub(super) fn slots(&mut self, on: bool) -> Slots<'_> {
        Slots {
            last: DisjointSlice::new(&mut self.last[..]),
            before: DisjointSlice::new(&mut self.before[..]),
            depth: self.depth,
            on,
        }
    }

    /// After the sweeps: the corrections of this step from the solution `dp` (Pa).
    pub(super) fn finish(&mut self, dp: &[Real]) {
        self.last
            .par_chunks_mut(CHUNK)
            .zip(dp.par_chunks(CHUNK))
            .for_each(|(last, dp)| {
                for (c, x) in last.iter_mut().zip(dp) {
                    *c = x - *c;
                }
            });
        self.depth = (self.depth + 1).min(2);
    }

    /// The state carried between steps: `[last, before]` per automaton and the depth
    /// (empty when there is none).
    pub(super) fn columns(&self) -> Option<(Vec<Real>, u8)> {
        if self.depth == 0 {
            return None;
        }
        let flat = self
            .last
            .iter()
            .zip(&self.before)
            .flat_map(|(l, b)| [*l, *b])
            .collect();
        Some((flat, self.depth))
    }

    /// The history from [`PivotHistory::columns`] (`flat` of two values per
    /// automaton; `depth` is clamped to 2).
    pub(super) fn from_columns(flat: &[Real], depth: u32) -> Self {
        PivotHistory {
            last: flat.iter().step_by(2).copied().collect(),
            before: flat.iter().skip(1).step_by(2).copied().collect(),
            depth: depth.min(2) as u8,
        }
    }

    /// Heap bytes, bytes.
    pub(super) fn heap_bytes(&self) -> usize {
        (self.last.capacity() + self.before.capacity()) * size_of::<Real>()
    }
}

/// The slots `(last, before)` of every automaton during one parallel pass.
pub(super) struct Slots<'a> {
    last: DisjointSlice<'a, Real>,
    before: DisjointSlice<'a, Real>,
    depth: u8,
    on: bool,
}

impl<'a> Slots<'a> {
    /// The starts of the automata `base..base + len`.
    ///
    /// # Safety
    /// Ranges taken during one pass must not overlap.
    pub(super) unsafe fn range(&self, base: usize, len: usize) -> Starts<'a> {
        let (last, before) = if self.on {
            // SAFETY: disjoint from the other ranges of the pass (the caller's contract).
            unsafe {
                (
                    self.last.range(base, base + len),
                    self.before.range(base, base + len),
                )
            }
        } else {
            Default::default()
        };
        Starts {
            last,
            before,
            depth: self.depth,
            on: self.on,
        }
    }
}

/// The starts of the sweeps of a range of automata.
pub(super) struct Starts<'a> {
    last: &'a mut [Real],
    before: &'a mut [Real],
    depth: u8,
    on: bool,
}

impl Starts<'_> {
    /// The start of the sweeps of automaton `l` of the range from its local predictor
    /// `pred` (Pa): `pred` itself when the history is off; else extrapolated with the
    /// history, keeping `pred` for [`PivotHistory::finish`].
    #[inline(always)]
    pub(super) fn start(&mut self, l: usize, pred: Real) -> Real {
        if !self.on {
            return pred;
        }
        let (last, before) = (&mut self.last[l], &mut self.before[l]);
        let x0 = match self.depth {
            0 => pred,
            1 => pred + *last,
            _ => pred + (2.0 * *last - *before),
        };
        *before = *last;
        *last = pred;
        x0
    }
}

#[cfg(test)]
mod tests {
    use super::PivotHistory;

    #[test]
    fn starts_extrapolate_the_correction_linearly() {
        let mut h = PivotHistory::default();
        h.fit(1);
        // Corrections 1, 3, 5 over three steps (predictors 10, 20, 30).
        let mut starts = Vec::new();
        for (pred, dp) in [(10.0, 11.0), (20.0, 23.0), (30.0, 35.0), (40.0, 47.0)] {
            // SAFETY: the only range of the pass.
            starts.push(unsafe { h.slots(true).range(0, 1) }.start(0, pred));
            h.finish(&[dp]);
        }
        // No history, then one step (pred + 1), then linear (pred + 2 * 3 - 1, ...).
        assert_eq!(starts, vec![10.0, 21.0, 35.0, 47.0]);
        assert_eq!(h.depth, 2);
        let (flat, depth) = h.columns().unwrap();
        let back = PivotHistory::from_columns(&flat, depth.into());
        assert_eq!((back.last, back.before, back.depth), (h.last, h.before, 2));
    }
}
