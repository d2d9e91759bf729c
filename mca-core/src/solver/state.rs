//! Per-automaton and per-pair state in struct-of-arrays form.

use super::pair_class::{PairClasses, PairConstants};
use crate::math::{Dim, Real, VectorSpace};
use crate::packing::{Packing, PairGeometry};

/// Per-automaton state. Indices `0..owned` are the automata this solver integrates;
/// any further entries are ghost copies of a neighbouring subdomain's boundary automata
/// (read, never integrated).
#[derive(Clone, Debug)]
pub struct Automata<D: Dim, St> {
    /// Number of owned (integrated) automata.
    pub owned: usize,
    /// Centre positions, m.
    pub pos: Vec<D::Vector>,
    /// Reference (initial) positions, m.
    pub ref_pos: Vec<D::Vector>,
    /// Velocities, m/s.
    pub vel: Vec<D::Vector>,
    /// Angular velocities, rad/s.
    pub angvel: Vec<D::AngVector>,
    /// Forces of the last evaluation, N.
    pub force: Vec<D::Vector>,
    /// Torques of the last evaluation, N m.
    pub torque: Vec<D::AngVector>,
    /// Inverse masses, 1/kg (0 for automata that never move).
    pub inv_mass: Vec<Real>,
    /// Masses, kg.
    pub mass: Vec<Real>,
    /// Scalar moments of inertia, kg m^2.
    pub inertia: Vec<Real>,
    /// Cell volumes `Omega`, m^3.
    pub volume: Vec<Real>,
    /// Material ids.
    pub material: Vec<u16>,
    /// Symmetrised average stress (formulation 5.1), Pa; `zz` is `sigma_zz` in 2D.
    /// Read it through [`Solver::stresses`](super::Solver::stresses): elastic scenes
    /// without switching gather it on demand only.
    pub(crate) stress: Vec<D::Sym>,
    /// Axial vector of the skew part of the average stress, Pa (diagnostic, 5.2): only
    /// as set from an outside solution ([`Solver::set_stresses`](super::Solver::set_stresses))
    /// until the next step; empty otherwise, where
    /// [`Solver::skews`](super::Solver::skews) gathers it.
    pub(crate) skew: Vec<D::AngVector>,
    /// Pivot mean stress `p` at the end of the last step, Pa.
    pub(crate) pivot: Vec<Real>,
    /// Pivot increment of the last step, Pa.
    pub dpivot: Vec<Real>,
    /// Out-of-plane normal stress of plane strain (PE-3), Pa; empty in other stress
    /// modes, where it is 0 ([`Automata::sigma_zz_of`]).
    pub sigma_zz: Vec<Real>,
    /// Radial-return factor `M` of the last step (1 while elastic); empty for elastic
    /// models, where it is always 1.
    pub return_factor: Vec<Real>,
    /// Constitutive state.
    pub state: Vec<St>,
    /// Number of broken (switched to unlinked) pairs of each automaton; empty in scenes
    /// without switching, which break none.
    pub broken: Vec<u32>,
}

/// The out-of-plane stress of automaton `a` in `sigma_zz` (a copy of
/// [`Automata::sigma_zz`]), Pa: 0 when the stress mode keeps none.
#[inline(always)]
pub(super) fn zz_of(sigma_zz: &[Real], a: usize) -> Real {
    sigma_zz.get(a).copied().unwrap_or(0.0)
}

/// Pair states.
pub mod pair_state {
    /// Bonded: full law in tension and compression.
    pub const LINKED: u8 = 0;
    /// Unlinked: compression only with friction (sticking), or open.
    pub const UNLINKED: u8 = 1;
    /// Unlinked, closed and slipping at the kinetic friction limit.
    pub const SLIDING: u8 = 2;
}

/// Per-pair state, one record per pair (`i < j`), so Newton's third law is structural.
#[derive(Clone, Debug)]
pub struct Pairs<D: Dim> {
    /// Automaton indices `[i, j]`.
    pub ij: Vec<[u32; 2]>,
    /// Class of the pair's constants (face area, lever arms, compliance, series weight,
    /// couple stiffness): a row of `classes`.
    pub class: Vec<u32>,
    /// The distinct pair constants ([`Pairs::constants`]).
    pub classes: PairClasses,
    /// Current lever arm `q_ij` of `i`, m (`q_ji = r - q_ij`).
    pub lever: Vec<Real>,
    /// Reference distance `r0`, m, kept in scenes with switching (whose new contacts have
    /// their own); empty otherwise, where it is the distance of the reference positions:
    /// use [`Pairs::reference_distance`].
    pub dist0: Vec<Real>,
    /// Distance at the end of the last step, m.
    pub dist: Vec<Real>,
    /// Unit normal from `i` to `j` at the end of the last step.
    pub normal: Vec<D::Vector>,
    /// Normal specific force on `i` along `+n`, Pa (tension positive).
    pub sigma: Vec<Real>,
    /// Tangential specific force on `i`, Pa.
    pub tau: Vec<D::Vector>,
    /// Couple on `i`, N m.
    pub couple: Vec<D::AngVector>,
    /// Pair state ([`pair_state`]).
    pub state: Vec<u8>,
    /// Gap of unlinked pairs, m (`> 0` open); empty in scenes without switching, which
    /// have no unlinked pairs.
    pub gap: Vec<Real>,
    /// Consecutive closed steps of unlinked pairs (empty as `gap`).
    pub closed_steps: Vec<u32>,
    /// Distance increment of this step (the part that enters the normal law), m.
    pub dr: Vec<Real>,
    /// Tangential sliding increment of this step, m (kept only for the passes after the
    /// pair update with contacts and switching; empty otherwise).
    pub dl: Vec<D::Vector>,
    /// `tau . dl` of this step's elastic shear update: the shear after the increment
    /// against the sliding increment (0 for pairs that transmit no force), Pa m. Kept
    /// for the plastic re-split, which rescales the shear and so its work; empty
    /// otherwise.
    pub tau_dl: Vec<Real>,
    /// Relative rotation increment of this step, rad (kept as `dl`; empty otherwise).
    pub dphi: Vec<D::AngVector>,
    /// Whether the pair transmits force this step.
    pub active: Vec<bool>,
}

/// The arrays of [`Pairs`] that the force gathers and scatters read, each cut to the
/// pair count, so that a pair index checked once ([`PairCut::index`]) is in bounds of
/// all of them without a check per array.
pub(crate) struct PairCut<'a, D: Dim> {
    pub(crate) ij: &'a [[u32; 2]],
    pub(crate) active: &'a [bool],
    pub(crate) class: &'a [u32],
    pub(crate) rows: &'a [PairConstants],
    pub(crate) normal: &'a [D::Vector],
    pub(crate) sigma: &'a [Real],
    pub(crate) tau: &'a [D::Vector],
    pub(crate) lever: &'a [Real],
    pub(crate) dist: &'a [Real],
    pub(crate) couple: &'a [D::AngVector],
}

impl<D: Dim> PairCut<'_, D> {
    /// The constants of pair `k` (as [`Pairs::constants`]).
    #[inline(always)]
    pub(crate) fn constants(&self, k: usize) -> &PairConstants {
        &self.rows[self.class[k] as usize]
    }

    /// The pair index `k`, checked against the pair count (panics past it).
    #[inline(always)]
    pub(crate) fn index(&self, k: usize) -> usize {
        assert!(k < self.ij.len(), "pair {k} of {}", self.ij.len());
        k
    }
}

/// Incidence of pairs on automata in compressed-row form: the pairs of automaton `a` are
/// `entries[offsets[a]..offsets[a+1]]`, each `2 * pair + side` with side 0 for `i`.
#[derive(Clone, Debug, Default)]
pub struct Incidence {
    /// Row offsets, one more than the number of automata.
    pub offsets: Vec<u32>,
    /// `2 * pair + side`.
    pub entries: Vec<u32>,
    /// Identity of this incidence: a number that [`Incidence::new`] gives each one it
    /// builds (a clone keeps it), so that plans made from it can tell it apart.
    id: u64,
}

impl Incidence {
    /// Builds the incidence of `ij` on `n` automata.
    pub fn new(n: usize, ij: &[[u32; 2]]) -> Self {
        let mut count = vec![0u32; n + 1];
        for p in ij {
            count[p[0] as usize + 1] += 1;
            count[p[1] as usize + 1] += 1;
        }
        for a in 0..n {
            count[a + 1] += count[a];
        }
        let offsets = count.clone();
        let mut fill = count;
        let mut entries = vec![0u32; 2 * ij.len()];
        for (k, p) in ij.iter().enumerate() {
            for (side, &a) in p.iter().enumerate() {
                let a = a as usize;
                entries[fill[a] as usize] = 2 * k as u32 + side as u32;
                fill[a] += 1;
            }
        }
        static BUILT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        Incidence {
            offsets,
            entries,
            id: BUILT.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        }
    }

    /// The identity of this incidence (0 for the default, empty one).
    pub fn id(&self) -> u64 {
        self.id
    }

    /// The entries of automaton `a`.
    #[inline]
    pub fn of(&self, a: usize) -> &[u32] {
        &self.entries[self.offsets[a] as usize..self.offsets[a + 1] as usize]
    }
}

impl<D: Dim, St: Copy + Default> Automata<D, St> {
    /// Initial state from a packing and per-automaton masses and inertias.
    pub fn from_packing(packing: &Packing<D>, mass: Vec<Real>, inertia: Vec<Real>) -> Self {
        let n = packing.len();
        Automata {
            owned: n,
            pos: packing.positions.clone(),
            ref_pos: packing.positions.clone(),
            vel: vec![D::Vector::zero(); n],
            angvel: vec![D::AngVector::zero(); n],
            force: vec![D::Vector::zero(); n],
            torque: vec![D::AngVector::zero(); n],
            inv_mass: mass.iter().map(|m| 1.0 / m).collect(),
            mass,
            inertia,
            volume: packing.volumes.clone(),
            material: packing.materials.clone(),
            stress: vec![D::Sym::default(); n],
            skew: Vec::new(),
            pivot: vec![0.0; n],
            dpivot: vec![0.0; n],
            sigma_zz: vec![0.0; n],
            return_factor: vec![1.0; n],
            state: vec![St::default(); n],
            broken: vec![0; n],
        }
    }

    /// Keeps only the arrays a solver uses: `sigma_zz` with the virtual `zz` face of
    /// plane strain, the return factors with plasticity, the broken-pair counts with
    /// switching; the others are released.
    pub(super) fn fit_optional(&mut self, virtual_zz: bool, plastic: bool, switching: bool) {
        if !virtual_zz {
            self.sigma_zz = Vec::new();
        }
        if !plastic {
            self.return_factor = Vec::new();
        }
        if !switching {
            self.broken = Vec::new();
        }
    }

    /// The out-of-plane stress of automaton `a`, Pa (0 outside plane strain).
    #[inline]
    pub fn sigma_zz_of(&self, a: usize) -> Real {
        zz_of(&self.sigma_zz, a)
    }

    /// The radial-return factor of automaton `a` in the last step (1 for elastic models).
    #[inline]
    pub fn return_factor_of(&self, a: usize) -> Real {
        self.return_factor.get(a).copied().unwrap_or(1.0)
    }

    /// The number of broken pairs of automaton `a` (0 in scenes without switching).
    #[inline]
    pub fn broken_of(&self, a: usize) -> u32 {
        self.broken.get(a).copied().unwrap_or(0)
    }

    /// Releases the stored average stresses and pivots (solvers that gather them on
    /// demand keep none).
    pub(super) fn drop_stresses(&mut self) {
        self.stress = Vec::new();
        self.pivot = Vec::new();
    }

    /// Number of automata (owned and ghosts).
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there is no automaton.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}

impl<D: Dim> Pairs<D> {
    /// The arrays the force gathers read, cut to the pair count.
    #[inline(always)]
    pub(crate) fn cut(&self) -> PairCut<'_, D> {
        let m = self.ij.len();
        PairCut {
            ij: &self.ij,
            active: &self.active[..m],
            class: &self.class[..m],
            rows: self.classes.rows(),
            normal: &self.normal[..m],
            sigma: &self.sigma[..m],
            tau: &self.tau[..m],
            lever: &self.lever[..m],
            dist: &self.dist[..m],
            couple: &self.couple[..m],
        }
    }

    /// Linked pairs of a packing, with zero initial forces; `constants` gives the
    /// constants of each pair from its geometry.
    pub fn from_packing(
        packing: &Packing<D>,
        constants: impl Fn(&PairGeometry) -> PairConstants,
    ) -> Self {
        let m = packing.pairs.len();
        let mut p = Pairs {
            ij: Vec::with_capacity(m),
            class: Vec::with_capacity(m),
            classes: PairClasses::default(),
            lever: Vec::with_capacity(m),
            dist0: Vec::with_capacity(m),
            dist: Vec::with_capacity(m),
            normal: Vec::with_capacity(m),
            sigma: vec![0.0; m],
            tau: vec![D::Vector::zero(); m],
            couple: vec![D::AngVector::zero(); m],
            state: vec![pair_state::LINKED; m],
            gap: vec![0.0; m],
            closed_steps: vec![0; m],
            dr: vec![0.0; m],
            dl: vec![D::Vector::zero(); m],
            tau_dl: Vec::new(),
            dphi: vec![D::AngVector::zero(); m],
            active: vec![true; m],
        };
        for g in &packing.pairs {
            let d = packing.positions[g.j as usize] - packing.positions[g.i as usize];
            let r = d.norm();
            p.ij.push([g.i, g.j]);
            let class = p.classes.intern(constants(g));
            p.class.push(class);
            p.lever.push(g.q0[0] * r / (g.q0[0] + g.q0[1]));
            p.dist0.push(r);
            p.dist.push(r);
            p.normal.push(d * (1.0 / r));
        }
        p
    }

    /// Appends an unlinked pair `i < j` with no force (a new contact, formulation 9.2):
    /// face area `area` (m^2), lever arms `q0` (m) whose sum is the contact distance,
    /// current distance `r` (m) and unit normal `n` from `i` to `j`, compliance `c`
    /// (m/Pa) and series weight `w` of side `i`. The gap is `r - (q0_i + q0_j)`, or 0 if
    /// the pair is first seen closer than that. The per-step increments `dl`, `tau_dl`
    /// and `dphi` are sized afterwards ([`Pairs::fit_increments`]).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn push_contact(
        &mut self,
        ij: [u32; 2],
        area: Real,
        q0: [Real; 2],
        r: Real,
        n: D::Vector,
        c: Real,
        w: Real,
    ) {
        let r0 = q0[0] + q0[1];
        let gap = (r - r0).max(0.0);
        self.ij.push(ij);
        let class = self.classes.intern(PairConstants {
            area,
            q0,
            compliance: c,
            weight: w,
            couple_stiffness: [0.0; 2],
        });
        self.class.push(class);
        self.lever.push(q0[0] * r / r0);
        self.dist0.push(r0);
        self.dist.push(r);
        self.normal.push(n);
        self.sigma.push(0.0);
        self.tau.push(D::Vector::zero());
        self.couple.push(D::AngVector::zero());
        self.state.push(pair_state::UNLINKED);
        self.gap.push(gap);
        self.closed_steps.push(0);
        self.dr.push(0.0);
        self.active.push(gap <= 0.0);
    }

    /// Keeps the pairs `k` with `keep[k]`, in order.
    pub(super) fn retain(&mut self, keep: &[bool]) {
        fn compact<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = 0;
            v.retain(|_| {
                k += 1;
                keep[k - 1]
            });
        }
        compact(&mut self.ij, keep);
        compact(&mut self.class, keep);
        compact(&mut self.lever, keep);
        compact(&mut self.dist0, keep);
        compact(&mut self.dist, keep);
        compact(&mut self.normal, keep);
        compact(&mut self.sigma, keep);
        compact(&mut self.tau, keep);
        compact(&mut self.couple, keep);
        compact(&mut self.state, keep);
        compact(&mut self.gap, keep);
        compact(&mut self.closed_steps, keep);
        compact(&mut self.dr, keep);
        compact(&mut self.dl, keep);
        compact(&mut self.tau_dl, keep);
        compact(&mut self.dphi, keep);
        compact(&mut self.active, keep);
    }

    /// Sizes the per-step increments: `dl` one entry per pair when `sliding`, `tau_dl`
    /// when `shear_work`, `dphi` when `rotation`, none otherwise (they are scratch of a
    /// step, so their values do not matter).
    pub(super) fn fit_increments(&mut self, sliding: bool, shear_work: bool, rotation: bool) {
        if sliding {
            self.dl.resize(self.len(), D::Vector::zero());
        } else {
            self.dl = Vec::new();
        }
        if shear_work {
            self.tau_dl.resize(self.len(), 0.0);
        } else {
            self.tau_dl = Vec::new();
        }
        if rotation {
            self.dphi.resize(self.len(), D::AngVector::zero());
        } else {
            self.dphi = Vec::new();
        }
    }

    /// The constants of pair `k`.
    #[inline]
    pub fn constants(&self, k: usize) -> &PairConstants {
        &self.classes.rows()[self.class[k] as usize]
    }

    /// The constants of every pair when all pairs share one class and transmit force
    /// (a pass over the flags), so that a pass over the pairs need not read either.
    pub fn uniform(&self) -> Option<&PairConstants> {
        match self.classes.rows() {
            [only] if self.active.iter().all(|&a| a) => Some(only),
            _ => None,
        }
    }

    /// One constant of every pair, in pair order (e.g. `|c| c.area`).
    pub fn per_pair<T>(&self, f: impl Fn(&PairConstants) -> T) -> Vec<T> {
        let rows = self.classes.rows();
        self.class.iter().map(|&c| f(&rows[c as usize])).collect()
    }

    /// Sizes the state of unlinked pairs `gap` and `closed_steps`: one entry per pair
    /// when `keep` (a scene with switching), none otherwise (entries added are 0); and
    /// drops the reference distances `dist0` unless `keep` (they follow from the
    /// reference positions).
    pub(super) fn fit_unlinked(&mut self, keep: bool) {
        if keep {
            self.gap.resize(self.len(), 0.0);
            self.closed_steps.resize(self.len(), 0);
        } else {
            self.gap = Vec::new();
            self.closed_steps = Vec::new();
            self.dist0 = Vec::new();
        }
    }

    /// Reference distance `r0` of pair `k`, m: the kept one, or that of the reference
    /// positions `ref_pos` (m) of its automata (the same value).
    #[inline]
    pub fn reference_distance(&self, k: usize, ref_pos: &[D::Vector]) -> Real {
        match self.dist0.get(k) {
            Some(&r0) => r0,
            None => {
                let [i, j] = self.ij[k];
                (ref_pos[j as usize] - ref_pos[i as usize]).norm()
            }
        }
    }

    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.ij.len()
    }

    /// True when there is no pair.
    pub fn is_empty(&self) -> bool {
        self.ij.is_empty()
    }
}
