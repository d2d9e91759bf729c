//! The normal update of [`super::update`], four pairs at a time (2D and 3D: it has
//! only scalars).
//!
//! As in `kinematics_lanes`: each value goes through the same floating-point
//! operations, in the same order, as in the one-pair loop, so the results are the same
//! bit for bit (tested). Processors without AVX2 and other architectures use the
//! one-pair loop.

use super::pair_class::PairConstants;
use crate::material::SplitConstants;
use crate::math::Real;

/// Read-only inputs of the pass.
#[derive(Clone, Copy)]
pub(super) struct Shared<'a> {
    /// Automata of each pair.
    pub ij: &'a [[u32; 2]],
    /// Whether each pair transmits force.
    pub active: &'a [bool],
    /// Constants class of each pair.
    pub class: &'a [u32],
    /// Constants of each class.
    pub rows: &'a [PairConstants],
    /// Material of each automaton.
    pub material: &'a [u16],
    /// Split constants of each material.
    pub consts: &'a [SplitConstants],
    /// Pivot increment of each automaton, Pa.
    pub dpivot: &'a [Real],
    /// Distance increment of each pair, m.
    pub dr: &'a [Real],
}

/// Updates the pairs that transmit force among the leading multiple of four pairs of
/// the chunk of pairs `base..` (normal force `sigma`, Pa, and lever arm `lever`, m),
/// adding their normal work to `work` in pair order; returns how many pairs it covered
/// (the caller does the rest). `wide` allows the AVX-512VL build of the kernel.
pub(super) fn run(
    s: &Shared,
    base: usize,
    sigma: &mut [Real],
    lever: &mut [Real],
    work: &mut Real,
    wide: bool,
) -> usize {
    super::avx2_kernel::avx2_kernel!(avx2::run, avx2::run_wide, wide; s, base, sigma, lever, work)
}

/// The AVX2 kernel.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::super::lanes::{end_constants, four, four_mut, pair_ends, within, ClassLanes, F, W};
    use super::super::update::normal_increment;
    use super::Shared;
    use crate::math::Real;

    super::super::avx2_kernel::two_builds!((
        s: &Shared,
        base: usize,
        sigma: &mut [Real],
        lever: &mut [Real],
        work: &mut Real,
    ) => groups);

    /// The loop over the groups of both builds.
    #[inline(always)]
    fn groups(
        s: &Shared,
        base: usize,
        sigma: &mut [Real],
        lever: &mut [Real],
        work: &mut Real,
    ) -> usize {
        if s.consts.len() == 1 {
            groups_of::<true>(s, base, sigma, lever, work)
        } else {
            groups_of::<false>(s, base, sigma, lever, work)
        }
    }

    /// The loop, with `ONE` for a scene of a single material (`end_constants`).
    #[inline(always)]
    fn groups_of<const ONE: bool>(
        s: &Shared,
        base: usize,
        sigma: &mut [Real],
        lever: &mut [Real],
        work: &mut Real,
    ) -> usize {
        let n = sigma.len() / W * W;
        // The automaton arrays cut to one length and the pair arrays read four at a time, so
        // that each index is checked once, not once per array.
        let na = s.material.len();
        let dpivot = &s.dpivot[..na];
        for g in (0..n).step_by(W) {
            let k0 = base + g;
            let on: [bool; W] = four(s.active, k0);
            if !on.contains(&true) {
                continue;
            }
            let (i, j) = pair_ends(s.ij, k0);
            let (i, j) = (within(i, na), within(j, na));
            let class: [u32; W] = four(s.class, k0);
            let ci = end_constants::<ONE>(s.consts, s.material, i);
            let cj = end_constants::<ONE>(s.consts, s.material, j);
            let pc = ClassLanes::of(s.rows, class);
            let dr = F::new(four(s.dr, k0));
            let pi = F::new(ci.map(|x| x.c)) * F::new(i.map(|a| dpivot[a]));
            let pj = F::new(cj.map(|x| x.c)) * F::new(j.map(|a| dpivot[a]));
            let w = pc.get(|p| p.weight);
            let ds = normal_increment(dr, pc.get(|p| p.compliance), w, pi, pj);
            let sigma: &mut [Real; W] = four_mut(sigma, g);
            let lever: &mut [Real; W] = four_mut(lever, g);
            let s_old = F::new(*sigma);
            let s_new = s_old + ds;
            let lever_new =
                F::new(*lever) + pc.get(|p| p.q0[0]) * (ds - pi) / F::new(ci.map(|x| x.two_g));
            let pair_work = pc.get(|p| p.area) * (F::splat(0.5) * (s_old + s_new) * dr);
            let (s_new, lever_new, pair_work) =
                (s_new.lanes(), lever_new.lanes(), pair_work.lanes());
            for l in 0..W {
                if on[l] {
                    sigma[l] = s_new[l];
                    lever[l] = lever_new[l];
                    *work += pair_work[l];
                }
            }
        }
        n
    }
}
