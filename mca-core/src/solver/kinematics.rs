//! Pair kinematics (formulation 2) and the rotation of stored pair vectors with the
//! pair frame (7.3).

use super::state::pair_state;
use super::Solver;
use crate::math::{Dim, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Step 3-4: distance change from positions, sliding of the contact point including
    /// the spins, relative rotation; tilt and twirl of the stored shear and couple.
    pub(super) fn pair_kinematics(&mut self) {
        let dt = self.config.dt;
        let a = &self.automata;
        let p = &mut self.pairs;
        for k in 0..p.ij.len() {
            let [i, j] = p.ij[k];
            let (i, j) = (i as usize, j as usize);
            let d = a.pos[j] - a.pos[i];
            let r = d.norm();
            let n = d * (1.0 / r);
            let r_old = p.dist[k];
            let qi = p.lever[k];
            let qj = r_old - qi;
            let n_old = p.normal[k];
            // The spins are mid-step values, so they act on the mid-step normal: with
            // the end-of-step normal a rigid rotation by `theta` about an axis oblique
            // to the pair would slide the contact point by `O(theta^2) r` per step
            // (a spurious shear stress under rigid motion); with the mid-step normal
            // the sliding of a rigid rotation is `r (theta - 2 sin(theta / 2))`.
            let mid = n_old + n;
            let n_mid = mid * (1.0 / mid.norm());
            let spin = a.angvel[i] * qi + a.angvel[j] * qj;
            let w = (a.vel[j] - a.vel[i]) - D::ang_cross(&spin, &n_mid);
            let dl = (w - n * n.dot(&w)) * dt;
            let dphi = (a.angvel[j] - a.angvel[i]) * dt;
            let twirl = 0.5 * D::ang_along(&(a.angvel[i] + a.angvel[j]), &n) * dt;
            let mut tau = D::twirl(&D::tilt(&p.tau[k], &n_old, &n), &n, twirl);
            let mag = p.tau[k].norm();
            tau -= n * n.dot(&tau);
            let now = tau.norm();
            if now > 0.0 {
                tau = tau * (mag / now);
            }
            p.tau[k] = tau;
            p.couple[k] = D::twirl_ang(&D::tilt_ang(&p.couple[k], &n_old, &n), &n, twirl);
            let mut dr = r - r_old;
            if S::ACTIVE && p.state[k] != pair_state::LINKED {
                // Gap memory (formulation 9.1): only the closing part of dr loads.
                if p.gap[k] > 0.0 {
                    let g = p.gap[k] + dr;
                    if g > 0.0 {
                        p.gap[k] = g;
                        dr = 0.0;
                        p.active[k] = false;
                    } else {
                        p.gap[k] = 0.0;
                        dr = g;
                        p.active[k] = true;
                    }
                } else {
                    p.active[k] = true;
                }
            }
            p.dist[k] = r;
            p.normal[k] = n;
            p.dr[k] = dr;
            p.dl[k] = dl;
            p.dphi[k] = dphi;
        }
    }
}
