//! Pair kinematics (formulation 2), the rotation of stored pair vectors with the pair
//! frame (7.3), and the elastic shear and couple increments (3.5, 7.2), which do not
//! depend on the pivot solve. Runs in parallel over pairs; each pair writes only its
//! own entries. The pair work of the shear and couple is summed per fixed chunk, then
//! over chunks in order.

use super::kinematics_lanes as lanes;
use super::kinematics_lanes_2d as lanes_2d;
use super::par::{ordered_sum, DisjointSlice, CHUNK};
use super::state::pair_state;
use super::update::couple_increment;
use super::{Pairs, Solver};
use crate::math::{Dim, Real, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Whether a step keeps the sliding increment of every pair (`pairs.dl`) for the
    /// passes after the pair update: the contact law and switching. Otherwise that
    /// array stays empty. (The plastic re-split needs only the shear's work, `tau_dl`.)
    pub(super) const KEEP_SLIDING: bool = S::ACTIVE;
    /// Whether a step keeps `tau . dl` of every pair's elastic shear update
    /// (`pairs.tau_dl`) for the plastic re-split, which rescales the shear and so its
    /// work.
    pub(super) const KEEP_SHEAR_WORK: bool = R::HAS_CORRECTION;
    /// Whether a step keeps the rotation increment of every pair (`pairs.dphi`) for the
    /// contact law and switching. (The plastic re-split recomputes it from the spins,
    /// which do not change before the second half kick.)
    pub(super) const KEEP_ROTATION: bool = S::ACTIVE;

    /// Sizes the per-step increments of `pairs` that this solver keeps (after the pairs
    /// are built, restored, or joined by new contacts).
    pub(super) fn fit_increments(pairs: &mut Pairs<D>) {
        pairs.fit_increments(
            Self::KEEP_SLIDING,
            Self::KEEP_SHEAR_WORK,
            Self::KEEP_ROTATION,
        );
    }

    /// Steps 3-4 and the shear and couple part of step 5: distance change from
    /// positions, sliding of the contact point including the spins, relative rotation;
    /// tilt and twirl of the stored shear and couple, then their elastic increments for
    /// the pairs that transmit force.
    pub(super) fn pair_kinematics(&mut self) {
        let dt = self.config.dt;
        let a = &self.automata;
        let p = &mut self.pairs;
        let (ij, lever, state, class, rows) =
            (&p.ij, &p.lever, &p.state, &p.class, p.classes.rows());
        let (keep_dl, keep_dphi) = (Self::KEEP_SLIDING, Self::KEEP_ROTATION);
        let keep_tau_dl = Self::KEEP_SHEAR_WORK;
        let (dl_all, tau_dl_all, dphi_all, gap_all) = (
            DisjointSlice::new(&mut p.dl[..]),
            DisjointSlice::new(&mut p.tau_dl[..]),
            DisjointSlice::new(&mut p.dphi[..]),
            DisjointSlice::new(&mut p.gap[..]),
        );
        // Four pairs at a time: 3D (`kinematics_lanes`) and 2D (`kinematics_lanes_2d`).
        let pair_inputs = lanes::Shared::<(), ()> {
            pos: &[],
            vel: &[],
            angvel: &[],
            ij,
            lever,
            class,
            rows,
            state: if S::ACTIVE { state } else { &[] },
            dt,
        };
        let on = self.lane_passes;
        let wide = self.wide_lanes;
        let lanes = match (D::xyz(&a.pos), D::xyz(&a.vel), D::ang_xyz(&a.angvel)) {
            (Some(pos), Some(vel), Some(angvel)) if on => {
                Some(pair_inputs.with_automata(pos, vel, angvel))
            }
            _ => None,
        };
        let lanes_2d = match (D::xy(&a.pos), D::xy(&a.vel), D::ang_z(&a.angvel)) {
            (Some(pos), Some(vel), Some(angvel)) if on => {
                Some(pair_inputs.with_automata(pos, vel, angvel))
            }
            _ => None,
        };
        let mut parts = std::mem::take(&mut self.chunk_sums);
        (
            p.tau.par_chunks_mut(CHUNK),
            p.couple.par_chunks_mut(CHUNK),
            p.active.par_chunks_mut(CHUNK),
            p.dist.par_chunks_mut(CHUNK),
            p.normal.par_chunks_mut(CHUNK),
            p.dr.par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .map(|(c, (tau_c, couple_c, active_c, dist_c, normal_c, dr_c))| {
                let base = c * CHUNK;
                let len = tau_c.len();
                // SAFETY: each chunk takes its own pair range.
                let dl_c: &mut [D::Vector] = if keep_dl {
                    unsafe { dl_all.range(base, base + len) }
                } else {
                    Default::default()
                };
                // SAFETY: as above.
                let tau_dl_c: &mut [Real] = if keep_tau_dl {
                    unsafe { tau_dl_all.range(base, base + len) }
                } else {
                    Default::default()
                };
                // SAFETY: as above.
                let dphi_c: &mut [D::AngVector] = if keep_dphi {
                    unsafe { dphi_all.range(base, base + len) }
                } else {
                    Default::default()
                };
                // SAFETY: as above. The gaps of unlinked pairs exist only with
                // switching.
                let gap_c: &mut [Real] = if S::ACTIVE {
                    unsafe { gap_all.range(base, base + len) }
                } else {
                    Default::default()
                };
                let mut work = 0.0;
                let mut done = 0;
                if let Some(shared) = &lanes {
                    let vectors = (
                        D::xyz_mut(tau_c),
                        D::ang_xyz_mut(couple_c),
                        D::xyz_mut(normal_c),
                        D::xyz_mut(dl_c),
                        D::ang_xyz_mut(dphi_c),
                    );
                    if let Some(mut chunk) =
                        lanes::Chunk::of(base, vectors, dist_c, dr_c, active_c, gap_c, tau_dl_c)
                    {
                        done = lanes::run(shared, &mut chunk, &mut work, wide);
                    }
                }
                if let Some(shared) = &lanes_2d {
                    let vectors = (
                        D::xy_mut(tau_c),
                        D::ang_z_mut(couple_c),
                        D::xy_mut(normal_c),
                        D::xy_mut(dl_c),
                        D::ang_z_mut(dphi_c),
                    );
                    if let Some(mut chunk) =
                        lanes::Chunk::of(base, vectors, dist_c, dr_c, active_c, gap_c, tau_dl_c)
                    {
                        done = lanes_2d::run(shared, &mut chunk, &mut work, wide);
                    }
                }
                for l in done..len {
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
                    let (mut tau, mut couple) = D::twirl_both(
                        &D::tilt(&tau_old, &n_old, &n),
                        &D::tilt_ang(&couple_c[l], &n_old, &n),
                        &n,
                        twirl,
                    );
                    let mag = tau_old.norm();
                    tau -= n * n.dot(&tau);
                    let now = tau.norm();
                    if now > 0.0 {
                        tau = tau * (mag / now);
                    }
                    let mut dr = r - r_old;
                    if S::ACTIVE && state[k] != pair_state::LINKED {
                        (dr, active_c[l]) = close_gap(&mut gap_c[l], dr);
                    }
                    let mut shear_work = 0.0;
                    if active_c[l] {
                        // Elastic shear and couple increments (3.5, 7.2) and their
                        // mid-point work.
                        let pc = &rows[class[k] as usize];
                        let t_new = tau + dl * (1.0 / pc.compliance);
                        let m_new = couple + couple_increment::<D>(&n, &dphi, pc.couple_stiffness);
                        work += pc.area * ((tau + t_new).dot(&dl) * 0.5)
                            + (couple + m_new).dot(&dphi) * 0.5;
                        shear_work = t_new.dot(&dl);
                        tau = t_new;
                        couple = m_new;
                    }
                    tau_c[l] = tau;
                    couple_c[l] = couple;
                    dist_c[l] = r;
                    normal_c[l] = n;
                    dr_c[l] = dr;
                    if keep_dl {
                        dl_c[l] = dl;
                    }
                    if keep_tau_dl {
                        tau_dl_c[l] = shear_work;
                    }
                    if keep_dphi {
                        dphi_c[l] = dphi;
                    }
                }
                work
            })
            .collect_into_vec(&mut parts);
        self.energy.pair_work += ordered_sum(&parts);
        self.chunk_sums = parts;
    }
}

/// Gap memory of an unlinked pair (formulation 9.1): only the closing part of the
/// distance increment `dr` (m) loads. Updates the open gap `gap` (m) and returns the
/// loading increment and whether the pair transmits force.
#[inline(always)]
pub(super) fn close_gap(gap: &mut Real, dr: Real) -> (Real, bool) {
    if *gap > 0.0 {
        let g = *gap + dr;
        if g > 0.0 {
            *gap = g;
            (0.0, false)
        } else {
            *gap = 0.0;
            (g, true)
        }
    } else {
        (dr, true)
    }
}
