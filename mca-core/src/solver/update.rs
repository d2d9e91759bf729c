//! Step 5 (second half): the elastic normal update with the solved pivot increments
//! (formulation 3.4), the lever-arm split and the normal part of the pair work; the
//! shear and couple increments (3.5, 7.2) are added with the kinematics. Runs in parallel
//! over pairs; the work is summed per fixed chunk, then over chunks in order.

use super::pair_num::PairNum;
use super::par::{ordered_sum, CHUNK};
use super::update_lanes as lanes;
use super::Solver;
use crate::math::{Dim, Real};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Updates the normal specific force of every pair that transmits force, the lever
    /// arms, `sigma_zz` of plane strain, and the normal part of the pair work (the shear
    /// and couple were updated with the kinematics).
    pub(super) fn update_pairs(&mut self) {
        let au = &mut self.automata;
        let p = &mut self.pairs;
        let consts = &self.consts;
        let (material, dpivot) = (&au.material, &au.dpivot);
        let (ij, active, class, rows, dr_all) =
            (&p.ij, &p.active, &p.class, p.classes.rows(), &p.dr);
        // Four pairs at a time (`update_lanes`).
        let lanes = self.lane_passes.then_some(lanes::Shared {
            ij,
            active,
            class,
            rows,
            material,
            consts,
            dpivot,
            dr: dr_all,
        });
        let wide = self.wide_lanes;
        let mut parts = std::mem::take(&mut self.chunk_sums);
        (p.sigma.par_chunks_mut(CHUNK), p.lever.par_chunks_mut(CHUNK))
            .into_par_iter()
            .enumerate()
            .map(|(c, (sigma, lever))| {
                let base = c * CHUNK;
                let mut work = 0.0;
                let done = match &lanes {
                    Some(s) => lanes::run(s, base, sigma, lever, &mut work, wide),
                    None => 0,
                };
                for l in done..sigma.len() {
                    let k = base + l;
                    if !active[k] {
                        continue;
                    }
                    let [i, j] = ij[k];
                    let (i, j) = (i as usize, j as usize);
                    let ci = &consts[material[i] as usize];
                    let cj = &consts[material[j] as usize];
                    let pc = &rows[class[k] as usize];
                    let dr = dr_all[k];
                    let pi = ci.c * dpivot[i];
                    let ds = normal_increment(dr, pc.compliance, pc.weight, pi, cj.c * dpivot[j]);
                    let s_old = sigma[l];
                    let s_new = s_old + ds;
                    sigma[l] = s_new;
                    lever[l] += pc.q0[0] * (ds - pi) / ci.two_g;
                    work += pc.area * (0.5 * (s_old + s_new) * dr);
                }
                work
            })
            .collect_into_vec(&mut parts);
        self.energy.pair_work += ordered_sum(&parts);
        self.chunk_sums = parts;
        if self.config.mode.has_virtual_zz() {
            for a in 0..au.len() {
                au.sigma_zz[a] += consts[au.material[a] as usize].c * au.dpivot[a];
            }
        }
    }
}

/// Elastic increment of a pair's normal specific force, Pa (formulation 3.4): the
/// distance increment `dr` (m) over the pair compliance `c` (m/Pa), plus the side pivot
/// increments `dpi`, `dpj` (Pa, already scaled by each side's coefficient) weighted by
/// the series weights `w`, `1 - w`. The plastic corrector undoes exactly this.
#[inline(always)]
pub(super) fn normal_increment<T: PairNum>(dr: T, c: T, w: T, dpi: T, dpj: T) -> T {
    dr / c + w * dpi + (T::of(1.0) - w) * dpj
}

/// Elastic increment of a pair's couple, N m (formulation 7.2): bending stiffness `kb`
/// on the relative rotation `dphi` (rad) about axes across the normal `n`, torsion
/// stiffness `kt` on its twist about `n`.
#[inline(always)]
pub(super) fn couple_increment<D: Dim>(
    n: &D::Vector,
    dphi: &D::AngVector,
    [kb, kt]: [Real; 2],
) -> D::AngVector {
    let twist = D::ang_from_axis(n, D::ang_along(dphi, n));
    (*dphi - twist) * kb + twist * kt
}
