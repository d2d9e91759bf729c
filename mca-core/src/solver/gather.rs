//! Step 8: forces, torques (formulation 7.1) and average stresses (5.1) gathered per
//! automaton through the incidence, so each automaton writes only its own entries and
//! the pass runs in parallel over automata with results independent of the thread
//! count.

use super::pair_class::PairConstants;
use super::par::CHUNK;
use super::state::{zz_of, Incidence, Pairs};
use super::Solver;
use crate::material::StressMode;
use crate::math::{Dim, Real, SymTensor, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;

/// What one automaton gathers: when `STRESS`, the average stress (symmetric part, axial
/// vector of the skew part, pivot); when `FORCES`, the internal force and torque; when
/// `FRAME` (with `STRESS`), the face frame `sum S q0 / Omega n (x) n` (`zz = 1` for the
/// virtual face of plane strain) of the plastic corrector.
pub(super) struct Gathered<D: Dim> {
    pub(super) stress: D::Sym,
    pub(super) skew: D::AngVector,
    pub(super) pivot: Real,
    pub(super) force: D::Vector,
    pub(super) torque: D::AngVector,
    pub(super) frame: D::Sym,
}

/// Gathers automaton `a` of volume `volume` (m^3); `sigma_zz` is its out-of-plane stress
/// in plane strain (Pa). One pass over its incidence entries; with `uniform` (every pair
/// transmits force and has these constants, [`Pairs::uniform`]) it reads neither the
/// pairs' flags nor their classes.
#[inline(always)]
pub(super) fn gather_one<D: Dim, const STRESS: bool, const FORCES: bool, const FRAME: bool>(
    a: usize,
    volume: Real,
    sigma_zz: Real,
    mode: StressMode,
    p: &Pairs<D>,
    inc: &Incidence,
    uniform: Option<&PairConstants>,
) -> Gathered<D> {
    let mut s = D::Sym::default();
    let mut frame = D::Sym::default();
    let mut skew = D::AngVector::zero();
    let mut f = D::Vector::zero();
    let mut t = D::AngVector::zero();
    let inv = 1.0 / volume;
    let cut = p.cut();
    for &e in inc.of(a) {
        let k = cut.index((e >> 1) as usize);
        let pc = match uniform {
            Some(u) => u,
            None if !cut.active[k] => continue,
            None => cut.constants(k),
        };
        let side = (e & 1) as usize;
        let n = cut.normal[k];
        let sigma = cut.sigma[k];
        let tau = cut.tau[k];
        if STRESS {
            let fs = n * sigma + tau;
            let wgt = pc.area * pc.q0[side] * inv;
            s += D::sym_dyad(&n, &fs) * wgt;
            skew -= D::cross(&n, &fs) * (0.5 * wgt);
            if FRAME {
                frame += D::sym_dyad(&n, &n) * wgt;
            }
        }
        if FORCES {
            let area = pc.area;
            let st = tau * area;
            let fk = n * (sigma * area) + st;
            if side == 0 {
                f += fk;
                t += D::cross(&(n * cut.lever[k]), &st) + cut.couple[k];
            } else {
                f -= fk;
                t += D::cross(&(n * (cut.dist[k] - cut.lever[k])), &st) - cut.couple[k];
            }
        }
    }
    let pivot = if STRESS {
        if FRAME && mode.has_virtual_zz() {
            frame.set_zz(1.0);
        }
        finish_stress::<D>(&mut s, sigma_zz, mode)
    } else {
        0.0
    };
    Gathered {
        stress: s,
        skew,
        pivot,
        force: f,
        torque: t,
        frame,
    }
}

/// Completes a summed average stress `s` (Pa): the out-of-plane stress `sigma_zz` of
/// plane strain (Pa) as its `zz` component; returns its pivot, Pa.
#[inline(always)]
pub(super) fn finish_stress<D: Dim>(s: &mut D::Sym, sigma_zz: Real, mode: StressMode) -> Real {
    if mode.has_virtual_zz() {
        s.set_zz(sigma_zz);
    }
    match mode {
        StressMode::PlaneStress => 0.5 * s.kinematic_trace(),
        _ => s.trace() / 3.0,
    }
}

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Average stresses and pivots only (the trial state of the plastic pass).
    pub(super) fn gather_stress(&mut self) {
        let au = &mut self.automata;
        let mut out = (
            std::mem::take(&mut au.stress),
            std::mem::take(&mut au.pivot),
        );
        self.gather_stress_into(&mut out.0, &mut out.1);
        let au = &mut self.automata;
        (au.stress, au.pivot) = out;
    }

    /// The axial vectors of the skew parts of the average stresses of all automata, Pa,
    /// gathered now (in parallel; a diagnostic no step stores).
    pub(super) fn gather_skews(&self) -> Vec<D::AngVector> {
        let mode = self.config.mode;
        let (p, inc) = (&self.pairs, &self.incidence);
        let uniform = p.uniform();
        let au = &self.automata;
        (0..au.len())
            .into_par_iter()
            .map(|a| {
                let zz = zz_of(&au.sigma_zz, a);
                gather_one::<D, true, false, false>(a, au.volume[a], zz, mode, p, inc, uniform).skew
            })
            .collect()
    }

    /// Average stresses and pivots of the automata into the slices (one entry per
    /// automaton), in parallel.
    pub(super) fn gather_stress_into(&self, stress: &mut [D::Sym], pivot: &mut [Real]) {
        let mode = self.config.mode;
        let (p, inc) = (&self.pairs, &self.incidence);
        let uniform = p.uniform();
        let (volume, sigma_zz) = (&self.automata.volume, &self.automata.sigma_zz);
        (stress.par_chunks_mut(CHUNK), pivot.par_chunks_mut(CHUNK))
            .into_par_iter()
            .enumerate()
            .for_each(|(c, (stress, pivot))| {
                let base = c * CHUNK;
                for l in 0..stress.len() {
                    let a = base + l;
                    let g = gather_one::<D, true, false, false>(
                        a,
                        volume[a],
                        zz_of(sigma_zz, a),
                        mode,
                        p,
                        inc,
                        uniform,
                    );
                    stress[l] = g.stress;
                    pivot[l] = g.pivot;
                }
            });
    }

    /// Internal forces and torques, average stresses and pivots of every automaton: the
    /// reference of the step's scatter (`Solver::scatter_all`).
    #[cfg(test)]
    pub(super) fn gather(&mut self) {
        let mode = self.config.mode;
        let (p, inc) = (&self.pairs, &self.incidence);
        let uniform = p.uniform();
        let au = &mut self.automata;
        let (volume, sigma_zz) = (&au.volume, &au.sigma_zz);
        (
            au.force.par_chunks_mut(CHUNK),
            au.torque.par_chunks_mut(CHUNK),
            au.stress.par_chunks_mut(CHUNK),
            au.pivot.par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(c, (force, torque, stress, pivot))| {
                let base = c * CHUNK;
                for l in 0..stress.len() {
                    let a = base + l;
                    let g = gather_one::<D, true, true, false>(
                        a,
                        volume[a],
                        zz_of(sigma_zz, a),
                        mode,
                        p,
                        inc,
                        uniform,
                    );
                    force[l] = g.force;
                    torque[l] = g.torque;
                    stress[l] = g.stress;
                    pivot[l] = g.pivot;
                }
            });
    }
}

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Internal forces and torques only: the reference of the step's scatter
    /// (`Solver::scatter_forces`).
    #[cfg(test)]
    pub(super) fn gather_forces(&mut self) {
        self.gather_forces_of(None);
    }

    /// Internal forces and torques of the automata flagged in `only` (one flag per
    /// automaton), or of every automaton; the others keep theirs.
    pub(super) fn gather_forces_of(&mut self, only: Option<&[bool]>) {
        let mode = self.config.mode;
        let (p, inc) = (&self.pairs, &self.incidence);
        let uniform = p.uniform();
        let au = &mut self.automata;
        let (volume, sigma_zz) = (&au.volume, &au.sigma_zz);
        (
            au.force.par_chunks_mut(CHUNK),
            au.torque.par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(c, (force, torque))| {
                let base = c * CHUNK;
                for l in 0..force.len() {
                    let a = base + l;
                    if only.is_some_and(|f| !f[a]) {
                        continue;
                    }
                    let g = gather_one::<D, false, true, false>(
                        a,
                        volume[a],
                        zz_of(sigma_zz, a),
                        mode,
                        p,
                        inc,
                        uniform,
                    );
                    force[l] = g.force;
                    torque[l] = g.torque;
                }
            });
    }
}
