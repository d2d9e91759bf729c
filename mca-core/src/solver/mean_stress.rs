//! The implicit pivot (mean-stress) coupling of a step (formulation 4).
//!
//! Unknowns are the pivot increments `dp_i`. With `a_ij = S_ij q0_ij / (d_p Omega_i)`
//! over the pairs that transmit force, `b_i = sum_j a_ij dr_ij / C_ij` and the series
//! weights `w`, the relation (4.2) is
//! `dp_i = b_i + c_i (sum_j a_ij w_i + z) dp_i + sum_j a_ij w_j c_j dp_j`,
//! where `z = 1/3` for the virtual `zz` face of plane strain (PE-3) and 0 otherwise.
//!
//! The off-diagonal coefficients `a_ij w_j c_j` do not change between sweeps: the first
//! pass of a step stores them, with the neighbour index, per incidence entry, so each
//! Jacobi sweep is one sparse matrix-vector product over the incidence. Both passes run
//! in parallel over automata, each writing only its own entries.
//!
//! Without switching (pairs never start or stop transmitting force) the coefficients
//! and the diagonal are the same every step: the first step stores them and each
//! further step only gathers the right-hand side, with `a_ij` recomputed from the pair
//! constants (the same operations as the first step, so the same values). Such kept
//! coefficients are stored as their distinct values, with an index into them packed into
//! the spare top bits of each entry's neighbour index (`CoefTable`; a lattice block has a
//! handful of distinct values): 4 bytes an entry instead of 12.

use super::config::{MeanStressScheme, PivotStart};
use super::par::{DisjointSlice, CHUNK};
use super::pivot_history::PivotHistory;
use super::Solver;
use crate::math::{Dim, Real};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;
use std::collections::HashMap;

/// Scratch of the pivot solve, reused every step.
#[derive(Clone, Debug, Default)]
pub(super) struct PivotWork {
    /// Right-hand side `b_i`, Pa.
    rhs: Vec<Real>,
    /// Diagonal factor `c_i (sum_j a_ij w_i + z)`.
    diag: Vec<Real>,
    /// Next iterate, Pa.
    next: Vec<Real>,
    /// Off-diagonal coefficient `a_ij w_j c_j` per incidence entry (0 for pairs that
    /// transmit no force); empty while `table` holds them.
    coef: Vec<Real>,
    /// Neighbour automaton per incidence entry; empty while `table` holds them.
    other: Vec<u32>,
    /// The coefficients kept between steps with the neighbours, as distinct values and
    /// one packed word per incidence entry (empty while `coef` and `other` hold them).
    table: CoefTable,
    /// Sum of the off-diagonal coefficients of each automaton, kept between steps when
    /// the coefficients are (empty otherwise).
    off: Vec<Real>,
    /// Upper bound of the spectral radius of the diagonal-solved sweep, for the
    /// Chebyshev scheme (0 until the coefficients are built).
    rho: Real,
    /// Whether `coef`, `other`, `diag` and `off` hold this solver's pairs.
    pub(super) fresh: bool,
    /// The corrections of the last steps, for the start of the sweeps (empty when they
    /// start from the local predictor).
    pub(super) history: PivotHistory,
}

impl PivotWork {
    /// Scratch for `n` automata.
    pub(super) fn new(n: usize) -> Self {
        PivotWork {
            rhs: vec![0.0; n],
            diag: vec![0.0; n],
            next: vec![0.0; n],
            coef: Vec::new(),
            table: CoefTable::default(),
            other: Vec::new(),
            off: Vec::new(),
            rho: 0.0,
            fresh: false,
            history: PivotHistory::default(),
        }
    }

    /// Heap bytes, bytes.
    pub(super) fn heap_bytes(&self) -> usize {
        (self.rhs.capacity()
            + self.diag.capacity()
            + self.next.capacity()
            + self.coef.capacity()
            + self.off.capacity())
            * size_of::<Real>()
            + self.other.capacity() * size_of::<u32>()
            + self.table.heap_bytes()
            + self.history.heap_bytes()
    }

    /// What a sweep reads besides the coefficients.
    fn matrix<'a>(&'a self, offsets: &'a [u32]) -> SweepMatrix<'a> {
        SweepMatrix {
            offsets,
            rhs: &self.rhs,
            diag: &self.diag,
        }
    }

    /// The coefficients built by the last full pass, when they are not kept as a table.
    fn full(&self) -> Full<'_> {
        Full {
            coef: &self.coef,
            other: &self.other,
        }
    }
}

/// Power iterations of the spectral bound of kept coefficients (built once).
const BOUND_ITERATIONS: u32 = 20;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// The pivot scheme the steps run: the configured one, with
    /// [`MeanStressScheme::Auto`] made concrete ([`MeanStressScheme::resolved`]).
    pub fn mean_stress_scheme(&self) -> MeanStressScheme {
        self.config.mean_stress.resolved(self.keeps_coefficients())
    }

    /// Whether the sweep coefficients stay valid between steps: a scene without
    /// switching (so without contacts) and not the explicit scheme, which needs the
    /// unscaled face factors and builds them every step.
    fn keeps_coefficients(&self) -> bool {
        !S::ACTIVE && !matches!(self.config.mean_stress, MeanStressScheme::Explicit)
    }

    /// Step 5: solves for the pivot increments into `automata.dpivot`; returns the
    /// number of sweeps made.
    pub(super) fn solve_pivot(&mut self) -> u32 {
        let n = self.automata.len();
        let z = if self.config.mode.has_virtual_zz() {
            1.0 / 3.0
        } else {
            0.0
        };
        let explicit = matches!(self.config.mean_stress, MeanStressScheme::Explicit);
        let keep = self.keeps_coefficients();
        let scheme = self.mean_stress_scheme();
        let warm = self.pivot_start() == PivotStart::Extrapolated;
        let w = &mut self.pivot_work;
        if warm {
            w.history.fit(n);
        } else {
            w.history.clear();
        }
        if keep && w.fresh {
            self.pivot_rhs(warm);
        } else {
            let ne = self.incidence.entries.len();
            w.rhs.resize(n, 0.0);
            w.diag.resize(n, 0.0);
            w.next.resize(n, 0.0);
            w.table = CoefTable::default();
            w.coef.resize(ne, 0.0);
            w.other.resize(ne, 0);
            w.off.resize(if keep { n } else { 0 }, 0.0);
            w.fresh = keep;
            let au = &self.automata;
            let p = &self.pairs;
            let consts = &self.consts;
            let inc = &self.incidence;
            let dpd = self.config.mode.pivot_dim();
            let offsets = &inc.offsets;
            // Each chunk of automata writes the entries of its own automata.
            let (coef_all, other_all, off_all) = (
                DisjointSlice::new(&mut w.coef[..]),
                DisjointSlice::new(&mut w.other[..]),
                DisjointSlice::new(&mut w.off[..]),
            );
            let slots = w.history.slots(warm);
            w.rhs
                .par_chunks_mut(CHUNK)
                .zip(w.diag.par_chunks_mut(CHUNK))
                .zip(w.next.par_chunks_mut(CHUNK))
                .enumerate()
                .for_each(|(c, ((rhs, diag), next))| {
                    let base = c * CHUNK;
                    let e0 = offsets[base] as usize;
                    let e1 = offsets[base + rhs.len()] as usize;
                    // SAFETY: the entry ranges of different automaton chunks are
                    // disjoint (the incidence offsets increase), and so are their
                    // automaton ranges.
                    let (coef, other) =
                        unsafe { (coef_all.range(e0, e1), other_all.range(e0, e1)) };
                    let off_kept = if keep {
                        unsafe { off_all.range(base, base + rhs.len()) }
                    } else {
                        Default::default()
                    };
                    // SAFETY: as above (automaton ranges).
                    let mut starts = unsafe { slots.range(base, rhs.len()) };
                    for l in 0..rhs.len() {
                        let a = base + l;
                        let ca = consts[au.material[a] as usize];
                        let inv = 1.0 / (dpd * au.volume[a]);
                        let mut b = 0.0;
                        let mut dsum = 0.0;
                        let mut theta = 0.0;
                        let mut off = 0.0;
                        for e in offsets[a] as usize..offsets[a + 1] as usize {
                            let ent = inc.entries[e];
                            let k = (ent >> 1) as usize;
                            let side = (ent & 1) as usize;
                            let o = p.ij[k][1 - side];
                            // The sweeps read `dp[o]` unchecked.
                            assert!((o as usize) < n, "pair {k} names automaton {o} of {n}");
                            other[e - e0] = o;
                            if !p.active[k] {
                                coef[e - e0] = 0.0;
                                continue;
                            }
                            let pc = p.constants(k);
                            let s = pc.area * pc.q0[side];
                            let (w_self, w_other) = if side == 0 {
                                (pc.weight, 1.0 - pc.weight)
                            } else {
                                (1.0 - pc.weight, pc.weight)
                            };
                            let dr_c = p.dr[k] / pc.compliance;
                            let si = s * inv;
                            b += si * dr_c;
                            dsum += si * w_self;
                            theta += s * dr_c / ca.two_g;
                            let cf = si * w_other * consts[au.material[o as usize] as usize].c;
                            coef[e - e0] = cf;
                            off += cf;
                        }
                        rhs[l] = b;
                        diag[l] = ca.c * (dsum + z);
                        if keep {
                            off_kept[l] = off;
                        }
                        next[l] = if explicit {
                            ca.k_d * theta / au.volume[a]
                        } else {
                            // Local predictor, exact for uniform increments: dp_j = dp_i.
                            starts.start(l, b / (1.0 - diag[l] - off))
                        };
                    }
                });
            if keep {
                if let Some(table) = CoefTable::of(&w.coef, &w.other, n) {
                    w.table = table;
                    w.coef = Vec::new();
                    w.other = Vec::new();
                }
            }
            if matches!(scheme, MeanStressScheme::Chebyshev { .. }) {
                // Kept coefficients: a tight bound, once. Rebuilt every step: the
                // row-sum bound of that step.
                let iters = if keep { BOUND_ITERATIONS } else { 0 };
                let w = &mut self.pivot_work;
                let m = w.matrix(&self.incidence.offsets);
                w.rho = if w.table.entries.is_empty() {
                    m.spectral_bound(&w.full(), iters)
                } else {
                    m.spectral_bound(&w.table, iters)
                };
            }
        }
        let w = &mut self.pivot_work;
        std::mem::swap(&mut self.automata.dpivot, &mut w.next);
        let sweeps = match scheme {
            MeanStressScheme::Auto => unreachable!("resolved above"),
            MeanStressScheme::Explicit => 0,
            MeanStressScheme::PredictorCorrector => {
                // One plain Jacobi sweep (the seed's corrector).
                self.sweep(Sweep::Plain);
                1
            }
            MeanStressScheme::Converged { tol, max_sweeps } => self.converge(tol, max_sweeps, 0.0),
            MeanStressScheme::Chebyshev { tol, max_sweeps } => {
                let rho = self.pivot_work.rho;
                self.converge(tol, max_sweeps, rho)
            }
        };
        if warm {
            self.pivot_work.history.finish(&self.automata.dpivot);
        }
        sweeps
    }

    /// Where the sweeps of a step start: the configured start for the schemes that
    /// sweep to convergence, the local predictor for the others.
    pub fn pivot_start(&self) -> PivotStart {
        match self.mean_stress_scheme() {
            MeanStressScheme::Converged { .. } | MeanStressScheme::Chebyshev { .. } => {
                self.config.pivot_start
            }
            _ => PivotStart::Local,
        }
    }

    /// Diagonal-solved sweeps until the largest change is at most `tol` times the
    /// largest value, or `max_sweeps`; returns the sweeps made. With a spectral bound
    /// `0 < rho < 1` of the sweep, every sweep after the first is Chebyshev-extrapolated
    /// (Golub and Varga's semi-iteration on `[-rho, rho]`): `x_{k+1} = omega_{k+1}
    /// (G x_k + g - x_{k-1}) + x_{k-1}`, `omega_2 = 1 / (1 - rho^2 / 2)`,
    /// `omega_{k+1} = 1 / (1 - rho^2 omega_k / 4)`. Should a change more than double
    /// (the bound failed), the rest of the step sweeps without extrapolation.
    pub(super) fn converge(&mut self, tol: Real, max_sweeps: u32, rho: Real) -> u32 {
        let mut accelerate = rho > 0.0 && rho < 1.0;
        let mut omega: Real = 1.0;
        let mut last = Real::INFINITY;
        let mut sweeps = 0;
        while sweeps < max_sweeps {
            let (change, scale) = if accelerate && sweeps > 0 {
                omega = if sweeps == 1 {
                    1.0 / (1.0 - 0.5 * rho * rho)
                } else {
                    1.0 / (1.0 - 0.25 * rho * rho * omega)
                };
                self.sweep(Sweep::Extrapolated(omega))
            } else {
                self.sweep(Sweep::Solved)
            };
            sweeps += 1;
            if change <= tol * scale || scale == 0.0 {
                break;
            }
            if change > 2.0 * last {
                accelerate = false;
            }
            last = change;
        }
        sweeps
    }

    /// The right-hand side `b_i` and the start of the sweeps of every automaton: the
    /// local predictor, extrapolated with the last corrections when `warm` (the
    /// coefficients are those of the last full pass, whose factors `a_ij` this
    /// recomputes with the same operations).
    fn pivot_rhs(&mut self, warm: bool) {
        let w = &mut self.pivot_work;
        let slots = w.history.slots(warm);
        let p = &self.pairs;
        let inc = &self.incidence;
        let volume = &self.automata.volume;
        let dpd = self.config.mode.pivot_dim();
        let (diag, off) = (&w.diag, &w.off);
        // With uniform pairs, neither flags nor classes are read.
        let uniform = p.uniform();
        w.rhs
            .par_chunks_mut(CHUNK)
            .zip(w.next.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, (rhs, next))| {
                let base = c * CHUNK;
                // SAFETY: each chunk takes its own automaton range.
                let mut starts = unsafe { slots.range(base, rhs.len()) };
                for l in 0..rhs.len() {
                    let a = base + l;
                    let (lo, hi) = (inc.offsets[a] as usize, inc.offsets[a + 1] as usize);
                    let inv = 1.0 / (dpd * volume[a]);
                    let mut b = 0.0;
                    for &ent in &inc.entries[lo..hi] {
                        let k = (ent >> 1) as usize;
                        let pc = match uniform {
                            Some(u) => u,
                            None if !p.active[k] => continue,
                            None => p.constants(k),
                        };
                        let si = pc.area * pc.q0[(ent & 1) as usize] * inv;
                        if si == 0.0 {
                            continue;
                        }
                        b += si * (p.dr[k] / pc.compliance);
                    }
                    rhs[l] = b;
                    next[l] = starts.start(l, b / (1.0 - diag[a] - off[a]));
                }
            });
    }

    /// One Jacobi sweep from `automata.dpivot` into it. Returns the largest change and
    /// the largest new value, Pa.
    fn sweep(&mut self, kind: Sweep) -> (Real, Real) {
        let w = &mut self.pivot_work;
        let mut next = std::mem::take(&mut w.next);
        let m = w.matrix(&self.incidence.offsets);
        let dp = &self.automata.dpivot;
        let (change, scale) = if w.table.entries.is_empty() {
            m.sweep_kind(kind, dp, &mut next, &w.full())
        } else {
            m.sweep_kind(kind, dp, &mut next, &w.table)
        };
        w.next = std::mem::replace(&mut self.automata.dpivot, next);
        (change, scale)
    }
}

/// What a sweep computes from the iterate `dp`.
#[derive(Clone, Copy, Debug)]
enum Sweep {
    /// `b + diag dp + off` (the seed's corrector).
    Plain,
    /// Diagonal-solved: `(b + off) / (1 - diag)`.
    Solved,
    /// The diagonal-solved sweep extrapolated from the iterate before `dp` with the
    /// Chebyshev factor `omega`.
    Extrapolated(Real),
}

/// What a sweep reads besides the coefficients.
struct SweepMatrix<'a> {
    offsets: &'a [u32],
    rhs: &'a [Real],
    diag: &'a [Real],
}

impl SweepMatrix<'_> {
    /// One sweep of `kind` from `dp` into `next` (which holds the iterate before `dp`
    /// for an extrapolated one); returns the largest change and the largest new value,
    /// Pa.
    fn sweep_kind(
        &self,
        kind: Sweep,
        dp: &[Real],
        next: &mut [Real],
        coef: &(impl Coefficients + ?Sized),
    ) -> (Real, Real) {
        match kind {
            Sweep::Plain => self.sweep::<false, false>(1.0, dp, next, coef),
            Sweep::Solved => self.sweep::<false, true>(1.0, dp, next, coef),
            Sweep::Extrapolated(omega) => self.sweep::<true, true>(omega, dp, next, coef),
        }
    }

    /// One sweep from `dp` into `next` with the off-diagonal coefficients `coef`,
    /// diagonal-solved when `SOLVED`; with `EXTRAPOLATE`, `next` holds the iterate before
    /// `dp` and receives `omega (sweep - next) + next`. Returns the largest change and
    /// the largest new value, Pa.
    #[inline(always)]
    fn sweep<const EXTRAPOLATE: bool, const SOLVED: bool>(
        &self,
        omega: Real,
        dp: &[Real],
        next: &mut [Real],
        coef: &(impl Coefficients + ?Sized),
    ) -> (Real, Real) {
        let SweepMatrix { offsets, rhs, diag } = *self;
        // What `row_dot` relies on: the neighbours name automata (checked as they are
        // built) and `dp` has one entry per automaton.
        assert_eq!(
            dp.len() + 1,
            offsets.len(),
            "one pivot increment per automaton"
        );
        assert_eq!(
            coef.entries(),
            offsets[dp.len()] as usize,
            "one neighbour per entry"
        );
        next.par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, out)| {
                let base = c * CHUNK;
                let mut change: Real = 0.0;
                let mut scale: Real = 0.0;
                for (l, o) in out.iter_mut().enumerate() {
                    let a = base + l;
                    let (lo, hi) = (offsets[a] as usize, offsets[a + 1] as usize);
                    // SAFETY: every neighbour names an automaton, so it is below
                    // `dp.len()` (asserted above and in `solve_pivot`).
                    let s = unsafe { coef.row_dot(lo..hi, dp) };
                    let mut next = if SOLVED {
                        (rhs[a] + s) / (1.0 - diag[a])
                    } else {
                        rhs[a] + diag[a] * dp[a] + s
                    };
                    if EXTRAPOLATE {
                        let before = *o;
                        next = omega * (next - before) + before;
                    }
                    change = change.max((next - dp[a]).abs());
                    scale = scale.max(next.abs());
                    *o = next;
                }
                (change, scale)
            })
            .reduce(|| (0.0, 0.0), |x, y| (x.0.max(y.0), x.1.max(y.1)))
    }
}

impl SweepMatrix<'_> {
    /// An upper bound of the spectral radius of the diagonal-solved sweep matrix
    /// `G_ij = coef_ij / (1 - diag_i)`: the Collatz-Wielandt bound
    /// `max_i (|G| x)_i / x_i`, which holds for every positive `x` (Perron-Frobenius),
    /// after `iters` power iterations of `|G|` from `x = 1` (with `iters = 0`, the
    /// largest row sum of `|G|`). Deterministic on any thread count.
    fn spectral_bound(&self, coef: &(impl Coefficients + ?Sized), iters: u32) -> Real {
        let n = self.rhs.len();
        let row = |a: usize, x: &(dyn Fn(usize) -> Real + Sync)| {
            let (lo, hi) = (self.offsets[a] as usize, self.offsets[a + 1] as usize);
            coef.row_abs_dot(lo..hi, x) / (1.0 - self.diag[a]).abs()
        };
        let max = |a: Real, b: Real| if a >= b || b.is_nan() { a.max(b) } else { b };
        if iters == 0 {
            // The row sums: no vector needed (this runs every step with switching).
            return (0..n)
                .into_par_iter()
                .map(|a| row(a, &|_| 1.0))
                .reduce(|| 0.0, max);
        }
        let mut x = vec![1.0; n];
        let mut y = vec![0.0; n];
        for _ in 0..iters {
            y.par_iter_mut()
                .enumerate()
                .for_each(|(a, y)| *y = row(a, &|j| x[j]));
            let top = y.par_iter().copied().reduce(|| 0.0, max);
            if !(top > 0.0 && top.is_finite()) {
                break;
            }
            // Positive, so that the bound holds.
            x.par_iter_mut()
                .zip(&y)
                .for_each(|(x, y)| *x = y / top + 1e-3);
        }
        (0..n)
            .into_par_iter()
            .map(|a| row(a, &|j| x[j]) / x[a])
            .reduce(|| 0.0, max)
    }
}

/// Off-diagonal coefficients and neighbours by incidence entry.
trait Coefficients: Sync {
    /// Number of entries.
    fn entries(&self) -> usize;
    /// `sum_e coef_e dp[other_e]` over the entries `range` (in order), Pa. The values
    /// are read unchecked: the sweeps are about a tenth faster without
    /// the two bounds checks per entry.
    ///
    /// # Safety
    ///
    /// Every neighbour of the entries is below `dp.len()`.
    unsafe fn row_dot(&self, range: std::ops::Range<usize>, dp: &[Real]) -> Real;
    /// `sum_e |coef_e| x(other_e)` over the entries `range`.
    fn row_abs_dot(&self, range: std::ops::Range<usize>, x: &dyn Fn(usize) -> Real) -> Real;
}

/// One coefficient and one neighbour index per entry (12 bytes an entry): the
/// coefficients a pass builds every step, or kept ones that do not fit a [`CoefTable`].
struct Full<'a> {
    coef: &'a [Real],
    other: &'a [u32],
}

impl Coefficients for Full<'_> {
    fn entries(&self) -> usize {
        debug_assert_eq!(self.coef.len(), self.other.len());
        self.other.len()
    }

    #[inline(always)]
    unsafe fn row_dot(&self, range: std::ops::Range<usize>, dp: &[Real]) -> Real {
        let mut s = 0.0;
        for (cf, &j) in self.coef[range.clone()].iter().zip(&self.other[range]) {
            // SAFETY: `j < dp.len()` (the caller's contract).
            s += cf * unsafe { dp.get_unchecked(j as usize) };
        }
        s
    }

    fn row_abs_dot(&self, range: std::ops::Range<usize>, x: &dyn Fn(usize) -> Real) -> Real {
        self.coef[range.clone()]
            .iter()
            .zip(&self.other[range])
            .map(|(cf, &j)| cf.abs() * x(j as usize))
            .sum()
    }
}

impl Coefficients for CoefTable {
    fn entries(&self) -> usize {
        self.entries.len()
    }

    #[inline(always)]
    unsafe fn row_dot(&self, range: std::ops::Range<usize>, dp: &[Real]) -> Real {
        let mut s = 0.0;
        for &e in &self.entries[range] {
            let (i, j) = self.unpack(e);
            // SAFETY: every value index is below `values.len()` (`CoefTable::of` pushes
            // a value before handing out its index, and nothing else writes them);
            // `j < dp.len()` (the caller's contract).
            s += unsafe { self.values.get_unchecked(i) * dp.get_unchecked(j) };
        }
        s
    }

    fn row_abs_dot(&self, range: std::ops::Range<usize>, x: &dyn Fn(usize) -> Real) -> Real {
        self.entries[range]
            .iter()
            .map(|&e| {
                let (i, j) = self.unpack(e);
                self.values[i].abs() * x(j)
            })
            .sum()
    }
}

/// Coefficients kept between steps as their distinct values (bit for bit), with each
/// entry's neighbour and value index packed in one 32-bit word: the neighbour in the
/// low `shift` bits (as many as the automaton count needs), the value index in the
/// rest. A lattice block has a handful of distinct coefficients, so each sweep streams
/// 4 bytes an entry instead of 12.
#[derive(Clone, Debug, Default)]
struct CoefTable {
    /// The distinct coefficients.
    values: Vec<Real>,
    /// Neighbour and value index per incidence entry.
    entries: Vec<u32>,
    /// Bits of the neighbour index.
    shift: u32,
}

impl CoefTable {
    /// The table of the coefficients `coef` and neighbours `other` (each below `n`), or
    /// `None` when the distinct values need more index bits than `n` leaves.
    fn of(coef: &[Real], other: &[u32], n: usize) -> Option<Self> {
        let shift = usize::BITS - n.saturating_sub(1).leading_zeros();
        if shift > u32::BITS {
            return None;
        }
        let room = 1u64 << (u32::BITS - shift);
        let mut values = Vec::new();
        let mut slot: HashMap<u64, u32> = HashMap::new();
        let mut entries = Vec::with_capacity(coef.len());
        let mut last: Option<(u64, u32)> = None;
        for (c, &j) in coef.iter().zip(other) {
            debug_assert!((j as usize) < n);
            let bits = c.to_bits();
            let i = match last {
                Some((b, i)) if b == bits => i,
                _ => match slot.get(&bits) {
                    Some(&i) => i,
                    None => {
                        if values.len() as u64 >= room {
                            return None;
                        }
                        let i = values.len() as u32;
                        values.push(*c);
                        slot.insert(bits, i);
                        i
                    }
                },
            };
            last = Some((bits, i));
            // `i < room`: nothing of `i` is lost off the top.
            entries.push(((u64::from(i) << shift) as u32) | j);
        }
        Some(CoefTable {
            values,
            entries,
            shift,
        })
    }

    /// The value index and the neighbour of a packed entry.
    #[inline(always)]
    fn unpack(&self, e: u32) -> (usize, usize) {
        let e = u64::from(e);
        (
            (e >> self.shift) as usize,
            (e & ((1 << self.shift) - 1)) as usize,
        )
    }

    /// Heap bytes, bytes.
    fn heap_bytes(&self) -> usize {
        self.values.capacity() * size_of::<Real>() + self.entries.capacity() * size_of::<u32>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficient_table_keeps_every_bit_and_gives_up_when_the_index_bits_run_out() {
        let coef = [1.5, -0.0, 0.0, 1.5, 2.0e-9, -0.0, 1.5];
        let other = [2, 0, 1, 1, 0, 2, 0];
        let t = CoefTable::of(&coef, &other, 3).expect("seven values fit");
        assert_eq!((t.values.len(), t.shift), (4, 2));
        for ((c, &j), &e) in coef.iter().zip(&other).zip(&t.entries) {
            let (i, jt) = t.unpack(e);
            assert_eq!(t.values[i].to_bits(), c.to_bits());
            assert_eq!(jt, j as usize);
        }
        let dp = [3.0, 5.0, 7.0];
        let full = Full {
            coef: &coef,
            other: &other,
        };
        // SAFETY: every neighbour is below 3.
        let (a, b) = unsafe { (full.row_dot(0..7, &dp), t.row_dot(0..7, &dp)) };
        assert_eq!(a.to_bits(), b.to_bits());
        assert_eq!(
            full.row_abs_dot(2..6, &|j| dp[j]).to_bits(),
            t.row_abs_dot(2..6, &|j| dp[j]).to_bits()
        );
        // 2^30 + 1 automata leave one index bit (two values), 2^31 + 1 none (one value);
        // the largest neighbour survives the packing.
        for (n, room) in [((1usize << 30) + 1, 2), ((1usize << 31) + 1, 1)] {
            let top = (n - 1) as u32;
            let values: Vec<Real> = (0..=room).map(|v| v as Real).collect();
            let ends = vec![top; values.len()];
            assert!(CoefTable::of(&values, &ends, n).is_none(), "{n}");
            let t = CoefTable::of(&values[..room], &ends[..room], n).expect("fits");
            for (l, &e) in t.entries.iter().enumerate() {
                assert_eq!(t.unpack(e), (l, top as usize));
            }
        }
    }

    /// The spectral bound is above the spectral radius of the sweep matrix (measured by
    /// power iteration of the sweep itself) and tightens with power iterations, on an
    /// irregular sparse matrix with coefficients of both signs.
    #[test]
    fn spectral_bound_is_above_the_spectral_radius_and_tightens() {
        let n = 60;
        let mut seed = 12345u64;
        let mut rand = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as Real / (1u64 << 53) as Real
        };
        let (mut offsets, mut other, mut coef) = (vec![0u32], Vec::new(), Vec::new());
        for a in 0..n {
            for _ in 0..2 + (rand() * 6.0) as usize {
                other.push(((a + 1 + (rand() * (n - 1) as Real) as usize) % n) as u32);
                coef.push((rand() - 0.3) * 0.2);
            }
            offsets.push(other.len() as u32);
        }
        let diag: Vec<Real> = (0..n).map(|_| 0.3 * rand()).collect();
        let rhs = vec![0.0; n];
        let m = SweepMatrix {
            offsets: &offsets,
            rhs: &rhs,
            diag: &diag,
        };
        let full = Full {
            coef: &coef,
            other: &other,
        };
        let rows = m.spectral_bound(&full, 0);
        let tight = m.spectral_bound(&full, BOUND_ITERATIONS);
        // With b = 0 a sweep is x -> G x: the mean growth of |x| per sweep tends to the
        // spectral radius.
        let mut x: Vec<Real> = (0..n).map(|_| rand() - 0.5).collect();
        let mut next = vec![0.0; n];
        let mut log_growth = 0.0;
        for k in 0..400 {
            m.sweep::<false, true>(1.0, &x, &mut next, &full);
            let after = next.iter().map(|a| a * a).sum::<Real>().sqrt();
            if k >= 300 {
                log_growth += after.ln();
            }
            x.iter_mut().zip(&next).for_each(|(x, y)| *x = y / after);
        }
        let radius = (log_growth / 100.0).exp();
        assert!(radius > 0.05, "a coupled matrix: {radius}");
        assert!(radius <= tight, "radius {radius} above the bound {tight}");
        assert!(
            tight < 0.95 * rows,
            "power iterations tighten {rows} -> {tight}"
        );
    }
}
