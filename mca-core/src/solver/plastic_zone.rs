//! The plastic zone of a corrector pass: which chunks of pairs can hold a pair to
//! re-split, and which automata (and their chunks) have a re-split pair, so that a pass
//! over a specimen that yields in a small zone skips the rest instead of checking every
//! pair and automaton. A skipped chunk is one whose pass would change nothing and add
//! nothing (its sums are exactly 0), so the results are the same bits as without the
//! skip (tested).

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
    /// Per chunk of [`CHUNK`] pairs: whether the re-split must visit it.
    pub(super) hot: Vec<bool>,
    /// Per chunk of [`CHUNK`] automata: whether it holds an automaton marked by the last
    /// [`HotChunks::mark_ends`] (all set when it marked nothing; empty, meaning every
    /// chunk, before the first and after [`HotChunks::forget_ends`]).
    pub(super) ends: Vec<bool>,
}

impl HotChunks {
    /// Marks the chunks of `len` pairs with a pair of an automaton of the zone
    /// `in_zone` (of `n` automata) as hot: those of a re-split. Every chunk is hot when
    /// the zone fills most of the specimen.
    pub(super) fn mark_pairs(
        &mut self,
        n: usize,
        len: usize,
        inc: &Incidence,
        in_zone: impl Fn(usize) -> bool + Sync,
    ) {
        let few = self.find_holding(n, &in_zone);
        reset(&mut self.hot, len, !few);
        if !few {
            return;
        }
        for a in zone_automata(&self.holds, n, &in_zone) {
            for &e in inc.of(a) {
                self.hot[(e >> 1) as usize / CHUNK] = true;
            }
        }
    }

    /// Marks which of the `n` automata have a pair that transmits force with an end in
    /// the zone `in_zone`, into `marked`, and their chunks as hot: the automata of a
    /// gather after a re-split. Returns false, marking nothing, when the zone fills most
    /// of the specimen (every chunk is then hot and each automaton checks its pairs).
    pub(super) fn mark_ends<D: Dim>(
        &mut self,
        inc: &Incidence,
        pairs: &Pairs<D>,
        in_zone: impl Fn(usize) -> bool + Sync,
        marked: &mut [bool],
    ) -> bool {
        let n = marked.len();
        let few = self.find_holding(n, &in_zone);
        reset(&mut self.ends, n, !few);
        if !few {
            return false;
        }
        marked.par_iter_mut().for_each(|m| *m = false);
        for a in zone_automata(&self.holds, n, &in_zone) {
            for &e in inc.of(a) {
                let k = (e >> 1) as usize;
                if pairs.active[k] {
                    for end in pairs.ij[k] {
                        marked[end as usize] = true;
                        self.ends[end as usize / CHUNK] = true;
                    }
                }
            }
        }
        true
    }

    /// Finds the chunks of the `n` automata that hold one of the zone (in parallel);
    /// returns whether they are few enough to mark through the incidence.
    fn find_holding(&mut self, n: usize, in_zone: &(impl Fn(usize) -> bool + Sync)) -> bool {
        let chunks = n.div_ceil(CHUNK);
        self.holds.resize(chunks, false);
        self.holds
            .par_iter_mut()
            .enumerate()
            .for_each(|(c, h)| *h = (c * CHUNK..n.min((c + 1) * CHUNK)).any(in_zone));
        let holding = self.holds.iter().filter(|&&h| h).count();
        holding as f64 <= MOSTLY_HOT * chunks as f64
    }

    /// Heap bytes, bytes.
    pub(super) fn heap_bytes(&self) -> usize {
        self.holds.capacity() + self.hot.capacity() + self.ends.capacity()
    }

    /// Whether the re-split must visit chunk `c` of pairs (every chunk before the first
    /// [`HotChunks::mark_pairs`]).
    #[inline]
    pub(super) fn visits(&self, c: usize) -> bool {
        self.hot.get(c).copied().unwrap_or(true)
    }

    /// Whether chunk `c` of automata holds an automaton marked by the last
    /// [`HotChunks::mark_ends`] (every chunk when it marked nothing, before the first and
    /// after [`HotChunks::forget_ends`]).
    #[inline]
    pub(super) fn holds_end(&self, c: usize) -> bool {
        self.ends.get(c).copied().unwrap_or(true)
    }

    /// Forgets the marked ends: every chunk of automata holds one until the next
    /// [`HotChunks::mark_ends`].
    pub(super) fn forget_ends(&mut self) {
        self.ends.clear();
    }
}

/// One flag, `hot`, per chunk of `len` items.
fn reset(flags: &mut Vec<bool>, len: usize, hot: bool) {
    flags.clear();
    flags.resize(len.div_ceil(CHUNK), hot);
}

/// The automata of the zone `in_zone` (of `n`), in the chunks that `holds` one.
fn zone_automata<'a>(
    holds: &'a [bool],
    n: usize,
    in_zone: &'a impl Fn(usize) -> bool,
) -> impl Iterator<Item = usize> + 'a {
    holds
        .iter()
        .enumerate()
        .filter(|(_, &h)| h)
        .flat_map(move |(c, _)| (c * CHUNK..n.min((c + 1) * CHUNK)).filter(|&a| in_zone(a)))
}
