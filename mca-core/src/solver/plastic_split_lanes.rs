//! The re-split of [`super::plastic_split`], four pairs at a time, in 3D and 2D (one
//! kernel over the lane types of the dimension, `lanes::Lane`).
//!
//! As in `kinematics_lanes`: each value goes through the same floating-point operations,
//! in the same order, as in the one-pair loop (the side laws are the same generic code,
//! [`SideLaws`]), so the results are the same bit for bit (tested). A lane computes both
//! starts of the one-pair loop (the elastic update's and a re-split's) and keeps the one
//! that loop takes. Processors without AVX2 and other architectures use the one-pair
//! loop.

use super::update_lanes::Shared as UpdateInputs;
use crate::math::Real;

/// Read-only inputs of the pass, with vectors as `P` (`[x, y, z]`, or `[x, y]` in 2D)
/// and angular quantities as `A` (`[x, y, z]`, or the number about `z` in 2D).
pub(super) struct Shared<'a, P = [Real; 3], A = [Real; 3]> {
    /// The pair and automaton inputs of the normal update (the elastic start of a
    /// re-split undoes it).
    pub update: UpdateInputs<'a>,
    /// Spin of each automaton (mid-step), rad/s.
    pub angvel: &'a [A],
    /// Unit normal of each pair.
    pub normal: &'a [P],
    /// `tau . dl` of each pair's elastic shear update, Pa m.
    pub tau_dl: &'a [Real],
    /// Factor `M` and side pivot `p_3` (Pa) of each automaton for this re-split.
    pub next: &'a [(Real, Real)],
    /// Factor `M` of each automaton in the pairs' current split.
    pub rf: &'a [Real],
    /// Side pivot `p_3` of each automaton in the pairs' current split, Pa.
    pub pivot3: &'a [Real],
    /// Time step, s.
    pub dt: Real,
}

impl<'a, P, A> Shared<'a, P, A> {
    /// The same inputs with these spins and normals.
    pub(super) fn with_arrays<Q, B>(&self, angvel: &'a [B], normal: &'a [Q]) -> Shared<'a, Q, B> {
        Shared {
            update: self.update,
            angvel,
            normal,
            tau_dl: self.tau_dl,
            next: self.next,
            rf: self.rf,
            pivot3: self.pivot3,
            dt: self.dt,
        }
    }
}

/// The pair values a chunk re-splits, from its first pair `base` (vectors as `P`,
/// angular quantities as `A`, as in [`Shared`]).
pub(super) struct Chunk<'a, P = [Real; 3], A = [Real; 3]> {
    /// Index of the chunk's first pair.
    pub base: usize,
    /// Normal specific forces, Pa.
    pub sigma: &'a mut [Real],
    /// Lever arms of side `i`, m.
    pub lever: &'a mut [Real],
    /// Shear specific forces, Pa.
    pub tau: &'a mut [P],
    /// Couples on `i`, N m.
    pub couple: &'a mut [A],
}

impl<'a, P, A> Chunk<'a, P, A> {
    /// The chunk of pairs from `base`.
    pub(super) fn of(
        base: usize,
        sigma: &'a mut [Real],
        lever: &'a mut [Real],
        tau: &'a mut [P],
        couple: &'a mut [A],
    ) -> Self {
        Chunk {
            base,
            sigma,
            lever,
            tau,
            couple,
        }
    }
}

/// The inputs of the 2D pass: `[x, y]` vectors, spins about `z`.
pub(super) type Shared2<'a> = Shared<'a, [Real; 2], Real>;
/// The pair values of one chunk of a 2D pass.
pub(super) type Chunk2<'a> = Chunk<'a, [Real; 2], Real>;

/// Re-splits the pairs to re-split among the leading multiple of four pairs of the chunk,
/// adding the change of their work to `work` in pair order; returns how many pairs it
/// covered (the caller does the rest). `wide` allows the AVX-512VL build of the kernel.
pub(super) fn run(s: &Shared, c: &mut Chunk, work: &mut Real, wide: bool) -> usize {
    use super::lanes::V;
    super::avx2_kernel::avx2_kernel!(avx2::run::<V, V>, avx2::run_wide::<V, V>, wide; s, c, work)
}

/// [`run`] for 2D scenes.
pub(super) fn run_2d(s: &Shared2, c: &mut Chunk2, work: &mut Real, wide: bool) -> usize {
    use super::lanes::{F, V2};
    super::avx2_kernel::avx2_kernel!(avx2::run::<V2, F>, avx2::run_wide::<V2, F>, wide; s, c, work)
}

/// The AVX2 kernel.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::super::lanes::{
        end_constants, four, four_mut, pair_ends, within, CoupleLane, Lane, Mask, F, W,
    };
    use super::super::plastic_split::SideLaws;
    use super::super::update::normal_increment;
    use super::{Chunk, Shared};
    use crate::math::Real;
    use crate::solver::pair_class::PairConstants;
    use std::array::from_fn;

    // Vectors in `P` lanes and angular quantities in `A` lanes.
    super::super::avx2_kernel::two_builds!(<P: Lane, A: CoupleLane<P>> (
        s: &Shared<P::Elem, A::Elem>,
        c: &mut Chunk<P::Elem, A::Elem>,
        work: &mut Real,
    ) => groups);

    /// The loop over the groups of both builds.
    #[inline(always)]
    fn groups<P: Lane, A: CoupleLane<P>>(
        s: &Shared<P::Elem, A::Elem>,
        c: &mut Chunk<P::Elem, A::Elem>,
        work: &mut Real,
    ) -> usize {
        let n = c.sigma.len() / W * W;
        if s.update.consts.len() == 1 {
            for g in (0..n).step_by(W) {
                group::<P, A, true>(s, c, g, work);
            }
        } else {
            for g in (0..n).step_by(W) {
                group::<P, A, false>(s, c, g, work);
            }
        }
        n
    }

    /// The four pairs `g..g + 4` of the chunk, as the one-pair loop of
    /// `Solver::resplit_pairs`; with `ONE` for a scene of a single material
    /// (`end_constants`).
    #[inline(always)]
    fn group<P: Lane, A: CoupleLane<P>, const ONE: bool>(
        s: &Shared<P::Elem, A::Elem>,
        c: &mut Chunk<P::Elem, A::Elem>,
        g: usize,
        work: &mut Real,
    ) {
        let u = &s.update;
        let k0 = c.base + g;
        // The automaton arrays cut to one length and the pair arrays read four at a time, so
        // that each index is checked once, not once per array.
        let n = s.rf.len();
        let (next, rf, pivot3) = (&s.next[..n], &s.rf[..n], &s.pivot3[..n]);
        let (material, dpivot, angvel) = (&u.material[..n], &u.dpivot[..n], &s.angvel[..n]);
        let active: [bool; W] = four(u.active, k0);
        let class: [u32; W] = four(u.class, k0);
        let dr: [Real; W] = four(u.dr, k0);
        let (i, j) = pair_ends(u.ij, k0);
        let (i, j) = (within(i, n), within(j, n));
        let (next_i, next_j) = (i.map(|a| next[a]), j.map(|a| next[a]));
        let (mi, mj) = (next_i.map(|x| x.0), next_j.map(|x| x.0));
        let (mi0, mj0) = (i.map(|a| rf[a]), j.map(|a| rf[a]));
        let on: [bool; W] = from_fn(|l| {
            active[l] && !(mi[l] >= 1.0 && mj[l] >= 1.0 && mi0[l] >= 1.0 && mj0[l] >= 1.0)
        });
        if !on.contains(&true) {
            return;
        }
        let ci = end_constants::<ONE>(u.consts, material, i);
        let cj = end_constants::<ONE>(u.consts, material, j);
        let pc: [&PairConstants; W] = class.map(|k| &u.rows[k as usize]);
        let q = [F::new(pc.map(|p| p.q0[0])), F::new(pc.map(|p| p.q0[1]))];
        let two_g = [F::new(ci.map(|x| x.two_g)), F::new(cj.map(|x| x.two_g))];
        let dpi = F::new(ci.map(|x| x.c)) * F::new(i.map(|a| dpivot[a]));
        let dpj = F::new(cj.map(|x| x.c)) * F::new(j.map(|a| dpivot[a]));
        let dr = F::new(dr);
        let dphi = (A::gather(angvel, j) - A::gather(angvel, i)) * F::splat(s.dt);
        let kb = F::new(pc.map(|p| p.couple_stiffness[0]));
        let kt = F::new(pc.map(|p| p.couple_stiffness[1]));
        let dm_el = A::couple_increment(P::load(&s.normal[k0..]), dphi, kb, kt);
        let own = g..g + W;
        let sigma = F::new(four(c.sigma, g));
        let lever = F::new(four(c.lever, g));
        let compliance = F::new(pc.map(|p| p.compliance));
        // The start from the elastic update's values (`update::normal_increment`)...
        let w = F::new(pc.map(|p| p.weight));
        let ds_el = normal_increment(dr, compliance, w, dpi, dpj);
        let s_old_el = sigma - ds_el;
        let lever_old_el = lever - q[0] * (ds_el - dpi) / two_g[0];
        // ... and from a re-split's; each lane keeps the one of its pair.
        let m0 = [F::new(mi0), F::new(mj0)];
        let p30 = [F::new(i.map(|a| pivot3[a])), F::new(j.map(|a| pivot3[a]))];
        let split0 = SideLaws::new(q, two_g, m0, p30, [dpi, dpj]);
        let s_old_re = split0.start_force(sigma, dr);
        let lever_old_re = lever - split0.lever_shift(s_old_re, sigma);
        let elastic = Mask::from_bools(from_fn(|l| mi0[l] >= 1.0 && mj0[l] >= 1.0));
        let one = F::splat(1.0);
        let s_old = s_old_re.or(elastic, s_old_el);
        let lever_old = lever_old_re.or(elastic, lever_old_el);
        let shear0 = (compliance / split0.soft()).or(elastic, one);
        let couple0 = (F::splat(0.5) * (m0[0] + m0[1])).or(elastic, one);
        let m = [F::new(mi), F::new(mj)];
        let p3 = [F::new(next_i.map(|x| x.1)), F::new(next_j.map(|x| x.1))];
        let laws = SideLaws::new(q, two_g, m, p3, [dpi, dpj]);
        let soft = laws.soft();
        let s_new = laws.force(s_old, dr);
        let shear_factor = compliance / soft;
        let couple_factor = F::splat(0.5) * (m[0] + m[1]);
        let tau = P::load(&c.tau[own.clone()]);
        let couple = A::load(&c.couple[own.clone()]);
        let t_new = tau * (shear_factor / shear0);
        let m_new = couple + dm_el * (couple_factor - couple0);
        let lever_new = lever_old + laws.lever_shift(s_old, s_new);
        let area = F::new(pc.map(|p| p.area));
        let tau_dl = F::new(four(s.tau_dl, k0));
        let half = F::splat(0.5);
        let pair_work = area
            * (half * (s_new - sigma) * dr + (shear_factor - shear0) * tau_dl * half)
            + (m_new - couple).dot(dphi) * half;
        let (s_new, lever_new, pair_work) = (s_new.lanes(), lever_new.lanes(), pair_work.lanes());
        let sigma_out: &mut [Real; W] = four_mut(c.sigma, g);
        let lever_out: &mut [Real; W] = four_mut(c.lever, g);
        for l in 0..W {
            if on[l] {
                sigma_out[l] = s_new[l];
                lever_out[l] = lever_new[l];
                *work += pair_work[l];
            }
        }
        let on = Mask::from_bools(on);
        tau.or(on, t_new).store(&mut c.tau[own.clone()]);
        couple.or(on, m_new).store(&mut c.couple[own.clone()]);
    }
}
