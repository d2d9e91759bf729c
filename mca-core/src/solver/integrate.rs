//! Velocity-Verlet integration of translation and rotation with boundary conditions
//! and damping (formulation 10.1, 10.3). The per-automaton loops run in parallel over
//! fixed chunks; their energy sums are taken per chunk, then over chunks in order.

use super::par::{ordered_sum, CHUNK};
use super::Solver;
use crate::math::{Dim, Real, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Steps 1-2: half kick with the forces of the last evaluation, prescribed velocity
    /// components at mid-step, drift. Runs in parallel over automata; the external work
    /// is summed per fixed chunk, then over chunks in order.
    pub(super) fn half_kick_and_drift(&mut self) {
        let dt = self.config.dt;
        let h = 0.5 * dt;
        let t_mid = self.time + h;
        let a = &mut self.automata;
        let owned = a.owned;
        let (prescribed, rotation_fixed, bcs) =
            (&self.prescribed, &self.rotation_fixed, &self.velocity_bcs);
        let (force, torque, inv_mass, mass, inertia) =
            (&a.force, &a.torque, &a.inv_mass, &a.mass, &a.inertia);
        let mut parts = std::mem::take(&mut self.chunk_sums);
        (
            a.vel[..owned].par_chunks_mut(CHUNK),
            a.angvel[..owned].par_chunks_mut(CHUNK),
            a.pos[..owned].par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .map(|(c, (vel, angvel, pos))| {
                let base = c * CHUNK;
                let mut external = 0.0;
                for l in 0..vel.len() {
                    let i = base + l;
                    let v_old = vel[l];
                    let mut v = v_old + force[i] * (h * inv_mass[i]);
                    let pres = prescribed[i];
                    for (k, &bc) in pres.iter().enumerate().take(D::N) {
                        if bc != 0 {
                            let vk = bcs[bc as usize - 1].components[k]
                                .as_ref()
                                .map_or(0.0, |p| p.at(t_mid));
                            let vo = v_old.get(k);
                            // Work of the surroundings over the first half step: inertia
                            // plus the reaction to the internal force.
                            external +=
                                mass[i] * (vk - vo) * 0.5 * (vk + vo) - force[i].get(k) * h * vk;
                            v.set(k, vk);
                        }
                    }
                    vel[l] = v;
                    if rotation_fixed[i] {
                        angvel[l] = D::AngVector::zero();
                    } else {
                        angvel[l] += torque[i] * (h / inertia[i]);
                    }
                    pos[l] += v * dt;
                }
                external
            })
            .collect_into_vec(&mut parts);
        self.energy.external += ordered_sum(&parts);
        self.chunk_sums = parts;
    }

    /// Steps 8-9: loads, damping, reactions and the second half kick. `force` and
    /// `torque` hold the internal pair forces on entry and the total forces on exit.
    pub(super) fn finish_step(&mut self) {
        let dt = self.config.dt;
        let h = 0.5 * dt;
        let t = self.time;
        let t_mid = t - h;
        // Reactions of the velocity conditions: minus the internal force on the group.
        for (r, bc) in self.reactions.iter_mut().zip(&self.velocity_bcs) {
            let mut f = D::Vector::zero();
            for &g in &bc.group {
                f -= self.automata.force[g as usize];
            }
            *r = f;
        }
        // Prescribed forces per automaton, only while the scene has force conditions.
        self.external_force.clear();
        if !self.force_bcs.is_empty() {
            self.external_force
                .resize(self.automata.len(), D::Vector::zero());
        }
        let mut load_work = 0.0;
        for bc in &self.force_bcs {
            let share = 1.0 / bc.group.len() as Real;
            for &g in &bc.group {
                let g = g as usize;
                for (k, p) in bc.components.iter().enumerate() {
                    if let Some(p) = p {
                        let fk = p.at(t) * share;
                        let cur = self.external_force[g].get(k);
                        self.external_force[g].set(k, cur + fk);
                        load_work += p.at(t_mid) * share * self.automata.vel[g].get(k) * dt;
                    }
                }
            }
        }
        let damp = self.config.damping;
        let a = &mut self.automata;
        let owned = a.owned;
        let (prescribed, rotation_fixed, bcs, external_force) = (
            &self.prescribed,
            &self.rotation_fixed,
            &self.velocity_bcs,
            &self.external_force,
        );
        let (inv_mass, mass, inertia) = (&a.inv_mass, &a.mass, &a.inertia);
        let mut parts = std::mem::take(&mut self.chunk_pairs);
        (
            a.vel[..owned].par_chunks_mut(CHUNK),
            a.angvel[..owned].par_chunks_mut(CHUNK),
            a.force[..owned].par_chunks_mut(CHUNK),
            a.torque[..owned].par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .map(|(c, (vel, angvel, force, torque))| {
                let base = c * CHUNK;
                let mut dissipated = 0.0;
                let mut external = 0.0;
                for l in 0..vel.len() {
                    let i = base + l;
                    // Without force conditions the sum adds a zero vector, so the
                    // bits are those of a stored zero load.
                    let load = external_force.get(i).copied().unwrap_or(D::Vector::zero());
                    let mut f = force[l] + load;
                    let mut tq = torque[l];
                    let v_mid = vel[l];
                    let w_mid = angvel[l];
                    let pres = prescribed[i];
                    if damp.local > 0.0 || damp.viscous > 0.0 {
                        for (k, &held) in pres.iter().enumerate().take(D::N) {
                            if held != 0 {
                                continue;
                            }
                            let vk = v_mid.get(k);
                            let mut fk = f.get(k);
                            let before = fk;
                            fk -= damp.local * fk.abs() * vk.signum() * (vk != 0.0) as u8 as Real;
                            fk -= damp.viscous * mass[i] * vk;
                            dissipated += (before - fk) * vk * dt;
                            f.set(k, fk);
                        }
                        if !rotation_fixed[i] {
                            for k in 0..D::AngVector::len() {
                                let wk = w_mid.get(k);
                                let mut tk = tq.get(k);
                                let before = tk;
                                tk -=
                                    damp.local * tk.abs() * wk.signum() * (wk != 0.0) as u8 as Real;
                                tk -= damp.viscous * inertia[i] * wk;
                                dissipated += (before - tk) * wk * dt;
                                tq.set(k, tk);
                            }
                        }
                    }
                    let mut v = v_mid + f * (h * inv_mass[i]);
                    for (k, &bc) in pres.iter().enumerate().take(D::N) {
                        if bc != 0 {
                            let vk = bcs[bc as usize - 1].components[k]
                                .as_ref()
                                .map_or(0.0, |p| p.at(t));
                            let vm = v_mid.get(k);
                            external += mass[i] * (vk - vm) * 0.5 * (vk + vm) - f.get(k) * h * vm;
                            v.set(k, vk);
                        }
                    }
                    vel[l] = v;
                    if rotation_fixed[i] {
                        angvel[l] = D::AngVector::zero();
                    } else {
                        angvel[l] = w_mid + tq * (h / inertia[i]);
                    }
                    force[l] = f;
                    torque[l] = tq;
                }
                [dissipated, external]
            })
            .collect_into_vec(&mut parts);
        let dissipated = parts.iter().fold(0.0, |s, x| s + x[0]);
        let external = parts.iter().fold(load_work, |s, x| s + x[1]);
        self.chunk_pairs = parts;
        self.energy.damping += dissipated;
        self.energy.external += external;
    }
}
