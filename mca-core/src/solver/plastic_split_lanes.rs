//! The re-split of [`super::plastic_split`] for 3D scenes, four pairs at a time.
//!
//! As in `kinematics_lanes`: each value goes through the same floating-point
//! operations, in the same order, as in the one-pair loop, so the results are the same
//! bit for bit (tested), and the start-of-step values are appended to the chunk's list
//! in pair order. Processors without AVX2 and other architectures use the one-pair
//! loop.

use super::pair_class::PairConstants;
use super::plastic::StartValues;
use crate::material::SplitConstants;
use crate::math::{Dim, Real};

/// Read-only inputs of the pass.
pub(super) struct Shared<'a> {
    /// Automata of each pair.
    pub ij: &'a [[u32; 2]],
    /// Whether each pair transmits force.
    pub active: &'a [bool],
    /// Constants class of each pair.
    pub class: &'a [u32],
    /// Constants of each class.
    pub rows: &'a [PairConstants],
    /// Current factor `M` of each automaton.
    pub rf: &'a [Real],
    /// Material of each automaton.
    pub material: &'a [u16],
    /// Split constants of each material.
    pub consts: &'a [SplitConstants],
    /// Pivot increment of each automaton, Pa.
    pub dpivot: &'a [Real],
    /// Side pivot `p_3` of each automaton, Pa.
    pub pivot3: &'a [Real],
    /// Distance increment of each pair, m.
    pub dr: &'a [Real],
    /// Sliding increment of each pair, m.
    pub dl: &'a [[Real; 3]],
    /// Unit normal of each pair.
    pub normal: &'a [[Real; 3]],
    /// Automaton spins (mid-step), rad/s.
    pub angvel: &'a [[Real; 3]],
    /// Time step, s.
    pub dt: Real,
}

/// The pair state of one chunk of pairs.
pub(super) struct Chunk<'a, D: Dim> {
    /// Index of the chunk's first pair.
    pub base: usize,
    /// Normal specific force, Pa.
    pub sigma: &'a mut [Real],
    /// Lever arm of side `i`, m.
    pub lever: &'a mut [Real],
    /// Shear specific force, Pa.
    pub tau: &'a mut [[Real; 3]],
    /// Couple, N m.
    pub couple: &'a mut [[Real; 3]],
    /// Index of each pair's start-of-step values in `starts`.
    pub slot: &'a mut [u32],
    /// The chunk's list of start-of-step values.
    pub starts: &'a mut Vec<StartValues<D>>,
}

/// Re-splits the pairs of the leading multiple of four pairs of the chunk that need it,
/// adding the change of their work to `work` in pair order; returns how many pairs it
/// covered (the caller does the rest).
pub(super) fn run<D: Dim>(s: &Shared, c: &mut Chunk<D>, work: &mut Real) -> usize {
    #[cfg(target_arch = "x86_64")]
    if super::kinematics_lanes::has_avx2() {
        // SAFETY: the processor has AVX2.
        return unsafe { avx2::run(s, c, work) };
    }
    let _ = (s, c, work);
    0
}

/// The AVX2 kernel.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::super::lanes::{F, V, W};
    use super::{Chunk, Shared};
    use crate::material::SplitConstants;
    use crate::math::{Dim, Real};
    use crate::solver::pair_class::PairConstants;
    use crate::solver::plastic::{StartValues, NO_START};
    use crate::solver::plastic_split::push_start;
    use std::array::from_fn;
    use std::slice::{from_mut, from_ref};

    /// The groups of four pairs, with AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) fn run<D: Dim>(s: &Shared, c: &mut Chunk<D>, work: &mut Real) -> usize {
        let n = c.sigma.len() / W * W;
        for g in (0..n).step_by(W) {
            group(s, c, g, work);
        }
        n
    }

    /// `[x, y, z]` of a 3D vector.
    #[inline(always)]
    fn xyz<D: Dim>(v: &D::Vector) -> [Real; 3] {
        D::xyz(from_ref(v)).map_or([0.0; 3], |a| a[0])
    }

    /// `[x, y, z]` of a 3D angular vector.
    #[inline(always)]
    fn ang_xyz<D: Dim>(w: &D::AngVector) -> [Real; 3] {
        D::ang_xyz(from_ref(w)).map_or([0.0; 3], |a| a[0])
    }

    /// The 3D vector of `[x, y, z]`.
    #[inline(always)]
    fn vector<D: Dim>(c: [Real; 3]) -> D::Vector {
        let mut v = D::Vector::default();
        if let Some(a) = D::xyz_mut(from_mut(&mut v)) {
            a[0] = c;
        }
        v
    }

    /// The 3D angular vector of `[x, y, z]`.
    #[inline(always)]
    fn ang_vector<D: Dim>(c: [Real; 3]) -> D::AngVector {
        let mut w = D::AngVector::default();
        if let Some(a) = D::ang_xyz_mut(from_mut(&mut w)) {
            a[0] = c;
        }
        w
    }

    /// Lane `l` of a vector.
    #[inline(always)]
    fn lane(v: &[[Real; W]; 3], l: usize) -> [Real; 3] {
        [v[0][l], v[1][l], v[2][l]]
    }

    /// The four pairs `g..g + 4` of the chunk, as the one-pair loop of
    /// `Solver::resplit_pairs`.
    #[inline(always)]
    fn group<D: Dim>(s: &Shared, c: &mut Chunk<D>, g: usize, work: &mut Real) {
        let k0 = c.base + g;
        let pair: [[u32; 2]; W] = from_fn(|l| s.ij[k0 + l]);
        let i: [usize; W] = pair.map(|p| p[0] as usize);
        let j: [usize; W] = pair.map(|p| p[1] as usize);
        let (mi_l, mj_l) = (i.map(|a| s.rf[a]), j.map(|a| s.rf[a]));
        let on: [bool; W] = from_fn(|l| {
            s.active[k0 + l] && !(mi_l[l] >= 1.0 && mj_l[l] >= 1.0 && c.slot[g + l] == NO_START)
        });
        if !on.contains(&true) {
            return;
        }
        let ci: [&SplitConstants; W] = i.map(|a| &s.consts[s.material[a] as usize]);
        let cj: [&SplitConstants; W] = j.map(|a| &s.consts[s.material[a] as usize]);
        let pc: [&PairConstants; W] = from_fn(|l| &s.rows[s.class[k0 + l] as usize]);
        let (qi, qj) = (F::new(pc.map(|p| p.q0[0])), F::new(pc.map(|p| p.q0[1])));
        let (mi, mj) = (F::new(mi_l), F::new(mj_l));
        let (two_gi, two_gj) = (F::new(ci.map(|x| x.two_g)), F::new(cj.map(|x| x.two_g)));
        let dpi = F::new(ci.map(|x| x.c)) * F::new(i.map(|a| s.dpivot[a]));
        let dpj = F::new(cj.map(|x| x.c)) * F::new(j.map(|a| s.dpivot[a]));
        let dr = F::new(from_fn(|l| s.dr[k0 + l]));
        let dl = V::load(&s.dl[k0..]);
        let dphi = (V::gather(s.angvel, j) - V::gather(s.angvel, i)) * F::splat(s.dt);
        let n = V::load(&s.normal[k0..]);
        let (kb, kt) = (
            F::new(pc.map(|p| p.couple_stiffness[0])),
            F::new(pc.map(|p| p.couple_stiffness[1])),
        );
        let twist = n * dphi.dot(n);
        let dm_el = (dphi - twist) * kb + twist * kt;
        let sigma = F::new(from_fn(|l| c.sigma[g + l]));
        let lever = F::new(from_fn(|l| c.lever[g + l]));
        let tau = V::load(&c.tau[g..]);
        let couple = V::load(&c.couple[g..]);
        // Start-of-step values of a first re-split: undo the elastic update.
        let compliance = F::new(pc.map(|p| p.compliance));
        let weight = F::new(pc.map(|p| p.weight));
        let ds_el = dr / compliance + weight * dpi + (F::splat(1.0) - weight) * dpj;
        let first_s = (sigma - ds_el).lanes();
        let first_lever = (lever - qi * (ds_el - dpi) / two_gi).lanes();
        let first_tau = (tau - dl * (F::splat(1.0) / compliance)).to_lanes();
        let first_couple = (couple - dm_el).to_lanes();
        let mut s_old = [0.0; W];
        let mut lever_old = [0.0; W];
        let mut tau0 = [[0.0; W]; 3];
        let mut couple0 = [[0.0; W]; 3];
        for l in 0..W {
            if !on[l] {
                continue;
            }
            let (start, t0, m0) = if c.slot[g + l] == NO_START {
                let sv = StartValues::<D> {
                    start: [first_s[l], first_lever[l]],
                    tau0: vector::<D>(lane(&first_tau, l)),
                    couple0: ang_vector::<D>(lane(&first_couple, l)),
                    pair: (k0 + l) as u32,
                };
                c.slot[g + l] = push_start(c.starts, sv, c.sigma.len());
                (sv.start, lane(&first_tau, l), lane(&first_couple, l))
            } else {
                let sv = &c.starts[c.slot[g + l] as usize];
                (sv.start, xyz::<D>(&sv.tau0), ang_xyz::<D>(&sv.couple0))
            };
            [s_old[l], lever_old[l]] = start;
            for d in 0..3 {
                tau0[d][l] = t0[d];
                couple0[d][l] = m0[d];
            }
        }
        let (s_old, lever_old) = (F::new(s_old), F::new(lever_old));
        let (tau0, couple0) = (V::from_lanes(tau0), V::from_lanes(couple0));
        let pi3 = F::new(i.map(|a| s.pivot3[a]));
        let pj3 = F::new(j.map(|a| s.pivot3[a]));
        let ai = pi3 + mi * (s_old + dpi - pi3);
        let aj = pj3 + mj * (s_old + dpj - pj3);
        let (bi, bj) = (two_gi * mi, two_gj * mj);
        let soft = qi / bi + qj / bj;
        let s_new = (dr + ai * qi / bi + aj * qj / bj) / soft;
        let t_new = (dl + tau0 * compliance) * (F::splat(1.0) / soft);
        let m_new = couple0 + dm_el * (F::splat(0.5) * (mi + mj));
        let lever_new = (lever_old + qi * (s_new - ai) / bi).lanes();
        let area = F::new(pc.map(|p| p.area));
        let pair_work = (area
            * (F::splat(0.5) * (s_new - sigma) * dr + (t_new - tau).dot(dl) * F::splat(0.5))
            + (m_new - couple).dot(dphi) * F::splat(0.5))
        .lanes();
        let s_new = s_new.lanes();
        let (t_new, m_new) = (t_new.to_lanes(), m_new.to_lanes());
        for l in 0..W {
            if !on[l] {
                continue;
            }
            c.lever[g + l] = lever_new[l];
            *work += pair_work[l];
            c.sigma[g + l] = s_new[l];
            c.tau[g + l] = lane(&t_new, l);
            c.couple[g + l] = lane(&m_new, l);
        }
    }
}
