//! The plastic zone of a corrector pass, by chunks: which chunks of pairs can hold a
//! pair to re-split and which chunks of automata an automaton with a re-split pair, so
//! that a pass over a specimen that yields in a small zone skips the rest instead of
//! checking every pair and automaton. A skipped chunk is one whose pass would change
//! nothing and add nothing (its sums are exactly 0), so the results are the same bits
//! as without the skip (tested).

use super::par::CHUNK;
use super::state::{Incidence, Pairs};
use crate::math::Dim;
use rayon::prelude::*;

/// When more than this fraction of the chunks of automata holds a zone automaton, every
/// chunk is taken as hot: marking through the incidence would cost more than it saves.
const MOSTLY_HOT: f64 = 0.5;

/// Chunk flags of a corrector pass, reused between passes.
#[derive(Clone, Debug, Default)]
pub(super) struct HotChunks {
    /// Per chunk of [`CHUNK`] automata: whether it holds a zone automaton.
    holds: Vec<bool>,
    /// Per chunk of [`CHUNK`] pairs or automata: whether the pass must visit it.
    pub(super) hot: Vec<bool>,
}

/// Which chunks a zone automaton makes hot.
#[derive(Clone, Copy, Debug)]
pub(super) enum Reach {
    /// The chunks of its pairs (a re-split: every pair with an end in the zone).
    Pairs,
    /// The chunks of both ends of its pairs (a gather: every automaton with a pair
    /// that has an end in the zone).
    Ends,
}

impl HotChunks {
    /// Marks the chunks that the zone `in_zone` of `n` automata reaches (`reach`) among
    /// `len` items (pairs or automata) as hot, every chunk when the zone fills most of
    /// the specimen.
    ///
    /// Parallel over the chunks of automata to find those holding a zone automaton;
    /// the marking through the incidence of the zone automata is sequential.
    pub(super) fn mark<D: Dim>(
        &mut self,
        n: usize,
        len: usize,
        inc: &Incidence,
        pairs: &Pairs<D>,
        reach: Reach,
        in_zone: impl Fn(usize) -> bool + Sync,
    ) {
        let chunks = n.div_ceil(CHUNK);
        self.holds.resize(chunks, false);
        self.holds
            .par_iter_mut()
            .enumerate()
            .for_each(|(c, h)| *h = (c * CHUNK..n.min((c + 1) * CHUNK)).any(&in_zone));
        let holding = self.holds.iter().filter(|&&h| h).count();
        self.hot.clear();
        if holding as f64 > MOSTLY_HOT * chunks as f64 {
            self.hot.resize(len.div_ceil(CHUNK), true);
            return;
        }
        self.hot.resize(len.div_ceil(CHUNK), false);
        for (c, _) in self.holds.iter().enumerate().filter(|(_, &h)| h) {
            for a in (c * CHUNK..n.min((c + 1) * CHUNK)).filter(|&a| in_zone(a)) {
                for &e in inc.of(a) {
                    let k = (e >> 1) as usize;
                    match reach {
                        Reach::Pairs => self.hot[k / CHUNK] = true,
                        Reach::Ends => {
                            let [i, j] = pairs.ij[k];
                            self.hot[i as usize / CHUNK] = true;
                            self.hot[j as usize / CHUNK] = true;
                        }
                    }
                }
            }
        }
    }

    /// Heap bytes, bytes.
    pub(super) fn heap_bytes(&self) -> usize {
        self.holds.capacity() + self.hot.capacity()
    }

    /// Whether chunk `c` must be visited (every chunk before the first marking).
    #[inline]
    pub(super) fn visits(&self, c: usize) -> bool {
        self.hot.get(c).copied().unwrap_or(true)
    }
}
