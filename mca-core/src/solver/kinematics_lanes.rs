//! The pair kinematics of [`super::kinematics`] for 3D scenes, four pairs at a time
//! (2D scenes: `kinematics_lanes_2d`, with the same inputs).
//!
//! Each value goes through the same floating-point operations, in the same order, as in
//! the one-pair loop: sums and products are not reassociated and nothing is fused, and
//! the sine and cosine of the twirl are the series of `math::small_angle` evaluated in
//! the lanes (the library's, lane by lane, past its range). The results are
//! therefore the same bit for bit (tested); only the arithmetic of four pairs shares
//! AVX2 instructions. Processors without AVX2 (detected at run time) and other
//! architectures use the one-pair loop.

use super::pair_class::PairConstants;
use crate::math::Real;

/// Read-only inputs of the pass, with vectors as `P` (`[x, y, z]`, or `[x, y]` in 2D)
/// and angular quantities as `A` (`[x, y, z]`, or the number about `z` in 2D).
pub(super) struct Shared<'a, P = [Real; 3], A = [Real; 3]> {
    /// Automaton positions, m.
    pub pos: &'a [P],
    /// Automaton velocities (mid-step), m/s.
    pub vel: &'a [P],
    /// Automaton spins (mid-step), rad/s.
    pub angvel: &'a [A],
    /// Automata of each pair.
    pub ij: &'a [[u32; 2]],
    /// Lever arm of side `i` of each pair, m.
    pub lever: &'a [Real],
    /// Constants class of each pair.
    pub class: &'a [u32],
    /// Constants of each class.
    pub rows: &'a [PairConstants],
    /// State of each pair ([`super::pair_state`]); empty without switching (all pairs
    /// stay as they are).
    pub state: &'a [u8],
    /// Time step, s.
    pub dt: Real,
}

impl<'a, P, A> Shared<'a, P, A> {
    /// The same pair inputs with these automaton arrays.
    pub(super) fn with_automata<Q, B>(
        &self,
        pos: &'a [Q],
        vel: &'a [Q],
        angvel: &'a [B],
    ) -> Shared<'a, Q, B> {
        Shared {
            pos,
            vel,
            angvel,
            ij: self.ij,
            lever: self.lever,
            class: self.class,
            rows: self.rows,
            state: self.state,
            dt: self.dt,
        }
    }
}

/// The pair state of one chunk of pairs (all slices of the chunk's length; `gap`,
/// `dl` and `dphi` empty when the scene does not keep them), with vectors as `P` and
/// angular quantities as `A` (as in [`Shared`]).
pub(super) struct Chunk<'a, P = [Real; 3], A = [Real; 3]> {
    /// Index of the chunk's first pair.
    pub base: usize,
    /// Shear specific force, Pa.
    pub tau: &'a mut [P],
    /// Couple, N m.
    pub couple: &'a mut [A],
    /// Unit normal.
    pub normal: &'a mut [P],
    /// Distance, m.
    pub dist: &'a mut [Real],
    /// Distance increment of the step, m.
    pub dr: &'a mut [Real],
    /// Whether each pair transmits force (set for unlinked pairs with switching).
    pub active: &'a mut [bool],
    /// Open gap of each unlinked pair, m (empty without switching).
    pub gap: &'a mut [Real],
    /// Sliding increment of the step, m (empty when not kept).
    pub dl: &'a mut [P],
    /// `tau . dl` of the elastic shear update, Pa m (0 for pairs that transmit no
    /// force; empty when not kept).
    pub tau_dl: &'a mut [Real],
    /// Relative rotation increment of the step, rad (empty when not kept).
    pub dphi: &'a mut [A],
}

/// The vectors of one chunk of pairs in the kernel's layouts, when the scene's arrays
/// have them: shear, couple, normal, sliding and rotation increments.
pub(super) type ChunkVectors<'c, P, A> = (
    Option<&'c mut [P]>,
    Option<&'c mut [A]>,
    Option<&'c mut [P]>,
    Option<&'c mut [P]>,
    Option<&'c mut [A]>,
);

impl<'c, P, A> Chunk<'c, P, A> {
    /// The chunk of pairs from `base`, if all its vectors fit the kernel's layouts.
    pub(super) fn of(
        base: usize,
        vectors: ChunkVectors<'c, P, A>,
        dist: &'c mut [Real],
        dr: &'c mut [Real],
        active: &'c mut [bool],
        gap: &'c mut [Real],
        tau_dl: &'c mut [Real],
    ) -> Option<Self> {
        let (Some(tau), Some(couple), Some(normal), Some(dl), Some(dphi)) = vectors else {
            return None;
        };
        Some(Chunk {
            base,
            tau,
            couple,
            normal,
            dist,
            dr,
            active,
            gap,
            dl,
            tau_dl,
            dphi,
        })
    }
}

/// Updates the leading multiple of four pairs of the chunk, adding their pair work to
/// `work` in pair order; returns how many pairs it updated (the caller does the rest).
/// `wide` allows the AVX-512VL build of the kernel.
pub(super) fn run(s: &Shared, c: &mut Chunk, work: &mut Real, wide: bool) -> usize {
    super::avx2_kernel::avx2_kernel!(avx2::run, avx2::run_wide, wide; s, c, work)
}

/// The AVX2 kernel.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::super::lanes::{four, pair_ends, within, CoupleLane, Mask, F, V, W};
    use super::{Chunk, Shared};
    use crate::math::small_angle::{series_sin_cos, SERIES_BELOW};
    use crate::math::Real;
    use crate::solver::kinematics::close_gap;
    use crate::solver::pair_class::PairConstants;
    use crate::solver::pair_state;
    use crate::solver::prefetch;

    /// The tilt of formulation 7.3 (`D3::tilt`): the smallest rotation taking the unit
    /// `a` onto the unit `b`, applied to `v`; `-v` for antiparallel normals.
    #[inline(always)]
    fn tilt(v: V, a: V, b: V) -> V {
        let k = a.cross(b);
        let c = a.dot(b);
        let turned = v * c + k.cross(v) + k * (k.dot(v) / (F::splat(1.0) + c));
        turned.or(c.le(F::splat(-1.0 + 1e-12)), -v)
    }

    /// Rodrigues rotation about the unit `n` by the angle of sine `s` and cosine `c`.
    #[inline(always)]
    fn rodrigues(v: V, n: V, s: F, c: F) -> V {
        v * c + n.cross(v) * s + n * (n.dot(v) * (F::splat(1.0) - c))
    }

    super::super::avx2_kernel::two_builds!((s: &Shared, c: &mut Chunk, work: &mut Real) => groups);

    /// The loop over the groups of both builds.
    #[inline(always)]
    fn groups(s: &Shared, c: &mut Chunk, work: &mut Real) -> usize {
        let n = c.tau.len() / W * W;
        let fetch = prefetch::worth_it(s.ij.len());
        for g in (0..n).step_by(W) {
            if fetch {
                ends_ahead(s, c.base + g + prefetch::AHEAD_PAIRS);
            }
            group(s, c, g, work);
        }
        n
    }

    /// Fetches the motion of the `j` ends of the four pairs from `k` (their `i` ends
    /// follow each other in memory, which the hardware fetches by itself).
    #[inline(always)]
    fn ends_ahead(s: &Shared, k: usize) {
        for p in s.ij.get(k..k + W).unwrap_or_default() {
            let j = p[1] as usize;
            prefetch::element(s.pos, j);
            prefetch::element(s.vel, j);
            prefetch::element(s.angvel, j);
        }
    }

    /// The four pairs `g..g + 4` of the chunk, as the one-pair loop of
    /// `Solver::pair_kinematics`.
    #[inline(always)]
    fn group(s: &Shared, c: &mut Chunk, g: usize, work: &mut Real) {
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
        let d = V::gather(pos, j) - V::gather(pos, i);
        let r = d.norm();
        let n = d * (F::splat(1.0) / r);
        let r_old = F::new(four(c.dist, g));
        let qi = F::new(four(s.lever, k0));
        let qj = r_old - qi;
        let n_old = V::load(&c.normal[own.clone()]);
        let mid = n_old + n;
        let n_mid = mid * (F::splat(1.0) / mid.norm());
        let (wi, wj) = (V::gather(angvel, i), V::gather(angvel, j));
        let spin = wi * qi + wj * qj;
        let w = (V::gather(vel, j) - V::gather(vel, i)) - spin.cross(n_mid);
        let dl = (w - n * n.dot(w)) * dt;
        let dphi = (wj - wi) * dt;
        let twirl = F::splat(0.5) * (wi + wj).dot(n) * dt;
        let tau_old = V::load(&c.tau[own.clone()]);
        let tau_tilted = tilt(tau_old, n_old, n);
        let couple_tilted = tilt(V::load(&c.couple[own.clone()]), n_old, n);
        // The twirl (`D3::twirl_both`): none for a zero angle.
        // The series of `small_angle::sin_cos` in all lanes; a lane past its range
        // takes the library's values, as the scalar function does.
        let (mut sin, mut cos) = series_sin_cos(twirl, F::splat);
        let angle = twirl.lanes();
        if angle.iter().any(|a| a.abs() >= SERIES_BELOW) {
            let (mut s, mut c) = (sin.lanes(), cos.lanes());
            for l in 0..W {
                if angle[l].abs() >= SERIES_BELOW {
                    (s[l], c[l]) = angle[l].sin_cos();
                }
            }
            (sin, cos) = (F::new(s), F::new(c));
        }
        let turns = twirl.ne(F::splat(0.0));
        let mut tau = tau_tilted.or(turns, rodrigues(tau_tilted, n, sin, cos));
        let couple = couple_tilted.or(turns, rodrigues(couple_tilted, n, sin, cos));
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
        // Elastic shear and couple increments of the pairs that transmit force.
        let pc: [&PairConstants; W] = class.map(|k| &s.rows[k as usize]);
        let compliance = F::new(pc.map(|p| p.compliance));
        let kb = F::new(pc.map(|p| p.couple_stiffness[0]));
        let kt = F::new(pc.map(|p| p.couple_stiffness[1]));
        let area = F::new(pc.map(|p| p.area));
        let t_new = tau + dl * (F::splat(1.0) / compliance);
        let m_new = couple + V::couple_increment(n, dphi, kb, kt);
        let pair_work = area * ((tau + t_new).dot(dl) * F::splat(0.5))
            + (couple + m_new).dot(dphi) * F::splat(0.5);
        let on: [bool; W] = four(c.active, g);
        let pair_work = pair_work.lanes();
        for l in 0..W {
            if on[l] {
                *work += pair_work[l];
            }
        }
        let active = Mask::from_bools(on);
        tau.or(active, t_new).store(&mut c.tau[own.clone()]);
        couple.or(active, m_new).store(&mut c.couple[own.clone()]);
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
            dphi.store(&mut c.dphi[own.clone()]);
        }
    }
}
