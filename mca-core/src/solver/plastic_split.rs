//! The pair-consistent plastic corrector (formulation 6.3): each pair touching a
//! yielding automaton is re-split from its start-of-step values with the secant side
//! stiffnesses `2 G M` and the side laws `a_k + b_k x_k`,
//! `a_k = p_3k + M_k (sigma_p^n + c_k Delta p_k - p_3k)`, `b_k = 2 G_k M_k`, so both
//! sides carry one shared force (Newton's third law).
//!
//! Nothing is kept per pair: the start-of-step normal force and lever arm are recovered
//! from the pair's current values by inverting the split they were made with (the
//! elastic update, in the first re-split of a step, or the last re-split, whose `M` and
//! `p_3` each automaton keeps), and the shear and couple increment are rescaled from
//! that split's factors. The inversion is exact up to roundoff (the force is affine in
//! the start-of-step force). Runs in parallel over pairs; the work is summed per fixed
//! chunk of pairs, then over chunks in order, so nothing depends on the thread count.

use super::pair_num::PairNum;
use super::par::{ordered_sum, CHUNK};
use super::plastic_split_lanes as lanes;
use super::update::{couple_increment, normal_increment};
use super::update_lanes::Shared as UpdateInputs;
use super::Solver;
use crate::math::{Dim, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Re-splits every force-transmitting pair with a side of `M < 1` now or in its
    /// current split (so an automaton that stops yielding gets its elastic split back),
    /// with the factors `M` and side pivots `p_3` of `next`; adds the change of the pair
    /// work. Then records the split of every automaton.
    pub(super) fn resplit_pairs(&mut self) {
        let dt = self.config.dt;
        let au = &self.automata;
        let consts = &self.consts;
        let rf = &au.return_factor;
        let w = &mut self.plastic_work;
        // Only the chunks of pairs with an end of `M < 1` now or in the current split
        // have a pair to re-split.
        let skip = w.skip_cold;
        if skip {
            let next = &w.next;
            let in_zone = |a: usize| !(next[a].0 >= 1.0 && rf[a] >= 1.0);
            let pairs = self.pairs.len();
            w.zone.mark_pairs(au.len(), pairs, &self.incidence, in_zone);
        }
        let zone = &w.zone;
        let p = &mut self.pairs;
        let (ij, active, class, rows) = (&p.ij, &p.active, &p.class, p.classes.rows());
        let (pivot3, next) = (&w.pivot3, &w.next);
        let (dr_all, tau_dl, normal) = (&p.dr, &p.tau_dl, &p.normal);
        let inputs = lanes::Shared::<(), ()> {
            update: UpdateInputs {
                ij,
                active,
                class,
                rows,
                material: &au.material,
                consts,
                dpivot: &au.dpivot,
                dr: dr_all,
            },
            angvel: &[],
            normal: &[],
            tau_dl,
            next,
            rf,
            pivot3,
            dt,
        };
        // Four pairs at a time (`plastic_split_lanes`), in 3D or in 2D.
        let on = self.lane_passes;
        let wide = self.wide_lanes;
        let lanes = match (D::ang_xyz(&au.angvel), D::xyz(normal)) {
            (Some(angvel), Some(normal)) if on => Some(inputs.with_arrays(angvel, normal)),
            _ => None,
        };
        let lanes_2d = match (D::ang_z(&au.angvel), D::xy(normal)) {
            (Some(angvel), Some(normal)) if on => Some(inputs.with_arrays(angvel, normal)),
            _ => None,
        };
        let mut parts = std::mem::take(&mut self.chunk_sums);
        (
            p.sigma.par_chunks_mut(CHUNK),
            p.lever.par_chunks_mut(CHUNK),
            p.tau.par_chunks_mut(CHUNK),
            p.couple.par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .map(|(chunk, (sigma, lever, tau, couple))| {
                let base = chunk * CHUNK;
                let mut work = 0.0;
                if skip && !zone.visits(chunk) {
                    return work;
                }
                let mut done = 0;
                if let Some(shared) = &lanes {
                    if let (Some(tau), Some(couple)) = (D::xyz_mut(tau), D::ang_xyz_mut(couple)) {
                        let mut c = lanes::Chunk::of(base, sigma, lever, tau, couple);
                        done = lanes::run(shared, &mut c, &mut work, wide);
                    }
                }
                if let Some(shared) = &lanes_2d {
                    if let (Some(tau), Some(couple)) = (D::xy_mut(tau), D::ang_z_mut(couple)) {
                        let mut c = lanes::Chunk::of(base, sigma, lever, tau, couple);
                        done = lanes::run_2d(shared, &mut c, &mut work, wide);
                    }
                }
                for l in done..sigma.len() {
                    let k = base + l;
                    if !active[k] {
                        continue;
                    }
                    let [i, j] = ij[k];
                    let (i, j) = (i as usize, j as usize);
                    let ((mi, pi3), (mj, pj3)) = (next[i], next[j]);
                    let ((mi0, pi0), (mj0, pj0)) = ((rf[i], pivot3[i]), (rf[j], pivot3[j]));
                    if mi >= 1.0 && mj >= 1.0 && mi0 >= 1.0 && mj0 >= 1.0 {
                        continue;
                    }
                    let ci = &consts[au.material[i] as usize];
                    let cj = &consts[au.material[j] as usize];
                    let pc = &rows[class[k] as usize];
                    let [qi, qj] = pc.q0;
                    let dpi = ci.c * au.dpivot[i];
                    let dpj = cj.c * au.dpivot[j];
                    let dr = dr_all[k];
                    // The kinematics' rotation increment: the spins are unchanged until
                    // the second half kick.
                    let dphi = (au.angvel[j] - au.angvel[i]) * dt;
                    let dm_el = couple_increment::<D>(&normal[k], &dphi, pc.couple_stiffness);
                    // The side laws of the pair for the factors and side pivots `m`, `p3`.
                    let split =
                        |m, p3| SideLaws::new([qi, qj], [ci.two_g, cj.two_g], m, p3, [dpi, dpj]);
                    let (s_old, lever_old, shear0, couple0) = if mi0 >= 1.0 && mj0 >= 1.0 {
                        // Elastically split values (the elastic update's in the first
                        // re-split of a step): undo the elastic increment.
                        let (c, w) = (pc.compliance, pc.weight);
                        let ds_el = normal_increment(dr, c, w, dpi, dpj);
                        let s_old = sigma[l] - ds_el;
                        (s_old, lever[l] - qi * (ds_el - dpi) / ci.two_g, 1.0, 1.0)
                    } else {
                        let split0 = split([mi0, mj0], [pi0, pj0]);
                        let s_old = split0.start_force(sigma[l], dr);
                        let lever_old = lever[l] - split0.lever_shift(s_old, sigma[l]);
                        (
                            s_old,
                            lever_old,
                            pc.compliance / split0.soft(),
                            0.5 * (mi0 + mj0),
                        )
                    };
                    let laws = split([mi, mj], [pi3, pj3]);
                    let soft = laws.soft();
                    let s_new = laws.force(s_old, dr);
                    // The shear is the elastic update's, rescaled from the compliance
                    // `C` to the secant `soft`: `(dl + tau_0 C) / soft`; its work changes
                    // with the factor, along the sliding increment. The couple
                    // increment is the elastic one times the mean factor `M`. Both
                    // rescale the current split's values (`M > 0`, so `soft` is finite).
                    let shear_factor = pc.compliance / soft;
                    let couple_factor = 0.5 * (mi + mj);
                    let t_new = tau[l] * (shear_factor / shear0);
                    let m_new = couple[l] + dm_el * (couple_factor - couple0);
                    lever[l] = lever_old + laws.lever_shift(s_old, s_new);
                    work += pc.area
                        * (0.5 * (s_new - sigma[l]) * dr
                            + (shear_factor - shear0) * tau_dl[k] * 0.5)
                        + (m_new - couple[l]).dot(&dphi) * 0.5;
                    sigma[l] = s_new;
                    tau[l] = t_new;
                    couple[l] = m_new;
                }
                work
            })
            .collect_into_vec(&mut parts);
        self.energy.pair_work += ordered_sum(&parts);
        self.chunk_sums = parts;
        w.record_split(&mut self.automata.return_factor);
    }
}

/// The two side laws of a pair in a split (6.3): side `k` carries
/// `a_k + b_k x_k` with `a_k = p_3k + M_k (sigma^n + dp_k - p_3k)`, `b_k = 2 G_k M_k`,
/// over its share `x_k` of the face deformation (m).
pub(super) struct SideLaws<T> {
    /// Distances from each centre to the contact point, m.
    q: [T; 2],
    /// `2 G` of each side, Pa.
    two_g: [T; 2],
    /// Factors `M` of the sides.
    m: [T; 2],
    /// Side pivots `p_3`, Pa.
    p3: [T; 2],
    /// Pivot increments of the sides, already scaled by their coefficients, Pa.
    dp: [T; 2],
    /// The secant side compliances `q_k / b_k`, m/Pa (each law's one division).
    u: [T; 2],
}

impl<T: PairNum> SideLaws<T> {
    /// The laws of sides at the distances `q` (m) with `2 G` of `two_g` (Pa), factors
    /// `m`, side pivots `p3` (Pa) and scaled pivot increments `dp` (Pa).
    #[inline(always)]
    pub(super) fn new(q: [T; 2], two_g: [T; 2], m: [T; 2], p3: [T; 2], dp: [T; 2]) -> Self {
        // No closures here: the lanes must inline every operation into their AVX2 code.
        let u = [q[0] / (two_g[0] * m[0]), q[1] / (two_g[1] * m[1])];
        SideLaws {
            q,
            two_g,
            m,
            p3,
            dp,
            u,
        }
    }

    /// `a_k` of each side for the start-of-step normal force `s0` (Pa), Pa.
    #[inline(always)]
    fn offsets(&self, s0: T) -> [T; 2] {
        let (p3, m, dp) = (self.p3, self.m, self.dp);
        [
            p3[0] + m[0] * (s0 + dp[0] - p3[0]),
            p3[1] + m[1] * (s0 + dp[1] - p3[1]),
        ]
    }

    /// The series secant compliance `q_i / b_i + q_j / b_j`, m/Pa.
    #[inline(always)]
    pub(super) fn soft(&self) -> T {
        self.u[0] + self.u[1]
    }

    /// The shared normal force (Pa) of the split for the start-of-step force `s0` (Pa)
    /// and the distance increment `dr` (m).
    #[inline(always)]
    pub(super) fn force(&self, s0: T, dr: T) -> T {
        let [ai, aj] = self.offsets(s0);
        (dr + ai * self.u[0] + aj * self.u[1]) / self.soft()
    }

    /// The start-of-step force (Pa) of which [`SideLaws::force`] is `s` (Pa) for the
    /// distance increment `dr` (m): the force is affine in `s0`, with slope
    /// `(q_i / 2G_i + q_j / 2G_j) / soft`.
    #[inline(always)]
    pub(super) fn start_force(&self, s: T, dr: T) -> T {
        let [qi, qj] = self.q;
        let (ei, ej) = (qi / self.two_g[0], qj / self.two_g[1]);
        let one = T::of(1.0);
        let free = dr
            + self.p3[0] * (one - self.m[0]) * self.u[0]
            + self.p3[1] * (one - self.m[1]) * self.u[1]
            + ei * self.dp[0]
            + ej * self.dp[1];
        (s * self.soft() - free) / (ei + ej)
    }

    /// The change of the lever arm of `i` (m) when the force goes from the start-of-step
    /// `s0` to `s` (Pa): side `i`'s share `q_i (s - a_i) / b_i` of the face deformation.
    #[inline(always)]
    pub(super) fn lever_shift(&self, s0: T, s: T) -> T {
        let [ai, _] = self.offsets(s0);
        (s - ai) * self.u[0]
    }
}

#[cfg(test)]
mod tests {
    use super::SideLaws;
    use crate::math::Real;
    use proptest::prelude::*;

    proptest! {
        /// The start-of-step force recovered from a split's force is the one the force
        /// was made from, to roundoff, for any factors, pivots and increments; and at
        /// `M = 1` on both sides the split is the elastic series law.
        #[test]
        fn a_split_inverts_to_its_start_of_step_force(
            q in prop::array::uniform2(1e-4..1e-2 as Real),
            two_g in prop::array::uniform2(1e10..2e11 as Real),
            m in prop::array::uniform2(0.05..1.0 as Real),
            p3 in prop::array::uniform2(-5e8..5e8 as Real),
            dp in prop::array::uniform2(-1e6..1e6 as Real),
            s0 in -5e8..5e8 as Real,
            dr in -1e-7..1e-7 as Real,
        ) {
            let laws = SideLaws::new(q, two_g, m, p3, dp);
            let s = laws.force(s0, dr);
            let back = laws.start_force(s, dr);
            let scale = s0.abs() + s.abs() + p3[0].abs() + p3[1].abs();
            prop_assert!(
                (back - s0).abs() <= 1e-12 * scale,
                "s0 {s0:e} -> s {s:e} -> {back:e}"
            );
            let elastic = SideLaws::new(q, two_g, [1.0; 2], p3, dp);
            let c = q[0] / two_g[0] + q[1] / two_g[1];
            let w = (q[0] / two_g[0]) / c;
            let s_el = s0 + dr / c + w * dp[0] + (1.0 - w) * dp[1];
            prop_assert!((elastic.force(s0, dr) - s_el).abs() <= 1e-12 * (scale + s_el.abs()));
            // The two sides' shares of the face deformation add up to `dr`.
            let flipped = SideLaws::new(
                [q[1], q[0]],
                [two_g[1], two_g[0]],
                [m[1], m[0]],
                [p3[1], p3[0]],
                [dp[1], dp[0]],
            );
            let shares = laws.lever_shift(s0, s) + flipped.lever_shift(s0, s);
            // Each share is a force difference times a compliance, so its roundoff
            // scales with the forces times the largest compliance, whatever `dr` is
            // (at `dr = 0` the shares cancel to that roundoff, not to zero).
            let compliance = q[0] / (two_g[0] * m[0]) + q[1] / (two_g[1] * m[1]);
            let roundoff = 1e-13 * (scale + dp[0].abs() + dp[1].abs()) * compliance;
            prop_assert!(
                (shares - dr).abs() <= 1e-9 * dr.abs() + roundoff,
                "{shares:e} vs {dr:e} (roundoff {roundoff:e})"
            );
        }
    }
}
