//! Velocity-Verlet integration of translation and rotation with boundary conditions
//! and damping (formulation 10.1, 10.3).

use super::Solver;
use crate::math::{Dim, Real, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Steps 1-2: half kick with the forces of the last evaluation, prescribed velocity
    /// components at mid-step, drift.
    pub(super) fn half_kick_and_drift(&mut self) {
        let dt = self.config.dt;
        let h = 0.5 * dt;
        let t_mid = self.time + h;
        let a = &mut self.automata;
        let mut external = 0.0;
        for i in 0..a.owned {
            let v_old = a.vel[i];
            let mut v = v_old + a.force[i] * (h * a.inv_mass[i]);
            let pres = self.prescribed[i];
            for (k, &bc) in pres.iter().enumerate().take(D::N) {
                if bc != 0 {
                    let vk = self.velocity_bcs[bc as usize - 1].components[k]
                        .as_ref()
                        .map_or(0.0, |p| p.at(t_mid));
                    let vo = v_old.get(k);
                    // Work of the surroundings over the first half step: inertia plus the
                    // reaction to the internal force.
                    external +=
                        a.mass[i] * (vk - vo) * 0.5 * (vk + vo) - a.force[i].get(k) * h * vk;
                    v.set(k, vk);
                }
            }
            a.vel[i] = v;
            if self.rotation_fixed[i] {
                a.angvel[i] = D::AngVector::zero();
            } else {
                a.angvel[i] += a.torque[i] * (h / a.inertia[i]);
            }
            a.pos[i] += v * dt;
        }
        self.energy.external += external;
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
        for e in self.external_force.iter_mut() {
            *e = D::Vector::zero();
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
        let mut dissipated = 0.0;
        let mut external = load_work;
        for i in 0..a.owned {
            let mut f = a.force[i] + self.external_force[i];
            let mut tq = a.torque[i];
            let v_mid = a.vel[i];
            let w_mid = a.angvel[i];
            let pres = self.prescribed[i];
            if damp.local > 0.0 || damp.viscous > 0.0 {
                for (k, &held) in pres.iter().enumerate().take(D::N) {
                    if held != 0 {
                        continue;
                    }
                    let vk = v_mid.get(k);
                    let mut fk = f.get(k);
                    let before = fk;
                    fk -= damp.local * fk.abs() * vk.signum() * (vk != 0.0) as u8 as Real;
                    fk -= damp.viscous * a.mass[i] * vk;
                    dissipated += (before - fk) * vk * dt;
                    f.set(k, fk);
                }
                if !self.rotation_fixed[i] {
                    for k in 0..D::AngVector::len() {
                        let wk = w_mid.get(k);
                        let mut tk = tq.get(k);
                        let before = tk;
                        tk -= damp.local * tk.abs() * wk.signum() * (wk != 0.0) as u8 as Real;
                        tk -= damp.viscous * a.inertia[i] * wk;
                        dissipated += (before - tk) * wk * dt;
                        tq.set(k, tk);
                    }
                }
            }
            let mut v = v_mid + f * (h * a.inv_mass[i]);
            for (k, &bc) in pres.iter().enumerate().take(D::N) {
                if bc != 0 {
                    let vk = self.velocity_bcs[bc as usize - 1].components[k]
                        .as_ref()
                        .map_or(0.0, |p| p.at(t));
                    let vm = v_mid.get(k);
                    external += a.mass[i] * (vk - vm) * 0.5 * (vk + vm) - f.get(k) * h * vm;
                    v.set(k, vk);
                }
            }
            a.vel[i] = v;
            if self.rotation_fixed[i] {
                a.angvel[i] = D::AngVector::zero();
            } else {
                a.angvel[i] = w_mid + tq * (h / a.inertia[i]);
            }
            a.force[i] = f;
            a.torque[i] = tq;
        }
        self.energy.damping += dissipated;
        self.energy.external += external;
    }
}
