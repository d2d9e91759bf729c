//! Step 6: the consistent radial return (formulation 6.1-6.3) with one shared force per
//! pair (Newton's third law).
//!
//! Pass 0 is the radial return of every automaton's trial stress `sigma^tr_i` (6.1):
//! the factor `M_0` and the state (equivalent plastic strain). The first re-split
//! starts from `M = 1 - r (1 - M_0)`, with `r` the automaton's ratio
//! `(1 - M) / (1 - M_0)` of converged to pass-0 factor in its last yielding step
//! ([`PlasticIteration::predict`]; `r = 1`, i.e. `M_0`, before that, without the
//! prediction, and for the single corrector pass). Under steady loading `r` changes
//! little from step to step, so the iteration starts near its fixed point: on the
//! fully yielding bench block 7.4 passes per yielding step instead of 20 (at
//! `tol = 1e-6`; 4.4 at the default 1e-5). Then the corrector iterates:
//!
//! 1. re-split every pair touching an automaton with `M < 1` from its start-of-step
//!    values with the secant side stiffnesses `2 G M` and the side pivots `p_3` (6.3)
//!    (`resplit_pairs`): one shared force per pair;
//! 2. gather the stress `sigma_i` of every automaton with a re-split pair (5.1) and its
//!    face frame `F_i = sum_j S q0 / Omega n (x) n` (`zz = 1` for the virtual face of
//!    PE-3; `F = I` for a complete neighbourhood, by (C));
//! 3. recover the automaton's consistent trial stress: the side law of (6.3) is the
//!    radial map `p_3 + M (t - p_3)` of each side's elastic trial `t` for the side's
//!    share of the face deformation, so the gathered trial is
//!    `T_i = p_3 F + (sigma_i - p_3 F) / M` (the predictor's `sigma^tr_i` at pass 0);
//! 4. return `T_i` from the start-of-step state (6.1): new state and the returned
//!    deviator `M_rr dev T_i`; the residual is the relative difference between
//!    `|dev sigma_i|` and `M_rr |dev T_i|` (for von Mises, between `sigma_int` and the
//!    current yield stress `sigma_y`; 0 for an elastic automaton with `M = 1`);
//! 5. stop when the largest residual is at most `tol` ([`PlasticIteration`], default
//!    1e-5) or after `max_passes` re-splits (default 50); otherwise move `p_3`
//!    towards `mean(T_i)` by `2 M / (1 + M)` of the way (`relaxed_pivot`: the plain
//!    substitution oscillates with growing amplitude where `M` is small) and take the
//!    plain update `g_i`, the `M` for which the gathered
//!    deviator `dev(p_3 F) + M dev(T_i - p_3 F)` has the returned magnitude
//!    (`g = M_rr` for a complete neighbourhood; a quadratic in `M` at free surfaces,
//!    where `dev F != 0`; where that has no root in `(0, 1]`, because the pivot's own
//!    part `p_3 dev F` already exceeds the returned magnitude, `g = M_rr` and the pivot
//!    moves towards the one for which the map reaches it, `surface_pivot`), mix it
//!    with the two previous passes (Anderson(2):
//!    `M + f - gamma_1 (dM_1 + df_1) - gamma_2 (dM_2 + df_2)`, `f = g - M`,
//!    `df_1 = f - f'`, `df_2 = f' - f''` and `dM` alike over the last passes, with the
//!    two coefficients shared by all yielding automata: the least-squares `gamma` of
//!    `|f - gamma_1 df_1 - gamma_2 df_2|`, one coefficient `df_1.f / df_1.df_1` after a
//!    single previous pass or when the 2 x 2 system is singular), and go to 1.
//!
//! Convergence: the fixed point is contracting but slowly (measured factor 0.6-0.8 per
//! plain pass on coarse specimens: a face between a yielding and an elastic side is out
//! of balance by `(1 - M) sigma^n`, a whole-stress quantity, so the re-split moves a
//! strain comparable to the step's increment, and the neighbours' factors follow).
//! The Anderson(1) mixing about halved the passes: 10-18 per yielding step on average
//! for `tol = 1e-6` on the yield-surface property test (plain: 14-35); the second
//! history entry saves a further 11-16 % on the bench blocks (8.3 -> 7.4 and 14.1 ->
//! 11.8 passes with the predicted start, `tol = 1e-6`). At the default `tol = 1e-5`
//! the bench blocks need 4.4 and 8.6 passes, the yield-surface property tests 4.1-6.0.
//!
//! Why a single pass is not enough: where neighbours yield differently (`M_i != M_j`)
//! the re-split moves face deformation to the weaker side, so the trial stress that
//! the returned forces come from is no longer the predictor's, and the recomputed
//! stress lands outside the surface (up to 3-4 % of `sigma_y` on coarse dynamically
//! loaded specimens). The fixed point on `(M, p_3)` is the return of the trial that
//! belongs to the final split: at convergence every automaton's gathered deviator has
//! the magnitude of its own radial return, `sigma_int = sigma_y(eps_p_n+1)` within `tol`
//! for yielding automata, and `Delta eps_p = (sigma_int(T) - sigma_int)/(3 G)` (6.4).
//! The return changes no mean stress: with `p_3 = mean(T_i)` (the fixed point of its
//! relaxed update) the radial map keeps the mean of the consistent trial (exactly for
//! complete neighbourhoods). The pivot
//! increments `Delta p` of the elastic predictor (4.2) are not re-solved (the
//! `4.2 <-> 6` coupling is not iterated): the deformation moved between the sides of a
//! face changes their volumetric strains, and hence the consistent trials' means, in
//! the elastic side law with the predictor's `Delta p`.
//!
//! Every pass runs in parallel (over pairs or automata), each index written by one
//! task; works are summed per fixed chunk and then over chunks in order, and the
//! residual is a maximum, so results do not depend on the thread count. Elastic steps
//! (no automaton yields at pass 0) stop after pass 0.

use super::gather::gather_one;
use super::par::CHUNK;
use super::state::zz_of;
use super::Solver;
use crate::material::StressMode;
use crate::math::{Dim, Real, Sym3, SymTensor};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;

use super::config::PlasticIteration;
use super::plastic_zone::HotChunks;
use crate::error::{Error, Result};

/// Residual above which a growing return counts as diverged: a gathered equivalent
/// stress off its returned one by more than itself.
const DIVERGED: Real = 1.0;

/// Growth over the step's smallest residual beyond which a residual above [`DIVERGED`]
/// counts as diverged. Measured on a step that diverged before the side pivot was
/// relaxed (plane strain, `nu = -0.3`, trial stresses far beyond the yield stress): the
/// residual fell to 0.055 at pass 10, then grew every few passes, past 1 at pass 33 and
/// to 15 at pass 50, after which the run blew up. With the relaxation that step
/// converges, and with the surface pivot (`surface_pivot`) so does a step at a thousand
/// times yield; returns still diverge at about ten thousand times.
const DIVERGED_GROWTH: Real = 10.0;

/// The last two corrector passes of an automaton, for the Anderson mixing of its
/// factor `M`: the last pass first, then the pass before. 40 bytes.
#[derive(Clone, Copy, Debug)]
pub(super) struct AndersonHistory {
    /// `M` of the two passes.
    m: [Real; 2],
    /// The plain-update differences `f = g - M` of the two passes.
    f: [Real; 2],
    /// The pass (of `pass_clock`) of the last entry in the low 63 bits; the top bit is
    /// set when the entry before is from the pass just before it.
    stamp: u64,
}

/// The top bit of [`AndersonHistory::stamp`].
const CHAINED: u64 = 1 << 63;

impl Default for AndersonHistory {
    /// No passes: stamp 0, which a running clock (starting at 1) never takes as a
    /// previous pass of the same step.
    fn default() -> Self {
        AndersonHistory {
            m: [1.0; 2],
            f: [0.0; 2],
            stamp: 0,
        }
    }
}

impl AndersonHistory {
    /// The pass of the last entry.
    #[inline]
    fn at(&self) -> u64 {
        self.stamp & !CHAINED
    }

    /// Whether the entry before the last is from the pass just before it.
    #[inline]
    fn chained(&self) -> bool {
        self.stamp & CHAINED != 0
    }

    /// Records pass `clock`'s `m` and `f`; the last entry becomes the one before.
    #[inline]
    fn push(&mut self, m: Real, f: Real, clock: u64) {
        let chained = if self.at() + 1 == clock { CHAINED } else { 0 };
        *self = AndersonHistory {
            m: [m, self.m[0]],
            f: [f, self.f[0]],
            stamp: clock | chained,
        };
    }
}

/// Scratch of the consistent return, sized with the solver (empty for elastic models),
/// so a step allocates nothing.
#[derive(Clone, Debug)]
pub(super) struct PlasticWork<St> {
    /// Start-of-step state of each owned automaton.
    pub(super) state0: Vec<St>,
    /// Trial `sigma_zz` of plane strain (PE-3), Pa (empty in other stress modes).
    pub(super) szz_trial: Vec<Real>,
    /// Pivot `p_3` of each automaton's side law in the split its pairs' current values
    /// were made with (owned and ghost copies; with `automata.return_factor`, its `M`,
    /// which is 1 for the elastic update), Pa.
    pub(super) pivot3: Vec<Real>,
    /// Each automaton's `M` and `p_3` (Pa) for the next re-split: the pass-0 ones, then
    /// the plain update of the last pass (`gather_and_return`), then the mixed one
    /// (`commit_return`).
    pub(super) next: Vec<(Real, Real)>,
    /// Anderson history of each owned automaton.
    pub(super) history: Vec<AndersonHistory>,
    /// Running count of corrector passes (the Anderson history's clock).
    pub(super) pass_clock: u64,
    /// Whether the automaton has a pair re-split this step.
    pub(super) affected: Vec<bool>,
    /// Per automaton: whether it had `M < 1` in a re-split of this step (so its pairs
    /// have been re-split).
    pub(super) yielded: Vec<bool>,
    /// Per chunk: the largest residual and the five sums of the Anderson coefficients
    /// (`df_1.f`, `df_1.df_1`, `df_1.df_2`, `df_2.df_2`, `df_2.f`).
    pub(super) residual: Vec<[Real; 6]>,
    /// The chunks of pairs or automata a pass visits (the plastic zone's).
    pub(super) zone: HotChunks,
    /// Whether passes skip the chunks outside the plastic zone (off only to test that
    /// the skip changes nothing).
    pub(super) skip_cold: bool,
    /// Pass-0 factor `M_0` of each owned automaton in this step.
    pub(super) m0: Vec<Real>,
    /// Per owned automaton: the ratio `(1 - M) / (1 - M_0)` of its converged to its
    /// pass-0 factor in the last step in which it yielded at pass 0 (1 before that). It
    /// predicts the first re-split's factor; carried between steps (and checkpoints).
    pub(super) return_ratio: Vec<Real>,
}

impl<St: Copy + Default> PlasticWork<St> {
    /// Scratch for `n` automata; empty when `plastic` is false. The trial `sigma_zz` is
    /// kept with the `virtual_zz` face of plane strain only.
    pub(super) fn new(plastic: bool, virtual_zz: bool, n: usize) -> Self {
        let n = if plastic { n } else { 0 };
        PlasticWork {
            state0: vec![St::default(); n],
            szz_trial: vec![0.0; if virtual_zz { n } else { 0 }],
            pivot3: vec![0.0; n],
            next: vec![(1.0, 0.0); n],
            history: vec![AndersonHistory::default(); n],
            // Starts at 1: a zero stamp (a fresh or restored solver) never counts as
            // the previous pass, so the mixing only uses passes of the same step.
            pass_clock: 1,
            affected: vec![false; n],
            yielded: vec![false; n],
            residual: Vec::with_capacity(n.div_ceil(CHUNK)),
            zone: HotChunks::default(),
            skip_cold: true,
            m0: vec![1.0; n],
            return_ratio: vec![1.0; n],
        }
    }

    /// Sizes the scratch for `n` automata (allocates only when they grew) and forgets
    /// the re-splits of the last step.
    fn fit(&mut self, n: usize) {
        self.yielded.clear();
        self.yielded.resize(n, false);
        self.state0.resize(n, St::default());
        if !self.szz_trial.is_empty() {
            self.szz_trial.resize(n, 0.0);
        }
        self.pivot3.resize(n, 0.0);
        self.next.resize(n, (1.0, 0.0));
        self.history.resize(n, AndersonHistory::default());
        self.affected.resize(n, false);
        self.m0.resize(n, 1.0);
        self.return_ratio.resize(n, 1.0);
        // The per-chunk results of the return pass (filled by `collect_into_vec`).
        let chunks = n.div_ceil(CHUNK);
        if self.residual.capacity() < chunks {
            self.residual.reserve(chunks - self.residual.len());
        }
    }

    /// Records the split just made with `next`: each automaton's `M` (into `rf`) and
    /// `p_3`, and whether it has yielded in a re-split of this step. Only the chunks
    /// whose `next` may have changed are visited (after the first re-split of a step,
    /// those of the last gather's marked ends): the others would write what they hold.
    pub(super) fn record_split(&mut self, rf: &mut [Real]) {
        let next = &self.next;
        let zone = &self.zone;
        (
            rf.par_chunks_mut(CHUNK),
            self.pivot3.par_chunks_mut(CHUNK),
            self.yielded.par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(c, (rf, pivot3, yielded))| {
                if !zone.holds_end(c) {
                    return;
                }
                for l in 0..rf.len() {
                    let (m, p3) = next[c * CHUNK + l];
                    (rf[l], pivot3[l]) = (m, p3);
                    yielded[l] |= m < 1.0;
                }
            });
    }

    /// Heap bytes, bytes.
    pub(super) fn heap_bytes(&self) -> usize {
        fn cap<T>(v: &Vec<T>) -> usize {
            v.capacity() * size_of::<T>()
        }
        cap(&self.state0)
            + cap(&self.szz_trial)
            + cap(&self.pivot3)
            + cap(&self.next)
            + cap(&self.history)
            + cap(&self.affected)
            + cap(&self.yielded)
            + cap(&self.residual)
            + self.zone.heap_bytes()
            + cap(&self.m0)
            + cap(&self.return_ratio)
    }
}

/// `|dev s|`, the Frobenius norm of the 3D deviator, Pa.
#[inline]
fn dev_norm(s: &Sym3) -> Real {
    let d = s.deviator();
    d.ddot(&d).sqrt()
}

/// The factor of the first re-split for the pass-0 factor `m0` of a step, predicted
/// with the automaton's last converged ratio `(1 - M) / (1 - M_0)`: `1 - ratio (1 - m0)`,
/// the ratio clamped to `[1/4, 4]` and the factor to `[m0 / 2, 1)`; `m0` itself without a
/// ratio or for an automaton that does not yield (`m0 = 1`).
///
/// The prediction only starts the corrector's fixed-point iteration nearer its end
/// (quasi-static loading changes the ratio little from step to step): the converged
/// factors are the same within the corrector's tolerance. It stays below 1 when `m0`
/// is, so the automaton's pairs are re-split in the first pass.
#[inline]
fn predicted_factor(m0: Real, ratio: Option<Real>) -> Real {
    match ratio {
        Some(r) if m0 < 1.0 && r.is_finite() => {
            let m = (1.0 - r.clamp(0.25, 4.0) * (1.0 - m0)).max(0.5 * m0);
            if m < 1.0 {
                m
            } else {
                m0
            }
        }
        _ => m0,
    }
}

/// The factor `M` in `(0, 1]` for which `|a + M b| = t` (`a`, `b` deviators, `t` the
/// returned deviator magnitude, Pa); `None` when the equation has no root there (or `b`
/// vanishes).
#[inline]
fn surface_root(a: &Sym3, b: &Sym3, t: Real) -> Option<Real> {
    let (aa, ab, bb) = (a.ddot(a), a.ddot(b), b.ddot(b));
    if bb.is_nan() || bb <= 0.0 {
        return None;
    }
    let disc = ab * ab - bb * (aa - t * t);
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let m = (disc.sqrt() - ab) / bb;
    (m > 0.0 && m <= 1.0).then_some(m)
}

/// The side pivot, Pa, for which the trial `t` (Pa) mapped with its own return factor
/// `m` (`p F + m (t - p F)`, `f` the face frame) has the returned deviator `m |dev t|`:
/// of the two roots, 0 and `-2 m (dev F : dev t) / ((1 - m) |dev F|^2)`, the one nearer
/// `p3` (the trial's mean).
///
/// For an automaton at a free surface (`dev F != 0`) whose trial mean is many times the
/// yield stress, the pivot's own part `p3 dev F` of the gathered deviator can exceed the
/// returned magnitude, and then no factor reaches the yield surface: the return stalled
/// there with residuals up to 0.85 (16 violent random states at `sigma_y = 1e-4 E`). A
/// face set with free faces cannot carry such a mean stress on the yield surface (as a
/// plane-stress point cannot), so the pivot is lowered to the nearest one that can: the
/// automaton then loses part of its mean stress in the return, the price of a step that
/// loads a free surface that far beyond yield. With it the largest residual of those
/// states fell to 0.068 and their unconverged steps from 21 to 14. It acts only where
/// the quadratic has no root, so returns near the yield surface are unchanged (every
/// number of `mca verify` is).
///
/// `target` is the returned deviator's magnitude when it is not the radial return's own
/// `m |dev t|` (`None`, the roots above): in plane stress, that of the material's
/// in-plane map, with the roots of the quadratic `|p (1 - m) dev F + m dev t| = target`
/// in `p`.
#[inline]
fn surface_pivot(f: &Sym3, t: &Sym3, m: Real, p3: Real, target: Option<Real>) -> Real {
    let (u, v) = (f.deviator(), t.deviator());
    let uu = u.ddot(&u);
    let p = if !(uu > 0.0 && m < 1.0) {
        0.0
    } else if let Some(target) = target {
        let (a, b) = ((1.0 - m) * (1.0 - m) * uu, 2.0 * (1.0 - m) * m * u.ddot(&v));
        let c = m * m * v.ddot(&v) - target * target;
        let disc = (b * b - 4.0 * a * c).max(0.0).sqrt();
        let (r1, r2) = ((-b + disc) / (2.0 * a), (-b - disc) / (2.0 * a));
        if (r1 - p3).abs() <= (r2 - p3).abs() {
            r1
        } else {
            r2
        }
    } else {
        -2.0 * m * u.ddot(&v) / ((1.0 - m) * uu)
    };
    if p.is_finite() && (p - p3).abs() < p3.abs() {
        p
    } else {
        0.0
    }
}

/// The return of an automaton's trial stress as `(M, p_3)`: the radial return about the
/// 3D mean, or in plane stress (`ps`) the model's plane-stress return.
#[inline]
fn material_return<D: Dim, R: ResponseFunction<D>>(
    response: &R,
    ps: bool,
    id: u16,
    trial: &D::Sym,
    state: &mut R::State,
    dt: Real,
) -> (Real, Real) {
    if ps {
        response.plane_stress_return(id, trial, state, dt)
    } else {
        (response.return_factor(id, trial, state, dt), trial.mean())
    }
}

/// The side pivot of the next re-split: the last one `p3` moved towards the plain update
/// `p3n` (the mean of the consistent trial) by `2 M / (1 + M)` of the step, with `m` the
/// automaton's next factor.
///
/// The plain update amplifies the pivot's error: the consistent trial
/// `p_3 F + (sigma - p_3 F) / M` divides the part of the gathered mean that the re-split
/// leaves to the neighbours by `M`, so alone the update maps an error `e` in `p_3` to
/// about `-(1/M - 1) (1 - s) e`, with `s` the automaton's share of its faces' compliance.
/// That is an oscillation that grows for `M < 1/2` at `s = 0`, and it made the return
/// diverge at trial stresses far beyond the yield stress (28 of 40 random violent states
/// at `sigma_y = 1e-4 E` diverged without it, none with it). The
/// relaxation `1 / (1 - lambda)` of that slope at `s = 1/2` is `2 M / (1 + M)`: 1 for an
/// elastic automaton, so a return near the surface is unchanged, and it removes the
/// oscillation for any `s` (the relaxed slope `1 - omega (1 - lambda)` stays in `(-1, 1)`).
#[inline]
fn relaxed_pivot(p3: Real, p3n: Real, m: Real) -> Real {
    let omega = 2.0 * m / (1.0 + m);
    p3 + omega * (p3n - p3)
}

/// The radial map `p_3 + M (sigma_zz^tr - p_3)` of the trial `sigma_zz` (PE-3, Pa)
/// with each automaton's `(M, p_3)` of `next`, into `sigma_zz`, for the automata that
/// `pick(a, M)` selects (the others keep theirs).
fn return_sigma_zz(
    sigma_zz: &mut [Real],
    szz_trial: &[Real],
    next: &[(Real, Real)],
    pick: impl Fn(usize, Real) -> bool + Sync,
) {
    sigma_zz.par_iter_mut().enumerate().for_each(|(a, szz)| {
        let (m, p3) = next[a];
        if pick(a, m) {
            *szz = p3 + m * (szz_trial[a] - p3);
        }
    });
}

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// The consistent return of a step, after the gather of the trial stresses. Returns
    /// the number of corrector passes made (0 when no automaton yielded: the trial
    /// stresses are final). Afterwards `automata.stress` and `pivot` hold the
    /// final stresses.
    ///
    /// An iteration that diverges (a residual above [`DIVERGED`] and more than
    /// [`DIVERGED_GROWTH`] times the smallest of the step's earlier passes) stops the step
    /// with [`Error::Unstable`], naming the automaton with the smallest factor `M`.
    pub(super) fn plastic_correction(&mut self) -> Result<u32> {
        let n = self.automata.len();
        self.plastic_work.fit(n);
        if !self.trial_return() {
            return Ok(0);
        }
        let PlasticIteration {
            tol, max_passes, ..
        } = self.config.plastic;
        let mut passes = 0;
        let mut best = (Real::INFINITY, 0);
        loop {
            self.resplit_pairs();
            passes += 1;
            let (residual, gamma) = self.gather_and_return();
            if residual <= tol || passes >= max_passes.max(1) {
                if residual > tol && max_passes > 1 {
                    let t = &mut self.timers;
                    t.plastic_unconverged += 1;
                    t.plastic_worst_residual = t.plastic_worst_residual.max(residual);
                }
                self.keep_return_ratio();
                return Ok(passes);
            }
            if residual < best.0 {
                best = (residual, passes);
            }
            if !(residual <= DIVERGED || residual <= DIVERGED_GROWTH * best.0) {
                return Err(self.diverged(residual, passes, best));
            }
            self.commit_return(gamma);
        }
    }

    /// The error of a diverging return at `passes` with `residual`, the smallest residual
    /// of the step and its pass being `best`.
    fn diverged(&self, residual: Real, passes: u32, best: (Real, u32)) -> Error {
        let rf = &self.automata.return_factor[..self.automata.owned];
        let automaton = (0..rf.len())
            .min_by(|&a, &b| rf[a].total_cmp(&rf[b]))
            .unwrap_or(0);
        Error::Unstable {
            step: self.step + 1,
            automaton,
            why: format!(
                "the consistent plastic return diverged: its residual (largest relative \
                 difference of a gathered equivalent stress from the returned one) fell to \
                 {:.3e} at pass {} and grew to {residual:.3e} at pass {passes}; the automaton \
                 named has the smallest return factor, M = {:.3e}",
                best.0, best.1, rf[automaton]
            ),
            hint: "a step that loads automata far beyond yield, which the iteration of \
                   formulation 6.3 does not always survive (seen at trial stresses about \
                   ten thousand times the yield stress): a smaller \
                   `[run] time_step` or `safety`, or `plastic_max_passes` of 10-20, which \
                   stops the passes before they grow (the stresses then lie off the yield \
                   surface by the residual reached)"
                .into(),
        }
    }

    /// Pass 0: `M` and state of every owned automaton from its trial stress, with the
    /// side pivot `p_3 = mean`, for the first re-split (`next`); keeps the start-of-step
    /// state and the trial `sigma_zz`, and marks the pairs' values as the elastic
    /// update's (`M = 1`). Returns whether any automaton yielded.
    fn trial_return(&mut self) -> bool {
        let dt = self.config.dt;
        let zz = self.config.mode.has_virtual_zz();
        let ps = self.config.mode == StressMode::PlaneStress;
        let au = &mut self.automata;
        let w = &mut self.plastic_work;
        let owned = au.owned;
        let response = &self.response;
        let (material, stress) = (&au.material, &au.stress);
        // The single corrector pass (the seed's scheme) re-splits with the pass-0 factors.
        let plastic = self.config.plastic;
        let predict = plastic.predict && plastic.max_passes > 1;
        let ratio = &w.return_ratio[..if predict { owned } else { 0 }];
        // Pass 0 sets every automaton's `next`: the first split record visits them all.
        w.zone.forget_ends();
        let any = (
            au.return_factor[..owned].par_chunks_mut(CHUNK),
            au.state[..owned].par_chunks_mut(CHUNK),
            w.state0[..owned].par_chunks_mut(CHUNK),
            w.next[..owned].par_chunks_mut(CHUNK),
            w.m0[..owned].par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .map(|(c, (rf, state, state0, next, m0))| {
                let base = c * CHUNK;
                let mut any = false;
                for l in 0..rf.len() {
                    let a = base + l;
                    state0[l] = state[l];
                    let (m_trial, p3) =
                        material_return(response, ps, material[a], &stress[a], &mut state[l], dt);
                    m0[l] = m_trial;
                    let m = predicted_factor(m_trial, ratio.get(a).copied());
                    rf[l] = 1.0;
                    next[l] = (m, p3);
                    any |= m < 1.0;
                }
                any
            })
            .reduce(|| false, |x, y| x || y);
        if zz {
            // The trial `sigma_zz`, and the returned one of the yielding automata.
            w.szz_trial[..owned].copy_from_slice(&au.sigma_zz[..owned]);
            let szz = &mut au.sigma_zz[..owned];
            return_sigma_zz(szz, &w.szz_trial, &w.next, |_, m| m < 1.0);
        }
        // Ghost copies keep their factors; their side pivots are their trial means.
        // Without a yielding automaton no pair is re-split, nothing reads `next`, and
        // they keep their values as they are. In plane stress the pivot is that of the
        // return of their trial (from a copy of their state: their owners advance the
        // state).
        if !any {
            return false;
        }
        for a in owned..au.len() {
            let p3 = if ps {
                let mut st = au.state[a];
                response
                    .plane_stress_return(au.material[a], &au.stress[a], &mut st, dt)
                    .1
            } else {
                au.stress[a].mean()
            };
            w.next[a] = (au.return_factor[a], p3);
            au.return_factor[a] = 1.0;
        }
        true
    }

    /// Internal forces and torques of the automata with a pair re-split in this step
    /// (after `gather_and_return` of the last pass); the others keep those gathered with
    /// the trial stresses, which are final.
    pub(super) fn gather_forces_of_resplit(&mut self) {
        let affected = std::mem::take(&mut self.plastic_work.affected);
        self.gather_forces_of(Some(&affected));
        self.plastic_work.affected = affected;
    }

    /// Steps 2-4 for every automaton with a pair re-split this step (one that transmits
    /// force and has a side that yielded in a re-split), in one pass: its stress and
    /// pivot gathered from the re-split pairs with its face frame, then, for an owned
    /// automaton, the consistent trial, the return from the start-of-step state (written
    /// to `automata.state`), the residual and the plain update `(M, p_3)` into the
    /// scratch. The other automata keep their trial values, which are final. Returns the
    /// largest residual and the two Anderson coefficients of the update
    /// (`commit_return`).
    fn gather_and_return(&mut self) -> (Real, [Real; 2]) {
        let dt = self.config.dt;
        let mode = self.config.mode;
        let zz = mode.has_virtual_zz();
        let ps = mode == StressMode::PlaneStress;
        let (p, inc) = (&self.pairs, &self.incidence);
        let uniform = p.uniform();
        let au = &mut self.automata;
        let w = &mut self.plastic_work;
        let owned = au.owned;
        // The automata with a pair re-split in this step: marked from the yielded ones
        // (with their chunks) in a small plastic zone; otherwise each checks its pairs.
        let marked = w.skip_cold && {
            let yielded = &w.yielded;
            w.zone.mark_ends(inc, p, |a| yielded[a], &mut w.affected)
        };
        let zone = &w.zone;
        let response = &self.response;
        let (volume, sigma_zz) = (&au.volume, &au.sigma_zz);
        let (material, rf) = (&au.material, &au.return_factor);
        let (yielded, state0, szz_trial, pivot3, history) =
            (&w.yielded, &w.state0, &w.szz_trial, &w.pivot3, &w.history);
        w.pass_clock += 1;
        let clock = w.pass_clock;
        let mut parts = std::mem::take(&mut w.residual);
        (
            au.stress.par_chunks_mut(CHUNK),
            au.pivot.par_chunks_mut(CHUNK),
            au.state.par_chunks_mut(CHUNK),
            w.affected.par_chunks_mut(CHUNK),
            w.next.par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .map(|(c, (stress, pivot, state, affected, next))| {
                if !zone.holds_end(c) {
                    return [0.0; 6];
                }
                let base = c * CHUNK;
                let (mut worst, mut ff, mut dd): (Real, Real, Real) = (0.0, 0.0, 0.0);
                let (mut a12, mut a22, mut b2): (Real, Real, Real) = (0.0, 0.0, 0.0);
                for l in 0..stress.len() {
                    let a = base + l;
                    // A pair has been re-split in this step when it transmits force and
                    // a side has yielded in a re-split.
                    let hit = if marked {
                        affected[l]
                    } else {
                        inc.of(a).iter().any(|&e| {
                            let k = (e >> 1) as usize;
                            let [i, j] = p.ij[k];
                            p.active[k] && (yielded[i as usize] || yielded[j as usize])
                        })
                    };
                    affected[l] = hit;
                    if !hit {
                        continue;
                    }
                    let g = gather_one::<D, true, false, true>(
                        a,
                        volume[a],
                        zz_of(sigma_zz, a),
                        mode,
                        p,
                        inc,
                        uniform,
                    );
                    stress[l] = g.stress;
                    pivot[l] = g.pivot;
                    if a >= owned {
                        continue;
                    }
                    let frame = g.frame;
                    let (m, p3) = (rf[a], pivot3[a]);
                    let pf = frame * p3;
                    let mut trial = pf + (g.stress - pf) * (1.0 / m);
                    if zz {
                        trial.set_zz(szz_trial[a]);
                    }
                    let mut st = state0[a];
                    let (m_rr, p_rr) =
                        material_return(response, ps, material[a], &trial, &mut st, dt);
                    state[l] = st;
                    let t3 = trial.to_sym3();
                    // The returned deviator's magnitude: `M |dev T|` for the radial
                    // return about the 3D mean; in plane stress that of the material's
                    // in-plane map `p I + M (T - p I)` (`I` the in-plane identity, whose
                    // deviator is not 0).
                    let target = if ps {
                        let i2 = Sym3::new(1.0, 1.0, 0.0, 0.0, 0.0, 0.0);
                        dev_norm(&(i2 * p_rr + (t3 - i2 * p_rr) * m_rr))
                    } else {
                        m_rr * dev_norm(&t3)
                    };
                    let now = dev_norm(&g.stress.to_sym3());
                    let r = if target > 0.0 {
                        (now - target).abs() / target
                    } else if now > 0.0 {
                        1.0
                    } else {
                        0.0
                    };
                    worst = worst.max(r);
                    let mut p3n = p_rr;
                    let g = if m_rr >= 1.0 {
                        1.0
                    } else {
                        let fa = (frame * p3n).to_sym3().deviator();
                        let fb = t3.deviator() - fa;
                        match surface_root(&fa, &fb, target) {
                            Some(m) => m,
                            None => {
                                let plane = ps.then_some(target);
                                p3n = surface_pivot(&frame.to_sym3(), &t3, m_rr, p3n, plane);
                                m_rr
                            }
                        }
                    };
                    let h = &history[a];
                    let [f_prev, f2] = h.f;
                    if g < 1.0 && h.at() + 1 == clock {
                        let df = (g - m) - f_prev;
                        ff += df * (g - m);
                        dd += df * df;
                        if h.chained() {
                            let df2 = f_prev - f2;
                            a12 += df * df2;
                            a22 += df2 * df2;
                            b2 += df2 * (g - m);
                        }
                    }
                    next[l] = (g, p3n);
                }
                [worst, ff, dd, a12, a22, b2]
            })
            .collect_into_vec(&mut parts);
        let worst = parts.iter().fold(0.0, |x: Real, p| x.max(p[0]));
        let mut sum = [0.0; 6];
        for p in &parts {
            for q in 1..6 {
                sum[q] += p[q];
            }
        }
        let [_, b1, a11, a12, a22, b2] = sum;
        w.residual = parts;
        let det = a11 * a22 - a12 * a12;
        let gamma = if a22 > 0.0 && det > 1e-10 * a11 * a22 {
            [(b1 * a22 - b2 * a12) / det, (a11 * b2 - a12 * b1) / det]
        } else if a11 > 0.0 {
            [b1 / a11, 0.0]
        } else {
            [0.0, 0.0]
        };
        (worst, gamma)
    }

    /// Keeps the ratio `(1 - M) / (1 - M_0)` of every owned automaton that yielded at
    /// pass 0, after the last pass of a step.
    fn keep_return_ratio(&mut self) {
        let owned = self.automata.owned;
        let rf = &self.automata.return_factor;
        let w = &mut self.plastic_work;
        let m0 = &w.m0;
        w.return_ratio[..owned]
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, ratio)| {
                for (l, r) in ratio.iter_mut().enumerate() {
                    let a = c * CHUNK + l;
                    if m0[a] < 1.0 {
                        *r = (1.0 - rf[a]) / (1.0 - m0[a]);
                    }
                }
            });
    }

    /// Takes the next `(M, p_3)` of every affected owned automaton, with its `sigma_zz`.
    /// `M` is the Anderson(2) mixing of the last three plain updates `g` (coefficients
    /// `gamma`): `M + f - gamma_1 (dM_1 + df_1) - gamma_2 (dM_2 + df_2)`, `f = g - M`,
    /// the second term only with two previous passes of this step.
    fn commit_return(&mut self, gamma: [Real; 2]) {
        let zz = self.config.mode.has_virtual_zz();
        let au = &mut self.automata;
        let w = &mut self.plastic_work;
        let owned = au.owned;
        let clock = w.pass_clock;
        let (affected, szz_trial, pivot3) = (&w.affected, &w.szz_trial, &w.pivot3);
        let rf = &au.return_factor;
        // The chunks without a marked end have no affected automaton.
        let zone = &w.zone;
        (
            w.next[..owned].par_chunks_mut(CHUNK),
            w.history[..owned].par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(c, (next, history))| {
                if !zone.holds_end(c) {
                    return;
                }
                let base = c * CHUNK;
                for l in 0..next.len() {
                    let a = base + l;
                    if !affected[a] {
                        continue;
                    }
                    let (g, p3) = next[l];
                    let m = rf[a];
                    let f = g - m;
                    let h = history[l];
                    let ([m_prev, m2], [f_prev, f2]) = (h.m, h.f);
                    let m_new = if g < 1.0 && h.at() + 1 == clock {
                        let mut mixed = m + f - gamma[0] * ((m - m_prev) + (f - f_prev));
                        if h.chained() {
                            mixed -= gamma[1] * ((m_prev - m2) + (f_prev - f2));
                        }
                        mixed.clamp(0.5 * g, 1.0)
                    } else {
                        g
                    };
                    history[l].push(m, f, clock);
                    next[l] = (m_new, relaxed_pivot(pivot3[a], p3, m_new));
                }
            });
        if zz {
            let szz = &mut au.sigma_zz[..owned];
            return_sigma_zz(szz, szz_trial, &w.next, |a, _| affected[a]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{dev_norm, predicted_factor, surface_pivot, surface_root, AndersonHistory};
    use crate::math::{Real, Sym3};

    /// A free-surface automaton (the frame of a face set missing its faces along `z`)
    /// under a trial whose mean is many times its deviator: the pivot's own part leaves
    /// no factor, and the surface pivot gives a map that lands on the returned magnitude.
    #[test]
    fn surface_pivot_reaches_the_returned_deviator_where_no_factor_does() {
        let f = Sym3::new(1.0, 1.0, 0.5, 0.0, 0.0, 0.0);
        let t = Sym3::new(-9.0, -10.0, -4.0, 0.5, 0.2, 0.0);
        let m = 0.4;
        let target = m * dev_norm(&t);
        let p3 = t.mean();
        let a = (f * p3).deviator();
        assert_eq!(surface_root(&a, &(t.deviator() - a), target), None);
        let p = surface_pivot(&f, &t, m, p3, None);
        assert!(
            (p - p3).abs() <= p3.abs(),
            "pivot {p} against the trial mean {p3}"
        );
        let mapped = f * p + (t - f * p) * m;
        assert!((dev_norm(&mapped) - target).abs() < 1e-12 * target);
        // The other root, taken when it is the nearer one.
        let q = surface_pivot(&f, &t, m, 14.0, None);
        assert!((q - 14.666_666_666_666_666).abs() < 1e-9, "{q}");
        let mapped = f * q + (t - f * q) * m;
        assert!((dev_norm(&mapped) - target).abs() < 1e-12 * target);
    }

    #[test]
    fn predicted_factor_stays_below_one_for_a_yielding_automaton() {
        assert_eq!(predicted_factor(1.0, Some(2.0)), 1.0);
        assert_eq!(predicted_factor(0.9, None), 0.9);
        assert_eq!(predicted_factor(0.9, Some(Real::NAN)), 0.9);
        assert!((predicted_factor(0.9, Some(0.5)) - 0.95).abs() < 1e-15);
        assert!((predicted_factor(0.9, Some(0.0)) - 0.975).abs() < 1e-15);
        assert!((predicted_factor(0.9, Some(10.0)) - 0.6).abs() < 1e-15);
        assert_eq!(predicted_factor(0.2, Some(4.0)), 0.1);
        // A factor one ulp below 1 keeps a factor below 1.
        let m0 = 1.0 - Real::EPSILON / 2.0;
        assert!(predicted_factor(m0, Some(0.25)) < 1.0);
    }

    #[test]
    fn anderson_history_keeps_two_passes_and_whether_they_are_consecutive() {
        let mut h = AndersonHistory::default();
        assert_eq!((h.at(), h.chained()), (0, false));
        // The first pass of a solver has clock 2 (the clock starts at 1 and counts up
        // before each pass), so the default entry is not taken as the pass before it.
        h.push(0.9, 0.01, 2);
        assert_eq!(
            (h.at(), h.chained(), h.m, h.f),
            (2, false, [0.9, 1.0], [0.01, 0.0])
        );
        h.push(0.8, -0.02, 3);
        assert_eq!(
            (h.at(), h.chained(), h.m, h.f),
            (3, true, [0.8, 0.9], [-0.02, 0.01])
        );
        h.push(0.7, 0.03, 5);
        assert_eq!(
            (h.at(), h.chained(), h.m, h.f),
            (5, false, [0.7, 0.8], [0.03, -0.02])
        );
        assert_eq!(size_of::<AndersonHistory>(), 40);
    }
}
