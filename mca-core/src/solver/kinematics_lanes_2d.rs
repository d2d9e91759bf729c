//! The pair kinematics of [`super::kinematics`] for 2D scenes, four pairs at a time.
//!
//! As in `kinematics_lanes` (3D): each value goes through the same floating-point
//! operations, in the same order, as in the one-pair loop with `D2`'s vector algebra
//! (in-plane tilt, no twirl, spins and couples about `z`), so the results are the same
//! bit for bit (tested). Processors without AVX2 and other architectures use the
//! one-pair loop.

use super::kinematics_lanes::{Chunk, Shared};
use crate::math::Real;

/// The inputs of the 2D pass: `[x, y]` vectors, spins about `z`.
pub(super) type Shared2<'a> = Shared<'a, [Real; 2], Real>;
/// The pair state of one chunk of a 2D pass.
pub(super) type Chunk2<'a> = Chunk<'a, [Real; 2], Real>;

/// Updates the leading multiple of four pairs of the chunk, adding their pair work to
/// `work` in pair order; returns how many pairs it updated (the caller does the rest).
/// `wide` allows the AVX-512VL build of the kernel.
pub(super) fn run(s: &Shared2, c: &mut Chunk2, work: &mut Real, wide: bool) -> usize {
    super::avx2_kernel::avx2_kernel!(avx2::run, avx2::run_wide, wide; s, c, work)
}

/// The AVX2 kernel.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::super::lanes::{four, pair_ends, within, CoupleLane, Mask, F, V2, W};
    use super::{Chunk2, Shared2};
    use crate::math::Real;
    use crate::solver::kinematics::close_gap;
    use crate::solver::pair_class::PairConstants;
    use crate::solver::pair_state;

    super::super::avx2_kernel::two_builds!((s: &Shared2, c: &mut Chunk2, work: &mut Real) => groups);

    /// The loop over the groups of both builds.
    #[inline(always)]
    fn groups(s: &Shared2, c: &mut Chunk2, work: &mut Real) -> usize {
        let n = c.tau.len() / W * W;
        for g in (0..n).step_by(W) {
            group(s, c, g, work);
        }
        n
    }

    /// The four pairs `g..g + 4` of the chunk, as the one-pair loop of
    /// `Solver::pair_kinematics` in 2D.
    #[inline(always)]
    fn group(s: &Shared2, c: &mut Chunk2, g: usize, work: &mut Real) {
        let dt = F::splat(s.dt);
        let k0 = c.base + g;
        // The automaton arrays cut to one length and the pair arrays read four at a time, so
        // that each index is checked once, not once per array.
        let na = s.pos.len();
        let (pos, vel, angvel) = (s.pos, &s.vel[..na], &s.angvel[..na]);
        let (i, j) = pair_ends(s.ij, k0);
        let (i, j) = (within(i, na), within(j, na));
        let own = g..g + W;
        let class: [u32; W] = four(s.class, k0);
        let d = V2::gather(pos, j) - V2::gather(pos, i);
        let r = d.norm();
        let n = d * (F::splat(1.0) / r);
        let r_old = F::new(four(c.dist, g));
        let qi = F::new(four(s.lever, k0));
        let qj = r_old - qi;
        let n_old = V2::load(&c.normal[own.clone()]);
        let mid = n_old + n;
        let n_mid = mid * (F::splat(1.0) / mid.norm());
        let wi = F::new(i.map(|a| angvel[a]));
        let wj = F::new(j.map(|a| angvel[a]));
        let spin = wi * qi + wj * qj;
        // `D2::ang_cross(spin, n_mid) = (-spin n_y, spin n_x)`.
        let spin_cross = V2 {
            x: -spin * n_mid.y,
            y: spin * n_mid.x,
        };
        let w = (V2::gather(vel, j) - V2::gather(vel, i)) - spin_cross;
        let dl = (w - n * n.dot(w)) * dt;
        let dphi = (wj - wi) * dt;
        // `D2::tilt`: the in-plane rotation taking `n_old` onto `n`. The couple about
        // `z` neither tilts nor twirls, nor does anything twirl in the plane.
        let tau_old = V2::load(&c.tau[own.clone()]);
        let (cos, sin) = (n_old.dot(n), n_old.x * n.y - n_old.y * n.x);
        let mut tau = V2 {
            x: cos * tau_old.x - sin * tau_old.y,
            y: sin * tau_old.x + cos * tau_old.y,
        };
        let couple = F::new(four(c.couple, g));
        let mag = tau_old.norm();
        tau = tau - n * n.dot(tau);
        let now = tau.norm();
        tau = tau.or(now.gt(F::splat(0.0)), tau * (mag / now));
        let mut dr = r - r_old;
        if !s.state.is_empty() {
            let mut d = dr.lanes();
            for (l, d) in d.iter_mut().enumerate() {
                if s.state[k0 + l] != pair_state::LINKED {
                    (*d, c.active[g + l]) = close_gap(&mut c.gap[g + l], *d);
                }
            }
            dr = F::new(d);
        }
        // Elastic shear and couple increments of the pairs that transmit force
        // (`update::couple_increment` with `D2`'s zero twist).
        let pc: [&PairConstants; W] = class.map(|k| &s.rows[k as usize]);
        let compliance = F::new(pc.map(|p| p.compliance));
        let kb = F::new(pc.map(|p| p.couple_stiffness[0]));
        let kt = F::new(pc.map(|p| p.couple_stiffness[1]));
        let area = F::new(pc.map(|p| p.area));
        let t_new = tau + dl * (F::splat(1.0) / compliance);
        let m_new = couple + F::couple_increment(n, dphi, kb, kt);
        let half = F::splat(0.5);
        let pair_work = area * ((tau + t_new).dot(dl) * half) + (couple + m_new) * dphi * half;
        let on: [bool; W] = four(c.active, g);
        let pair_work = pair_work.lanes();
        for l in 0..W {
            if on[l] {
                *work += pair_work[l];
            }
        }
        let active = Mask::from_bools(on);
        tau.or(active, t_new).store(&mut c.tau[own.clone()]);
        c.couple[own.clone()].copy_from_slice(&couple.or(active, m_new).lanes());
        n.store(&mut c.normal[own.clone()]);
        c.dist[own.clone()].copy_from_slice(&r.lanes());
        c.dr[own.clone()].copy_from_slice(&dr.lanes());
        if !c.dl.is_empty() {
            dl.store(&mut c.dl[own.clone()]);
        }
        if !c.tau_dl.is_empty() {
            let shear_work = F::splat(0.0).or(active, t_new.dot(dl));
            c.tau_dl[own.clone()].copy_from_slice(&shear_work.lanes());
        }
        if !c.dphi.is_empty() {
            c.dphi[own.clone()].copy_from_slice(&dphi.lanes());
        }
    }
}
