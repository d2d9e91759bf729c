//! Pair kinematics (formulation 2) and the rotation of stored pair vectors with the
//! pair frame (7.3). Runs in parallel over pairs; each pair writes only its own entries.

use super::par::CHUNK;
use super::state::pair_state;
use super::Solver;
use crate::math::{Dim, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Step 3-4: distance change from positions, sliding of the contact point including
    /// the spins, relative rotation; tilt and twirl of the stored shear and couple.
    pub(super) fn pair_kinematics(&mut self) {
        let dt = self.config.dt;
        let a = &self.automata;
        let p = &mut self.pairs;
        let (ij, lever, state) = (&p.ij, &p.lever, &p.state);
        (
            p.tau.par_chunks_mut(CHUNK),
            p.couple.par_chunks_mut(CHUNK),
            p.gap.par_chunks_mut(CHUNK),
            p.active.par_chunks_mut(CHUNK),
            p.dist.par_chunks_mut(CHUNK),
            p.normal.par_chunks_mut(CHUNK),
            p.dr.par_chunks_mut(CHUNK),
            p.dl.par_chunks_mut(CHUNK),
            p.dphi.par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .for_each(
                |(c, (tau_c, couple_c, gap_c, active_c, dist_c, normal_c, dr_c, dl_c, dphi_c))| {
                    let base = c * CHUNK;
                    for l in 0..tau_c.len() {
                        let k = base + l;
                        let [i, j] = ij[k];
                        let (i, j) = (i as usize, j as usize);
                        let d = a.pos[j] - a.pos[i];
                        let r = d.norm();
                        let n = d * (1.0 / r);
                        let r_old = dist_c[l];
                        let qi = lever[k];
                        let qj = r_old - qi;
                        let n_old = normal_c[l];
                        // The spins are mid-step values, so they act on the mid-step
                        // normal: with the end-of-step normal a rigid rotation by
                        // `theta` about an axis oblique to the pair would slide the
                        // contact point by `O(theta^2) r` per step (a spurious shear
                        // stress under rigid motion); with the mid-step normal the
                        // sliding of a rigid rotation is `r (theta - 2 sin(theta / 2))`.
                        let mid = n_old + n;
                        let n_mid = mid * (1.0 / mid.norm());
                        let spin = a.angvel[i] * qi + a.angvel[j] * qj;
                        let w = (a.vel[j] - a.vel[i]) - D::ang_cross(&spin, &n_mid);
                        let dl = (w - n * n.dot(&w)) * dt;
                        let dphi = (a.angvel[j] - a.angvel[i]) * dt;
                        let twirl = 0.5 * D::ang_along(&(a.angvel[i] + a.angvel[j]), &n) * dt;
                        let tau_old = tau_c[l];
                        let mut tau = D::twirl(&D::tilt(&tau_old, &n_old, &n), &n, twirl);
                        let mag = tau_old.norm();
                        tau -= n * n.dot(&tau);
                        let now = tau.norm();
                        if now > 0.0 {
                            tau = tau * (mag / now);
                        }
                        tau_c[l] = tau;
                        couple_c[l] =
                            D::twirl_ang(&D::tilt_ang(&couple_c[l], &n_old, &n), &n, twirl);
                        let mut dr = r - r_old;
                        if S::ACTIVE && state[k] != pair_state::LINKED {
                            // Gap memory (formulation 9.1): only the closing part of dr loads.
                            if gap_c[l] > 0.0 {
                                let g = gap_c[l] + dr;
                                if g > 0.0 {
                                    gap_c[l] = g;
                                    dr = 0.0;
                                    active_c[l] = false;
                                } else {
                                    gap_c[l] = 0.0;
                                    dr = g;
                                    active_c[l] = true;
                                }
                            } else {
                                active_c[l] = true;
                            }
                        }
                        dist_c[l] = r;
                        normal_c[l] = n;
                        dr_c[l] = dr;
                        dl_c[l] = dl;
                        dphi_c[l] = dphi;
                    }
                },
            );
    }
}
